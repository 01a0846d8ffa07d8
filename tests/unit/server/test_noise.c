/* test_noise.c - the seeded sensor-noise fault: the counter-based draws
 * (server/core/hil_noise.c) are a pure function of (seed, channel, period),
 * the same seed gives the same sequence and another seed another, 10^5
 * draws have the mean, sigma and tails of N(0, 1); in the core
 * (FAULT_SENSOR_NOISE) the measured x or p carries sigma times the draw of
 * its period, the fault's bit is set, and FAULT_CLEAR (or sigma 0) ends it. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "hil_core.h"
#include "hil_noise.h"

#define N_DRAWS 100000

static void test_same_seed_same_sequence(void **state)
{
	(void)state;
	for (uint64_t k = 0; k < 1000; k++) {
		assert_true(hil_noise_normal(7, 1, k) == hil_noise_normal(7, 1, k));
		assert_true(hil_noise_bits(7, 0, k) == hil_noise_bits(7, 0, k));
	}
	/* another seed, another channel, another period: other draws */
	unsigned same_seed = 0, same_channel = 0;
	for (uint64_t k = 0; k < 1000; k++) {
		same_seed += hil_noise_normal(7, 1, k) == hil_noise_normal(8, 1, k);
		same_channel += hil_noise_normal(7, 0, k) == hil_noise_normal(7, 1, k);
	}
	assert_int_equal(same_seed, 0);
	assert_int_equal(same_channel, 0);
	/* seed 0 and the largest seed are seeds like any other */
	assert_true(hil_noise_normal(0, 0, 0) != hil_noise_normal(0, 0, 1));
	assert_true(isfinite(hil_noise_normal(UINT64_MAX >> 1, 1, UINT64_MAX)));
}

/* mean and sigma within 5 standard errors, the tails where N(0,1) puts them,
 * neighbouring draws uncorrelated */
static void check_normal(uint64_t seed, uint32_t channel)
{
	double sum = 0, sum2 = 0, lag = 0, prev = 0;
	unsigned beyond2 = 0, beyond3 = 0;
	for (uint64_t k = 0; k < N_DRAWS; k++) {
		double z = hil_noise_normal(seed, channel, k);
		assert_true(isfinite(z) && fabs(z) < 8.6);
		sum += z;
		sum2 += z * z;
		lag += z * prev;
		prev = z;
		beyond2 += fabs(z) > 2.0;
		beyond3 += fabs(z) > 3.0;
	}
	double n = N_DRAWS, mean = sum / n, var = sum2 / n - mean * mean;
	if (!(fabs(mean) < 5.0 / sqrt(n)))
		fail_msg("seed %llu: mean %g", (unsigned long long)seed, mean);
	/* the variance of s^2 is 2 sigma^4 / n */
	if (!(fabs(var - 1.0) < 5.0 * sqrt(2.0 / n)))
		fail_msg("seed %llu: variance %g", (unsigned long long)seed, var);
	if (!(fabs(lag / n) < 5.0 / sqrt(n)))
		fail_msg("seed %llu: lag-1 correlation %g", (unsigned long long)seed, lag / n);
	/* P(|z| > 2) = 0.0455, P(|z| > 3) = 0.0027: binomial bounds of 5 sigma */
	double p2 = 0.0455, p3 = 0.0027;
	assert_true(fabs(beyond2 - n * p2) < 5.0 * sqrt(n * p2 * (1 - p2)));
	assert_true(fabs(beyond3 - n * p3) < 5.0 * sqrt(n * p3 * (1 - p3)));
}

static void test_draws_are_standard_normal(void **state)
{
	(void)state;
	check_normal(1, 0);
	check_normal(1, 1);
	check_normal(0x123456789abcdefull, 1);
}

/* ---- the fault in the core ---- */

static struct hil_core core;
static struct hil_period_out out;

static void setup_core(uint64_t seed)
{
	struct pam_params p;
	struct pam_error err;
	pam_params_table5(&p);
	struct hil_core_config cc = {.period_s = 1e-3, .mode = HIL_MODE_LOCKSTEP, .safety_enabled = false,
				     .shutdown_valve_mode = PAM_VALVE_HOLD, .noise_seed = seed};
	hil_core_safety_defaults(&cc.safety, &p, cc.period_s);
	assert_int_equal(hil_core_init(&core, &cc, &p, &err), PAM_OK);
}

static void period(const struct hil_fault *f)
{
	struct hil_period_in in = {.faults = f, .n_faults = f != NULL ? 1 : 0};
	assert_int_equal(hil_core_period(&core, &in, &out), PAM_OK);
}

static void test_fault_in_the_core(void **state)
{
	(void)state;
	setup_core(42);
	const double sigma_x = 0.002, sigma_p = 5000.0;
	struct hil_fault fx = {.kind = HIL_FAULT_SENSOR_NOISE, .at_time_s = -1, .value = sigma_x,
			       .channel = HIL_SENSOR_POSITION};
	struct hil_fault fp = {.kind = HIL_FAULT_SENSOR_NOISE, .at_time_s = -1, .value = sigma_p,
			       .channel = HIL_SENSOR_PRESSURE};
	period(NULL);
	assert_true(out.sample.x_m == out.sample.true_x_m);
	period(&fx);
	assert_true(out.sample.faults & (1u << HIL_FAULT_SENSOR_NOISE));
	/* the sample of period k (the state at its end) carries the draw of
	 * period index k + 1: sample.period */
	double want = out.sample.true_x_m + sigma_x * hil_noise_normal(42, HIL_SENSOR_POSITION, out.sample.period);
	assert_true(out.sample.x_m == want);
	assert_true(out.sample.p_Pa == out.sample.true_p_Pa); /* the other channel: clean */
	period(&fp);
	double wp = out.sample.true_p_Pa + sigma_p * hil_noise_normal(42, HIL_SENSOR_PRESSURE, out.sample.period);
	assert_true(out.sample.p_Pa == wp);
	double sum = 0, sum2 = 0;
	for (int k = 0; k < 20000; k++) {
		period(NULL);
		double e = out.sample.x_m - out.sample.true_x_m;
		sum += e;
		sum2 += e * e;
	}
	double m = sum / 20000, s = sqrt(sum2 / 20000 - m * m);
	assert_true(fabs(m) < 5 * sigma_x / sqrt(20000.0));
	assert_true(fabs(s / sigma_x - 1.0) < 0.05);
	/* sigma 0 on one channel: the other one goes on, the bit stays */
	fx.value = 0.0;
	period(&fx);
	assert_true(out.sample.x_m == out.sample.true_x_m);
	assert_true(out.sample.p_Pa != out.sample.true_p_Pa);
	assert_true(out.sample.faults & (1u << HIL_FAULT_SENSOR_NOISE));
	/* FAULT_CLEAR stops it all */
	struct hil_fault clear = {.kind = HIL_FAULT_CLEAR, .at_time_s = -1};
	period(&clear);
	assert_true(out.sample.x_m == out.sample.true_x_m && out.sample.p_Pa == out.sample.true_p_Pa);
	assert_false(out.sample.faults & (1u << HIL_FAULT_SENSOR_NOISE));
	for (int k = 0; k < 100; k++) {
		period(NULL);
		assert_true(out.sample.x_m == out.sample.true_x_m);
	}
	/* sigma 0 on the last noisy channel clears the bit */
	fp.value = 2000.0;
	period(&fp);
	assert_true(out.sample.faults & (1u << HIL_FAULT_SENSOR_NOISE));
	fp.value = 0.0;
	period(&fp);
	assert_false(out.sample.faults & (1u << HIL_FAULT_SENSOR_NOISE));
	hil_core_fini(&core);
}

/* two cores with one seed see one noise, whatever else happens between the
 * periods; another seed another */
static void test_core_reproducible(void **state)
{
	(void)state;
	double x[3][500];
	const uint64_t seeds[3] = {5, 5, 6};
	for (int r = 0; r < 3; r++) {
		setup_core(seeds[r]);
		struct hil_fault f = {.kind = HIL_FAULT_SENSOR_NOISE, .at_time_s = 0.1, .value = 0.001,
				      .channel = HIL_SENSOR_POSITION};
		period(&f);
		for (int k = 0; k < 500; k++) {
			period(NULL);
			x[r][k] = out.sample.x_m;
		}
		hil_core_fini(&core);
	}
	assert_memory_equal(x[0], x[1], sizeof x[0]);
	assert_true(x[0][98] == x[2][98]);   /* before 0.1 s: no noise in either */
	assert_true(x[0][200] != x[2][200]); /* after: the seeds differ */
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_same_seed_same_sequence),
		cmocka_unit_test(test_draws_are_standard_normal),
		cmocka_unit_test(test_fault_in_the_core),
		cmocka_unit_test(test_core_reproducible),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
