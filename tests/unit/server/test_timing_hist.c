/* test_timing_hist.c - the latency histogram: bucket boundaries are
 * contiguous and within 1/32 relative width, percentiles of known
 * distributions come out right, min/max/mean exact. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "timing_hist.h"

static struct timing_hist h;

static void test_buckets_contiguous(void **state)
{
	(void)state;
	for (unsigned i = 0; i + 1 < TIMING_HIST_BUCKETS; i++) {
		int64_t lo = timing_hist_bucket_low(i), hi = timing_hist_bucket_low(i + 1);
		assert_true(hi > lo);
		assert_int_equal(timing_hist_bucket_of(lo), i);
		assert_int_equal(timing_hist_bucket_of(hi - 1), i);
		if (lo >= 32)
			assert_true((double)(hi - lo) / (double)lo <= 1.0 / 32.0 + 1e-12);
	}
	assert_int_equal(timing_hist_bucket_of(-5), 0);
	assert_int_equal(timing_hist_bucket_of(INT64_MAX), TIMING_HIST_BUCKETS - 1);
}

static void test_uniform_percentiles(void **state)
{
	(void)state;
	timing_hist_init(&h);
	/* 1..100000 ns uniformly: p50 = 50 us, p99 = 99 us */
	for (int64_t v = 1; v <= 100000; v++)
		timing_hist_add(&h, v);
	struct timing_summary s;
	timing_hist_summarize(&h, &s);
	assert_int_equal(s.count, 100000);
	assert_true(fabs(s.min_us - 0.001) < 1e-9);
	assert_true(fabs(s.max_us - 100.0) < 1e-9);
	assert_true(fabs(s.mean_us - 50.0005) < 1e-6);
	assert_true(fabs(s.p50_us - 50.0) / 50.0 < 0.01);
	assert_true(fabs(s.p99_us - 99.0) / 99.0 < 0.01);
}

static void test_tail(void **state)
{
	(void)state;
	timing_hist_init(&h);
	for (int i = 0; i < 995; i++)
		timing_hist_add(&h, 20000); /* 20 us */
	for (int i = 0; i < 5; i++)
		timing_hist_add(&h, 1500000); /* 1.5 ms stalls */
	struct timing_summary s;
	timing_hist_summarize(&h, &s);
	assert_true(fabs(s.p50_us - 20.0) / 20.0 < 0.035);
	assert_true(fabs(s.p99_us - 20.0) / 20.0 < 0.035); /* 0.5 % tail is above p99 */
	assert_true(s.p999_us > 1000.0);
	assert_true(fabs(s.max_us - 1500.0) < 1e-9);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_buckets_contiguous),
		cmocka_unit_test(test_uniform_percentiles),
		cmocka_unit_test(test_tail),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
