/* plant_loop.h - libpamsafety closed around libpamplant exactly as pamhild
 * runs them: each period the safety check sees the state after the previous
 * step (muscle force from pam_force() on that state, damper force from the
 * plant outputs), and its override goes into the inputs of the next step.
 * The scenario is the paper's (Table 5): fill at 0 s, exhaust at 4 s, and
 * optionally the load (30 kg -> 0) lost in the step that starts at 3 s.
 */
#ifndef SAFETY_PLANT_LOOP_H
#define SAFETY_PLANT_LOOP_H

#include <stdbool.h>
#include <stdint.h>

#include "pam_plant.h"
#include "pam_safety.h"

enum loop_damper {
	LOOP_DAMPER_TRIGGERED = 0, /* engaged by the safety layer only */
	LOOP_DAMPER_NEVER = 1,     /* no damper, no safety layer */
	LOOP_DAMPER_ALWAYS = 2,    /* always-on, no safety layer */
	LOOP_DAMPER_LATE = 3,      /* engaged a fixed delay after the separation */
};

struct loop_case {
	double rate_hz;
	enum pam_damper_velocity damper_velocity;
	enum loop_damper damper;
	double late_s;           /* LOOP_DAMPER_LATE: delay after the separation */
	bool separation;         /* lose the load at 3 s ... */
	double separation_at_s;  /* ... or at this time if > 0 */
	bool accel_valid;        /* give the plant's x'' (sim) or not (rig-like) */
	bool rig_velocity;       /* x' as the rig path measures it: (x_k - x_k-1) / dt */
	double controller_stops_s; /* > 0: no more commands from then on */
	double reset_at_s;       /* > 0: pamctl safety reset from then on, once a period */
	double t_end_s;
	double h_max_s;          /* > 0: the plant's internal step bound (default 1 ms) */
	/* optional: overrides of the default safety config, as key=value */
	const char *safety_keys[4][2];
};

struct loop_result {
	int error;                  /* 0, or a plant / config error */
	char msg[320];
	uint32_t trips;
	enum pam_trip_cause cause;
	double trip_t_s;
	uint64_t latency_periods;   /* trip period - period of the event */
	struct pam_safety_event event;
	bool damper_engaged_after;  /* the damper was engaged after the trip */
	int valve_after;            /* the valve mode applied after the trip */
	double reset_t_s;           /* when the reset was accepted (0: never) */
	double x_at_reset_m;
	double baseline_after_reset_kg; /* the relearnt load, at the end */
	double x_end_m;
	bool blocked_after;         /* commands were blocked after the trip */
	double x_at_trip_m;
	double lift_time_s, max_arm_velocity_m_s, max_arm_position_m, lower_time_s;
	double peak_after_separation_m_s;
	/* what the normal cycle shows the monitors (margins of the defaults) */
	double max_abs_arm_velocity_m_s;
	double max_arm_accel_up_m_s2;  /* clear of the stops */
	double max_p_Pa;
	double max_load_error_kg;      /* |estimate - 30| where valid, before any event */
	double max_x_m;
};

void loop_run(const struct loop_case *c, struct loop_result *r);

#endif
