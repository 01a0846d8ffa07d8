/* profile.c - a profile's value and derivative at a plant time
 * (profile.h; the forms are docs/testing.md's "Profiles" table). */
#include <math.h>
#include <stddef.h>

#include "profile.h"

/* The last segment whose `at` is <= t (segments sorted by at), or -1. */
static long segment_at(const struct profile *p, double t_s)
{
	size_t lo = 0, hi = p->n; /* answer in [lo, hi) after the loop: first with at > t */
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (p->seg[mid].at_s <= t_s)
			lo = mid + 1;
		else
			hi = mid;
	}
	return (long)lo - 1;
}

static void table_eval(const struct profile_segment *s, double t_s, double *v, double *d)
{
	size_t n = s->n_points;
	if (t_s < s->t_s[0]) {
		*v = s->v[0];
		*d = 0.0;
		return;
	}
	/* the last point with t_k <= t: then t < t_{k+1}, so the interval has a
	 * width (a repeated time is a step, the later value wins) */
	size_t lo = 0, hi = n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (s->t_s[mid] <= t_s)
			lo = mid + 1;
		else
			hi = mid;
	}
	size_t k = lo - 1;
	if (k + 1 >= n) {
		*v = s->v[n - 1];
		*d = 0.0;
		return;
	}
	double slope = (s->v[k + 1] - s->v[k]) / (s->t_s[k + 1] - s->t_s[k]);
	*v = s->v[k] + slope * (t_s - s->t_s[k]);
	*d = slope;
}

/* Segment s at t, with `start` the profile's value just before s->at_s
 * (only a ramp reads it). */
static void segment_eval(const struct profile_segment *s, double start, double t_s, double *v,
			 double *d)
{
	switch (s->kind) {
	case PROFILE_HOLD:
		*v = s->value;
		*d = 0.0;
		return;
	case PROFILE_RAMP: {
		double el = t_s - s->at_s;
		if (!(s->duration_s > 0.0) || el >= s->duration_s) {
			*v = s->to;
			*d = 0.0;
			return;
		}
		double slope = (s->to - start) / s->duration_s;
		*v = start + slope * el;
		*d = slope;
		return;
	}
	case PROFILE_SINE: {
		double w = 2.0 * M_PI * s->frequency_hz;
		double arg = w * (t_s - s->at_s) + s->phase_rad;
		*v = s->offset + s->amplitude * sin(arg);
		*d = s->amplitude * w * cos(arg);
		return;
	}
	case PROFILE_TABLE:
		if (s->n_points == 0) {
			*v = NAN;
			*d = NAN;
			return;
		}
		table_eval(s, t_s, v, d);
		return;
	}
	*v = NAN;
	*d = NAN;
}

/* Whether segment s's value at its end (plant time t_end) needs its own
 * start value: only a ramp still under way does. */
static bool needs_start(const struct profile_segment *s, double t_end)
{
	return s->kind == PROFILE_RAMP && s->duration_s > 0.0 && t_end - s->at_s < s->duration_s;
}

/* The value just before segment i's `at`: segment i-1's at that time (the
 * ramp's own target if i is the first). Walks back over ramps still under
 * way at their successor's start, then forward: O(that run), not O(i^2). */
static double start_value(const struct profile *p, long i)
{
	if (i == 0)
		return p->seg[0].kind == PROFILE_RAMP ? p->seg[0].to : NAN;
	long k = i - 1;
	while (k > 0 && needs_start(&p->seg[k], p->seg[k + 1].at_s))
		k--;
	double start = k == 0 && p->seg[0].kind == PROFILE_RAMP ? p->seg[0].to : NAN;
	for (; k < i; k++) {
		double v, d;
		segment_eval(&p->seg[k], start, p->seg[k + 1].at_s, &v, &d);
		start = v;
	}
	return start;
}

bool profile_eval(const struct profile *p, double t_s, double *value, double *deriv)
{
	if (p == NULL || p->n == 0 || isnan(t_s))
		return false;
	long i = segment_at(p, t_s);
	if (i < 0)
		return false;
	const struct profile_segment *s = &p->seg[i];
	if (s->kind == PROFILE_TABLE && s->n_points == 0)
		return false;
	double start = s->kind == PROFILE_RAMP ? start_value(p, i) : NAN;
	double v, d;
	segment_eval(s, start, t_s, &v, &d);
	if (value != NULL)
		*value = v;
	if (deriv != NULL)
		*deriv = d;
	return true;
}

bool profile_eval_held(const struct profile *p, double t_s, double *value, double *deriv)
{
	if (profile_eval(p, t_s, value, deriv))
		return true;
	if (p == NULL || p->n == 0 || !profile_eval(p, p->seg[0].at_s, value, deriv))
		return false;
	if (deriv != NULL)
		*deriv = 0.0;
	return true;
}
