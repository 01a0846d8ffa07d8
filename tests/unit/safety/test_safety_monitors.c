/* test_safety_monitors.c - every monitor of libpamsafety on hand-made
 * trajectories (synthetic.c): it trips when it should, with the cause,
 * actions and event values it should, and stays quiet on the normal
 * lift-lower cycle at every rate from 100 Hz to 10 kHz.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pam_safety.h"
#include "synthetic.h"

static const double rates_hz[] = {100, 250, 500, 1000, 2000, 5000, 10000};
#define RATE_COUNT (sizeof rates_hz / sizeof rates_hz[0])
#define BIT(c) (1u << (c))

struct rig {
	struct pam_safety_config cfg;
	struct pam_safety s;
	struct pam_safety_output out;
	uint64_t period;
};

static void rig_init(struct rig *r, double rate_hz)
{
	char msg[200];
	pam_safety_config_default(&r->cfg, 1.0 / rate_hz);
	assert_int_equal(pam_safety_config_validate(&r->cfg, msg, sizeof msg), 0);
	pam_safety_init(&r->s, &r->cfg);
	r->period = 0;
}

static int rig_step(struct rig *r, struct pam_safety_inputs *in)
{
	in->period = r->period++;
	return pam_safety_step(&r->s, &r->cfg, in, &r->out);
}

/* ---- the normal cycle: no monitor trips, at any rate, either way of
 * getting the acceleration ---- */

static void run_lift_lower(double rate_hz, bool accel_valid, double *max_err_kg)
{
	struct rig r;
	struct pam_safety_inputs in;
	rig_init(&r, rate_hz);
	uint64_t n = (uint64_t)llround(7.0 * rate_hz);
	*max_err_kg = 0.0;
	for (uint64_t k = 0; k <= n; k++) {
		synthetic_lift_lower(&r.cfg.model, 30.0, (double)k / rate_hz, &in);
		in.accel_valid = accel_valid;
		int tr = rig_step(&r, &in);
		if (tr != 0 || r.out.state != PAM_SAFETY_NORMAL)
			fail_msg("%g Hz accel_valid=%d: false trip %s at t = %.4f s (value %g, bound %g)",
				 rate_hz, accel_valid, pam_trip_cause_name(r.out.cause), in.t_s,
				 r.out.event.value, r.out.event.bound);
		assert_int_equal(r.out.active_causes, 0);
		if (r.out.load_estimate_valid)
			*max_err_kg = fmax(*max_err_kg, fabs(r.out.load_estimate_kg - 30.0));
	}
	/* the baseline has not wandered */
	assert_true(fabs(r.out.load_baseline_kg - 30.0) < 0.5);
}

static void test_lift_lower_quiet_all_rates(void **state)
{
	(void)state;
	for (size_t i = 0; i < RATE_COUNT; i++) {
		double err_a, err_d;
		run_lift_lower(rates_hz[i], true, &err_a);
		run_lift_lower(rates_hz[i], false, &err_d);
		printf("# lift-lower %6.0f Hz: no trip; load estimate error max %.2e kg (accel given), "
		       "%.3f kg (dv/dt)\n", rates_hz[i], err_a, err_d);
		assert_true(err_a < 1e-6);
		assert_true(err_d < 1.0);
	}
}

/* ---- load separation ---- */

static void separation_at(double rate_hz, bool accel_valid, uint64_t *latency_periods,
			  struct rig *r)
{
	struct pam_safety_inputs in;
	double dt = 1.0 / rate_hz;
	uint64_t k0 = (uint64_t)llround(3.0 * rate_hz); /* t0 = 3 s */
	rig_init(r, rate_hz);
	*latency_periods = UINT64_MAX;
	for (uint64_t k = 0; k <= k0 + (uint64_t)llround(0.05 * rate_hz); k++) {
		double t = (double)k * dt;
		synthetic_separation(&r->cfg.model, 30.0, 0.24, 3.0, t, &in);
		in.accel_valid = accel_valid;
		int tr = rig_step(r, &in);
		if (tr) {
			assert_true(k > k0);
			*latency_periods = k - k0;
			return;
		}
	}
}

static void test_separation_one_period(void **state)
{
	(void)state;
	for (size_t i = 0; i < RATE_COUNT; i++) {
		for (int av = 1; av >= 0; av--) {
			struct rig r;
			uint64_t lat;
			separation_at(rates_hz[i], av, &lat, &r);
			printf("# separation %6.0f Hz accel_valid=%d: trip after %llu period(s), "
			       "estimate %.2f kg, value %.2f bound %.2f\n",
			       rates_hz[i], av, (unsigned long long)lat, r.out.event.load_estimate_kg,
			       r.out.event.value, r.out.event.bound);
			/* seen in the first state after the step that lost the load */
			assert_int_equal(lat, 1);
			assert_int_equal(r.out.cause, PAM_CAUSE_LOAD_SEPARATION);
			assert_int_equal(r.out.event.cause, PAM_CAUSE_LOAD_SEPARATION);
			assert_int_equal(r.out.event.from, PAM_SAFETY_NORMAL);
			assert_int_equal(r.out.event.to, PAM_SAFETY_TRIPPED);
			assert_true(r.out.engage_damper);
			assert_true(r.out.override_valve);
			assert_int_equal(r.out.valve_mode, PAM_SAFETY_VALVE_HOLD);
			assert_false(r.out.block_commands);
			assert_int_equal(r.out.event.actions, PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD);
			assert_true(r.out.event.load_estimate_kg < 5.0);
			assert_true(r.out.event.value >= r.out.event.bound);
			assert_true(r.out.event.arm_velocity_m_s > 0.0);
			assert_true(fabs(r.out.event.t_s - 3.0 - 1.0 / rates_hz[i]) < 1e-9);
		}
	}
}

/* Moving up at a constant x' (x'' = 0), the force balance holding load_kg. */
static void steady_lift(const struct pam_safety_model *m, double load_kg, double x0_m, double v_m_s,
			double t_s, struct pam_safety_inputs *in)
{
	memset(in, 0, sizeof *in);
	synthetic_healthy(in);
	in->t_s = t_s;
	in->x_m = x0_m + v_m_s * t_s;
	in->v_m_s = v_m_s;
	in->a_m_s2 = 0.0;
	in->accel_valid = true;
	in->p_Pa = 5.0e5;
	in->muscle_force_N = (m->moving_kg + load_kg) * m->K * m->g_m_s2 + m->h_N_s_per_m * v_m_s;
}

/* a partial loss below the threshold does not trip; one above it does
 * (while the arm moves: at rest the balance is not used) */
static void test_separation_threshold(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	const double v_m_s = 0.012; /* X_M' = 0.06 m/s, just above the rest speed */
	rig_init(&r, 1000);
	/* 30 kg declared, then the force says 22 kg (an 8 kg drop): quiet, and
	 * learnt with the 2 s time constant */
	for (int k = 0; k < 10000; k++) {
		steady_lift(&r.cfg.model, 22.0, 0.05, v_m_s, k * 1e-3, &in);
		assert_int_equal(rig_step(&r, &in), 0);
		assert_true(r.out.load_estimate_valid);
	}
	/* the baseline has followed the small change */
	assert_true(fabs(r.out.load_baseline_kg - 22.0) < 0.5);
	/* a further 11 kg drop (22 -> 11): trips */
	steady_lift(&r.cfg.model, 11.0, 0.05, v_m_s, 10.001, &in);
	assert_int_equal(rig_step(&r, &in), 1);
	assert_int_equal(r.out.cause, PAM_CAUSE_LOAD_SEPARATION);
	assert_true(fabs(r.out.event.value - 11.0) < 0.6);
	assert_true(fabs(r.out.event.bound - 10.0) < 1e-12);
}

/* the acceleration criterion alone (the balance switched off by a huge
 * drop bound) still catches it */
static void test_separation_by_acceleration(void **state)
{
	(void)state;
	struct rig r;
	uint64_t lat = 0;
	char msg[200];
	rig_init(&r, 1000);
	assert_int_equal(pam_safety_config_set(&r.cfg, "separation_drop_kg", "1000", msg, sizeof msg), 0);
	struct pam_safety_inputs in;
	for (uint64_t k = 0; k < 3100; k++) {
		synthetic_separation(&r.cfg.model, 30.0, 0.24, 3.0, k * 1e-3, &in);
		if (rig_step(&r, &in)) {
			lat = k - 3000;
			break;
		}
	}
	assert_int_equal(lat, 1);
	assert_true(r.out.event.value >= 300.0); /* arm acceleration, m/s^2 */
	assert_true(fabs(r.out.event.bound - 300.0) < 1e-12);
}

/* near the stops the balance does not hold: a landing (x' jumps to 0 on
 * the lower stop) and a reaction force at rest are not separations; nor is
 * an arm at rest that a support carries, or that a biased position sensor
 * shows clear of the stop it rests on (the soak's false trip: a 4 mm bias
 * left on, the arm on the lower stop, the valve exhausting) */
static void test_separation_skips_stops(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	rig_init(&r, 10000);
	memset(&in, 0, sizeof in);
	synthetic_healthy(&in);
	/* moving down fast into the lower stop, then stopped dead on it */
	in.x_m = 0.001;
	in.v_m_s = -0.5;
	in.muscle_force_N = 1960.0;
	in.p_Pa = 3e5;
	in.accel_valid = false;
	in.t_s = 0.0;
	assert_int_equal(rig_step(&r, &in), 0);
	in.x_m = 0.0;
	in.v_m_s = 0.0;
	in.t_s = 1e-4;
	assert_int_equal(rig_step(&r, &in), 0);
	assert_false(r.out.load_estimate_valid);
	/* resting on the stop with almost no muscle force */
	in.muscle_force_N = 10.0;
	in.t_s = 2e-4;
	assert_int_equal(rig_step(&r, &in), 0);
	/* ... seen 4 mm up (twice the stop margin), the pressure gone */
	in.x_m = 0.004;
	in.accel_valid = true;
	in.a_m_s2 = 0.0;
	for (int k = 0; k < 20000; k++) {
		in.t_s = 3e-4 + k * 1e-4;
		in.muscle_force_N = 1960.0 * (1.0 - k / 20000.0);
		assert_int_equal(rig_step(&r, &in), 0);
		assert_false(r.out.load_estimate_valid);
	}
	assert_true(fabs(r.out.load_baseline_kg - 30.0) < 1e-12);
	/* the same at the upper stop */
	in.accel_valid = false;
	in.x_m = r.cfg.model.x_max_m;
	in.t_s = 3.0;
	assert_int_equal(rig_step(&r, &in), 0);
	in.t_s = 3.0001;
	assert_int_equal(rig_step(&r, &in), 0);
	assert_false(r.out.load_estimate_valid);
	/* mid-stroke at rest with that force: carried by something the balance
	 * does not know (a support under the load): no verdict */
	in.x_m = 0.2;
	in.accel_valid = true;
	in.a_m_s2 = 0.0;
	in.t_s = 3.0002;
	assert_int_equal(rig_step(&r, &in), 0);
	assert_false(r.out.load_estimate_valid);
	/* moving (X_M' = 0.1 m/s) with that force: the balance holds and says
	 * the load is gone */
	in.v_m_s = 0.02;
	in.t_s = 3.0003;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_int_equal(r.out.cause, PAM_CAUSE_LOAD_SEPARATION);
}

/* after a separation: the cause stays until the arm has rested for
 * separation_rest_time_s; reset is refused until then; after reset the
 * baseline is the new (empty) load, and lifting it does not trip again */
static void test_separation_reset_relearns(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	struct pam_safety_output rout;
	uint64_t lat;
	separation_at(1000, true, &lat, &r);
	assert_int_equal(lat, 1);

	/* still moving: refused */
	synthetic_separation(&r.cfg.model, 30.0, 0.24, 3.0, 3.010, &in);
	rig_step(&r, &in);
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 0);
	assert_true(rout.active_causes & BIT(PAM_CAUSE_LOAD_SEPARATION));
	assert_int_equal(rout.state, PAM_SAFETY_TRIPPED);
	assert_false(rout.transition);

	/* comes to rest at x = 0.3 holding only m_M (T = m_M K g) */
	memset(&in, 0, sizeof in);
	synthetic_healthy(&in);
	in.x_m = 0.30;
	in.p_Pa = 5e5;
	in.accel_valid = true;
	in.muscle_force_N = 10.0 * 5.0 * 9.8;
	double t = 3.1;
	for (int k = 0; k < 400; k++, t += 1e-3) {
		in.t_s = t;
		rig_step(&r, &in);
		assert_int_equal(r.out.state, PAM_SAFETY_TRIPPED);
	}
	/* 0.4 s at rest < 0.5 s: still present */
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 0);
	for (int k = 0; k < 200; k++, t += 1e-3) {
		in.t_s = t;
		rig_step(&r, &in);
	}
	assert_int_equal(r.out.active_causes, 0);
	assert_int_equal(r.out.state, PAM_SAFETY_TRIPPED); /* latched */
	assert_true(r.out.engage_damper);
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 1);
	assert_true(rout.transition);
	assert_int_equal(rout.event.from, PAM_SAFETY_TRIPPED);
	assert_int_equal(rout.event.to, PAM_SAFETY_NORMAL);
	assert_int_equal(rout.event.cause, PAM_CAUSE_LOAD_SEPARATION);
	assert_int_equal(rout.state, PAM_SAFETY_NORMAL);
	assert_false(rout.engage_damper);
	assert_false(rout.override_valve);

	in.t_s = t;
	assert_int_equal(rig_step(&r, &in), 0);
	assert_false(r.out.load_estimate_valid); /* at rest: relearnt once it moves */
	/* the empty arm lifts and lowers normally: no trip, and the baseline is
	 * the empty arm's from its first valid balance on */
	bool relearnt = false;
	for (int k = 0; k <= 7000; k++) {
		synthetic_lift_lower(&r.cfg.model, 0.0, k * 1e-3, &in);
		in.t_s = t + 1e-3 + k * 1e-3;
		assert_int_equal(rig_step(&r, &in), 0);
		if (r.out.load_estimate_valid && !relearnt) {
			relearnt = true;
			assert_true(fabs(r.out.load_baseline_kg - 0.0) < 1e-6);
		}
	}
	assert_true(relearnt);
	assert_true(fabs(r.out.load_baseline_kg - 0.0) < 1e-6);
	/* and a second separation is caught against the new baseline: the
	 * operator declares a 30 kg load picked up at rest */
	pam_safety_declare_load(&r.s, 30.0);
	double t1 = in.t_s + 1.0;
	for (int k = 0; k < 100; k++) {
		synthetic_separation(&r.cfg.model, 30.0, 0.24, t1 + 0.05, t1 + k * 1e-3, &in);
		if (rig_step(&r, &in))
			break;
	}
	assert_int_equal(r.out.state, PAM_SAFETY_TRIPPED);
	assert_int_equal(r.out.cause, PAM_CAUSE_LOAD_SEPARATION);
	assert_true(fabs(in.t_s - (t1 + 0.051)) < 1e-9);
}

/* ---- over-speed ---- */

static void test_overspeed_debounce(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	rig_init(&r, 10000);
	assert_int_equal(r.cfg.overspeed_debounce, 10); /* 1 ms at 10 kHz */
	memset(&in, 0, sizeof in);
	synthetic_healthy(&in);
	in.x_m = 0.1;
	in.p_Pa = 5e5;
	in.accel_valid = true;
	in.muscle_force_N = 40 * 5 * 9.8 + 1000 * 0.65; /* balanced: no separation */
	/* 9 periods over 3 m/s (X_M' = 3.25), then one under: quiet */
	for (int k = 0; k < 9; k++) {
		in.t_s = k * 1e-4;
		in.v_m_s = 0.65;
		assert_int_equal(rig_step(&r, &in), 0);
	}
	in.v_m_s = 0.55;
	in.muscle_force_N = 40 * 5 * 9.8 + 1000 * 0.55;
	assert_int_equal(rig_step(&r, &in), 0);
	/* 10 in a row: trips on the 10th, downwards too (|X_M'|) */
	in.v_m_s = -0.65;
	in.muscle_force_N = 40 * 5 * 9.8 - 1000 * 0.65;
	for (int k = 0; k < 10; k++) {
		in.t_s += 1e-4;
		int tr = rig_step(&r, &in);
		assert_int_equal(tr, k == 9);
	}
	assert_int_equal(r.out.cause, PAM_CAUSE_OVERSPEED);
	assert_true(fabs(r.out.event.value - 3.25) < 1e-12);
	assert_true(fabs(r.out.event.bound - 3.0) < 1e-12);
	assert_true(fabs(r.out.event.arm_velocity_m_s + 3.25) < 1e-12);
	assert_true(r.out.engage_damper);
	assert_false(r.out.override_valve);
	assert_false(r.out.block_commands);
	/* gone once slow again; reset then works */
	in.v_m_s = 0.0;
	in.muscle_force_N = 40 * 5 * 9.8;
	struct pam_safety_output rout;
	in.t_s += 1e-4;
	rig_step(&r, &in);
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 1);
	assert_int_equal(rout.state, PAM_SAFETY_NORMAL);
}

/* ---- watchdog ---- */

static void test_watchdog(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	struct pam_safety_output rout;
	rig_init(&r, 1000);
	memset(&in, 0, sizeof in);
	synthetic_healthy(&in);
	in.p_Pa = 1e5;
	in.accel_valid = true;
	/* no controller yet: command_age < 0 for 10 s, not armed, no trip */
	in.command_age_s = -1.0;
	for (int k = 0; k < 10000; k++) {
		in.t_s = k * 1e-3;
		assert_int_equal(rig_step(&r, &in), 0);
	}
	/* a first command arrives, then the controller dies */
	double t0 = 10.0;
	int tripped_at = -1;
	for (int k = 0; k < 200; k++) {
		in.t_s = t0 + k * 1e-3;
		in.command_age_s = k * 1e-3;
		if (rig_step(&r, &in)) {
			tripped_at = k;
			break;
		}
	}
	/* first period with age > 100 ms: 101 ms */
	assert_int_equal(tripped_at, 101);
	assert_int_equal(r.out.cause, PAM_CAUSE_WATCHDOG);
	assert_true(r.out.event.value > r.out.event.bound);
	assert_true(r.out.override_valve);
	assert_int_equal(r.out.valve_mode, PAM_SAFETY_VALVE_HOLD);
	assert_true(r.out.block_commands);
	assert_false(r.out.engage_damper);
	/* still stale: refused */
	in.command_age_s = 0.3;
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 0);
	assert_true(rout.active_causes & BIT(PAM_CAUSE_WATCHDOG));
	assert_true(rout.block_commands);
	/* a controller is back (commands received, not applied): reset */
	in.command_age_s = 0.001;
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 1);
	assert_true(rout.transition);
	assert_false(rout.block_commands);
	/* the DDS deadline missed trips by itself */
	in.t_s += 1e-3;
	in.deadline_missed = true;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_int_equal(r.out.cause, PAM_CAUSE_WATCHDOG);
	/* once armed, "no command" (age < 0) is stale too */
	rig_init(&r, 1000);
	in.deadline_missed = false;
	in.command_age_s = 0.0;
	assert_int_equal(rig_step(&r, &in), 0);
	in.command_age_s = -1.0;
	assert_int_equal(rig_step(&r, &in), 1);
	/* a safe command other than HOLD is applied as configured */
	char msg[200];
	rig_init(&r, 1000);
	assert_int_equal(pam_safety_config_set(&r.cfg, "safe_valve", "prop:-0.25", msg, sizeof msg), 0);
	in.command_age_s = 0.0;
	rig_step(&r, &in);
	in.command_age_s = 0.11;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_true(r.out.override_valve);
	assert_int_equal(r.out.valve_mode, PAM_SAFETY_VALVE_PROPORTIONAL);
	assert_true(fabs(r.out.valve_u + 0.25) < 1e-12);
}

/* ---- limits ---- */

static void at_rest_mid(struct pam_safety_inputs *in, double t)
{
	memset(in, 0, sizeof *in);
	synthetic_healthy(in);
	in->t_s = t;
	in->x_m = 0.2;
	in->p_Pa = 6e5;
	in->accel_valid = true;
	in->muscle_force_N = 40 * 5 * 9.8;
}

static void expect_trip(struct rig *r, struct pam_safety_inputs *in, enum pam_trip_cause c,
			uint32_t actions)
{
	int tr = rig_step(r, in);
	if (tr != 1 || r->out.cause != c)
		fail_msg("expected a %s trip, got transition %d cause %s", pam_trip_cause_name(c), tr,
			 pam_trip_cause_name(r->out.cause));
	assert_int_equal(r->out.event.actions, actions);
	assert_true(r->out.active_causes & BIT(c));
}

static void test_limits(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;

	/* pressure: 0.65 MPa gauge = 7.5e5 Pa absolute */
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	in.p_Pa = 7.49e5;
	assert_int_equal(rig_step(&r, &in), 0);
	in.p_Pa = 7.51e5;
	expect_trip(&r, &in, PAM_CAUSE_PRESSURE_LIMIT, PAM_ACTION_VALVE_HOLD);
	assert_true(fabs(r.out.event.bound - 7.5e5) < 1e-6);
	assert_true(fabs(r.out.event.p_Pa - 7.51e5) < 1e-6);
	assert_true(r.out.override_valve);
	assert_int_equal(r.out.valve_mode, PAM_SAFETY_VALVE_HOLD);

	/* stroke: near the upper stop (x > 0.33) and moving up faster than 0.1 m/s */
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	in.x_m = 0.335;
	in.v_m_s = 0.05; /* slow: fine */
	in.muscle_force_N += 1000 * 0.05;
	assert_int_equal(rig_step(&r, &in), 0);
	in.x_m = 0.32; /* fast but not near: fine */
	in.v_m_s = 0.3;
	in.muscle_force_N = 40 * 5 * 9.8 + 1000 * 0.3;
	in.t_s += 1e-3;
	assert_int_equal(rig_step(&r, &in), 0);
	in.x_m = 0.335;
	in.t_s += 1e-3;
	expect_trip(&r, &in, PAM_CAUSE_STROKE_LIMIT, PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD);
	assert_true(fabs(r.out.event.bound - 0.33) < 1e-12);

	/* arm position out of [-0.05, 1.8] */
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	in.x_m = 1.81 / 5.0; /* beyond the contraction limit: a sensor fault */
	in.accel_valid = false;
	expect_trip(&r, &in, PAM_CAUSE_POSITION_LIMIT, PAM_ACTION_VALVE_HOLD);
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	in.x_m = -0.011;
	expect_trip(&r, &in, PAM_CAUSE_POSITION_LIMIT, PAM_ACTION_VALVE_HOLD);
	assert_true(fabs(r.out.event.bound + 0.05) < 1e-12);

	/* the auto bounds follow the machine: a 3 m muscle (x_max 0.75 m) and
	 * a 0.7 MPa gauge supply */
	rig_init(&r, 1000);
	r.cfg.model.x_max_m = 0.75;
	r.cfg.model.p_supply_Pa = 0.8e6;
	at_rest_mid(&in, 0);
	in.x_m = 0.6; /* X_M = 3.0 m */
	in.p_Pa = 0.84e6;
	assert_int_equal(rig_step(&r, &in), 0);
	in.p_Pa = 0.86e6;
	in.t_s += 1e-3;
	expect_trip(&r, &in, PAM_CAUSE_PRESSURE_LIMIT, PAM_ACTION_VALVE_HOLD);
	assert_true(fabs(r.out.event.bound - 0.85e6) < 1e-6);
	rig_init(&r, 1000);
	r.cfg.model.x_max_m = 0.75;
	at_rest_mid(&in, 0);
	in.x_m = 0.761; /* X_M 3.805 > 5 * 0.75 + 0.05 */
	expect_trip(&r, &in, PAM_CAUSE_POSITION_LIMIT, PAM_ACTION_VALVE_HOLD);
	assert_true(fabs(r.out.event.bound - 3.8) < 1e-12);

	/* limits off: quiet */
	char msg[200];
	rig_init(&r, 1000);
	assert_int_equal(pam_safety_config_set(&r.cfg, "limits_enabled", "false", msg, sizeof msg), 0);
	at_rest_mid(&in, 0);
	in.p_Pa = 9e5;
	assert_int_equal(rig_step(&r, &in), 0);
}

/* a broken sensor (NaN) trips rather than hides */
static void test_nan_inputs_trip(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	in.v_m_s = NAN;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_int_equal(r.out.cause, PAM_CAUSE_OVERSPEED);
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	in.p_Pa = NAN;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_int_equal(r.out.cause, PAM_CAUSE_PRESSURE_LIMIT);
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	in.x_m = NAN;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_true(r.out.active_causes & BIT(PAM_CAUSE_POSITION_LIMIT));
}

/* ---- CAN flags and the residual ---- */

static void test_can_and_residual(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	const uint32_t safe_block = PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS;
	struct {
		bool *flag;
		enum pam_trip_cause cause;
	} flags[] = {
		{&in.can_heartbeat_lost, PAM_CAUSE_CAN_HEARTBEAT},
		{&in.can_bus_off, PAM_CAUSE_CAN_BUS_OFF},
		{&in.can_error_passive, PAM_CAUSE_CAN_ERROR_PASSIVE},
		{&in.can_pdo_stale, PAM_CAUSE_CAN_STALE_PDO},
	};
	for (size_t i = 0; i < 4; i++) {
		rig_init(&r, 1000);
		at_rest_mid(&in, 0);
		assert_int_equal(rig_step(&r, &in), 0);
		*flags[i].flag = true;
		in.t_s = 1e-3;
		expect_trip(&r, &in, flags[i].cause, safe_block);
		assert_true(r.out.block_commands);
		/* present while the flag is: reset refused, then accepted */
		struct pam_safety_output rout;
		assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 0);
		*flags[i].flag = false;
		assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 1);
	}
	/* residual: 20 ms debounce at 1 kHz */
	rig_init(&r, 1000);
	assert_int_equal(r.cfg.residual_debounce, 20);
	at_rest_mid(&in, 0);
	in.residual_x_m = -0.006;
	for (int k = 0; k < 20; k++) {
		in.t_s = k * 1e-3;
		int tr = rig_step(&r, &in);
		assert_int_equal(tr, k == 19);
	}
	assert_int_equal(r.out.cause, PAM_CAUSE_RESIDUAL);
	assert_true(fabs(r.out.event.value - 0.006) < 1e-12);
	/* CAN off: the flags are ignored */
	char msg[200];
	rig_init(&r, 1000);
	assert_int_equal(pam_safety_config_set(&r.cfg, "can_enabled", "off", msg, sizeof msg), 0);
	at_rest_mid(&in, 0);
	in.can_bus_off = true;
	assert_int_equal(rig_step(&r, &in), 0);
}

/* ---- the state machine ---- */

static void test_first_cause_latched_and_actions_merge(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	rig_init(&r, 1000);
	at_rest_mid(&in, 0);
	/* pressure and bus-off in the same period: the list puts the limit first */
	in.p_Pa = 8e5;
	in.can_bus_off = true;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_int_equal(r.out.cause, PAM_CAUSE_PRESSURE_LIMIT);
	assert_int_equal(r.out.event.active_causes,
			 BIT(PAM_CAUSE_PRESSURE_LIMIT) | BIT(PAM_CAUSE_CAN_BUS_OFF));
	/* both causes' actions; HOLD wins over the safe command */
	assert_int_equal(r.out.actions,
			 PAM_ACTION_VALVE_HOLD | PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS);
	assert_int_equal(r.out.valve_mode, PAM_SAFETY_VALVE_HOLD);
	/* a later over-speed adds the damper, no new event, first cause kept */
	in.p_Pa = 6e5;
	in.can_bus_off = false;
	in.v_m_s = 0.7;
	in.muscle_force_N = 40 * 5 * 9.8 + 700;
	in.t_s = 1e-3;
	assert_int_equal(rig_step(&r, &in), 0);
	assert_false(r.out.transition);
	assert_int_equal(r.out.cause, PAM_CAUSE_PRESSURE_LIMIT);
	assert_true(r.out.engage_damper);
	assert_true(r.out.latched_causes & BIT(PAM_CAUSE_OVERSPEED));
	assert_int_equal(r.s.trips, 1);
	/* reset while over-speed: refused; after: NORMAL, everything released */
	struct pam_safety_output rout;
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 0);
	in.v_m_s = 0.0;
	in.muscle_force_N = 40 * 5 * 9.8;
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 1);
	assert_int_equal(rout.event.cause, PAM_CAUSE_PRESSURE_LIMIT);
	assert_int_equal(rout.actions, 0);
	assert_false(rout.engage_damper || rout.override_valve || rout.block_commands);
	/* reset in NORMAL: no transition, no event */
	assert_int_equal(pam_safety_reset(&r.s, &r.cfg, &in, &rout), 0);
	assert_int_equal(rout.state, PAM_SAFETY_NORMAL);
	assert_false(rout.transition);
	/* a second trip counts */
	in.p_Pa = 8e5;
	in.t_s = 2e-3;
	assert_int_equal(rig_step(&r, &in), 1);
	assert_int_equal(r.s.trips, 2);
}

/* configured actions are what a trip does; "none" trips and latches only */
static void test_configured_actions(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	char msg[200];
	rig_init(&r, 1000);
	assert_int_equal(pam_safety_config_set(&r.cfg, "actions.pressure_limit", "damper, block",
					       msg, sizeof msg), 0);
	at_rest_mid(&in, 0);
	in.p_Pa = 8e5;
	expect_trip(&r, &in, PAM_CAUSE_PRESSURE_LIMIT, PAM_ACTION_DAMPER | PAM_ACTION_BLOCK_COMMANDS);
	assert_true(r.out.engage_damper && r.out.block_commands);
	assert_false(r.out.override_valve);
	rig_init(&r, 1000);
	assert_int_equal(pam_safety_config_set(&r.cfg, "actions.pressure_limit", "none", msg,
					       sizeof msg), 0);
	expect_trip(&r, &in, PAM_CAUSE_PRESSURE_LIMIT, 0);
	assert_int_equal(r.out.state, PAM_SAFETY_TRIPPED);
	assert_false(r.out.engage_damper || r.out.override_valve || r.out.block_commands);
}

/* the whole normal cycle with a controller that keeps sending, at 100 Hz
 * with a 10 Hz controller (age up to 0.1 s): the default watchdog at
 * 100 Hz is 0.1 s, on the edge; with 0.15 s it must not trip */
static void test_watchdog_slow_controller(void **state)
{
	(void)state;
	struct rig r;
	struct pam_safety_inputs in;
	char msg[200];
	rig_init(&r, 100);
	assert_true(fabs(r.cfg.watchdog_timeout_s - 0.1) < 1e-12);
	assert_int_equal(pam_safety_config_set(&r.cfg, "watchdog_timeout_s", "0.15", msg, sizeof msg), 0);
	for (int k = 0; k <= 700; k++) {
		synthetic_lift_lower(&r.cfg.model, 30.0, k * 0.01, &in);
		in.command_age_s = fmod(k * 0.01, 0.1);
		assert_int_equal(rig_step(&r, &in), 0);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lift_lower_quiet_all_rates),
		cmocka_unit_test(test_separation_one_period),
		cmocka_unit_test(test_separation_threshold),
		cmocka_unit_test(test_separation_by_acceleration),
		cmocka_unit_test(test_separation_skips_stops),
		cmocka_unit_test(test_separation_reset_relearns),
		cmocka_unit_test(test_overspeed_debounce),
		cmocka_unit_test(test_watchdog),
		cmocka_unit_test(test_watchdog_slow_controller),
		cmocka_unit_test(test_limits),
		cmocka_unit_test(test_nan_inputs_trip),
		cmocka_unit_test(test_can_and_residual),
		cmocka_unit_test(test_first_cause_latched_and_actions_merge),
		cmocka_unit_test(test_configured_actions),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
