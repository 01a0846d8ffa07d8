/* rt_step.h - the real-time integrator of pam_plant_step() (the default
 * kind, PAM_INTEG_RT): a fixed base step, classic RK4 wherever an explicit
 * step is stable, backward Euler where the plant is stiff, the stops located
 * inside the step. Private to libpamplant; docs/model.md says why.
 * RT-SAFE: allocation-free, no I/O, no locks. */
#ifndef PAM_RT_STEP_H
#define PAM_RT_STEP_H

#include <stddef.h>
#include <stdint.h>

#include "pam_model.h"

struct pam_rt_counters {
	uint64_t rk4_steps;      /* explicit steps taken (split ones included) */
	uint64_t split_steps;    /* RK4 steps shortened below the base step for stability */
	uint64_t implicit_steps; /* backward Euler steps */
	uint64_t rk4_redone;     /* RK4 steps whose result failed the checks, redone implicitly */
	uint64_t rhs_evals;
	uint64_t stop_events;    /* landing, lift-off, upper stop, leaving it */
	uint64_t events_unlocated; /* beyond the per-period limit: applied at the step end */
};

/* Advance *s (x, x', p, contact; not t) by dt with inputs held, in base steps
 * of dt / ceil(dt / h_max). Returns 0, or -1 with msg if the state cannot be
 * advanced (the caller restores the period start). */
int pam_rt_advance(const struct pam_model *m, const struct pam_inputs *in,
		   struct pam_state *s, double dt, double h_max,
		   struct pam_rt_counters *cnt, char *msg, size_t msg_len);

/* The bound on the spectral radius of the plant's Jacobian at y [1/s] that
 * picks the method (exposed for the tests and the benchmark). */
double pam_rt_stiffness_bound(const struct pam_model *m, const struct pam_inputs *in,
			      enum pam_contact contact, const double y[3]);

#endif /* PAM_RT_STEP_H */
