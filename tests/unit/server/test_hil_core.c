/* test_hil_core.c - one period of pamhil (server/core/hil_core.c) without
 * threads or DDS: the watchdog judges the controller's silence and not the
 * server's own stalls, a DDS deadline miss right after a stall does not
 * trip, faults apply at their plant time, commands are refused while
 * tripped, the shutdown valve wins over everything. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "hil_core.h"

static struct hil_core core;
static struct hil_period_out out;
static const int64_t MS = 1000000;

static void setup_core(void)
{
	struct pam_params p;
	struct pam_error err;
	pam_params_table5(&p);
	struct hil_core_config cc = {.period_s = 1e-3, .mode = HIL_MODE_SIM, .safety_enabled = true,
				     .shutdown_valve_mode = PAM_VALVE_HOLD};
	hil_core_safety_defaults(&cc.safety, &p, cc.period_s);
	assert_int_equal(hil_core_init(&core, &cc, &p, &err), PAM_OK);
	assert_true(fabs(cc.safety.watchdog_timeout_s - 0.1) < 1e-12);
}

/* one period at wall time t_ms, optionally with a command */
static void period(int64_t t_ms, int64_t stall_ms, const struct hil_valve_cmd *v, bool deadline_missed)
{
	struct hil_period_in in = {.now_ns = t_ms * MS, .stall_ns = stall_ms * MS, .valve = v,
				   .deadline_missed = deadline_missed};
	assert_int_equal(hil_core_period(&core, &in, &out), PAM_OK);
}

static void test_watchdog_counts_the_controller_not_the_server(void **state)
{
	(void)state;
	setup_core();
	struct hil_valve_cmd v = {.seq = 1, .mode = PAM_VALVE_FILL};
	int64_t t = 0;
	period(t, 0, &v, false);
	/* a 150 ms stall of the whole machine: the period after it is late, the
	 * controller's next command is right behind -> no trip */
	t += 151;
	period(t, 150, NULL, true);
	assert_int_equal(out.sample.safety_state, PAM_SAFETY_NORMAL);
	v.seq = 2;
	period(++t, 0, &v, false);
	assert_int_equal(out.sample.safety_state, PAM_SAFETY_NORMAL);
	/* now the controller dies: the trip comes after 100 ms of silence */
	int64_t last = t;
	for (;;) {
		period(++t, 0, NULL, false);
		if (out.sample.safety_state != PAM_SAFETY_NORMAL)
			break;
		assert_true(t - last <= 101);
	}
	assert_int_equal(out.sample.safety_cause, PAM_CAUSE_WATCHDOG);
	assert_true(t - last >= 100 && t - last <= 102);
	/* while tripped a command is refused but keeps the controller alive */
	v.seq = 3;
	v.mode = PAM_VALVE_EXHAUST;
	period(++t, 0, &v, false);
	assert_true(out.command_blocked);
	assert_int_equal(out.sample.valve_mode, PAM_VALVE_HOLD); /* the safe valve */
	hil_core_fini(&core);
}

static void test_deadline_missed_needs_a_silent_controller(void **state)
{
	(void)state;
	setup_core();
	struct hil_valve_cmd v = {.seq = 1, .mode = PAM_VALVE_HOLD};
	period(0, 0, &v, false);
	period(10, 0, NULL, true);  /* 10 ms: DDS says missed, the age says fresh */
	assert_int_equal(out.sample.safety_state, PAM_SAFETY_NORMAL);
	period(60, 0, NULL, true);  /* 60 ms > half the timeout: the miss counts */
	assert_int_equal(out.sample.safety_state, PAM_SAFETY_TRIPPED);
	assert_int_equal(out.sample.safety_cause, PAM_CAUSE_WATCHDOG);
	hil_core_fini(&core);
}

static void test_fault_at_plant_time_and_shutdown(void **state)
{
	(void)state;
	setup_core();
	struct hil_valve_cmd v = {.seq = 1, .mode = PAM_VALVE_FILL};
	struct hil_fault f = {.seq = 1, .kind = HIL_FAULT_LOAD_CHANGE, .at_time_s = 0.5, .value = 12.0};
	struct hil_period_in in = {.now_ns = 0, .valve = &v, .faults = &f, .n_faults = 1};
	assert_int_equal(hil_core_period(&core, &in, &out), PAM_OK);
	assert_true(out.sample.load_kg == 30.0);
	int k;
	for (k = 1; out.sample.load_kg == 30.0 && k < 1000; k++) {
		v.seq++;
		period(k, 0, &v, false);
	}
	/* the period that starts at t = 0.5 s carries the new load */
	assert_int_equal(k, 501);
	assert_true(out.sample.load_kg == 12.0);
	assert_true(out.sample.faults & (1u << HIL_FAULT_LOAD_CHANGE));
	hil_core_safe_stop(&core);
	v.seq++;
	period(k, 0, &v, false);
	assert_int_equal(out.sample.valve_mode, PAM_VALVE_HOLD);
	hil_core_fini(&core);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_watchdog_counts_the_controller_not_the_server),
		cmocka_unit_test(test_deadline_missed_needs_a_silent_controller),
		cmocka_unit_test(test_fault_at_plant_time_and_shutdown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
