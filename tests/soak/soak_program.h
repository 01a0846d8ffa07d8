/* soak_program.h - what the soak controller does over time, free of DDS so
 * that it can be unit-tested: the paper's lift-lower (FILL 4 s, EXHAUST 3 s),
 * random set points held by a PID on the proportional valve, and a fault slot
 * between cycles (load separation, position-sensor bias, a controller pause
 * longer than the watchdog). Any safety trip the plant shows is recovered:
 * HOLD, wait for the arm at rest, SAFETY_RESET until NORMAL, then PLANT_RESET
 * when the trip was not the watchdog's or a fault is still in force (the
 * PlantState's faults bits). Times are CLOCK_MONOTONIC seconds.
 */
#ifndef SOAK_PROGRAM_H
#define SOAK_PROGRAM_H

#include <stdbool.h>
#include <stdint.h>

#include "control_laws.h"
#include "pamhil.h"

/* fault slots, as bits of soak_program_config.faults */
#define SOAK_FAULT_SEPARATION 1u
#define SOAK_FAULT_BIAS 2u
#define SOAK_FAULT_PAUSE 4u

#define SOAK_SETPOINT_MIN_M 0.2
#define SOAK_SETPOINT_MAX_M 1.1
#define SOAK_SETPOINTS_PER_CYCLE 5
#define SOAK_REST_SPEED_M_S 0.05  /* |X_M'| below this is rest (safety: 0.05) */
#define SOAK_REST_TIME_S 0.6      /* > the safety layer's 0.5 s */
#define SOAK_RESET_RETRY_S 0.25
#define SOAK_RESET_GIVE_UP_S 20.0
#define SOAK_MAX_STEPS 32

struct soak_program_config {
	unsigned faults;            /* SOAK_FAULT_* bits; 0: none */
	double fault_every_s;       /* a fault slot once this long after the last one */
	double pause_s;             /* controller pause, > watchdog_timeout_s */
	double watchdog_timeout_s;  /* the server's (for the expectation window) */
	double bias_m;              /* position-sensor bias on x [m] (arm: K times it) */
	double setpoint_hold_s;     /* each random set point */
	bool lift_lower;            /* the paper's FILL/EXHAUST in every cycle */
	uint64_t seed;              /* set points: xorshift64*, never 0 */
	double kp, ki, kd;          /* PID gains (examples/control_laws.h) */
};

enum soak_step_kind {
	SOAK_STEP_VALVE,        /* a fixed valve mode for dur_s */
	SOAK_STEP_SETPOINT,     /* PID to x_m for dur_s */
	SOAK_STEP_FAULT,        /* inject a Disturbance (one tick) */
	SOAK_STEP_EXPECT,       /* open an expectation window for a trip cause (one tick) */
	SOAK_STEP_PAUSE,        /* send nothing for dur_s */
	SOAK_STEP_AWAIT_TRIP,   /* HOLD until a trip (then recovery), at most dur_s */
};

struct soak_step {
	enum soak_step_kind kind;
	double dur_s;
	int32_t mode;       /* VALVE */
	double x_m;         /* SETPOINT */
	int32_t fault;      /* FAULT: FAULT_*; EXPECT: CAUSE_* */
	double value;       /* FAULT: value; EXPECT: window [s] */
	int32_t channel;    /* FAULT: SENSOR_* */
};

enum soak_recovery {
	SOAK_RUNNING = 0,
	SOAK_RECOVER_REST,        /* HOLD, waiting for the arm at rest */
	SOAK_RECOVER_RESET,       /* SAFETY_RESET sent, waiting for NORMAL */
	SOAK_RECOVER_PLANT_RESET, /* PLANT_RESET sent, waiting for plant time to restart */
};

/* What the controller loop should do after one tick. */
struct soak_request {
	bool send;               /* write a ValveCommand (false during a pause) */
	int32_t mode;
	double u;
	int32_t server_cmd;      /* -1, or SERVER_* to write */
	int32_t fault;           /* -1, or FAULT_* to inject at once */
	double fault_value;
	int32_t fault_channel;
	int32_t expect_cause;    /* -1, or CAUSE_* expected within expect_window_s */
	double expect_window_s;
	int32_t trip_cause;      /* -1, or the cause of a trip first seen this tick */
	bool trip_expected;
	bool recovered;          /* the safety state went back to NORMAL this tick */
	bool reset_gave_up;      /* SAFETY_RESET refused for SOAK_RESET_GIVE_UP_S */
	const char *note;        /* a new step started: its name (log), or NULL */
};

struct soak_program {
	struct soak_program_config cfg;
	uint64_t rng;
	struct soak_step steps[SOAK_MAX_STEPS];
	unsigned n_steps, cur;
	unsigned fault_first;      /* index of the cycle's first fault-script step (n_steps: none) */
	double step_t0_s;
	bool step_started;
	unsigned cycles;
	unsigned next_fault;       /* rotation index over the enabled faults */
	unsigned cycle_fault;      /* the rotation index this cycle's fault script came from */
	double last_fault_s;
	struct pid pid;
	double pid_last_t_sim_s;   /* plant time of the last PID update, < 0: none */
	/* expectation: a trip of this cause until this time */
	int32_t expect_cause;
	double expect_until_s;
	/* recovery */
	enum soak_recovery recovery;
	int32_t trip_cause;
	double rest_since_s;       /* < 0: not at rest */
	double reset_sent_s, recover_t0_s, plant_reset_t0_s;
	bool tripped_seen;         /* the last state showed TRIPPED */
	/* counts */
	uint64_t trips_expected, trips_unexpected, expectations_missed, resets_sent;
	uint64_t plant_resets, faults_injected, recoveries;
	bool fault_fired;          /* this cycle's fault went out (Disturbance sent, pause begun) */
};

/* Random set point in [SOAK_SETPOINT_MIN_M, SOAK_SETPOINT_MAX_M] (xorshift64*). */
double soak_random_setpoint(uint64_t *state);
void soak_program_config_default(struct soak_program_config *cfg);
void soak_program_init(struct soak_program *p, const struct soak_program_config *cfg, double now_s);
/* One tick on the newest plant state (NULL: none yet). */
void soak_program_tick(struct soak_program *p, double now_s, const pamhil_PlantState *st,
		       struct soak_request *rq);
/* A new server incarnation appeared (its plant is at rest, NORMAL): drop
 * any recovery and start the next cycle. */
void soak_program_server_restarted(struct soak_program *p, double now_s);
/* Name of a step kind for the log. */
const char *soak_step_name(const struct soak_step *s);

#endif /* SOAK_PROGRAM_H */
