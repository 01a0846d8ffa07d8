/* test_rt_plan.c - the RT loop's arithmetic (server/pamhild/rt_plan.c): the
 * server's own stall, the next start after an overrun under either policy,
 * the lockstep release rule, the periods of a duration. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "rt_plan.h"

static const int64_t P = 1000000; /* 1 kHz */

static void test_stall_is_lateness_beyond_one_period(void **state)
{
	(void)state;
	assert_int_equal(rt_plan_stall_ns(100 * P, 100 * P, P), 0);         /* on time */
	assert_int_equal(rt_plan_stall_ns(100 * P + P / 2, 100 * P, P), 0); /* wake latency */
	assert_int_equal(rt_plan_stall_ns(101 * P, 100 * P, P), 0);         /* exactly one period */
	assert_int_equal(rt_plan_stall_ns(250 * P, 100 * P, P), 149 * P);   /* a 150 ms freeze */
}

static void test_no_overrun_is_one_period_on(void **state)
{
	(void)state;
	struct rt_plan_next n = rt_plan_after_period(10 * P, 10 * P + P / 3, P, true);
	assert_false(n.overrun);
	assert_int_equal(n.missed, 0);
	assert_int_equal(n.next_ns, 11 * P);
	/* ending exactly at the next start is on time */
	n = rt_plan_after_period(10 * P, 11 * P, P, true);
	assert_false(n.overrun);
	assert_int_equal(n.next_ns, 11 * P);
}

static void test_skip_moves_past_every_missed_start(void **state)
{
	(void)state;
	/* a period planned at 10 that ended at 13.5: the starts at 11, 12, 13
	 * are missed; the next is 14 */
	struct rt_plan_next n = rt_plan_after_period(10 * P, 13 * P + P / 2, P, true);
	assert_true(n.overrun);
	assert_int_equal(n.missed, 3);
	assert_int_equal(n.next_ns, 14 * P);
	/* just over the next start: one missed */
	n = rt_plan_after_period(10 * P, 11 * P + 1, P, true);
	assert_int_equal(n.missed, 1);
	assert_int_equal(n.next_ns, 12 * P);
}

static void test_catch_up_keeps_the_schedule(void **state)
{
	(void)state;
	struct rt_plan_next n = rt_plan_after_period(10 * P, 13 * P + P / 2, P, false);
	assert_true(n.overrun);
	assert_int_equal(n.missed, 0);
	assert_int_equal(n.next_ns, 11 * P); /* already late: runs at once, back to back */
}

static void test_lockstep_release(void **state)
{
	(void)state;
	assert_true(rt_plan_releases(5, 0));   /* no limit: sim, rig */
	assert_true(rt_plan_releases(5, 5));
	assert_true(rt_plan_releases(4, 5));
	assert_false(rt_plan_releases(6, 5));  /* a later step's command waits */
}

static void test_periods_of_a_duration(void **state)
{
	(void)state;
	assert_int_equal(rt_plan_periods(0.0, 1000.0), UINT64_MAX);
	assert_int_equal(rt_plan_periods(2.0, 1000.0), 2000);
	assert_int_equal(rt_plan_periods(0.0105, 1000.0), 11); /* rounded, not truncated */
	assert_int_equal(rt_plan_periods(1.0 / 3.0, 300.0), 100);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_stall_is_lateness_beyond_one_period),
		cmocka_unit_test(test_no_overrun_is_one_period_on),
		cmocka_unit_test(test_skip_moves_past_every_missed_start),
		cmocka_unit_test(test_catch_up_keeps_the_schedule),
		cmocka_unit_test(test_lockstep_release),
		cmocka_unit_test(test_periods_of_a_duration),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
