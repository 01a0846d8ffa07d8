/* bridge_dds.h - the bridge's side of the DDS domain: a reader per pamhil
 * topic (QoS of idl/pamhil_topics.h; PlantState with a deeper history so a
 * 10 kHz stream survives a late take), one thread that takes every sample,
 * encodes it as JSON and pushes it into the inbox (never waiting for the
 * WebSocket side), and the writers the bridge publishes with: ServerCommand
 * always (services), ValveCommand / OperatorInput / Disturbance only with
 * --allow-publish.
 */
#ifndef BRIDGE_DDS_H
#define BRIDGE_DDS_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "bridge_msg.h"
#include "pamhil_topics.h"

#define BRIDGE_MAX_RIGS 16
#define BRIDGE_STATE_READER_DEPTH 1024

struct bridge_dds {
	dds_entity_t participant;
	struct pamhil_topics topics;
	dds_entity_t reader[PAMHIL_TOPIC_COUNT];
	dds_entity_t writer[PAMHIL_TOPIC_COUNT]; /* 0: none */
	dds_entity_t waitset, stop_guard;
	pthread_t thread;
	bool running;
	struct bridge_inbox *inbox;
	void (*wake)(void *arg);
	void *wake_arg;
	uint32_t rigs[BRIDGE_MAX_RIGS]; /* only these rigs (nrigs 0: every rig) */
	size_t nrigs;
	int64_t coalesce_ns; /* after each batch, let samples gather this long */
	atomic_uint_least64_t samples, filtered, failed;
};

/* Join domain (secured by the identity DIR/NAME unless security is NULL or
 * ""), create the readers and writers; a writer the identity's permissions
 * refuse is left out (its service answers that it cannot write). 0, or -1
 * with msg. */
int bridge_dds_open(struct bridge_dds *d, uint32_t domain, const char *security, bool publish, const uint32_t *rigs,
		    size_t nrigs, char *msg, size_t msglen);
/* Start the taking thread; wake(arg) is called (from it) when the inbox
 * turns non-empty. d->coalesce_ns (0: none) bounds the wake-ups: on this
 * VM each thread switch costs more than a sample's work, so at 10 kHz
 * taking the samples in batches is most of the CPU saved. 0, or -1. */
int bridge_dds_start(struct bridge_dds *d, struct bridge_inbox *inbox, void (*wake)(void *arg),
		     void *arg);
void bridge_dds_close(struct bridge_dds *d);

/* Write one sample on a topic the bridge has a writer for (0, or a
 * negative DDS return code; DDS_RETCODE_PRECONDITION_NOT_MET: no writer). */
dds_return_t bridge_dds_write(struct bridge_dds *d, enum pamhil_topic_id id, const void *sample);

#endif /* BRIDGE_DDS_H */
