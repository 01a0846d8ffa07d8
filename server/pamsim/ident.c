/* ident.c - parameter identification by replay (ident.h): the fit's
 * set-up and the refits until what is left is identified. The replay is
 * ident_replay.c's, the least squares ident_lsq.c's, what the optimum
 * identifies ident_analysis.c's, the residual statistics ident_stats.c's;
 * cmd_identify.c reports. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_vector.h>

#include "ident.h"
#include "ident_analysis.h"
#include "ident_lsq.h"
#include "ident_stats.h"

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

/* names[] checked and out's parameters at their start: 0, or -2 with msg */
static int setup(struct ident_lsq *c, const struct recin *rec, const struct pam_params *start,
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
		struct ident_bound b;
		if (!ident_find_bound(names[j], &b) || pam_params_get(start, names[j], &ip->start, &err) != 0) {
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

/* the weights (the configured sigmas, else the recording's noise) and the lag */
static void weigh(struct ident_lsq *c, const struct ident_cfg *cfg, int lag, struct ident_result *out)
{
	out->sigma_x_m = cfg->sigma_x_m > 0.0 ? cfg->sigma_x_m : ident_sigma_x_m(c->rec);
	out->sigma_p_Pa = cfg->sigma_p_Pa > 0.0 ? cfg->sigma_p_Pa : ident_sigma_p_Pa(c->rec);
	c->wx = 1.0 / out->sigma_x_m;
	c->wp = 1.0 / out->sigma_p_Pa;
	c->lag = lag;
	out->lag = lag;
}

/* the free set: the parameters not fixed, from their values; the fixed
 * ones at their start in the base. 0, or -1 with msg */
static int free_set(struct ident_lsq *c, const struct pam_params *start, size_t n,
		    const struct ident_result *out, size_t *free_idx, char *msg, size_t len)
{
	c->nfree = 0;
	c->base = *start;
	for (size_t j = 0; j < n; j++) {
		const struct ident_param *ip = &out->param[j];
		if (ip->fixed) {
			if (ident_set_param(&c->base, ip->name, ip->start, msg, len) != 0)
				return -1;
			continue;
		}
		free_idx[c->nfree] = j;
		c->name[c->nfree] = ip->name;
		c->start[c->nfree] = ip->start;
		ident_find_bound(ip->name, &c->bound[c->nfree]);
		c->nfree++;
	}
	return 0;
}

/* the free parameters' values as the fit's unknowns (NULL: out of memory) */
static gsl_vector *unknowns(const struct ident_lsq *c, const struct ident_result *out,
			    const size_t *free_idx)
{
	gsl_vector *z = gsl_vector_alloc(c->nfree);
	for (size_t k = 0; z != NULL && k < c->nfree; k++)
		gsl_vector_set(z, k, log(out->param[free_idx[k]].value / c->start[k]));
	return z;
}

/* the estimates of z into out; true if one wandered off and starts again */
static bool take_estimates(const struct ident_lsq *c, const gsl_vector *z, const size_t *free_idx,
			   bool *restarted, struct ident_result *out)
{
	bool reset = false;
	for (size_t k = 0; k < c->nfree; k++) {
		struct ident_param *ip = &out->param[free_idx[k]];
		ip->value = ident_clamp_bound(&c->bound[k], c->start[k] * exp(gsl_vector_get(z, k)),
					      &ip->at_bound);
		if (wandered(ip, gsl_vector_get(z, k)) && !restarted[free_idx[k]]) {
			restarted[free_idx[k]] = true;
			ip->value = ip->start;
			reset = true;
		}
	}
	return reset;
}

/* the final fit: standard errors, the imprecise ones, the correlations */
static void accept(const struct ident_lsq *c, const struct ident_cfg *cfg,
		   const struct ident_analysis *a, const size_t *free_idx, size_t n,
		   struct ident_result *out)
{
	for (size_t k = 0; k < c->nfree; k++) {
		struct ident_param *ip = &out->param[free_idx[k]];
		ip->stderr_value = ip->value * sqrt(a->cov[k][k]);
	}
	ident_mark_imprecise(c, cfg, a, free_idx, out);
	for (size_t j = 0; j < n * n; j++)
		out->corr[j] = NAN;
	for (size_t k = 0; k < c->nfree; k++)
		for (size_t l = 0; l < c->nfree; l++)
			out->corr[free_idx[k] * n + free_idx[l]] =
				a->cov[k][l] / sqrt(a->cov[k][k] * a->cov[l][l]);
}

/* a parameter the recording does not identify: fixed at its start */
static void fix(struct ident_param *ip, const char *why)
{
	ip->identifiable = false;
	ip->fixed = true;
	ip->value = ip->start;
	ip->stderr_value = NAN;
	ip->at_bound = false;
	snprintf(ip->why, sizeof ip->why, "%s", why);
}

/* Fit, fix what is not identified, fit again, until the rest is: 0, or -1 with msg */
static int refit(struct ident_lsq *c, const struct pam_params *start, size_t n,
		 const struct ident_cfg *cfg, struct ident_result *out, char *msg, size_t len)
{
	gsl_vector *z = NULL;
	size_t free_idx[IDENT_MAX_PARAMS]; /* free slot -> param index */
	bool restarted[IDENT_MAX_PARAMS] = {false};
	int rc = -1;
	for (;;) {
		if (free_set(c, start, n, out, free_idx, msg, len) != 0)
			break;
		if (c->nfree == 0) {
			rc = 0;
			break;
		}
		gsl_vector_free(z);
		z = unknowns(c, out, free_idx);
		if (z == NULL) {
			snprintf(msg, len, "out of memory");
			break;
		}
		if (ident_lsq_run(c, cfg, z, &out->iterations, &out->status, msg, len) != 0)
			break;
		out->refits++;
		if (take_estimates(c, z, free_idx, restarted, out))
			continue;
		struct ident_analysis a;
		if (ident_analyse(c, cfg, z, &a, msg, len) != 0)
			break;
		out->chi2 = a.chi2;
		if (a.drop < 0) {
			accept(c, cfg, &a, free_idx, n, out);
			rc = 0;
			break;
		}
		fix(&out->param[free_idx[a.drop]], a.why);
	}
	gsl_vector_free(z);
	return rc;
}

/* the start with the estimates of the fit, the count of replays */
static int finish(const struct ident_lsq *c, size_t n, struct ident_result *out, char *msg, size_t len)
{
	out->fitted = c->base;
	for (size_t j = 0; j < n; j++)
		if (!out->param[j].fixed &&
		    ident_set_param(&out->fitted, out->param[j].name, out->param[j].value, msg, len) != 0)
			return -1;
	out->evaluations = c->evals;
	return 0;
}

static int fit_at_lag(const struct recin *rec, const struct pam_params *start,
		      const char *const *names, size_t n, const struct ident_cfg *cfg, int lag,
		      struct ident_result *out, char *msg, size_t len)
{
	memset(out, 0, sizeof *out);
	for (size_t j = 0; j < IDENT_MAX_PARAMS * IDENT_MAX_PARAMS; j++)
		out->corr[j] = NAN;
	struct ident_lsq *c = malloc(sizeof *c);
	if (c == NULL) {
		snprintf(msg, len, "out of memory");
		return -1;
	}
	int rc = setup(c, rec, start, names, n, out, msg, len);
	if (rc != 0) {
		free(c);
		return rc;
	}
	weigh(c, cfg, lag, out);
	c->xs = malloc(rec->n * sizeof *c->xs);
	c->ps = malloc(rec->n * sizeof *c->ps);
	rc = -1;
	if (c->xs == NULL || c->ps == NULL)
		snprintf(msg, len, "out of memory");
	else if (refit(c, start, n, cfg, out, msg, len) == 0)
		rc = finish(c, n, out, msg, len);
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
