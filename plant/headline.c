/* headline.c - incremental headline figures of a trace (pam_headline.h) and
 * their JSON, for pamsim and pamctl; not on the server's real-time path.
 * pam_headline_sample() allocates nothing and does no I/O, so a client may
 * call it per sample; the JSON writers print. */
#include <math.h>
#include <string.h>

#include "pam_headline.h"

void pam_headline_cfg_default(struct pam_headline_cfg *out)
{
	out->settle_band = 0.02;
	out->zero_tol_m = 1e-6;
}

void pam_headline_init(struct pam_headline *h, const struct pam_headline_cfg *cfg)
{
	struct pam_headline_cfg def;

	if (cfg == NULL) {
		pam_headline_cfg_default(&def);
		cfg = &def;
	}
	h->cfg = *cfg;
	h->t_fill = h->t_exhaust = h->t_separation = NAN;
	h->max_pos = h->max_vel = -INFINITY;
	h->peak_after_sep = -INFINITY;
	h->lower_time = NAN;
	h->last_t = h->last_x = h->last_v = 0.0;
	h->lift_last_t = h->lift_last_x = 0.0;
	h->have_last = h->have_lift = false;
	h->samples = 0;
	h->n = 0;
	h->stride = 1;
	h->skip = 0;
}

void pam_headline_command(struct pam_headline *h, enum pam_headline_command c, double t_s)
{
	switch (c) {
	case PAM_HL_FILL:
		if (isnan(h->t_fill))
			h->t_fill = t_s;
		break;
	case PAM_HL_EXHAUST:
		if (isnan(h->t_exhaust))
			h->t_exhaust = t_s;
		break;
	case PAM_HL_SEPARATION:
		if (isnan(h->t_separation))
			h->t_separation = t_s;
		break;
	}
}

/* End of the lift window: the exhaust, or the separation if earlier. */
static double lift_end(const struct pam_headline *h)
{
	double t = INFINITY;
	if (!isnan(h->t_exhaust))
		t = h->t_exhaust;
	if (!isnan(h->t_separation) && h->t_separation < t)
		t = h->t_separation;
	return t;
}

static void record_lift_sample(struct pam_headline *h, double t, double x)
{
	h->lift_last_t = t;
	h->lift_last_x = x;
	h->have_lift = true;
	if (h->skip > 0) {
		h->skip--;
		return;
	}
	if (h->n == PAM_HEADLINE_CAPACITY) {
		/* thin the record by 2: keep every other sample */
		for (int i = 0; i < PAM_HEADLINE_CAPACITY / 2; i++) {
			h->buf_t[i] = h->buf_t[2 * i];
			h->buf_x[i] = h->buf_x[2 * i];
		}
		h->n = PAM_HEADLINE_CAPACITY / 2;
		h->stride *= 2;
	}
	h->buf_t[h->n] = t;
	h->buf_x[h->n] = x;
	h->n++;
	h->skip = h->stride - 1;
}

void pam_headline_sample(struct pam_headline *h, double t, double X, double V)
{
	const double t_lift_end = lift_end(h);

	h->samples++;
	if (!isnan(h->t_fill) && t >= h->t_fill && t <= t_lift_end) {
		if (X > h->max_pos)
			h->max_pos = X;
		if (V > h->max_vel)
			h->max_vel = V;
		record_lift_sample(h, t, X);
	}
	if (!isnan(h->t_exhaust) && t > h->t_exhaust && isnan(h->lower_time) &&
	    X <= h->cfg.zero_tol_m) {
		/* landed between the previous sample and this one: extrapolate the
		 * previous sample with its velocity to X = 0, clamped to the interval */
		double t_land = t;
		if (h->have_last && h->last_t >= h->t_exhaust && h->last_v < 0.0) {
			const double tl = h->last_t + h->last_x / -h->last_v;
			t_land = fmin(fmax(tl, h->last_t), t);
		}
		h->lower_time = t_land - h->t_exhaust;
	}
	if (!isnan(h->t_separation) && t > h->t_separation && V > h->peak_after_sep)
		h->peak_after_sep = V;
	h->last_t = t;
	h->last_x = X;
	h->last_v = V;
	h->have_last = true;
}

/* From fill until X_M stays within the band around its value at the end of
 * the lift; the crossing is interpolated linearly between two samples. */
static double lift_time(const struct pam_headline *h)
{
	if (!h->have_lift || isnan(h->t_fill))
		return NAN;
	const double t_lift_end = lift_end(h);
	if (isinf(t_lift_end))
		return NAN; /* no exhaust (or separation) yet: no reference value */
	const double ref = h->lift_last_x;
	const double band = h->cfg.settle_band * fabs(ref);
	/* walk back from the newest sample; the newest is inside by definition */
	double t_in = h->lift_last_t, x_in = ref;
	for (int i = h->n - 1; i >= 0; i--) {
		if (h->buf_t[i] > h->lift_last_t)
			continue;
		const double x = h->buf_x[i];
		if (fabs(x - ref) > band) {
			const double edge = x > ref ? ref + band : ref - band;
			const double frac = (x - edge) / (x - x_in);
			const double t_cross = h->buf_t[i] + frac * (t_in - h->buf_t[i]);
			return t_cross - h->t_fill;
		}
		t_in = h->buf_t[i];
		x_in = x;
	}
	return 0.0; /* inside the band from the first sample on */
}

void pam_headline_figures(const struct pam_headline *h, struct pam_headline_figures *out)
{
	out->max_arm_position_m = isinf(h->max_pos) ? NAN : h->max_pos;
	out->max_arm_velocity_m_s = isinf(h->max_vel) ? NAN : h->max_vel;
	out->lift_time_s = lift_time(h);
	out->lower_time_s = h->lower_time;
	out->peak_arm_velocity_after_separation_m_s =
		isinf(h->peak_after_sep) ? NAN : h->peak_after_sep;
}

static void write_number(FILE *out, double v)
{
	if (isfinite(v))
		fprintf(out, "%.6g", v);
	else
		fputs("null", out);
}

void pam_headline_write_json_members(FILE *out, const struct pam_headline_figures *f)
{
	fputs("\"max_arm_position_m\": ", out);
	write_number(out, f->max_arm_position_m);
	fputs(", \"max_arm_velocity_m_s\": ", out);
	write_number(out, f->max_arm_velocity_m_s);
	fputs(", \"lift_time_s\": ", out);
	write_number(out, f->lift_time_s);
	fputs(", \"lower_time_s\": ", out);
	write_number(out, f->lower_time_s);
	fputs(", \"peak_arm_velocity_after_separation_m_s\": ", out);
	write_number(out, f->peak_arm_velocity_after_separation_m_s);
}

void pam_headline_write_json(FILE *out, const struct pam_headline_figures *f)
{
	fputc('{', out);
	pam_headline_write_json_members(out, f);
	fputs("}\n", out);
}

void pam_headline_write_opforce_json(FILE *out, const struct pam_opforce_case *cases,
				     const struct pam_opforce_result *res, int n)
{
	fputc('{', out);
	for (int i = 0; i < n;) {
		const char *fig = cases[i].figure;
		/* "Fig. 10" -> "fig10" */
		const char *num = fig;
		while (*num && (*num < '0' || *num > '9'))
			num++;
		fprintf(out, "%s\"fig%s_correctable_range_%s\": {", i ? ", " : "", num,
			cases[i].relative ? "pct" : "mm");
		int j = i;
		for (; j < n && strcmp(cases[j].figure, fig) == 0; j++) {
			fprintf(out, "%s\"%s\": [", j > i ? ", " : "", cases[j].key);
			write_number(out, res[j].lo);
			fputs(", ", out);
			write_number(out, res[j].hi);
			fputc(']', out);
		}
		fputc('}', out);
		i = j;
	}
	fputs("}\n", out);
}
