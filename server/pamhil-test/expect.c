/* expect.c - a case's expectations judged on its recording (expect.h;
 * the kinds and what "passes" means: docs/testing.md, "expect"). Here the
 * signal kinds (settle, overshoot, rms_error, never, value, peak) and the
 * case; the safety kinds are expect_safety.c's.
 *
 * Conventions shared by every kind:
 * - a row's time is its t_s, the plant time at the END of its period;
 * - windows [from, to] are inclusive, with EPS_T of slack for the rounding
 *   of plant time (a sum of periods);
 * - the reference before its first segment holds that segment's starting
 *   value, as pamhild replays it (stimulus.h);
 * - a row whose signal is NaN (an empty cell) is not judged; a window without a judged row
 *   is an ERROR (nothing could be judged), not a pass.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "expect_judge.h"

#define DEFAULT_SIGNAL "arm_position_m"
#define SIG_REFERENCE "reference_position_m"
#define SIG_TRACKING "tracking_error_m"

enum sig_kind { SIG_COLUMN, SIG_REF, SIG_TRACK };

struct sig {
	enum sig_kind kind;
	int col;           /* SIG_COLUMN: the column; SIG_TRACK: arm_position_m */
	const char *name;
};

static double sig_at(const struct judge *j, const struct sig *s, size_t r)
{
	switch (s->kind) {
	case SIG_COLUMN:
		return pamhil_rec_at(j->t, r, s->col);
	case SIG_REF:
		return ref_at(j, row_t(j, r));
	case SIG_TRACK:
		return ref_at(j, row_t(j, r)) - pamhil_rec_at(j->t, r, s->col);
	}
	return NAN;
}



static const char *kind_name(const struct verdict *v)
{
	return expect_kind_name(v->kind);
}


/* "in [a, b]", ">= a", "<= b" or "unbounded" */
static const char *range_text(char *buf, size_t len, double min, double max)
{
	if (!isnan(min) && !isnan(max))
		snprintf(buf, len, "in [%g, %g]", min, max);
	else if (!isnan(min))
		snprintf(buf, len, ">= %g", min);
	else if (!isnan(max))
		snprintf(buf, len, "<= %g", max);
	else
		snprintf(buf, len, "unbounded");
	return buf;
}

static bool in_range(double x, double min, double max)
{
	return !isnan(x) && (isnan(min) || x >= min) && (isnan(max) || x <= max);
}

/* The bound a value was held to: the one it broke, else max, else min. */
static double range_bound(double x, double min, double max)
{
	if (!isnan(min) && !(x >= min))
		return min;
	if (!isnan(max))
		return max;
	return min;
}



static bool resolve(const struct judge *j, const char *name, struct sig *s, struct verdict *v)
{
	s->name = name != NULL && name[0] != '\0' ? name : DEFAULT_SIGNAL;
	s->col = pamhil_rec_column(j->t, s->name);
	if (s->col >= 0) {
		s->kind = SIG_COLUMN;
		return true;
	}
	if (strcmp(s->name, SIG_REFERENCE) == 0 || strcmp(s->name, SIG_TRACKING) == 0) {
		if (j->c->reference.n == 0) {
			judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
			judge_say(v, "%s: signal %s: the case has no reference", kind_name(v), s->name);
			return false;
		}
		if (strcmp(s->name, SIG_REFERENCE) == 0) {
			s->kind = SIG_REF;
			return true;
		}
		s->kind = SIG_TRACK;
		return judge_need_column(j, DEFAULT_SIGNAL, &s->col, v);
	}
	judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
	judge_say(v, "%s: unknown signal \"%s\" (a recording column, %s or %s)", kind_name(v), s->name,
	    SIG_REFERENCE, SIG_TRACKING);
	return false;
}


/* ---- settle ---- */

static void judge_settle(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	struct sig s;
	if (!judge_need_rows(j, v) || !resolve(j, e->signal, &s, v))
		return;
	double value = isnan(e->value) ? ref_at(j, t_end(j)) : e->value;
	double by = isnan(e->by_s) ? row_t(j, 0) : e->by_s;
	if (isnan(value) || !(e->tolerance >= 0.0)) {
		judge_set(v, VERDICT_ERROR, NAN, by, NAN);
		judge_say(v, "settle: %s", isnan(value) ? "no value and no reference at the end of the run"
						  : "tolerance >= 0 is needed");
		return;
	}
	double first_t = NAN, settled_t = NAN, fail_t = NAN, fail_dev = NAN, last_dev = NAN;
	size_t judged_after = 0;
	for (size_t r = 0; r < j->t->n_rows; r++) {
		double x = sig_at(j, &s, r), t = row_t(j, r);
		if (isnan(x))
			continue;
		double dev = fabs(x - value);
		bool out = !(dev <= e->tolerance);
		if (isnan(first_t))
			first_t = t;
		/* the first row of the last run within the band */
		if (out)
			settled_t = NAN;
		else if (isnan(settled_t))
			settled_t = t;
		last_dev = dev;
		if (t >= by - EPS_T) {
			judged_after++;
			if (out && isnan(fail_t)) {
				fail_t = t;
				fail_dev = dev;
			}
		}
	}
	if (judged_after == 0) {
		judge_set(v, VERDICT_ERROR, NAN, by, NAN);
		judge_say(v, "settle: no row of %s at or after t=%g s (the recording ends at t=%g s)", s.name,
		    by, t_end(j));
		return;
	}
	char head[128];
	snprintf(head, sizeof head, "settle: |%s - %g| <= %g from t=%g s", s.name, value,
		 e->tolerance, by);
	if (isnan(fail_t)) {
		judge_set(v, VERDICT_PASS, settled_t, by, NAN);
		judge_say(v, "%s: within from t=%g s", head, settled_t);
	} else if (isnan(settled_t)) {
		judge_set(v, VERDICT_FAIL, NAN, by, fail_t);
		judge_say(v, "%s: exceeded %g at t=%g s, never settled (%g at the end)", head, fail_dev,
		    fail_t, last_dev);
	} else {
		judge_set(v, VERDICT_FAIL, settled_t, by, fail_t);
		judge_say(v, "%s: exceeded %g at t=%g s, within from t=%g s", head, fail_dev, fail_t,
		    settled_t);
	}
}

/* ---- overshoot ---- */

static void judge_overshoot(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	struct sig s;
	if (!judge_need_rows(j, v) || !resolve(j, e->signal, &s, v))
		return;
	double target = isnan(e->target) ? ref_at(j, t_end(j)) : e->target;
	if (isnan(target)) {
		judge_set(v, VERDICT_ERROR, NAN, e->max, NAN);
		judge_say(v, "overshoot: no target and no reference at the end of the run");
		return;
	}
	int dir = 2; /* +1 from below, -1 from above, 0 from the target: either side */
	double peak = 0.0, peak_t = NAN, fail_t = NAN, start = NAN;
	for (size_t r = 0; r < j->t->n_rows; r++) {
		double x = sig_at(j, &s, r), t = row_t(j, r);
		if (isnan(x) || !in_window(t, e->from_s, e->to_s))
			continue;
		if (dir == 2) {
			start = x;
			dir = x < target ? 1 : x > target ? -1 : 0;
		}
		double exc = dir > 0 ? x - target : dir < 0 ? target - x : fabs(x - target);
		if (exc > peak) {
			peak = exc;
			peak_t = t;
		}
		if (!isnan(e->max) && exc > e->max && isnan(fail_t))
			fail_t = t;
	}
	char win[80];
	const char *w = judge_window_text(win, sizeof win, e->from_s, e->to_s);
	if (dir == 2) {
		judge_set(v, VERDICT_ERROR, NAN, e->max, NAN);
		judge_say(v, "overshoot: no row of %s %s", s.name, w);
		return;
	}
	char head[160];
	snprintf(head, sizeof head, "overshoot: %s beyond %g, coming from %g (%s), <= %g %s", s.name,
		 target, start, dir > 0 ? "below" : dir < 0 ? "above" : "the target", e->max, w);
	if (isnan(fail_t)) {
		judge_set(v, VERDICT_PASS, peak, e->max, NAN);
		if (isnan(peak_t))
			judge_say(v, "%s: none", head);
		else
			judge_say(v, "%s: %g at t=%g s", head, peak, peak_t);
	} else {
		judge_set(v, VERDICT_FAIL, peak, e->max, fail_t);
		judge_say(v, "%s: %g at t=%g s, first above at t=%g s", head, peak, peak_t, fail_t);
	}
}

/* ---- rms_error ---- */

static void judge_rms(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	struct sig s;
	if (!judge_need_rows(j, v) || !resolve(j, e->signal, &s, v))
		return;
	if (j->c->reference.n == 0 && s.kind != SIG_TRACK) {
		judge_set(v, VERDICT_ERROR, NAN, e->max, NAN);
		judge_say(v, "rms_error: the case has no reference");
		return;
	}
	double sum = 0.0;
	size_t n = 0;
	for (size_t r = 0; r < j->t->n_rows; r++) {
		double t = row_t(j, r);
		if (!in_window(t, e->from_s, e->to_s))
			continue;
		double err = s.kind == SIG_TRACK ? sig_at(j, &s, r) : ref_at(j, t) - sig_at(j, &s, r);
		if (isnan(err))
			continue;
		sum += err * err;
		n++;
	}
	char win[80], what[96];
	const char *w = judge_window_text(win, sizeof win, e->from_s, e->to_s);
	if (s.kind == SIG_TRACK)
		snprintf(what, sizeof what, "%s", SIG_TRACKING);
	else
		snprintf(what, sizeof what, "%s - %s", SIG_REFERENCE, s.name);
	if (n == 0) {
		judge_set(v, VERDICT_ERROR, NAN, e->max, NAN);
		judge_say(v, "rms_error: no row with %s %s", what, w);
		return;
	}
	double rms = sqrt(sum / (double)n);
	bool pass = isnan(e->max) || rms <= e->max;
	judge_set(v, pass ? VERDICT_PASS : VERDICT_FAIL, rms, e->max, NAN);
	judge_say(v, "rms_error: RMS of %s %s <= %g: %g over %zu rows", what, w, e->max, rms, n);
}

/* ---- never ---- */

enum never_bound { NB_ABS, NB_ABOVE, NB_BELOW };

static void judge_never(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	struct sig s;
	if (!judge_need_rows(j, v) || !resolve(j, e->signal, &s, v))
		return;
	if (isnan(e->above) && isnan(e->below) && isnan(e->abs_above)) {
		judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
		judge_say(v, "never: one of above, below, abs_above is needed");
		return;
	}
	double hi = -INFINITY, lo = INFINITY, ab = 0.0, fail_t = NAN, fail_x = NAN;
	enum never_bound broke = NB_ABS;
	size_t n = 0;
	for (size_t r = 0; r < j->t->n_rows; r++) {
		double x = sig_at(j, &s, r), t = row_t(j, r);
		if (isnan(x) || !in_window(t, e->from_s, e->to_s))
			continue;
		n++;
		hi = fmax(hi, x);
		lo = fmin(lo, x);
		ab = fmax(ab, fabs(x));
		if (!isnan(fail_t))
			continue;
		if (!isnan(e->abs_above) && fabs(x) > e->abs_above)
			broke = NB_ABS;
		else if (!isnan(e->above) && x > e->above)
			broke = NB_ABOVE;
		else if (!isnan(e->below) && x < e->below)
			broke = NB_BELOW;
		else
			continue;
		fail_t = t;
		fail_x = x;
	}
	char win[80], cond[160] = "";
	const char *w = judge_window_text(win, sizeof win, e->from_s, e->to_s);
	size_t used = 0;
	if (!isnan(e->above))
		used += (size_t)snprintf(cond + used, sizeof cond - used, "%s > %g", s.name, e->above);
	if (!isnan(e->below) && used < sizeof cond)
		used += (size_t)snprintf(cond + used, sizeof cond - used, "%s%s < %g",
					 used ? " or " : "", s.name, e->below);
	if (!isnan(e->abs_above) && used < sizeof cond)
		snprintf(cond + used, sizeof cond - used, "%s|%s| > %g", used ? " or " : "", s.name,
			 e->abs_above);
	if (n == 0) {
		judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
		judge_say(v, "never: %s %s: no row of %s", cond, w, s.name);
		return;
	}
	if (isnan(fail_t))
		broke = !isnan(e->abs_above) ? NB_ABS : !isnan(e->above) ? NB_ABOVE : NB_BELOW;
	double measured = broke == NB_ABS ? ab : broke == NB_ABOVE ? hi : lo;
	double bound = broke == NB_ABS ? e->abs_above : broke == NB_ABOVE ? e->above : e->below;
	const char *which = broke == NB_ABS ? "max |x|" : broke == NB_ABOVE ? "max" : "min";
	if (isnan(fail_t)) {
		judge_set(v, VERDICT_PASS, measured, bound, NAN);
		judge_say(v, "never: %s %s: not once (%s %g)", cond, w, which, measured);
	} else {
		judge_set(v, VERDICT_FAIL, measured, bound, fail_t);
		judge_say(v, "never: %s %s: %g at t=%g s (%s %g)", cond, w, fail_x, fail_t, which, measured);
	}
}

/* ---- value, peak ---- */

static void judge_value(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	struct sig s;
	if (!judge_need_rows(j, v) || !resolve(j, e->signal, &s, v))
		return;
	double at = isnan(e->at_s) ? t_end(j) : e->at_s;
	char rng[64];
	range_text(rng, sizeof rng, e->min, e->max);
	long rr = -1;
	for (size_t r = 0; r < j->t->n_rows && row_t(j, r) <= at + EPS_T; r++)
		rr = (long)r;
	if (rr < 0) {
		judge_set(v, VERDICT_ERROR, NAN, range_bound(NAN, e->min, e->max), NAN);
		judge_say(v, "value: %s at t=%g s %s: no row at or before it (the recording starts at t=%g s)",
		    s.name, at, rng, row_t(j, 0));
		return;
	}
	double x = sig_at(j, &s, (size_t)rr), tr = row_t(j, (size_t)rr);
	bool pass = in_range(x, e->min, e->max);
	judge_set(v, pass ? VERDICT_PASS : VERDICT_FAIL, x, range_bound(x, e->min, e->max), tr);
	judge_say(v, "value: %s at t=%g s %s: %g (row at t=%g s)", s.name, at, rng, x, tr);
}

static void judge_peak(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	struct sig s;
	if (!judge_need_rows(j, v) || !resolve(j, e->signal, &s, v))
		return;
	double peak = -INFINITY, peak_t = NAN, above_t = NAN;
	for (size_t r = 0; r < j->t->n_rows; r++) {
		double x = sig_at(j, &s, r), t = row_t(j, r);
		if (isnan(x) || !in_window(t, e->from_s, e->to_s))
			continue;
		if (e->abs)
			x = fabs(x);
		if (x > peak) {
			peak = x;
			peak_t = t;
		}
		if (!isnan(e->max) && x > e->max && isnan(above_t))
			above_t = t;
	}
	char win[80], rng[64], what[80];
	const char *w = judge_window_text(win, sizeof win, e->from_s, e->to_s);
	range_text(rng, sizeof rng, e->min, e->max);
	snprintf(what, sizeof what, e->abs ? "|%s|" : "%s", s.name);
	if (isnan(peak_t)) {
		judge_set(v, VERDICT_ERROR, NAN, range_bound(NAN, e->min, e->max), NAN);
		judge_say(v, "peak: max %s %s %s: no row", what, w, rng);
		return;
	}
	bool pass = in_range(peak, e->min, e->max);
	/* too high fails where it first went above; too low is not time-local */
	judge_set(v, pass ? VERDICT_PASS : VERDICT_FAIL, peak, range_bound(peak, e->min, e->max), above_t);
	judge_say(v, "peak: max %s %s %s: %g at t=%g s", what, w, rng, peak, peak_t);
}

/* ---- the case ---- */

static void judge_one(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	switch (e->kind) {
	case EXPECT_SETTLE:
		judge_settle(j, e, v);
		return;
	case EXPECT_OVERSHOOT:
		judge_overshoot(j, e, v);
		return;
	case EXPECT_RMS_ERROR:
		judge_rms(j, e, v);
		return;
	case EXPECT_NEVER:
		judge_never(j, e, v);
		return;
	case EXPECT_TRIP:
		judge_trip(j, e, v);
		return;
	case EXPECT_NO_TRIP:
		judge_no_trip(j, e, v);
		return;
	case EXPECT_NO_REJECTED:
		judge_no_rejected(j, v);
		return;
	case EXPECT_WATCHDOG:
		judge_watchdog(j, e, v);
		return;
	case EXPECT_VALUE:
		judge_value(j, e, v);
		return;
	case EXPECT_PEAK:
		judge_peak(j, e, v);
		return;
	case EXPECT_KIND_COUNT:
		break;
	}
	judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
	judge_say(v, "expectation kind %d unknown", (int)e->kind);
}

void expect_judge(const struct test_case *c, const struct run_facts *f, struct case_result *out)
{
	struct judge j = {.c = c, .f = f, .t = f->rec, .tcol = -1, .period_s = f->period_s};
	if (j.t != NULL) {
		j.tcol = pamhil_rec_column(j.t, "t_s");
		if (!(j.period_s > 0.0) && j.tcol >= 0 && j.t->n_rows >= 2)
			j.period_s = row_t(&j, 1) - row_t(&j, 0);
	}
	if (!(j.period_s > 0.0))
		j.period_s = 0.0;
	out->n_verdicts = 0;
	out->verdicts = c->n_expect ? calloc(c->n_expect, sizeof *out->verdicts) : NULL;
	if (c->n_expect && out->verdicts == NULL) {
		out->status = VERDICT_ERROR;
		snprintf(out->error, sizeof out->error, "out of memory for %zu verdicts", c->n_expect);
		return;
	}
	out->n_verdicts = c->n_expect;
	enum verdict_status st = VERDICT_PASS;
	for (size_t i = 0; i < c->n_expect; i++) {
		const struct expectation *e = &c->expect[i];
		struct verdict *v = &out->verdicts[i];
		v->kind = e->kind;
		snprintf(v->name, sizeof v->name, "%s",
			 e->name != NULL && e->name[0] ? e->name : expect_kind_name(e->kind));
		judge_one(&j, e, v);
		if (v->status == VERDICT_ERROR)
			st = VERDICT_ERROR;
		else if (v->status == VERDICT_FAIL && st == VERDICT_PASS)
			st = VERDICT_FAIL;
	}
	out->status = st;
}
