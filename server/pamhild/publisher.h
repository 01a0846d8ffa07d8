/* publisher.h - what pamhild's publisher thread makes of the RT thread's
 * messages and statistics, as functions of plain structs: the samples it
 * writes, the log line of a safety transition, and what a recording request
 * does. The thread itself (publisher.c, started through server.h) only pops
 * the rings, calls these and writes; the unit tests call them without DDS.
 */
#ifndef PUBLISHER_H
#define PUBLISHER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil.h"
#include "recorder.h"
#include "server.h"

/* p_atm_Pa: the plant's atmosphere, the zero of every gauge pressure */
void publisher_fill_state(pamhil_PlantState *m, const struct hil_sample *x, uint32_t rig_id,
			  double p_atm_Pa);
/* msg->kind == RT_MSG_EVENT; seq: this event's number (1, 2, ...) */
void publisher_fill_event(pamhil_SafetyEvent *m, const struct rt_msg *msg, uint32_t rig_id,
			  uint64_t seq, double p_atm_Pa);
/* The log line of a transition (what follows "pamhild: "); cut to len. */
void publisher_format_event(char *buf, size_t len, const struct pam_safety_event *e);
/* The sample's stimulus reference (x->has_reference) as a Reference: seq
 * and t_from_s are the sample's period and plant time, so that it goes out
 * with the PlantState it holds for. */
void publisher_fill_reference(pamhil_Reference *m, const struct hil_sample *x, uint32_t rig_id);
/* msg->kind == RT_MSG_STEP_REPLY */
void publisher_fill_step_reply(pamhil_StepReply *m, const struct rt_msg *msg, uint32_t rig_id);
/* the answer to the newest ServerCommand handled (ServerStatus.command_*) */
struct command_answer {
	uint64_t seq;
	int32_t status;   /* 0 done, < 0 refused: -cause - 1 */
	char reason[129]; /* ServerStatus.command_reason: string<128> */
};

/* The answers of the last PUBLISHER_ANSWERS_KEPT ServerCommands: a resend
 * (REC_REQ_REPEAT) is answered again with its command's answer. */
#define PUBLISHER_ANSWERS_KEPT 16
struct command_answers {
	struct command_answer item[PUBLISHER_ANSWERS_KEPT];
	unsigned next, count;
};
void command_answers_add(struct command_answers *a, const struct command_answer *x);
/* the newest answer of command seq, NULL if it is not kept */
const struct command_answer *command_answers_find(const struct command_answers *a, uint64_t seq);

/* ServerStatus from s's configuration and counters (relaxed reads: they
 * are statistics); seq: this status's number; recording: a recording is
 * open; answer: the newest ServerCommand's (NULL: none yet). */
void publisher_fill_status(pamhil_ServerStatus *m, const struct server *s, uint64_t seq,
			   int64_t now_ns, bool recording, const struct command_answer *answer);
/* One ServerCommand in the order received (server.h's rec_request), its
 * answer into *answer. RECORD_START creates rq->name in [log] record_dir
 * (s->record_dirfd, opened at start-up), refused while a recording runs
 * (--record's or an earlier RECORD_START's) and for a file that exists;
 * RECORD_STOP closes the open recording, --record's too. A refusal is
 * counted (REJECT_SERVER_COMMAND) and logged; one log line for each start
 * and stop. */
void publisher_recording_request(struct server *s, struct recorder *rec, const struct rec_request *rq,
				 struct command_answer *answer);

#endif /* PUBLISHER_H */
