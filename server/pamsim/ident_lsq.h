/* ident_lsq.h - the weighted least squares of pamsim identify (ident.h):
 * the unknowns z_j = ln(theta_j / theta_j0), each theta held within its
 * bound, the residuals of a replay, their forward-difference Jacobian and
 * GSL's trust-region Levenberg-Marquardt over them. */
#ifndef PAMSIM_IDENT_LSQ_H
#define PAMSIM_IDENT_LSQ_H

#include <stdbool.h>
#include <stddef.h>

#include <gsl/gsl_matrix.h>
#include <gsl/gsl_vector.h>

#include "ident.h"
#include "pam_plant.h"
#include "recin.h"

/* a parameter's bound (pam_params_numeric's) */
struct ident_bound {
	double lo, hi;
	bool lo_open, hi_open;
};

/* one fit: the recording, the free parameters and the replay's buffers */
struct ident_lsq {
	const struct recin *rec;
	struct pam_params base;     /* the start with the fixed parameters */
	const char *name[IDENT_MAX_PARAMS];
	double start[IDENT_MAX_PARAMS];
	struct ident_bound bound[IDENT_MAX_PARAMS];
	size_t nfree;
	double wx, wp;              /* 1 / sigma */
	int lag;                    /* measurement lag [periods] */
	double *xs, *ps;            /* replayed x [m], p - p_A [Pa] */
	size_t evals;
	bool failed;                /* a parameter set or a step failed */
	char msg[240];
};

/* the bound of a numeric parameter; false if name is none */
bool ident_find_bound(const char *name, struct ident_bound *b);
/* v held within b (*at: it was beyond) */
double ident_clamp_bound(const struct ident_bound *b, double v, bool *at);
/* p's name = v: 0, or -1 with msg */
int ident_set_param(struct pam_params *p, const char *name, double v, char *msg, size_t len);

/* the weighted residuals at z (gsl_multifit_nlinear_fdf's f; user: the fit) */
int ident_lsq_residuals(const gsl_vector *z, void *user, gsl_vector *f);
/* their Jacobian by forward differences in z (... df) */
int ident_lsq_jacobian(const gsl_vector *z, void *user, gsl_matrix *J);
/* Levenberg-Marquardt from z (on return the optimum), at most cfg->max_iter
 * iterations added to *iters, GSL's status in *gsl_status: 0, or -1 with msg */
int ident_lsq_run(struct ident_lsq *c, const struct ident_cfg *cfg, gsl_vector *z, size_t *iters,
		  int *gsl_status, char *msg, size_t len);

#endif /* PAMSIM_IDENT_LSQ_H */
