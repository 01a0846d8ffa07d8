/* test_headline.c - the incremental headline figures on synthetic traces with
 * known answers (first-order lift, linear lowering, a separation spike), the
 * thinning at high sample rates, undefined figures, and the JSON keys. */
#include <stdlib.h>

#include "plant_test_util.h"

static struct pam_headline h;

/* Lift X = A (1 - exp(-t/tau)) until the exhaust at 4 s, then down at 1 m/s. */
static void feed(double rate_hz, bool separation)
{
	const double A = 1.2, tau = 0.3;
	pam_headline_init(&h, NULL);
	pam_headline_command(&h, PAM_HL_FILL, 0.0);
	const long n = lround(6.0 * rate_hz);
	const double ref = A * (1.0 - exp(-4.0 / tau));
	for (long k = 0; k <= n; k++) {
		const double t = k / rate_hz;
		double X, V;
		if (separation && k == lround(3.0 * rate_hz))
			pam_headline_command(&h, PAM_HL_SEPARATION, t);
		if (k == lround(4.0 * rate_hz))
			pam_headline_command(&h, PAM_HL_EXHAUST, t);
		if (t <= 4.0) {
			X = A * (1.0 - exp(-t / tau));
			V = A / tau * exp(-t / tau);
			if (separation && t > 3.0)
				V += 7.0 * exp(-(t - 3.1) * (t - 3.1) / 0.001); /* spike */
		} else {
			X = fmax(0.0, ref - (t - 4.0));
			V = X > 0.0 ? -1.0 : 0.0;
		}
		pam_headline_sample(&h, t, X, V);
	}
}

static void test_known_trace(void **state)
{
	struct pam_headline_figures f;
	const double A = 1.2, tau = 0.3;
	const double e4 = exp(-4.0 / tau);
	const double ref = A * (1.0 - e4);
	/* A(e^{-t/tau} - e4) = 0.02 ref */
	const double t_settle = -tau * log(0.02 * (1.0 - e4) + e4);
	(void)state;

	feed(1000.0, false);
	pam_headline_figures(&h, &f);
	print_message("  lift %.6f s (exact %.6f), lower %.6f s (exact %.6f)\n", f.lift_time_s,
		      t_settle, f.lower_time_s, ref);
	assert_true(fabs(f.max_arm_position_m - ref) < 1e-12);
	assert_true(fabs(f.max_arm_velocity_m_s - A / tau) < 1e-12);
	assert_true(fabs(f.lift_time_s - t_settle) < 1e-5);
	assert_true(fabs(f.lower_time_s - ref) < 1e-9);
	assert_true(isnan(f.peak_arm_velocity_after_separation_m_s));

	/* 10 kHz: 40000 lift samples, thinned to stride 8, still within 1 ms */
	feed(10000.0, false);
	pam_headline_figures(&h, &f);
	assert_true(h.stride > 1);
	assert_true(fabs(f.lift_time_s - t_settle) < 1e-3);
	assert_true(fabs(f.max_arm_position_m - ref) < 1e-12); /* maxima are never thinned */
}

static void test_separation(void **state)
{
	struct pam_headline_figures f;
	(void)state;
	feed(1000.0, true);
	pam_headline_figures(&h, &f);
	/* the lift window ends at the separation: the spike is not a lift figure */
	assert_true(f.max_arm_velocity_m_s < 4.01);
	assert_true(fabs(f.peak_arm_velocity_after_separation_m_s - 7.0) < 0.01);
	assert_true(f.max_arm_position_m < 1.2);
}

static void test_undefined_and_json(void **state)
{
	struct pam_headline_figures f;
	char *buf = NULL;
	size_t len = 0;
	(void)state;

	pam_headline_init(&h, NULL);
	pam_headline_command(&h, PAM_HL_FILL, 0.0);
	for (int k = 0; k < 100; k++)
		pam_headline_sample(&h, k * 1e-3, k * 1e-3, 1.0);
	pam_headline_figures(&h, &f);
	assert_true(fabs(f.max_arm_position_m - 0.099) < 1e-12);
	assert_true(isnan(f.lift_time_s) && isnan(f.lower_time_s));
	FILE *m = open_memstream(&buf, &len);
	pam_headline_write_json(m, &f);
	fclose(m);
	print_message("  %s", buf);
	assert_string_equal(buf, "{\"max_arm_position_m\": 0.099, \"max_arm_velocity_m_s\": 1, "
				 "\"lift_time_s\": null, \"lower_time_s\": null, "
				 "\"peak_arm_velocity_after_separation_m_s\": null}\n");
	free(buf);

	/* samples before the fill command do not count */
	pam_headline_init(&h, NULL);
	pam_headline_sample(&h, 0.0, 5.0, 5.0);
	pam_headline_figures(&h, &f);
	assert_true(isnan(f.max_arm_position_m));

	/* operator-force members */
	struct pam_opforce_result res[16];
	for (int i = 0; i < pam_opforce_case_count; i++)
		res[i].lo = -(double)i, res[i].hi = (double)i;
	buf = NULL;
	m = open_memstream(&buf, &len);
	pam_headline_write_opforce_json(m, pam_opforce_cases, res, pam_opforce_case_count);
	fclose(m);
	print_message("  %s", buf);
	assert_non_null(strstr(buf, "{\"fig8_correctable_range_mm\": {\"L0_1.5_m\": [-0, 0], "));
	assert_non_null(strstr(buf, "\"fig9_correctable_range_pct\": {\"p_0.2_MPa\": [-3, 3]"));
	assert_non_null(strstr(buf, "\"fig10_correctable_range_pct\": {\"m_100_kg\": [-6, 6]"));
	free(buf);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_known_trace),
		cmocka_unit_test(test_separation),
		cmocka_unit_test(test_undefined_and_json),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
