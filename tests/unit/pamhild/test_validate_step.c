/* test_validate_step.c - the validation step of each input topic as the
 * comms thread runs it (validate.h): every REJECT_* cause a sample can
 * earn there, with its message, and the accept path; the age bound against
 * a fake clock; the per-writer seq check across writers (first sight,
 * reordering, gaps, a resend of the last seq, a writer that goes away, more
 * writers than slots); a refused sample leaves the seq tracker as it was. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "pamhil_topics.h"
#include "hil_backend.h"
#include "validate.h"

#define RIG 7
#define W1 0x101u /* writer handles: never 0 */
#define W2 0x202u
#define NOW (INT64_C(5000) * 1000000000) /* the fake CLOCK_MONOTONIC */
#define MS (INT64_C(1000000))

static struct validate_limits lim;
static struct validate_result res;
static struct seq_tracker seqs;

static int setup(void **state)
{
	(void)state;
	validate_limits_default(&lim);
	lim.rig_id = RIG;
	lim.command_max_age_s = 0.1;
	seq_tracker_init(&seqs);
	memset(&res, 0x5a, sizeof res);
	return 0;
}

#define REJECTS(call, want_cause, text)                                                    \
	do {                                                                               \
		assert_false(call);                                                        \
		assert_int_equal(res.cause, (want_cause));                                 \
		assert_string_equal(res.msg, (text));                                      \
	} while (0)

/* the writer's last seq again: taken as a resend, not to be applied */
#define RESENDS(call)                                                                      \
	do {                                                                               \
		assert_true(call);                                                         \
		assert_int_equal(res.cause, -1);                                           \
		assert_true(res.resend);                                                   \
		assert_int_equal(res.gap, 0);                                              \
	} while (0)

#define ACCEPTS(call, want_gap)                                                            \
	do {                                                                               \
		assert_true(call);                                                         \
		assert_int_equal(res.cause, -1);                                           \
		assert_string_equal(res.msg, "");                                          \
		assert_false(res.resend);                                                  \
		assert_int_equal(res.gap, (want_gap));                                     \
	} while (0)

static pamhil_ValveCommand valve(uint64_t seq, double u)
{
	return (pamhil_ValveCommand){.rig_id = RIG, .seq = seq, .source_time_ns = NOW - 10 * MS,
				     .mode = pamhil_VALVE_PROPORTIONAL, .u = u};
}

static bool step_valve(const pamhil_ValveCommand *v, uint64_t writer)
{
	return validate_valve_sample(v, writer, NOW, &lim, &seqs, &res);
}

static pamhil_OperatorInput op(uint64_t seq, double f)
{
	return (pamhil_OperatorInput){.rig_id = RIG, .seq = seq, .source_time_ns = NOW, .force_N = f};
}

static bool step_op(const pamhil_OperatorInput *o, uint64_t writer)
{
	return validate_operator_sample(o, writer, NOW, &lim, &seqs, &res);
}

/* every cause of a ValveCommand's step, in the order the step checks them */
static void test_valve_causes(void **state)
{
	(void)state;
	pamhil_ValveCommand v = valve(1, 0.5);
	ACCEPTS(step_valve(&v, W1), 0);

	v = valve(2, 0.5);
	v.rig_id = 8;
	REJECTS(step_valve(&v, W1), pamhil_REJECT_UNKNOWN_RIG, "ValveCommand.rig_id = 8: this server is rig 7");
	v = valve(2, 0.5);
	v.mode = 4;
	REJECTS(step_valve(&v, W1), pamhil_REJECT_MODE_RANGE,
		"ValveCommand.mode = 4: must be 0..3 (EXHAUST, HOLD, FILL, PROPORTIONAL)");
	v = valve(2, NAN);
	REJECTS(step_valve(&v, W1), pamhil_REJECT_NOT_FINITE, "ValveCommand.u is not finite");
	v = valve(2, -1.5);
	REJECTS(step_valve(&v, W1), pamhil_REJECT_U_RANGE, "ValveCommand.u = -1.5: must be in [-1, 1]");
	v = valve(2, 0.5);
	v.source_time_ns = NOW - 250 * MS;
	REJECTS(step_valve(&v, W1), pamhil_REJECT_STALE,
		"ValveCommand.source_time_ns is 0.250 s old: must be <= 0.100 s");
	v = valve(1, 0.5);
	RESENDS(step_valve(&v, W1));
	v = valve(0, 0.5);
	REJECTS(step_valve(&v, W1), pamhil_REJECT_OUT_OF_ORDER,
		"ValveCommand.seq = 0: not newer than this writer's last (1)");
	/* a field check before the age: a stale sample with a bad u is u_range */
	v = valve(2, 3.0);
	v.source_time_ns = 0;
	REJECTS(step_valve(&v, W1), pamhil_REJECT_U_RANGE, "ValveCommand.u = 3: must be in [-1, 1]");
	/* none of the refused ones moved the writer's seq: 2 is the next, no gap */
	v = valve(2, -1.0);
	ACCEPTS(step_valve(&v, W1), 0);
}

static void test_operator_causes(void **state)
{
	(void)state;
	pamhil_OperatorInput o = op(1, -200.0);
	ACCEPTS(step_op(&o, W1), 0);
	o = op(2, 200.5);
	REJECTS(step_op(&o, W1), pamhil_REJECT_FORCE_RANGE, "OperatorInput.force_N = 200.5: |Q| must be <= 200 N");
	o = op(2, INFINITY);
	REJECTS(step_op(&o, W1), pamhil_REJECT_NOT_FINITE, "OperatorInput.force_N is not finite");
	o = op(2, 0.0);
	o.rig_id = 1;
	REJECTS(step_op(&o, W1), pamhil_REJECT_UNKNOWN_RIG, "OperatorInput.rig_id = 1: this server is rig 7");
	o = op(2, 0.0);
	o.source_time_ns = NOW - 1000 * MS;
	REJECTS(step_op(&o, W1), pamhil_REJECT_STALE,
		"OperatorInput.source_time_ns is 1.000 s old: must be <= 0.100 s");
	o = op(1, 0.0);
	RESENDS(step_op(&o, W1));
	o = op(0, 0.0);
	REJECTS(step_op(&o, W1), pamhil_REJECT_OUT_OF_ORDER,
		"OperatorInput.seq = 0: not newer than this writer's last (1)");
	o = op(5, 0.0);
	ACCEPTS(step_op(&o, W1), 3); /* 2, 3, 4 superseded on the way */
}

/* the age with a fake now: <= bound passes, the bound itself too; a source
 * time ahead of now is not old; 0 turns the check off */
static void test_age(void **state)
{
	(void)state;
	pamhil_ValveCommand v = valve(1, 0.0);
	v.source_time_ns = NOW - 100 * MS;
	ACCEPTS(step_valve(&v, W1), 0);
	v = valve(2, 0.0);
	v.source_time_ns = NOW - 100 * MS - 1000;
	REJECTS(step_valve(&v, W1), pamhil_REJECT_STALE,
		"ValveCommand.source_time_ns is 0.100 s old: must be <= 0.100 s");
	v.source_time_ns = NOW + 3000 * MS; /* the controller's clock ahead */
	ACCEPTS(step_valve(&v, W1), 0);
	/* the same sample at a later now is stale */
	v = valve(3, 0.0);
	assert_false(validate_valve_sample(&v, W1, NOW + 200 * MS, &lim, &seqs, &res));
	assert_int_equal(res.cause, pamhil_REJECT_STALE);

	lim.command_max_age_s = 0.0;
	v = valve(3, 0.0);
	v.source_time_ns = 0;
	ACCEPTS(step_valve(&v, W1), 0);
	/* far-off source times give some age, not undefined behaviour */
	lim.command_max_age_s = 0.1;
	v = valve(4, 0.0);
	v.source_time_ns = INT64_MIN;
	(void)validate_valve_sample(&v, W1, INT64_MAX, &lim, &seqs, &res);
	v.source_time_ns = INT64_MAX;
	(void)validate_valve_sample(&v, W1, INT64_MIN, &lim, &seqs, &res);
}

static void test_seq_writers(void **state)
{
	(void)state;
	pamhil_ValveCommand v = valve(10, 0.0);
	ACCEPTS(step_valve(&v, W1), 0); /* first sight: any seq is the baseline */
	v = valve(3, 0.0);
	ACCEPTS(step_valve(&v, W2), 0); /* another writer, its own seqs */
	v = valve(12, 0.0);
	ACCEPTS(step_valve(&v, W1), 1); /* 11 never seen here */
	v = valve(11, 0.0);
	REJECTS(step_valve(&v, W1), pamhil_REJECT_OUT_OF_ORDER,
		"ValveCommand.seq = 11: not newer than this writer's last (12)");
	v = valve(12, 0.0);
	RESENDS(step_valve(&v, W1)); /* the last one again */
	v = valve(13, 0.0);
	ACCEPTS(step_valve(&v, W1), 0); /* after a resend: the next as ever */
	v = valve(4, 0.0);
	ACCEPTS(step_valve(&v, W2), 0);

	/* W1 goes away (its subscription unmatched) and comes back restarted */
	seq_tracker_forget(&seqs, W1);
	v = valve(1, 0.0);
	ACCEPTS(step_valve(&v, W1), 0);
	v = valve(5, 0.0);
	ACCEPTS(step_valve(&v, W2), 0); /* W2 untouched by W1's going */
	v = valve(4, 0.0);
	REJECTS(step_valve(&v, W2), pamhil_REJECT_OUT_OF_ORDER,
		"ValveCommand.seq = 4: not newer than this writer's last (5)");
}

/* more writers than slots: the one assigned longest ago loses its slot and
 * starts a new baseline when it comes again (an old seq is then taken) */
static void test_seq_eviction(void **state)
{
	(void)state;
	pamhil_ValveCommand v = valve(100, 0.0);
	for (uint64_t w = 1; w <= SEQ_TRACK_WRITERS; w++)
		ACCEPTS(step_valve(&v, w), 0);
	ACCEPTS(step_valve(&v, SEQ_TRACK_WRITERS + 1), 0); /* takes writer 1's slot */
	v = valve(50, 0.0);
	ACCEPTS(step_valve(&v, 1), 0);                      /* writer 1: a new baseline */
	REJECTS(step_valve(&v, 3), pamhil_REJECT_OUT_OF_ORDER,
		"ValveCommand.seq = 50: not newer than this writer's last (100)");
}

/* Disturbance's step: its writer's seq as a command's (a resend echoed,
 * older refused); a refused one leaves the tracker */
static void test_disturbance_seq(void **state)
{
	(void)state;
	pamhil_Disturbance d = {.rig_id = RIG, .seq = 40, .kind = pamhil_FAULT_LOAD_CHANGE,
				.at_time_s = -1, .value = 5};
	ACCEPTS(validate_disturbance_sample(&d, W1, &lim, &seqs, &res), 0);
	RESENDS(validate_disturbance_sample(&d, W1, &lim, &seqs, &res));
	d.seq = 39;
	REJECTS(validate_disturbance_sample(&d, W1, &lim, &seqs, &res), pamhil_REJECT_OUT_OF_ORDER,
		"Disturbance.seq = 39: not newer than this writer's last (40)");
	ACCEPTS(validate_disturbance_sample(&d, W2, &lim, &seqs, &res), 0); /* another writer */
	d.seq = 41;
	d.value = -1;
	assert_false(validate_disturbance_sample(&d, W1, &lim, &seqs, &res));
	assert_int_equal(res.cause, pamhil_REJECT_FAULT_RANGE);
	d.value = 2;
	ACCEPTS(validate_disturbance_sample(&d, W1, &lim, &seqs, &res), 0);
}

/* Disturbance: the fields, then what a real rig allows */
static void test_disturbance(void **state)
{
	(void)state;
	pamhil_Disturbance d = {.rig_id = RIG, .kind = pamhil_FAULT_LOAD_CHANGE, .at_time_s = -1, .value = 5};
	assert_true(validate_disturbance(&d, &lim, &res));
	assert_int_equal(res.cause, -1);
	d.value = 1e9;
	assert_false(validate_disturbance(&d, &lim, &res));
	assert_int_equal(res.cause, pamhil_REJECT_FAULT_RANGE);
	d.at_time_s = NAN;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_NOT_FINITE,
		"Disturbance.at_time_s or .value is not finite");
	d.rig_id = 9;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_UNKNOWN_RIG,
		"Disturbance.rig_id = 9: this server is rig 7");

	lim.faults_possible = hil_backend_rig.faults_possible;
	lim.plant_resettable = hil_backend_rig.plant_resettable;
	d = (pamhil_Disturbance){.rig_id = RIG, .kind = pamhil_FAULT_LOAD_CHANGE, .at_time_s = -1, .value = 5};
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE,
		"Disturbance.kind = 1: not possible in rig mode (only sensor bias, sensor stuck and clear)");
	d.kind = pamhil_FAULT_LEAK;
	d.value = 1e-6;
	assert_false(validate_disturbance(&d, &lim, &res));
	assert_int_equal(res.cause, pamhil_REJECT_FAULT_RANGE);
	assert_non_null(strstr(res.msg, "not possible in rig mode"));
	d = (pamhil_Disturbance){.rig_id = RIG, .kind = pamhil_FAULT_SENSOR_BIAS, .at_time_s = -1,
				 .value = 0.001, .channel = pamhil_SENSOR_POSITION};
	assert_true(validate_disturbance(&d, &lim, &res));
	d.kind = pamhil_FAULT_SENSOR_STUCK;
	assert_true(validate_disturbance(&d, &lim, &res));
	d.kind = pamhil_FAULT_CLEAR;
	assert_true(validate_disturbance(&d, &lim, &res));
	/* a bad bias is its bound's message, also on a rig */
	d.kind = pamhil_FAULT_SENSOR_BIAS;
	d.value = 5.0;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE,
		"Disturbance.value = 5 (sensor bias): |bias| must be <= 1 m");
}

static void test_step_request(void **state)
{
	(void)state;
	pamhil_StepRequest q = {.rig_id = RIG, .seq = 1, .periods = 1};
	REJECTS(validate_step_request(&q, &lim, &res), pamhil_REJECT_LOCKSTEP,
		"StepRequest: the server is not in lockstep mode");
	lim.lockstep = true;
	assert_true(validate_step_request(&q, &lim, &res));
	q.periods = 0; /* a probe: answered at once by the comms thread */
	assert_true(validate_step_request(&q, &lim, &res));
	q.periods = lim.step_periods_max + 1;
	REJECTS(validate_step_request(&q, &lim, &res), pamhil_REJECT_LOCKSTEP,
		"StepRequest.periods = 100001: must be in [0, 100000] (0: a probe, answered at once)");
	q.periods = lim.step_periods_max;
	assert_true(validate_step_request(&q, &lim, &res));
	q.rig_id = 2;
	REJECTS(validate_step_request(&q, &lim, &res), pamhil_REJECT_UNKNOWN_RIG,
		"StepRequest.rig_id = 2: this server is rig 7");
}

static void test_server_command(void **state)
{
	(void)state;
	pamhil_ServerCommand c = {.rig_id = RIG, .kind = pamhil_SERVER_PLANT_RESET};
	assert_true(validate_server_command(&c, &lim, &res));
	c.kind = pamhil_SERVER_RECORD_START;
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_SERVER_COMMAND,
		"ServerCommand.arg = \"\": RECORD_START needs a file name (1..128 bytes)");
	strcpy(c.arg, "/tmp/x.csv");
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_SERVER_COMMAND,
		"ServerCommand.arg = \"/tmp/x.csv\": a file name in [log] record_dir, not a path: no '/'");
	strcpy(c.arg, "x.csv");
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_SERVER_COMMAND,
		"ServerCommand.kind = 1 (RECORD_START): no record directory: set [log] record_dir");
	lim.record_dir_set = true;
	assert_true(validate_server_command(&c, &lim, &res));
	c.kind = 9;
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_MODE_RANGE,
		"ServerCommand.kind = 9: must be 0..3");
	c.kind = pamhil_SERVER_SAFETY_RESET;
	c.rig_id = 70;
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_UNKNOWN_RIG,
		"ServerCommand.rig_id = 70: this server is rig 7");

	lim.faults_possible = hil_backend_rig.faults_possible;
	lim.plant_resettable = hil_backend_rig.plant_resettable;
	c.rig_id = RIG;
	assert_true(validate_server_command(&c, &lim, &res));
	c.kind = pamhil_SERVER_PLANT_RESET;
	REJECTS(validate_server_command(&c, &lim, &res), pamhil_REJECT_MODE_RANGE,
		"ServerCommand PLANT_RESET: a real rig cannot be reset");
	c.kind = pamhil_SERVER_RECORD_STOP;
	assert_true(validate_server_command(&c, &lim, &res));
}

/* FAULT_SENSOR_NOISE: sigma in [0, bound] per channel; the model's only */
static void test_sensor_noise(void **state)
{
	(void)state;
	pamhil_Disturbance d = {.rig_id = RIG, .kind = pamhil_FAULT_SENSOR_NOISE, .at_time_s = -1,
				.value = 0.001, .channel = pamhil_SENSOR_POSITION};
	assert_true(validate_disturbance(&d, &lim, &res));
	d.value = 0.0; /* sigma 0: the channel's noise off */
	assert_true(validate_disturbance(&d, &lim, &res));
	d.value = -1e-6;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE,
		"Disturbance.value = -1e-06 (sensor noise sigma): must be in [0, 1] m");
	d.channel = pamhil_SENSOR_PRESSURE;
	d.value = 2e6;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE,
		"Disturbance.value = 2e+06 (sensor noise sigma): must be in [0, 1e+06] Pa");
	d.value = 5000;
	assert_true(validate_disturbance(&d, &lim, &res));
	d.channel = 2;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE,
		"Disturbance.channel = 2: must be 0 (pressure) or 1 (position)");
	d.channel = pamhil_SENSOR_POSITION;
	d.kind = pamhil_FAULT_KIND_COUNT;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE,
		"Disturbance.kind = 8: must be 0..7");
	d.kind = pamhil_FAULT_SENSOR_NOISE;
	d.value = 0.001;
	lim.faults_possible = hil_backend_rig.faults_possible;
	REJECTS(validate_disturbance(&d, &lim, &res), pamhil_REJECT_FAULT_RANGE,
		"Disturbance.kind = 7: not possible in rig mode (only sensor bias, sensor stuck and clear)");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup(test_valve_causes, setup),
		cmocka_unit_test_setup(test_operator_causes, setup),
		cmocka_unit_test_setup(test_age, setup),
		cmocka_unit_test_setup(test_seq_writers, setup),
		cmocka_unit_test_setup(test_seq_eviction, setup),
		cmocka_unit_test_setup(test_disturbance, setup),
		cmocka_unit_test_setup(test_disturbance_seq, setup),
		cmocka_unit_test_setup(test_sensor_noise, setup),
		cmocka_unit_test_setup(test_step_request, setup),
		cmocka_unit_test_setup(test_server_command, setup),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
