/* comms.h - pamhild's DDS side: the participant, its readers and writers,
 * the comms thread that validates incoming samples, and the publisher
 * thread that writes what the RT thread produced. Never on the RT path.
 */
#ifndef COMMS_H
#define COMMS_H

#include <dds/dds.h>
#include <pthread.h>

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

/* Lockstep: the StepRequests that wait for the commands they name, and
 * what has become of those commands. Plain data of the comms thread; the
 * functions below are pure, so that the unit tests drive them with a fake
 * clock. */
struct step_gate {
	struct comms_seqs valve, op;
	struct comms_pending_step pending[COMMS_PENDING_STEPS];
	unsigned n_pending;
};

/* Holds a validated request from now_ns on; false (r: MAILBOX_FULL) if
 * COMMS_PENDING_STEPS already wait. */
bool step_gate_hold(struct step_gate *g, const pamhil_StepRequest *q, int64_t now_ns,
		    struct validate_result *r);

enum step_verdict {
	STEP_WAIT,    /* a command it names may still come */
	STEP_GO,      /* every command it names is in its ring: release it */
	STEP_REFUSED, /* answer it, do not step: a command it names was refused, or not
		       * here within COMMS_STEP_WAIT_NS */
};
/* STEP_REFUSED: *reply_cause is the cause its StepReply carries (the
 * refused command's, or REJECT_LOCKSTEP), r the REJECT_LOCKSTEP line. */
enum step_verdict step_gate_verdict(const struct step_gate *g, const struct comms_pending_step *p,
				    int64_t now_ns, int *reply_cause, struct validate_result *r);

struct comms {
	/* the input side (gate, seq trackers, the rings' producer end): the
	 * comms thread's and, in lockstep on the DDS thread, its listeners' */
	pthread_mutex_t lock;
	dds_entity_t participant;
	struct pamhil_topics topics;
	dds_entity_t rd_valve, rd_operator, rd_disturbance, rd_step, rd_server_cmd;
	dds_entity_t wr_state, wr_event, wr_status, wr_step_reply;
	dds_entity_t wr_reference;
	dds_entity_t waitset, guard;
	struct comms_rig_filter filters[COMMS_INPUT_TOPICS]; /* topic filters' args */
	struct validate_limits limits;
	struct seq_tracker valve_seqs, operator_seqs;
	struct seq_tracker disturbance_seqs; /* resends are echoed, older seqs refused */
	struct seq_tracker command_seqs;     /* ServerCommand: a resend is answered again */
	struct step_gate gate;
};

#endif /* COMMS_H */
