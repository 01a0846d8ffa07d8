/* pam_fit.h - calibrate r, q (and alpha0) of eq. (1) to a measured force map
 * (contraction, pressure, force) by nonlinear least squares (GSL
 * gsl_multifit_nlinear, Levenberg-Marquardt): what the paper did by hand
 * against the FESTO catalogue. Offline: allocates. */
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

struct pam_fit_result {
	double r_m, q_N_per_m, alpha0_rad;
	double rms_N, max_residual_N;
	size_t points;
	size_t iterations;
	bool fitted_alpha0;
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
