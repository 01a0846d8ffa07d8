/* bridge_services.h - the Foxglove services of one rig (safety reset, plant
 * reset, record start, record stop): the ServerCommand each one sends and
 * how its reply is decided from what pamhild publishes afterwards
 * (ServerStatus, PlantState, SafetyEvent), the way pamctl decides its exit
 * status. Pure: the caller writes the command and feeds the samples.
 */
#ifndef BRIDGE_SERVICES_H
#define BRIDGE_SERVICES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil_topics.h"

enum bridge_service {
	BRIDGE_SVC_SAFETY_RESET,
	BRIDGE_SVC_PLANT_RESET,
	BRIDGE_SVC_RECORD_START,
	BRIDGE_SVC_RECORD_STOP,
	BRIDGE_SVC_COUNT
};

/* What the bridge knows of one rig: the newest sample of each kind. */
struct bridge_rig_view {
	bool have_status, have_state, have_event;
	pamhil_ServerStatus status;
	pamhil_PlantState state;
	pamhil_SafetyEvent event;
};

struct bridge_call {
	enum bridge_service kind;
	uint32_t rig_id;
	uint64_t status_seq0, state_seq0, event_seq0, mode_rejects0;
	uint64_t command_seq; /* the ServerCommand's seq (bridge_call_sent) */
	int64_t deadline_ns;
};

const char *bridge_service_name(enum bridge_service s); /* "safety_reset" ... */
const char *bridge_service_type(enum bridge_service s); /* "pamhil/SafetyReset" ... */
const char *bridge_service_request_schema(enum bridge_service s);  /* JSON Schema */
const char *bridge_service_response_schema(void);

/* Start a call: check the request payload (JSON, may be empty for all but
 * record_start: {"name": "file.csv"}, a file name in pamhild's [log]
 * record_dir), fill the ServerCommand to write (seq is the caller's: then
 * bridge_call_sent) and note where the rig stood.
 * 0: write cmd, then poll; 1: answered at once (no server known for the
 * rig: nothing to write), reply in out; -1: a malformed request, msg. */
int bridge_call_begin(struct bridge_call *c, enum bridge_service kind, uint32_t rig_id,
		      const struct bridge_rig_view *v, const unsigned char *payload, size_t len,
		      int64_t now_ns, int64_t timeout_ns, pamhil_ServerCommand *cmd, char *out,
		      size_t cap, char *msg, size_t msglen);

/* The command was written with this seq: record_start and record_stop
 * wait for pamhild's answer to it (ServerStatus.command_seq). */
void bridge_call_sent(struct bridge_call *c, uint64_t seq);

/* After the command was written: 0 still waiting, 1 done with the reply (a
 * JSON object: ok, outcome, message, safety_state, safety_cause,
 * safety_trips, recording, and for a refused record_start or record_stop
 * pamhild's reason) in out. */
int bridge_call_poll(const struct bridge_call *c, const struct bridge_rig_view *v, int64_t now_ns,
		     char *out, size_t cap);

#endif /* BRIDGE_SERVICES_H */
