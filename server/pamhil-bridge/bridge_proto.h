/* bridge_proto.h - what a Foxglove WebSocket client (subprotocol
 * foxglove.websocket.v1) may send, parsed and checked: the JSON ops
 * subscribe, unsubscribe, advertise, unadvertise, and the binary client
 * message data and service call request. Every malformed request gets a
 * message naming the op, the item and the field. Pure: no I/O.
 */
#ifndef BRIDGE_PROTO_H
#define BRIDGE_PROTO_H

#include <stddef.h>
#include <stdint.h>

#include "pamhil_topics.h"

#define BRIDGE_SUBPROTOCOL "foxglove.websocket.v1"
#define BRIDGE_MAX_ITEMS 64     /* entries in one subscribe / advertise / ... */
#define BRIDGE_TOPIC_MAX 128    /* a client channel's topic */
#define BRIDGE_DECIMATION_MAX 1000000u

enum bridge_op {
	BRIDGE_OP_SUBSCRIBE,
	BRIDGE_OP_UNSUBSCRIBE,
	BRIDGE_OP_ADVERTISE,   /* client advertise (clientPublish) */
	BRIDGE_OP_UNADVERTISE,
	BRIDGE_OP_UNSUPPORTED, /* an op of a capability the bridge lacks */
};

struct bridge_sub_item {
	uint32_t id, channel_id;
	uint32_t decimation; /* 0: the default; pamhil's extension field "decimation" */
};

struct bridge_adv_item {
	uint32_t id;
	char topic[BRIDGE_TOPIC_MAX];
	char encoding[32];
};

struct bridge_request {
	enum bridge_op op;
	char op_name[40];
	size_t n;
	union {
		struct bridge_sub_item subs[BRIDGE_MAX_ITEMS];
		uint32_t ids[BRIDGE_MAX_ITEMS];
		struct bridge_adv_item advs[BRIDGE_MAX_ITEMS];
	} u;
};

/* A text frame. 0, or -1 with msg. */
int bridge_parse_text(const char *text, size_t len, struct bridge_request *out, char *msg,
		      size_t msglen);

enum { BRIDGE_BIN_MESSAGE_DATA = 1, BRIDGE_BIN_SERVICE_CALL = 2 };

struct bridge_binary {
	uint8_t op;
	uint32_t channel_id;          /* message data */
	uint32_t service_id, call_id; /* service call */
	char encoding[32];
	const unsigned char *payload; /* points into the frame */
	size_t payload_len;
};

/* A binary frame. 0, or -1 with msg. */
int bridge_parse_binary(const unsigned char *b, size_t len, struct bridge_binary *out, char *msg,
			size_t msglen);

/* "PlantState:10,ServerStatus:2" (a topic as bridge_topic_by_name() takes
 * it, then every how many samples one goes out, 1..1000000), or "10" alone
 * for PlantState. Sets out[topic] for each one named. 0, or -1 with msg. */
int bridge_parse_decimate(const char *spec, uint32_t out[PAMHIL_TOPIC_COUNT], char *msg,
			  size_t msglen);

/* "/rig3/pamhil_ValveCommand" -> rig 3, topic; 0, or -1 with msg. */
int bridge_parse_topic(const char *topic, uint32_t *rig_id, int *topic_id, char *msg, size_t msglen);

#endif /* BRIDGE_PROTO_H */
