/* test_spsc_ring.c - the RT <-> comms mailboxes: FIFO order, full/empty,
 * peek/drop, and a two-thread stress run in which every element arrives
 * exactly once and in order. */
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "spsc_ring.h"

static void test_init_rejects_bad_sizes(void **state)
{
	(void)state;
	struct spsc_ring r;
	assert_int_equal(spsc_ring_init(&r, 8, 3), -1);
	assert_int_equal(spsc_ring_init(&r, 8, 1), -1);
	assert_int_equal(spsc_ring_init(&r, 0, 4), -1);
	assert_int_equal(spsc_ring_init(&r, 8, 4), 0);
	spsc_ring_fini(&r);
}

static void test_fifo_full_empty(void **state)
{
	(void)state;
	struct spsc_ring r;
	assert_int_equal(spsc_ring_init(&r, sizeof(uint64_t), 4), 0);
	uint64_t v;
	assert_false(spsc_ring_pop(&r, &v));
	assert_null(spsc_ring_peek(&r));
	for (uint64_t i = 1; i <= 4; i++)
		assert_true(spsc_ring_push(&r, &i));
	uint64_t extra = 99;
	assert_false(spsc_ring_push(&r, &extra)); /* full: the caller counts the drop */
	assert_int_equal(spsc_ring_count(&r), 4);
	const uint64_t *p = spsc_ring_peek(&r);
	assert_non_null(p);
	assert_int_equal(*p, 1);
	spsc_ring_drop(&r);
	for (uint64_t i = 2; i <= 4; i++) {
		assert_true(spsc_ring_pop(&r, &v));
		assert_int_equal(v, i);
	}
	assert_false(spsc_ring_pop(&r, &v));
	spsc_ring_fini(&r);
}

#define STRESS_N 2000000u

static void *producer(void *arg)
{
	struct spsc_ring *r = arg;
	for (uint64_t i = 1; i <= STRESS_N;)
		if (spsc_ring_push(r, &i))
			i++;
	return NULL;
}

static void test_two_threads_in_order(void **state)
{
	(void)state;
	struct spsc_ring r;
	assert_int_equal(spsc_ring_init(&r, sizeof(uint64_t), 64), 0);
	pthread_t t;
	assert_int_equal(pthread_create(&t, NULL, producer, &r), 0);
	uint64_t expect = 1, v;
	while (expect <= STRESS_N) {
		if (spsc_ring_pop(&r, &v)) {
			if (v != expect)
				fail_msg("element %llu arrived when %llu was due",
					 (unsigned long long)v, (unsigned long long)expect);
			expect++;
		}
	}
	pthread_join(t, NULL);
	assert_false(spsc_ring_pop(&r, &v));
	spsc_ring_fini(&r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_init_rejects_bad_sizes),
		cmocka_unit_test(test_fifo_full_empty),
		cmocka_unit_test(test_two_threads_in_order),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
