/* control_laws.h - the two example control laws, free of DDS so they can
 * be unit-tested: an on/off position controller with a hysteresis band
 * (FILL / HOLD / EXHAUST) and a PID on a proportional valve with
 * anti-windup. Positions are the arm position X_M [m], velocities X_M' [m/s].
 */
#ifndef CONTROL_LAWS_H
#define CONTROL_LAWS_H

#include <stdbool.h>
#include <stdint.h>

/* Bang-bang: outside the band around the set point it fills or exhausts; it
 * switches back to HOLD once the predicted position X_M + lead * X_M'
 * crosses the set point (the lead stops the valve early enough for the
 * arm's momentum and the pneumatic lag). */
struct bangbang {
	double setpoint_m;
	double band_m;  /* half-width of the hysteresis band, > 0 */
	double lead_s;  /* prediction horizon, >= 0 */
	int32_t mode;   /* VALVE_EXHAUST / HOLD / FILL now */
	uint64_t switches;
};

void bangbang_init(struct bangbang *b, double setpoint_m, double band_m, double lead_s);
/* The valve mode for the arm at x_m moving at v_m_s. */
int32_t bangbang_update(struct bangbang *b, double x_m, double v_m_s);
/* The same toward target_m instead of the set point (a Reference). */
int32_t bangbang_update_to(struct bangbang *b, double target_m, double x_m, double v_m_s);

/* PID with derivative on the measured velocity (no kick on a set-point
 * change) and two anti-windup measures: the integral is frozen while the
 * output saturates in the direction the error pushes, and it integrates
 * only within integral_band_m of the set point (the valve is an integrator
 * of flow into pressure, so P alone already holds a leak-free plant; the
 * integral is there for leaks and must not carry the rise into an
 * overshoot). */
struct pid {
	double setpoint_m;
	double kp;    /* 1/m */
	double ki;    /* 1/(m s) */
	double kd;    /* s/m, on X_M' */
	double integral_m_s;
	double integral_band_m; /* integrate only while |error| <= this */
	double u_min, u_max;
	bool saturated;
};

void pid_init(struct pid *p, double setpoint_m, double kp, double ki, double kd);
/* The valve set point u in [u_min, u_max]; dt_s since the last call (0: do
 * not integrate). */
double pid_update(struct pid *p, double x_m, double v_m_s, double dt_s);
/* The same toward target_m (a Reference) with a velocity feed-forward: the
 * D term acts on X_M' - v_ref_m_s (0: as pid_update). */
double pid_update_to(struct pid *p, double target_m, double v_ref_m_s, double x_m, double v_m_s,
		     double dt_s);

#endif /* CONTROL_LAWS_H */
