/* test_hil_core_separation.c - the load-separation monitor through one
 * period of pamhil (server/core/hil_core.c, sim mode), on the sequences that
 * matter for a false trip (docs/safety.md, "Load separation"):
 *  - the soak's false trip, exactly: a position bias of 4 mm set at a set
 *    point, a watchdog trip that cuts the fault script short (its
 *    FAULT_CLEAR never comes), the reset, the next lift-lower: the arm
 *    rests on the lower stop while the biased sensor reads x = 4 mm, outside
 *    the 2 mm stop margin; the balance without the stop's reaction force
 *    read a load of -10 kg there;
 *  - a position bias of either sign at rest on either stop, 100 Hz-10 kHz;
 *  - a real separation from rest (the arm at rest at X_M = 0.6 m), full or
 *    partial, every inertia reading, with and without a bias: still caught
 *    at once, i.e. before the arm moves faster than the rest speed.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "hil_core.h"
#include "pam_statics.h"

#define BIAS_M 0.004 /* the soak's (20 mm at the arm) */

struct run {
	struct hil_core core;
	struct hil_period_out out;
	double dt;
	int64_t now_ns;
	uint64_t seq;
	unsigned trips;
	enum pam_trip_cause first_cause;
	double first_trip_t_s, first_value;
};

static struct run R; /* the core is large: off the stack */

static void run_init(struct run *r, double rate_hz, const char *inertia)
{
	struct pam_params p;
	struct pam_error err;
	memset(r, 0, sizeof *r);
	pam_params_table5(&p);
	if (inertia != NULL)
		assert_int_equal(pam_params_set(&p, "inertia", inertia, &err), PAM_OK);
	r->dt = 1.0 / rate_hz;
	struct hil_core_config cc = {.period_s = r->dt, .mode = HIL_MODE_SIM, .safety_enabled = true,
				     .shutdown_valve_mode = PAM_VALVE_HOLD};
	hil_core_safety_defaults(&cc.safety, &p, cc.period_s);
	assert_int_equal(hil_core_init(&r->core, &cc, &p, &err), PAM_OK);
	r->first_cause = PAM_CAUSE_NONE;
}

/* One period with a valve command (mode < 0: the controller is silent). */
static void step(struct run *r, int mode, double u, const struct hil_fault *f, bool reset)
{
	struct hil_valve_cmd v = {.seq = ++r->seq, .source_time_ns = r->now_ns, .mode = mode, .u = u};
	struct hil_period_in in = {.now_ns = r->now_ns, .valve = mode >= 0 ? &v : NULL,
				   .faults = f, .n_faults = f != NULL, .safety_reset = reset};
	r->now_ns += (int64_t)llround(r->dt * 1e9);
	assert_int_equal(hil_core_period(&r->core, &in, &r->out), PAM_OK);
	for (unsigned i = 0; i < r->out.n_events; i++) {
		const struct pam_safety_event *e = &r->out.safety_event[i];
		if (e->to != PAM_SAFETY_TRIPPED)
			continue;
		if (r->trips++ == 0) {
			r->first_cause = e->cause;
			r->first_trip_t_s = e->t_s;
			r->first_value = e->value;
		}
	}
}

static void hold_valve(struct run *r, int mode, double seconds)
{
	long n = lround(seconds / r->dt);
	for (long i = 0; i < n; i++)
		step(r, mode, 0.0, NULL, false);
}

static void fault(struct run *r, int kind, double value)
{
	struct hil_fault f = {.seq = ++r->seq, .kind = kind, .at_time_s = -1.0, .value = value,
			      .channel = HIL_SENSOR_POSITION};
	step(r, PAM_VALVE_HOLD, 0.0, &f, false);
}

/* A PD law on the proportional valve to an arm set point, as the soak's PID
 * holds it (examples/control_laws.h has the real one). */
static void hold_setpoint(struct run *r, double arm_m, double seconds)
{
	long n = lround(seconds / r->dt);
	for (long i = 0; i < n; i++) {
		const struct hil_sample *s = &r->out.sample;
		double u = 20.0 * (arm_m - s->arm_position_m) - 2.0 * s->arm_velocity_m_s;
		step(r, PAM_VALVE_PROPORTIONAL, fmax(-1.0, fmin(1.0, u)), NULL, false);
	}
}

static void describe(const struct run *r, const char *what)
{
	printf("# %s: %u trips (first %s, value %.3f at %.4f s); load estimate %.3f kg, baseline "
	       "%.3f kg; x measured %.4f m, true %.4f m, contact %d\n",
	       what, r->trips, pam_trip_cause_name(r->first_cause), r->first_value, r->first_trip_t_s,
	       r->core.safety.load_estimate_kg, r->core.safety.load_baseline_kg, r->out.sample.x_m,
	       r->out.sample.true_x_m, r->out.sample.contact);
}

static void test_bias_left_on_after_a_watchdog_trip(void **state)
{
	(void)state;
	struct run *r = &R;
	run_init(r, 1000.0, NULL);
	hold_valve(r, PAM_VALVE_FILL, 0.2);
	hold_setpoint(r, 0.6, 1.5);                 /* the bias script's approach */
	fault(r, HIL_FAULT_SENSOR_BIAS, BIAS_M);
	hold_setpoint(r, 0.6, 0.5);                 /* into its 2 s hold ... */
	hold_valve(r, -1, 0.15);                    /* ... a controller stall of 150 ms */
	assert_int_equal(r->out.sample.safety_state, PAM_SAFETY_TRIPPED);
	assert_int_equal(r->first_cause, PAM_CAUSE_WATCHDOG);
	/* the soak's recovery: HOLD until at rest, reset; no FAULT_CLEAR */
	hold_valve(r, PAM_VALVE_HOLD, 0.7);
	step(r, PAM_VALVE_HOLD, 0.0, NULL, true);
	assert_int_equal(r->out.sample.safety_state, PAM_SAFETY_NORMAL);
	hold_valve(r, PAM_VALVE_FILL, 4.0);         /* the next cycle's lift-lower */
	hold_valve(r, PAM_VALVE_EXHAUST, 3.0);
	describe(r, "bias left on, then lift-lower");
	assert_int_equal(r->out.sample.contact, PAM_CONTACT_LOWER); /* the arm on the lower stop ... */
	assert_true(fabs(r->out.sample.x_m - BIAS_M) < 1e-12);      /* ... seen 4 mm up */
	assert_int_equal(r->trips, 1);                               /* the watchdog's only */
	assert_int_equal(r->out.sample.safety_state, PAM_SAFETY_NORMAL);
	hil_core_fini(&r->core);
}

static void test_position_bias_at_rest_on_the_stops(void **state)
{
	(void)state;
	static const double rates[] = {100.0, 1000.0, 10000.0};
	static const double biases[] = {BIAS_M, -BIAS_M, 2.0 * BIAS_M, -2.0 * BIAS_M};
	for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++) {
		for (size_t j = 0; j < sizeof biases / sizeof biases[0]; j++) {
			struct run *r = &R;
			char what[96];
			run_init(r, rates[i], NULL);
			fault(r, HIL_FAULT_SENSOR_BIAS, biases[j]); /* at rest on the lower stop */
			hold_valve(r, PAM_VALVE_HOLD, 1.0);
			hold_valve(r, PAM_VALVE_FILL, 4.0);         /* up, and 3 s at the upper stop */
			hold_valve(r, PAM_VALVE_EXHAUST, 3.0);      /* down, and 2 s on the lower stop */
			hold_valve(r, PAM_VALVE_FILL, 4.0);
			hold_valve(r, PAM_VALVE_EXHAUST, 3.0);
			snprintf(what, sizeof what, "%g Hz, bias %+g mm, two lift-lower cycles", rates[i],
				 biases[j] * 1e3);
			describe(r, what);
			assert_int_equal(r->trips, 0);
			assert_int_equal(r->out.sample.contact, PAM_CONTACT_LOWER);
			hil_core_fini(&r->core);
		}
	}
}

/* At rest mid-stroke, the load goes (all of it, or 12 kg of 30): the trip
 * is load_separation, and no period before it shows the arm faster than
 * the rest speed (the balance waits for motion, never for more). */
static void separation_from_rest(double rate_hz, const char *inertia, double load_after_kg,
				 double bias_m)
{
	struct run *r = &R;
	run_init(r, rate_hz, inertia);
	if (bias_m != 0.0)
		fault(r, HIL_FAULT_SENSOR_BIAS, bias_m);
	/* at rest at X_M = 0.6 m: the pressure that holds the load there */
	const struct pam_params *p = &r->core.params;
	struct pam_error err;
	struct pam_state rest = {.x_m = 0.6 / p->manip.K, .contact = PAM_CONTACT_NONE};
	rest.p_Pa = pam_holding_pressure(&p->muscle, p->pneu.p_atm_Pa, rest.x_m,
					 (p->manip.moving_kg + p->manip.load_kg) * p->manip.K * p->manip.g_m_s2);
	assert_int_equal(pam_plant_reset(r->core.plant, &rest, &err), PAM_OK);
	pam_plant_outputs(r->core.plant, &r->core.plant_out);
	hold_valve(r, PAM_VALVE_HOLD, 0.5);
	assert_int_equal(r->trips, 0);
	double rest_m_s = r->core.cfg.safety.separation_rest_speed_m_s;
	double v0_m_s = fabs(r->out.sample.arm_velocity_m_s);
	if (load_after_kg == 0.0)
		fault(r, HIL_FAULT_LOAD_SEPARATION, 0.0);
	else
		fault(r, HIL_FAULT_LOAD_CHANGE, load_after_kg);
	/* the monitors of a period see the sample of the one before */
	long periods = 0;
	double v_input_m_s = fabs(r->out.sample.arm_velocity_m_s), v_passed_m_s = 0.0;
	while (r->trips == 0 && periods < lround(0.1 * rate_hz)) {
		step(r, PAM_VALVE_HOLD, 0.0, NULL, false);
		periods++;
		if (r->trips == 0)
			v_passed_m_s = fmax(v_passed_m_s, v_input_m_s);
		v_input_m_s = fabs(r->out.sample.arm_velocity_m_s);
	}
	printf("# %6g Hz %-7s 30 -> %2g kg from rest (|X_M'| %.4f m/s), bias %g mm: %s after %ld "
	       "periods, fastest |X_M'| passed over %.4f m/s\n",
	       rate_hz, inertia, load_after_kg, v0_m_s, bias_m * 1e3, pam_trip_cause_name(r->first_cause),
	       periods, v_passed_m_s);
	assert_int_equal(r->first_cause, PAM_CAUSE_LOAD_SEPARATION);
	assert_true(periods == 1 || v_passed_m_s < rest_m_s);
	hil_core_fini(&r->core);
}

static void test_separation_from_rest_still_caught(void **state)
{
	(void)state;
	static const double rates[] = {100.0, 1000.0, 10000.0};
	static const char *const inertia[] = {"paper", "printed", "lever"};
	for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++)
		for (size_t j = 0; j < sizeof inertia / sizeof inertia[0]; j++) {
			separation_from_rest(rates[i], inertia[j], 0.0, 0.0);
			separation_from_rest(rates[i], inertia[j], 18.0, 0.0);
			separation_from_rest(rates[i], inertia[j], 0.0, BIAS_M);
		}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bias_left_on_after_a_watchdog_trip),
		cmocka_unit_test(test_position_bias_at_rest_on_the_stops),
		cmocka_unit_test(test_separation_from_rest_still_caught),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
