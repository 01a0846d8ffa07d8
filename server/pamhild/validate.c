/* validate.c - bounds of every DDS input of pamhild (see validate.h).
 * The message says which field is wrong and what its bound is, so that the
 * log line is enough to fix the controller that sent it.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "pamhil_limits.h"
#include "record_name.h"
#include "validate.h"

void validate_limits_default(struct validate_limits *l)
{
	l->rig_id = PAMHIL_RIG_ID_DEFAULT;
	l->operator_force_max_N = PAMHIL_OPERATOR_FORCE_MAX_N;
	l->load_max_kg = PAMHIL_LOAD_MAX_KG;
	l->sensor_bias_max_m = PAMHIL_SENSOR_BIAS_MAX_M;
	l->sensor_bias_max_Pa = PAMHIL_SENSOR_BIAS_MAX_PA;
	l->sensor_noise_max_m = PAMHIL_SENSOR_NOISE_MAX_M;
	l->sensor_noise_max_Pa = PAMHIL_SENSOR_NOISE_MAX_PA;
	l->leak_area_max_m2 = PAMHIL_LEAK_AREA_MAX_M2;
	l->fault_time_max_s = PAMHIL_FAULT_TIME_MAX_S;
	l->step_periods_max = PAMHIL_STEP_PERIODS_MAX;
	l->command_max_age_s = 0.0;
	l->lockstep = false;
	l->faults_possible = (1u << pamhil_FAULT_KIND_COUNT) - 1u;
	l->plant_resettable = true;
	l->record_dir_set = false;
}

static bool reject(struct validate_result *r, int cause, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

static bool reject(struct validate_result *r, int cause, const char *fmt, ...)
{
	va_list ap;
	r->cause = cause;
	va_start(ap, fmt);
	vsnprintf(r->msg, sizeof r->msg, fmt, ap);
	va_end(ap);
	return false;
}

static bool accept(struct validate_result *r)
{
	r->cause = -1;
	r->gap = 0;
	r->resend = false;
	r->msg[0] = '\0';
	return true;
}

static bool check_rig(uint32_t rig, const char *topic, const struct validate_limits *l,
		      struct validate_result *r)
{
	if (rig != l->rig_id)
		return reject(r, pamhil_REJECT_UNKNOWN_RIG, "%s.rig_id = %u: this server is rig %u",
			      topic, rig, l->rig_id);
	return true;
}

bool validate_valve_command(const pamhil_ValveCommand *s, const struct validate_limits *l,
			    struct validate_result *r)
{
	if (!check_rig(s->rig_id, "ValveCommand", l, r))
		return false;
	if (s->mode < pamhil_VALVE_EXHAUST || s->mode > pamhil_VALVE_PROPORTIONAL)
		return reject(r, pamhil_REJECT_MODE_RANGE,
			      "ValveCommand.mode = %d: must be 0..3 (EXHAUST, HOLD, FILL, PROPORTIONAL)",
			      (int)s->mode);
	if (!isfinite(s->u))
		return reject(r, pamhil_REJECT_NOT_FINITE, "ValveCommand.u is not finite");
	if (s->u < -1.0 || s->u > 1.0)
		return reject(r, pamhil_REJECT_U_RANGE, "ValveCommand.u = %g: must be in [-1, 1]", s->u);
	return accept(r);
}

bool validate_operator_input(const pamhil_OperatorInput *s, const struct validate_limits *l,
			     struct validate_result *r)
{
	if (!check_rig(s->rig_id, "OperatorInput", l, r))
		return false;
	if (!isfinite(s->force_N))
		return reject(r, pamhil_REJECT_NOT_FINITE, "OperatorInput.force_N is not finite");
	if (fabs(s->force_N) > l->operator_force_max_N)
		return reject(r, pamhil_REJECT_FORCE_RANGE,
			      "OperatorInput.force_N = %g: |Q| must be <= %g N", s->force_N,
			      l->operator_force_max_N);
	return accept(r);
}

/* a sensor fault's channel, and its value: a bias's magnitude, a noise's sigma */
static bool check_sensor_fault(const pamhil_Disturbance *s, const struct validate_limits *l,
			       struct validate_result *r)
{
	if (s->channel != pamhil_SENSOR_PRESSURE && s->channel != pamhil_SENSOR_POSITION)
		return reject(r, pamhil_REJECT_FAULT_RANGE,
			      "Disturbance.channel = %d: must be 0 (pressure) or 1 (position)",
			      (int)s->channel);
	bool pressure = s->channel == pamhil_SENSOR_PRESSURE;
	const char *unit = pressure ? "Pa" : "m";
	if (s->kind == pamhil_FAULT_SENSOR_BIAS) {
		double max = pressure ? l->sensor_bias_max_Pa : l->sensor_bias_max_m;
		if (fabs(s->value) > max)
			return reject(r, pamhil_REJECT_FAULT_RANGE,
				      "Disturbance.value = %g (sensor bias): |bias| must be <= %g %s",
				      s->value, max, unit);
	} else if (s->kind == pamhil_FAULT_SENSOR_NOISE) {
		double max = pressure ? l->sensor_noise_max_Pa : l->sensor_noise_max_m;
		if (s->value < 0.0 || s->value > max)
			return reject(r, pamhil_REJECT_FAULT_RANGE,
				      "Disturbance.value = %g (sensor noise sigma): must be in [0, %g] %s",
				      s->value, max, unit);
	}
	return true;
}

bool validate_disturbance(const pamhil_Disturbance *s, const struct validate_limits *l,
			  struct validate_result *r)
{
	if (!check_rig(s->rig_id, "Disturbance", l, r))
		return false;
	if (!isfinite(s->at_time_s) || !isfinite(s->value))
		return reject(r, pamhil_REJECT_NOT_FINITE, "Disturbance.at_time_s or .value is not finite");
	if (s->at_time_s > l->fault_time_max_s)
		return reject(r, pamhil_REJECT_FAULT_RANGE, "Disturbance.at_time_s = %g: must be <= %g s",
			      s->at_time_s, l->fault_time_max_s);
	switch (s->kind) {
	case pamhil_FAULT_LOAD_SEPARATION:
	case pamhil_FAULT_VALVE_STUCK:
	case pamhil_FAULT_CLEAR:
		break;
	case pamhil_FAULT_LOAD_CHANGE:
		if (s->value < 0.0 || s->value > l->load_max_kg)
			return reject(r, pamhil_REJECT_FAULT_RANGE,
				      "Disturbance.value = %g kg (load change): must be in [0, %g]",
				      s->value, l->load_max_kg);
		break;
	case pamhil_FAULT_SENSOR_BIAS:
	case pamhil_FAULT_SENSOR_STUCK:
	case pamhil_FAULT_SENSOR_NOISE:
		if (!check_sensor_fault(s, l, r))
			return false;
		break;
	case pamhil_FAULT_LEAK:
		if (s->value < 0.0 || s->value > l->leak_area_max_m2)
			return reject(r, pamhil_REJECT_FAULT_RANGE,
				      "Disturbance.value = %g m^2 (leak area): must be in [0, %g]",
				      s->value, l->leak_area_max_m2);
		break;
	default:
		return reject(r, pamhil_REJECT_FAULT_RANGE, "Disturbance.kind = %d: must be 0..%d",
			      (int)s->kind, pamhil_FAULT_KIND_COUNT - 1);
	}
	/* a real rig's load cannot be changed by a sample; the twin's could (only
	 * the rig's backend restricts the kinds) */
	if (!(l->faults_possible & (1u << s->kind)))
		return reject(r, pamhil_REJECT_FAULT_RANGE,
			      "Disturbance.kind = %d: not possible in rig mode (only sensor bias, sensor stuck and clear)",
			      (int)s->kind);
	return accept(r);
}

bool validate_step_request(const pamhil_StepRequest *s, const struct validate_limits *l,
			   struct validate_result *r)
{
	if (!check_rig(s->rig_id, "StepRequest", l, r))
		return false;
	if (!l->lockstep)
		return reject(r, pamhil_REJECT_LOCKSTEP, "StepRequest: the server is not in lockstep mode");
	if (s->periods > l->step_periods_max)
		return reject(r, pamhil_REJECT_LOCKSTEP,
			      "StepRequest.periods = %u: must be in [0, %u] (0: a probe, answered at once)",
			      s->periods, l->step_periods_max);
	return accept(r);
}

bool validate_server_command(const pamhil_ServerCommand *s, const struct validate_limits *l,
			     struct validate_result *r)
{
	if (!check_rig(s->rig_id, "ServerCommand", l, r))
		return false;
	switch (s->kind) {
	case pamhil_SERVER_SAFETY_RESET:
	case pamhil_SERVER_RECORD_STOP:
		break;
	case pamhil_SERVER_PLANT_RESET:
		if (!l->plant_resettable)
			return reject(r, pamhil_REJECT_MODE_RANGE,
				      "ServerCommand PLANT_RESET: a real rig cannot be reset");
		break;
	case pamhil_SERVER_RECORD_START:
		if (!record_name_check(s->arg, r->msg, sizeof r->msg)) {
			r->cause = pamhil_REJECT_SERVER_COMMAND;
			return false;
		}
		if (!l->record_dir_set)
			return reject(r, pamhil_REJECT_SERVER_COMMAND,
				      "ServerCommand.kind = 1 (RECORD_START): no record directory: set [log] record_dir");
		break;
	default:
		return reject(r, pamhil_REJECT_MODE_RANGE, "ServerCommand.kind = %d: must be 0..3", (int)s->kind);
	}
	return accept(r);
}

/* now - source_time_ns with the wrap of two's complement: a source time
 * from the far past or future gives a wrong age, never undefined behaviour */
static bool check_age(int64_t source_time_ns, int64_t now_ns, const char *topic,
		      const struct validate_limits *l, struct validate_result *r)
{
	if (l->command_max_age_s <= 0.0)
		return true;
	double age = (double)(int64_t)((uint64_t)now_ns - (uint64_t)source_time_ns) * 1e-9;
	if (age <= l->command_max_age_s)
		return true;
	return reject(r, pamhil_REJECT_STALE, "%s.source_time_ns is %.3f s old: must be <= %.3f s", topic,
		      age, l->command_max_age_s);
}

/* the last check of a command: it changes the tracker, so nothing may
 * refuse the command after it. The writer's last seq again is a resend of
 * a sample the client could not see confirmed yet. */
static bool check_seq(uint64_t seq, uint64_t writer, const char *topic, struct seq_tracker *t,
		      struct validate_result *r)
{
	uint64_t last;
	bool known = seq_tracker_last(t, writer, &last);
	if (known && seq == last) {
		accept(r);
		r->resend = true;
		return true;
	}
	if (!seq_tracker_accept(t, writer, seq))
		return reject(r, pamhil_REJECT_OUT_OF_ORDER,
			      "%s.seq = %llu: not newer than this writer's last (%llu)", topic,
			      (unsigned long long)seq, (unsigned long long)last);
	accept(r);
	r->gap = known && seq > last + 1 ? seq - last - 1 : 0;
	return true;
}

bool validate_valve_sample(const pamhil_ValveCommand *s, uint64_t writer, int64_t now_ns,
			   const struct validate_limits *l, struct seq_tracker *seqs,
			   struct validate_result *r)
{
	return validate_valve_command(s, l, r) &&
	       check_age(s->source_time_ns, now_ns, "ValveCommand", l, r) &&
	       check_seq(s->seq, writer, "ValveCommand", seqs, r);
}

bool validate_operator_sample(const pamhil_OperatorInput *s, uint64_t writer, int64_t now_ns,
			      const struct validate_limits *l, struct seq_tracker *seqs,
			      struct validate_result *r)
{
	return validate_operator_input(s, l, r) &&
	       check_age(s->source_time_ns, now_ns, "OperatorInput", l, r) &&
	       check_seq(s->seq, writer, "OperatorInput", seqs, r);
}

bool validate_disturbance_sample(const pamhil_Disturbance *s, uint64_t writer,
				 const struct validate_limits *l, struct seq_tracker *seqs,
				 struct validate_result *r)
{
	return validate_disturbance(s, l, r) && check_seq(s->seq, writer, "Disturbance", seqs, r);
}

void seq_tracker_init(struct seq_tracker *t)
{
	memset(t, 0, sizeof *t);
}

bool seq_tracker_accept(struct seq_tracker *t, uint64_t writer, uint64_t seq)
{
	for (unsigned i = 0; i < SEQ_TRACK_WRITERS; i++) {
		if (t->writer[i] == writer) {
			if (seq <= t->last_seq[i])
				return false;
			t->last_seq[i] = seq;
			return true;
		}
	}
	/* a new writer: take a free slot, else the oldest-assigned one */
	unsigned slot = SEQ_TRACK_WRITERS;
	for (unsigned i = 0; i < SEQ_TRACK_WRITERS; i++)
		if (t->writer[i] == 0) {
			slot = i;
			break;
		}
	if (slot == SEQ_TRACK_WRITERS) {
		slot = t->next_victim;
		t->next_victim = (t->next_victim + 1) % SEQ_TRACK_WRITERS;
	}
	t->writer[slot] = writer;
	t->last_seq[slot] = seq;
	return true;
}

void seq_tracker_forget(struct seq_tracker *t, uint64_t writer)
{
	for (unsigned i = 0; i < SEQ_TRACK_WRITERS; i++)
		if (t->writer[i] == writer)
			t->writer[i] = 0;
}

bool seq_tracker_last(const struct seq_tracker *t, uint64_t writer, uint64_t *last)
{
	for (unsigned i = 0; i < SEQ_TRACK_WRITERS; i++)
		if (t->writer[i] == writer) {
			*last = t->last_seq[i];
			return true;
		}
	*last = 0;
	return false;
}
