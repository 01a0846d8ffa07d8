/* server.h - the parts of a running pamhild and how its threads share them.
 *
 * Threads: the RT thread (SCHED_FIFO, its own core) owns the hil_core and
 * runs the loop; the comms thread (DDS waitset) validates samples and pushes
 * them into the rings to the RT thread; the publisher thread drains the ring
 * from the RT thread into DDS writes, the CSV recording and ServerStatus.
 * Between them only SPSC rings, atomics and semaphores: the RT thread never
 * takes a lock another thread could hold and never calls DDS.
 */
#ifndef SERVER_H
#define SERVER_H

#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "config.h"
#include "hil_core.h"
#include "pamhil.h"
#include "runtime.h"
#include "rig_master.h"
#include "spsc_ring.h"
#include "stimulus_file.h"
#include "timing_hist.h"

/* server-side control requests that travel comms -> RT */
enum rt_ctrl_kind { RT_CTRL_SAFETY_RESET = 0, RT_CTRL_PLANT_RESET = 1 };

struct rt_step_request {
	uint64_t seq;
	uint32_t periods;
	uint64_t valve_seq;    /* apply commands up to this seq, no further */
	uint64_t operator_seq;
};

enum rt_msg_kind { RT_MSG_SAMPLE = 0, RT_MSG_EVENT = 1, RT_MSG_STEP_REPLY = 2, RT_MSG_VALVE = 3 };

struct rt_msg {
	int kind;
	union {
		struct hil_sample sample;
		struct {
			struct pam_safety_event ev;
			uint32_t faults;
			double fault_time_s;
			int64_t t_mono_ns;
		} event;
		struct {
			uint64_t seq;
			uint64_t period;
			double t_s;
			int status;
		} step;
		struct {
			struct hil_valve_cmd cmd; /* as applied */
			int64_t t_mono_ns;        /* the period's start */
		} valve; /* only while log_inputs (an MCAP recording, the black box) */
	} u;
};

/* comms -> publisher: an accepted OperatorInput or Disturbance, for the
 * MCAP recording and the black box (only while log_inputs) */
struct input_log_msg {
	int topic;       /* PAMHIL_TOPIC_OPERATOR_INPUT or PAMHIL_TOPIC_DISTURBANCE */
	int64_t t_ns;    /* CLOCK_MONOTONIC as it was accepted */
	union {
		pamhil_OperatorInput op;
		pamhil_Disturbance dist;
	} u;
};

/* comms -> publisher: every ServerCommand, in the order received, so that
 * the publisher answers each in ServerStatus (command_seq, command_status,
 * command_reason): a recording request it carries out, or a command the
 * comms thread has answered already (refused, or handed to the RT thread) */
struct rec_request {
	uint64_t seq;       /* ServerCommand.seq */
	int kind;           /* REC_REQ_* */
	int status;         /* REC_REQ_ANSWER: 0 done, < 0 refused (-cause - 1) */
	char name[260];     /* REC_REQ_START: ServerCommand.arg (string<256>), checked by record_name.h */
	char reason[160];   /* REC_REQ_ANSWER: why it was refused */
};

enum {
	REC_REQ_ANSWER, /* answered by the comms thread: status and reason */
	REC_REQ_START,  /* RECORD_START name in [log] record_dir */
	REC_REQ_STOP,   /* RECORD_STOP */
	REC_REQ_REPEAT, /* a resend of command seq: its answer again, nothing carried out */
};

/* written by the RT thread, read by the others (relaxed: statistics) */
struct rt_stats {
	struct timing_hist wake;     /* wake latency: actual wake - planned */
	struct timing_hist compute;  /* wake -> period done */
	/* rig: |measured - twin| per measured period, x in nm and p in mPa (the
	 * histogram's ns unit); ServerStatus.residual_*_p99 */
	struct timing_hist residual_x;
	struct timing_hist residual_p;
	_Atomic uint64_t periods;
	_Atomic uint64_t overruns;
	_Atomic uint64_t missed_periods;
	_Atomic uint64_t states_dropped;
	_Atomic uint64_t events_dropped;
	_Atomic uint64_t commands_applied;
	_Atomic uint64_t commands_superseded; /* taken with a newer one in the same period */
	_Atomic uint64_t plant_errors;
	_Atomic uint64_t safety_trips;
	_Atomic uint64_t reset_refused;
	_Atomic int safety_state;
	_Atomic int safety_cause;
	_Atomic int64_t t_sim_ns;
	_Atomic bool rt_granted;
	_Atomic bool steady;
	_Atomic int rt_tid;
};

struct server {
	struct server_config cfg;
	struct hil_core core;        /* RT thread only, after start */
	struct stimulus_file stimulus; /* --stimulus: read before the core, read-only after */
	bool reference_replayed;     /* a Reference with every PlantState (ServerStatus) */
	int64_t period_ns;
	int64_t start_mono_ns;

	/* comms -> RT */
	struct spsc_ring valve_ring;  /* struct hil_valve_cmd */
	struct spsc_ring op_ring;     /* struct hil_operator_cmd */
	struct spsc_ring fault_ring;  /* struct hil_fault */
	struct spsc_ring ctrl_ring;   /* int (rt_ctrl_kind) */
	struct spsc_ring step_ring;   /* struct rt_step_request */
	sem_t step_sem;               /* lockstep: wakes the RT thread */
	atomic_bool deadline_missed;

	/* RT -> publisher */
	struct spsc_ring out_ring;    /* struct rt_msg */
	sem_t out_sem;

	/* comms -> publisher */
	struct spsc_ring rec_ring;    /* struct rec_request */
	/* [log] record_dir opened O_DIRECTORY at start-up: RECORD_START creates
	 * its file there with openat (-1: no record_dir, RECORD_START refused) */
	int record_dirfd;
	struct spsc_ring input_log_ring; /* struct input_log_msg */
	/* an MCAP recording or the black box wants the applied valve commands
	 * (RT thread) and the accepted inputs (comms); set by the publisher */
	atomic_bool log_inputs;
	_Atomic uint64_t inputs_unlogged; /* input_log_ring full */

	struct rt_stats stats;
	/* by REJECT_* cause: the comms thread, Cyclone's receive thread (unknown
	 * rig), the RT thread (blocked, CAN frames) */
	_Atomic uint64_t rejected[pamhil_REJECT_COUNT];
	/* ValveCommands superseded before the comms thread saw them: the gaps in
	 * a writer's seqs (a newer one replaced them in a KEEP_LAST history on
	 * the way). Exact for writers that number their commands 1, 2, 3, ...
	 * The RT thread counts the ones superseded after it (rt_stats). */
	_Atomic uint64_t commands_unseen;
	/* the newest Disturbance seq received (accepted or a resend): the echo
	 * of ServerStatus.last_disturbance_seq (comms -> publisher) */
	_Atomic uint64_t last_disturbance_seq;

	atomic_bool stop;             /* main or the signal thread -> all: shut down */
	atomic_bool rt_done;          /* the RT thread has left its loop */
	atomic_bool failed;           /* a thread failed at run time: stop, exit 1 */
	atomic_bool serving;          /* start-up is over */
	_Atomic int stop_signal;      /* the signal that asked for the stop, 0: none */
	const char *_Atomic phase;    /* what main is doing, for the stop guard's line */
	sem_t main_sem;               /* wakes main: a stop signal, the end of the RT thread */
	void (*alloc_probe)(void);    /* tests: marks the RT thread steady, see rt_probe */
	/* tests: counts the calling thread's allocations while on (a lockstep
	 * step's periods on the DDS thread) */
	void (*alloc_probe_section)(int on);
	/* lockstep: a step runs on a DDS thread (rt_lockstep_on_caller) */
	atomic_bool stepping;
	uint64_t lockstep_periods;    /* the stepping thread's: periods stepped, for the warm-up */

	pthread_t rt_thread, comms_thread, pub_thread;
	struct comms *comms;
};

/* server.c: the rings and semaphores between the threads; 0 or -1 (out of
 * memory). */
int server_rings_init(struct server *s);
void server_rings_fini(struct server *s);
/* An input refused: counted under its REJECT_* cause and logged (the first
 * few of each cause, then every 1000th: a flood must not drown the log).
 * Any thread but the RT thread. */
void server_count_reject(struct server *s, int cause, const char *msg);
/* the n-th refusal of a cause is logged */
bool server_log_reject(uint64_t n);
/* rt_loop.c */
/* --require-rt: 0 if a thread of the RT thread's scheduling can be
 * created, else one line naming the refusal and -1 */
int rt_check(struct server *s);
int rt_thread_start(struct server *s);
/* Lockstep, [rt] lockstep_thread = dds: one released StepRequest's periods
 * and its reply, on the calling thread (the one DDS thread that steps; the
 * RT thread then only waits for the stop), without a hand-off. drain empties
 * the ring to the publisher (publisher_drain) after every period. false if
 * the server is stopping: nothing stepped, no reply. */
bool rt_lockstep_on_caller(struct server *s, const struct rt_step_request *req,
			   void (*drain)(struct server *s));
/* comms.c / publisher.c */
int comms_start(struct server *s);
void comms_stop(struct server *s);
/* --record: opened before the threads start, so that a path that cannot
 * be written ends the start-up (one line, -1); closed by the publisher */
int publisher_open_recording(struct server *s);
void publisher_close_recording(struct server *s);
int publisher_start(struct server *s);
void publisher_join(struct server *s);
/* The ring from the stepping thread into PlantState / SafetyEvent / StepReply
 * writes and the recording, now, on the calling thread (lockstep on the DDS
 * thread); the publisher thread does the same under the same lock. */
void publisher_drain(struct server *s);

#endif /* SERVER_H */
