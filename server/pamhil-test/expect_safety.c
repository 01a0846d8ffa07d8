/* expect_safety.c - the safety expectations (trip, no_trip, no_rejected,
 * watchdog) on the recording's safety_state / safety_cause / faults /
 * last_valve_seq columns (docs/testing.md, "expect"; conventions:
 * expect.c). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "expect_judge.h"
#include "pam_safety.h"
#include "pamhil.h"
#include "pamhil_types.h"

/* ---- trip: when a fault applied ---- */

const char *expect_fault_kind_name(int32_t kind)
{
	switch (kind) {
	case pamhil_FAULT_LOAD_SEPARATION:
		return "separate";
	case pamhil_FAULT_LOAD_CHANGE:
		return "load";
	case pamhil_FAULT_SENSOR_BIAS:
		return "sensor-bias";
	case pamhil_FAULT_SENSOR_STUCK:
		return "sensor-stuck";
	case pamhil_FAULT_VALVE_STUCK:
		return "valve-stuck";
	case pamhil_FAULT_LEAK:
		return "leak";
	case pamhil_FAULT_CLEAR:
		return "clear";
#ifdef pamhil_FAULT_SENSOR_NOISE
	case pamhil_FAULT_SENSOR_NOISE:
		return "sensor-noise";
#endif
	default:
		return "fault";
	}
}

/* The row of the period in which fault f applied, or -1.
 *
 * server/core/hil_core.c applies a fault in the period that starts within
 * half a period of its `at` (fault_due), before that period's measurement;
 * the period's row (t_s = its end) is the first to show it. Every kind but
 * CLEAR sets its bit (1 << kind) in `faults`, separate and load included
 * (CLEAR keeps those two); a LEAK of area 0 clears its bit instead. So:
 * - a kind with a bit: the first row with t_s >= at that shows it (bit set,
 *   and for separate / load, load_kg at the fault's load) and in which it
 *   is new (bit or load different in the row before); when it is not new (a
 *   repeat of a fault already active), the row of the period it was due;
 * - CLEAR and LEAK 0 (nothing to see): the row of the period it was due,
 *   the first with t_s > at + period / 2. */
static long fault_row(const struct judge *j, const struct case_fault *f, int fcol, int lcol)
{
	const struct pamhil_rec_table *t = j->t;
	bool load_kind = f->kind == pamhil_FAULT_LOAD_SEPARATION || f->kind == pamhil_FAULT_LOAD_CHANGE;
	double load = f->kind == pamhil_FAULT_LOAD_SEPARATION ? 0.0 : f->value;
	bool visible = f->kind != pamhil_FAULT_CLEAR && f->kind >= 0 && f->kind < 32 &&
		       !(f->kind == pamhil_FAULT_LEAK && f->value == 0.0);
	uint32_t bit = visible ? 1u << f->kind : 0;
	double due_t = f->at_s + 0.5 * j->period_s;
	for (size_t r = 0; r < t->n_rows; r++) {
		double tr = row_t(j, r);
		if (tr < f->at_s - EPS_T)
			continue;
		if (!visible) {
			if (tr > due_t)
				return (long)r;
			continue;
		}
		double fb = pamhil_rec_at(t, r, fcol);
		if (isnan(fb) || !((uint32_t)fb & bit))
			continue;
		if (load_kind && !(fabs(pamhil_rec_at(t, r, lcol) - load) <= 1e-9))
			continue;
		bool fresh = r == 0;
		if (r > 0) {
			double pb = pamhil_rec_at(t, r - 1, fcol);
			fresh = isnan(pb) || !((uint32_t)pb & bit) ||
				(load_kind && !(fabs(pamhil_rec_at(t, r - 1, lcol) - load) <= 1e-9));
		}
		if (fresh || tr > due_t)
			return (long)r;
	}
	return -1;
}

static bool tripped(const struct judge *j, int scol, size_t r)
{
	return pamhil_rec_at(j->t, r, scol) == pamhil_SAFETY_TRIPPED;
}

/* The first row from r0 on that is tripped, or -1. */
static long first_trip(const struct judge *j, int scol, size_t r0)
{
	for (size_t r = r0; r < j->t->n_rows; r++)
		if (tripped(j, scol, r))
			return (long)r;
	return -1;
}

static const char *cause_at(const struct judge *j, int ccol, size_t r)
{
	double c = pamhil_rec_at(j->t, r, ccol);
	return isnan(c) ? "unknown" : pamhil_cause_name((int32_t)c);
}

void judge_trip(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	int scol, ccol, fcol, lcol;
	if (!judge_need_rows(j, v) || !judge_need_column(j, "safety_state", &scol, v) ||
	    !judge_need_column(j, "safety_cause", &ccol, v) || !judge_need_column(j, "faults", &fcol, v) ||
	    !judge_need_column(j, "load_kg", &lcol, v))
		return;
	int fi = e->fault_index < 0 ? 0 : e->fault_index;
	const char *want = pamhil_cause_name((int32_t)e->cause);
	if ((size_t)fi >= j->c->n_faults) {
		judge_set(v, VERDICT_ERROR, NAN, e->within_ms, NAN);
		judge_say(v, "trip: fault %d: the case has %zu faults", fi, j->c->n_faults);
		return;
	}
	const struct case_fault *f = &j->c->faults[fi];
	char head[128];
	snprintf(head, sizeof head, "trip: %s within %g ms of fault %d (%s at t=%g s)", want,
		 e->within_ms, fi, expect_fault_kind_name(f->kind), f->at_s);
	long ra = fault_row(j, f, fcol, lcol);
	if (ra < 0) {
		judge_set(v, VERDICT_FAIL, NAN, e->within_ms, f->at_s);
		judge_say(v, "%s: the fault never applied (the recording's faults column)", head);
		return;
	}
	double ta = row_t(j, (size_t)ra);
	if (ra > 0 && tripped(j, scol, (size_t)ra - 1)) {
		judge_set(v, VERDICT_FAIL, NAN, e->within_ms, ta);
		judge_say(v, "%s: already tripped (%s) when it applied at t=%g s", head,
		    cause_at(j, ccol, (size_t)ra - 1), ta);
		return;
	}
	long rt = first_trip(j, scol, (size_t)ra);
	double late_t = isnan(e->within_ms) ? NAN : ta + e->within_ms * 1e-3;
	if (rt < 0) {
		judge_set(v, VERDICT_FAIL, NAN, e->within_ms, late_t);
		judge_say(v, "%s: applied at t=%g s, no trip after it (the recording ends at t=%g s)", head,
		    ta, t_end(j));
		return;
	}
	double tt = row_t(j, (size_t)rt), delay = (tt - ta) * 1e3;
	double got = pamhil_rec_at(j->t, (size_t)rt, ccol);
	if (got != e->cause) {
		judge_set(v, VERDICT_FAIL, delay, e->within_ms, tt);
		judge_say(v, "%s: applied at t=%g s, tripped by %s at t=%g s", head, ta,
		    cause_at(j, ccol, (size_t)rt), tt);
		return;
	}
	bool pass = isnan(e->within_ms) || delay <= e->within_ms + EPS_MS;
	judge_set(v, pass ? VERDICT_PASS : VERDICT_FAIL, delay, e->within_ms, late_t);
	judge_say(v, "%s: applied at t=%g s, tripped at t=%g s, after %g ms", head, ta, tt, delay);
}

/* ---- no_trip ---- */

void judge_no_trip(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	int scol, ccol;
	if (!judge_need_rows(j, v) || !judge_need_column(j, "safety_state", &scol, v) ||
	    !judge_need_column(j, "safety_cause", &ccol, v))
		return;
	char win[80];
	const char *w = judge_window_text(win, sizeof win, e->from_s, e->to_s);
	size_t n = 0;
	for (size_t r = 0; r < j->t->n_rows; r++) {
		double t = row_t(j, r);
		if (!in_window(t, e->from_s, e->to_s) || isnan(pamhil_rec_at(j->t, r, scol)))
			continue;
		n++;
		if (pamhil_rec_at(j->t, r, scol) != pamhil_SAFETY_NORMAL) {
			judge_set(v, VERDICT_FAIL, NAN, NAN, t);
			judge_say(v, "no_trip %s: tripped (%s) at t=%g s", w, cause_at(j, ccol, r), t);
			return;
		}
	}
	if (n == 0) {
		judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
		judge_say(v, "no_trip %s: no row", w);
		return;
	}
	judge_set(v, VERDICT_PASS, NAN, NAN, NAN);
	judge_say(v, "no_trip %s: normal at every row (%zu)", w, n);
}

/* ---- no_rejected ---- */

void judge_no_rejected(const struct judge *j, struct verdict *v)
{
	if (!j->f->have_status) {
		judge_set(v, VERDICT_ERROR, NAN, 0.0, NAN);
		judge_say(v, "no_rejected: no ServerStatus was seen");
		return;
	}
	double n = (double)j->f->rejected;
	judge_set(v, n == 0 ? VERDICT_PASS : VERDICT_FAIL, n, 0.0, NAN);
	judge_say(v, "no_rejected: %.0f inputs rejected (unknown_rig excepted)", n);
}

/* ---- watchdog ----
 *
 * The watchdog counts from the last command the server applied, which may
 * come a few periods after the runner's kill (in flight, or sent before the
 * signal landed): so the last command is the last row, before the trip,
 * whose last_valve_seq changed, not the last one before controller.stop_at.
 * The trip is the first one at or after the stop; one already in force at
 * the stop fails (the watchdog cannot be told from it). */
/* Whether last_valve_seq differs from the row before: exactly (a
 * controller's sequence numbers are beyond 2^53 when they start at a random
 * base, and their doubles would be equal) */
static bool seq_changed(const struct judge *j, int qcol, size_t r)
{
	uint64_t a, b;
	if (pamhil_rec_u64(j->t, r, qcol, &a) && pamhil_rec_u64(j->t, r - 1, qcol, &b))
		return a != b;
	return pamhil_rec_at(j->t, r, qcol) != pamhil_rec_at(j->t, r - 1, qcol);
}

/* The last row at or before `last` in which a command applied (its
 * last_valve_seq changed; row 0 if one had applied before the recording
 * began), or -1: none ever did. */
static long last_command(const struct judge *j, int qcol, size_t last)
{
	for (size_t r = last; r > 0; r--)
		if (seq_changed(j, qcol, r))
			return (long)r;
	return pamhil_rec_at(j->t, 0, qcol) > 0.0 ? 0 : -1;
}

void judge_watchdog(const struct judge *j, const struct expectation *e, struct verdict *v)
{
	int scol, ccol, qcol;
	if (!judge_need_rows(j, v) || !judge_need_column(j, "safety_state", &scol, v) ||
	    !judge_need_column(j, "safety_cause", &ccol, v) || !judge_need_column(j, "last_valve_seq", &qcol, v))
		return;
	double stop = isfinite(j->f->controller_stopped_s) ? j->f->controller_stopped_s
							   : j->c->controller.stop_at_s;
	double slack = isnan(e->slack_ms) ? j->period_s * 1e3 : e->slack_ms;
	double bound = j->f->watchdog_timeout_s * 1e3 + slack;
	if (!isfinite(stop)) {
		judge_set(v, VERDICT_ERROR, NAN, bound, NAN);
		judge_say(v, "watchdog: the controller was not stopped (controller.stop_at)");
		return;
	}
	if (!(j->f->watchdog_timeout_s > 0.0)) {
		judge_set(v, VERDICT_ERROR, NAN, bound, NAN);
		judge_say(v, "watchdog: no watchdog_timeout_s > 0");
		return;
	}
	char head[128];
	snprintf(head, sizeof head, "watchdog: trip within %g + %g ms of the last command after the stop at t=%g s",
		 j->f->watchdog_timeout_s * 1e3, slack, stop);
	size_t n = j->t->n_rows, r0 = 0;
	while (r0 < n && row_t(j, r0) < stop - EPS_T)
		r0++;
	if (r0 == n) {
		judge_set(v, VERDICT_ERROR, NAN, bound, NAN);
		judge_say(v, "%s: the recording ends at t=%g s", head, t_end(j));
		return;
	}
	if (r0 > 0 && tripped(j, scol, r0 - 1)) {
		judge_set(v, VERDICT_FAIL, NAN, bound, row_t(j, r0));
		judge_say(v, "%s: already tripped (%s) at the stop", head, cause_at(j, ccol, r0 - 1));
		return;
	}
	long rt = first_trip(j, scol, r0);
	long rc = last_command(j, qcol, rt >= 0 ? (size_t)rt : n - 1);
	if (rc < 0) {
		judge_set(v, VERDICT_FAIL, NAN, bound, NAN);
		judge_say(v, "%s: no command was ever applied (the watchdog was not armed)", head);
		return;
	}
	double tc = row_t(j, (size_t)rc), late_t = tc + bound * 1e-3;
	if (rt < 0) {
		judge_set(v, VERDICT_FAIL, NAN, bound, late_t);
		judge_say(v, "%s: last command at t=%g s, no trip (the recording ends at t=%g s)", head, tc,
		    t_end(j));
		return;
	}
	double tt = row_t(j, (size_t)rt), delay = (tt - tc) * 1e3;
	if (pamhil_rec_at(j->t, (size_t)rt, ccol) != pamhil_CAUSE_WATCHDOG) {
		judge_set(v, VERDICT_FAIL, delay, bound, tt);
		judge_say(v, "%s: last command at t=%g s, tripped by %s at t=%g s", head, tc,
		    cause_at(j, ccol, (size_t)rt), tt);
		return;
	}
	bool pass = delay <= bound + EPS_MS;
	judge_set(v, pass ? VERDICT_PASS : VERDICT_FAIL, delay, bound, late_t);
	judge_say(v, "%s: last command at t=%g s, tripped at t=%g s, after %g ms", head, tc, tt, delay);
}

