/* bridge_fanout.h - from the DDS samples to the clients: the rigs and their
 * channels and services as they are discovered, the advertisements a
 * client gets, each sample to the subscriptions that want it (decimated),
 * plant time, the bridge's own /bridge/stats channel, and the replies of
 * pending service calls. */
#ifndef BRIDGE_FANOUT_H
#define BRIDGE_FANOUT_H

#include "bridge_state.h"

/* Schemas, the stats channel, the --rig-id rigs. 0, or -1. */
int bridge_fanout_init(struct bridge_server *s);
void bridge_fanout_free(struct bridge_server *s);

/* A new client: serverInfo, every channel, every service. */
void bridge_client_hello(struct bridge_server *s, struct bridge_client *c);
/* A client gone: its subscriptions leave the channels' counts. */
void bridge_client_forget(struct bridge_server *s, struct bridge_client *c);

/* Everything in the inbox to the clients. */
void bridge_drain_inbox(struct bridge_server *s);

/* Every 50 ms: service calls that timed out; each second, /bridge/stats
 * and a warning to every client that lost messages since the last one. */
void bridge_tick(struct bridge_server *s);

/* Answer the pending calls of a rig that can be answered now. */
void bridge_poll_calls(struct bridge_server *s, uint32_t rig_id);

/* The binary service call response op to a client. */
void bridge_service_reply(struct bridge_server *s, struct bridge_client *c, uint32_t service_id,
			  uint32_t call_id, const char *json);

#endif /* BRIDGE_FANOUT_H */
