/* test_expect.c - expect_judge on synthetic recordings: for every kind a
 * pass, a failure (with the right first failing time, measured value and
 * bound) and an error (an unknown signal, or nothing to judge); the fault
 * apply period from the faults / load_kg columns; the case's status. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "expect.h"
#include "pamhil.h"

#define DT 1e-3
#define TOL_T 1e-9

/* ---- a synthetic recording: every row at t = (r + 1) DT ---- */

enum col { C_T, C_ARM, C_VEL, C_LOAD, C_STATE, C_CAUSE, C_SEQ, C_FAULTS, C_N };
static char *names[C_N] = {"t_s", "arm_position_m", "arm_velocity_m_s", "load_kg",
			   "safety_state", "safety_cause", "last_valve_seq", "faults"};

static struct pamhil_rec_table rec(size_t n)
{
	struct pamhil_rec_table t = {.n_rows = n, .n_cols = C_N, .names = names};
	t.data = calloc(n * C_N, sizeof(double));
	assert_non_null(t.data);
	for (size_t r = 0; r < n; r++) {
		t.data[r * C_N + C_T] = (double)(r + 1) / 1000.0;
		t.data[r * C_N + C_LOAD] = 30.0;
		t.data[r * C_N + C_SEQ] = (double)(r + 1); /* a command every period */
	}
	return t;
}

static double *cell(struct pamhil_rec_table *t, size_t r, enum col c)
{
	return &t->data[r * C_N + c];
}

static double tt(const struct pamhil_rec_table *t, size_t r)
{
	return t->data[r * C_N + C_T];
}

/* the row whose t is t_s */
static size_t row(double t_s)
{
	return (size_t)lround(t_s / DT) - 1;
}

/* from row r on, every cell of column c is v */
static void from(struct pamhil_rec_table *t, double t_s, enum col c, double v)
{
	for (size_t r = row(t_s); r < t->n_rows; r++)
		*cell(t, r, c) = v;
}

static void trip_at(struct pamhil_rec_table *t, double t_s, int cause)
{
	from(t, t_s, C_STATE, pamhil_SAFETY_TRIPPED);
	from(t, t_s, C_CAUSE, cause);
}

/* ---- a case with one expectation ---- */

static struct expectation ex(enum expect_kind k)
{
	return (struct expectation){
		.kind = k, .value = NAN, .tolerance = NAN, .by_s = NAN, .target = NAN, .max = NAN,
		.min = NAN, .from_s = NAN, .to_s = NAN, .above = NAN, .below = NAN,
		.abs_above = NAN, .cause = 0, .fault_index = -1, .within_ms = NAN, .slack_ms = NAN,
		.at_s = NAN,
	};
}

static struct profile_segment ref_seg = {.kind = PROFILE_HOLD, .at_s = 0.0, .value = 0.8};

static struct test_case tc(struct expectation *e, size_t n)
{
	return (struct test_case){
		.suite = "s", .name = "c", .duration_s = 6.0, .rate_hz = 1000.0,
		.controller = {.stop_at_s = NAN},
		.reference = {1, &ref_seg},
		.n_expect = n, .expect = e,
	};
}

static struct run_facts facts(const struct pamhil_rec_table *t)
{
	return (struct run_facts){.rec = t, .have_status = true, .rejected = 0,
				  .controller_stopped_s = NAN, .watchdog_timeout_s = 0.1,
				  .period_s = DT};
}

/* judges one expectation, returns its verdict (in a static copy) */
static struct verdict judge1(const struct test_case *c, const struct run_facts *f)
{
	struct case_result r;
	memset(&r, 0, sizeof r);
	expect_judge(c, f, &r);
	assert_int_equal(r.n_verdicts, c->n_expect);
	struct verdict v = r.verdicts[0];
	case_result_free(&r);
	print_message("    %-5s %s\n", verdict_status_name(v.status), v.message);
	return v;
}

static struct verdict judge(struct expectation e, const struct pamhil_rec_table *t)
{
	struct test_case c = tc(&e, 1);
	struct run_facts f = facts(t);
	return judge1(&c, &f);
}

#define assert_time(a, b) assert_float_equal((a), (b), TOL_T)

static void assert_status(const struct verdict *v, enum verdict_status st)
{
	if (v->status != st)
		fail_msg("status %s, want %s: %s", verdict_status_name(v->status),
			 verdict_status_name(st), v->message);
}

static void assert_prefix(const char *s, const char *prefix)
{
	if (strncmp(s, prefix, strlen(prefix)) != 0)
		fail_msg("\"%s\" does not start with \"%s\"", s, prefix);
}

/* ---- settle ---- */

static struct pamhil_rec_table step_response(void)
{
	struct pamhil_rec_table t = rec(6000);
	for (size_t r = 0; r < t.n_rows; r++)
		*cell(&t, r, C_ARM) = 0.8 * (1.0 - exp(-tt(&t, r) / 0.3));
	return t;
}

static void test_settle(void **state)
{
	(void)state;
	struct pamhil_rec_table t = step_response();
	struct expectation e = ex(EXPECT_SETTLE);
	e.value = 0.8;
	e.tolerance = 0.01;
	e.by_s = 2.0;
	struct verdict v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	/* within 0.01 once exp(-t / 0.3) <= 0.0125: t >= 0.3 ln 80 = 1.3146 */
	assert_time(v.measured, 1.315);
	assert_true(v.bound == 2.0);
	assert_true(isnan(v.first_fail_s));
	assert_string_equal(v.name, "settle");
	assert_int_equal(v.kind, EXPECT_SETTLE);

	/* the value defaults to the reference at the end (0.8) */
	e.value = NAN;
	v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_prefix(v.message, "settle: |arm_position_m - 0.8| <= 0.01 from t=2 s: within from t=1.315 s");

	/* a kick at 2.35 s */
	*cell(&t, row(2.35), C_ARM) = 0.8 + 0.0123;
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 2.35);
	assert_time(v.measured, 2.351); /* within again from the next row */
	assert_prefix(v.message, "settle: |arm_position_m - 0.8| <= 0.01 from t=2 s: exceeded 0.0123 at t=2.35 s");

	/* never settles: the end is out of the band */
	from(&t, 5.0, C_ARM, 0.7);
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 2.35);
	assert_true(isnan(v.measured));

	/* a window past the recording's end: nothing to judge */
	e.by_s = 7.0;
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);

	e.by_s = 2.0;
	e.signal = "arm_positon_m";
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	assert_non_null(strstr(v.message, "unknown signal \"arm_positon_m\""));
	free(t.data);
}

/* ---- overshoot ---- */

static void test_overshoot(void **state)
{
	(void)state;
	/* a rise to 0.86 at 1 s, back to 0.8 by 1.5 s */
	struct pamhil_rec_table t = rec(3000);
	for (size_t r = 0; r < t.n_rows; r++) {
		double s = tt(&t, r);
		*cell(&t, r, C_ARM) = s <= 1.0 ? 0.86 * s : s <= 1.5 ? 0.86 - 0.12 * (s - 1.0) : 0.8;
	}
	struct expectation e = ex(EXPECT_OVERSHOOT);
	e.max = 0.07;
	struct verdict v = judge(e, &t); /* target: the reference at the end, 0.8 */
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 0.06, 1e-12);
	assert_true(v.bound == 0.07);
	e.max = 0.05;
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_float_equal(v.measured, 0.06, 1e-12);
	/* first above 0.85: 0.86 t > 0.85 */
	assert_time(v.first_fail_s, ceil(0.85 / 0.86 * 1000.0 + 1e-9) / 1000.0);
	/* from above: the excursion is below the target */
	for (size_t r = 0; r < t.n_rows; r++)
		*cell(&t, r, C_ARM) = 1.6 - *cell(&t, r, C_ARM);
	e.target = 0.8;
	e.max = 0.07;
	v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 0.06, 1e-12);
	assert_non_null(strstr(v.message, "(above)"));
	/* no excursion at all: 0 */
	for (size_t r = 0; r < t.n_rows; r++)
		*cell(&t, r, C_ARM) = 0.5;
	v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_true(v.measured == 0.0);
	/* a window that holds no row */
	e.from_s = 10.0;
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	e.from_s = NAN;
	e.signal = "nope";
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);
}

/* ---- rms_error ---- */

static void test_rms(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(4000);
	for (size_t r = 0; r < t.n_rows; r++)
		*cell(&t, r, C_ARM) = 0.8 + 0.01 * sin(2.0 * M_PI * 5.0 * tt(&t, r));
	struct expectation e = ex(EXPECT_RMS_ERROR);
	e.max = 0.0075;
	e.from_s = 1.0;
	e.to_s = 3.0; /* 2001 rows, 10 whole periods (and one row) */
	struct verdict v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 0.01 / sqrt(2.0), 1e-5);
	assert_non_null(strstr(v.message, "over 2001 rows"));
	e.max = 0.007;
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_true(isnan(v.first_fail_s)); /* not time-local */
	assert_true(v.bound == 0.007);
	/* tracking_error_m as the signal: the same RMS */
	e.signal = "tracking_error_m";
	v = judge(e, &t);
	assert_float_equal(v.measured, 0.01 / sqrt(2.0), 1e-5);
	/* no reference: an error */
	struct test_case c = tc(&e, 1);
	c.reference.n = 0;
	e.signal = NULL;
	struct run_facts f = facts(&t);
	v = judge1(&c, &f);
	assert_status(&v, VERDICT_ERROR);
	e.signal = "bogus";
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);
}

/* ---- never ---- */

static void test_never(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(6000);
	for (size_t r = 0; r < t.n_rows; r++)
		*cell(&t, r, C_VEL) = sin(tt(&t, r)); /* in [-1, 1] */
	*cell(&t, row(3.2), C_VEL) = -2.7;
	*cell(&t, row(4.0), C_VEL) = 2.9;
	struct expectation e = ex(EXPECT_NEVER);
	e.signal = "arm_velocity_m_s";
	e.abs_above = 3.0;
	struct verdict v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 2.9, 1e-12);
	e.abs_above = 2.5;
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.2);
	assert_float_equal(v.measured, 2.9, 1e-12); /* the extreme |x| */
	assert_true(v.bound == 2.5);
	/* above only: the -2.7 does not count */
	e.abs_above = NAN;
	e.above = 2.5;
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 4.0);
	/* below, in a window that leaves out the dip */
	e.above = NAN;
	e.below = -1.5;
	e.from_s = 3.3;
	v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	e.from_s = 3.2; /* inclusive */
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.2);
	assert_float_equal(v.measured, -2.7, 1e-12);
	/* nothing to check */
	e.below = NAN;
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	e.below = -1.5;
	e.signal = "arm_velocity";
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);
}

/* ---- trip ---- */

static struct verdict judge_faults(struct expectation e, const struct pamhil_rec_table *t,
				   struct case_fault *faults, size_t n_faults)
{
	struct test_case c = tc(&e, 1);
	c.faults = faults;
	c.n_faults = n_faults;
	struct run_facts f = facts(t);
	return judge1(&c, &f);
}

static void test_trip_separation(void **state)
{
	(void)state;
	/* hil_core: the separation due at 3.0 applies in the period that starts
	 * at 3.0 (row t=3.001: bit 0 and load 0), the monitors see it one period
	 * later (row t=3.002) */
	struct pamhil_rec_table t = rec(6000);
	from(&t, 3.001, C_FAULTS, 1u << pamhil_FAULT_LOAD_SEPARATION);
	from(&t, 3.001, C_LOAD, 0.0);
	trip_at(&t, 3.002, pamhil_CAUSE_LOAD_SEPARATION);
	struct case_fault sep = {.kind = pamhil_FAULT_LOAD_SEPARATION, .at_s = 3.0};
	struct expectation e = ex(EXPECT_TRIP);
	e.cause = pamhil_CAUSE_LOAD_SEPARATION;
	e.within_ms = 1.0;
	struct verdict v = judge_faults(e, &t, &sep, 1);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 1.0, 1e-9);
	assert_true(v.bound == 1.0);
	e.within_ms = 0.5;
	v = judge_faults(e, &t, &sep, 1);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.0015);
	/* the wrong cause */
	e.within_ms = 1.0;
	e.cause = pamhil_CAUSE_OVERSPEED;
	v = judge_faults(e, &t, &sep, 1);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.002);
	assert_non_null(strstr(v.message, "tripped by load_separation"));
	/* no such fault */
	e.cause = pamhil_CAUSE_LOAD_SEPARATION;
	e.fault_index = 1;
	v = judge_faults(e, &t, &sep, 1);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);

	/* the fault never applied (no bit in the recording) */
	t = rec(6000);
	e.fault_index = 0;
	trip_at(&t, 3.002, pamhil_CAUSE_LOAD_SEPARATION);
	v = judge_faults(e, &t, &sep, 1);
	assert_status(&v, VERDICT_FAIL);
	assert_non_null(strstr(v.message, "never applied"));
	free(t.data);

	/* applied, no trip */
	t = rec(6000);
	from(&t, 3.001, C_FAULTS, 1u << pamhil_FAULT_LOAD_SEPARATION);
	from(&t, 3.001, C_LOAD, 0.0);
	v = judge_faults(e, &t, &sep, 1);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.002);
	/* already tripped before it applied */
	trip_at(&t, 1.0, pamhil_CAUSE_OVERSPEED);
	v = judge_faults(e, &t, &sep, 1);
	assert_status(&v, VERDICT_FAIL);
	assert_non_null(strstr(v.message, "already tripped (overspeed)"));
	free(t.data);
}

/* A second fault of a kind already active: a load change after a load
 * change is found by its load; a second sensor bias by its due period. */
static void test_trip_repeated_kinds(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(6000);
	from(&t, 2.001, C_FAULTS, 1u << pamhil_FAULT_LOAD_CHANGE);
	from(&t, 2.001, C_LOAD, 35.0);
	from(&t, 3.001, C_LOAD, 5.0);
	trip_at(&t, 3.004, pamhil_CAUSE_LOAD_SEPARATION);
	struct case_fault f[] = {{.kind = pamhil_FAULT_LOAD_CHANGE, .at_s = 2.0, .value = 35.0},
				 {.kind = pamhil_FAULT_LOAD_CHANGE, .at_s = 3.0, .value = 5.0}};
	struct expectation e = ex(EXPECT_TRIP);
	e.cause = pamhil_CAUSE_LOAD_SEPARATION;
	e.within_ms = 5.0;
	e.fault_index = 1;
	struct verdict v = judge_faults(e, &t, f, 2);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 3.0, 1e-9);
	free(t.data);

	t = rec(6000);
	from(&t, 2.001, C_FAULTS, 1u << pamhil_FAULT_SENSOR_BIAS);
	trip_at(&t, 3.003, pamhil_CAUSE_POSITION_LIMIT);
	struct case_fault b[] = {{.kind = pamhil_FAULT_SENSOR_BIAS, .at_s = 2.0, .value = 0.001},
				 {.kind = pamhil_FAULT_SENSOR_BIAS, .at_s = 3.0, .value = 0.1}};
	e.cause = pamhil_CAUSE_POSITION_LIMIT;
	v = judge_faults(e, &t, b, 2);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 2.0, 1e-9); /* from the row t=3.001 */
	/* a clear shows no bit: its due period */
	struct case_fault cl = {.kind = pamhil_FAULT_CLEAR, .at_s = 3.0};
	e.fault_index = 0;
	v = judge_faults(e, &t, &cl, 1);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 2.0, 1e-9);
	free(t.data);
}

/* ---- no_trip ---- */

static void test_no_trip(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(6000);
	struct expectation e = ex(EXPECT_NO_TRIP);
	struct verdict v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	trip_at(&t, 3.002, pamhil_CAUSE_OVERSPEED);
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.002);
	assert_true(isnan(v.measured));
	assert_non_null(strstr(v.message, "overspeed"));
	e.to_s = 3.0;
	v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	e.from_s = 7.0;
	e.to_s = NAN;
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);
	/* a recording without the column */
	struct pamhil_rec_table u = rec(10);
	u.names[C_STATE] = "not_safety_state";
	e.from_s = NAN;
	v = judge(e, &u);
	u.names[C_STATE] = "safety_state";
	assert_status(&v, VERDICT_ERROR);
	assert_non_null(strstr(v.message, "no safety_state column"));
	free(u.data);
}

/* ---- no_rejected ---- */

static void test_no_rejected(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(10);
	struct expectation e = ex(EXPECT_NO_REJECTED);
	struct test_case c = tc(&e, 1);
	struct run_facts f = facts(&t);
	struct verdict v = judge1(&c, &f);
	assert_status(&v, VERDICT_PASS);
	assert_true(v.measured == 0.0);
	f.rejected = 3;
	v = judge1(&c, &f);
	assert_status(&v, VERDICT_FAIL);
	assert_true(v.measured == 3.0);
	assert_true(v.bound == 0.0);
	f.have_status = false;
	v = judge1(&c, &f);
	assert_status(&v, VERDICT_ERROR);
	/* needs no recording */
	f.have_status = true;
	f.rejected = 0;
	f.rec = NULL;
	v = judge1(&c, &f);
	assert_status(&v, VERDICT_PASS);
	free(t.data);
}

/* ---- watchdog ---- */

/* The controller killed at 3.0; its commands still applied up to row
 * t=3.002 (in flight); the watchdog (0.1 s) trips at `trip` with `cause`. */
static struct pamhil_rec_table watchdog_rec(double trip, int cause)
{
	struct pamhil_rec_table t = rec(6000);
	from(&t, 3.002, C_SEQ, *cell(&t, row(3.002), C_SEQ));
	if (trip > 0)
		trip_at(&t, trip, cause);
	return t;
}

static struct verdict judge_watchdog(struct expectation e, const struct pamhil_rec_table *t,
				     double stopped)
{
	struct test_case c = tc(&e, 1);
	c.controller.stop_at_s = 3.0;
	struct run_facts f = facts(t);
	f.controller_stopped_s = stopped;
	return judge1(&c, &f);
}

static void test_watchdog(void **state)
{
	(void)state;
	struct expectation e = ex(EXPECT_WATCHDOG);
	/* timeout 100 ms + one period of slack, from the last command's row */
	struct pamhil_rec_table t = watchdog_rec(3.103, pamhil_CAUSE_WATCHDOG);
	struct verdict v = judge_watchdog(e, &t, 3.0);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 101.0, 1e-6);
	assert_float_equal(v.bound, 101.0, 1e-9);
	/* the runner's stop time missing: the case's stop_at */
	v = judge_watchdog(e, &t, NAN);
	assert_status(&v, VERDICT_PASS);
	free(t.data);

	t = watchdog_rec(3.105, pamhil_CAUSE_WATCHDOG);
	v = judge_watchdog(e, &t, 3.0);
	assert_status(&v, VERDICT_FAIL);
	assert_float_equal(v.measured, 103.0, 1e-6);
	assert_time(v.first_fail_s, 3.103);
	e.slack_ms = 5.0;
	v = judge_watchdog(e, &t, 3.0);
	assert_status(&v, VERDICT_PASS);
	free(t.data);

	e.slack_ms = NAN;
	t = watchdog_rec(3.05, pamhil_CAUSE_OVERSPEED);
	v = judge_watchdog(e, &t, 3.0);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.05);
	assert_non_null(strstr(v.message, "tripped by overspeed"));
	free(t.data);

	t = watchdog_rec(-1, 0);
	v = judge_watchdog(e, &t, 3.0);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.103);
	assert_non_null(strstr(v.message, "no trip"));
	free(t.data);

	t = watchdog_rec(2.5, pamhil_CAUSE_WATCHDOG); /* tripped before the stop */
	v = judge_watchdog(e, &t, 3.0);
	assert_status(&v, VERDICT_FAIL);
	assert_non_null(strstr(v.message, "already tripped"));
	free(t.data);

	/* no stop at all: nothing to judge */
	t = watchdog_rec(3.103, pamhil_CAUSE_WATCHDOG);
	struct test_case c = tc(&e, 1);
	struct run_facts f = facts(&t);
	v = judge1(&c, &f);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);
}

/* A real controller's sequence numbers start at a random 64-bit base:
 * consecutive ones are the same double, the exact column tells them apart. */
static void test_watchdog_big_seq(void **state)
{
	(void)state;
	struct pamhil_rec_table t = watchdog_rec(3.103, pamhil_CAUSE_WATCHDOG);
	uint64_t *seq = calloc(t.n_rows, sizeof *seq);
	uint64_t *cols[C_N] = {0};
	cols[C_SEQ] = seq;
	t.exact = cols;
	uint64_t base = UINT64_C(1797468681197821412);
	for (size_t r = 0; r < t.n_rows; r++) {
		seq[r] = base + (r < row(3.002) ? r : row(3.002));
		*cell(&t, r, C_SEQ) = (double)seq[r];
	}
	assert_true((double)(base + 1) == (double)base); /* what the doubles lose */
	struct expectation e = ex(EXPECT_WATCHDOG);
	struct verdict v = judge_watchdog(e, &t, 3.0);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 101.0, 1e-6);
	free(seq);
	free(t.data);
}

/* ---- value, peak ---- */

static void test_value(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(6000);
	from(&t, 3.001, C_LOAD, 35.0);
	struct expectation e = ex(EXPECT_VALUE);
	e.signal = "load_kg";
	e.at_s = 3.5;
	e.min = 34.9;
	e.max = 35.1;
	struct verdict v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_true(v.measured == 35.0);
	e.at_s = 3.0005; /* the last row at or before it: t=3.0 */
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_true(v.measured == 30.0);
	assert_true(v.bound == 34.9);
	assert_time(v.first_fail_s, 3.0);
	e.at_s = 0.0005;
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	/* the reference as a signal */
	e.signal = "reference_position_m";
	e.at_s = 2.0;
	e.min = 0.8;
	e.max = 0.8;
	v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	e.signal = "load";
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);
}

static void test_peak(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(6000);
	*cell(&t, row(3.4), C_VEL) = -2.8;
	*cell(&t, row(4.5), C_VEL) = 5.0; /* outside the window */
	struct expectation e = ex(EXPECT_PEAK);
	e.signal = "arm_velocity_m_s";
	e.abs = true;
	e.from_s = 3.0;
	e.to_s = 4.0;
	e.max = 3.0;
	struct verdict v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_float_equal(v.measured, 2.8, 1e-12);
	assert_true(v.bound == 3.0);
	e.max = 2.5;
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_time(v.first_fail_s, 3.4);
	e.max = NAN;
	e.min = 2.9; /* too low: not time-local */
	v = judge(e, &t);
	assert_status(&v, VERDICT_FAIL);
	assert_true(isnan(v.first_fail_s));
	assert_true(v.bound == 2.9);
	e.abs = false; /* the signed maximum is 0 */
	e.min = NAN;
	e.max = 1.0;
	v = judge(e, &t);
	assert_status(&v, VERDICT_PASS);
	assert_true(v.measured == 0.0);
	e.from_s = 9.0;
	e.to_s = 10.0;
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	e.signal = "velocity";
	v = judge(e, &t);
	assert_status(&v, VERDICT_ERROR);
	free(t.data);
}

/* ---- the case ---- */

static void test_case_status_and_names(void **state)
{
	(void)state;
	struct pamhil_rec_table t = rec(100);
	struct expectation e[3] = {ex(EXPECT_NO_TRIP), ex(EXPECT_VALUE), ex(EXPECT_PEAK)};
	e[0].name = "holds";
	e[1].at_s = 0.05;
	e[1].max = -1.0; /* arm at 0: fails */
	e[2].signal = "nonexistent";
	struct test_case c = tc(e, 2);
	struct run_facts f = facts(&t);
	struct case_result r;
	memset(&r, 0, sizeof r);
	expect_judge(&c, &f, &r);
	assert_int_equal(r.status, VERDICT_FAIL);
	assert_string_equal(r.verdicts[0].name, "holds");
	assert_string_equal(r.verdicts[1].name, "value");
	case_result_free(&r);
	c.n_expect = 3; /* an error outweighs a failure */
	expect_judge(&c, &f, &r);
	assert_int_equal(r.status, VERDICT_ERROR);
	case_result_free(&r);
	c.n_expect = 1;
	expect_judge(&c, &f, &r);
	assert_int_equal(r.status, VERDICT_PASS);
	case_result_free(&r);
	/* no recording: every kind that needs one is an error */
	f.rec = NULL;
	expect_judge(&c, &f, &r);
	assert_int_equal(r.status, VERDICT_ERROR);
	assert_non_null(strstr(r.verdicts[0].message, "no recording"));
	case_result_free(&r);
	c.n_expect = 0;
	f.rec = &t;
	expect_judge(&c, &f, &r);
	assert_int_equal(r.status, VERDICT_PASS);
	assert_int_equal(r.n_verdicts, 0);
	case_result_free(&r);
	free(t.data);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_settle),
		cmocka_unit_test(test_overshoot),
		cmocka_unit_test(test_rms),
		cmocka_unit_test(test_never),
		cmocka_unit_test(test_trip_separation),
		cmocka_unit_test(test_trip_repeated_kinds),
		cmocka_unit_test(test_no_trip),
		cmocka_unit_test(test_no_rejected),
		cmocka_unit_test(test_watchdog),
		cmocka_unit_test(test_watchdog_big_seq),
		cmocka_unit_test(test_value),
		cmocka_unit_test(test_peak),
		cmocka_unit_test(test_case_status_and_names),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
