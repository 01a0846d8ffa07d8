/* client_session.h - the inside of a libpamhil-client session (not
 * installed): the DDS entities, the inbox the listener fills, and the
 * hand-off that wakes the caller.
 *
 * Threads: the caller's (one at a time, pamhil/client.h) and Cyclone's
 * receive thread, which runs on_data (client_session.c) for every reader.
 * on_data takes the samples into the inbox under `lock`, judges a pending
 * lockstep step there (and in pamhil_client_run_lockstep runs the loop
 * there), then bumps `gen` and wakes a waiting caller (client_wait).
 */
#ifndef CLIENT_SESSION_H
#define CLIENT_SESSION_H

#include <dds/dds.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "pamhil/client.h"
#include "pamhil_topics.h"

#define CLIENT_ERR_MAX 256
#define CLIENT_REFERENCES 8
/* how long a one-shot sample waits for its echo before it is sent again */
#define CLIENT_RESEND_NS (20 * 1000000LL)
/* sim / rig: a ValveCommand or OperatorInput resend comes within the 10 ms
 * deadline the ValveCommand writer offers (the server's watchdog) */
#define CLIENT_COMMAND_RESEND_NS (5 * 1000000LL)
/* ServerStatus comes about 10 Hz: a status-confirmed sample is resent slower */
#define CLIENT_STATUS_RESEND_NS (150 * 1000000LL)
/* a subscribed reader's history: 1 s at 10 kHz not yet taken */
#define CLIENT_SUBSCRIPTION_DEPTH 10000
/* a replied step's PlantState travels best effort beside its reply */
#define CLIENT_STATE_AFTER_REPLY_NS (1000 * 1000000LL)

/* a lockstep step in flight, judged by on_data or the caller */
struct client_step {
	bool active;
	bool probe;           /* periods 0: first contact */
	uint64_t seq;         /* StepRequest.seq (a probe: the newest probe's) */
	uint64_t probe_first; /* a probe: the first probe's seq */
	uint64_t expect;      /* the server's period once it is done */
	bool replied;
	pamhil_StepReply reply;
	int64_t sent_ns, reply_ns;
	enum { STEP_PENDING, STEP_DONE, STEP_REFUSED, STEP_LOST } outcome;
};

/* pamhil_client_run_lockstep's loop on the receive thread */
struct client_run {
	bool on;
	bool finished;
	int rc;
	pamhil_lockstep_fn fn;
	void *ctx;
	int64_t progress_ns; /* the last step done */
	uint32_t periods;    /* the control law's last choice, its default for the next */
};

struct pamhil_client {
	struct pamhil_client_options opt;
	char security[4096];
	char err[CLIENT_ERR_MAX];
	dds_entity_t participant;
	struct pamhil_topics topics;
	dds_entity_t rd[PAMHIL_TOPIC_COUNT]; /* 0: none (a DDS Security refusal: < 0) */
	dds_entity_t wr[PAMHIL_TOPIC_COUNT]; /* created on first use */
	int64_t spin_ns;                     /* the caller spins this long before it sleeps */

	/* the inbox: on_data's and, under lock, the caller's */
	pthread_mutex_t lock;
	_Atomic uint32_t gen;     /* futex word: bumped after every batch taken */
	_Atomic uint32_t waiters; /* callers asleep on gen */
	bool have_status;
	pamhil_ServerStatus status;
	uint64_t statuses;
	bool have_state;
	pamhil_PlantState state; /* the newest */
	pamhil_Reference refs[CLIENT_REFERENCES];
	unsigned ref_next, ref_count;
	bool have_event;
	pamhil_SafetyEvent event;
	pamhil_safety_event_fn event_fn;
	void *event_ctx;
	struct {
		pamhil_sample_fn fn;
		void *ctx;
	} sub[PAMHIL_TOPIC_COUNT];     /* pamhil_client_subscribe */
	struct client_step step;
	struct client_run run;
	/* set by client_lockstep.c before its first step (the session does
	 * not link it): the judgement and the run's turn after every batch */
	struct {
		void (*judge)(struct pamhil_client *c);
		void (*turn)(struct pamhil_client *c);
	} step_hooks;

	/* the caller's */
	uint64_t next_seq, next_valve_seq;
	uint64_t valve_seq, op_seq;   /* the newest sent, 0: none */
	int32_t valve_mode;
	double valve_u, op_force_N;
	bool valve_known, op_known;   /* the server has taken one of this writer's samples */
	uint64_t blocked_before;      /* ServerStatus.rejected[BLOCKED] before the first command */
	bool step_known;              /* a probe was answered */
	uint64_t resends;             /* pamhil_client_resends */
	uint64_t period;              /* lockstep: the server's period after the last step */
	uint64_t returned_seq;        /* the state last handed out */
	bool returned_any;
	pamhil_PlantState returned;   /* that state */
};

/* the error line (printf-like); -1 */
int client_fail(struct pamhil_client *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
int64_t client_now_ns(void);
/* the writer of a topic, created on first use (waits for its first match
 * up to the timeout); < 0 with the error set */
dds_entity_t client_writer(struct pamhil_client *c, enum pamhil_topic_id id);
/* write under the session's rules; -1 with the error set */
int client_write(struct pamhil_client *c, enum pamhil_topic_id id, const void *sample);

/* A condition on the inbox, evaluated under lock. */
typedef bool (*client_pred)(struct pamhil_client *c, void *arg);
/* Called by client_wait every resend_ns while pred is false (not under lock); -1 stops the wait. */
typedef int (*client_resend)(struct pamhil_client *c, void *arg);
/* Wait until pred holds (0) or deadline_ns passes (1), resending every
 * resend_ns (0: never); -1 if resend failed. */
int client_wait(struct pamhil_client *c, client_pred pred, client_resend resend, void *arg,
		int64_t deadline_ns, int64_t resend_ns);
/* wake a caller waiting in client_wait: after the inbox changed */
void client_wake(struct pamhil_client *c);

/* lockstep: a resend of the commands whose writer the server has not
 * confirmed yet (client_send.c) */
int client_resend_commands(struct pamhil_client *c);
/* a new ValveCommand (the next seq), written; no confirmation */
int client_send_valve(struct pamhil_client *c, int32_t mode, double u);

/* the server's mode from the newest status, -1 none (under lock) */
int client_mode_locked(const struct pamhil_client *c);

#endif /* CLIENT_SESSION_H */
