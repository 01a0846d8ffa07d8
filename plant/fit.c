/* fit.c - least-squares calibration of eq. (1)'s r, q (and alpha0) to a
 * measured force map with GSL's Levenberg-Marquardt (pam_fit.h). The
 * unknowns are scaled to order one (r in mm, q in kN/m) and alpha0 is
 * mapped through a logistic function onto (0, 54.7) deg, so the solver can
 * never leave the range where eq. (1) is defined. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "pam_fit.h"
#include "pam_model.h"

#define ALPHA_MAX_RAD (54.7 * M_PI / 180.0)


struct fit_data {
	struct pam_muscle mu;
	double p_atm_Pa;
	const struct pam_fit_point *pts;
	size_t n;
	bool fit_alpha0;
};

static double alpha_from_z(double z)
{
	return ALPHA_MAX_RAD / (1.0 + exp(-z));
}

static double z_from_alpha(double a)
{
	return log(a / (ALPHA_MAX_RAD - a));
}

static void unpack(const struct fit_data *d, const gsl_vector *th, struct pam_muscle *mu)
{
	*mu = d->mu;
	mu->r_m = gsl_vector_get(th, 0) * 1e-3;
	mu->q_N_per_m = gsl_vector_get(th, 1) * 1e3;
	if (d->fit_alpha0)
		mu->alpha0_rad = alpha_from_z(gsl_vector_get(th, 2));
}

static int residuals(const gsl_vector *th, void *user, gsl_vector *f)
{
	const struct fit_data *d = user;
	struct pam_muscle mu;

	unpack(d, th, &mu);
	for (size_t i = 0; i < d->n; i++) {
		const double T = pam_force(&mu, d->pts[i].x_m, d->pts[i].p_abs_Pa, d->p_atm_Pa);
		gsl_vector_set(f, i, T - d->pts[i].force_N);
	}
	return GSL_SUCCESS;
}

int pam_fit_force_map(const struct pam_muscle *start, double p_atm_Pa,
		      const struct pam_fit_point *pts, size_t n, bool fit_alpha0,
		      struct pam_fit_result *out, struct pam_error *err)
{
	const size_t np = fit_alpha0 ? 3 : 2;
	struct fit_data d = {*start, p_atm_Pa, pts, n, fit_alpha0};
	int rc = PAM_OK;
	int info = 0;

	if (n < np + 1)
		return pam_set_error(err, PAM_ERR_INPUT, "fit: %zu points: need at least %zu", n,
			       np + 1);
	for (size_t i = 0; i < n; i++) {
		const double xmax = start->max_contraction * start->L0_m;
		if (!(pts[i].x_m >= 0.0 && pts[i].x_m <= xmax))
			return pam_set_error(err, PAM_ERR_INPUT,
				       "fit point %zu: contraction %g m outside [0, %g] m", i + 1,
				       pts[i].x_m, xmax);
	}

	gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
	fp.trs = gsl_multifit_nlinear_trs_lm;
	gsl_multifit_nlinear_workspace *w =
		gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, n, np);
	gsl_vector *th = gsl_vector_alloc(np);
	if (w == NULL || th == NULL) {
		rc = pam_set_error(err, PAM_ERR_NOMEM, "fit: out of memory");
		goto out_free;
	}
	gsl_vector_set(th, 0, start->r_m * 1e3);
	gsl_vector_set(th, 1, start->q_N_per_m * 1e-3);
	if (fit_alpha0)
		gsl_vector_set(th, 2, z_from_alpha(start->alpha0_rad));

	gsl_multifit_nlinear_fdf fdf = {
		.f = residuals, .df = NULL, .fvv = NULL, .n = n, .p = np, .params = &d};
	int status = gsl_multifit_nlinear_init(th, &fdf, w);
	if (status == GSL_SUCCESS)
		status = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
	if (status != GSL_SUCCESS) {
		rc = pam_set_error(err, PAM_ERR_SOLVER, "fit: Levenberg-Marquardt failed: %s",
			     gsl_strerror(status));
		goto out_free;
	}

	struct pam_muscle mu;
	unpack(&d, w->x, &mu);
	const gsl_vector *f = gsl_multifit_nlinear_residual(w);
	double sum2 = 0.0, maxr = 0.0;
	for (size_t i = 0; i < n; i++) {
		const double r = gsl_vector_get(f, i);
		sum2 += r * r;
		if (fabs(r) > maxr)
			maxr = fabs(r);
	}
	out->r_m = mu.r_m;
	out->q_N_per_m = mu.q_N_per_m;
	out->alpha0_rad = mu.alpha0_rad;
	out->rms_N = sqrt(sum2 / (double)n);
	out->max_residual_N = maxr;
	out->points = n;
	out->iterations = gsl_multifit_nlinear_niter(w);
	out->fitted_alpha0 = fit_alpha0;

out_free:
	if (th)
		gsl_vector_free(th);
	if (w)
		gsl_multifit_nlinear_free(w);
	return rc;
}
