/* hil_core.h - one period of pamhil, independent of threads, DDS and CAN:
 * take the newest commands, apply due faults, measure, run the safety
 * monitors, compose the plant inputs (the safety override wins), step the
 * plant, emit the period's sample. pamhild's RT loop calls it once per period;
 * pamsim calls it for the offline safety scenarios, so both run the same code.
 */
#ifndef HIL_CORE_H
#define HIL_CORE_H

#include <stdbool.h>
#include <stdint.h>

#include "hil_backend.h"
#include "hil_stimulus.h"
#include "pam_plant.h"
#include "pam_safety.h"

/* Same numbers as FAULT_* / SENSOR_* / MODE_* of idl/pamhil.idl. */
enum hil_fault_kind {
	HIL_FAULT_LOAD_SEPARATION = 0,
	HIL_FAULT_LOAD_CHANGE = 1,
	HIL_FAULT_SENSOR_BIAS = 2,
	HIL_FAULT_SENSOR_STUCK = 3,
	HIL_FAULT_VALVE_STUCK = 4,
	HIL_FAULT_LEAK = 5,
	HIL_FAULT_CLEAR = 6,
	HIL_FAULT_SENSOR_NOISE = 7,
	HIL_FAULT_KIND_COUNT = 8,
};
enum hil_sensor { HIL_SENSOR_PRESSURE = 0, HIL_SENSOR_POSITION = 1, HIL_SENSOR_COUNT = 2 };
enum hil_mode { HIL_MODE_SIM = 0, HIL_MODE_LOCKSTEP = 1, HIL_MODE_RIG = 2 };

struct hil_valve_cmd {
	uint64_t seq;
	int64_t source_time_ns;
	int mode;   /* pam_valve_mode, validated */
	double u;
};

struct hil_operator_cmd {
	uint64_t seq;
	double force_N;
};

struct hil_fault {
	uint64_t seq;
	int kind;          /* hil_fault_kind, validated */
	double at_time_s;  /* plant time; < 0: at once */
	double value;
	int channel;       /* hil_sensor */
};

#define HIL_FAULT_QUEUE 32

struct hil_fault_state {
	struct hil_fault pending[HIL_FAULT_QUEUE]; /* scheduled, not yet due */
	unsigned n_pending;
	double bias[HIL_SENSOR_COUNT];
	double noise_sigma[HIL_SENSOR_COUNT]; /* SI; 0: no noise on the channel */
	bool stuck[HIL_SENSOR_COUNT];
	double stuck_value[HIL_SENSOR_COUNT];
	bool valve_stuck;
	enum pam_valve_mode stuck_mode;
	double stuck_u;
	double leak_area_m2;
	uint32_t active;        /* bit (1 << hil_fault_kind) */
	double last_fault_time_s; /* -1: none */
	uint64_t last_fault_period;
	uint64_t dropped;       /* queue full */
};

struct hil_core_config {
	double period_s;
	enum hil_mode mode;
	bool safety_enabled;
	struct pam_safety_config safety;
	int shutdown_valve_mode;     /* pam_valve_mode applied by hil_core_safe_stop */
	bool damper_always_on;       /* comparison runs: the damper in every period */
	uint32_t warmup_periods;     /* informative: periods before the steady state */
	uint64_t noise_seed;         /* FAULT_SENSOR_NOISE: the draws' seed */
	/* the state the plant starts from and a plant reset returns to (at
	 * rest: x' 0, plant time 0); both 0: on the lower stop at p_A */
	double initial_x_m;          /* [0, max_contraction L0] */
	double initial_p_gauge_Pa;   /* p - p_A, [0, p_S - p_A] */
	/* a profile over plant time (NULL: none): its force is added to the
	 * operator's, its reference goes out with each sample; the table must
	 * outlive the core */
	const struct hil_stimulus *stimulus;
	/* backends beside the core's own sim and lockstep (hil_backend.h),
	 * NULL-terminated; NULL: none. The table must outlive the core. */
	const struct hil_backend_ops *const *backends;
};

/* One period's record: what PlantState and the CSV recording carry. */
struct hil_sample {
	uint64_t period;
	double t_s;               /* plant time at the end of the period */
	int64_t t_mono_ns;        /* filled by the caller */
	/* measured (sensor) values: what a controller sees */
	double x_m, v_m_s, a_m_s2, p_Pa, force_N;
	double arm_position_m, arm_velocity_m_s, arm_accel_m_s2;
	/* the plant's own state (sim) or the twin's (a machine's backend) */
	double true_x_m, true_p_Pa;
	double load_kg, operator_force_N;
	int valve_mode;
	double valve_u;
	bool damper_engaged;
	int contact;
	int safety_state, safety_cause;
	uint64_t last_valve_seq, last_operator_seq;
	uint32_t faults;
	bool measured;
	double residual_x_m, residual_p_Pa;
	/* the stimulus's reference at t_s: what holds for the command the
	 * controller computes from this sample (the next period's) */
	bool has_reference, reference_has_velocity;
	double reference_position_m, reference_velocity_m_s;
};

struct hil_period_in {
	int64_t now_ns;                      /* CLOCK_MONOTONIC at the period start */
	int64_t stall_ns;                    /* how late this period woke beyond one period
					      * (the server itself was not running) */
	const struct hil_valve_cmd *valve;   /* newest new command, or NULL */
	const struct hil_operator_cmd *op;   /* or NULL */
	const struct hil_fault *faults;      /* new faults this period */
	unsigned n_faults;
	bool safety_reset;
	bool plant_reset;
	bool deadline_missed;                /* DDS DEADLINE on ValveCommand */
};

struct hil_period_out {
	struct hil_sample sample;
	unsigned n_events;                   /* safety transitions this period: publish each */
	struct pam_safety_event safety_event[2]; /* a reset and a new trip may share a period */
	uint32_t event_faults;
	double event_fault_time_s;
	bool command_blocked;                /* the valve command was refused (tripped) */
	bool reset_refused;                  /* safety reset asked while a cause is present */
	uint32_t active_causes;
	int plant_status;                    /* PAM_OK or the plant's error */
};

struct hil_core {
	struct hil_core_config cfg;
	struct hil_backend backend;          /* the mode's ops, chosen by hil_core_init */
	struct pam_plant *plant;             /* the plant (sim) or the twin (rig) */
	struct pam_params params;
	struct pam_safety safety;
	struct pam_safety_output safety_out;
	struct pam_inputs cmd;               /* what controller, operator and faults ask */
	struct pam_inputs applied;           /* what the plant got last period */
	struct pam_outputs plant_out;        /* plant outputs after the last step */
	struct hil_fault_state faults;
	uint64_t period;
	uint64_t last_valve_seq, last_operator_seq;
	bool have_command;
	int64_t last_command_ns;
	int64_t stalled_since_command_ns;    /* the server's own stalls since that command */
	uint64_t last_command_period;
	double damper_force_prev_N;
	struct hil_stimulus_cursor stimulus_cursor;
	double stimulus_force_N;             /* this period's, added to the operator's */
	uint64_t plant_errors;
	bool shutting_down;                  /* hil_core_safe_stop(): the safe valve wins */
	struct pam_error err;                /* last plant error (not on the hot path's happy path) */
};

/* The safety defaults for a rate, told about the machine they guard (the
 * force balance of eq. (5) needs K, the masses, h, mu, g and the stops). */
void hil_core_safety_defaults(struct pam_safety_config *s, const struct pam_params *p,
			      double period_s);
/* Tell the safety config about the machine (after its keys were set, the
 * model must still describe these params). */
void hil_core_safety_model(struct pam_safety_config *s, const struct pam_params *p);

/* Chooses the mode's backend and creates the plant (allocates); everything
 * after is allocation-free. A backend with hardware is opened by the caller
 * (backend.ops->open) before the first period and closed after the last. */
int hil_core_init(struct hil_core *c, const struct hil_core_config *cfg,
		  const struct pam_params *params, struct pam_error *err);
void hil_core_fini(struct hil_core *c);
/* One period. RT-SAFE. */
int hil_core_period(struct hil_core *c, const struct hil_period_in *in, struct hil_period_out *out);
/* The valve / damper the actuators should get now (a backend's write). */
const struct pam_inputs *hil_core_applied(const struct hil_core *c);
/* Shutdown: from now on every period applies the shutdown valve mode,
 * whatever controller, safety layer or a stuck-valve fault say. */
void hil_core_safe_stop(struct hil_core *c);

#endif /* HIL_CORE_H */
