/* stimulus.c - see stimulus.h. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "profile.h"
#include "stimulus.h"

bool stimulus_needed(const struct test_case *c)
{
	return c->reference.n > 0 || c->operator_force.n > 0;
}

/* A profile as replayed: the reference held from t = 0 (a controller sees
 * one from the start), the force 0 before its first segment. */
static void eval_replayed(const struct profile *p, bool is_reference, double t, double *v, double *d)
{
	*v = 0.0;
	*d = 0.0;
	if (is_reference)
		profile_eval_held(p, t, v, d);
	else
		profile_eval(p, t, v, d);
}
struct times {
	double *t;
	size_t n, cap;
};

static int times_add(struct times *ts, double t)
{
	if (ts->n == ts->cap) {
		size_t cap = ts->cap ? 2 * ts->cap : 256;
		double *p = realloc(ts->t, cap * sizeof *p);
		if (p == NULL)
			return -1;
		ts->t = p;
		ts->cap = cap;
	}
	ts->t[ts->n++] = t;
	return 0;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/* Where a profile's value or slope may change: its segments' starts, ramp
 * ends, table points, and every period inside a sine (exact there, linear
 * between). */
static int profile_breakpoints(const struct profile *p, double end_s, double period_s, struct times *ts)
{
	for (size_t i = 0; i < p->n; i++) {
		const struct profile_segment *s = &p->seg[i];
		double next = i + 1 < p->n ? p->seg[i + 1].at_s : end_s;
		if (times_add(ts, s->at_s) < 0)
			return -1;
		if (s->kind == PROFILE_RAMP && s->at_s + s->duration_s < next &&
		    times_add(ts, s->at_s + s->duration_s) < 0)
			return -1;
		if (s->kind == PROFILE_TABLE)
			for (size_t k = 0; k < s->n_points; k++)
				if (s->t_s[k] > s->at_s && s->t_s[k] < next && times_add(ts, s->t_s[k]) < 0)
					return -1;
		if (s->kind == PROFILE_SINE) {
			for (double k = ceil(s->at_s / period_s); k * period_s < next && k * period_s <= end_s; k++)
				if (times_add(ts, k * period_s) < 0)
					return -1;
		}
	}
	return 0;
}

struct column {
	const struct profile *p;
	bool is_reference;
	bool derivative; /* the velocity column */
};

static double column_value(const struct column *col, double t)
{
	double v, d;
	eval_replayed(col->p, col->is_reference, t, &v, &d);
	return col->derivative ? d : v;
}

static void write_row(FILE *f, double t, const struct column *cols, size_t n, bool left)
{
	fprintf(f, "%.17g", t);
	double tt = left ? nextafter(t, -INFINITY) : t;
	for (size_t i = 0; i < n; i++)
		fprintf(f, ",%.17g", column_value(&cols[i], tt));
	fputc('\n', f);
}

int stimulus_write(const struct test_case *c, const char *path, char *err, size_t errlen)
{
	struct column cols[3];
	size_t n = 0;
	const char *names[3];
	if (c->reference.n > 0) {
		names[n] = "reference_position_m";
		cols[n++] = (struct column){&c->reference, true, false};
		if (c->reference_velocity) {
			names[n] = "reference_velocity_m_s";
			cols[n++] = (struct column){&c->reference, true, true};
		}
	}
	if (c->operator_force.n > 0) {
		names[n] = "operator_force_N";
		cols[n++] = (struct column){&c->operator_force, false, false};
	}
	struct times ts = {0};
	double period_s = 1.0 / c->rate_hz;
	if (times_add(&ts, 0.0) < 0 || times_add(&ts, c->duration_s) < 0 ||
	    profile_breakpoints(&c->reference, c->duration_s, period_s, &ts) < 0 ||
	    profile_breakpoints(&c->operator_force, c->duration_s, period_s, &ts) < 0) {
		free(ts.t);
		snprintf(err, errlen, "%s: out of memory", path);
		return -1;
	}
	qsort(ts.t, ts.n, sizeof ts.t[0], cmp_double);
	FILE *f = fopen(path, "w");
	if (f == NULL) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		free(ts.t);
		return -1;
	}
	fputs("t_s", f);
	for (size_t i = 0; i < n; i++)
		fprintf(f, ",%s", names[i]);
	fputc('\n', f);
	double last = -INFINITY;
	for (size_t k = 0; k < ts.n; k++) {
		double t = ts.t[k];
		if (t == last || t < 0.0 || t > c->duration_s)
			continue;
		last = t;
		/* a step at t: the value just before, then the value from t */
		bool step = false;
		for (size_t i = 0; i < n && t > 0.0; i++) {
			double before = column_value(&cols[i], nextafter(t, -INFINITY));
			double from = column_value(&cols[i], t);
			step |= fabs(from - before) > 1e-12 * (1.0 + fabs(from));
		}
		if (step)
			write_row(f, t, cols, n, true);
		write_row(f, t, cols, n, false);
	}
	free(ts.t);
	if (fclose(f) != 0) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return -1;
	}
	return 0;
}
