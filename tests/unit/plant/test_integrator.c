/* test_integrator.c - pam_plant_step(): the fixed 1 kHz step against a
 * tight-tolerance reference (rtol 1e-10), rates, the stops and contact
 * modes, valve modes (proportional = fill / exhaust / hold at u = 1 / -1 /
 * 0), gas conservation in HOLD, the leak, operator force, input validation
 * (state untouched) and the restore on a solver failure. */
#include <stdlib.h>

#include "pam_model.h"
#include "plant_test_util.h"

static struct pam_plant *make_plant(const struct pam_params *p, int kind, double rtol)
{
	struct pam_integrator_cfg cfg;
	struct pam_plant *pl = NULL;
	struct pam_error err = {0};

	pam_integrator_cfg_default(&cfg);
	cfg.kind = (enum pam_integrator_kind)kind;
	cfg.rtol = rtol;
	if (pam_plant_create(p, &cfg, &pl, &err) != PAM_OK)
		fail_msg("create: %s", err.msg);
	return pl;
}

static void step_ok(struct pam_plant *pl, const struct pam_inputs *in, double dt)
{
	struct pam_error err = {0};
	if (pam_plant_step(pl, in, dt, &err) != PAM_OK)
		fail_msg("step at t = %g: %s", pam_plant_state(pl)->t_s, err.msg);
}

/* X_M(t) of lift-lower at 1 kHz sample instants for one integrator setup. */
static void lift_lower_trace(int kind, double rtol, double rate_hz,
			     double *X, int n)
{
	struct pam_params p;
	pam_params_table5(&p);
	struct pam_plant *pl = make_plant(&p, kind, rtol);
	struct pam_inputs in;
	const int sub = (int)lround(rate_hz / 1000.0);
	pam_inputs_default(&p, &in);
	for (int k = 0; k < n; k++) {
		X[k] = p.manip.K * pam_plant_state(pl)->x_m;
		for (int s = 0; s < sub; s++) {
			in.valve = pam_plant_state(pl)->t_s < 4.0 - 1e-9 ? PAM_VALVE_FILL
									 : PAM_VALVE_EXHAUST;
			step_ok(pl, &in, 1.0 / rate_hz);
		}
	}
	pam_plant_destroy(pl);
}

#define TRACE_N 6000

static void test_fixed_step_accuracy(void **state)
{
	static double ref[TRACE_N], fixed[TRACE_N], fast[TRACE_N], bdf[TRACE_N], rk4[TRACE_N];
	(void)state;

	lift_lower_trace(PAM_INTEG_ERK_ADAPTIVE, 1e-10, 1000.0, ref, TRACE_N);
	lift_lower_trace(PAM_INTEG_RT, 1e-6, 1000.0, fixed, TRACE_N);
	lift_lower_trace(PAM_INTEG_RT, 1e-6, 10000.0, fast, TRACE_N);
	lift_lower_trace(PAM_INTEG_CVODE_BDF, 1e-10, 1000.0, bdf, 4000);
	lift_lower_trace(PAM_INTEG_ERK_RK4, 1e-6, 1000.0, rk4, TRACE_N);
	double peak = 0.0, e_fixed = 0.0, e_fast = 0.0, e_refs = 0.0, e_rk4 = 0.0;
	for (int k = 0; k < TRACE_N; k++) {
		peak = fmax(peak, fabs(ref[k]));
		e_fixed = fmax(e_fixed, fabs(fixed[k] - ref[k]));
		e_fast = fmax(e_fast, fabs(fast[k] - ref[k]));
		e_rk4 = fmax(e_rk4, fabs(rk4[k] - ref[k]));
		if (k < 4000)
			e_refs = fmax(e_refs, fabs(bdf[k] - ref[k]));
	}
	print_message("  lift-lower X_M, max |error| vs ERK adaptive rtol 1e-10 (peak %.4f m):\n"
		      "    fixed ERK 1 kHz  %.3g m (%.2g %% of peak)\n"
		      "    fixed ERK 10 kHz %.3g m\n"
		      "    fixed ERK, classic RK4 table, 1 kHz %.3g m\n"
		      "    CVODE BDF rtol 1e-10 (lift, 0-4 s) %.3g m\n",
		      peak, e_fixed, 100.0 * e_fixed / peak, e_fast, e_rk4, e_refs);
	assert_true(e_fixed <= 1e-3 * peak); /* issue 2: within 0.1 % */
	assert_true(e_fixed <= 1e-6);        /* benchmark target */
	assert_true(e_fast <= 1e-6);
	assert_true(e_rk4 <= 1e-3 * peak && e_rk4 <= 1e-6);
	assert_true(e_refs <= 1e-6); /* the two references agree */
}

static void test_stops_and_contact(void **state)
{
	struct pam_params p;
	struct pam_inputs in;
	struct pam_plant_stats st;
	(void)state;

	pam_params_table5(&p);
	struct pam_plant *pl = make_plant(&p, PAM_INTEG_RT, 1e-6);
	const struct pam_state *s = pam_plant_state(pl);
	const double xmax = p.muscle.max_contraction * p.muscle.L0_m;
	/* rest: on the lower stop, HOLD keeps it there */
	assert_int_equal(s->contact, PAM_CONTACT_LOWER);
	pam_inputs_default(&p, &in);
	for (int k = 0; k < 100; k++)
		step_ok(pl, &in, 1e-3);
	assert_int_equal(s->contact, PAM_CONTACT_LOWER);
	assert_true(s->x_m == 0.0 && s->v_m_s == 0.0 && s->p_Pa == p.pneu.p_atm_Pa);

	/* fill: lift-off exactly where T(0, p) reaches the load (eq. 5 at rest) */
	const double p_lift = (p.manip.load_kg + p.manip.moving_kg) * p.manip.K * p.manip.g_m_s2;
	struct pam_muscle mu = p.muscle;
	in.valve = PAM_VALVE_FILL;
	double p_before = s->p_Pa;
	while (s->contact == PAM_CONTACT_LOWER) {
		p_before = s->p_Pa;
		step_ok(pl, &in, 1e-3);
		assert_true(s->t_s < 1.0);
	}
	assert_true(pam_force(&mu, 0.0, p_before, p.pneu.p_atm_Pa) <= p_lift);
	assert_true(pam_force(&mu, 0.0, s->p_Pa, p.pneu.p_atm_Pa) >= p_lift);
	assert_true(s->x_m > 0.0 && s->v_m_s > 0.0);

	/* lose the load at the top: the arm hits the contraction limit and stays
	 * there, plastically (x = x_max exactly, x' = 0) */
	while (s->t_s < 3.0)
		step_ok(pl, &in, 1e-3);
	in.load_kg = 0.0;
	while (s->contact != PAM_CONTACT_UPPER) {
		step_ok(pl, &in, 1e-3);
		assert_true(s->t_s < 4.0);
	}
	for (int k = 0; k < 50; k++)
		step_ok(pl, &in, 1e-3);
	assert_int_equal(s->contact, PAM_CONTACT_UPPER);
	assert_true(s->x_m == xmax && s->v_m_s == 0.0);

	/* exhaust: leaves the upper stop, comes down, lands plastically */
	in.valve = PAM_VALVE_EXHAUST;
	in.load_kg = 30.0;
	step_ok(pl, &in, 1e-3);
	assert_int_equal(s->contact, PAM_CONTACT_NONE);
	while (s->contact != PAM_CONTACT_LOWER) {
		step_ok(pl, &in, 1e-3);
		assert_true(s->x_m >= 0.0 && s->x_m <= xmax);
		assert_true(s->t_s < 8.0);
	}
	assert_true(s->x_m == 0.0 && s->v_m_s == 0.0);
	pam_plant_get_stats(pl, &st);
	print_message("  stop events %llu (lift-off, upper stop, leave, landing)\n",
		      (unsigned long long)st.stop_events);
	assert_true(st.stop_events >= 4);

	/* the operator's hand force lifts the unpressurised arm off the stop
	 * once K Q exceeds the load: Q is at the load point, up positive */
	in.valve = PAM_VALVE_HOLD;
	const double T0 = pam_force(&mu, 0.0, s->p_Pa, p.pneu.p_atm_Pa);
	const double Q_balance = (p.manip.load_kg + p.manip.moving_kg) * p.manip.g_m_s2 -
				 T0 / p.manip.K;
	in.operator_force_N = Q_balance - 5.0;
	for (int k = 0; k < 20; k++)
		step_ok(pl, &in, 1e-3);
	assert_int_equal(s->contact, PAM_CONTACT_LOWER);
	in.operator_force_N = Q_balance + 5.0;
	step_ok(pl, &in, 1e-3);
	assert_int_equal(s->contact, PAM_CONTACT_NONE);
	step_ok(pl, &in, 1e-3);
	assert_true(s->x_m > 0.0);
	pam_plant_destroy(pl);
}

/* Runs 1.5 s from rest with the given valve and returns the final state. */
static struct pam_state run_valve(const struct pam_params *p, enum pam_valve_mode mode,
				  double u, double start_fill_s)
{
	struct pam_plant *pl = make_plant(p, PAM_INTEG_RT, 1e-6);
	struct pam_inputs in;
	pam_inputs_default(p, &in);
	for (int k = 0; k < 1500; k++) {
		const bool filling = k < (int)lround(start_fill_s * 1000.0);
		in.valve = filling ? PAM_VALVE_FILL : mode;
		in.valve_u = filling ? 0.0 : u;
		step_ok(pl, &in, 1e-3);
	}
	const struct pam_state s = *pam_plant_state(pl);
	pam_plant_destroy(pl);
	return s;
}

static void test_proportional_valve(void **state)
{
	struct pam_params p;
	(void)state;
	pam_params_table5(&p);
	const struct pam_state fill = run_valve(&p, PAM_VALVE_FILL, 0, 0);
	const struct pam_state pfill = run_valve(&p, PAM_VALVE_PROPORTIONAL, 1.0, 0);
	const struct pam_state half = run_valve(&p, PAM_VALVE_PROPORTIONAL, 0.5, 0);
	assert_true(fill.x_m == pfill.x_m && fill.p_Pa == pfill.p_Pa);
	assert_true(half.x_m > 0.0 && half.x_m < fill.x_m);
	const struct pam_state ex = run_valve(&p, PAM_VALVE_EXHAUST, 0, 0.8);
	const struct pam_state pex = run_valve(&p, PAM_VALVE_PROPORTIONAL, -1.0, 0.8);
	assert_true(ex.x_m == pex.x_m && ex.p_Pa == pex.p_Pa);
	const struct pam_state hold = run_valve(&p, PAM_VALVE_HOLD, 0, 0.8);
	const struct pam_state phold = run_valve(&p, PAM_VALVE_PROPORTIONAL, 0.0, 0.8);
	assert_true(hold.x_m == phold.x_m && hold.p_Pa == phold.p_Pa);
	const struct pam_state pexh = run_valve(&p, PAM_VALVE_PROPORTIONAL, -0.5, 0.8);
	assert_true(pexh.p_Pa < hold.p_Pa && pexh.p_Pa > ex.p_Pa);
}

/* HOLD: no gas crosses the valve, so p V^n stays constant while the muscle
 * moves (eq. 3 with G = 0); a leak makes the pressure fall. */
static void test_hold_conserves_gas_and_leak(void **state)
{
	for (int iso = 0; iso < 2; iso++) {
		struct pam_params p;
		struct pam_inputs in;
		struct pam_muscle_consts mc;
		struct pam_geometry g;
		struct pam_error err = {0};
		(void)state;

		pam_params_table5(&p);
		if (iso)
			assert_int_equal(pam_params_set(&p, "gas_index", "1.4", &err), PAM_OK);
		struct pam_plant *pl = make_plant(&p, PAM_INTEG_RT, 1e-6);
		const struct pam_state *s = pam_plant_state(pl);
		pam_inputs_default(&p, &in);
		in.valve = PAM_VALVE_FILL;
		for (int k = 0; k < 600; k++)
			step_ok(pl, &in, 1e-3);
		in.valve = PAM_VALVE_HOLD;
		in.load_kg = 10.0; /* moves the arm up with the valve closed */
		pam_muscle_consts_init(&p.muscle, &mc);
		pam_geometry_eval(&p.muscle, &mc, s->x_m, &g);
		const double n = p.pneu.gas_index;
		const double pv0 = s->p_Pa * pow(g.V_m3, n);
		const double x0 = s->x_m;
		double worst = 0.0;
		for (int k = 0; k < 500; k++) {
			step_ok(pl, &in, 1e-3);
			pam_geometry_eval(&p.muscle, &mc, s->x_m, &g);
			worst = fmax(worst, fabs(s->p_Pa * pow(g.V_m3, n) / pv0 - 1.0));
		}
		print_message("  HOLD, n = %g: moved %.1f mm, p V^n constant to %.2g\n", n,
			      1e3 * (s->x_m - x0), worst);
		assert_true(fabs(s->x_m - x0) > 5e-3);
		assert_true(worst < 1e-7);
		/* a leak in HOLD: d(p V^n)/dt = n R T G V^(n-1) < 0, so p V^n falls */
		in.leak_area_m2 = 1e-5;
		double prev = s->p_Pa * pow(g.V_m3, n);
		for (int k = 0; k < 200; k++) {
			step_ok(pl, &in, 1e-3);
			pam_geometry_eval(&p.muscle, &mc, s->x_m, &g);
			const double pv = s->p_Pa * pow(g.V_m3, n);
			assert_true(pv < prev);
			prev = pv;
		}
		assert_true(prev < 0.99 * pv0);
		pam_plant_destroy(pl);
	}
}

static void expect_bad(struct pam_plant *pl, const struct pam_inputs *in, double dt,
		       const char *field)
{
	struct pam_error err = {0};
	const struct pam_state before = *pam_plant_state(pl);
	struct pam_plant_stats a, b;
	pam_plant_get_stats(pl, &a);
	assert_int_equal(pam_plant_step(pl, in, dt, &err), PAM_ERR_INPUT);
	pam_plant_get_stats(pl, &b);
	print_message("  rejected: %s\n", err.msg);
	assert_non_null(strstr(err.msg, field));
	assert_non_null(strstr(err.msg, "must"));
	assert_true(memcmp(&before, pam_plant_state(pl), sizeof before) == 0);
	assert_true(b.rejected_inputs == a.rejected_inputs + 1);
	assert_true(b.periods == a.periods);
}

static void test_input_validation(void **state)
{
	struct pam_params p;
	struct pam_inputs good, in;
	(void)state;

	pam_params_table5(&p);
	struct pam_plant *pl = make_plant(&p, PAM_INTEG_RT, 1e-6);
	pam_inputs_default(&p, &good);
	good.valve = PAM_VALVE_FILL;
	for (int k = 0; k < 300; k++) /* moving, so "untouched" means something */
		step_ok(pl, &good, 1e-3);
	in = good, in.valve_u = NAN;
	expect_bad(pl, &in, 1e-3, "valve_u");
	in = good, in.valve = PAM_VALVE_PROPORTIONAL, in.valve_u = 1.5;
	expect_bad(pl, &in, 1e-3, "valve_u");
	in = good, in.valve = (enum pam_valve_mode)7;
	expect_bad(pl, &in, 1e-3, "valve");
	in = good, in.load_kg = -1.0;
	expect_bad(pl, &in, 1e-3, "load_kg");
	in = good, in.load_kg = INFINITY;
	expect_bad(pl, &in, 1e-3, "load_kg");
	in = good, in.operator_force_N = NAN;
	expect_bad(pl, &in, 1e-3, "operator_force_N");
	in = good, in.leak_area_m2 = -1e-6;
	expect_bad(pl, &in, 1e-3, "leak_area_m2");
	expect_bad(pl, &good, 1e-6, "dt");
	expect_bad(pl, &good, 0.2, "dt");
	expect_bad(pl, &good, NAN, "dt");
	/* and the plant runs on */
	step_ok(pl, &good, 1e-3);
	pam_plant_destroy(pl);

	/* m_M = 0 with the load gone: no moving mass left */
	pam_params_table4(1.5, 100.0, &p);
	pl = make_plant(&p, PAM_INTEG_RT, 1e-6);
	pam_inputs_default(&p, &in);
	in.load_kg = 0.0;
	expect_bad(pl, &in, 1e-3, "moving mass");
	pam_plant_destroy(pl);
}

static void test_reset_validation(void **state)
{
	struct pam_params p;
	struct pam_error err = {0};
	(void)state;
	pam_params_table5(&p);
	struct pam_plant *pl = make_plant(&p, PAM_INTEG_RT, 1e-6);
	struct pam_state s = {0.0, 0.1, 0.0, 5e5, PAM_CONTACT_NONE};
	assert_int_equal(pam_plant_reset(pl, &s, &err), PAM_OK);
	assert_true(pam_plant_state(pl)->x_m == 0.1);
	s.x_m = -0.01;
	assert_int_equal(pam_plant_reset(pl, &s, &err), PAM_ERR_INPUT);
	assert_non_null(strstr(err.msg, "x"));
	s.x_m = 0.1, s.contact = PAM_CONTACT_LOWER;
	assert_int_equal(pam_plant_reset(pl, &s, &err), PAM_ERR_INPUT);
	s.contact = PAM_CONTACT_NONE, s.p_Pa = NAN;
	assert_int_equal(pam_plant_reset(pl, &s, &err), PAM_ERR_INPUT);
	assert_non_null(strstr(err.msg, "p"));
	assert_true(pam_plant_state(pl)->x_m == 0.1); /* unchanged by the bad resets */
	assert_int_equal(pam_plant_reset(pl, NULL, &err), PAM_OK);
	assert_int_equal(pam_plant_state(pl)->contact, PAM_CONTACT_LOWER);
	pam_plant_destroy(pl);

	/* bad integrator configuration */
	struct pam_integrator_cfg cfg;
	pam_integrator_cfg_default(&cfg);
	cfg.h_max_s = 0.0;
	assert_int_equal(pam_plant_create(&p, &cfg, &pl, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "h_max"));
	assert_null(pl);
	/* bad parameters never make a plant */
	p.muscle.L0_m = -1.0;
	assert_int_equal(pam_plant_create(&p, NULL, &pl, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "L0"));
}

/* A setup an explicit 1 ms step cannot integrate (h / M = 1e5 1/s): the
 * fixed ERKStep RK4 kind fails with PAM_ERR_SOLVER and leaves the
 * period-start state; the real-time kind integrates it (implicitly). */
static void test_solver_failure_restores(void **state)
{
	struct pam_params p;
	struct pam_inputs in;
	struct pam_error err = {0};
	(void)state;

	pam_params_table5(&p);
	assert_int_equal(pam_params_set(&p, "h", "1e6", &err), PAM_OK);
	assert_int_equal(pam_params_set(&p, "m", "0", &err), PAM_OK);
	struct pam_plant *pl = make_plant(&p, PAM_INTEG_ERK_RK4, 1e-6);
	pam_inputs_default(&p, &in);
	in.valve = PAM_VALVE_FILL;
	int rc = PAM_OK;
	struct pam_state before = *pam_plant_state(pl);
	for (int k = 0; k < 5000 && rc == PAM_OK; k++) {
		before = *pam_plant_state(pl);
		rc = pam_plant_step(pl, &in, 1e-3, &err);
	}
	print_message("  failure: %s\n", err.msg);
	assert_int_equal(rc, PAM_ERR_SOLVER);
	assert_true(memcmp(&before, pam_plant_state(pl), sizeof before) == 0);
	assert_true(isfinite(pam_plant_state(pl)->x_m));
	pam_plant_destroy(pl);

	pl = make_plant(&p, PAM_INTEG_RT, 1e-6);
	for (int k = 0; k < 5000; k++)
		step_ok(pl, &in, 1e-3);
	const struct pam_state *s = pam_plant_state(pl);
	print_message("  real-time kind, same setup: x %.6f m, x' %.3g m/s, p %.0f Pa after 5 s\n",
		      s->x_m, s->v_m_s, s->p_Pa);
	assert_true(isfinite(s->x_m) && s->x_m >= 0.0 && s->x_m <= 0.35);
	pam_plant_destroy(pl);
}

/* The damper makes the motion stiff (d P_D / dx' = 2 k1 K^2 |x'| with the
 * damper on X_M'): engaged late, at full separation speed, a fixed 1 ms or
 * 10 ms Dormand-Prince step would diverge. The step shrinks while the damper
 * acts, so the run stays finite and the damper slows the arm. */
static void test_damper_engaged_late_stays_stable(void **state)
{
	(void)state;
	const double rates[] = {100.0, 250.0, 1000.0};
	for (unsigned r = 0; r < sizeof rates / sizeof rates[0]; r++) {
		struct pam_params p;
		struct pam_plant *pl;
		struct pam_inputs in;
		struct pam_outputs o;
		struct pam_error err;
		const double dt = 1.0 / rates[r];
		pam_params_table5(&p);
		p.manip.damper_velocity = PAM_DAMPER_ON_ARM;
		assert_int_equal(pam_plant_create(&p, NULL, &pl, &err), PAM_OK);
		pam_inputs_default(&p, &in);
		in.valve = PAM_VALVE_FILL;
		double peak = 0.0, peak_after_engage = 0.0;
		const int n = (int)(3.5 / dt + 0.5), sep = (int)(3.0 / dt + 0.5);
		const int engage = sep + (int)(0.004 / dt + 1.0); /* >= 4 ms late */
		for (int k = 0; k < n; k++) {
			if (k == sep)
				in.load_kg = 0.0;
			if (k == engage)
				in.damper_engaged = true;
			assert_int_equal(pam_plant_step(pl, &in, dt, &err), PAM_OK);
			pam_plant_outputs(pl, &o);
			assert_true(isfinite(o.arm_velocity_m_s) && isfinite(o.p_Pa));
			if (o.arm_velocity_m_s > peak)
				peak = o.arm_velocity_m_s;
			if (k > engage + (int)(0.05 / dt) && o.arm_velocity_m_s > peak_after_engage)
				peak_after_engage = o.arm_velocity_m_s;
		}
		printf("# damper on X_M' engaged %.0f ms after separation at %.0f Hz: peak %.3f m/s, "
		       "50 ms later <= %.3f m/s\n", (engage - sep) * dt * 1e3, rates[r], peak,
		       peak_after_engage);
		assert_true(peak < 5.95);             /* the undamped peak is 5.905 m/s */
		assert_true(peak_after_engage < 1.0); /* the damper holds the arm slow */
		pam_plant_destroy(pl);
	}
}

static void test_outputs(void **state)
{
	struct pam_params p;
	struct pam_inputs in;
	struct pam_outputs o;
	(void)state;
	pam_params_table5(&p);
	struct pam_plant *pl = make_plant(&p, PAM_INTEG_RT, 1e-6);
	pam_inputs_default(&p, &in);
	in.valve = PAM_VALVE_FILL;
	in.damper_engaged = true;
	for (int k = 0; k < 250; k++)
		step_ok(pl, &in, 1e-3);
	pam_plant_outputs(pl, &o);
	const struct pam_state *s = pam_plant_state(pl);
	assert_true(o.t_s == s->t_s && o.x_m == s->x_m && o.v_m_s == s->v_m_s);
	assert_true(fabs(o.arm_position_m - 5.0 * s->x_m) < 1e-15);
	assert_true(fabs(o.arm_velocity_m_s - 5.0 * s->v_m_s) < 1e-15);
	assert_true(fabs(o.force_N - pam_force(&p.muscle, s->x_m, s->p_Pa, 1e5)) < 1e-9);
	assert_true(fabs(o.damper_force_N - 1300.0 * s->v_m_s * fabs(s->v_m_s)) < 1e-9);
	assert_true(o.mass_flow_kg_s > 0.0);
	assert_true(o.volume_m3 > 0.0 && o.diameter_m > p.muscle.D0_m);
	assert_true(o.alpha_rad > p.muscle.alpha0_rad);
	/* the acceleration is the right-hand side of eq. (9) */
	const double a = (o.force_N - 40.0 * 5.0 * 9.8 - 1000.0 * s->v_m_s - o.damper_force_N) /
			 40.0;
	assert_true(fabs(o.arm_accel_m_s2 - 5.0 * a) < 1e-6);
	pam_plant_destroy(pl);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_fixed_step_accuracy),
		cmocka_unit_test(test_stops_and_contact),
		cmocka_unit_test(test_proportional_valve),
		cmocka_unit_test(test_hold_conserves_gas_and_leak),
		cmocka_unit_test(test_input_validation),
		cmocka_unit_test(test_reset_validation),
		cmocka_unit_test(test_solver_failure_restores),
		cmocka_unit_test(test_outputs),
		cmocka_unit_test(test_damper_engaged_late_stays_stable),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
