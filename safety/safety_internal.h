/* safety_internal.h - what the files of libpamsafety share and nothing
 * else sees: the force-balance load estimate and the instantaneous monitor
 * conditions. RT-SAFE (declarations only).
 */
#ifndef PAM_SAFETY_INTERNAL_H
#define PAM_SAFETY_INTERNAL_H

#include "pam_safety.h"

#define CAUSE_BIT(c) (1u << (unsigned)(c))

/* One period's force balance of eq. (5), solved for the load. */
struct load_balance {
	bool accel_known;    /* a muscle acceleration is available */
	double accel_m_s2;   /* x'' used: measured, or dv/dt over the last period */
	bool clear_of_stops; /* this sample (and the previous one if differentiated)
			      * is away from x = 0 and x_max: no reaction force */
	bool at_rest;        /* |X_M'| below separation_rest_speed_m_s */
	bool valid;          /* clear of the stops, moving, and well conditioned */
	double force_N;      /* T - h x' - P_D + K Q at this sample */
	double load_kg;      /* m_est, when valid */
};

/* Fills lb from the inputs and the previous sample kept in s. Pure. */
void safety_load_balance(const struct pam_safety *s, const struct pam_safety_config *cfg,
			 const struct pam_safety_inputs *in, struct load_balance *lb);

/* The instantaneous (not debounced) condition of every cause except load
 * separation, as bits; value[] and bound[] get what crossed. A non-finite
 * measurement counts as over its bound (fail safe). */
uint32_t safety_conditions(const struct pam_safety_config *cfg,
			   const struct pam_safety_inputs *in, bool watchdog_armed,
			   double value[PAM_CAUSE_COUNT], double bound[PAM_CAUSE_COUNT]);

/* "auto" bounds: derived from the model at check time, so a plant with
 * another lever, muscle length or supply gets fitting limits. */
#define SAFETY_P_MAX_ABOVE_SUPPLY_PA 0.05e6
#define SAFETY_ARM_MAX_ABOVE_STOP_M 0.05
double safety_p_max_Pa(const struct pam_safety_config *cfg);
double safety_arm_max_m(const struct pam_safety_config *cfg);

/* Number of periods that last t_s at this period (at least 1). */
uint32_t safety_periods_for(double t_s, double period_s);

#endif /* PAM_SAFETY_INTERNAL_H */
