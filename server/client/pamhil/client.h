/* pamhil/client.h - libpamhil-client: one client session of a pamhild
 * server (DDS inside; this header needs only the C library). docs/client.md.
 *
 * Build against the installed library:
 *     cc my.c $(pkg-config --cflags --libs pamhil-client)
 *
 * Every function returning int returns 0, or -1 with pamhil_client_error()
 * naming the reason in one line. Times are seconds of the caller's clock
 * (timeouts) or of the plant (t_sim_s); units are SI and named in the field
 * names (pressures in gauge MPa, as on the wire).
 *
 * Delivery: a one-shot sample (a lockstep command, a Disturbance, a
 * ServerCommand, the first StepRequest) is confirmed from the server's echo
 * and sent again, with the same seq, until the echo comes or the timeout
 * passes; the server ignores such a resend (docs/topics.md, "Confirmed
 * delivery"). A session is used by one thread at a time.
 */
#ifndef PAMHIL_CLIENT_PUBLIC_H
#define PAMHIL_CLIENT_PUBLIC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define PAMHIL_CLIENT_VERSION_MAJOR 0
#define PAMHIL_CLIENT_VERSION_MINOR 1
#define PAMHIL_CLIENT_VERSION_PATCH 0

/* The wire constants (idl/pamhil.idl, same values; the library asserts so). */
/* ValveCommand.mode */
#define PAMHIL_VALVE_EXHAUST 0
#define PAMHIL_VALVE_HOLD 1
#define PAMHIL_VALVE_FILL 2
#define PAMHIL_VALVE_PROPORTIONAL 3 /* u in [-1, 1] */
/* ServerStatus.mode */
#define PAMHIL_MODE_SIM 0
#define PAMHIL_MODE_LOCKSTEP 1
#define PAMHIL_MODE_RIG 2
/* Disturbance.kind */
#define PAMHIL_FAULT_LOAD_SEPARATION 0 /* load mass -> 0 */
#define PAMHIL_FAULT_LOAD_CHANGE 1     /* load mass -> value [kg] */
#define PAMHIL_FAULT_SENSOR_BIAS 2     /* channel += value (m or Pa) */
#define PAMHIL_FAULT_SENSOR_STUCK 3
#define PAMHIL_FAULT_VALVE_STUCK 4
#define PAMHIL_FAULT_LEAK 5            /* leak orifice area value [m^2] */
#define PAMHIL_FAULT_CLEAR 6
#define PAMHIL_FAULT_SENSOR_NOISE 7    /* sigma = value (m or Pa) */
#define PAMHIL_FAULT_KIND_COUNT 8
/* Disturbance.channel */
#define PAMHIL_SENSOR_PRESSURE 0
#define PAMHIL_SENSOR_POSITION 1
/* safety state and causes */
#define PAMHIL_SAFETY_NORMAL 0
#define PAMHIL_SAFETY_TRIPPED 1
#define PAMHIL_CAUSE_NONE 0
#define PAMHIL_CAUSE_OVERSPEED 1
#define PAMHIL_CAUSE_LOAD_SEPARATION 2
#define PAMHIL_CAUSE_WATCHDOG 3
#define PAMHIL_CAUSE_PRESSURE_LIMIT 4
#define PAMHIL_CAUSE_STROKE_LIMIT 5
#define PAMHIL_CAUSE_POSITION_LIMIT 6
#define PAMHIL_CAUSE_CAN_HEARTBEAT 7
#define PAMHIL_CAUSE_CAN_BUS_OFF 8
#define PAMHIL_CAUSE_CAN_ERROR_PASSIVE 9
#define PAMHIL_CAUSE_CAN_STALE_PDO 10
#define PAMHIL_CAUSE_RESIDUAL 11
#define PAMHIL_CAUSE_COUNT 12
/* SafetyEvent.actions bits */
#define PAMHIL_ACTION_DAMPER 1
#define PAMHIL_ACTION_VALVE_HOLD 2
#define PAMHIL_ACTION_VALVE_SAFE 4
#define PAMHIL_ACTION_BLOCK_COMMANDS 8
/* ServerCommand.kind */
#define PAMHIL_SERVER_SAFETY_RESET 0
#define PAMHIL_SERVER_RECORD_START 1 /* arg: a file name in the server's [log] record_dir */
#define PAMHIL_SERVER_RECORD_STOP 2
#define PAMHIL_SERVER_PLANT_RESET 3
/* ServerStatus.rejected[] index */
#define PAMHIL_REJECT_NOT_FINITE 0
#define PAMHIL_REJECT_MODE_RANGE 1
#define PAMHIL_REJECT_U_RANGE 2
#define PAMHIL_REJECT_FORCE_RANGE 3
#define PAMHIL_REJECT_UNKNOWN_RIG 4
#define PAMHIL_REJECT_STALE 5
#define PAMHIL_REJECT_OUT_OF_ORDER 6
#define PAMHIL_REJECT_BLOCKED 7
#define PAMHIL_REJECT_FAULT_RANGE 8
#define PAMHIL_REJECT_MAILBOX_FULL 9
#define PAMHIL_REJECT_LOCKSTEP 10
#define PAMHIL_REJECT_CAN_FRAME 11
#define PAMHIL_REJECT_SERVER_COMMAND 12
#define PAMHIL_REJECT_COUNT 13

/* The topics (idl/pamhil.idl), for pamhil_client_subscribe and the
 * options' readers. Named PAMHIL_CLIENT_TOPIC_*: the library's inside has
 * its own PAMHIL_TOPIC_* (same values; the library asserts so). */
enum pamhil_client_topic {
	PAMHIL_CLIENT_TOPIC_VALVE_COMMAND = 0, /* struct pamhil_valve_command */
	PAMHIL_CLIENT_TOPIC_OPERATOR_INPUT,    /* struct pamhil_operator_input */
	PAMHIL_CLIENT_TOPIC_DISTURBANCE,       /* struct pamhil_disturbance */
	PAMHIL_CLIENT_TOPIC_PLANT_STATE,       /* struct pamhil_state */
	PAMHIL_CLIENT_TOPIC_SAFETY_EVENT,      /* struct pamhil_safety_event */
	PAMHIL_CLIENT_TOPIC_SERVER_STATUS,     /* struct pamhil_status */
	PAMHIL_CLIENT_TOPIC_STEP_REQUEST,      /* struct pamhil_step_request */
	PAMHIL_CLIENT_TOPIC_STEP_REPLY,        /* struct pamhil_step_reply */
	PAMHIL_CLIENT_TOPIC_SERVER_COMMAND,    /* struct pamhil_server_command */
	PAMHIL_CLIENT_TOPIC_REFERENCE,         /* struct pamhil_reference */
	PAMHIL_CLIENT_TOPIC_COUNT
};
/* the bit of a topic in pamhil_client_options.readers */
#define PAMHIL_CLIENT_READ(topic) (1u << (topic))
/* the readers of a session whose options say 0: what every call needs */
#define PAMHIL_CLIENT_READERS_DEFAULT                                                                      \
	(PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_SERVER_STATUS) | PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_PLANT_STATE) | \
	 PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_SAFETY_EVENT) | PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_REFERENCE) |   \
	 PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_STEP_REPLY))

struct pamhil_client_options {
	uint32_t domain;      /* DDS domain id */
	uint32_t rig_id;      /* pamhild's default is 1 */
	const char *security; /* "DIR/NAME" from pamhil-keys, NULL or "": no DDS Security */
	double timeout_s;     /* discovery, and every confirmed send, unless a call takes its own */
	/* the readers the session creates: PAMHIL_CLIENT_READ() bits; 0:
	 * PAMHIL_CLIENT_READERS_DEFAULT. ServerStatus is always read. A session
	 * without PlantState (a reader beside a lockstep controller costs it
	 * time) gets no state (pamhil_client_latest, a step); one without
	 * StepReply cannot step. pamhil_client_subscribe adds a reader. */
	uint32_t readers;
};
#define PAMHIL_CLIENT_OPTIONS_INIT {.domain = 0, .rig_id = 1, .security = NULL, .timeout_s = 5.0, .readers = 0}

/* PlantState, field for field */
struct pamhil_state {
	uint32_t rig_id;
	uint64_t seq;                 /* = period index */
	double t_sim_s;
	int64_t t_mono_ns;            /* server CLOCK_MONOTONIC at the end of the period */
	double x_m;
	double v_m_s;
	double a_m_s2;
	double pressure_MPa_gauge;
	double force_N;
	double arm_position_m;
	double arm_velocity_m_s;
	double arm_accel_m_s2;
	double load_kg;
	double operator_force_N;
	int32_t valve_mode;           /* PAMHIL_VALVE_* applied this period */
	double valve_u;
	bool damper_engaged;
	int32_t safety_state;         /* PAMHIL_SAFETY_* */
	int32_t safety_cause;         /* PAMHIL_CAUSE_* */
	uint64_t last_valve_seq;
	uint64_t last_operator_seq;
	uint32_t faults;              /* bit (1 << PAMHIL_FAULT_*) per active fault */
	bool measured;
	double residual_x_m;
	double residual_pressure_MPa;
};

struct pamhil_timing {
	double min_us;
	double mean_us;
	double p50_us;
	double p99_us;
	double max_us;
};

/* ServerStatus, field for field */
struct pamhil_status {
	uint32_t rig_id;
	uint64_t seq;
	double rate_hz;
	int32_t mode;                 /* PAMHIL_MODE_* */
	double uptime_s;
	double t_sim_s;
	uint64_t periods;
	uint64_t overruns;
	uint64_t missed_periods;
	struct pamhil_timing wake_latency;
	struct pamhil_timing compute;
	uint64_t commands_applied;
	uint64_t commands_superseded;
	uint64_t rejected[PAMHIL_REJECT_COUNT]; /* by PAMHIL_REJECT_* */
	int32_t safety_state;
	int32_t safety_cause;
	uint64_t safety_trips;
	bool rt_scheduling;
	bool recording;
	uint64_t states_dropped;
	bool reference_replayed;
	uint64_t command_seq;         /* the newest ServerCommand answered */
	int32_t command_status;       /* 0 done, < 0 refused (REJECT_* negated - 1) */
	char command_reason[129];
	bool secured;
	bool insecure;
	double residual_x_p99_m;
	double residual_pressure_p99_MPa;
	uint64_t residual_samples;
	uint64_t last_disturbance_seq; /* the newest Disturbance received */
};

/* SafetyEvent, field for field */
struct pamhil_safety_event {
	uint32_t rig_id;
	uint64_t seq;
	uint64_t period;
	double t_sim_s;
	int64_t t_mono_ns;
	int32_t from_state;
	int32_t to_state;
	int32_t cause;                /* PAMHIL_CAUSE_* */
	int32_t actions;              /* PAMHIL_ACTION_* bits */
	double arm_position_m;
	double arm_velocity_m_s;
	double arm_accel_m_s2;
	double pressure_MPa_gauge;
	double load_estimate_kg;
	double detail;
	double bound;
	uint32_t faults;
	double fault_time_s;
};

/* Reference (pamhild --stimulus), field for field */
struct pamhil_reference {
	uint32_t rig_id;
	uint64_t seq;                 /* = the PlantState.seq it is published with */
	double t_from_s;
	double position_m;
	double velocity_m_s;
	bool has_velocity;
};

/* StepReply, field for field */
struct pamhil_step_reply {
	uint32_t rig_id;
	uint64_t seq;
	uint64_t period;              /* period index after the step */
	double t_sim_s;
	int32_t status;               /* 0 ok, < 0 refused (REJECT_* negated - 1) */
};

/* ValveCommand, field for field */
struct pamhil_valve_command {
	uint32_t rig_id;
	uint64_t seq;
	int64_t source_time_ns;       /* the writer's CLOCK_MONOTONIC */
	int32_t mode;                 /* PAMHIL_VALVE_* */
	double u;
};

/* OperatorInput, field for field */
struct pamhil_operator_input {
	uint32_t rig_id;
	uint64_t seq;
	int64_t source_time_ns;
	double force_N;
};

/* Disturbance, field for field */
struct pamhil_disturbance {
	uint32_t rig_id;
	uint64_t seq;
	int64_t source_time_ns;
	int32_t kind;                 /* PAMHIL_FAULT_* */
	double at_time_s;
	double value;
	int32_t channel;              /* PAMHIL_SENSOR_* */
};

/* StepRequest, field for field */
struct pamhil_step_request {
	uint32_t rig_id;
	uint64_t seq;
	uint32_t periods;
	uint64_t valve_seq;
	uint64_t operator_seq;
};

/* ServerCommand, field for field */
struct pamhil_server_command {
	uint32_t rig_id;
	uint64_t seq;
	int32_t kind;                 /* PAMHIL_SERVER_* */
	char arg[257];
};

struct pamhil_client;

/* "0.1.0" */
const char *pamhil_client_version(void);

/* A session: the DDS participant, the topics and the readers. Does not wait
 * for the server (pamhil_client_wait_server). NULL with one line in err
 * (if err_len > 0) on failure; o NULL: PAMHIL_CLIENT_OPTIONS_INIT. */
struct pamhil_client *pamhil_client_open(const struct pamhil_client_options *o, char *err, size_t err_len);
void pamhil_client_close(struct pamhil_client *c);

/* The last failure of a call on c, one line ("" none yet). Valid until the next call. */
const char *pamhil_client_error(const struct pamhil_client *c);

/* Wait up to timeout_s for the rig's ServerStatus (st may be NULL). After
 * it the session knows the server's mode and rate. */
int pamhil_client_wait_server(struct pamhil_client *c, double timeout_s, struct pamhil_status *st);
/* The newest ServerStatus, waiting up to timeout_s for one if none came yet. */
int pamhil_client_status(struct pamhil_client *c, double timeout_s, struct pamhil_status *st);
/* The first ServerStatus with a seq above `seq`, waiting up to timeout_s
 * for it (seq 0 after none: any; the status's seq is its own counter). */
int pamhil_client_status_after(struct pamhil_client *c, uint64_t seq, double timeout_s, struct pamhil_status *st);
/* The server's mode (PAMHIL_MODE_*) from its newest status, -1 before one. */
int pamhil_client_mode(const struct pamhil_client *c);

/* The valve command (PAMHIL_VALVE_*, u for PROPORTIONAL). Sim / rig: sent at
 * once; the writer's first command is confirmed (PlantState.last_valve_seq)
 * before the call returns; a controller then writes at least every 10 ms
 * (the deadline its writer offers: pamhild's watchdog). Lockstep: held for
 * the next step, which names it (confirmed there). */
int pamhil_client_valve(struct pamhil_client *c, int32_t mode, double u);
/* The operator's hand force at the load [N], as pamhil_client_valve. */
int pamhil_client_operator_force(struct pamhil_client *c, double force_N);

/* Lockstep: advance `periods` periods with the commands given so far; the
 * state after them in *s (may be NULL). */
int pamhil_client_step(struct pamhil_client *c, uint32_t periods, struct pamhil_state *s);
/* Lockstep: pamhil_client_step with the StepReply in *reply (may be NULL).
 * A refused step is -1 (reply->status < 0). */
int pamhil_client_step_reply(struct pamhil_client *c, uint32_t periods, struct pamhil_state *s,
			     struct pamhil_step_reply *reply);
/* Lockstep: pamhil_client_valve(mode, u) then step `periods` periods; the
 * StepReply in *reply (may be NULL). A refused step is -1 (reply->status < 0). */
int pamhil_client_step_with(struct pamhil_client *c, int32_t mode, double u, uint32_t periods,
			    struct pamhil_state *s, struct pamhil_step_reply *reply);

/* Lockstep, the fastest loop: run on the DDS receive thread. fn gets every
 * step's state (with its Reference, or NULL) and sets the next command and
 * periods; it returns 0 to go on, non-zero to stop (the run then returns 0).
 * The first call gets the state after a first step of `first_periods` with
 * HOLD. Callbacks must not call other functions on c. */
typedef int (*pamhil_lockstep_fn)(void *ctx, const struct pamhil_state *s,
				  const struct pamhil_reference *ref, int32_t *mode, double *u,
				  uint32_t *periods);
int pamhil_client_run_lockstep(struct pamhil_client *c, uint32_t first_periods, pamhil_lockstep_fn fn,
			       void *ctx);

/* Sim / rig: the newest state newer than the last one returned, waiting up
 * to timeout_s for it. */
int pamhil_client_latest(struct pamhil_client *c, double timeout_s, struct pamhil_state *s);
/* The Reference that holds for the state last returned (in lockstep with
 * ServerStatus.reference_replayed a step waits for it); -1 when none. */
int pamhil_client_reference(struct pamhil_client *c, struct pamhil_reference *r);

/* A Disturbance (PAMHIL_FAULT_*, at plant time at_time_s, < 0: at once),
 * confirmed by ServerStatus.last_disturbance_seq within the options' timeout. */
int pamhil_client_disturb(struct pamhil_client *c, int32_t kind, double at_time_s, double value,
			  int32_t channel);
/* A ServerCommand (PAMHIL_SERVER_*, arg may be NULL), confirmed by its
 * answer in ServerStatus within timeout_s; the status with the answer in *st
 * (may be NULL). Refused: -1 with the server's reason. */
int pamhil_client_server_command(struct pamhil_client *c, int32_t kind, const char *arg, double timeout_s,
				 struct pamhil_status *st);
/* ServerCommand PLANT_RESET (plant to rest, safety reset, faults cleared) */
int pamhil_client_reset_plant(struct pamhil_client *c);
/* ServerCommand SAFETY_RESET */
int pamhil_client_safety_reset(struct pamhil_client *c);

/* Wait up to timeout_s until every sample this session wrote is
 * acknowledged by every reader matched (the reliable topics; a best-effort
 * one has nothing to wait for). Before a close that must not lose the last
 * commands. */
int pamhil_client_flush(struct pamhil_client *c, double timeout_s);

/* Every sample of the topic of this session's rig, in the order they come,
 * on the session's listener thread: fn gets the public struct of the topic
 * (enum pamhil_client_topic names it). The reader keeps 10000 samples
 * (1 s at 10 kHz) not yet taken, so a slow fn loses none of a burst. It is
 * created here if the session's options left it out. One fn per topic (a
 * later call replaces it; fn NULL ends it). fn must not call functions on c. */
typedef void (*pamhil_sample_fn)(void *ctx, enum pamhil_client_topic topic, const void *sample);
int pamhil_client_subscribe(struct pamhil_client *c, enum pamhil_client_topic topic, pamhil_sample_fn fn,
			    void *ctx);

/* Diagnostics: the one-shot samples this session sent again (same seq, or a
 * further probe) before the server's echo came. */
uint64_t pamhil_client_resends(const struct pamhil_client *c);

/* The newest SafetyEvent received (TRANSIENT_LOCAL: also one from before
 * the session); -1 when none came. */
int pamhil_client_last_event(struct pamhil_client *c, struct pamhil_safety_event *ev);
/* Called for every SafetyEvent of the rig, on a DDS thread (NULL: none). */
typedef void (*pamhil_safety_event_fn)(void *ctx, const struct pamhil_safety_event *ev);
int pamhil_client_on_safety_event(struct pamhil_client *c, pamhil_safety_event_fn fn, void *ctx);

#ifdef __cplusplus
}
#endif

#endif /* PAMHIL_CLIENT_PUBLIC_H */
