/* validate.h - validation of every sample that reaches pamhild over DDS.
 * Pure functions of (sample, writer, now, limits, per-writer seqs): the comms
 * thread calls one per topic before a sample may go near the plant, the
 * unit tests call them without DDS, and the fuzz target with random bytes.
 * A rejection names the field and its bound and maps to a REJECT_* cause of
 * idl/pamhil.idl (counted in ServerStatus.rejected[]).
 *
 * The step of each topic, in the order its checks run:
 *   ValveCommand   validate_valve_sample: fields, age, the writer's seq
 *   OperatorInput  validate_operator_sample: fields, age, the writer's seq
 *   Disturbance    validate_disturbance_sample: fields, what a real rig allows, the writer's seq
 *   StepRequest    validate_step_request: fields, lockstep only (periods 0: a probe)
 *   ServerCommand  validate_server_command: fields, what a real rig allows
 * validate_valve_command and validate_operator_input are the fields alone.
 */
#ifndef VALIDATE_H
#define VALIDATE_H

#include <stdbool.h>
#include <stdint.h>

#include "pamhil.h"

struct validate_limits {
	uint32_t rig_id;
	double operator_force_max_N;   /* |Q| bound */
	double load_max_kg;            /* FAULT_LOAD_CHANGE bound */
	double sensor_bias_max_m;      /* FAULT_SENSOR_BIAS on position */
	double sensor_bias_max_Pa;     /* ... on pressure */
	double sensor_noise_max_m;     /* FAULT_SENSOR_NOISE sigma on position */
	double sensor_noise_max_Pa;    /* ... on pressure */
	double leak_area_max_m2;
	double fault_time_max_s;       /* at_time_s bound */
	uint32_t step_periods_max;
	double command_max_age_s;      /* now - source_time_ns bound of commands, <= 0: none */
	bool lockstep;                 /* StepRequest accepted only in lockstep */
	/* what the mode's backend allows (hil_backend.h; a real rig: sensor
	 * faults only, no plant reset) */
	uint32_t faults_possible;      /* bit (1 << pamhil_FAULT_*) */
	bool plant_resettable;
	/* [log] record_dir is set: RECORD_START may create a file there */
	bool record_dir_set;
};

struct validate_result {
	int cause;          /* -1 accepted, else pamhil_REJECT_* */
	/* accepted command: seqs of its writer skipped since the last accepted
	 * one (superseded on the way); 0 for a writer's first */
	uint64_t gap;
	/* accepted command: a resend of its writer's last accepted seq (the
	 * same sample again, docs/topics.md "Confirmed delivery"): not applied
	 * again, not counted, not logged */
	bool resend;
	char msg[160];      /* "ValveCommand.u = 1.5: must be in [-1, 1]" */
};

void validate_limits_default(struct validate_limits *l);

bool validate_valve_command(const pamhil_ValveCommand *s, const struct validate_limits *l,
			    struct validate_result *r);
bool validate_operator_input(const pamhil_OperatorInput *s, const struct validate_limits *l,
			     struct validate_result *r);
bool validate_disturbance(const pamhil_Disturbance *s, const struct validate_limits *l,
			  struct validate_result *r);
bool validate_step_request(const pamhil_StepRequest *s, const struct validate_limits *l,
			   struct validate_result *r);
bool validate_server_command(const pamhil_ServerCommand *s, const struct validate_limits *l,
			     struct validate_result *r);

/* Per-writer sequence check: a command is applied only if its seq is newer
 * than the last accepted one of the same writer (equal: a resend, see
 * validate_result.resend; older: REJECT_OUT_OF_ORDER); a writer seen for the first
 * time (or again after it went away) starts a new baseline. Tracks up to
 * SEQ_TRACK_WRITERS writers at once; one more takes the slot assigned
 * longest ago. */
#define SEQ_TRACK_WRITERS 16
struct seq_tracker {
	uint64_t writer[SEQ_TRACK_WRITERS]; /* dds_instance_handle_t of the writer, 0 = free */
	uint64_t last_seq[SEQ_TRACK_WRITERS];
	unsigned next_victim;
};
void seq_tracker_init(struct seq_tracker *t);
/* true (and remember seq) if seq is newer for this writer */
bool seq_tracker_accept(struct seq_tracker *t, uint64_t writer, uint64_t seq);
void seq_tracker_forget(struct seq_tracker *t, uint64_t writer);
/* true (and the writer's last accepted seq) if the writer is known */
bool seq_tracker_last(const struct seq_tracker *t, uint64_t writer, uint64_t *last);

/* A command's whole step. writer: the publication handle of its writer
 * (never 0); now_ns: CLOCK_MONOTONIC, the clock of source_time_ns; seqs:
 * the topic's tracker, which takes the seq only if every check passes. */
bool validate_valve_sample(const pamhil_ValveCommand *s, uint64_t writer, int64_t now_ns,
			   const struct validate_limits *l, struct seq_tracker *seqs,
			   struct validate_result *r);
bool validate_operator_sample(const pamhil_OperatorInput *s, uint64_t writer, int64_t now_ns,
			      const struct validate_limits *l, struct seq_tracker *seqs,
			      struct validate_result *r);
bool validate_disturbance_sample(const pamhil_Disturbance *s, uint64_t writer,
				 const struct validate_limits *l, struct seq_tracker *seqs,
				 struct validate_result *r);

#endif /* VALIDATE_H */
