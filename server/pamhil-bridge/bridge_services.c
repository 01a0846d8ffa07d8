/* bridge_services.c - a service call's command and its reply (see
 * bridge_services.h). A reply waits for evidence, never for a fixed time:
 * a ServerStatus, PlantState or SafetyEvent newer than the ones the bridge
 * had when it wrote the command. ServerStatus comes at about 10 Hz, so
 * "refused" is said only from the third status after the command, which
 * pamhild's RT thread has certainly seen by then. */
#include "bridge_services.h"

#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

/* statuses after the command's: by the third the command was applied */
#define STATUS_SETTLED 3

static const struct {
	const char *name, *type, *request;
} services[BRIDGE_SVC_COUNT] = {
	[BRIDGE_SVC_SAFETY_RESET] = {"safety_reset", "pamhil/SafetyReset", "{\"type\":\"object\"}"},
	[BRIDGE_SVC_PLANT_RESET] = {"plant_reset", "pamhil/PlantReset", "{\"type\":\"object\"}"},
	[BRIDGE_SVC_RECORD_START] = {"record_start", "pamhil/RecordStart",
				     "{\"type\":\"object\",\"properties\":{\"name\":{\"type\":\"string\","
				     "\"minLength\":1,\"maxLength\":128,\"description\":\"a new file's "
				     "name in the server's [log] record_dir, no path: name.csv, or "
				     "name.mcap for MCAP\"}},\"required\":[\"name\"]}"},
	[BRIDGE_SVC_RECORD_STOP] = {"record_stop", "pamhil/RecordStop", "{\"type\":\"object\"}"},
};

const char *bridge_service_name(enum bridge_service s)
{
	return (unsigned)s < BRIDGE_SVC_COUNT ? services[s].name : NULL;
}

const char *bridge_service_type(enum bridge_service s)
{
	return (unsigned)s < BRIDGE_SVC_COUNT ? services[s].type : NULL;
}

const char *bridge_service_request_schema(enum bridge_service s)
{
	return (unsigned)s < BRIDGE_SVC_COUNT ? services[s].request : NULL;
}

const char *bridge_service_response_schema(void)
{
	return "{\"type\":\"object\",\"properties\":{"
	       "\"ok\":{\"type\":\"boolean\",\"description\":\"the server did what was asked\"},"
	       "\"outcome\":{\"type\":\"string\",\"description\":\"normal, already_normal, refused, "
	       "plant_reset, recording, stopped, lockstep, no_server, timeout\"},"
	       "\"message\":{\"type\":\"string\"},"
	       "\"reason\":{\"type\":\"string\",\"description\":\"record_start, record_stop refused: "
	       "pamhild's reason (ServerStatus.command_reason)\"},"
	       "\"rig_id\":{\"type\":\"integer\"},"
	       "\"safety_state\":{\"type\":\"string\"},\"safety_cause\":{\"type\":\"string\"},"
	       "\"safety_trips\":{\"type\":\"integer\"},\"recording\":{\"type\":\"boolean\"}},"
	       "\"required\":[\"ok\",\"outcome\",\"message\"]}";
}

static void reply(char *out, size_t cap, bool ok, const char *outcome, const struct bridge_call *c,
		  const struct bridge_rig_view *v, const char *fmt, ...)
	__attribute__((format(printf, 7, 8)));

static void reply(char *out, size_t cap, bool ok, const char *outcome, const struct bridge_call *c,
		  const struct bridge_rig_view *v, const char *fmt, ...)
{
	char text[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(text, sizeof text, fmt, ap);
	va_end(ap);
	json_t *r = json_pack("{s:b, s:s, s:s, s:I}", "ok", ok, "outcome", outcome, "message", text,
			      "rig_id", (json_int_t)c->rig_id);
	if (r != NULL && v->have_status) {
		json_object_set_new(r, "safety_state",
				    json_string(pamhil_safety_state_name(v->status.safety_state)));
		json_object_set_new(r, "safety_cause", json_string(pamhil_cause_name(v->status.safety_cause)));
		json_object_set_new(r, "safety_trips", json_integer((json_int_t)v->status.safety_trips));
		json_object_set_new(r, "recording", json_boolean(v->status.recording));
		if (!ok && v->status.command_seq == c->command_seq && c->command_seq != 0 &&
		    v->status.command_status < 0)
			json_object_set_new(r, "reason", json_string(v->status.command_reason));
	}
	char *s = r ? json_dumps(r, JSON_COMPACT | JSON_PRESERVE_ORDER) : NULL;
	snprintf(out, cap, "%s", s ? s : "{\"ok\":false,\"outcome\":\"error\",\"message\":\"out of memory\"}");
	free(s);
	json_decref(r);
}

static int parse_request(enum bridge_service kind, const unsigned char *payload, size_t len,
			 pamhil_ServerCommand *cmd, char *msg, size_t msglen)
{
	const char *name = services[kind].name;
	json_t *root = NULL;
	if (len > 0) {
		json_error_t err;
		root = json_loadb((const char *)payload, len, JSON_REJECT_DUPLICATES, &err);
		if (root == NULL || !json_is_object(root)) {
			snprintf(msg, msglen, "%s: the request must be a JSON object (%s)", name,
				 root ? "not an object" : err.text);
			json_decref(root);
			return -1;
		}
	}
	int rc = 0;
	if (kind == BRIDGE_SVC_RECORD_START) {
		/* the name as given (pamhild judges it and says why it refuses one) */
		json_t *p = json_object_get(root, "name");
		size_t plen = json_is_string(p) ? json_string_length(p) : 0;
		if (plen == 0 || plen > sizeof cmd->arg - 1 || strlen(json_string_value(p)) != plen ||
		    json_object_size(root) != 1) {
			snprintf(msg, msglen,
				 "record_start: the request is {\"name\": NAME}, NAME a file name of "
				 "1..%zu characters in the server's [log] record_dir",
				 sizeof cmd->arg - 1);
			rc = -1;
		} else {
			memcpy(cmd->arg, json_string_value(p), plen + 1);
		}
	} else if (root != NULL && json_object_size(root) > 0) {
		snprintf(msg, msglen, "%s: the request takes no fields (send {})", name);
		rc = -1;
	}
	json_decref(root);
	return rc;
}

int bridge_call_begin(struct bridge_call *c, enum bridge_service kind, uint32_t rig_id,
		      const struct bridge_rig_view *v, const unsigned char *payload, size_t len,
		      int64_t now_ns, int64_t timeout_ns, pamhil_ServerCommand *cmd, char *out,
		      size_t cap, char *msg, size_t msglen)
{
	static const int32_t kinds[BRIDGE_SVC_COUNT] = {
		[BRIDGE_SVC_SAFETY_RESET] = pamhil_SERVER_SAFETY_RESET,
		[BRIDGE_SVC_PLANT_RESET] = pamhil_SERVER_PLANT_RESET,
		[BRIDGE_SVC_RECORD_START] = pamhil_SERVER_RECORD_START,
		[BRIDGE_SVC_RECORD_STOP] = pamhil_SERVER_RECORD_STOP,
	};
	memset(c, 0, sizeof *c);
	memset(cmd, 0, sizeof *cmd);
	if ((unsigned)kind >= BRIDGE_SVC_COUNT) {
		snprintf(msg, msglen, "unknown service");
		return -1;
	}
	if (parse_request(kind, payload, len, cmd, msg, msglen) != 0)
		return -1;
	c->kind = kind;
	c->rig_id = rig_id;
	c->deadline_ns = now_ns + timeout_ns;
	cmd->rig_id = rig_id;
	cmd->kind = kinds[kind];
	if (!v->have_status) {
		reply(out, cap, false, "no_server", c, v,
		      "no ServerStatus from rig %" PRIu32 " yet: is pamhild running on this domain?", rig_id);
		return 1;
	}
	c->status_seq0 = v->status.seq;
	c->state_seq0 = v->have_state ? v->state.seq : v->status.periods;
	c->event_seq0 = v->have_event ? v->event.seq : 0;
	c->mode_rejects0 = v->status.rejected[pamhil_REJECT_MODE_RANGE];
	return 0;
}

static int poll_safety(const struct bridge_call *c, const struct bridge_rig_view *v, char *out,
		       size_t cap, bool settled)
{
	if (v->have_event && v->event.seq > c->event_seq0 && v->event.to_state == pamhil_SAFETY_NORMAL) {
		reply(out, cap, true, "normal", c, v, "safety reset: rig %" PRIu32 " normal (period %" PRIu64 ")",
		      c->rig_id, v->event.period);
		return 1;
	}
	if (v->status.seq > c->status_seq0 && v->status.safety_state == pamhil_SAFETY_NORMAL) {
		reply(out, cap, true, "normal", c, v, "safety normal (%" PRIu64 " trips so far)",
		      v->status.safety_trips);
		return 1;
	}
	if (settled) {
		reply(out, cap, false, "refused", c, v,
		      "safety reset refused: still tripped (cause %s is still present)",
		      pamhil_cause_name(v->status.safety_cause));
		return 1;
	}
	return 0;
}

static int poll_plant(const struct bridge_call *c, const struct bridge_rig_view *v, char *out,
		      size_t cap, bool settled)
{
	if (v->have_state && v->state.seq > c->state_seq0 && v->status.rate_hz > 0) {
		double reset_period = (double)v->state.seq - v->state.t_sim_s * v->status.rate_hz;
		if (llround(reset_period) >= (long long)c->state_seq0) {
			reply(out, cap, true, "plant_reset", c, v, "plant reset at period %lld",
			      llround(reset_period));
			return 1;
		}
	}
	if (v->status.rejected[pamhil_REJECT_MODE_RANGE] > c->mode_rejects0) {
		reply(out, cap, false, "refused", c, v,
		      "plant reset refused by pamhild (mode_range: not possible in rig mode)");
		return 1;
	}
	(void)settled; /* a reset shows in the states, however late */
	return 0;
}

/* pamhild's answer: the ServerStatus whose command_seq is the call's */
static int poll_record(const struct bridge_call *c, const struct bridge_rig_view *v, char *out,
		       size_t cap)
{
	bool start = c->kind == BRIDGE_SVC_RECORD_START;
	if (v->status.seq <= c->status_seq0 || v->status.command_seq != c->command_seq)
		return 0;
	if (v->status.command_status < 0) {
		reply(out, cap, false, "refused", c, v, "%s refused by pamhild rig %" PRIu32 " (%s): %s",
		      services[c->kind].name, c->rig_id, pamhil_reject_name(-v->status.command_status - 1),
		      v->status.command_reason);
		return 1;
	}
	reply(out, cap, true, start ? "recording" : "stopped", c, v, "rig %" PRIu32 " %s", c->rig_id,
	      start ? "records" : "stopped recording");
	return 1;
}

void bridge_call_sent(struct bridge_call *c, uint64_t seq)
{
	c->command_seq = seq;
}

int bridge_call_poll(const struct bridge_call *c, const struct bridge_rig_view *v, int64_t now_ns,
		     char *out, size_t cap)
{
	if (v->status.mode == pamhil_MODE_LOCKSTEP &&
	    (c->kind == BRIDGE_SVC_SAFETY_RESET || c->kind == BRIDGE_SVC_PLANT_RESET)) {
		reply(out, cap, true, "lockstep", c, v, "%s sent; lockstep: it takes effect with the next step",
		      services[c->kind].name);
		return 1;
	}
	bool settled = v->status.seq >= c->status_seq0 + STATUS_SETTLED;
	int done = 0;
	if (c->kind == BRIDGE_SVC_SAFETY_RESET)
		done = poll_safety(c, v, out, cap, settled);
	else if (c->kind == BRIDGE_SVC_PLANT_RESET)
		done = poll_plant(c, v, out, cap, settled);
	else
		done = poll_record(c, v, out, cap);
	if (done)
		return 1;
	if (now_ns >= c->deadline_ns) {
		reply(out, cap, false, "timeout", c, v,
		      "%s: no sign of it from rig %" PRIu32 " (ServerStatus seq %" PRIu64 " -> %" PRIu64 ")",
		      services[c->kind].name, c->rig_id, c->status_seq0, v->status.seq);
		return 1;
	}
	return 0;
}
