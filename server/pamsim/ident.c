/* ident.c - parameter identification by replay (ident.h).
 *
 * The fitted unknowns are z_j = ln(theta_j / theta_j0): every parameter
 * the plant's dynamics depend on is positive, the log makes the unknowns
 * of one scale (a relative change) whatever their units, and the standard
 * error of theta_j is theta_j sd(z_j) to first order. A value beyond a
 * parameter's upper bound (pam_params_numeric's) is held on it.
 *
 * Residuals, row k = 1 .. n-1 of the recording (row 0 is the start):
 *   (x_sim,k - x_k) / sigma_x   and   (p_sim,k - p_k) / sigma_p,
 * 0 in rows with a sensor bias or a stuck sensor (their reading is not the
 * plant's). x_sim, p_sim: pam_plant_step over t_k - t_{k-1} with row k's
 * applied inputs (a row carries the inputs of the period that ended at its
 * t_s, idl/pamhil_recording.c), exactly what pamhild stepped.
 *
 * At the optimum: s^2 = chi^2 / (m - q) and Cov(z) = s^2 (J^T J)^-1, from
 * the SVD of J with its columns scaled to unit norm, C = J D^-1:
 * Cov(z) = s^2 D^-1 V S^-2 V^T D^-1.
 * A parameter is not identifiable when its column is zero (the recording
 * does not excite it), when C is near rank-deficient (s_min / s_max below
 * min_sv_ratio: the parameter with the largest share of the last singular
 * vector): then it is fixed at its start value and the others refitted,
 * one at a time. It is not identifiable either when its relative standard
 * error exceeds max_rel_stderr or when its correlation with another exceeds
 * max_abs_corr (the one of the pair known the worse); it stays in the fit,
 * so that the others' standard errors carry its uncertainty. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "ident.h"

#define FD_STEP 1e-6             /* forward difference in z (relative in theta) */
#define SIGMA_X_FLOOR_M 1e-7
#define SIGMA_P_FLOOR_PA 1.0
#define SENSOR_FAULTS ((1u << 2) | (1u << 3)) /* FAULT_SENSOR_BIAS, FAULT_SENSOR_STUCK */

void ident_cfg_default(struct ident_cfg *c)
{
	c->sigma_x_m = 0.0;
	c->sigma_p_Pa = 0.0;
	c->max_rel_stderr = 0.02;
	c->max_abs_corr = 0.999;
	c->min_sv_ratio = 1e-3;
	c->max_iter = 100;
	c->lag = 0;
}

static int cmp_double(const void *a, const void *b)
{
	const double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

double ident_noise_sigma(const double *v, size_t n)
{
	if (n < 3)
		return 0.0;
	double *d = malloc((n - 2) * sizeof *d);
	if (d == NULL)
		return 0.0;
	for (size_t i = 1; i + 1 < n; i++)
		d[i - 1] = fabs(v[i + 1] - 2.0 * v[i] + v[i - 1]);
	qsort(d, n - 2, sizeof *d, cmp_double);
	const double mad = d[(n - 2) / 2];
	free(d);
	return 1.4826 * mad / sqrt(6.0);
}

/* ---- the replay ---- */

struct bound {
	double lo, hi;
	bool lo_open, hi_open;
};

struct fit_ctx {
	const struct recin *rec;
	struct pam_params base;     /* the start with the fixed parameters */
	const char *name[IDENT_MAX_PARAMS];
	double start[IDENT_MAX_PARAMS];
	struct bound bound[IDENT_MAX_PARAMS];
	size_t nfree;
	double wx, wp;              /* 1 / sigma */
	int lag;                    /* measurement lag [periods] */
	double *xs, *ps;            /* replayed x [m], p - p_A [Pa] */
	size_t evals;
	bool failed;                /* a parameter set or a step failed */
	char msg[240];
};

static bool find_bound(const char *name, struct bound *b)
{
	struct pam_param_info pi;
	for (size_t i = 0; pam_params_numeric(i, &pi); i++) {
		if (strcmp(pi.name, name) == 0) {
			*b = (struct bound){pi.lo, pi.hi, pi.lo_open, pi.hi_open};
			return true;
		}
	}
	return false;
}

static double clamp_bound(const struct bound *b, double v, bool *at)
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

static int set_param(struct pam_params *p, const char *name, double v, char *msg, size_t len)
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
static int params_of(struct fit_ctx *c, const gsl_vector *z, struct pam_params *out)
{
	*out = c->base;
	for (size_t j = 0; j < c->nfree && z != NULL; j++) {
		bool at;
		const double v = clamp_bound(&c->bound[j], c->start[j] * exp(gsl_vector_get(z, j)), &at);
		if (set_param(out, c->name[j], v, c->msg, sizeof c->msg) != 0)
			return -1;
	}
	return 0;
}

/* The recording's first state, in the plant's terms: a contraction within
 * three sigma of the lower stop at rest is the stop (as pamhild starts). */
static void start_state(const struct recin *r, const struct pam_params *p, double sigma_x,
			double sigma_p, struct pam_state *s)
{
	const double xmax = p->muscle.max_contraction * p->muscle.L0_m;
	const double pA = p->pneu.p_atm_Pa;
	s->t_s = r->t_s[0];
	s->x_m = r->x_m[0];
	s->v_m_s = r->v_m_s[0];
	s->p_Pa = pA + r->p_gauge_Pa[0];
	s->contact = PAM_CONTACT_NONE;
	if (s->x_m <= 3.0 * sigma_x && fabs(s->v_m_s) < 1e-3) {
		s->x_m = 0.0, s->v_m_s = 0.0, s->contact = PAM_CONTACT_LOWER;
		if (fabs(r->p_gauge_Pa[0]) <= 3.0 * sigma_p)
			s->p_Pa = pA;
	} else if (s->x_m >= xmax - 3.0 * sigma_x && fabs(s->v_m_s) < 1e-3) {
		s->x_m = xmax, s->v_m_s = 0.0, s->contact = PAM_CONTACT_UPPER;
	}
	if (s->x_m < 0.0)
		s->x_m = 0.0;
	if (s->x_m > xmax)
		s->x_m = xmax;
	if (!(s->p_Pa > 0.01 * pA))
		s->p_Pa = 0.01 * pA;
}

/* Replay rec with p into xs, ps (gauge); false with msg when the plant
 * could not be made; a failed step holds the last state for the rest. */
static bool replay(const struct recin *r, const struct pam_params *p, double sigma_x,
		   double sigma_p, double *xs, double *ps, bool *step_failed, char *msg, size_t len)
{
	struct pam_plant *pl = NULL;
	struct pam_error err = {0};
	*step_failed = false;
	if (pam_plant_create(p, NULL, &pl, &err) != PAM_OK) {
		snprintf(msg, len, "plant: %s", err.msg);
		return false;
	}
	struct pam_state s0;
	start_state(r, p, sigma_x, sigma_p, &s0);
	if (pam_plant_reset(pl, &s0, &err) != PAM_OK) {
		snprintf(msg, len, "the recording's first state: %s", err.msg);
		pam_plant_destroy(pl);
		return false;
	}
	const double pA = p->pneu.p_atm_Pa;
	xs[0] = s0.x_m;
	ps[0] = s0.p_Pa - pA;
	for (size_t i = 1; i < r->n; i++) {
		if (!*step_failed) {
			struct pam_inputs in;
			pam_inputs_default(p, &in);
			in.valve = (enum pam_valve_mode)r->valve_mode[i];
			in.valve_u = in.valve == PAM_VALVE_PROPORTIONAL ? r->valve_u[i] : 0.0;
			in.load_kg = r->load_kg[i];
			in.operator_force_N = r->operator_force_N[i];
			in.damper_engaged = r->damper[i];
			if (pam_plant_step(pl, &in, r->t_s[i] - r->t_s[i - 1], &err) != PAM_OK) {
				*step_failed = true;
				snprintf(msg, len, "replay row %zu: %s", i + 1, err.msg);
			}
		}
		const struct pam_state *st = pam_plant_state(pl);
		xs[i] = st->x_m;
		ps[i] = st->p_Pa - pA;
	}
	pam_plant_destroy(pl);
	return true;
}

static bool row_used(const struct recin *r, size_t i, int lag)
{
	return i > (size_t)lag && (r->faults[i] & SENSOR_FAULTS) == 0;
}

static int residual_f(const gsl_vector *z, void *user, gsl_vector *f)
{
	struct fit_ctx *c = user;
	struct pam_params p;
	bool step_failed;
	c->evals++;
	if (params_of(c, z, &p) != 0 ||
	    !replay(c->rec, &p, 1.0 / c->wx, 1.0 / c->wp, c->xs, c->ps, &step_failed, c->msg,
		    sizeof c->msg)) {
		c->failed = true;
		return GSL_EDOM;
	}
	const struct recin *r = c->rec;
	for (size_t i = 1; i < r->n; i++) {
		const bool use = row_used(r, i, c->lag);
		const size_t k = use ? i - (size_t)c->lag : i;
		gsl_vector_set(f, 2 * (i - 1), use ? (c->xs[k] - r->x_m[i]) * c->wx : 0.0);
		gsl_vector_set(f, 2 * (i - 1) + 1, use ? (c->ps[k] - r->p_gauge_Pa[i]) * c->wp : 0.0);
	}
	return GSL_SUCCESS;
}

static int jacobian_fd(const gsl_vector *z, void *user, gsl_matrix *J)
{
	struct fit_ctx *c = user;
	const size_t m = J->size1;
	gsl_vector *f0 = gsl_vector_alloc(m), *f1 = gsl_vector_alloc(m), *zz = gsl_vector_alloc(z->size);
	int rc = GSL_ENOMEM;
	if (f0 == NULL || f1 == NULL || zz == NULL)
		goto out;
	rc = residual_f(z, c, f0);
	for (size_t j = 0; rc == GSL_SUCCESS && j < z->size; j++) {
		gsl_vector_memcpy(zz, z);
		gsl_vector_set(zz, j, gsl_vector_get(z, j) + FD_STEP);
		rc = residual_f(zz, c, f1);
		for (size_t i = 0; rc == GSL_SUCCESS && i < m; i++)
			gsl_matrix_set(J, i, j, (gsl_vector_get(f1, i) - gsl_vector_get(f0, i)) / FD_STEP);
	}
out:
	gsl_vector_free(f0);
	gsl_vector_free(f1);
	gsl_vector_free(zz);
	return rc;
}

/* ---- residual statistics ---- */

static double p99(double *a, size_t n)
{
	if (n == 0)
		return NAN;
	qsort(a, n, sizeof *a, cmp_double);
	size_t k = (size_t)ceil(0.99 * (double)n);
	return a[k > 0 ? k - 1 : 0];
}

static int stats(const struct recin *r, const double *xs, const double *ps, int lag,
		 struct ident_residuals *out)
{
	double *ax = malloc(r->n * sizeof *ax), *ap = malloc(r->n * sizeof *ap);
	if (ax == NULL || ap == NULL) {
		free(ax);
		free(ap);
		return -1;
	}
	size_t k = 0;
	double sx = 0.0, sp = 0.0;
	for (size_t i = 1; i < r->n; i++) {
		if (!row_used(r, i, lag))
			continue;
		const size_t j = i - (size_t)lag;
		const double ex = xs[j] - r->x_m[i], ep = ps[j] - r->p_gauge_Pa[i];
		sx += ex * ex, sp += ep * ep;
		ax[k] = fabs(ex), ap[k] = fabs(ep);
		k++;
	}
	out->n = k;
	out->rms_x_m = k ? sqrt(sx / (double)k) : NAN;
	out->rms_p_Pa = k ? sqrt(sp / (double)k) : NAN;
	out->p99_x_m = p99(ax, k);
	out->p99_p_Pa = p99(ap, k);
	free(ax);
	free(ap);
	return 0;
}

int ident_residuals(const struct recin *rec, const struct pam_params *p, int lag,
		    struct ident_residuals *out, char *msg, size_t len)
{
	double *xs = malloc(rec->n * sizeof *xs), *ps = malloc(rec->n * sizeof *ps);
	int rc = -1;
	memset(out, 0, sizeof *out);
	if (xs == NULL || ps == NULL) {
		snprintf(msg, len, "out of memory");
		goto out;
	}
	const double sx = fmax(ident_noise_sigma(rec->x_m, rec->n), SIGMA_X_FLOOR_M);
	const double sp = fmax(ident_noise_sigma(rec->p_gauge_Pa, rec->n), SIGMA_P_FLOOR_PA);
	if (!replay(rec, p, sx, sp, xs, ps, &out->replay_failed, msg, len))
		goto out;
	if (stats(rec, xs, ps, lag, out) != 0) {
		snprintf(msg, len, "out of memory");
		goto out;
	}
	rc = 0;
out:
	free(xs);
	free(ps);
	return rc;
}

/* ---- the fit and its analysis ---- */

static int run_lm(struct fit_ctx *c, const struct ident_cfg *cfg, gsl_vector *z, size_t *iters,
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
	gsl_multifit_nlinear_fdf fdf = {.f = residual_f, .df = jacobian_fd, .fvv = NULL,
					.n = m, .p = c->nfree, .params = c};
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

struct analysis {
	double cov[IDENT_MAX_PARAMS][IDENT_MAX_PARAMS]; /* of z */
	int drop;       /* the free index to fix, -1 if none */
	double chi2;
	char why[160];
};

/* J at z, scaled SVD, covariance, the worst offender */
static int analyse(struct fit_ctx *c, const struct ident_cfg *cfg, const gsl_vector *z,
		   struct analysis *a, char *msg, size_t len)
{
	const size_t m = 2 * (c->rec->n - 1), q = c->nfree;
	gsl_matrix *J = gsl_matrix_alloc(m, q), *V = gsl_matrix_alloc(q, q);
	gsl_vector *f = gsl_vector_alloc(m), *S = gsl_vector_alloc(q), *work = gsl_vector_alloc(q);
	double norm[IDENT_MAX_PARAMS];
	int rc = -1;
	a->drop = -1;
	a->why[0] = '\0';
	if (J == NULL || V == NULL || f == NULL || S == NULL || work == NULL) {
		snprintf(msg, len, "out of memory");
		goto out;
	}
	if (jacobian_fd(z, c, J) != GSL_SUCCESS || residual_f(z, c, f) != GSL_SUCCESS) {
		snprintf(msg, len, "the Jacobian at the optimum: %s", c->msg);
		goto out;
	}
	double chi2;
	gsl_blas_ddot(f, f, &chi2);
	a->chi2 = chi2;
	size_t used = 0;
	for (size_t i = 1; i < c->rec->n; i++)
		used += row_used(c->rec, i, c->lag) ? 2 : 0;
	const double s2 = used > q ? chi2 / (double)(used - q) : NAN;

	double max_norm = 0.0;
	for (size_t j = 0; j < q; j++) {
		gsl_vector_view col = gsl_matrix_column(J, j);
		norm[j] = gsl_blas_dnrm2(&col.vector);
		max_norm = fmax(max_norm, norm[j]);
	}
	for (size_t j = 0; j < q; j++) {
		if (!(norm[j] > 1e-9 * max_norm) || norm[j] == 0.0) {
			a->drop = (int)j;
			snprintf(a->why, sizeof a->why,
				 "the recording does not excite it (no effect on x or p)");
			rc = 0;
			goto out;
		}
	}
	for (size_t j = 0; j < q; j++) {
		gsl_vector_view col = gsl_matrix_column(J, j);
		gsl_vector_scale(&col.vector, 1.0 / norm[j]);
	}
	int st = gsl_linalg_SV_decomp(J, V, S, work);
	if (st != GSL_SUCCESS) {
		snprintf(msg, len, "SVD of the Jacobian: %s", gsl_strerror(st));
		goto out;
	}
	const double smax = gsl_vector_get(S, 0), smin = gsl_vector_get(S, q - 1);
	for (size_t j = 0; j < q; j++)
		for (size_t k = 0; k < q; k++) {
			double sum = 0.0;
			for (size_t l = 0; l < q; l++) {
				const double sl = gsl_vector_get(S, l);
				sum += gsl_matrix_get(V, j, l) * gsl_matrix_get(V, k, l) / (sl * sl);
			}
			a->cov[j][k] = s2 * sum / (norm[j] * norm[k]);
		}
	rc = 0;
	if (q > 1 && !(smin > cfg->min_sv_ratio * smax)) {
		size_t worst = 0;
		for (size_t j = 1; j < q; j++)
			if (fabs(gsl_matrix_get(V, j, q - 1)) > fabs(gsl_matrix_get(V, worst, q - 1)))
				worst = j;
		char with[100] = "";
		size_t used_w = 0;
		for (size_t j = 0; j < q; j++)
			if (j != worst && fabs(gsl_matrix_get(V, j, q - 1)) > 0.1 && used_w < sizeof with)
				used_w += (size_t)snprintf(with + used_w, sizeof with - used_w, "%s%s",
							   used_w ? ", " : "", c->name[j]);
		a->drop = (int)worst;
		snprintf(a->why, sizeof a->why,
			 "not separable from %s (scaled Jacobian s_min/s_max = %.2g)",
			 used_w ? with : "the others", smin / smax);
		goto out;
	}
out:
	gsl_matrix_free(J);
	gsl_matrix_free(V);
	gsl_vector_free(f);
	gsl_vector_free(S);
	gsl_vector_free(work);
	return rc;
}

/* The estimates the recording leaves imprecise: a relative standard error
 * beyond the bound, or of a pair correlated beyond the bound the one known
 * the worse. They stay in the fit (so that the others' standard errors
 * carry their uncertainty) but are not identifiable. */
static void mark_imprecise(const struct fit_ctx *c, const struct ident_cfg *cfg,
			   const struct analysis *a, const size_t *free_idx, struct ident_result *out)
{
	const size_t q = c->nfree;
	for (size_t j = 0; j < q; j++) {
		struct ident_param *ip = &out->param[free_idx[j]];
		const double rel = sqrt(a->cov[j][j]);
		if (!(rel <= cfg->max_rel_stderr)) {
			ip->identifiable = false;
			snprintf(ip->why, sizeof ip->why, "relative standard error %.3g > %.3g", rel,
				 cfg->max_rel_stderr);
		}
	}
	for (size_t j = 0; j < q; j++)
		for (size_t k = j + 1; k < q; k++) {
			const double r = a->cov[j][k] / sqrt(a->cov[j][j] * a->cov[k][k]);
			if (!(fabs(r) > cfg->max_abs_corr))
				continue;
			const size_t d = a->cov[j][j] >= a->cov[k][k] ? j : k;
			struct ident_param *ip = &out->param[free_idx[d]];
			if (ip->identifiable) {
				ip->identifiable = false;
				snprintf(ip->why, sizeof ip->why, "correlated with %s (%.4f)",
					 c->name[d == j ? k : j], r);
			}
		}
}

/* A weakly determined parameter can take one long step early, while the
 * others are still far from their values, into a region where its effect
 * vanishes in the fit's log coordinate (towards 0) or onto a bound, and stay
 * there: then it is started again from its start value, once, with the
 * others where they got to. */
#define WANDER_FACTOR 10.0

static bool wandered(const struct ident_param *ip, double z)
{
	return ip->at_bound || fabs(z) > log(WANDER_FACTOR);
}

static int setup(struct fit_ctx *c, const struct recin *rec, const struct pam_params *start,
		 const char *const *names, size_t n, struct ident_result *out, char *msg, size_t len)
{
	memset(c, 0, sizeof *c);
	c->rec = rec;
	c->base = *start;
	if (n == 0 || n > IDENT_MAX_PARAMS) {
		snprintf(msg, len, "--params: %zu names: give 1 to %d", n, IDENT_MAX_PARAMS);
		return -2;
	}
	for (size_t j = 0; j < n; j++) {
		struct pam_error err = {0};
		struct ident_param *ip = &out->param[j];
		ip->name = names[j];
		for (size_t k = 0; k < j; k++)
			if (strcmp(names[k], names[j]) == 0) {
				snprintf(msg, len, "--params: '%s' is named twice", names[j]);
				return -2;
			}
		struct bound b;
		if (!find_bound(names[j], &b) || pam_params_get(start, names[j], &ip->start, &err) != 0) {
			snprintf(msg, len, "--params: '%s' is not a numeric parameter (pamsim params "
				 "lists them)", names[j]);
			return -2;
		}
		if (!(ip->start > 0.0)) {
			snprintf(msg, len, "--params: %s starts at %g: a fitted parameter must start > 0 "
				 "(set its start with --fixed %s=V and fit it)", names[j], ip->start,
				 names[j]);
			return -2;
		}
		ip->value = ip->start;
		ip->stderr_value = NAN;
		ip->identifiable = true;
	}
	out->n_params = n;
	return 0;
}

static int fit_at_lag(const struct recin *rec, const struct pam_params *start,
		      const char *const *names, size_t n, const struct ident_cfg *cfg, int lag,
		      struct ident_result *out, char *msg, size_t len)
{
	memset(out, 0, sizeof *out);
	for (size_t j = 0; j < IDENT_MAX_PARAMS * IDENT_MAX_PARAMS; j++)
		out->corr[j] = NAN;
	struct fit_ctx *c = malloc(sizeof *c);
	if (c == NULL) {
		snprintf(msg, len, "out of memory");
		return -1;
	}
	int rc = setup(c, rec, start, names, n, out, msg, len);
	if (rc != 0) {
		free(c);
		return rc;
	}
	out->sigma_x_m = cfg->sigma_x_m > 0.0 ? cfg->sigma_x_m
			 : fmax(ident_noise_sigma(rec->x_m, rec->n), SIGMA_X_FLOOR_M);
	out->sigma_p_Pa = cfg->sigma_p_Pa > 0.0 ? cfg->sigma_p_Pa
			  : fmax(ident_noise_sigma(rec->p_gauge_Pa, rec->n), SIGMA_P_FLOOR_PA);
	c->wx = 1.0 / out->sigma_x_m;
	c->wp = 1.0 / out->sigma_p_Pa;
	c->lag = lag;
	out->lag = lag;
	c->xs = malloc(rec->n * sizeof *c->xs);
	c->ps = malloc(rec->n * sizeof *c->ps);
	gsl_vector *z = NULL;
	size_t free_idx[IDENT_MAX_PARAMS]; /* free slot -> param index */
	bool restarted[IDENT_MAX_PARAMS] = {false};
	rc = -1;
	if (c->xs == NULL || c->ps == NULL) {
		snprintf(msg, len, "out of memory");
		goto out;
	}
	for (;;) {
		/* the free set: the still identifiable parameters, from their values */
		c->nfree = 0;
		c->base = *start;
		for (size_t j = 0; j < n; j++) {
			struct ident_param *ip = &out->param[j];
			if (ip->fixed) {
				if (set_param(&c->base, ip->name, ip->start, msg, len) != 0)
					goto out;
				continue;
			}
			free_idx[c->nfree] = j;
			c->name[c->nfree] = ip->name;
			c->start[c->nfree] = ip->start;
			find_bound(ip->name, &c->bound[c->nfree]);
			c->nfree++;
		}
		if (c->nfree == 0)
			break;
		gsl_vector_free(z);
		z = gsl_vector_alloc(c->nfree);
		if (z == NULL) {
			snprintf(msg, len, "out of memory");
			goto out;
		}
		for (size_t k = 0; k < c->nfree; k++)
			gsl_vector_set(z, k, log(out->param[free_idx[k]].value / c->start[k]));
		if (run_lm(c, cfg, z, &out->iterations, &out->status, msg, len) != 0)
			goto out;
		out->refits++;
		bool reset = false;
		for (size_t k = 0; k < c->nfree; k++) {
			struct ident_param *ip = &out->param[free_idx[k]];
			ip->value = clamp_bound(&c->bound[k], c->start[k] * exp(gsl_vector_get(z, k)),
						&ip->at_bound);
			if (wandered(ip, gsl_vector_get(z, k)) && !restarted[free_idx[k]]) {
				restarted[free_idx[k]] = true;
				ip->value = ip->start;
				reset = true;
			}
		}
		if (reset)
			continue;
		struct analysis a;
		if (analyse(c, cfg, z, &a, msg, len) != 0)
			goto out;
		out->chi2 = a.chi2;
		if (a.drop < 0) {
			for (size_t k = 0; k < c->nfree; k++) {
				struct ident_param *ip = &out->param[free_idx[k]];
				ip->stderr_value = ip->value * sqrt(a.cov[k][k]);
			}
			mark_imprecise(c, cfg, &a, free_idx, out);
			for (size_t j = 0; j < n * n; j++)
				out->corr[j] = NAN;
			for (size_t k = 0; k < c->nfree; k++)
				for (size_t l = 0; l < c->nfree; l++)
					out->corr[free_idx[k] * n + free_idx[l]] =
						a.cov[k][l] / sqrt(a.cov[k][k] * a.cov[l][l]);
			break;
		}
		struct ident_param *ip = &out->param[free_idx[a.drop]];
		ip->identifiable = false;
		ip->fixed = true;
		ip->value = ip->start;
		ip->stderr_value = NAN;
		ip->at_bound = false;
		snprintf(ip->why, sizeof ip->why, "%s", a.why);
	}
	out->fitted = c->base;
	for (size_t j = 0; j < n; j++)
		if (!out->param[j].fixed &&
		    set_param(&out->fitted, out->param[j].name, out->param[j].value, msg, len) != 0)
			goto out;
	out->evaluations = c->evals;
	rc = 0;
out:
	gsl_vector_free(z);
	free(c->xs);
	free(c->ps);
	free(c);
	return rc;
}

int ident_fit(const struct recin *rec, const struct pam_params *start, const char *const *names,
	      size_t n, const struct ident_cfg *cfg, struct ident_result *out, char *msg,
	      size_t len)
{
	if (cfg->lag >= 0)
		return fit_at_lag(rec, start, names, n, cfg, cfg->lag, out, msg, len);
	/* the lag of the best fit (the smallest chi^2 per compared row) */
	struct ident_result *trial = malloc(sizeof *trial);
	if (trial == NULL) {
		snprintf(msg, len, "out of memory");
		return -1;
	}
	double best = HUGE_VAL;
	int rc = -1;
	for (int lag = 0; lag <= IDENT_MAX_LAG && (size_t)lag + 3 < rec->n; lag++) {
		int r = fit_at_lag(rec, start, names, n, cfg, lag, trial, msg, len);
		if (r == -2) {
			rc = r;
			break;
		}
		if (r != 0)
			continue;
		const double per_row = trial->chi2 / (double)(rec->n - 1 - (size_t)lag);
		if (per_row < best) {
			best = per_row;
			*out = *trial;
			rc = 0;
		}
	}
	free(trial);
	return rc;
}
