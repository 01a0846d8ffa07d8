/* pamctl_stream.h - every PlantState of pamctl's rig, in order, from a
 * libpamhil-client subscription (watch, record FILE.csv): a session that
 * reads ServerStatus and, by subscription, PlantState, and a queue the
 * session's listener fills and the verb empties.
 */
#ifndef PAMCTL_STREAM_H
#define PAMCTL_STREAM_H

#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>

#include <pamhil/client.h>

#include "pamctl_session.h"

struct pamctl_stream {
	struct pamhil_client *c;
	pthread_mutex_t lock;
	pthread_cond_t more;       /* a state queued */
	pamhil_PlantState *ring;   /* PAMCTL_STATE_QUEUE */
	size_t head, count;
	uint64_t overflowed;       /* the oldest dropped: the verb fell behind */
};

/* The session, the subscription, and the server awaited. PAMCTL_EXIT_OK, or
 * PAMCTL_EXIT_NO_SERVER after pamctl's one line (then closed). */
int pamctl_stream_open(struct pamctl_stream *q, const struct pamctl_opts *opt);
void pamctl_stream_close(struct pamctl_stream *q);
/* Wait up to timeout_ns until a state is queued (at once if one is). */
void pamctl_stream_wait(struct pamctl_stream *q, int64_t timeout_ns);
/* The oldest queued state into *out; false if none. */
bool pamctl_stream_pop(struct pamctl_stream *q, pamhil_PlantState *out);

#endif /* PAMCTL_STREAM_H */
