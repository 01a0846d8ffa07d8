/* comms.h - pamhild's DDS side: the participant, its readers and writers,
 * the comms thread that validates incoming samples, and the publisher
 * thread that writes what the RT thread produced. Never on the RT path.
 */
#ifndef COMMS_H
#define COMMS_H

#include <dds/dds.h>

#include "pamhil_topics.h"
#include "server.h"
#include "validate.h"

#define COMMS_PENDING_STEPS 64
/* lockstep: how long a StepRequest waits for the commands it names */
#define COMMS_STEP_WAIT_NS (2 * 1000000000LL)
#define COMMS_INPUT_TOPICS 5

struct comms_rig_filter {
	struct server *s;
	const char *topic;
};

/* the commands of one topic as lockstep sees them */
struct comms_seqs {
	uint64_t pushed;       /* newest seq handed to the RT thread */
	uint64_t refused;      /* newest seq refused here (0: none) ... */
	int refused_cause;     /* ... and why (REJECT_*) */
};

struct comms_pending_step {
	pamhil_StepRequest req;
	int64_t since_ns;
};

struct comms {
	dds_entity_t participant;
	struct pamhil_topics topics;
	dds_entity_t rd_valve, rd_operator, rd_disturbance, rd_step, rd_server_cmd;
	dds_entity_t wr_state, wr_event, wr_status, wr_step_reply;
	dds_entity_t waitset, guard;
	struct comms_rig_filter filters[COMMS_INPUT_TOPICS]; /* topic filters' args */
	struct validate_limits limits;
	struct seq_tracker valve_seqs, operator_seqs;
	struct comms_seqs valve, op;
	struct comms_pending_step pending[COMMS_PENDING_STEPS];
	unsigned n_pending;
	uint32_t deadline_missed_total;
	uint64_t reject_logged[16];
	uint64_t status_seq, event_seq;
};

#endif /* COMMS_H */
