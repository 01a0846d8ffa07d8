/* pamctl_stream.c - PlantStates by subscription (pamctl_stream.h). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pamctl_client.h"
#include "pamctl_stream.h"

/* the client's state is PlantState field for field (the library asserts
 * it against the IDL): a copy is a memcpy */
_Static_assert(sizeof(struct pamhil_state) == sizeof(pamhil_PlantState), "PlantState size");
_Static_assert(offsetof(struct pamhil_state, residual_pressure_MPa) ==
		       offsetof(pamhil_PlantState, residual_pressure_MPa),
	       "PlantState layout");

/* the session's listener thread */
static void on_state(void *ctx, enum pamhil_client_topic topic, const void *sample)
{
	struct pamctl_stream *q = ctx;
	(void)topic;
	pthread_mutex_lock(&q->lock);
	if (q->count == PAMCTL_STATE_QUEUE) { /* drop the oldest */
		q->head = (q->head + 1) % PAMCTL_STATE_QUEUE;
		q->count--;
		q->overflowed++;
	}
	memcpy(&q->ring[(q->head + q->count) % PAMCTL_STATE_QUEUE], sample, sizeof(pamhil_PlantState));
	q->count++;
	pthread_cond_signal(&q->more);
	pthread_mutex_unlock(&q->lock);
}

int pamctl_stream_open(struct pamctl_stream *q, const struct pamctl_opts *opt)
{
	memset(q, 0, sizeof *q);
	q->ring = malloc(PAMCTL_STATE_QUEUE * sizeof *q->ring);
	if (q->ring == NULL) {
		fprintf(stderr, "pamctl: out of memory\n");
		return PAMCTL_EXIT_NO_SERVER;
	}
	pthread_mutex_init(&q->lock, NULL);
	pthread_condattr_t ca;
	pthread_condattr_init(&ca);
	pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
	pthread_cond_init(&q->more, &ca);
	pthread_condattr_destroy(&ca);
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.domain = opt->domain;
	o.rig_id = opt->rig_id;
	o.security = opt->security;
	o.timeout_s = opt->timeout_s;
	/* no PlantState reader but the subscription's */
	o.readers = PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_SERVER_STATUS);
	char err[256];
	q->c = pamhil_client_open(&o, err, sizeof err);
	if (q->c == NULL) {
		fprintf(stderr, "pamctl: %s\n", err);
		pamctl_stream_close(q);
		return PAMCTL_EXIT_NO_SERVER;
	}
	if (pamhil_client_subscribe(q->c, PAMHIL_CLIENT_TOPIC_PLANT_STATE, on_state, q) != 0) {
		pamctl_client_fail(q->c, "PlantState");
		pamctl_stream_close(q);
		return PAMCTL_EXIT_NO_SERVER;
	}
	int rc = pamctl_client_wait_server(q->c, opt, NULL);
	if (rc != PAMCTL_EXIT_OK)
		pamctl_stream_close(q);
	return rc;
}

void pamctl_stream_close(struct pamctl_stream *q)
{
	if (q->ring == NULL)
		return;
	pamhil_client_close(q->c); /* waits for a listener still running */
	q->c = NULL;
	pthread_cond_destroy(&q->more);
	pthread_mutex_destroy(&q->lock);
	free(q->ring);
	q->ring = NULL;
}

void pamctl_stream_wait(struct pamctl_stream *q, int64_t timeout_ns)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	int64_t until = (int64_t)t.tv_sec * 1000000000 + t.tv_nsec + (timeout_ns > 0 ? timeout_ns : 0);
	t.tv_sec = until / 1000000000;
	t.tv_nsec = until % 1000000000;
	pthread_mutex_lock(&q->lock);
	while (q->count == 0)
		if (pthread_cond_timedwait(&q->more, &q->lock, &t) == ETIMEDOUT)
			break;
	pthread_mutex_unlock(&q->lock);
}

bool pamctl_stream_pop(struct pamctl_stream *q, pamhil_PlantState *out)
{
	pthread_mutex_lock(&q->lock);
	bool have = q->count > 0;
	if (have) {
		*out = q->ring[q->head];
		q->head = (q->head + 1) % PAMCTL_STATE_QUEUE;
		q->count--;
	}
	pthread_mutex_unlock(&q->lock);
	return have;
}
