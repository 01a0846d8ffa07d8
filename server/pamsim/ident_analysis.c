/* ident_analysis.c - what a recording identifies (ident_analysis.h).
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

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>

#include "ident_analysis.h"
#include "ident_replay.h"

/* s^2: chi^2 per degree of freedom over the rows compared */
static double residual_variance(const struct ident_lsq *c, double chi2)
{
	size_t used = 0;
	for (size_t i = 1; i < c->rec->n; i++)
		used += ident_row_used(c->rec, i, c->lag) ? 2 : 0;
	return used > c->nfree ? chi2 / (double)(used - c->nfree) : NAN;
}

/* the columns' norms into norm[]; true (a->drop set) if one is zero */
static bool unexcited(const gsl_matrix *J, size_t q, double *norm, struct ident_analysis *a)
{
	double max_norm = 0.0;
	for (size_t j = 0; j < q; j++) {
		gsl_vector_const_view col = gsl_matrix_const_column(J, j);
		norm[j] = gsl_blas_dnrm2(&col.vector);
		max_norm = fmax(max_norm, norm[j]);
	}
	for (size_t j = 0; j < q; j++) {
		if (!(norm[j] > 1e-9 * max_norm) || norm[j] == 0.0) {
			a->drop = (int)j;
			snprintf(a->why, sizeof a->why,
				 "the recording does not excite it (no effect on x or p)");
			return true;
		}
	}
	return false;
}

/* Cov(z) = s^2 D^-1 V S^-2 V^T D^-1 */
static void covariance(const gsl_matrix *V, const gsl_vector *S, const double *norm, size_t q,
		       double s2, struct ident_analysis *a)
{
	for (size_t j = 0; j < q; j++)
		for (size_t k = 0; k < q; k++) {
			double sum = 0.0;
			for (size_t l = 0; l < q; l++) {
				const double sl = gsl_vector_get(S, l);
				sum += gsl_matrix_get(V, j, l) * gsl_matrix_get(V, k, l) / (sl * sl);
			}
			a->cov[j][k] = s2 * sum / (norm[j] * norm[k]);
		}
}

/* near rank-deficient: the parameter with the largest share of the last
 * singular vector is dropped, named with the others that share it */
static void inseparable(const struct ident_lsq *c, const struct ident_cfg *cfg, const gsl_matrix *V,
			const gsl_vector *S, struct ident_analysis *a)
{
	const size_t q = c->nfree;
	const double smax = gsl_vector_get(S, 0), smin = gsl_vector_get(S, q - 1);
	if (!(q > 1 && !(smin > cfg->min_sv_ratio * smax)))
		return;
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
	snprintf(a->why, sizeof a->why, "not separable from %s (scaled Jacobian s_min/s_max = %.2g)",
		 used_w ? with : "the others", smin / smax);
}

/* the analysis on J (scaled in place) and the residuals f at the optimum */
static int analyse_jacobian(struct ident_lsq *c, const struct ident_cfg *cfg, gsl_matrix *J,
			    const gsl_vector *f, gsl_matrix *V, gsl_vector *S, gsl_vector *work,
			    struct ident_analysis *a, char *msg, size_t len)
{
	const size_t q = c->nfree;
	double norm[IDENT_MAX_PARAMS];
	double chi2;
	gsl_blas_ddot(f, f, &chi2);
	a->chi2 = chi2;
	const double s2 = residual_variance(c, chi2);
	if (unexcited(J, q, norm, a))
		return 0;
	for (size_t j = 0; j < q; j++) {
		gsl_vector_view col = gsl_matrix_column(J, j);
		gsl_vector_scale(&col.vector, 1.0 / norm[j]);
	}
	int st = gsl_linalg_SV_decomp(J, V, S, work);
	if (st != GSL_SUCCESS) {
		snprintf(msg, len, "SVD of the Jacobian: %s", gsl_strerror(st));
		return -1;
	}
	covariance(V, S, norm, q, s2, a);
	inseparable(c, cfg, V, S, a);
	return 0;
}

int ident_analyse(struct ident_lsq *c, const struct ident_cfg *cfg, const gsl_vector *z,
		  struct ident_analysis *a, char *msg, size_t len)
{
	const size_t m = 2 * (c->rec->n - 1), q = c->nfree;
	gsl_matrix *J = gsl_matrix_alloc(m, q), *V = gsl_matrix_alloc(q, q);
	gsl_vector *f = gsl_vector_alloc(m), *S = gsl_vector_alloc(q), *work = gsl_vector_alloc(q);
	int rc = -1;
	a->drop = -1;
	a->why[0] = '\0';
	if (J == NULL || V == NULL || f == NULL || S == NULL || work == NULL)
		snprintf(msg, len, "out of memory");
	else if (ident_lsq_jacobian(z, c, J) != GSL_SUCCESS || ident_lsq_residuals(z, c, f) != GSL_SUCCESS)
		snprintf(msg, len, "the Jacobian at the optimum: %s", c->msg);
	else
		rc = analyse_jacobian(c, cfg, J, f, V, S, work, a, msg, len);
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
void ident_mark_imprecise(const struct ident_lsq *c, const struct ident_cfg *cfg,
			  const struct ident_analysis *a, const size_t *free_idx,
			  struct ident_result *out)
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
