/* test_statics_fit.c - statics (equilibrium under a hanging load, holding
 * pressure, operator-force range incl. the stops) and the least-squares fit
 * of eq. (1): a force map made from known r, q, alpha0 plus Gaussian noise
 * must give them back. */
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "pam_fit.h"
#include "pam_statics.h"
#include "plant_test_util.h"

static void test_equilibrium(void **state)
{
	struct pam_muscle mu;
	struct pam_error err = {0};
	enum pam_contact c;
	double x;
	(void)state;
	assert_int_equal(pam_muscle_preset("DMSP-10", 0.4, &mu, &err), PAM_OK);
	const double pA = 1e5;
	for (double pg = 0.1e6; pg <= 0.7e6; pg += 0.1e6) {
		assert_int_equal(pam_equilibrium_contraction(&mu, pA, pg + pA, 5.0 * 9.8, &x, &c,
							     &err),
				 PAM_OK);
		assert_int_equal(c, PAM_CONTACT_NONE);
		assert_true(fabs(pam_force(&mu, x, pg + pA, pA) - 49.0) < 1e-6);
		/* the holding pressure at that x is the pressure again (closed form) */
		assert_true(fabs(pam_holding_pressure(&mu, pA, x, 49.0) - (pg + pA)) < 1e-3);
	}
	/* too heavy: rests on the lower stop; too light: at the contraction limit */
	assert_int_equal(pam_equilibrium_contraction(&mu, pA, 2e5, 1e4, &x, &c, &err), PAM_OK);
	assert_true(x == 0.0 && c == PAM_CONTACT_LOWER);
	assert_int_equal(pam_equilibrium_contraction(&mu, pA, 9e5, 1.0, &x, &c, &err), PAM_OK);
	assert_true(x == 0.1 && c == PAM_CONTACT_UPPER);
}

static void test_operator_range_stops(void **state)
{
	struct pam_muscle mu;
	struct pam_opforce_range r;
	struct pam_error err = {0};
	(void)state;
	assert_int_equal(pam_muscle_preset("DMSP-40", 1.5, &mu, &err), PAM_OK);
	const double pA = 1e5;
	const double F = 100.0 * 9.8;
	const double p = pam_holding_pressure(&mu, pA, 0.2, F);
	/* Q(0) = 0 at the holding pressure; Q rises with dx (lift needs a push) */
	assert_true(fabs(pam_operator_force(&mu, pA, p, F, 0.2, 0.0)) < 1e-9);
	assert_true(pam_operator_force(&mu, pA, p, F, 0.2, 0.01) > 0.0);
	assert_int_equal(pam_operator_range(&mu, pA, p, F, 0.2, 50.0, &r, &err), PAM_OK);
	assert_false(r.lo_at_stop || r.hi_at_stop);
	assert_true(r.dx_lo_m < 0.0 && r.dx_hi_m > 0.0);
	/* a huge allowed force: the range ends at the stops */
	assert_int_equal(pam_operator_range(&mu, pA, p, F, 0.2, 1e6, &r, &err), PAM_OK);
	assert_true(r.lo_at_stop && r.hi_at_stop);
	assert_true(fabs(r.dx_lo_m + 0.2) < 1e-15 && fabs(r.dx_hi_m - 0.175) < 1e-12);
	assert_int_equal(pam_operator_range(&mu, pA, p, F, 0.5, 50.0, &r, &err), PAM_ERR_PARAM);
	assert_non_null(strstr(err.msg, "x0"));
}

static size_t make_map(const struct pam_muscle *truth, double sigma, unsigned long seed,
		       struct pam_fit_point *pts, size_t cap)
{
	gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
	size_t n = 0;
	assert_non_null(rng);
	gsl_rng_set(rng, seed);
	for (int i = 0; i <= 10; i++) {
		for (int j = 1; j <= 6 && n < cap; j++) {
			const double x = 0.25 * truth->L0_m * i / 10.0;
			const double p = 0.1e6 * j + 1e5;
			const double T = pam_force(truth, x, p, 1e5);
			if (T < 0.0)
				continue; /* a muscle cannot push: not in a real map */
			pts[n++] = (struct pam_fit_point){x, p, T + gsl_ran_gaussian(rng, sigma)};
		}
	}
	gsl_rng_free(rng);
	return n;
}

/* A map whose unconstrained optimum lies at r < 0: the fit returns r = 0,
 * names the bound, and pam_params_set() accepts what it returns. */
static void test_fit_stays_in_bounds(void **state)
{
	struct pam_muscle start, truth;
	struct pam_fit_point pts[128];
	struct pam_fit_result res;
	struct pam_error err = {0};
	(void)state;

	assert_int_equal(pam_muscle_preset("DMSP-10", 0.25, &start, &err), PAM_OK);
	truth = start;
	truth.r_m = -3e-4; /* beyond the bound: pam_force() does not judge */
	truth.q_N_per_m = 2.3e3;
	const size_t n = make_map(&truth, 0.5, 7, pts, 128);
	for (int alpha = 0; alpha < 2; alpha++) {
		assert_int_equal(pam_fit_force_map(&start, 1e5, pts, n, alpha, &res, &err), PAM_OK);
		print_message("  r < 0 map%s: r %.6g m, q %.6g N/m, alpha0 %.4f deg, rms %.3f N, "
			      "active bounds 0x%x\n",
			      alpha ? " (alpha0 fitted)" : "", res.r_m, res.q_N_per_m,
			      res.alpha0_rad * 180 / M_PI, res.rms_N, res.active_bounds);
		assert_true(res.r_m == 0.0);
		assert_true(res.active_bounds & PAM_FIT_R_AT_LOWER);
		assert_true(res.q_N_per_m >= 0.0);
		struct pam_params p;
		char v[64];
		pam_params_table5(&p);
		snprintf(v, sizeof v, "%.17g", res.r_m);
		assert_int_equal(pam_params_set(&p, "r", v, &err), PAM_OK);
		snprintf(v, sizeof v, "%.17g", res.q_N_per_m);
		assert_int_equal(pam_params_set(&p, "q", v, &err), PAM_OK);
	}
	/* within the bounds nothing is reported */
	truth.r_m = 2.5e-3;
	const size_t m = make_map(&truth, 0.5, 8, pts, 128);
	assert_int_equal(pam_fit_force_map(&start, 1e5, pts, m, false, &res, &err), PAM_OK);
	assert_int_equal(res.active_bounds, 0);
}

static void test_fit_recovers(void **state)
{
	struct pam_muscle start, truth;
	struct pam_fit_point pts[128];
	struct pam_fit_result res;
	struct pam_error err = {0};
	(void)state;

	assert_int_equal(pam_muscle_preset("DMSP-20", 0.3, &start, &err), PAM_OK);
	truth = start;
	truth.r_m = 7.4e-3;
	truth.q_N_per_m = 1.3e3;
	truth.alpha0_rad = 23.5 * M_PI / 180.0;
	const double sigma = 2.0;
	const size_t n = make_map(&truth, sigma, 42, pts, 128);
	assert_true(n > 40);
	assert_int_equal(pam_fit_force_map(&start, 1e5, pts, n, true, &res, &err), PAM_OK);
	print_message("  fit r %.5g m (true %.5g), q %.5g N/m (true %.5g), alpha0 %.4f deg "
		      "(true 23.5), rms %.3f N (noise %.1f), max %.3f N, %zu points\n",
		      res.r_m, truth.r_m, res.q_N_per_m, truth.q_N_per_m,
		      res.alpha0_rad * 180 / M_PI, res.rms_N, sigma, res.max_residual_N, n);
	assert_true(fabs(res.r_m - truth.r_m) < 0.03 * truth.r_m);
	assert_true(fabs(res.q_N_per_m - truth.q_N_per_m) < 0.1 * truth.q_N_per_m);
	assert_true(fabs(res.alpha0_rad - truth.alpha0_rad) < 0.05 * M_PI / 180.0);
	assert_true(res.rms_N > 0.7 * sigma && res.rms_N < 1.3 * sigma);
	assert_true(res.max_residual_N >= res.rms_N);

	/* alpha0 fixed (at the truth): r and q alone, noise-free, exactly */
	start.alpha0_rad = truth.alpha0_rad;
	const size_t m = make_map(&truth, 0.0, 1, pts, 128);
	assert_int_equal(pam_fit_force_map(&start, 1e5, pts, m, false, &res, &err), PAM_OK);
	assert_true(fabs(res.r_m - truth.r_m) < 1e-6 * truth.r_m);
	assert_true(fabs(res.q_N_per_m - truth.q_N_per_m) < 1e-6 * truth.q_N_per_m);
	assert_true(res.alpha0_rad == truth.alpha0_rad && !res.fitted_alpha0);
	assert_true(res.rms_N < 1e-6);

	/* too few points, a point beyond the contraction limit */
	assert_int_equal(pam_fit_force_map(&start, 1e5, pts, 2, false, &res, &err), PAM_ERR_INPUT);
	pts[0].x_m = 1.0;
	assert_int_equal(pam_fit_force_map(&start, 1e5, pts, m, false, &res, &err), PAM_ERR_INPUT);
	assert_non_null(strstr(err.msg, "point 1"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_equilibrium),
		cmocka_unit_test(test_operator_range_stops),
		cmocka_unit_test(test_fit_recovers),
		cmocka_unit_test(test_fit_stays_in_bounds),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
