/* pamhil_json.c - the field tables of the recorded types and the JSON
 * Schema and message writers that walk them (see pamhil_json.h). A field
 * added to pamhil.idl must be added here: tests/unit/mcap checks that the
 * fields tile each C type and tests/integration/test_mcap_record.py that
 * their names are the IDL's.
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "pamhil_json.h"

static const char *const valve_modes[] = {"VALVE_EXHAUST", "VALVE_HOLD", "VALVE_FILL",
					  "VALVE_PROPORTIONAL", NULL};
static const char *const server_modes[] = {"MODE_SIM", "MODE_LOCKSTEP", "MODE_RIG", NULL};
static const char *const fault_kinds[] = {"FAULT_LOAD_SEPARATION", "FAULT_LOAD_CHANGE",
					  "FAULT_SENSOR_BIAS", "FAULT_SENSOR_STUCK",
					  "FAULT_VALVE_STUCK", "FAULT_LEAK", "FAULT_CLEAR",
					  "FAULT_SENSOR_NOISE", NULL};
static const char *const sensors[] = {"SENSOR_PRESSURE", "SENSOR_POSITION", NULL};
static const char *const safety_states[] = {"SAFETY_NORMAL", "SAFETY_TRIPPED", NULL};
static const char *const causes[] = {"CAUSE_NONE", "CAUSE_OVERSPEED", "CAUSE_LOAD_SEPARATION",
				     "CAUSE_WATCHDOG", "CAUSE_PRESSURE_LIMIT", "CAUSE_STROKE_LIMIT",
				     "CAUSE_POSITION_LIMIT", "CAUSE_CAN_HEARTBEAT", "CAUSE_CAN_BUS_OFF",
				     "CAUSE_CAN_ERROR_PASSIVE", "CAUSE_CAN_STALE_PDO", "CAUSE_RESIDUAL",
				     NULL};

#define F(T, m, k, d) {#m, PAMHIL_JSON_##k, offsetof(T, m), sizeof(((T *)0)->m), 0, d, NULL}
#define E(T, m, names, d) {#m, PAMHIL_JSON_I32, offsetof(T, m), sizeof(((T *)0)->m), 0, d, names}
#define TYPE(T, idl, fields, d) \
	{"pamhil::" idl, "pamhil_" idl, sizeof(T), fields, sizeof fields / sizeof fields[0], d}

#define T pamhil_ValveCommand
static const struct pamhil_json_field valve_fields[] = {
	F(T, rig_id, U32, "key: the rig"),
	F(T, seq, U64, "strictly increasing per writer"),
	F(T, source_time_ns, I64, "ns, the writer's CLOCK_MONOTONIC"),
	E(T, mode, valve_modes, "VALVE_*"),
	F(T, u, F64, "proportional set point [-1, 1]"),
};
#undef T
const struct pamhil_json_type pamhil_json_ValveCommand =
	TYPE(pamhil_ValveCommand, "ValveCommand", valve_fields, "a valve command (pamhild: as applied)");

#define T pamhil_OperatorInput
static const struct pamhil_json_field operator_fields[] = {
	F(T, rig_id, U32, "key: the rig"),
	F(T, seq, U64, NULL),
	F(T, source_time_ns, I64, "ns, the writer's CLOCK_MONOTONIC"),
	F(T, force_N, F64, "N, operator force Q at the load point, up positive"),
};
#undef T
const struct pamhil_json_type pamhil_json_OperatorInput =
	TYPE(pamhil_OperatorInput, "OperatorInput", operator_fields, "the operator's hand force");

#define T pamhil_Disturbance
static const struct pamhil_json_field disturbance_fields[] = {
	F(T, rig_id, U32, "key: the rig"),
	F(T, seq, U64, NULL),
	F(T, source_time_ns, I64, "ns, the writer's CLOCK_MONOTONIC"),
	E(T, kind, fault_kinds, "FAULT_*"),
	F(T, at_time_s, F64, "s, plant time to apply it; < 0: at once"),
	F(T, value, F64, "kg, m, Pa or m^2 as kind says (sensor noise: sigma)"),
	E(T, channel, sensors, "SENSOR_* (sensor faults)"),
};
#undef T
const struct pamhil_json_type pamhil_json_Disturbance =
	TYPE(pamhil_Disturbance, "Disturbance", disturbance_fields, "an injected fault");

#define T pamhil_PlantState
static const struct pamhil_json_field state_fields[] = {
	F(T, rig_id, U32, "key: the rig"),
	F(T, seq, U64, "period index"),
	F(T, t_sim_s, F64, "s, plant time at the end of the period"),
	F(T, t_mono_ns, I64, "ns, server CLOCK_MONOTONIC at the end of the period"),
	F(T, x_m, F64, "m, muscle contraction x (measured)"),
	F(T, v_m_s, F64, "m/s, x'"),
	F(T, a_m_s2, F64, "m/s^2, x''"),
	F(T, pressure_MPa_gauge, F64, "MPa gauge, bladder pressure p - p_A"),
	F(T, force_N, F64, "N, muscle force T(x, p)"),
	F(T, arm_position_m, F64, "m, X_M = K x"),
	F(T, arm_velocity_m_s, F64, "m/s, X_M'"),
	F(T, arm_accel_m_s2, F64, "m/s^2, X_M''"),
	F(T, load_kg, F64, "kg, load the plant carries"),
	F(T, operator_force_N, F64, "N, Q applied"),
	E(T, valve_mode, valve_modes, "VALVE_* applied this period"),
	F(T, valve_u, F64, "proportional set point applied"),
	F(T, damper_engaged, BOOL, "hydraulic damper on"),
	E(T, safety_state, safety_states, "SAFETY_*"),
	E(T, safety_cause, causes, "CAUSE_* of the latched trip"),
	F(T, last_valve_seq, U64, "seq of the ValveCommand applied"),
	F(T, last_operator_seq, U64, "seq of the OperatorInput applied"),
	F(T, faults, U32, "bits 1 << FAULT_* of the active faults"),
	F(T, measured, BOOL, "rig mode: x and p from the sensors"),
	F(T, residual_x_m, F64, "m, rig mode: measured - twin"),
	F(T, residual_pressure_MPa, F64, "MPa, rig mode: measured - twin"),
};
#undef T
const struct pamhil_json_type pamhil_json_PlantState =
	TYPE(pamhil_PlantState, "PlantState", state_fields, "the plant's state at the end of a period");

#define T pamhil_SafetyEvent
static const struct pamhil_json_field event_fields[] = {
	F(T, rig_id, U32, "key: the rig"),
	F(T, seq, U64, "event counter"),
	F(T, period, U64, "period index of the transition"),
	F(T, t_sim_s, F64, "s, plant time"),
	F(T, t_mono_ns, I64, "ns, server CLOCK_MONOTONIC"),
	E(T, from_state, safety_states, "SAFETY_*"),
	E(T, to_state, safety_states, "SAFETY_*"),
	E(T, cause, causes, "CAUSE_*"),
	F(T, actions, I32, "ACTION_* bits: 1 damper, 2 valve hold, 4 valve safe, 8 block commands"),
	F(T, arm_position_m, F64, "m, at the trip"),
	F(T, arm_velocity_m_s, F64, "m/s"),
	F(T, arm_accel_m_s2, F64, "m/s^2"),
	F(T, pressure_MPa_gauge, F64, "MPa gauge"),
	F(T, load_estimate_kg, F64, "kg"),
	F(T, detail, F64, "the monitored value that crossed its bound"),
	F(T, bound, F64, "the bound"),
	F(T, faults, U32, "bits 1 << FAULT_* of the active faults"),
	F(T, fault_time_s, F64, "s, plant time of the newest injected fault, -1: none"),
};
#undef T
const struct pamhil_json_type pamhil_json_SafetyEvent =
	TYPE(pamhil_SafetyEvent, "SafetyEvent", event_fields, "a safety transition");

#define T pamhil_TimingStats
static const struct pamhil_json_field timing_fields[] = {
	F(T, min_us, F64, "us"), F(T, mean_us, F64, "us"), F(T, p50_us, F64, "us"),
	F(T, p99_us, F64, "us"), F(T, max_us, F64, "us"),
};
#undef T
const struct pamhil_json_type pamhil_json_TimingStats =
	TYPE(pamhil_TimingStats, "TimingStats", timing_fields, "a timing histogram's summary");

#define T pamhil_ServerStatus
static const struct pamhil_json_field status_fields[] = {
	F(T, rig_id, U32, "key: the rig"),
	F(T, seq, U64, "status counter"),
	F(T, rate_hz, F64, "Hz, period rate"),
	E(T, mode, server_modes, "MODE_*"),
	F(T, uptime_s, F64, "s, since start"),
	F(T, t_sim_s, F64, "s, plant time"),
	F(T, periods, U64, "periods run"),
	F(T, overruns, U64, "periods whose deadline was missed"),
	F(T, missed_periods, U64, "periods skipped by the overrun policy"),
	F(T, wake_latency, TIMING, "us, RT thread wake-up after its planned time"),
	F(T, compute, TIMING, "us, the work of one period"),
	F(T, commands_applied, U64, "valve commands applied"),
	F(T, commands_superseded, U64, "valve commands not applied because a newer one was"),
	{"rejected", PAMHIL_JSON_U64_ARRAY, offsetof(T, rejected), sizeof(((T *)0)->rejected),
	 sizeof(((T *)0)->rejected) / sizeof(uint64_t),
	 "inputs rejected by REJECT_* cause: not_finite mode_range u_range force_range unknown_rig "
	 "stale out_of_order blocked fault_range mailbox_full lockstep can_frame server_command", NULL},
	E(T, safety_state, safety_states, "SAFETY_*"),
	E(T, safety_cause, causes, "CAUSE_*"),
	F(T, safety_trips, U64, "trips so far"),
	F(T, rt_scheduling, BOOL, "SCHED_FIFO granted"),
	F(T, recording, BOOL, "the server's recording is on"),
	F(T, states_dropped, U64, "RT -> publisher hand-off full: states not published"),
	F(T, reference_replayed, BOOL, "a Reference is published with every PlantState"),
	F(T, command_seq, U64, "seq of the newest ServerCommand handled (0: none)"),
	F(T, command_status, I32, "its answer: 0 done, < 0 refused (REJECT_* negated - 1)"),
	F(T, command_reason, STRING, "why it was refused; empty when done"),
	F(T, secured, BOOL, "DDS Security on"),
	F(T, insecure, BOOL, "rig mode running open by [dds] insecure = true"),
	F(T, residual_x_p99_m, F64, "m, rig: p99 of |x measured - twin| since start"),
	F(T, residual_pressure_p99_MPa, F64, "MPa, rig: p99 of |p measured - twin| since start"),
	F(T, residual_samples, U64, "rig: measured periods in the residual p99s"),
	F(T, last_disturbance_seq, U64, "the newest Disturbance seq received (accepted or a resend)"),
};
#undef T
const struct pamhil_json_type pamhil_json_ServerStatus =
	TYPE(pamhil_ServerStatus, "ServerStatus", status_fields, "the server's status, about 10 Hz");

/* ---- writing ---- */

struct out {
	char *p;
	size_t n, cap;
	bool ok;
};

static void put(struct out *o, const char *s, size_t n)
{
	if (!o->ok || o->n + n >= o->cap) {
		o->ok = false;
		return;
	}
	memcpy(o->p + o->n, s, n);
	o->n += n;
}

static void puts_(struct out *o, const char *s)
{
	put(o, s, strlen(s));
}

/* a JSON string of the first n bytes of s (up to its NUL): quotes and
 * backslashes escaped, control characters as \u00XX */
static void put_string_n(struct out *o, const char *s, size_t n)
{
	put(o, "\"", 1);
	for (size_t i = 0; i < n && s[i] != '\0'; i++) {
		unsigned char c = (unsigned char)s[i];
		if (c < 0x20) {
			char e[8];
			snprintf(e, sizeof e, "\\u%04x", c);
			put(o, e, 6);
			continue;
		}
		if (c == '"' || c == '\\')
			put(o, "\\", 1);
		put(o, &s[i], 1);
	}
	put(o, "\"", 1);
}

static void put_string(struct out *o, const char *s)
{
	put_string_n(o, s, strlen(s));
}

static void put_u64(struct out *o, uint64_t v)
{
	char d[24];
	int i = (int)sizeof d;
	do {
		d[--i] = (char)('0' + v % 10);
		v /= 10;
	} while (v != 0);
	put(o, d + i, sizeof d - (size_t)i);
}

static void put_i64(struct out *o, int64_t v)
{
	if (v < 0) {
		put(o, "-", 1);
		put_u64(o, (uint64_t)0 - (uint64_t)v);
	} else {
		put_u64(o, (uint64_t)v);
	}
}

static void put_f64(struct out *o, double v)
{
	if (!isfinite(v)) {
		put(o, "null", 4);
		return;
	}
	char d[32];
	int n = snprintf(d, sizeof d, "%.17g", v);
	put(o, d, (size_t)n);
}

static void put_object(struct out *o, const struct pamhil_json_type *t, const unsigned char *p);

static void put_value(struct out *o, const struct pamhil_json_field *f, const unsigned char *p)
{
	const unsigned char *m = p + f->offset;
	uint32_t u32;
	int32_t i32;
	uint64_t u64;
	int64_t i64;
	double d;
	bool b;
	switch (f->kind) {
	case PAMHIL_JSON_U32: memcpy(&u32, m, 4); put_u64(o, u32); break;
	case PAMHIL_JSON_I32: memcpy(&i32, m, 4); put_i64(o, i32); break;
	case PAMHIL_JSON_U64: memcpy(&u64, m, 8); put_u64(o, u64); break;
	case PAMHIL_JSON_I64: memcpy(&i64, m, 8); put_i64(o, i64); break;
	case PAMHIL_JSON_F64: memcpy(&d, m, 8); put_f64(o, d); break;
	case PAMHIL_JSON_BOOL:
		memcpy(&b, m, sizeof b);
		puts_(o, b ? "true" : "false");
		break;
	case PAMHIL_JSON_TIMING: put_object(o, &pamhil_json_TimingStats, m); break;
	case PAMHIL_JSON_STRING: put_string_n(o, (const char *)m, f->size); break;
	case PAMHIL_JSON_U64_ARRAY:
		put(o, "[", 1);
		for (unsigned i = 0; i < f->count; i++) {
			memcpy(&u64, m + 8 * i, 8);
			if (i > 0)
				put(o, ",", 1);
			put_u64(o, u64);
		}
		put(o, "]", 1);
		break;
	}
}

static void put_object(struct out *o, const struct pamhil_json_type *t, const unsigned char *p)
{
	put(o, "{", 1);
	for (unsigned i = 0; i < t->n_fields; i++) {
		if (i > 0)
			put(o, ",", 1);
		put_string(o, t->fields[i].name);
		put(o, ":", 1);
		put_value(o, &t->fields[i], p);
	}
	put(o, "}", 1);
}

static size_t finish(struct out *o)
{
	if (!o->ok || o->n >= o->cap) {
		if (o->cap > 0)
			o->p[0] = '\0';
		return 0;
	}
	o->p[o->n] = '\0';
	return o->n;
}

size_t pamhil_json_encode(const struct pamhil_json_type *t, const void *sample, char *buf, size_t cap)
{
	struct out o = {.p = buf, .cap = cap, .ok = true};
	put_object(&o, t, sample);
	return finish(&o);
}

/* ---- the schema ---- */

static void put_schema_object(struct out *o, const struct pamhil_json_type *t, bool top);

static void put_enum(struct out *o, const char *const *names)
{
	puts_(o, ",\"oneOf\":[");
	for (unsigned i = 0; names[i] != NULL; i++) {
		if (i > 0)
			put(o, ",", 1);
		puts_(o, "{\"const\":");
		put_u64(o, i);
		puts_(o, ",\"title\":");
		put_string(o, names[i]);
		put(o, "}", 1);
	}
	put(o, "]", 1);
}

static void put_field_schema(struct out *o, const struct pamhil_json_field *f)
{
	static const char *const types[] = {
		[PAMHIL_JSON_U32] = "integer", [PAMHIL_JSON_I32] = "integer",
		[PAMHIL_JSON_U64] = "integer", [PAMHIL_JSON_I64] = "integer",
		[PAMHIL_JSON_F64] = "number",  [PAMHIL_JSON_BOOL] = "boolean",
		[PAMHIL_JSON_STRING] = "string",
	};
	if (f->kind == PAMHIL_JSON_TIMING) {
		put_schema_object(o, &pamhil_json_TimingStats, false);
		return;
	}
	put(o, "{", 1);
	if (f->kind == PAMHIL_JSON_U64_ARRAY) {
		puts_(o, "\"type\":\"array\",\"items\":{\"type\":\"integer\",\"minimum\":0},\"minItems\":");
		put_u64(o, f->count);
		puts_(o, ",\"maxItems\":");
		put_u64(o, f->count);
	} else {
		puts_(o, "\"type\":");
		put_string(o, types[f->kind]);
		if (f->kind == PAMHIL_JSON_U32 || f->kind == PAMHIL_JSON_U64)
			puts_(o, ",\"minimum\":0");
		if (f->kind == PAMHIL_JSON_STRING) {
			puts_(o, ",\"maxLength\":");
			put_u64(o, f->size - 1);
		}
	}
	if (f->desc != NULL) {
		puts_(o, ",\"description\":");
		put_string(o, f->desc);
	}
	if (f->enums != NULL)
		put_enum(o, f->enums);
	put(o, "}", 1);
}

static void put_schema_object(struct out *o, const struct pamhil_json_type *t, bool top)
{
	puts_(o, top ? "{\"$schema\":\"https://json-schema.org/draft/2020-12/schema\",\"title\":"
		     : "{\"title\":");
	put_string(o, t->name);
	if (t->desc != NULL) {
		puts_(o, ",\"description\":");
		put_string(o, t->desc);
	}
	puts_(o, ",\"type\":\"object\",\"properties\":{");
	for (unsigned i = 0; i < t->n_fields; i++) {
		if (i > 0)
			put(o, ",", 1);
		put_string(o, t->fields[i].name);
		put(o, ":", 1);
		put_field_schema(o, &t->fields[i]);
	}
	puts_(o, "},\"required\":[");
	for (unsigned i = 0; i < t->n_fields; i++) {
		if (i > 0)
			put(o, ",", 1);
		put_string(o, t->fields[i].name);
	}
	puts_(o, "],\"additionalProperties\":false}");
}

size_t pamhil_json_schema(const struct pamhil_json_type *t, char *buf, size_t cap)
{
	struct out o = {.p = buf, .cap = cap, .ok = true};
	put_schema_object(&o, t, true);
	return finish(&o);
}
