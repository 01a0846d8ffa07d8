/* ident_analysis.h - what a recording identifies, at the optimum of a fit
 * (pamsim identify, ident.h): the covariance of the estimates from the
 * scaled Jacobian, the parameter to fix when the recording does not excite
 * it or cannot separate it, the ones it leaves imprecise. */
#ifndef PAMSIM_IDENT_ANALYSIS_H
#define PAMSIM_IDENT_ANALYSIS_H

#include <gsl/gsl_vector.h>

#include "ident.h"
#include "ident_lsq.h"

struct ident_analysis {
	double cov[IDENT_MAX_PARAMS][IDENT_MAX_PARAMS]; /* of z */
	int drop;       /* the free index to fix, -1 if none */
	double chi2;
	char why[160];  /* why drop is not identifiable */
};

/* J at z, its scaled SVD, the covariance, the worst offender: 0, or -1 with msg */
int ident_analyse(struct ident_lsq *c, const struct ident_cfg *cfg, const gsl_vector *z,
		  struct ident_analysis *a, char *msg, size_t len);

/* The estimates the recording leaves imprecise (free_idx: free slot ->
 * param index of out): marked not identifiable, with the reason. */
void ident_mark_imprecise(const struct ident_lsq *c, const struct ident_cfg *cfg,
			  const struct ident_analysis *a, const size_t *free_idx,
			  struct ident_result *out);

#endif /* PAMSIM_IDENT_ANALYSIS_H */
