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

static void init_with(struct hil_core_config *cc)
{
	struct pam_params p;
	struct pam_error err;
	pam_params_table5(&p);
	cc->period_s = 1e-3;
	cc->mode = HIL_MODE_LOCKSTEP;
	cc->shutdown_valve_mode = PAM_VALVE_HOLD;
	hil_core_safety_defaults(&cc->safety, &p, cc->period_s);
	assert_int_equal(hil_core_init(&core, cc, &p, &err), PAM_OK);
}

/* [server] initial_x_m / initial_pressure_MPa_gauge: the plant starts there
 * and a plant reset returns there; the default is the plant's own rest */
static void test_initial_state_and_plant_reset(void **state)
{
	(void)state;
	struct hil_core_config cc = {.initial_x_m = 0.05, .initial_p_gauge_Pa = 3e5};
	init_with(&cc);
	const double p_atm = core.params.pneu.p_atm_Pa;
	const struct pam_state *s = pam_plant_state(core.plant);
	assert_true(s->t_s == 0.0 && s->x_m == 0.05 && s->v_m_s == 0.0 && s->p_Pa == p_atm + 3e5);
	assert_int_equal(s->contact, PAM_CONTACT_NONE);
	struct hil_valve_cmd v = {.seq = 1, .mode = PAM_VALVE_FILL};
	struct hil_period_in in = {.valve = &v};
	for (int k = 0; k < 200; k++)
		hil_core_period(&core, &in, &out);
	assert_true(fabs(s->x_m - 0.05) > 1e-3);
	struct hil_period_in reset = {.plant_reset = true};
	hil_core_period(&core, &reset, &out);
	/* the reset period ran from the initial state under HOLD */
	assert_true(fabs(out.sample.t_s - 1e-3) < 1e-15);
	assert_true(fabs(out.sample.true_p_Pa - (p_atm + 3e5)) < 1e3);
	assert_true(fabs(out.sample.true_x_m - 0.05) < 1e-3);
	hil_core_fini(&core);

	/* at the upper stop */
	double x_max = 0.0;
	{
		struct pam_params p;
		pam_params_table5(&p);
		x_max = p.muscle.max_contraction * p.muscle.L0_m;
	}
	struct hil_core_config up = {.initial_x_m = x_max, .initial_p_gauge_Pa = 5e5};
	init_with(&up);
	assert_int_equal(pam_plant_state(core.plant)->contact, PAM_CONTACT_UPPER);
	hil_core_fini(&core);

	/* the default: exactly the plant's rest */
	struct hil_core_config def = {0};
	init_with(&def);
	s = pam_plant_state(core.plant);
	assert_true(s->x_m == 0.0 && s->p_Pa == core.params.pneu.p_atm_Pa);
	assert_int_equal(s->contact, PAM_CONTACT_LOWER);
	hil_core_fini(&core);
}

/* a stimulus: its force at t_k is added to the operator's in the period
 * that starts at t_k, its reference at the sample's time goes with the
 * sample; after a plant reset it starts over */
static void test_stimulus_in_the_period(void **state)
{
	(void)state;
	static const double t[] = {0.0, 0.01, 0.01, 0.02};
	static const double pos[] = {0.3, 0.3, 0.8, 0.8};
	static const double force[] = {0.0, 10.0, 10.0, 10.0};
	const struct hil_stimulus st = {.n = 4, .t_s = t, .position_m = pos, .force_N = force};
	struct hil_core_config cc = {.stimulus = &st};
	init_with(&cc);
	struct hil_operator_cmd op = {.seq = 1, .force_N = 5.0};
	struct hil_period_in in = {.op = &op};
	double t_k = 0.0;
	for (int k = 0; k < 30; k++) {
		hil_core_period(&core, &in, &out);
		in.op = NULL;
		double want_f = 5.0 + (t_k < 0.01 - 5e-4 ? 10.0 * t_k / 0.01 : 10.0);
		assert_true(fabs(out.sample.operator_force_N - want_f) < 1e-9);
		assert_true(out.sample.has_reference && !out.sample.reference_has_velocity);
		double ts = out.sample.t_s;
		assert_true(out.sample.reference_position_m == (ts < 0.01 - 5e-4 ? 0.3 : 0.8));
		t_k = ts;
	}
	struct hil_period_in reset = {.plant_reset = true};
	hil_core_period(&core, &reset, &out);
	assert_true(out.sample.reference_position_m == 0.3);
	assert_true(fabs(out.sample.operator_force_N - 0.0) < 1e-12); /* the reset clears Q; t_k 0 */
	hil_core_fini(&core);

	/* no stimulus: no reference */
	struct hil_core_config none = {0};
	init_with(&none);
	hil_core_period(&core, &in, &out);
	assert_false(out.sample.has_reference);
	hil_core_fini(&core);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_watchdog_counts_the_controller_not_the_server),
		cmocka_unit_test(test_deadline_missed_needs_a_silent_controller),
		cmocka_unit_test(test_fault_at_plant_time_and_shutdown),
		cmocka_unit_test(test_initial_state_and_plant_reset),
		cmocka_unit_test(test_stimulus_in_the_period),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
