/* test_bridge_sendq.c - a client's bounded queue (bridge_sendq.h): control
 * first, data dropped oldest first at its byte bound and counted, a frame
 * larger than the bound dropped at once, the control bound refused, every
 * reference returned; and the inbox drops its oldest when full. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "bridge_sendq.h"

static struct bridge_msg *data_msg(size_t len, uint64_t stamp)
{
	char buf[4096] = {0};
	struct bridge_msg *m = bridge_msg_new(BRIDGE_MSG_DATA, buf, len);
	m->stamp_ns = stamp;
	return m;
}

static void test_drop_oldest(void **state)
{
	(void)state;
	struct bridge_sendq q;
	bridge_sendq_init(&q, 1000, 10 * (100 + BRIDGE_DATA_HEADER));
	struct bridge_msg *keep[25];
	for (int i = 0; i < 25; i++) {
		keep[i] = data_msg(100, (uint64_t)i);
		bridge_msg_ref(keep[i]); /* to see the queue let go */
		int d = bridge_sendq_data(&q, keep[i], 7);
		assert_int_equal(d, i < 10 ? 0 : 1);
		bridge_msg_unref(keep[i]);
	}
	assert_int_equal(q.dropped, 15);
	assert_true(bridge_sendq_bytes(&q) <= 10 * (100 + BRIDGE_DATA_HEADER));
	for (int i = 0; i < 15; i++)
		assert_int_equal(keep[i]->refs, 1); /* dropped: only ours left */
	struct bridge_msg *ctl = bridge_msg_new(BRIDGE_MSG_TEXT, "{}", 2);
	assert_int_equal(bridge_sendq_ctl(&q, ctl), 0);
	struct bridge_sendq_item it;
	assert_true(bridge_sendq_pop(&q, &it));
	assert_ptr_equal(it.msg, ctl); /* control first */
	bridge_msg_unref(it.msg);
	for (uint64_t want = 15; want < 25; want++) {
		assert_true(bridge_sendq_pop(&q, &it));
		assert_int_equal(it.msg->stamp_ns, want); /* the newest kept, in order */
		assert_int_equal(it.sub_id, 7);
		bridge_msg_unref(it.msg);
	}
	assert_false(bridge_sendq_pop(&q, &it));
	assert_true(bridge_sendq_empty(&q));
	for (int i = 0; i < 25; i++)
		bridge_msg_unref(keep[i]);
	bridge_msg_unref(ctl);
	bridge_sendq_clear(&q);
}

static void test_bounds(void **state)
{
	(void)state;
	struct bridge_sendq q;
	bridge_sendq_init(&q, 100, 500);
	struct bridge_msg *big = data_msg(600, 0);
	assert_int_equal(bridge_sendq_data(&q, big, 1), 1);
	assert_int_equal(q.dropped, 1);
	assert_true(bridge_sendq_empty(&q));
	struct bridge_msg *t = bridge_msg_new(BRIDGE_MSG_TEXT, "0123456789012345678901234567890123456789", 40);
	assert_int_equal(bridge_sendq_ctl(&q, t), 0);
	assert_int_equal(bridge_sendq_ctl(&q, t), 0);
	assert_int_equal(bridge_sendq_ctl(&q, t), -1); /* 120 > 100: the caller closes */
	assert_int_equal(t->refs, 3);
	bridge_sendq_clear(&q);
	assert_int_equal(t->refs, 1);
	bridge_msg_unref(t);
	bridge_msg_unref(big);
}

static void test_inbox(void **state)
{
	(void)state;
	struct bridge_inbox in;
	assert_int_equal(bridge_inbox_init(&in, 4), 0);
	assert_true(bridge_inbox_push(&in, data_msg(1, 0)));
	for (uint64_t i = 1; i < 10; i++)
		assert_false(bridge_inbox_push(&in, data_msg(1, i)));
	assert_int_equal(bridge_inbox_dropped(&in), 6);
	struct bridge_msg *out[8];
	assert_int_equal(bridge_inbox_take(&in, out, 8), 4);
	for (int i = 0; i < 4; i++) {
		assert_int_equal(out[i]->stamp_ns, 6 + i);
		bridge_msg_unref(out[i]);
	}
	assert_true(bridge_inbox_push(&in, data_msg(1, 0))); /* empty again: wake */
	bridge_inbox_destroy(&in);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_drop_oldest),
		cmocka_unit_test(test_bounds),
		cmocka_unit_test(test_inbox),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
