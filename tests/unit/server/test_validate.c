/* test_validate.c - every kind of bad DDS sample is rejected with its cause
 * and a message naming the field and the bound; good ones pass; the
 * per-writer sequence tracker refuses repeats and reordering but lets a
 * restarted writer start again. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "pamhil_topics.h"
#include "validate.h"

static struct validate_limits lim;
static struct validate_result res;

static int setup(void **state)
{
	(void)state;
	validate_limits_default(&lim);
	lim.rig_id = 7;
	return 0;
}

#define REJECTS(call, want_cause, fragment)                                            \
	do {                                                                           \
		assert_false(call);                                                    \
		assert_int_equal(res.cause, (want_cause));                             \
		if (strstr(res.msg, (fragment)) == NULL)                               \
			fail_msg("message '%s' lacks '%s'", res.msg, (fragment));       \
	} while (0)

static void test_valve(void **state)
{
	(void)state;
	pamhil_ValveCommand v = {.rig_id = 7, .seq = 1, .mode = pamhil_VALVE_PROPORTIONAL, .u = 0.5};
	assert_true(validate_valve_command(&v, &lim, &res));
	assert_int_equal(res.cause, -1);
	v.u = 1.5;
	REJECTS(validate_valve_command(&v, &lim, &res), pamhil_REJECT_U_RANGE, "[-1, 1]");
	v.u = NAN;
	REJECTS(validate_valve_command(&v, &lim, &res), pamhil_REJECT_NOT_FINITE, "ValveCommand.u");
	v.u = INFINITY;
	REJECTS(validate_valve_command(&v, &lim, &res), pamhil_REJECT_NOT_FINITE, "ValveCommand.u");
	v.u = 0;
	v.mode = 4;
	REJECTS(validate_valve_command(&v, &lim, &res), pamhil_REJECT_MODE_RANGE, "ValveCommand.mode = 4");
	v.mode = -1;
	REJECTS(validate_valve_command(&v, &lim, &res), pamhil_REJECT_MODE_RANGE, "0..3");
	v.mode = pamhil_VALVE_FILL;
	v.rig_id = 8;
	REJECTS(validate_valve_command(&v, &lim, &res), pamhil_REJECT_UNKNOWN_RIG, "rig 7");
}

static void test_operator(void **state)
{
	(void)state;
	pamhil_OperatorInput o = {.rig_id = 7, .seq = 1, .force_N = -50};
	assert_true(validate_operator_input(&o, &lim, &res));
	o.force_N = 201;
	REJECTS(validate_operator_input(&o, &lim, &res), pamhil_REJECT_FORCE_RANGE, "<= 200 N");
	o.force_N = -NAN;
	REJECTS(validate_operator_input(&o, &lim, &res), pamhil_REJECT_NOT_FINITE, "force_N");
}

static void test_disturbance(void **state)
{
	(void)state;
	pamhil_Disturbance d = {.rig_id = 7, .kind = pamhil_FAULT_LOAD_SEPARATION, .at_time_s = 3.0};
	assert_true(validate_disturbance(&d, &lim, &res));
	d.kind = pamhil_FAULT_LOAD_CHANGE;
	d.value = -1;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE, "load change");
	d.value = 20;
	assert_true(validate_disturbance(&d, &lim, &res));
	d.kind = pamhil_FAULT_SENSOR_BIAS;
	d.channel = 5;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE, "channel = 5");
	d.channel = pamhil_SENSOR_POSITION;
	d.value = 2.0;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE, "<= 1 m");
	d.channel = pamhil_SENSOR_PRESSURE;
	d.value = 2.0e5;
	assert_true(validate_disturbance(&d, &lim, &res));
	d.kind = pamhil_FAULT_LEAK;
	d.value = 1.0;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE, "leak area");
	d.kind = 17;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE, "kind = 17");
	d.kind = pamhil_FAULT_CLEAR;
	d.at_time_s = NAN;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_NOT_FINITE, "not finite");
}

static void test_step_and_server_command(void **state)
{
	(void)state;
	pamhil_StepRequest q = {.rig_id = 7, .seq = 1, .periods = 1};
	REJECTS(validate_step_request(&q, &lim, &res), pamhil_REJECT_LOCKSTEP, "not in lockstep");
	lim.lockstep = true;
	assert_true(validate_step_request(&q, &lim, &res));
	q.periods = 0; /* a probe */
	assert_true(validate_step_request(&q, &lim, &res));
	q.periods = 100001;
	REJECTS(validate_step_request(&q, &lim, &res), pamhil_REJECT_LOCKSTEP, "[0, 100000]");
	lim.lockstep = false;

	pamhil_ServerCommand c = {.rig_id = 7, .kind = pamhil_SERVER_RECORD_START};
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_SERVER_COMMAND, "needs a file name");
	strcpy(c.arg, "/tmp/x.csv");
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_SERVER_COMMAND, "not a path");
	strcpy(c.arg, "x.csv");
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_SERVER_COMMAND, "set [log] record_dir");
	lim.record_dir_set = true;
	assert_true(validate_server_command(&c, &lim, &res));
	c.kind = 9;
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_MODE_RANGE, "kind = 9");
}

static void test_reject_names(void **state)
{
	(void)state;
	for (int i = 0; i < pamhil_REJECT_COUNT; i++)
		assert_string_not_equal(pamhil_reject_name(i), "unknown");
	assert_string_equal(pamhil_reject_name(pamhil_REJECT_U_RANGE), "u_range");
	assert_string_equal(pamhil_reject_name(99), "unknown");
}

static void test_seq_tracker(void **state)
{
	(void)state;
	struct seq_tracker t;
	seq_tracker_init(&t);
	assert_true(seq_tracker_accept(&t, 100, 1));
	assert_true(seq_tracker_accept(&t, 100, 2));
	assert_false(seq_tracker_accept(&t, 100, 2)); /* applied twice: no */
	assert_false(seq_tracker_accept(&t, 100, 1)); /* out of order: no */
	assert_true(seq_tracker_accept(&t, 200, 1));  /* another writer has its own seqs */
	seq_tracker_forget(&t, 100);                   /* writer 100 went away ... */
	assert_true(seq_tracker_accept(&t, 100, 1));  /* ... and came back restarted */
	/* more writers than slots: the oldest slot is reused, nobody is refused */
	for (uint64_t w = 1000; w < 1000 + 2 * SEQ_TRACK_WRITERS; w++)
		assert_true(seq_tracker_accept(&t, w, 5));
}

/* the writer's last seq: what the superseded count measures a gap from */
static void test_seq_tracker_last(void **state)
{
	(void)state;
	struct seq_tracker t;
	uint64_t last;
	seq_tracker_init(&t);
	assert_false(seq_tracker_last(&t, 100, &last)); /* unknown: no gap can be told */
	assert_true(seq_tracker_accept(&t, 100, 7));
	assert_true(seq_tracker_last(&t, 100, &last));
	assert_int_equal(last, 7);
	assert_true(seq_tracker_accept(&t, 100, 10)); /* 8 and 9 superseded on the way */
	assert_true(seq_tracker_last(&t, 100, &last));
	assert_int_equal(last, 10);
	assert_false(seq_tracker_accept(&t, 100, 9));
	assert_true(seq_tracker_last(&t, 100, &last)); /* a refused seq leaves it */
	assert_int_equal(last, 10);
	seq_tracker_forget(&t, 100);
	assert_false(seq_tracker_last(&t, 100, &last));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_valve, setup),
		cmocka_unit_test_setup(test_operator, setup),
		cmocka_unit_test_setup(test_disturbance, setup),
		cmocka_unit_test_setup(test_step_and_server_command, setup),
		cmocka_unit_test(test_reject_names),
		cmocka_unit_test(test_seq_tracker),
		cmocka_unit_test(test_seq_tracker_last),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
