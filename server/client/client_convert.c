/* client_convert.c - the wire types as the public structs (client_convert.h).
 * Each type's field list is written once (an X-macro): it asserts the
 * field's offset and size in both structs and copies it. With the structs'
 * sizes equal too, a field missing from the list, added to the IDL or out
 * of order fails the build.
 */
#include <stddef.h>
#include <string.h>

#include "client_convert.h"

#define SAME_CONSTANT(name) _Static_assert(PAMHIL_##name == pamhil_##name, "PAMHIL_" #name " is the IDL's");
#define CONSTANTS(X)                                                                                       \
	X(VALVE_EXHAUST) X(VALVE_HOLD) X(VALVE_FILL) X(VALVE_PROPORTIONAL)                                 \
	X(MODE_SIM) X(MODE_LOCKSTEP) X(MODE_RIG)                                                           \
	X(FAULT_LOAD_SEPARATION) X(FAULT_LOAD_CHANGE) X(FAULT_SENSOR_BIAS) X(FAULT_SENSOR_STUCK)           \
	X(FAULT_VALVE_STUCK) X(FAULT_LEAK) X(FAULT_CLEAR) X(FAULT_SENSOR_NOISE) X(FAULT_KIND_COUNT)        \
	X(SENSOR_PRESSURE) X(SENSOR_POSITION)                                                              \
	X(SAFETY_NORMAL) X(SAFETY_TRIPPED)                                                                 \
	X(CAUSE_NONE) X(CAUSE_OVERSPEED) X(CAUSE_LOAD_SEPARATION) X(CAUSE_WATCHDOG)                        \
	X(CAUSE_PRESSURE_LIMIT) X(CAUSE_STROKE_LIMIT) X(CAUSE_POSITION_LIMIT) X(CAUSE_CAN_HEARTBEAT)       \
	X(CAUSE_CAN_BUS_OFF) X(CAUSE_CAN_ERROR_PASSIVE) X(CAUSE_CAN_STALE_PDO) X(CAUSE_RESIDUAL)           \
	X(CAUSE_COUNT)                                                                                     \
	X(ACTION_DAMPER) X(ACTION_VALVE_HOLD) X(ACTION_VALVE_SAFE) X(ACTION_BLOCK_COMMANDS)                \
	X(SERVER_SAFETY_RESET) X(SERVER_RECORD_START) X(SERVER_RECORD_STOP) X(SERVER_PLANT_RESET)          \
	X(REJECT_NOT_FINITE) X(REJECT_MODE_RANGE) X(REJECT_U_RANGE) X(REJECT_FORCE_RANGE)                  \
	X(REJECT_UNKNOWN_RIG) X(REJECT_STALE) X(REJECT_OUT_OF_ORDER) X(REJECT_BLOCKED)                     \
	X(REJECT_FAULT_RANGE) X(REJECT_MAILBOX_FULL) X(REJECT_LOCKSTEP) X(REJECT_CAN_FRAME)                \
	X(REJECT_SERVER_COMMAND) X(REJECT_COUNT)
CONSTANTS(SAME_CONSTANT)

/* a field of the public struct PUB and the wire struct WIRE: same place, same size */
#define SAME_FIELD(PUB, WIRE, f)                                                                           \
	_Static_assert(offsetof(PUB, f) == offsetof(WIRE, f) &&                                            \
			       sizeof(((PUB *)0)->f) == sizeof(((WIRE *)0)->f),                            \
		       #PUB "." #f " is " #WIRE "'s");

#define STATE_FIELDS(X)                                                                                    \
	X(rig_id) X(seq) X(t_sim_s) X(t_mono_ns) X(x_m) X(v_m_s) X(a_m_s2) X(pressure_MPa_gauge) X(force_N)  \
	X(arm_position_m) X(arm_velocity_m_s) X(arm_accel_m_s2) X(load_kg) X(operator_force_N)             \
	X(valve_mode) X(valve_u) X(damper_engaged) X(safety_state) X(safety_cause) X(last_valve_seq)       \
	X(last_operator_seq) X(faults) X(measured) X(residual_x_m) X(residual_pressure_MPa)
#define TIMING_FIELDS(X) X(min_us) X(mean_us) X(p50_us) X(p99_us) X(max_us)
/* the arrays and the nested struct are copied below */
#define STATUS_SCALARS(X)                                                                                  \
	X(rig_id) X(seq) X(rate_hz) X(mode) X(uptime_s) X(t_sim_s) X(periods) X(overruns)                  \
	X(missed_periods) X(commands_applied) X(commands_superseded) X(safety_state) X(safety_cause)       \
	X(safety_trips) X(rt_scheduling) X(recording) X(states_dropped) X(reference_replayed)              \
	X(command_seq) X(command_status) X(secured) X(insecure) X(residual_x_p99_m)                        \
	X(residual_pressure_p99_MPa) X(residual_samples) X(last_disturbance_seq)
#define STATUS_ARRAYS(X) X(wake_latency) X(compute) X(rejected) X(command_reason)
#define EVENT_FIELDS(X)                                                                                    \
	X(rig_id) X(seq) X(period) X(t_sim_s) X(t_mono_ns) X(from_state) X(to_state) X(cause) X(actions)   \
	X(arm_position_m) X(arm_velocity_m_s) X(arm_accel_m_s2) X(pressure_MPa_gauge)                      \
	X(load_estimate_kg) X(detail) X(bound) X(faults) X(fault_time_s)
#define REFERENCE_FIELDS(X) X(rig_id) X(seq) X(t_from_s) X(position_m) X(velocity_m_s) X(has_velocity)
#define REPLY_FIELDS(X) X(rig_id) X(seq) X(period) X(t_sim_s) X(status)
#define VALVE_FIELDS(X) X(rig_id) X(seq) X(source_time_ns) X(mode) X(u)
#define OPERATOR_FIELDS(X) X(rig_id) X(seq) X(source_time_ns) X(force_N)
#define DISTURBANCE_FIELDS(X) X(rig_id) X(seq) X(source_time_ns) X(kind) X(at_time_s) X(value) X(channel)
#define REQUEST_FIELDS(X) X(rig_id) X(seq) X(periods) X(valve_seq) X(operator_seq)
#define COMMAND_SCALARS(X) X(rig_id) X(seq) X(kind)

#define STATE_SAME(f) SAME_FIELD(struct pamhil_state, pamhil_PlantState, f)
#define TIMING_SAME(f) SAME_FIELD(struct pamhil_timing, pamhil_TimingStats, f)
#define STATUS_SAME(f) SAME_FIELD(struct pamhil_status, pamhil_ServerStatus, f)
#define EVENT_SAME(f) SAME_FIELD(struct pamhil_safety_event, pamhil_SafetyEvent, f)
#define REFERENCE_SAME(f) SAME_FIELD(struct pamhil_reference, pamhil_Reference, f)
#define REPLY_SAME(f) SAME_FIELD(struct pamhil_step_reply, pamhil_StepReply, f)
#define VALVE_SAME(f) SAME_FIELD(struct pamhil_valve_command, pamhil_ValveCommand, f)
#define OPERATOR_SAME(f) SAME_FIELD(struct pamhil_operator_input, pamhil_OperatorInput, f)
#define DISTURBANCE_SAME(f) SAME_FIELD(struct pamhil_disturbance, pamhil_Disturbance, f)
#define REQUEST_SAME(f) SAME_FIELD(struct pamhil_step_request, pamhil_StepRequest, f)
#define COMMAND_SAME(f) SAME_FIELD(struct pamhil_server_command, pamhil_ServerCommand, f)
VALVE_FIELDS(VALVE_SAME)
OPERATOR_FIELDS(OPERATOR_SAME)
DISTURBANCE_FIELDS(DISTURBANCE_SAME)
REQUEST_FIELDS(REQUEST_SAME)
COMMAND_SCALARS(COMMAND_SAME)
COMMAND_SAME(arg)
_Static_assert(sizeof(struct pamhil_valve_command) == sizeof(pamhil_ValveCommand), "pamhil_valve_command");
_Static_assert(sizeof(struct pamhil_operator_input) == sizeof(pamhil_OperatorInput), "pamhil_operator_input");
_Static_assert(sizeof(struct pamhil_disturbance) == sizeof(pamhil_Disturbance), "pamhil_disturbance");
_Static_assert(sizeof(struct pamhil_step_request) == sizeof(pamhil_StepRequest), "pamhil_step_request");
_Static_assert(sizeof(struct pamhil_server_command) == sizeof(pamhil_ServerCommand), "pamhil_server_command");
STATE_FIELDS(STATE_SAME)
TIMING_FIELDS(TIMING_SAME)
STATUS_SCALARS(STATUS_SAME)
STATUS_ARRAYS(STATUS_SAME)
EVENT_FIELDS(EVENT_SAME)
REFERENCE_FIELDS(REFERENCE_SAME)
REPLY_FIELDS(REPLY_SAME)
_Static_assert(sizeof(struct pamhil_state) == sizeof(pamhil_PlantState), "pamhil_state: PlantState's fields");
_Static_assert(sizeof(struct pamhil_timing) == sizeof(pamhil_TimingStats), "pamhil_timing: TimingStats'");
_Static_assert(sizeof(struct pamhil_status) == sizeof(pamhil_ServerStatus), "pamhil_status: ServerStatus's");
_Static_assert(sizeof(struct pamhil_safety_event) == sizeof(pamhil_SafetyEvent), "pamhil_safety_event");
_Static_assert(sizeof(struct pamhil_reference) == sizeof(pamhil_Reference), "pamhil_reference");
_Static_assert(sizeof(struct pamhil_step_reply) == sizeof(pamhil_StepReply), "pamhil_step_reply");

#define COPY(f) out->f = in->f;

void client_state_of(struct pamhil_state *out, const pamhil_PlantState *in)
{
	STATE_FIELDS(COPY)
}

static void timing_of(struct pamhil_timing *out, const pamhil_TimingStats *in)
{
	TIMING_FIELDS(COPY)
}

void client_status_of(struct pamhil_status *out, const pamhil_ServerStatus *in)
{
	STATUS_SCALARS(COPY)
	timing_of(&out->wake_latency, &in->wake_latency);
	timing_of(&out->compute, &in->compute);
	memcpy(out->rejected, in->rejected, sizeof out->rejected);
	memcpy(out->command_reason, in->command_reason, sizeof out->command_reason);
	out->command_reason[sizeof out->command_reason - 1] = '\0';
}

void client_event_of(struct pamhil_safety_event *out, const pamhil_SafetyEvent *in)
{
	EVENT_FIELDS(COPY)
}

void client_reference_of(struct pamhil_reference *out, const pamhil_Reference *in)
{
	REFERENCE_FIELDS(COPY)
}

void client_reply_of(struct pamhil_step_reply *out, const pamhil_StepReply *in)
{
	REPLY_FIELDS(COPY)
}

void client_valve_of(struct pamhil_valve_command *out, const pamhil_ValveCommand *in)
{
	VALVE_FIELDS(COPY)
}

void client_operator_of(struct pamhil_operator_input *out, const pamhil_OperatorInput *in)
{
	OPERATOR_FIELDS(COPY)
}

void client_disturbance_of(struct pamhil_disturbance *out, const pamhil_Disturbance *in)
{
	DISTURBANCE_FIELDS(COPY)
}

void client_request_of(struct pamhil_step_request *out, const pamhil_StepRequest *in)
{
	REQUEST_FIELDS(COPY)
}

void client_command_of(struct pamhil_server_command *out, const pamhil_ServerCommand *in)
{
	COMMAND_SCALARS(COPY)
	memcpy(out->arg, in->arg, sizeof out->arg);
	out->arg[sizeof out->arg - 1] = '\0';
}
