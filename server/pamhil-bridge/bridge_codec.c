/* bridge_codec.c - JSON encoder, JSON Schema and client decoder of the
 * pamhil topics from one field table per type (see bridge_codec.h). The
 * tables follow idl/pamhil.idl field for field; tests/unit/bridge checks
 * that every field of every type round-trips through jansson bit for bit.
 */
#include "bridge_codec.h"

#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum kind { K_U32, K_U64, K_I32, K_I64, K_F64, K_BOOL, K_STR, K_TIMING, K_U64_ARRAY };

/* client: the field a client may set when it publishes (F_CLIENT), and
 * must (F_REQUIRED) */
enum { F_CLIENT = 1, F_REQUIRED = 2 };

struct field {
	const char *name;
	enum kind kind;
	size_t offset;
	size_t count; /* K_STR: capacity with the NUL; K_U64_ARRAY: elements */
	unsigned flags;
	const char *doc;
};

#define F(T, m, k, fl, d) {#m, k, offsetof(T, m), 0, fl, d}
#define FN(T, m, k, n, d) {#m, k, offsetof(T, m), n, 0, d}

static const struct field valve_fields[] = {
	F(pamhil_ValveCommand, rig_id, K_U32, 0, "rig (DDS key); the channel's rig"),
	F(pamhil_ValveCommand, seq, K_U64, 0, "strictly increasing per writer"),
	F(pamhil_ValveCommand, source_time_ns, K_I64, 0, "writer's CLOCK_MONOTONIC [ns]"),
	F(pamhil_ValveCommand, mode, K_I32, F_CLIENT | F_REQUIRED,
	  "VALVE_*: 0 exhaust, 1 hold, 2 fill, 3 proportional"),
	F(pamhil_ValveCommand, u, K_F64, F_CLIENT, "proportional set point [-1, 1]"),
};

static const struct field operator_fields[] = {
	F(pamhil_OperatorInput, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_OperatorInput, seq, K_U64, 0, "strictly increasing per writer"),
	F(pamhil_OperatorInput, source_time_ns, K_I64, 0, "writer's CLOCK_MONOTONIC [ns]"),
	F(pamhil_OperatorInput, force_N, K_F64, F_CLIENT | F_REQUIRED,
	  "operator force Q at the load point [N], up positive"),
};

static const struct field disturbance_fields[] = {
	F(pamhil_Disturbance, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_Disturbance, seq, K_U64, 0, "strictly increasing per writer"),
	F(pamhil_Disturbance, source_time_ns, K_I64, 0, "writer's CLOCK_MONOTONIC [ns]"),
	F(pamhil_Disturbance, kind, K_I32, F_CLIENT | F_REQUIRED,
	  "FAULT_*: 0 load separation, 1 load change, 2 sensor bias, 3 sensor stuck, "
	  "4 valve stuck, 5 leak, 6 clear, 7 sensor noise"),
	F(pamhil_Disturbance, at_time_s, K_F64, F_CLIENT,
	  "plant time to apply it [s]; < 0 (default): at once"),
	F(pamhil_Disturbance, value, K_F64, F_CLIENT,
	  "load [kg], bias or noise sigma [Pa or m], leak area [m^2]"),
	F(pamhil_Disturbance, channel, K_I32, F_CLIENT, "SENSOR_*: 0 pressure, 1 position"),
};

static const struct field state_fields[] = {
	F(pamhil_PlantState, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_PlantState, seq, K_U64, 0, "period index after this period"),
	F(pamhil_PlantState, t_sim_s, K_F64, 0, "plant time at the end of the period [s]"),
	F(pamhil_PlantState, t_mono_ns, K_I64, 0, "server CLOCK_MONOTONIC at the end of the period [ns]"),
	F(pamhil_PlantState, x_m, K_F64, 0, "muscle contraction x [m]"),
	F(pamhil_PlantState, v_m_s, K_F64, 0, "x' [m/s]"),
	F(pamhil_PlantState, a_m_s2, K_F64, 0, "x'' [m/s^2]"),
	F(pamhil_PlantState, pressure_MPa_gauge, K_F64, 0, "bladder pressure p - p_A [MPa]"),
	F(pamhil_PlantState, force_N, K_F64, 0, "muscle force T(x, p) [N]"),
	F(pamhil_PlantState, arm_position_m, K_F64, 0, "arm position X_M [m]"),
	F(pamhil_PlantState, arm_velocity_m_s, K_F64, 0, "X_M' [m/s]"),
	F(pamhil_PlantState, arm_accel_m_s2, K_F64, 0, "X_M'' [m/s^2]"),
	F(pamhil_PlantState, load_kg, K_F64, 0, "load mass carried [kg]"),
	F(pamhil_PlantState, operator_force_N, K_F64, 0, "operator force Q applied [N]"),
	F(pamhil_PlantState, valve_mode, K_I32, 0, "VALVE_* applied this period"),
	F(pamhil_PlantState, valve_u, K_F64, 0, "proportional set point applied"),
	F(pamhil_PlantState, damper_engaged, K_BOOL, 0, "hydraulic damper on"),
	F(pamhil_PlantState, safety_state, K_I32, 0, "SAFETY_*: 0 normal, 1 tripped"),
	F(pamhil_PlantState, safety_cause, K_I32, 0, "CAUSE_* of the latched trip"),
	F(pamhil_PlantState, last_valve_seq, K_U64, 0, "seq of the ValveCommand applied"),
	F(pamhil_PlantState, last_operator_seq, K_U64, 0, "seq of the OperatorInput applied"),
	F(pamhil_PlantState, faults, K_U32, 0, "1 << FAULT_* of every active fault"),
	F(pamhil_PlantState, measured, K_BOOL, 0, "rig mode: x and p from the sensors"),
	F(pamhil_PlantState, residual_x_m, K_F64, 0, "rig mode: measured - twin x [m]"),
	F(pamhil_PlantState, residual_pressure_MPa, K_F64, 0, "rig mode: measured - twin p [MPa]"),
};

static const struct field event_fields[] = {
	F(pamhil_SafetyEvent, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_SafetyEvent, seq, K_U64, 0, "event counter"),
	F(pamhil_SafetyEvent, period, K_U64, 0, "period index of the transition"),
	F(pamhil_SafetyEvent, t_sim_s, K_F64, 0, "plant time [s]"),
	F(pamhil_SafetyEvent, t_mono_ns, K_I64, 0, "server CLOCK_MONOTONIC [ns]"),
	F(pamhil_SafetyEvent, from_state, K_I32, 0, "SAFETY_*"),
	F(pamhil_SafetyEvent, to_state, K_I32, 0, "SAFETY_*"),
	F(pamhil_SafetyEvent, cause, K_I32, 0,
	  "CAUSE_*: 1 overspeed, 2 load_separation, 3 watchdog, 4 pressure_limit, 5 "
	  "stroke_limit, 6 position_limit, 7 can_heartbeat, 8 can_bus_off, 9 "
	  "can_error_passive, 10 can_stale_pdo, 11 residual"),
	F(pamhil_SafetyEvent, actions, K_I32, 0, "ACTION_* bits: 1 damper, 2 valve hold, 4 valve safe, 8 block commands"),
	F(pamhil_SafetyEvent, arm_position_m, K_F64, 0, "X_M at the transition [m]"),
	F(pamhil_SafetyEvent, arm_velocity_m_s, K_F64, 0, "X_M' [m/s]"),
	F(pamhil_SafetyEvent, arm_accel_m_s2, K_F64, 0, "X_M'' [m/s^2]"),
	F(pamhil_SafetyEvent, pressure_MPa_gauge, K_F64, 0, "p - p_A [MPa]"),
	F(pamhil_SafetyEvent, load_estimate_kg, K_F64, 0, "load estimate [kg]"),
	F(pamhil_SafetyEvent, detail, K_F64, 0, "the monitored value that crossed its bound"),
	F(pamhil_SafetyEvent, bound, K_F64, 0, "and the bound"),
	F(pamhil_SafetyEvent, faults, K_U32, 0, "active injected faults (1 << FAULT_*)"),
	F(pamhil_SafetyEvent, fault_time_s, K_F64, 0, "plant time of the newest fault [s], -1: none"),
};

static const struct field status_fields[] = {
	F(pamhil_ServerStatus, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_ServerStatus, seq, K_U64, 0, "status counter"),
	F(pamhil_ServerStatus, rate_hz, K_F64, 0, "period rate [Hz]"),
	F(pamhil_ServerStatus, mode, K_I32, 0, "MODE_*: 0 sim, 1 lockstep, 2 rig"),
	F(pamhil_ServerStatus, uptime_s, K_F64, 0, "since start [s]"),
	F(pamhil_ServerStatus, t_sim_s, K_F64, 0, "plant time [s]"),
	F(pamhil_ServerStatus, periods, K_U64, 0, "periods run"),
	F(pamhil_ServerStatus, overruns, K_U64, 0, "periods whose deadline was missed"),
	F(pamhil_ServerStatus, missed_periods, K_U64, 0, "periods skipped by the overrun policy"),
	F(pamhil_ServerStatus, wake_latency, K_TIMING, 0, "RT thread wake-up after its planned time [us]"),
	F(pamhil_ServerStatus, compute, K_TIMING, 0, "work of one period [us]"),
	F(pamhil_ServerStatus, commands_applied, K_U64, 0, "valve commands applied"),
	F(pamhil_ServerStatus, commands_superseded, K_U64, 0, "valve commands a newer one replaced"),
	FN(pamhil_ServerStatus, rejected, K_U64_ARRAY, pamhil_REJECT_COUNT,
	   "inputs rejected by REJECT_* cause: not_finite, mode_range, u_range, force_range, "
	   "unknown_rig, stale, out_of_order, blocked, fault_range, mailbox_full, lockstep, "
	   "can_frame, server_command"),
	F(pamhil_ServerStatus, safety_state, K_I32, 0, "SAFETY_*"),
	F(pamhil_ServerStatus, safety_cause, K_I32, 0, "CAUSE_*"),
	F(pamhil_ServerStatus, safety_trips, K_U64, 0, "trips so far"),
	F(pamhil_ServerStatus, rt_scheduling, K_BOOL, 0, "SCHED_FIFO granted"),
	F(pamhil_ServerStatus, recording, K_BOOL, 0, "the server's recording is on"),
	F(pamhil_ServerStatus, states_dropped, K_U64, 0, "states the RT thread could not hand over"),
	F(pamhil_ServerStatus, reference_replayed, K_BOOL, 0, "a Reference is published with every PlantState"),
	F(pamhil_ServerStatus, command_seq, K_U64, 0, "seq of the newest ServerCommand handled (0: none)"),
	F(pamhil_ServerStatus, command_status, K_I32, 0, "its answer: 0 done, < 0 refused (REJECT_* negated - 1)"),
	FN(pamhil_ServerStatus, command_reason, K_STR, sizeof(((pamhil_ServerStatus *)0)->command_reason),
	   "why it was refused; empty when done"),
	F(pamhil_ServerStatus, secured, K_BOOL, 0, "DDS Security on"),
	F(pamhil_ServerStatus, insecure, K_BOOL, 0, "rig mode running open by [dds] insecure = true"),
	F(pamhil_ServerStatus, residual_x_p99_m, K_F64, 0, "rig: p99 of |x measured - twin| since start [m]"),
	F(pamhil_ServerStatus, residual_pressure_p99_MPa, K_F64, 0, "rig: p99 of |p measured - twin| since start [MPa]"),
	F(pamhil_ServerStatus, residual_samples, K_U64, 0, "rig: measured periods in the residual p99s"),
	F(pamhil_ServerStatus, last_disturbance_seq, K_U64, 0, "the newest Disturbance seq received (accepted or a resend)"),
};

static const struct field step_request_fields[] = {
	F(pamhil_StepRequest, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_StepRequest, seq, K_U64, 0, "request counter; the reply carries it"),
	F(pamhil_StepRequest, periods, K_U32, 0, "periods to advance"),
	F(pamhil_StepRequest, valve_seq, K_U64, 0, "run once this ValveCommand arrived (0: none)"),
	F(pamhil_StepRequest, operator_seq, K_U64, 0, "the same for OperatorInput"),
};

static const struct field step_reply_fields[] = {
	F(pamhil_StepReply, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_StepReply, seq, K_U64, 0, "the request's seq"),
	F(pamhil_StepReply, period, K_U64, 0, "period index after the step"),
	F(pamhil_StepReply, t_sim_s, K_F64, 0, "plant time after the step [s]"),
	F(pamhil_StepReply, status, K_I32, 0, "0 ok; < 0 refused with cause -status - 1"),
};

static const struct field command_fields[] = {
	F(pamhil_ServerCommand, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_ServerCommand, seq, K_U64, 0, "command counter"),
	F(pamhil_ServerCommand, kind, K_I32, 0,
	  "SERVER_*: 0 safety reset, 1 record start, 2 record stop, 3 plant reset"),
	FN(pamhil_ServerCommand, arg, K_STR, sizeof(((pamhil_ServerCommand *)0)->arg),
	   "record start: the file on the server's machine"),
};

static const struct field reference_fields[] = {
	F(pamhil_Reference, rig_id, K_U32, 0, "rig (DDS key)"),
	F(pamhil_Reference, seq, K_U64, 0, "the PlantState.seq it is published with"),
	F(pamhil_Reference, t_from_s, K_F64, 0, "plant time from which it holds [s]"),
	F(pamhil_Reference, position_m, K_F64, 0, "X_M set point [m]"),
	F(pamhil_Reference, velocity_m_s, K_F64, 0, "X_M' feed-forward [m/s], if has_velocity"),
	F(pamhil_Reference, has_velocity, K_BOOL, 0, "velocity_m_s is given"),
};

static const struct {
	const char *schema_name;
	const struct field *fields;
	size_t n;
} types[PAMHIL_TOPIC_COUNT] = {
#define T(id, name, tab) [id] = {"pamhil::" name, tab, sizeof tab / sizeof tab[0]}
	T(PAMHIL_TOPIC_VALVE_COMMAND, "ValveCommand", valve_fields),
	T(PAMHIL_TOPIC_OPERATOR_INPUT, "OperatorInput", operator_fields),
	T(PAMHIL_TOPIC_DISTURBANCE, "Disturbance", disturbance_fields),
	T(PAMHIL_TOPIC_PLANT_STATE, "PlantState", state_fields),
	T(PAMHIL_TOPIC_SAFETY_EVENT, "SafetyEvent", event_fields),
	T(PAMHIL_TOPIC_SERVER_STATUS, "ServerStatus", status_fields),
	T(PAMHIL_TOPIC_STEP_REQUEST, "StepRequest", step_request_fields),
	T(PAMHIL_TOPIC_STEP_REPLY, "StepReply", step_reply_fields),
	T(PAMHIL_TOPIC_SERVER_COMMAND, "ServerCommand", command_fields),
	T(PAMHIL_TOPIC_REFERENCE, "Reference", reference_fields),
#undef T
};

static const char *const timing_keys[5] = {"min_us", "mean_us", "p50_us", "p99_us", "max_us"};

const char *bridge_schema_name(enum pamhil_topic_id id)
{
	return (unsigned)id < PAMHIL_TOPIC_COUNT ? types[id].schema_name : NULL;
}

bool bridge_publishable(enum pamhil_topic_id id)
{
	return id == PAMHIL_TOPIC_VALVE_COMMAND || id == PAMHIL_TOPIC_OPERATOR_INPUT ||
	       id == PAMHIL_TOPIC_DISTURBANCE;
}

int bridge_topic_by_name(const char *name)
{
	if (name == NULL)
		return -1;
	const char *bare = strncmp(name, "pamhil_", 7) == 0 ? name + 7 : name;
	for (int i = 0; i < PAMHIL_TOPIC_COUNT; i++)
		if (strcmp(bare, types[i].schema_name + 8) == 0)
			return i;
	return -1;
}

/* ---- encoder ---- */

struct out {
	char *p;
	size_t cap, len;
	bool full;
};

static void put(struct out *o, const char *s, size_t n)
{
	if (o->full || o->len + n >= o->cap) {
		o->full = true;
		return;
	}
	memcpy(o->p + o->len, s, n);
	o->len += n;
	o->p[o->len] = '\0';
}

static void puts_(struct out *o, const char *s)
{
	put(o, s, strlen(s));
}

static void putf(struct out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void putf(struct out *o, const char *fmt, ...)
{
	if (o->full)
		return;
	va_list ap;
	va_start(ap, fmt);
	int n = vsnprintf(o->p + o->len, o->cap - o->len, fmt, ap);
	va_end(ap);
	if (n < 0 || (size_t)n >= o->cap - o->len) {
		o->full = true;
		return;
	}
	o->len += (size_t)n;
}

static void put_double(struct out *o, double v)
{
	if (isfinite(v))
		putf(o, "%.17g", v);
	else
		puts_(o, "null"); /* JSON has no NaN or infinity */
}

/* Length of the valid UTF-8 sequence at s (n bytes left), 0 if invalid. */
static size_t utf8_len(const unsigned char *s, size_t n)
{
	size_t len = s[0] < 0x80 ? 1 : (s[0] >> 5) == 6 ? 2 : (s[0] >> 4) == 14 ? 3 : (s[0] >> 3) == 30 ? 4 : 0;
	if (len == 0 || len > n || (len == 2 && s[0] < 0xc2))
		return 0;
	for (size_t i = 1; i < len; i++)
		if ((s[i] & 0xc0) != 0x80)
			return 0;
	return len;
}

/* A C string as a JSON string; an invalid UTF-8 byte becomes U+FFFD. */
static void put_string(struct out *o, const char *s, size_t cap)
{
	size_t n = strnlen(s, cap);
	put(o, "\"", 1);
	for (size_t i = 0; i < n;) {
		unsigned char c = (unsigned char)s[i];
		if (c == '"' || c == '\\') {
			char esc[2] = {'\\', (char)c};
			put(o, esc, 2);
			i++;
		} else if (c < 0x20) {
			putf(o, "\\u%04x", c);
			i++;
		} else {
			size_t l = utf8_len((const unsigned char *)s + i, n - i);
			if (l == 0) {
				puts_(o, "\\ufffd");
				i++;
			} else {
				put(o, s + i, l);
				i += l;
			}
		}
	}
	put(o, "\"", 1);
}

static void put_field(struct out *o, const struct field *f, const char *base)
{
	const char *p = base + f->offset;
	switch (f->kind) {
	case K_U32:
		putf(o, "%" PRIu32, *(const uint32_t *)(const void *)p);
		break;
	case K_U64:
		putf(o, "%" PRIu64, *(const uint64_t *)(const void *)p);
		break;
	case K_I32:
		putf(o, "%" PRId32, *(const int32_t *)(const void *)p);
		break;
	case K_I64:
		putf(o, "%" PRId64, *(const int64_t *)(const void *)p);
		break;
	case K_F64:
		put_double(o, *(const double *)(const void *)p);
		break;
	case K_BOOL:
		puts_(o, *(const bool *)(const void *)p ? "true" : "false");
		break;
	case K_STR:
		put_string(o, p, f->count);
		break;
	case K_TIMING: {
		const pamhil_TimingStats *t = (const pamhil_TimingStats *)(const void *)p;
		const double v[5] = {t->min_us, t->mean_us, t->p50_us, t->p99_us, t->max_us};
		for (int i = 0; i < 5; i++) {
			putf(o, "%s\"%s\":", i ? "," : "{", timing_keys[i]);
			put_double(o, v[i]);
		}
		puts_(o, "}");
		break;
	}
	case K_U64_ARRAY:
		for (size_t i = 0; i < f->count; i++)
			putf(o, "%s%" PRIu64, i ? "," : "[", ((const uint64_t *)(const void *)p)[i]);
		puts_(o, "]");
		break;
	}
}

size_t bridge_encode(enum pamhil_topic_id id, const void *sample, char *buf, size_t cap)
{
	if ((unsigned)id >= PAMHIL_TOPIC_COUNT || cap == 0)
		return 0;
	struct out o = {buf, cap, 0, false};
	buf[0] = '\0';
	for (size_t i = 0; i < types[id].n; i++) {
		putf(&o, "%s\"%s\":", i ? "," : "{", types[id].fields[i].name);
		put_field(&o, &types[id].fields[i], sample);
	}
	puts_(&o, "}");
	return o.full ? 0 : o.len;
}

/* ---- JSON Schema ---- */

static json_t *field_schema(const struct field *f)
{
	json_t *s = NULL;
	switch (f->kind) {
	case K_U32:
		s = json_pack("{s:s, s:i, s:I}", "type", "integer", "minimum", 0, "maximum",
			      (json_int_t)UINT32_MAX);
		break;
	case K_U64:
		s = json_pack("{s:s, s:i}", "type", "integer", "minimum", 0);
		break;
	case K_I32:
		s = json_pack("{s:s, s:I, s:I}", "type", "integer", "minimum", (json_int_t)INT32_MIN,
			      "maximum", (json_int_t)INT32_MAX);
		break;
	case K_I64:
		s = json_pack("{s:s}", "type", "integer");
		break;
	case K_F64:
		s = json_pack("{s:[s,s]}", "type", "number", "null");
		break;
	case K_BOOL:
		s = json_pack("{s:s}", "type", "boolean");
		break;
	case K_STR:
		s = json_pack("{s:s, s:I}", "type", "string", "maxLength", (json_int_t)f->count - 1);
		break;
	case K_TIMING: {
		json_t *props = json_object();
		for (int i = 0; i < 5; i++)
			json_object_set_new(props, timing_keys[i], json_pack("{s:[s,s]}", "type", "number", "null"));
		s = json_pack("{s:s, s:o}", "type", "object", "properties", props);
		break;
	}
	case K_U64_ARRAY:
		s = json_pack("{s:s, s:{s:s, s:i}, s:I, s:I}", "type", "array", "items", "type", "integer",
			      "minimum", 0, "minItems", (json_int_t)f->count, "maxItems",
			      (json_int_t)f->count);
		break;
	}
	if (s != NULL)
		json_object_set_new(s, "description", json_string(f->doc));
	return s;
}

char *bridge_json_schema(enum pamhil_topic_id id)
{
	if ((unsigned)id >= PAMHIL_TOPIC_COUNT)
		return NULL;
	json_t *props = json_object();
	json_t *req = json_array();
	for (size_t i = 0; i < types[id].n; i++) {
		json_object_set_new(props, types[id].fields[i].name, field_schema(&types[id].fields[i]));
		json_array_append_new(req, json_string(types[id].fields[i].name));
	}
	json_t *root = json_pack("{s:s, s:s, s:s, s:o, s:o}", "$schema",
				 "https://json-schema.org/draft/2020-12/schema", "title",
				 types[id].schema_name, "type", "object", "properties", props, "required", req);
	char *text = root ? json_dumps(root, JSON_COMPACT | JSON_PRESERVE_ORDER) : NULL;
	json_decref(root);
	return text;
}

/* ---- decoder ---- */

static const struct field *find_field(enum pamhil_topic_id id, const char *name)
{
	for (size_t i = 0; i < types[id].n; i++)
		if (strcmp(types[id].fields[i].name, name) == 0)
			return &types[id].fields[i];
	return NULL;
}

static int set_field(const struct field *f, json_t *v, void *sample, const char *type, char *msg,
		     size_t msglen)
{
	char *p = (char *)sample + f->offset;
	if (f->kind == K_F64) {
		if (!json_is_number(v)) {
			snprintf(msg, msglen, "%s.%s must be a number", type, f->name);
			return -1;
		}
		*(double *)(void *)p = json_number_value(v);
		return 0;
	}
	if (f->kind == K_I32) {
		if (!json_is_integer(v) || json_integer_value(v) < INT32_MIN ||
		    json_integer_value(v) > INT32_MAX) {
			snprintf(msg, msglen, "%s.%s must be an integer in [%d, %d]", type, f->name, INT32_MIN,
				 INT32_MAX);
			return -1;
		}
		*(int32_t *)(void *)p = (int32_t)json_integer_value(v);
		return 0;
	}
	snprintf(msg, msglen, "%s.%s cannot be set by a client", type, f->name);
	return -1;
}

int bridge_decode(enum pamhil_topic_id id, const char *json, size_t len, uint32_t rig_id,
		  void *sample, char *msg, size_t msglen)
{
	if (!bridge_publishable(id)) {
		snprintf(msg, msglen, "topic %s cannot be published by a client", pamhil_topic_name(id));
		return -1;
	}
	const char *type = types[id].schema_name + 8;
	memset(sample, 0, id == PAMHIL_TOPIC_VALVE_COMMAND    ? sizeof(pamhil_ValveCommand)
			  : id == PAMHIL_TOPIC_OPERATOR_INPUT ? sizeof(pamhil_OperatorInput)
							      : sizeof(pamhil_Disturbance));
	if (id == PAMHIL_TOPIC_DISTURBANCE)
		((pamhil_Disturbance *)sample)->at_time_s = -1.0; /* at once */
	json_error_t err;
	json_t *root = json_loadb(json, len, JSON_REJECT_DUPLICATES, &err);
	if (root == NULL) {
		snprintf(msg, msglen, "%s: not JSON (%s at byte %d)", type, err.text, err.position);
		return -1;
	}
	int rc = 0;
	if (!json_is_object(root)) {
		snprintf(msg, msglen, "%s: must be a JSON object", type);
		rc = -1;
	}
	const char *key;
	json_t *v;
	json_object_foreach(rc == 0 ? root : NULL, key, v)
	{
		const struct field *f = find_field(id, key);
		if (f == NULL) {
			snprintf(msg, msglen, "%s has no field '%s'", type, key);
			rc = -1;
		} else if (strcmp(key, "rig_id") == 0) {
			if (!json_is_integer(v) || json_integer_value(v) != (json_int_t)rig_id) {
				snprintf(msg, msglen, "%s.rig_id must be the channel's rig %" PRIu32, type, rig_id);
				rc = -1;
			}
		} else if (strcmp(key, "seq") == 0 || strcmp(key, "source_time_ns") == 0) {
			/* the bridge is the DDS writer: it numbers and stamps */
		} else if (!(f->flags & F_CLIENT)) {
			snprintf(msg, msglen, "%s.%s cannot be set by a client", type, key);
			rc = -1;
		} else {
			rc = set_field(f, v, sample, type, msg, msglen);
		}
		if (rc != 0)
			break;
	}
	for (size_t i = 0; rc == 0 && i < types[id].n; i++)
		if ((types[id].fields[i].flags & F_REQUIRED) &&
		    json_object_get(root, types[id].fields[i].name) == NULL) {
			snprintf(msg, msglen, "%s.%s is missing", type, types[id].fields[i].name);
			rc = -1;
		}
	json_decref(root);
	return rc;
}
