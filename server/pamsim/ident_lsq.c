/* ident_lsq.c - the weighted least squares of pamsim identify (ident_lsq.h).
 *
 * The fitted unknowns are z_j = ln(theta_j / theta_j0): every parameter
 * the plant's dynamics depend on is positive, the log makes the unknowns
 * of one scale (a relative change) whatever their units, and the standard
 * error of theta_j is theta_j sd(z_j) to first order. A value beyond a
 * parameter's upper bound (pam_params_numeric's) is held on it.
 *
 * Residuals, row k = 1 .. n-1 of the recording (row 0 is the start):
 *   (x_sim,k - x_k) / sigma_x   and   (p_sim,k - p_k) / sigma_p,
 * 0 in rows not compared (ident_row_used). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "ident_lsq.h"
#include "ident_replay.h"

#define FD_STEP 1e-6             /* forward difference in z (relative in theta) */

bool ident_find_bound(const char *name, struct ident_bound *b)
{
	struct pam_param_info pi;
	for (size_t i = 0; pam_params_numeric(i, &pi); i++) {
		if (strcmp(pi.name, name) == 0) {
			*b = (struct ident_bound){pi.lo, pi.hi, pi.lo_open, pi.hi_open};
			return true;
		}
	}
	return false;
}

double ident_clamp_bound(const struct ident_bound *b, double v, bool *at)
{
	const double lo = b->lo_open ? b->lo + fabs(b->lo) * 1e-12 + 1e-300 : b->lo;
	const double hi = b->hi_open ? b->hi - fabs(b->hi) * 1e-12 : b->hi;
	*at = false;
	if (v < lo)
		*at = true, v = lo;
	if (v > hi)
		*at = true, v = hi;
	return v;
}

int ident_set_param(struct pam_params *p, const char *name, double v, char *msg, size_t len)
{
	char text[40];
	struct pam_error err = {0};
	snprintf(text, sizeof text, "%.17g", v);
	if (pam_params_set(p, name, text, &err) != PAM_OK) {
		snprintf(msg, len, "%s", err.msg);
		return -1;
	}
	return 0;
}

/* the params of z (NULL: the start) */
static int params_of(struct ident_lsq *c, const gsl_vector *z, struct pam_params *out)
{
	*out = c->base;
	for (size_t j = 0; j < c->nfree && z != NULL; j++) {
		bool at;
		const double v = ident_clamp_bound(&c->bound[j], c->start[j] * exp(gsl_vector_get(z, j)), &at);
		if (ident_set_param(out, c->name[j], v, c->msg, sizeof c->msg) != 0)
			return -1;
	}
	return 0;
}

int ident_lsq_residuals(const gsl_vector *z, void *user, gsl_vector *f)
{
	struct ident_lsq *c = user;
	struct pam_params p;
	bool step_failed;
	c->evals++;
	if (params_of(c, z, &p) != 0 ||
	    !ident_replay(c->rec, &p, 1.0 / c->wx, 1.0 / c->wp, c->xs, c->ps, &step_failed, c->msg,
			  sizeof c->msg)) {
		c->failed = true;
		return GSL_EDOM;
	}
	const struct recin *r = c->rec;
	for (size_t i = 1; i < r->n; i++) {
		const bool use = ident_row_used(r, i, c->lag);
		const size_t k = use ? i - (size_t)c->lag : i;
		gsl_vector_set(f, 2 * (i - 1), use ? (c->xs[k] - r->x_m[i]) * c->wx : 0.0);
		gsl_vector_set(f, 2 * (i - 1) + 1, use ? (c->ps[k] - r->p_gauge_Pa[i]) * c->wp : 0.0);
	}
	return GSL_SUCCESS;
}

int ident_lsq_jacobian(const gsl_vector *z, void *user, gsl_matrix *J)
{
	struct ident_lsq *c = user;
	const size_t m = J->size1;
	gsl_vector *f0 = gsl_vector_alloc(m), *f1 = gsl_vector_alloc(m), *zz = gsl_vector_alloc(z->size);
	int rc = GSL_ENOMEM;
	if (f0 == NULL || f1 == NULL || zz == NULL)
		goto out;
	rc = ident_lsq_residuals(z, c, f0);
	for (size_t j = 0; rc == GSL_SUCCESS && j < z->size; j++) {
		gsl_vector_memcpy(zz, z);
		gsl_vector_set(zz, j, gsl_vector_get(z, j) + FD_STEP);
		rc = ident_lsq_residuals(zz, c, f1);
		for (size_t i = 0; rc == GSL_SUCCESS && i < m; i++)
			gsl_matrix_set(J, i, j, (gsl_vector_get(f1, i) - gsl_vector_get(f0, i)) / FD_STEP);
	}
out:
	gsl_vector_free(f0);
	gsl_vector_free(f1);
	gsl_vector_free(zz);
	return rc;
}

int ident_lsq_run(struct ident_lsq *c, const struct ident_cfg *cfg, gsl_vector *z, size_t *iters,
		  int *gsl_status, char *msg, size_t len)
{
	const size_t m = 2 * (c->rec->n - 1);
	gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
	fp.trs = gsl_multifit_nlinear_trs_lm;
	gsl_multifit_nlinear_workspace *w =
		gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, m, c->nfree);
	if (w == NULL) {
		snprintf(msg, len, "out of memory (%zu residuals x %zu parameters)", m, c->nfree);
		return -1;
	}
	gsl_multifit_nlinear_fdf fdf = {.f = ident_lsq_residuals, .df = ident_lsq_jacobian,
					.fvv = NULL, .n = m, .p = c->nfree, .params = c};
	int info = 0;
	int status = gsl_multifit_nlinear_init(z, &fdf, w);
	if (status == GSL_SUCCESS)
		status = gsl_multifit_nlinear_driver((size_t)cfg->max_iter, 1e-8, 1e-10, 0.0, NULL,
						     NULL, &info, w);
	*gsl_status = status;
	int rc = 0;
	if (c->failed && status != GSL_SUCCESS) {
		snprintf(msg, len, "the fit failed: %s", c->msg);
		rc = -1;
	} else if (status != GSL_SUCCESS && status != GSL_ENOPROG && status != GSL_EMAXITER) {
		snprintf(msg, len, "the fit failed: %s", gsl_strerror(status));
		rc = -1;
	} else {
		gsl_vector_memcpy(z, w->x);
		*iters += gsl_multifit_nlinear_niter(w);
	}
	gsl_multifit_nlinear_free(w);
	c->failed = false;
	return rc;
}
