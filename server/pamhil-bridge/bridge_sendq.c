/* bridge_sendq.c - a client's bounded send queue (see bridge_sendq.h). The
 * rings grow by doubling and never shrink below what the byte bound lets
 * them hold, so a steady stream allocates nothing. */
#include "bridge_sendq.h"

#include <stdlib.h>
#include <string.h>

size_t bridge_sendq_cost(const struct bridge_msg *m)
{
	return m->len + (m->kind == BRIDGE_MSG_DATA ? BRIDGE_DATA_HEADER : 0);
}

static int fifo_push(struct bridge_fifo *f, struct bridge_sendq_item it)
{
	if (f->count == f->cap) {
		size_t cap = f->cap ? 2 * f->cap : 16;
		struct bridge_sendq_item *r = malloc(cap * sizeof *r);
		if (r == NULL)
			return -1;
		for (size_t i = 0; i < f->count; i++)
			r[i] = f->ring[(f->head + i) % f->cap];
		free(f->ring);
		f->ring = r;
		f->cap = cap;
		f->head = 0;
	}
	f->ring[(f->head + f->count) % f->cap] = it;
	f->count++;
	f->bytes += bridge_sendq_cost(it.msg);
	return 0;
}

static bool fifo_pop(struct bridge_fifo *f, struct bridge_sendq_item *out)
{
	if (f->count == 0)
		return false;
	*out = f->ring[f->head];
	f->head = (f->head + 1) % f->cap;
	f->count--;
	f->bytes -= bridge_sendq_cost(out->msg);
	return true;
}

static void fifo_clear(struct bridge_fifo *f)
{
	struct bridge_sendq_item it;
	while (fifo_pop(f, &it))
		bridge_msg_unref(it.msg);
	free(f->ring);
	memset(f, 0, sizeof *f);
}

void bridge_sendq_init(struct bridge_sendq *q, size_t ctl_bound, size_t data_bound)
{
	memset(q, 0, sizeof *q);
	q->ctl_bound = ctl_bound;
	q->data_bound = data_bound;
}

void bridge_sendq_clear(struct bridge_sendq *q)
{
	fifo_clear(&q->ctl);
	fifo_clear(&q->data);
}

int bridge_sendq_ctl(struct bridge_sendq *q, struct bridge_msg *m)
{
	if (q->ctl.bytes + bridge_sendq_cost(m) > q->ctl_bound)
		return -1;
	struct bridge_sendq_item it = {bridge_msg_ref(m), 0};
	if (fifo_push(&q->ctl, it) != 0) {
		bridge_msg_unref(m);
		return -1;
	}
	return 0;
}

int bridge_sendq_data(struct bridge_sendq *q, struct bridge_msg *m, uint32_t sub_id)
{
	size_t cost = bridge_sendq_cost(m);
	if (cost > q->data_bound) {
		q->dropped++;
		q->dropped_bytes += cost;
		return 1;
	}
	int dropped = 0;
	struct bridge_sendq_item old;
	while (q->data.bytes + cost > q->data_bound && fifo_pop(&q->data, &old)) {
		q->dropped++;
		q->dropped_bytes += bridge_sendq_cost(old.msg);
		bridge_msg_unref(old.msg);
		dropped++;
	}
	struct bridge_sendq_item it = {bridge_msg_ref(m), sub_id};
	if (fifo_push(&q->data, it) != 0) {
		bridge_msg_unref(m);
		return -1;
	}
	return dropped;
}

bool bridge_sendq_pop(struct bridge_sendq *q, struct bridge_sendq_item *out)
{
	return fifo_pop(&q->ctl, out) || fifo_pop(&q->data, out);
}

size_t bridge_sendq_bytes(const struct bridge_sendq *q)
{
	return q->ctl.bytes + q->data.bytes;
}

bool bridge_sendq_empty(const struct bridge_sendq *q)
{
	return q->ctl.count == 0 && q->data.count == 0;
}
