/* spsc_ring.h - lock-free single-producer / single-consumer ring of
 * fixed-size elements: how the RT thread and the comms threads hand data to
 * each other without a lock either side could hold. Storage is allocated
 * once at init; push/pop/peek never allocate, never block, never syscall.
 */
#ifndef SPSC_RING_H
#define SPSC_RING_H

#include <stdalign.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>

struct spsc_ring {
	alignas(64) atomic_size_t head; /* next slot to write: producer-owned */
	alignas(64) atomic_size_t tail; /* next slot to read: consumer-owned */
	alignas(64) size_t mask;
	size_t elem_size;
	unsigned char *slots;
};

/* capacity: a power of two >= 2. Returns 0 or -1 (bad size, no memory). */
int spsc_ring_init(struct spsc_ring *r, size_t elem_size, size_t capacity);
void spsc_ring_fini(struct spsc_ring *r);

/* Producer side. false when full (the caller counts the drop). */
bool spsc_ring_push(struct spsc_ring *r, const void *elem);
/* Consumer side. false when empty. */
bool spsc_ring_pop(struct spsc_ring *r, void *elem);
/* Consumer side: the oldest element without removing it, or NULL. The pointer
 * stays valid until the consumer's next pop/drop. */
const void *spsc_ring_peek(struct spsc_ring *r);
void spsc_ring_drop(struct spsc_ring *r);
size_t spsc_ring_count(const struct spsc_ring *r);
size_t spsc_ring_capacity(const struct spsc_ring *r);

#endif /* SPSC_RING_H */
