/* bridge_msg.h - one frame's worth of payload, shared by reference among
 * the clients it goes to, and the inbox through which the DDS thread hands
 * its samples to the WebSocket thread.
 *
 * References are counted by the WebSocket thread only (a message in the
 * inbox belongs to the inbox), so the count is a plain integer.
 */
#ifndef BRIDGE_MSG_H
#define BRIDGE_MSG_H

#include <pthread.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil_topics.h"

enum bridge_msg_kind {
	BRIDGE_MSG_TEXT,   /* a JSON op, sent as a text frame */
	BRIDGE_MSG_BINARY, /* a complete binary op (time, service response) */
	BRIDGE_MSG_DATA,   /* a channel's payload: messageData, header per client */
};

/* A topic index past the pamhil ones: the bridge's own /bridge/stats. */
#define BRIDGE_TOPIC_STATS PAMHIL_TOPIC_COUNT

struct bridge_msg {
	unsigned refs;
	enum bridge_msg_kind kind;
	int topic;          /* pamhil_topic_id or BRIDGE_TOPIC_STATS (DATA) */
	uint32_t rig_id;    /* DATA */
	uint64_t stamp_ns;  /* DATA: the messageData timestamp (plant time) */
	int64_t t_mono_ns;  /* PlantState: server CLOCK_MONOTONIC at the period's end; else 0 */
	bool has_sample;    /* from DDS: the sample below (encoded when someone subscribes) */
	union {
		pamhil_ValveCommand valve;
		pamhil_OperatorInput op;
		pamhil_Disturbance dist;
		pamhil_PlantState state;
		pamhil_SafetyEvent event;
		pamhil_ServerStatus status;
		pamhil_StepRequest step;
		pamhil_StepReply reply;
		pamhil_ServerCommand command;
		pamhil_Reference reference;
	} sample;
	size_t len;
	unsigned char data[]; /* len bytes (text: NUL after them) */
};

/* A message of len payload bytes copied from data, one reference. NULL when
 * out of memory. */
struct bridge_msg *bridge_msg_new(enum bridge_msg_kind kind, const void *data, size_t len);
struct bridge_msg *bridge_msg_ref(struct bridge_msg *m);
void bridge_msg_unref(struct bridge_msg *m);

/* Bounded multi-producer, one-consumer hand-off. A push never blocks on the
 * consumer beyond the swap of two pointers under the mutex: when the inbox
 * is full the oldest message is dropped (and counted). */
struct bridge_inbox {
	pthread_mutex_t lock;
	struct bridge_msg **ring;
	size_t cap, head, count;
	uint64_t dropped;
};

int bridge_inbox_init(struct bridge_inbox *in, size_t cap);
void bridge_inbox_destroy(struct bridge_inbox *in);
/* true when the inbox was empty before: the consumer needs a wake-up */
bool bridge_inbox_push(struct bridge_inbox *in, struct bridge_msg *m);
/* Up to max messages, oldest first, into out; their number. */
size_t bridge_inbox_take(struct bridge_inbox *in, struct bridge_msg **out, size_t max);
uint64_t bridge_inbox_dropped(struct bridge_inbox *in);

#endif /* BRIDGE_MSG_H */
