/* test_model.c - the building blocks against independent forms of the same
 * equations: D = D0 sin a / sin a0 vs eq. (1)'s tan form, dV/dx vs a finite
 * difference of eq. (4), the pressure part of T vs the ideal braided-muscle
 * force, T at rest vs Tondu-Lopez's cone at eps = 0, linearity of T in p,
 * the flow law's signs and scaling, and the damper readings. */
#include "pam_model.h"
#include "plant_test_util.h"

static void test_geometry(void **state)
{
	struct pam_muscle mu;
	struct pam_muscle_consts mc;
	struct pam_error err = {0};
	(void)state;
	assert_int_equal(pam_muscle_preset("DMSP-40", 1.4, &mu, &err), PAM_OK);
	pam_muscle_consts_init(&mu, &mc);
	for (double x = 0.0; x <= 0.35; x += 0.025) {
		struct pam_geometry g, gp, gm;
		pam_geometry_eval(&mu, &mc, x, &g);
		const double s = 1.0 - x / mu.L0_m;
		const double a = acos(s * cos(mu.alpha0_rad)); /* eq. (1) */
		const double D_tan = mu.D0_m * s * tan(a) / tan(mu.alpha0_rad);
		assert_true(fabs(g.D_m - D_tan) < 1e-14);
		assert_true(fabs(pam_geometry_alpha(&g) - a) < 1e-12);
		const double V = M_PI * D_tan * D_tan / 4.0 * (mu.L0_m - x); /* eq. (4) */
		assert_true(fabs(g.V_m3 - V) < 1e-15);
		const double h = 1e-6;
		pam_geometry_eval(&mu, &mc, x + h, &gp);
		pam_geometry_eval(&mu, &mc, x - h, &gm);
		const double fd = (gp.V_m3 - gm.V_m3) / (2 * h);
		assert_true(fabs(g.dVdx_m2 - fd) < 1e-7 * fmax(1.0, fabs(fd)));
	}
	/* at rest the bladder has its nominal diameter */
	struct pam_geometry g0;
	pam_geometry_eval(&mu, &mc, 0.0, &g0);
	assert_true(fabs(g0.D_m - mu.D0_m) < 1e-15);
}

static void test_force(void **state)
{
	struct pam_muscle mu;
	struct pam_error err = {0};
	(void)state;
	assert_int_equal(pam_muscle_preset("DMSP-10", 0.4, &mu, &err), PAM_OK);
	const double pA = 1e5;
	const double ta0 = tan(mu.alpha0_rad);
	/* at rest the rigidity term vanishes and T is the cone force, which is
	 * also Tondu-Lopez at eps = 0: pi D0^2/4 dp (3 cos^2 a0 - 1)/sin^2 a0 */
	for (double pg = 0.1e6; pg <= 0.8e6; pg += 0.1e6) {
		const double T = pam_force(&mu, 0.0, pg + pA, pA);
		const double TL = pam_force_tondu_lopez(&mu, 0.0, pg, 1.0);
		assert_true(fabs(T - TL) < 1e-9 * TL);
	}
	/* the pressure part is the ideal braided muscle pi D^2 dp/(2 tan^2 a) - pi D0^2 dp/4 */
	for (double x = 0.0; x <= 0.1; x += 0.01) {
		struct pam_force_terms ft;
		pam_force_terms_at(&mu, x, &ft);
		const double s = 1.0 - x / mu.L0_m;
		const double a = acos(s * cos(mu.alpha0_rad));
		const double D = mu.D0_m * sin(a) / sin(mu.alpha0_rad);
		const double ideal = M_PI * D * D / (2.0 * tan(a) * tan(a)) -
				     M_PI * mu.D0_m * mu.D0_m / 4.0;
		assert_true(fabs(ft.pressure_m2 - ideal) < 1e-12);
		/* the rigidity part, eq. (5)'s bracket written out */
		const double B = M_PI * mu.D0_m *
				 ((s * tan(a) - ta0) / ta0 + ta0 * tan(a) * x / mu.L0_m) /
				 (ta0 * tan(a));
		assert_true(fabs(ft.rigidity_m - B) < 1e-12);
		/* T is linear in p (c = r p + q with p absolute) */
		const double T1 = pam_force(&mu, x, 2e5, pA), T2 = pam_force(&mu, x, 4e5, pA),
			     T3 = pam_force(&mu, x, 6e5, pA);
		assert_true(fabs((T3 - T2) - (T2 - T1)) < 1e-9 * fabs(T3));
		/* and falls with contraction at constant pressure */
		assert_true(pam_force(&mu, x + 0.01, 6e5, pA) < T3);
	}
	/* Tondu-Lopez k > 1 falls faster */
	assert_true(pam_force_tondu_lopez(&mu, 0.05, 5e5, 1.25) <
		    pam_force_tondu_lopez(&mu, 0.05, 5e5, 1.0));
}

static void test_flow(void **state)
{
	struct pam_params p;
	struct pam_model m;
	(void)state;
	pam_params_table5(&p);
	pam_model_init(&m, &p);
	const double pS = p.pneu.p_supply_Pa, pA = p.pneu.p_atm_Pa;
	const double f = M_PI * 0.01 * 0.01 / 4.0;
	/* eq. (3) fill branch: G = f sqrt((pS^2 - p^2)/(zeta R T)) */
	const double G = pam_valve_mass_flow(&m, PAM_VALVE_FILL, 0, 0, 3e5);
	assert_true(fabs(G - f * sqrt((pS * pS - 9e10) / (30.0 * 287.0 * 293.0))) < 1e-15);
	/* back-flow above the supply, no flow at it */
	assert_true(pam_valve_mass_flow(&m, PAM_VALVE_FILL, 0, 0, 8e5) < 0.0);
	assert_true(pam_valve_mass_flow(&m, PAM_VALVE_FILL, 0, 0, pS) == 0.0);
	/* exhaust: out of the bladder, n = 1 leaves the printed factor at 1 */
	const double Ge = pam_valve_mass_flow(&m, PAM_VALVE_EXHAUST, 0, 0, 3e5);
	assert_true(fabs(Ge + f * sqrt((9e10 - pA * pA) / (30.0 * 287.0 * 293.0))) < 1e-15);
	assert_true(pam_valve_mass_flow(&m, PAM_VALVE_HOLD, 0, 0, 3e5) == 0.0);
	/* proportional scales the area; u = 0 is closed */
	assert_true(fabs(pam_valve_mass_flow(&m, PAM_VALVE_PROPORTIONAL, 0.25, 0, 3e5) -
			 0.25 * G) < 1e-15);
	assert_true(fabs(pam_valve_mass_flow(&m, PAM_VALVE_PROPORTIONAL, -0.5, 0, 3e5) -
			 0.5 * Ge) < 1e-15);
	assert_true(pam_valve_mass_flow(&m, PAM_VALVE_PROPORTIONAL, 0.0, 0, 3e5) == 0.0);
	/* a leak is an orifice to atmosphere with the same law */
	assert_true(fabs(pam_valve_mass_flow(&m, PAM_VALVE_HOLD, 0, f, 3e5) - Ge) < 1e-15);
	/* n = 1.4: the printed exhaust factor (p/pS)^((n-1)/(2n)) */
	struct pam_error err = {0};
	assert_int_equal(pam_params_set(&p, "n", "1.4", &err), PAM_OK);
	pam_model_init(&m, &p);
	const double Ge14 = pam_valve_mass_flow(&m, PAM_VALVE_EXHAUST, 0, 0, 3e5);
	assert_true(fabs(Ge14 - Ge * pow(3e5 / pS, 0.4 / 2.8)) < 1e-15);
}

static void test_damper_and_inertia(void **state)
{
	struct pam_params p;
	(void)state;
	pam_params_table5(&p);
	assert_true(pam_damper_force(&p.manip, false, 1.0) == 0.0);
	assert_true(pam_damper_force(&p.manip, true, -0.5) == -1300.0 * 0.25);
	p.manip.damper_velocity = PAM_DAMPER_ON_ARM;
	assert_true(pam_damper_force(&p.manip, true, 0.5) == 1300.0 * 2.5 * 2.5);
	assert_true(pam_inertia_factor(&p.manip) == 1.0);
	p.manip.inertia = PAM_INERTIA_PRINTED;
	assert_true(pam_inertia_factor(&p.manip) == 5.0);
	p.manip.inertia = PAM_INERTIA_LEVER;
	assert_true(pam_inertia_factor(&p.manip) == 25.0);
	/* the operator's Q at the load point reaches the muscle as K Q */
	struct pam_inputs in;
	pam_inputs_default(&p, &in);
	const double F0 = pam_net_force(&p.manip, &in, 2000.0, 0.0);
	in.operator_force_N = 10.0;
	assert_true(fabs(pam_net_force(&p.manip, &in, 2000.0, 0.0) - F0 - 50.0) < 1e-12);
	assert_true(fabs(F0 - (2000.0 - 40.0 * 5.0 * 9.8)) < 1e-12);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_geometry),
		cmocka_unit_test(test_force),
		cmocka_unit_test(test_flow),
		cmocka_unit_test(test_damper_and_inertia),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
