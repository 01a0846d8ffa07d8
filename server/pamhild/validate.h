/* validate.h - validation of every sample that reaches pamhild over DDS.
 * Pure functions of (sample, limits): the comms thread calls them before a
 * sample may go near the plant, and the fuzz target calls them with random
 * bytes. A rejection names the field and its bound and maps to a REJECT_*
 * cause of idl/pamhil.idl (counted in ServerStatus.rejected[]).
 */
#ifndef VALIDATE_H
#define VALIDATE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil.h"

struct validate_limits {
	uint32_t rig_id;
	double operator_force_max_N;   /* |Q| bound */
	double load_max_kg;            /* FAULT_LOAD_CHANGE bound */
	double sensor_bias_max_m;      /* FAULT_SENSOR_BIAS on position */
	double sensor_bias_max_Pa;     /* ... on pressure */
	double leak_area_max_m2;
	double fault_time_max_s;       /* at_time_s bound */
	uint32_t step_periods_max;
	bool lockstep;                 /* StepRequest accepted only in lockstep */
};

/* Result: 0 accepted, else a REJECT_* cause + 1 ... kept simple: */
struct validate_result {
	int cause;          /* -1 accepted, else pamhil_REJECT_* */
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
 * than the last accepted one of the same writer; a writer seen for the first
 * time (or again after it went away) starts a new baseline. */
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

#endif /* VALIDATE_H */
