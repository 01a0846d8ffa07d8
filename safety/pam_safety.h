/* pam_safety.h - public API of libpamsafety: the monitors and the latched
 * safety state machine of pamhil. Pure functions of (state, inputs, config):
 * no I/O, no threads, no DDS or CAN, no allocation. The server calls
 * pam_safety_step() once per period in the RT thread, before the plant step,
 * and applies the override it returns. docs/safety.md explains each monitor.
 * RT-SAFE: every function of the library (configuration included).
 */
#ifndef PAM_SAFETY_H
#define PAM_SAFETY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

enum pam_safety_state {
	PAM_SAFETY_NORMAL = 0,
	PAM_SAFETY_TRIPPED = 1,
};

/* Same numbers as CAUSE_* in idl/pamhil.idl. */
enum pam_trip_cause {
	PAM_CAUSE_NONE = 0,
	PAM_CAUSE_OVERSPEED = 1,
	PAM_CAUSE_LOAD_SEPARATION = 2,
	PAM_CAUSE_WATCHDOG = 3,
	PAM_CAUSE_PRESSURE_LIMIT = 4,
	PAM_CAUSE_STROKE_LIMIT = 5,
	PAM_CAUSE_POSITION_LIMIT = 6,
	PAM_CAUSE_CAN_HEARTBEAT = 7,
	PAM_CAUSE_CAN_BUS_OFF = 8,
	PAM_CAUSE_CAN_ERROR_PASSIVE = 9,
	PAM_CAUSE_CAN_STALE_PDO = 10,
	PAM_CAUSE_RESIDUAL = 11,
	PAM_CAUSE_COUNT = 12,
};

/* Same bits as ACTION_* in idl/pamhil.idl. */
enum pam_safety_action {
	PAM_ACTION_DAMPER = 1,         /* engage the hydraulic damper */
	PAM_ACTION_VALVE_HOLD = 2,     /* valve to HOLD (both ports closed) */
	PAM_ACTION_VALVE_SAFE = 4,     /* valve to the configured safe command */
	PAM_ACTION_BLOCK_COMMANDS = 8, /* ignore controller commands until reset */
};

/* Valve modes of safe_valve_mode / valve_mode: the numbers of enum
 * pam_valve_mode in plant/pam_plant.h (libpamsafety does not depend on the
 * plant; tests/unit/safety checks that the numbers agree). */
enum pam_safety_valve {
	PAM_SAFETY_VALVE_EXHAUST = 0,
	PAM_SAFETY_VALVE_HOLD = 1,
	PAM_SAFETY_VALVE_FILL = 2,
	PAM_SAFETY_VALVE_PROPORTIONAL = 3,
};

/* "overspeed", "load_separation", "watchdog", ... ("none" for NONE). */
const char *pam_trip_cause_name(enum pam_trip_cause c);
/* Parse a name back; PAM_CAUSE_COUNT if unknown. */
enum pam_trip_cause pam_trip_cause_from_name(const char *name);
const char *pam_safety_state_name(enum pam_safety_state s);

/* What the monitors know of the machine (for the force balance of eq. 5). */
struct pam_safety_model {
	double K;                 /* lever */
	double moving_kg;         /* m_M */
	double nominal_load_kg;   /* the load the operator declared */
	double h_N_s_per_m;       /* viscous damping on x' */
	double inertia_factor;    /* mu of the motion equation (1, K or K^2) */
	double g_m_s2;
	double x_max_m;           /* contraction limit (upper stop) */
	double p_supply_Pa;       /* p_S absolute, for the "auto" p_max */
};

struct pam_safety_config {
	double period_s;
	struct pam_safety_model model;

	bool overspeed_enabled;
	double v_max_m_s;             /* |X_M'| bound */
	uint32_t overspeed_debounce;  /* periods above the bound before a trip */

	bool separation_enabled;
	double separation_drop_kg;    /* load estimate drop that means "lost" */
	double separation_accel_m_s2; /* unexplained arm acceleration that means "lost" */
	uint32_t separation_debounce;

	bool watchdog_enabled;
	double watchdog_timeout_s;    /* no valid ValveCommand for this long */

	bool limits_enabled;
	double p_max_Pa;              /* absolute; NaN = auto: p_S + 0.05 MPa */
	double stroke_margin_m;       /* trip when x > x_max - margin while moving up fast */
	double stroke_speed_m_s;      /* ... faster than this (muscle x') */
	double arm_min_m, arm_max_m;  /* X_M range; arm_max NaN = auto: K x_max + 0.05 m */

	bool residual_enabled;        /* rig mode: measured vs digital twin */
	double residual_max_m;
	uint32_t residual_debounce;

	uint32_t actions[PAM_CAUSE_COUNT]; /* PAM_ACTION_* bits per cause */
	int safe_valve_mode;               /* pam_valve_mode for PAM_ACTION_VALVE_SAFE */
	double safe_valve_u;

	/* the force balance's tuning and the pressure reference (docs/safety.md) */
	double p_atm_Pa;                   /* p_A, converts p_max_MPa_gauge */
	double separation_baseline_tau_s;  /* time constant of the tracked load baseline */
	double separation_stop_margin_m;   /* no force balance within this of x = 0 / x_max */
	double separation_rest_speed_m_s;  /* |X_M'| below this is "at rest" ... */
	double separation_rest_time_s;     /* ... for this long: the separation cause is gone */
	bool can_enabled;                  /* CAN flags (rig mode) trip */
};

/* Per-period inputs: what was measured at the end of the last period. */
struct pam_safety_inputs {
	uint64_t period;
	double t_s;
	double x_m, v_m_s;           /* muscle contraction and rate (measured) */
	double a_m_s2;               /* muscle acceleration, if accel_valid */
	bool accel_valid;            /* else the monitor differentiates v itself */
	double p_Pa;                 /* absolute bladder pressure (measured) */
	double muscle_force_N;       /* T(x, p) from the static model */
	double damper_force_N;       /* P_D applied during the last period */
	double operator_force_N;     /* Q at the arm, up positive */
	double command_age_s;        /* since the last valid ValveCommand; < 0: none yet */
	bool deadline_missed;        /* DDS DEADLINE on ValveCommand */
	bool can_heartbeat_lost, can_bus_off, can_error_passive, can_pdo_stale;
	double residual_x_m;         /* rig mode: measured - twin */
};

struct pam_safety_event {
	uint64_t period;
	double t_s;
	enum pam_safety_state from, to;
	enum pam_trip_cause cause;
	uint32_t actions;
	double arm_position_m, arm_velocity_m_s, arm_accel_m_s2;
	double p_Pa;
	double load_estimate_kg;
	double value; /* the monitored value that crossed its bound */
	double bound;
	uint32_t active_causes; /* bit (1 << cause) of every cause present */
};

struct pam_safety_output {
	enum pam_safety_state state;
	enum pam_trip_cause cause;    /* the first cause of the latched trip */
	uint32_t active_causes;       /* bit (1 << cause) of every cause present now */
	uint32_t actions;             /* PAM_ACTION_* in force */
	bool engage_damper;
	bool override_valve;          /* use valve_mode / valve_u instead of the controller's */
	int valve_mode;
	double valve_u;
	bool block_commands;
	bool transition;              /* event is valid: publish a SafetyEvent */
	struct pam_safety_event event;
	double load_estimate_kg;
	bool load_estimate_valid;     /* the force balance held this period */
	double load_baseline_kg;      /* the tracked load the estimate is compared with */
	uint32_t latched_causes;      /* every cause seen since the trip (bits) */
};

/* The monitors' memory (filters, debounce counters, latch). Plain data. */
struct pam_safety {
	enum pam_safety_state state;
	enum pam_trip_cause cause;
	uint32_t actions;
	uint32_t overspeed_count, separation_count, residual_count;
	double load_baseline_kg;
	double prev_v_m_s;
	bool have_prev;
	bool watchdog_armed;
	uint64_t trips;
	uint32_t active_causes;       /* of the last step */
	uint32_t latched_causes;      /* every cause seen since the trip */
	uint32_t rest_count;          /* periods at rest after a separation */
	bool separation_latched;      /* separation seen; present until at rest */
	bool baseline_relearn;        /* take the next valid estimate as the baseline */
	double prev_x_m, prev_force_N, prev_t_s;
	double load_estimate_kg;      /* last valid estimate */
};

/* Defaults for a rate: the values docs/safety.md justifies. */
void pam_safety_config_default(struct pam_safety_config *cfg, double period_s);
/* Range-check; 0, or -1 with the field and bound in msg. */
int pam_safety_config_validate(const struct pam_safety_config *cfg, char *msg, size_t msglen);
void pam_safety_init(struct pam_safety *s, const struct pam_safety_config *cfg);
/* Run every monitor once; fills out (always) and returns 1 on a transition. */
int pam_safety_step(struct pam_safety *s, const struct pam_safety_config *cfg,
		    const struct pam_safety_inputs *in, struct pam_safety_output *out);
/* Explicit reset: back to NORMAL if no cause is present any more (returns 1,
 * with the transition in out), else 0 and out->active_causes says why not.
 * In NORMAL already: 0, no transition (out->state says NORMAL). On success
 * the load baseline re-learns the load at the next valid force balance. */
int pam_safety_reset(struct pam_safety *s, const struct pam_safety_config *cfg,
		     const struct pam_safety_inputs *in, struct pam_safety_output *out);

/* ---- the text interface of the configuration ---- */

/* Set one value from text, as the server's INI [safety] section gives it:
 * "v_max_m_s" "3.0", "actions.load_separation" "damper,hold",
 * "safe_valve" "hold" | "exhaust" | "fill" | "prop:U". On an unknown key or
 * a bad value: -1, *cfg unchanged, msg names the key and its bound.
 * Cross-field checks are pam_safety_config_validate()'s. */
int pam_safety_config_set(struct pam_safety_config *cfg, const char *key,
			  const char *value, char *msg, size_t msglen);
/* The value of a key as pam_safety_config_set() would take it back. 0 or -1. */
int pam_safety_config_get(const struct pam_safety_config *cfg, const char *key,
			  char *buf, size_t buflen);
/* The i-th settable key (0, 1, ...; NULL past the end), so a caller can
 * write the whole configuration back with pam_safety_config_get(). The
 * per-cause action keys are "actions." + pam_trip_cause_name(cause). */
const char *pam_safety_config_key(unsigned i);
/* Every key with its default at this rate, unit and bound, one per line,
 * into buf (no I/O here). Returns the length the whole text needs, like
 * snprintf (so a buffer of that + 1 holds it). */
int pam_safety_config_describe(double period_s, char *buf, size_t buflen);
/* The i-th key in the order of pam_safety_config_describe() (the keyed
 * values, the actions.<cause> keys, safe_valve) with its value in cfg;
 * false past the last. */
struct pam_safety_key_info {
	const char *key;       /* "v_max_m_s"; an actions key in key_buf */
	bool boolean;          /* true|false */
	bool number;           /* a number (integer if `integer`) in [min, max] */
	bool integer;
	bool auto_ok;          /* "auto" also taken */
	double min, max;       /* of a number, in the key's unit */
	bool min_open, max_open;
	const char *unit;      /* "" for none */
	const char *meaning;
	char key_buf[48];
	char bound[64];        /* "(0, 50] m/s", "none|damper,hold,safe,block" */
	char value[48];        /* cfg's, as pam_safety_config_set() takes it */
};
bool pam_safety_config_key_info(unsigned i, const struct pam_safety_config *cfg,
				struct pam_safety_key_info *out);
/* "damper,hold,safe,block" or "none". Returns the length like snprintf. */
int pam_safety_actions_format(uint32_t actions, char *buf, size_t buflen);
/* Parse such a list; -1 on an unknown word. */
int pam_safety_actions_parse(const char *text, uint32_t *actions);
/* The operator declares a new load (picked up / put down at rest): the
 * separation monitor's baseline becomes kg. */
void pam_safety_declare_load(struct pam_safety *s, double kg);

#ifdef __cplusplus
}
#endif
#endif /* PAM_SAFETY_H */
