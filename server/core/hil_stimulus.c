/* RT-SAFE */
/* hil_stimulus.c - the value of a stimulus profile at a plant time (see
 * hil_stimulus.h). */
#include <math.h>

#include "hil_stimulus.h"

void hil_stimulus_cursor_init(struct hil_stimulus_cursor *c)
{
	c->begun = 0;
	c->threshold_s = -HUGE_VAL;
}

/* rows a (begun) and b (not yet) around t: the fraction of the way, clamped
 * (t may be up to slack before a's time) */
static double lerp(const double *v, size_t a, size_t b, double f)
{
	return v[a] + f * (v[b] - v[a]);
}

void hil_stimulus_at(const struct hil_stimulus *s, struct hil_stimulus_cursor *c, double t_s,
		     double slack_s, struct hil_stimulus_value *out)
{
	double threshold = t_s + slack_s;
	if (threshold < c->threshold_s)
		c->begun = 0; /* time went back: rescan */
	c->threshold_s = threshold;
	while (c->begun < s->n && s->t_s[c->begun] <= threshold)
		c->begun++;

	*out = (struct hil_stimulus_value){0};
	if (c->begun == 0)
		return; /* before the first row */
	size_t a = c->begun - 1;
	size_t b = c->begun < s->n ? c->begun : a;
	double f = 0.0;
	if (b != a) { /* t_s[b] > threshold >= t_s[a]: no division by 0 */
		f = (t_s - s->t_s[a]) / (s->t_s[b] - s->t_s[a]);
		f = f < 0.0 ? 0.0 : f > 1.0 ? 1.0 : f;
	}
	if (s->position_m != NULL) {
		out->has_reference = true;
		out->position_m = lerp(s->position_m, a, b, f);
		if (s->velocity_m_s != NULL) {
			out->has_velocity = true;
			out->velocity_m_s = lerp(s->velocity_m_s, a, b, f);
		}
	}
	if (s->force_N != NULL)
		out->force_N = lerp(s->force_N, a, b, f);
}
