/* test_profile.c - profile_eval: every segment form, the boundaries
 * between segments, before the first one, and the analytic derivatives
 * (checked against a central difference too). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "profile.h"

#define EPS 1e-12

static struct profile_segment hold(double at, double v)
{
	return (struct profile_segment){.kind = PROFILE_HOLD, .at_s = at, .value = v};
}

static struct profile_segment ramp(double at, double to, double dur)
{
	return (struct profile_segment){.kind = PROFILE_RAMP, .at_s = at, .to = to, .duration_s = dur};
}

static struct profile_segment sine(double at, double o, double a, double f, double ph)
{
	return (struct profile_segment){.kind = PROFILE_SINE, .at_s = at, .offset = o,
					.amplitude = a, .frequency_hz = f, .phase_rad = ph};
}

static void eval(const struct profile *p, double t, double *v, double *d)
{
	assert_true(profile_eval(p, t, v, d));
}

static void test_empty_and_before_first(void **state)
{
	(void)state;
	struct profile empty = {0};
	double v = 42.0, d = 43.0;
	assert_false(profile_eval(&empty, 0.0, &v, &d));
	struct profile_segment s[] = {hold(1.0, 0.8)};
	struct profile p = {1, s};
	assert_false(profile_eval(&p, 0.999, &v, &d));
	assert_true(v == 42.0 && d == 43.0); /* untouched */
	eval(&p, 1.0, &v, &d);
	assert_true(v == 0.8 && d == 0.0);
	eval(&p, 1e6, &v, &d); /* the last segment holds to the end */
	assert_true(v == 0.8);
	assert_false(profile_eval(&p, NAN, &v, &d));
	/* outputs may be left out */
	assert_true(profile_eval(&p, 2.0, NULL, NULL));
}

static void test_hold_boundaries(void **state)
{
	(void)state;
	struct profile_segment s[] = {hold(0.0, 0.8), hold(3.0, 0.4), hold(5.0, 0.6)};
	struct profile p = {3, s};
	double v, d;
	eval(&p, 2.999999, &v, &d);
	assert_true(v == 0.8);
	eval(&p, 3.0, &v, &d); /* a segment holds from its own at */
	assert_true(v == 0.4);
	eval(&p, 4.99, &v, &d);
	assert_true(v == 0.4);
	eval(&p, 5.0, &v, &d);
	assert_true(v == 0.6 && d == 0.0);
}

static void test_ramp_from_previous(void **state)
{
	(void)state;
	struct profile_segment s[] = {hold(0.0, 0.8), ramp(3.0, 0.4, 1.0), hold(6.0, 0.1)};
	struct profile p = {3, s};
	double v, d;
	eval(&p, 3.0, &v, &d);
	assert_float_equal(v, 0.8, EPS);
	assert_float_equal(d, -0.4, EPS);
	eval(&p, 3.25, &v, &d);
	assert_float_equal(v, 0.7, EPS);
	assert_float_equal(d, -0.4, EPS);
	eval(&p, 4.0, &v, &d); /* the end of the ramp: the target, slope 0 */
	assert_float_equal(v, 0.4, EPS);
	assert_true(d == 0.0);
	eval(&p, 5.9, &v, &d);
	assert_float_equal(v, 0.4, EPS);
	assert_true(d == 0.0);
}

static void test_ramp_first_and_zero_duration(void **state)
{
	(void)state;
	struct profile_segment s[] = {ramp(1.0, 0.5, 2.0), ramp(4.0, 0.9, 0.0)};
	struct profile p = {2, s};
	double v, d;
	/* first segment: nothing before it, so it is the target from the start */
	eval(&p, 1.0, &v, &d);
	assert_true(v == 0.5 && d == 0.0);
	eval(&p, 2.0, &v, &d);
	assert_true(v == 0.5 && d == 0.0);
	/* no duration: a step */
	eval(&p, 4.0, &v, &d);
	assert_true(v == 0.9 && d == 0.0);
}

/* A ramp cut short by the next segment: the next ramp starts from where
 * the first one had got to, and so on back along a chain of them. */
static void test_ramp_chain(void **state)
{
	(void)state;
	struct profile_segment s[] = {hold(0.0, 0.0), ramp(1.0, 1.0, 10.0), ramp(2.0, 0.0, 10.0),
				      ramp(3.0, 1.0, 2.0)};
	struct profile p = {4, s};
	double v, d;
	eval(&p, 2.0, &v, &d); /* first ramp 0 -> 1 over 10 s: at 0.1 after 1 s */
	assert_float_equal(v, 0.1, EPS);
	assert_float_equal(d, -0.01, EPS); /* 0.1 -> 0 over 10 s */
	eval(&p, 3.0, &v, &d);
	assert_float_equal(v, 0.09, EPS);
	assert_float_equal(d, (1.0 - 0.09) / 2.0, EPS);
	eval(&p, 4.0, &v, &d);
	assert_float_equal(v, 0.09 + 0.91 / 2.0, EPS);
	eval(&p, 5.0, &v, &d);
	assert_float_equal(v, 1.0, EPS);
	assert_true(d == 0.0);
}

/* A ramp after a sine starts from the sine's value at the ramp's at. */
static void test_ramp_after_sine(void **state)
{
	(void)state;
	struct profile_segment s[] = {sine(0.0, 0.6, 0.1, 0.5, 0.0), ramp(0.5, 0.0, 1.0)};
	struct profile p = {2, s};
	double v, d;
	double start = 0.6 + 0.1 * sin(2.0 * M_PI * 0.5 * 0.5);
	eval(&p, 0.5, &v, &d);
	assert_float_equal(v, start, EPS);
	assert_float_equal(d, -start, EPS);
}

static void test_sine(void **state)
{
	(void)state;
	struct profile_segment s[] = {hold(0.0, 0.6), sine(5.0, 0.6, 0.1, 0.5, M_PI / 2)};
	struct profile p = {2, s};
	double v, d;
	eval(&p, 5.0, &v, &d); /* phase pi/2 at the segment's at */
	assert_float_equal(v, 0.7, EPS);
	assert_float_equal(d, 0.0, EPS);
	eval(&p, 6.0, &v, &d); /* half a period later */
	assert_float_equal(v, 0.5, EPS);
	for (double t = 5.01; t < 9.0; t += 0.37) {
		double h = 1e-6, vp, vm;
		eval(&p, t, &v, &d);
		assert_float_equal(v, 0.6 + 0.1 * sin(M_PI * (t - 5.0) + M_PI / 2), EPS);
		eval(&p, t + h, &vp, NULL);
		eval(&p, t - h, &vm, NULL);
		assert_float_equal(d, (vp - vm) / (2 * h), 1e-7);
	}
}

static void test_table(void **state)
{
	(void)state;
	double ts[] = {8.5, 9.0, 9.0, 10.0};
	double vs[] = {0.6, 0.7, 0.2, 0.4};
	struct profile_segment s[] = {hold(0.0, 0.0),
				      {.kind = PROFILE_TABLE, .at_s = 8.0, .n_points = 4, .t_s = ts, .v = vs},
				      hold(12.0, 1.0)};
	struct profile p = {3, s};
	double v, d;
	eval(&p, 8.0, &v, &d); /* before the first point: v0 held */
	assert_true(v == 0.6 && d == 0.0);
	eval(&p, 8.5, &v, &d);
	assert_float_equal(v, 0.6, EPS);
	assert_float_equal(d, 0.2, EPS);
	eval(&p, 8.75, &v, &d);
	assert_float_equal(v, 0.65, EPS);
	eval(&p, 9.0, &v, &d); /* a repeated time is a step: the later point */
	assert_float_equal(v, 0.2, EPS);
	assert_float_equal(d, 0.2, EPS);
	eval(&p, 9.5, &v, &d);
	assert_float_equal(v, 0.3, EPS);
	eval(&p, 10.0, &v, &d); /* after the last point: held */
	assert_true(v == 0.4 && d == 0.0);
	eval(&p, 11.9, &v, &d);
	assert_true(v == 0.4 && d == 0.0);
	eval(&p, 12.0, &v, &d);
	assert_true(v == 1.0);
	/* a table in absolute time: a point before the segment's at still counts */
	double ts2[] = {0.0, 10.0};
	double vs2[] = {0.0, 1.0};
	struct profile_segment s2[] = {{.kind = PROFILE_TABLE, .at_s = 5.0, .n_points = 2, .t_s = ts2, .v = vs2}};
	struct profile p2 = {1, s2};
	eval(&p2, 5.0, &v, &d);
	assert_float_equal(v, 0.5, EPS);
	/* a ramp after a table starts from the table's value at its at */
	double ts3[] = {0.0, 2.0};
	double vs3[] = {0.0, 1.0};
	struct profile_segment s3[] = {{.kind = PROFILE_TABLE, .at_s = 0.0, .n_points = 2, .t_s = ts3, .v = vs3},
				       ramp(1.0, 0.0, 1.0)};
	struct profile p3 = {2, s3};
	eval(&p3, 1.0, &v, &d);
	assert_float_equal(v, 0.5, EPS);
	assert_float_equal(d, -0.5, EPS);
}

/* Many segments: the binary search finds each one. */
static void test_many_segments(void **state)
{
	(void)state;
	enum { N = 1000 };
	static struct profile_segment s[N];
	for (int i = 0; i < N; i++)
		s[i] = hold(i * 0.5, i);
	struct profile p = {N, s};
	double v, d;
	for (int i = 0; i < N; i++) {
		eval(&p, i * 0.5 + 0.25, &v, &d);
		assert_true(v == i);
		eval(&p, i * 0.5, &v, &d);
		assert_true(v == i);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_empty_and_before_first),
		cmocka_unit_test(test_hold_boundaries),
		cmocka_unit_test(test_ramp_from_previous),
		cmocka_unit_test(test_ramp_first_and_zero_duration),
		cmocka_unit_test(test_ramp_chain),
		cmocka_unit_test(test_ramp_after_sine),
		cmocka_unit_test(test_sine),
		cmocka_unit_test(test_table),
		cmocka_unit_test(test_many_segments),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
