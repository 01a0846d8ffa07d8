/* test_root1d.c - the bracketed root finder of the implicit step: smooth
 * and non-smooth functions (the flow law's sqrt), a jump, roots at the
 * bracket ends, and the evaluation limit. */
#include <math.h>

#include "plant_test_util.h"
#include "root1d.h"

static double cubic(double x, void *ctx)
{
	(void)ctx;
	return x * x * x - 2.0 * x - 5.0; /* Brent's own example: root 2.0945514815 */
}

static double signed_sqrt(double x, void *ctx)
{
	const double c = *(const double *)ctx;
	return copysign(sqrt(fabs(x - c)), x - c);
}

static double step_fn(double x, void *ctx)
{
	(void)ctx;
	return x < 0.3 ? -1.0 : 1.0;
}

static double linear(double x, void *ctx)
{
	(void)ctx;
	return x - 1.0;
}

static void test_smooth(void **state)
{
	(void)state;
	struct root1d_result r = root1d_brent(cubic, NULL, 2.0, 3.0, cubic(2.0, NULL),
					      cubic(3.0, NULL), 1e-14, 100);
	assert_true(r.ok);
	assert_true(fabs(r.x - 2.0945514815423265) < 1e-12);
	assert_true(r.evals < 15);
}

static void test_non_smooth(void **state)
{
	(void)state;
	double c = 0.7e6; /* a root where the slope is infinite */
	struct root1d_result r = root1d_brent(signed_sqrt, &c, 0.0, 1e7, signed_sqrt(0.0, &c),
					      signed_sqrt(1e7, &c), 1e-6, 200);
	assert_true(r.ok);
	assert_true(fabs(r.x - c) < 1e-5);
}

static void test_jump_and_ends(void **state)
{
	(void)state;
	struct root1d_result r = root1d_brent(step_fn, NULL, 0.0, 1.0, -1.0, 1.0, 1e-12, 200);
	assert_true(r.ok && fabs(r.x - 0.3) < 1e-11); /* a sign change, not a zero */
	r = root1d_brent(linear, NULL, 1.0, 2.0, 0.0, 1.0, 1e-12, 10);
	assert_true(r.ok && r.x == 1.0 && r.evals == 0);
	r = root1d_brent(linear, NULL, 0.0, 1.0, -1.0, 0.0, 1e-12, 10);
	assert_true(r.ok && r.x == 1.0 && r.evals == 0);
}

static void test_iteration_limit(void **state)
{
	(void)state;
	struct root1d_result r = root1d_brent(step_fn, NULL, 0.0, 1.0, -1.0, 1.0, 0.0, 5);
	assert_false(r.ok);
	assert_int_equal(r.evals, 5);
	assert_true(r.x >= 0.0 && r.x <= 1.0); /* never outside the bracket */
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_smooth),
		cmocka_unit_test(test_non_smooth),
		cmocka_unit_test(test_jump_and_ends),
		cmocka_unit_test(test_iteration_limit),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
