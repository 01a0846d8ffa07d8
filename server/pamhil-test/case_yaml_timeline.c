/* case_yaml_timeline.c - what happens when in a case file: the reference
 * and operator-force profiles and the scheduled faults (docs/testing.md,
 * "Profiles", "faults"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_yaml.h"
#include "pamhil.h"
#include "pamhil_limits.h"

#ifndef pamhil_FAULT_SENSOR_NOISE
#define pamhil_FAULT_SENSOR_NOISE 7 /* idl/pamhil.idl: Gaussian noise of sigma `value` */
#endif
#ifndef PAMHIL_SENSOR_NOISE_MAX_M
#define PAMHIL_SENSOR_NOISE_MAX_M PAMHIL_SENSOR_BIAS_MAX_M
#endif
#ifndef PAMHIL_SENSOR_NOISE_MAX_PA
#define PAMHIL_SENSOR_NOISE_MAX_PA PAMHIL_SENSOR_BIAS_MAX_PA
#endif

#define CASE_FAULTS_MAX 32 /* pamhild's queue of scheduled faults (HIL_FAULT_QUEUE) */
#define CASE_TABLE_POINTS_MAX 100000
#define REF_MAX_M 2.0      /* reference positions X_M in [0, 2] m */

/* ---- profiles ---- */

static int parse_ramp(struct parse *p, const struct ynode *n, const char *where,
		      const struct ybound *vb, struct profile_segment *s)
{
	static const char *const keys[] = {"to", "duration", NULL};
	const struct ybound d = {0, 3600, true, false, "s"};
	if (ymap(&p->x, n, where, keys) != 0 || ynum_req(&p->x, n, where, "to", vb, &s->to) != 0)
		return -1;
	return ynum_req(&p->x, n, where, "duration", &d, &s->duration_s);
}

static int parse_sine(struct parse *p, const struct ynode *n, const char *where,
		      const struct ybound *vb, struct profile_segment *s)
{
	static const char *const keys[] = {"offset", "amplitude", "frequency", "phase", NULL};
	/* above half the rate the sampled profile would alias */
	const struct ybound f = {0, p->c->rate_hz / 2, false, false, "Hz (half the rate)"};
	if (ymap(&p->x, n, where, keys) != 0 ||
	    ynum_req(&p->x, n, where, "offset", vb, &s->offset) != 0 ||
	    ynum_req(&p->x, n, where, "amplitude", &any_number, &s->amplitude) != 0 ||
	    ynum_req(&p->x, n, where, "frequency", &f, &s->frequency_hz) != 0 ||
	    ynum_opt(&p->x, n, where, "phase", &any_number, &s->phase_rad) != 0)
		return -1;
	const double lo = s->offset - fabs(s->amplitude), hi = s->offset + fabs(s->amplitude);
	if (!ybound_holds(vb, lo) || !ybound_holds(vb, hi))
		return ycx_fail(&p->x, n, where, "offset +- amplitude within [%g, %g] %s, got [%g, %g]",
				vb->lo, vb->hi, vb->unit, lo, hi);
	return 0;
}

static int parse_point(struct parse *p, const struct ynode *n, const char *where,
		       const struct ybound *vb, double *t, double *v)
{
	const struct ybound tb = {0, INFINITY, false, false, "s"};
	char got[GOT], key[YKEY_MAX];
	if (n->kind != YNODE_SEQ || n->n != 2)
		return ycx_fail(&p->x, n, where, "a pair [t, value], got %s", ycx_got(n, got, sizeof got));
	if (ynum(&p->x, n->item[0], ykey_index(key, where, 0), &tb, t) != 0)
		return -1;
	return ynum(&p->x, n->item[1], ykey_index(key, where, 1), vb, v);
}

static int parse_table(struct parse *p, const struct ynode *n, const char *where,
		       const struct ybound *vb, struct profile_segment *s)
{
	char got[GOT], key[YKEY_MAX];
	if (ytree_is_null(n) || n->kind != YNODE_SEQ || n->n == 0 || n->n > CASE_TABLE_POINTS_MAX)
		return ycx_fail(&p->x, n, where, "a sequence of 1 to %d pairs [t, value], got %s",
				CASE_TABLE_POINTS_MAX, ycx_got(n, got, sizeof got));
	s->t_s = calloc(n->n, sizeof *s->t_s);
	s->v = calloc(n->n, sizeof *s->v);
	if (s->t_s == NULL || s->v == NULL)
		return ycx_fail(&p->x, n, where, "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		ykey_index(key, where, i);
		if (parse_point(p, n->item[i], key, vb, &s->t_s[i], &s->v[i]) != 0)
			return -1;
		if (i > 0 && !(s->t_s[i] > s->t_s[i - 1]))
			return ycx_fail(&p->x, n->item[i], key,
					"t after the previous point's %g s (increasing t), got %g",
					s->t_s[i - 1], s->t_s[i]);
		s->n_points = i + 1;
	}
	return 0;
}

static const char *const forms[] = {"hold", "ramp", "sine", "table", NULL};

/* The form given ("hold", ...) as an index into forms, exactly one. */
static int segment_form(struct parse *p, const struct ynode *n, const char *where, int *form)
{
	char key[YKEY_MAX];
	int first = -1;
	for (int f = 0; forms[f]; f++) {
		if (yget(n, forms[f]) == NULL)
			continue;
		if (first >= 0)
			return ycx_fail(&p->x, yget_key(n, forms[f]), ykey(key, where, forms[f]),
					"one of hold, ramp, sine, table per segment, not both %s and %s",
					forms[first], forms[f]);
		first = f;
	}
	if (first < 0)
		return ycx_fail(&p->x, n, where, "one of hold, ramp, sine, table");
	*form = first;
	return 0;
}

static int parse_segment(struct parse *p, const struct ynode *n, const char *where,
			 const struct ybound *vb, struct profile_segment *s)
{
	static const char *const keys[] = {"at", "hold", "ramp", "sine", "table", NULL};
	const struct ybound at = {0, p->c->duration_s, false, false, "s (the duration)"};
	char key[YKEY_MAX], got[GOT];
	int form = 0;
	if (ytree_is_null(n))
		return ycx_fail(&p->x, n, where, "a mapping of at and one of hold, ramp, sine, table, got %s",
				ycx_got(n, got, sizeof got));
	if (ymap(&p->x, n, where, keys) != 0 || ynum_req(&p->x, n, where, "at", &at, &s->at_s) != 0 ||
	    segment_form(p, n, where, &form) != 0)
		return -1;
	const struct ynode *v = yget(n, forms[form]);
	ykey(key, where, forms[form]);
	switch (form) {
	case 0:
		s->kind = PROFILE_HOLD;
		return ynum(&p->x, v, key, vb, &s->value);
	case 1:
		s->kind = PROFILE_RAMP;
		return parse_ramp(p, v, key, vb, s);
	case 2:
		s->kind = PROFILE_SINE;
		return parse_sine(p, v, key, vb, s);
	default:
		s->kind = PROFILE_TABLE;
		return parse_table(p, v, key, vb, s);
	}
}

static int parse_profile(struct parse *p, const struct ynode *n, const char *where,
			 const struct ybound *vb, struct profile *out)
{
	char key[YKEY_MAX];
	if (yseq(&p->x, n, where, "segments {at: T, hold|ramp|sine|table: ...}") != 0)
		return -1;
	if (ytree_is_null(n) || n->n == 0)
		return 0;
	out->seg = calloc(n->n, sizeof *out->seg);
	if (out->seg == NULL)
		return ycx_fail(&p->x, n, where, "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		ykey_index(key, where, i);
		out->n = i + 1; /* so that case_free frees a half-read segment */
		if (parse_segment(p, n->item[i], key, vb, &out->seg[i]) != 0)
			return -1;
		if (i > 0 && !(out->seg[i].at_s > out->seg[i - 1].at_s)) {
			char k2[YKEY_MAX];
			return ycx_fail(&p->x, yget(n->item[i], "at"), ykey(k2, key, "at"),
					"after the previous segment's %g s (segments in increasing at), got %g",
					out->seg[i - 1].at_s, out->seg[i].at_s);
		}
	}
	return 0;
}

int case_yaml_profiles(struct parse *p, const struct ynode *root)
{
	const struct ybound ref = {0, REF_MAX_M, false, false, "m"};
	const struct ybound force = {-p->force_max_N, p->force_max_N, false, false,
				     "N (operator_force_max_N)"};
	const struct ynode *rv = yget(root, "reference_velocity");
	if (rv && ybool(&p->x, rv, "reference_velocity", &p->c->reference_velocity) != 0)
		return -1;
	if (parse_profile(p, yget(root, "reference"), "reference", &ref, &p->c->reference) != 0)
		return -1;
	return parse_profile(p, yget(root, "operator_force"), "operator_force", &force,
			     &p->c->operator_force);
}

/* ---- faults ---- */

enum fault_needs { NEEDS_NONE, NEEDS_VALUE, NEEDS_CHANNEL, NEEDS_CHANNEL_VALUE };

static const struct fault_word {
	const char *word; /* pamctl disturb's */
	int32_t kind;
	enum fault_needs needs;
	struct ybound value;     /* NEEDS_VALUE */
	bool sigma;              /* NEEDS_CHANNEL_VALUE: a noise's sigma (>= 0), else a bias (+-) */
} fault_words[] = {
	{"separate", pamhil_FAULT_LOAD_SEPARATION, NEEDS_NONE, {0, 0, false, false, NULL}, false},
	{"load", pamhil_FAULT_LOAD_CHANGE, NEEDS_VALUE, {0, PAMHIL_LOAD_MAX_KG, false, false, "kg"}, false},
	{"sensor-bias", pamhil_FAULT_SENSOR_BIAS, NEEDS_CHANNEL_VALUE, {0, 0, false, false, NULL}, false},
	{"sensor-stuck", pamhil_FAULT_SENSOR_STUCK, NEEDS_CHANNEL, {0, 0, false, false, NULL}, false},
	{"sensor-noise", pamhil_FAULT_SENSOR_NOISE, NEEDS_CHANNEL_VALUE, {0, 0, false, false, NULL}, true},
	{"valve-stuck", pamhil_FAULT_VALVE_STUCK, NEEDS_NONE, {0, 0, false, false, NULL}, false},
	{"leak", pamhil_FAULT_LEAK, NEEDS_VALUE, {0, PAMHIL_LEAK_AREA_MAX_M2, false, false, "m^2"}, false},
	{"clear", pamhil_FAULT_CLEAR, NEEDS_NONE, {0, 0, false, false, NULL}, false},
};
#define FAULT_WORDS (sizeof fault_words / sizeof fault_words[0])

/* channel (pressure in MPa as typed, Pa inside) and value of a sensor fault */
static int fault_channel_value(struct parse *p, const struct ynode *n, const char *where,
			       const struct fault_word *w, struct case_fault *f)
{
	static const char *const channels[] = {"pressure", "position", NULL};
	char key[YKEY_MAX];
	int ch;
	const struct ynode *cn = yget(n, "channel");
	if (cn == NULL)
		return ycx_fail(&p->x, n, ykey(key, where, "channel"), "required: pressure or position");
	if (yword(&p->x, cn, ykey(key, where, "channel"), channels, &ch) != 0)
		return -1;
	f->channel = ch == 0 ? pamhil_SENSOR_PRESSURE : pamhil_SENSOR_POSITION;
	if (w->needs == NEEDS_CHANNEL)
		return 0;
	const double max = ch == 0 ? (w->sigma ? PAMHIL_SENSOR_NOISE_MAX_PA : PAMHIL_SENSOR_BIAS_MAX_PA) * 1e-6
				   : (w->sigma ? PAMHIL_SENSOR_NOISE_MAX_M : PAMHIL_SENSOR_BIAS_MAX_M);
	const struct ybound b = {w->sigma ? 0 : -max, max, false, false, ch == 0 ? "MPa" : "m"};
	if (ynum_req(&p->x, n, where, "value", &b, &f->value) != 0)
		return -1;
	if (ch == 0)
		f->value *= 1e6;
	return 0;
}

static int parse_fault(struct parse *p, const struct ynode *n, const char *where,
		       struct case_fault *f)
{
	static const char *const keys[] = {"at", "kind", "channel", "value", NULL};
	const char *words[FAULT_WORDS + 1] = {0};
	const struct ybound at = {0, p->c->duration_s, false, false, "s (the duration)"};
	char key[YKEY_MAX], got[GOT];
	int k = 0;
	for (size_t i = 0; i < FAULT_WORDS; i++)
		words[i] = fault_words[i].word;
	if (ytree_is_null(n))
		return ycx_fail(&p->x, n, where, "a mapping of at, kind and what the kind needs, got %s",
				ycx_got(n, got, sizeof got));
	if (ymap(&p->x, n, where, keys) != 0 || ynum_req(&p->x, n, where, "at", &at, &f->at_s) != 0)
		return -1;
	const struct ynode *kn = yget(n, "kind");
	if (kn == NULL)
		return ycx_fail(&p->x, n, ykey(key, where, "kind"), "required: a fault kind (pamctl disturb's words)");
	if (yword(&p->x, kn, ykey(key, where, "kind"), words, &k) != 0)
		return -1;
	const struct fault_word *w = &fault_words[k];
	f->kind = w->kind;
	f->line = n->line;
	f->column = n->column;
	const bool channel = w->needs == NEEDS_CHANNEL || w->needs == NEEDS_CHANNEL_VALUE;
	const bool value = w->needs == NEEDS_VALUE || w->needs == NEEDS_CHANNEL_VALUE;
	if (!channel && yget(n, "channel"))
		return ycx_fail(&p->x, yget_key(n, "channel"), ykey(key, where, "channel"),
				"%s takes no channel", w->word);
	if (!value && yget(n, "value"))
		return ycx_fail(&p->x, yget_key(n, "value"), ykey(key, where, "value"),
				"%s takes no value", w->word);
	if (channel)
		return fault_channel_value(p, n, where, w, f);
	return value ? ynum_req(&p->x, n, where, "value", &w->value, &f->value) : 0;
}

int case_yaml_faults(struct parse *p, const struct ynode *root)
{
	struct test_case *c = p->c;
	const struct ynode *n = yget(root, "faults");
	char key[YKEY_MAX];
	if (yseq(&p->x, n, "faults", "faults {at: T, kind: K, ...}") != 0)
		return -1;
	if (ytree_is_null(n) || n->n == 0)
		return 0;
	if (n->n > CASE_FAULTS_MAX)
		return ycx_fail(&p->x, n->item[CASE_FAULTS_MAX], "faults",
				"at most %d faults (pamhild's queue of scheduled faults), got %zu",
				CASE_FAULTS_MAX, n->n);
	c->faults = calloc(n->n, sizeof *c->faults);
	if (c->faults == NULL)
		return ycx_fail(&p->x, n, "faults", "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		ykey_index(key, "faults", i);
		if (parse_fault(p, n->item[i], key, &c->faults[i]) != 0)
			return -1;
		c->n_faults = i + 1;
		if (i > 0 && c->faults[i].at_s < c->faults[i - 1].at_s) {
			char k2[YKEY_MAX];
			return ycx_fail(&p->x, yget(n->item[i], "at"), ykey(k2, key, "at"),
					"not before the previous fault's %g s (faults in order of at), got %g",
					c->faults[i - 1].at_s, c->faults[i].at_s);
		}
	}
	return 0;
}

