/* pam_fit.h - calibrate r, q (and alpha0) of eq. (1) to a measured force map
 * (contraction, pressure, force) by least squares within the parameters'
 * bounds (r in [0, 1] m, q in [0, 1e6] N/m: pam_params_set()'s), GSL's
 * Levenberg-Marquardt for alpha0: what the paper did by hand against the
 * FESTO catalogue. The result is always a valid input of pam_params_set();
 * a bound that limits it is reported. Offline: allocates. */
#ifndef PAM_FIT_H
#define PAM_FIT_H

#include <stddef.h>

#include "pam_plant.h"

#ifdef __cplusplus
extern "C" {
#endif

struct pam_fit_point {
	double x_m;
	double p_abs_Pa;
	double force_N;
};

/* pam_fit_result.active_bounds: the bounds the optimum lies on (the
 * unconstrained optimum is beyond them) */
#define PAM_FIT_R_AT_LOWER 1u
#define PAM_FIT_R_AT_UPPER 2u
#define PAM_FIT_Q_AT_LOWER 4u
#define PAM_FIT_Q_AT_UPPER 8u

struct pam_fit_result {
	double r_m, q_N_per_m, alpha0_rad;
	double rms_N, max_residual_N;
	size_t points;
	size_t iterations;   /* Levenberg-Marquardt's, 0 without alpha0 */
	bool fitted_alpha0;
	unsigned active_bounds; /* PAM_FIT_* */
};

/* Starts from *start (its D0 and L0 are kept); alpha0 stays fixed unless
 * fit_alpha0. Needs at least 3 (4) points. */
int pam_fit_force_map(const struct pam_muscle *start, double p_atm_Pa,
		      const struct pam_fit_point *pts, size_t n, bool fit_alpha0,
		      struct pam_fit_result *out, struct pam_error *err);

#ifdef __cplusplus
}
#endif
#endif /* PAM_FIT_H */
