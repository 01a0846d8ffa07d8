/* test_paper.c - the figures of the "paper" reading (model-notes.md, table
 * "What this reading gives") with the paper's own number printed beside each:
 * lift-lower, separation peaks (undamped, damper on x' and on X_M') within
 * 2 %, Table 6 RMS <= 2 mm over 21 points, operator-force ranges within
 * 0.05 percentage points / 1 mm; and the mu = K, mu = K^2 and n = 1.4
 * options run and move the figures the way their physics says. */
#include "plant_test_util.h"
#include "pam_presets.h"
#include "pam_statics.h"

static void test_lift_lower(void **state)
{
	struct pam_run_result r;
	(void)state;
	util_run("lift-lower", NULL, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
	print_message("lift-lower, Table 5, 1 kHz fixed-step ERK:\n");
	util_check_rel("max_arm_position_m", r.fig.max_arm_position_m, 1.201, 0.02, "1.25 m");
	util_check_rel("max_arm_velocity_m_s", r.fig.max_arm_velocity_m_s, 2.475, 0.02,
		       "2.5 m/s");
	util_check_rel("lift_time_s", r.fig.lift_time_s, 1.329, 0.02, "1.4 s");
	util_check_rel("lower_time_s", r.fig.lower_time_s, 1.128, 0.02, "1.26 s");
	assert_true(isnan(r.fig.peak_arm_velocity_after_separation_m_s));
}

static void test_separation_peaks(void **state)
{
	struct pam_run_result r;
	static const char *const arm[] = {"damper_velocity=arm", NULL};
	(void)state;
	print_message("separation at 3 s (m 30 -> 0 kg):\n");
	util_run("separation", NULL, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
	util_check_rel("peak after separation, no damper",
		       r.fig.peak_arm_velocity_after_separation_m_s, 5.905, 0.02, "5.7 m/s");
	util_run("separation-damped", NULL, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
	util_check_rel("same, damper k1 = 1300 on x' (eq. 9)",
		       r.fig.peak_arm_velocity_after_separation_m_s, 3.52, 0.02, "1.5 m/s");
	util_run("separation-damped", arm, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
	util_check_rel("same, damper k1 = 1300 on X_M'",
		       r.fig.peak_arm_velocity_after_separation_m_s, 0.98, 0.02, "1.5 m/s");
}

static void test_table6(void **state)
{
	struct pam_muscle mu;
	struct pam_table6_result t6;
	struct pam_error err = {0};
	const struct pam_table6 *pt = &pam_table6_paper;
	(void)state;

	assert_int_equal(pam_muscle_preset("DMSP-10", 0.4, &mu, &err), PAM_OK);
	assert_int_equal(pam_table6_eval(&mu, 1e5, 9.8, &t6, &err), PAM_OK);
	print_message("Table 6 theory rows, DMSP-10-400 [mm] (pamsim / paper):\n");
	for (int i = 0; i < PAM_TABLE6_MASSES; i++) {
		print_message("  %.1f kg:", pt->load_kg[i]);
		for (int j = 1; j < PAM_TABLE6_PRESSURES; j++)
			print_message(" %5.1f/%4.1f", t6.x_mm[i][j], pt->x_theory_mm[i][j]);
		print_message("\n");
		assert_true(t6.x_mm[i][0] == 0.0); /* 0 MPa gauge: on the stop */
	}
	print_message("  RMS %.3f mm over %d points (reading: 1.49), worst %.2f mm at %.1f kg "
		      "%.1f MPa (reading: 4.6 mm, 2.5 kg at 0.7 MPa)\n",
		      t6.rms_mm, t6.points, t6.max_abs_mm, pt->load_kg[t6.worst_mass],
		      pt->p_gauge_MPa[t6.worst_pressure]);
	assert_int_equal(t6.points, 21);
	assert_true(t6.rms_mm <= 2.0);
	assert_true(fabs(t6.rms_mm - 1.49) <= 0.05);
	assert_true(fabs(t6.max_abs_mm - 4.6) <= 0.1);
}

struct range_want {
	const char *key;
	double lo, hi, tol; /* model-notes.md, tolerance in the figure's unit */
};

static void test_operator_force(void **state)
{
	/* model-notes.md: Fig. 8 at 50 N, m = 100 kg, L0 = 3.0 / 2.0 m -17.8..+18.5 /
	 * -12.1..+12.5 mm; Fig. 9 at 0.2 MPa -0.74..+0.77 %; Fig. 10 +-0.60 / +-0.45 /
	 * +-0.35 % */
	static const struct range_want want[] = {
		{"L0_3.0_m", -17.8, 18.5, 1.0},  {"L0_2.0_m", -12.1, 12.5, 1.0},
		{"p_0.2_MPa", -0.74, 0.77, 0.05}, {"m_100_kg", -0.60, 0.60, 0.05},
		{"m_150_kg", -0.45, 0.45, 0.05}, {"m_200_kg", -0.35, 0.35, 0.05},
	};
	struct pam_params base;
	struct pam_error err = {0};
	(void)state;

	pam_params_table4(1.5, 100.0, &base);
	print_message("operator force, correctable range at |Q| <= 50 N:\n");
	for (size_t w = 0; w < sizeof want / sizeof want[0]; w++) {
		const struct pam_opforce_case *c = NULL;
		for (int i = 0; i < pam_opforce_case_count; i++)
			if (strcmp(pam_opforce_cases[i].key, want[w].key) == 0)
				c = &pam_opforce_cases[i];
		assert_non_null(c);
		struct pam_opforce_result r;
		assert_int_equal(pam_opforce_case_eval(c, &base, &r, &err), PAM_OK);
		print_message("  %-8s %-12s pamsim %+7.3f..%+7.3f  reading %+6.2f..%+6.2f  "
			      "paper %g..%g %s\n",
			      c->figure, c->label, r.lo, r.hi, want[w].lo, want[w].hi, c->paper_lo,
			      c->paper_hi, c->relative ? "%" : "mm");
		assert_true(fabs(r.lo - want[w].lo) <= want[w].tol);
		assert_true(fabs(r.hi - want[w].hi) <= want[w].tol);
		/* the hand force at the range ends is exactly -50 / +50 N */
		struct pam_muscle mu = base.muscle;
		mu.L0_m = c->L0_m;
		const double F = r.load_kg * base.manip.g_m_s2;
		assert_true(fabs(pam_operator_force(&mu, 1e5, r.p_abs_Pa, F, c->x0_m,
						    r.range.dx_hi_m) - 50.0) < 1e-6);
		assert_true(fabs(pam_operator_force(&mu, 1e5, r.p_abs_Pa, F, c->x0_m,
						    r.range.dx_lo_m) + 50.0) < 1e-6);
	}
}

/* The readings the paper leaves open run too; their figures go to docs/model.md. */
static void test_options(void **state)
{
	static const char *const printed[] = {"inertia=printed", NULL};
	static const char *const lever[] = {"inertia=lever", NULL};
	static const char *const adiabatic[] = {"gas_index=1.4", NULL};
	struct pam_run_result base, r;
	(void)state;

	util_run("lift-lower", NULL, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &base);
	const struct {
		const char *name;
		const char *const *sets;
	} opts[] = {{"mu = K (printed)", printed}, {"mu = K^2 (lever)", lever},
		    {"n = 1.4", adiabatic}};
	for (size_t i = 0; i < 3; i++) {
		struct pam_run_result s;
		util_run("lift-lower", opts[i].sets, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
		util_run("separation", opts[i].sets, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &s);
		print_message("  %-18s max X_M %.3f m, max X_M' %.3f m/s, lift %.3f s, lower "
			      "%.3f s, separation peak %.3f m/s\n",
			      opts[i].name, r.fig.max_arm_position_m, r.fig.max_arm_velocity_m_s,
			      r.fig.lift_time_s, r.fig.lower_time_s,
			      s.fig.peak_arm_velocity_after_separation_m_s);
		assert_true(isfinite(r.fig.max_arm_position_m) && isfinite(r.fig.lift_time_s) &&
			    isfinite(r.fig.lower_time_s));
		assert_true(isfinite(s.fig.peak_arm_velocity_after_separation_m_s));
	}
	/* more inertia: a slower separation peak, more overshoot of the lift */
	util_run("separation", lever, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
	util_run("separation", NULL, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &base);
	assert_true(r.fig.peak_arm_velocity_after_separation_m_s <
		    0.6 * base.fig.peak_arm_velocity_after_separation_m_s);
	/* n = 1.4: faster pressure rise (factor n in eq. 3), so a faster lift */
	util_run("lift-lower", adiabatic, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
	util_run("lift-lower", NULL, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &base);
	assert_true(r.fig.lift_time_s < base.fig.lift_time_s);
	/* the static equilibrium does not depend on n: same height */
	assert_true(fabs(r.fig.max_arm_position_m - base.fig.max_arm_position_m) < 2e-3);
}

/* p_S = 0.7 MPa read as gauge (0.8 absolute) gives X_M = 1.35 m (model-notes.md). */
static void test_supply_gauge_reading(void **state)
{
	static const char *const gauge[] = {"p_S=0.7", NULL};
	struct pam_run_result r;
	(void)state;
	util_run("lift-lower", gauge, PAM_INTEG_RT, 1e-6, 1000.0, NULL, &r);
	util_check_rel("max X_M with p_S = 0.8 MPa abs", r.fig.max_arm_position_m, 1.35, 0.01,
		       "1.25 m");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lift_lower),     cmocka_unit_test(test_separation_peaks),
		cmocka_unit_test(test_table6),         cmocka_unit_test(test_operator_force),
		cmocka_unit_test(test_options),        cmocka_unit_test(test_supply_gauge_reading),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
