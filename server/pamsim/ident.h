/* ident.h - identification of the plant's parameters from a pamhild
 * recording (pamsim identify, docs/identification.md): the recording's
 * applied inputs are replayed through libpamplant's step at the recording's
 * own time steps, from its first state, and the chosen parameters are fitted
 * by weighted least squares of x and p (GSL's trust-region
 * Levenberg-Marquardt, forward-difference Jacobian), each within its bound.
 * The Jacobian at the optimum gives the standard errors and correlations and
 * decides which parameters the recording identifies: one it does not
 * excite, or one not separable from the others, is fixed at its start
 * value and the rest refitted; one it determines only imprecisely stays in
 * the fit; either is named as not identifiable, with the reason. */
#ifndef PAMSIM_IDENT_H
#define PAMSIM_IDENT_H

#include <stdbool.h>
#include <stddef.h>

#include "pam_plant.h"
#include "recin.h"

#define IDENT_MAX_PARAMS 16

struct ident_cfg {
	double sigma_x_m;      /* channel weights 1/sigma; <= 0: estimated from the data */
	double sigma_p_Pa;
	double max_rel_stderr; /* identifiable: stderr / |value| at most this */
	double max_abs_corr;   /* ... and no correlation beyond this with another */
	double min_sv_ratio;   /* ... and the scaled Jacobian's s_min / s_max above this */
	int max_iter;
	/* periods by which the measurement of a row lags its inputs: row k's
	 * x and p are compared with the replay's state k - lag; < 0: chosen,
	 * 0 .. IDENT_MAX_LAG, by the best fit (a rig's recording) */
	int lag;
};
#define IDENT_MAX_LAG 4
void ident_cfg_default(struct ident_cfg *c);

struct ident_param {
	const char *name;       /* pam_params_set()'s */
	double start;           /* user units */
	double value;
	double stderr_value;    /* NAN if not identifiable */
	bool identifiable;
	bool fixed;             /* left out of the fit: its value is the start */
	bool at_bound;          /* the estimate lies on the parameter's bound */
	char why[160];          /* why it is not identifiable */
};

struct ident_residuals {
	size_t n;
	double rms_x_m, rms_p_Pa;
	double p99_x_m, p99_p_Pa; /* of |measured - replayed| */
	bool replay_failed;       /* the plant step failed on the way (the rest held) */
};

struct ident_result {
	struct ident_param param[IDENT_MAX_PARAMS];
	size_t n_params;
	/* correlation of the fitted (not fixed) parameters, in param[] order,
	 * n_params x n_params (entries of the fixed ones NAN) */
	double corr[IDENT_MAX_PARAMS * IDENT_MAX_PARAMS];
	struct pam_params fitted; /* the start with the estimates of the fit */
	double sigma_x_m, sigma_p_Pa; /* the weights used */
	size_t iterations, evaluations, refits;
	int status;               /* GSL's of the last fit (GSL_SUCCESS, GSL_ENOPROG, ...) */
	int lag;                  /* the measurement lag used [periods] */
	double chi2;              /* the weighted sum of squares at the optimum */
};

/* Sensor noise of a channel: the robust spread of the recording's second
 * differences (sigma = 1.4826 MAD / sqrt(6)). */
double ident_noise_sigma(const double *v, size_t n);
/* Replay with p and compare (measurement lag in periods): 0, or -1 with msg. */
int ident_residuals(const struct recin *rec, const struct pam_params *p, int lag,
		    struct ident_residuals *out, char *msg, size_t len);
/* Fit names[] from start. 0, -1 with msg (a failure), -2 with msg (bad
 * input: a name, a start value). */
int ident_fit(const struct recin *rec, const struct pam_params *start, const char *const *names,
	      size_t n, const struct ident_cfg *cfg, struct ident_result *out, char *msg,
	      size_t len);

#endif /* PAMSIM_IDENT_H */
