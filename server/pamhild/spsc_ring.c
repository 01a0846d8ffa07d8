/* spsc_ring.c - the lock-free SPSC ring (see spsc_ring.h).
 * RT-SAFE: push, pop, peek and drop are wait-free; only init allocates.
 * Indices grow without wrapping (size_t): slot = index & mask; the producer
 * publishes a slot with a release store of head, the consumer frees it with
 * a release store of tail.
 */
#include <stdlib.h>
#include <string.h>

#include "spsc_ring.h"

int spsc_ring_init(struct spsc_ring *r, size_t elem_size, size_t capacity)
{
	if (elem_size == 0 || capacity < 2 || (capacity & (capacity - 1)) != 0)
		return -1;
	r->slots = calloc(capacity, elem_size);
	if (r->slots == NULL)
		return -1;
	r->mask = capacity - 1;
	r->elem_size = elem_size;
	atomic_init(&r->head, 0);
	atomic_init(&r->tail, 0);
	return 0;
}

void spsc_ring_fini(struct spsc_ring *r)
{
	free(r->slots);
	r->slots = NULL;
}

bool spsc_ring_push(struct spsc_ring *r, const void *elem)
{
	size_t head = atomic_load_explicit(&r->head, memory_order_relaxed);
	size_t tail = atomic_load_explicit(&r->tail, memory_order_acquire);
	if (head - tail > r->mask)
		return false;
	memcpy(r->slots + (head & r->mask) * r->elem_size, elem, r->elem_size);
	atomic_store_explicit(&r->head, head + 1, memory_order_release);
	return true;
}

const void *spsc_ring_peek(struct spsc_ring *r)
{
	size_t tail = atomic_load_explicit(&r->tail, memory_order_relaxed);
	size_t head = atomic_load_explicit(&r->head, memory_order_acquire);
	if (head == tail)
		return NULL;
	return r->slots + (tail & r->mask) * r->elem_size;
}

void spsc_ring_drop(struct spsc_ring *r)
{
	size_t tail = atomic_load_explicit(&r->tail, memory_order_relaxed);
	atomic_store_explicit(&r->tail, tail + 1, memory_order_release);
}

bool spsc_ring_pop(struct spsc_ring *r, void *elem)
{
	const void *slot = spsc_ring_peek(r);
	if (slot == NULL)
		return false;
	memcpy(elem, slot, r->elem_size);
	spsc_ring_drop(r);
	return true;
}

size_t spsc_ring_count(const struct spsc_ring *r)
{
	size_t head = atomic_load_explicit(&r->head, memory_order_acquire);
	size_t tail = atomic_load_explicit(&r->tail, memory_order_acquire);
	return head - tail;
}

size_t spsc_ring_capacity(const struct spsc_ring *r)
{
	return r->mask + 1;
}
