/* fit.c - least-squares calibration of eq. (1)'s r, q (and alpha0) to a
 * measured force map (pam_fit.h), within the bounds pam_params_set()
 * accepts. T is linear in c = r p + q, so for a given alpha0 the best r, q
 * are a linear least-squares problem with box bounds, solved exactly (the
 * optimum is the free one, or on an edge or a corner of the box). alpha0
 * (when fitted) is the one nonlinear unknown: GSL's Levenberg-Marquardt
 * over it with r, q eliminated (variable projection), alpha0 mapped through
 * a logistic function onto (0, 54.7) deg where eq. (1) is defined. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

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
	double r_lo, r_hi, q_lo, q_hi; /* the parameters' bounds, SI */
	unsigned active;               /* PAM_FIT_* bits of the last inner solution */
};

/* the bounds of r and q: pam_params_set()'s own table */
static void param_bound(const char *name, double *lo, double *hi)
{
	struct pam_param_info pi;
	for (size_t i = 0; pam_params_numeric(i, &pi); i++) {
		if (strcmp(pi.name, name) == 0) {
			*lo = pi.lo, *hi = pi.hi;
			return;
		}
	}
	*lo = 0.0, *hi = HUGE_VAL;
}

/* Sums of the linear problem e_i = b_i - a_i r - c_i q (r in mm, q in
 * kN/m for conditioning): the normal equations' entries. */
struct lsq {
	double aa, ac, cc, ab, cb, bb;
};

static double lsq_cost(const struct lsq *l, double r, double q)
{
	return l->bb - 2.0 * (r * l->ab + q * l->cb) + r * r * l->aa + 2.0 * r * q * l->ac +
	       q * q * l->cc;
}

static double clampd(double v, double lo, double hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* The exact minimum of the box-bounded 2-variable problem: the free
 * optimum if inside, else the best of the four edges (each a clamped 1-D
 * optimum) -- a convex problem's minimum over a box lies on one of them. */
static void lsq_box(const struct lsq *l, double r_lo, double r_hi, double q_lo, double q_hi,
		    double *r_out, double *q_out, unsigned *active)
{
	const double det = l->aa * l->cc - l->ac * l->ac;
	if (det > 1e-12 * l->aa * l->cc) {
		const double r = (l->ab * l->cc - l->cb * l->ac) / det;
		const double q = (l->cb * l->aa - l->ab * l->ac) / det;
		if (r >= r_lo && r <= r_hi && q >= q_lo && q <= q_hi) {
			*r_out = r, *q_out = q, *active = 0;
			return;
		}
	}
	double best = HUGE_VAL;
	*r_out = r_lo, *q_out = q_lo, *active = PAM_FIT_R_AT_LOWER | PAM_FIT_Q_AT_LOWER;
	const double r_edge[2] = {r_lo, r_hi}, q_edge[2] = {q_lo, q_hi};
	for (int k = 0; k < 2; k++) {
		/* r fixed at a bound, q optimal */
		const double r = r_edge[k];
		const double q = l->cc > 0.0 ? clampd((l->cb - r * l->ac) / l->cc, q_lo, q_hi) : q_lo;
		const double cost = lsq_cost(l, r, q);
		if (cost < best) {
			best = cost, *r_out = r, *q_out = q;
			*active = (k ? PAM_FIT_R_AT_UPPER : PAM_FIT_R_AT_LOWER) |
				  (q == q_lo ? PAM_FIT_Q_AT_LOWER : q == q_hi ? PAM_FIT_Q_AT_UPPER : 0);
		}
	}
	for (int k = 0; k < 2; k++) {
		/* q fixed at a bound, r optimal */
		const double q = q_edge[k];
		const double r = l->aa > 0.0 ? clampd((l->ab - q * l->ac) / l->aa, r_lo, r_hi) : r_lo;
		const double cost = lsq_cost(l, r, q);
		if (cost < best) {
			best = cost, *r_out = r, *q_out = q;
			*active = (k ? PAM_FIT_Q_AT_UPPER : PAM_FIT_Q_AT_LOWER) |
				  (r == r_lo ? PAM_FIT_R_AT_LOWER : r == r_hi ? PAM_FIT_R_AT_UPPER : 0);
		}
	}
}

/* The best r, q within their bounds for the muscle's alpha0. */
static void best_rq(struct fit_data *d, struct pam_muscle *mu)
{
	struct lsq l = {0};
	for (size_t i = 0; i < d->n; i++) {
		struct pam_force_terms ft;
		pam_force_terms_at(mu, d->pts[i].x_m, &ft);
		const double p = d->pts[i].p_abs_Pa;
		/* T = P dp - R (r p + q): e = T - F = b - a r - c q */
		const double b = ft.pressure_m2 * (p - d->p_atm_Pa) - d->pts[i].force_N;
		const double a = ft.rigidity_m * p * 1e-3; /* per mm of r */
		const double c = ft.rigidity_m * 1e3;      /* per kN/m of q */
		l.aa += a * a, l.ac += a * c, l.cc += c * c;
		l.ab += a * b, l.cb += c * b, l.bb += b * b;
	}
	double r_mm, q_kN;
	lsq_box(&l, d->r_lo * 1e3, d->r_hi * 1e3, d->q_lo * 1e-3, d->q_hi * 1e-3, &r_mm, &q_kN,
		&d->active);
	mu->r_m = r_mm * 1e-3;
	mu->q_N_per_m = q_kN * 1e3;
}

static double alpha_from_z(double z)
{
	return ALPHA_MAX_RAD / (1.0 + exp(-z));
}

static double z_from_alpha(double a)
{
	return log(a / (ALPHA_MAX_RAD - a));
}

static void unpack(struct fit_data *d, const gsl_vector *th, struct pam_muscle *mu)
{
	*mu = d->mu;
	if (d->fit_alpha0)
		mu->alpha0_rad = alpha_from_z(gsl_vector_get(th, 0));
	best_rq(d, mu);
}

static int residuals(const gsl_vector *th, void *user, gsl_vector *f)
{
	struct fit_data *d = user;
	struct pam_muscle mu;

	unpack(d, th, &mu);
	for (size_t i = 0; i < d->n; i++) {
		const double T = pam_force(&mu, d->pts[i].x_m, d->pts[i].p_abs_Pa, d->p_atm_Pa);
		gsl_vector_set(f, i, T - d->pts[i].force_N);
	}
	return GSL_SUCCESS;
}

static int check_points(const struct pam_muscle *start, const struct pam_fit_point *pts,
			size_t n, size_t np, struct pam_error *err)
{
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
	return PAM_OK;
}

/* alpha0 by Levenberg-Marquardt on z (r and q solved inside the residuals) */
static int fit_alpha0_lm(struct fit_data *d, const struct pam_muscle *start, size_t n,
			 struct pam_muscle *mu, size_t *iterations, struct pam_error *err)
{
	int rc = PAM_OK;
	int info = 0;
	gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
	fp.trs = gsl_multifit_nlinear_trs_lm;
	gsl_multifit_nlinear_workspace *w =
		gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, n, 1);
	gsl_vector *th = gsl_vector_alloc(1);
	if (w == NULL || th == NULL) {
		rc = pam_set_error(err, PAM_ERR_NOMEM, "fit: out of memory");
		goto out_free;
	}
	gsl_vector_set(th, 0, z_from_alpha(start->alpha0_rad));
	gsl_multifit_nlinear_fdf fdf = {
		.f = residuals, .df = NULL, .fvv = NULL, .n = n, .p = 1, .params = d};
	int status = gsl_multifit_nlinear_init(th, &fdf, w);
	if (status == GSL_SUCCESS)
		status = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
	if (status != GSL_SUCCESS) {
		rc = pam_set_error(err, PAM_ERR_SOLVER, "fit: Levenberg-Marquardt failed: %s",
			     gsl_strerror(status));
		goto out_free;
	}
	unpack(d, w->x, mu);
	*iterations = gsl_multifit_nlinear_niter(w);
out_free:
	if (th)
		gsl_vector_free(th);
	if (w)
		gsl_multifit_nlinear_free(w);
	return rc;
}

static void write_result(const struct pam_muscle *mu, double p_atm_Pa,
			 const struct pam_fit_point *pts, size_t n, const struct fit_data *d,
			 size_t iterations, bool fit_alpha0, struct pam_fit_result *out)
{
	double sum2 = 0.0, maxr = 0.0;
	for (size_t i = 0; i < n; i++) {
		const double r = pam_force(mu, pts[i].x_m, pts[i].p_abs_Pa, p_atm_Pa) - pts[i].force_N;
		sum2 += r * r;
		if (fabs(r) > maxr)
			maxr = fabs(r);
	}
	out->r_m = mu->r_m;
	out->q_N_per_m = mu->q_N_per_m;
	out->alpha0_rad = mu->alpha0_rad;
	out->rms_N = sqrt(sum2 / (double)n);
	out->max_residual_N = maxr;
	out->points = n;
	out->iterations = iterations;
	out->fitted_alpha0 = fit_alpha0;
	out->active_bounds = d->active;
}

int pam_fit_force_map(const struct pam_muscle *start, double p_atm_Pa,
		      const struct pam_fit_point *pts, size_t n, bool fit_alpha0,
		      struct pam_fit_result *out, struct pam_error *err)
{
	const size_t np = fit_alpha0 ? 3 : 2;
	struct fit_data d = {*start, p_atm_Pa, pts, n, fit_alpha0, 0, 0, 0, 0, 0};

	int rc = check_points(start, pts, n, np, err);
	if (rc != PAM_OK)
		return rc;
	param_bound("r", &d.r_lo, &d.r_hi);
	param_bound("q", &d.q_lo, &d.q_hi);

	struct pam_muscle mu;
	size_t iterations = 0;
	if (fit_alpha0) {
		rc = fit_alpha0_lm(&d, start, n, &mu, &iterations, err);
		if (rc != PAM_OK)
			return rc;
	} else {
		mu = *start;
		best_rq(&d, &mu);
	}
	write_result(&mu, p_atm_Pa, pts, n, &d, iterations, fit_alpha0, out);
	return PAM_OK;
}
