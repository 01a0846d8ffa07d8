/* bridge_msg.c - shared payloads and the DDS -> WebSocket inbox. */
#include "bridge_msg.h"

#include <stdlib.h>
#include <string.h>

struct bridge_msg *bridge_msg_new(enum bridge_msg_kind kind, const void *data, size_t len)
{
	struct bridge_msg *m = malloc(sizeof *m + len + 1);
	if (m == NULL)
		return NULL;
	memset(m, 0, sizeof *m);
	m->refs = 1;
	m->kind = kind;
	m->topic = -1;
	m->len = len;
	if (len > 0)
		memcpy(m->data, data, len);
	m->data[len] = '\0';
	return m;
}

struct bridge_msg *bridge_msg_ref(struct bridge_msg *m)
{
	m->refs++;
	return m;
}

void bridge_msg_unref(struct bridge_msg *m)
{
	if (m != NULL && --m->refs == 0)
		free(m);
}

int bridge_inbox_init(struct bridge_inbox *in, size_t cap)
{
	memset(in, 0, sizeof *in);
	in->ring = calloc(cap, sizeof *in->ring);
	if (in->ring == NULL)
		return -1;
	in->cap = cap;
	pthread_mutex_init(&in->lock, NULL);
	return 0;
}

void bridge_inbox_destroy(struct bridge_inbox *in)
{
	struct bridge_msg *m;
	while (bridge_inbox_take(in, &m, 1) == 1)
		bridge_msg_unref(m);
	pthread_mutex_destroy(&in->lock);
	free(in->ring);
	in->ring = NULL;
}

bool bridge_inbox_push(struct bridge_inbox *in, struct bridge_msg *m)
{
	struct bridge_msg *old = NULL;
	pthread_mutex_lock(&in->lock);
	bool was_empty = in->count == 0;
	if (in->count == in->cap) {
		old = in->ring[in->head];
		in->head = (in->head + 1) % in->cap;
		in->count--;
		in->dropped++;
	}
	in->ring[(in->head + in->count) % in->cap] = m;
	in->count++;
	pthread_mutex_unlock(&in->lock);
	/* only the consumer touches counts: a message never given to it is
	 * freed here, once */
	if (old != NULL)
		bridge_msg_unref(old);
	return was_empty;
}

size_t bridge_inbox_take(struct bridge_inbox *in, struct bridge_msg **out, size_t max)
{
	pthread_mutex_lock(&in->lock);
	size_t n = in->count < max ? in->count : max;
	for (size_t i = 0; i < n; i++) {
		out[i] = in->ring[in->head];
		in->head = (in->head + 1) % in->cap;
	}
	in->count -= n;
	pthread_mutex_unlock(&in->lock);
	return n;
}

uint64_t bridge_inbox_dropped(struct bridge_inbox *in)
{
	pthread_mutex_lock(&in->lock);
	uint64_t d = in->dropped;
	pthread_mutex_unlock(&in->lock);
	return d;
}
