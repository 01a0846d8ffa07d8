/* statics.c - equilibrium contraction under a hanging load (Table 6) and the
 * operator-force characteristic at constant bladder pressure (Section 3.3,
 * Figs. 8-10). Roots by GSL's Brent solver, brackets checked beforehand so
 * GSL's error handler is never reached. Offline: allocates. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "pam_model.h"
#include "pam_statics.h"


struct force_eq {
	const struct pam_muscle *mu;
	double p_atm_Pa, p_abs_Pa;
	double target_N; /* root of T(x0 + dx, p) - target */
	double x0_m;
};

static double force_residual(double dx, void *user)
{
	const struct force_eq *fe = user;
	return pam_force(fe->mu, fe->x0_m + dx, fe->p_abs_Pa, fe->p_atm_Pa) - fe->target_N;
}

/* Brent on [lo, hi]; the caller guarantees a sign change. */
static int brent(struct force_eq *fe, double lo, double hi, double *root,
		 struct pam_error *err)
{
	gsl_function F = {.function = force_residual, .params = fe};
	gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
	int status;

	if (s == NULL)
		return pam_set_error(err, PAM_ERR_NOMEM, "gsl_root_fsolver_alloc failed");
	status = gsl_root_fsolver_set(s, &F, lo, hi);
	for (int iter = 0; status == GSL_SUCCESS && iter < 200; iter++) {
		status = gsl_root_fsolver_iterate(s);
		if (status != GSL_SUCCESS)
			break;
		status = gsl_root_test_interval(gsl_root_fsolver_x_lower(s),
						gsl_root_fsolver_x_upper(s), 1e-13, 1e-12);
		if (status == GSL_SUCCESS)
			break;
		if (status == GSL_CONTINUE)
			status = GSL_SUCCESS;
	}
	*root = gsl_root_fsolver_root(s);
	gsl_root_fsolver_free(s);
	if (status != GSL_SUCCESS)
		return pam_set_error(err, PAM_ERR_SOLVER, "Brent root failed: %s", gsl_strerror(status));
	return PAM_OK;
}

int pam_equilibrium_contraction(const struct pam_muscle *mu, double p_atm_Pa,
				double p_abs_Pa, double load_N, double *x_m,
				enum pam_contact *contact, struct pam_error *err)
{
	struct force_eq fe = {mu, p_atm_Pa, p_abs_Pa, load_N, 0.0};
	const double xmax = mu->max_contraction * mu->L0_m;
	enum pam_contact where = PAM_CONTACT_NONE;
	int rc = PAM_OK;

	if (force_residual(0.0, &fe) <= 0.0) {
		*x_m = 0.0; /* the muscle cannot lift it: resting on the lower stop */
		where = PAM_CONTACT_LOWER;
	} else if (force_residual(xmax, &fe) >= 0.0) {
		*x_m = xmax; /* still pulling at the contraction limit */
		where = PAM_CONTACT_UPPER;
	} else {
		rc = brent(&fe, 0.0, xmax, x_m, err);
	}
	if (contact)
		*contact = where;
	return rc;
}

double pam_holding_pressure(const struct pam_muscle *mu, double p_atm_Pa, double x_m,
			    double force_N)
{
	struct pam_force_terms ft;

	pam_force_terms_at(mu, x_m, &ft);
	/* T = A (p - p_A) - B (r p + q) = (A - B r) p - A p_A - B q */
	return (force_N + ft.pressure_m2 * p_atm_Pa + ft.rigidity_m * mu->q_N_per_m) /
	       (ft.pressure_m2 - ft.rigidity_m * mu->r_m);
}

double pam_operator_force(const struct pam_muscle *mu, double p_atm_Pa, double p_abs_Pa,
			  double load_N, double x0_m, double dx_m)
{
	/* eq. (10) at rest with Q up positive: Q = m g - T(x0 + dx, p) */
	return load_N - pam_force(mu, x0_m + dx_m, p_abs_Pa, p_atm_Pa);
}

int pam_operator_range(const struct pam_muscle *mu, double p_atm_Pa, double p_abs_Pa,
		       double load_N, double x0_m, double Q_max_N,
		       struct pam_opforce_range *out, struct pam_error *err)
{
	const double xmax = mu->max_contraction * mu->L0_m;
	struct force_eq fe = {mu, p_atm_Pa, p_abs_Pa, 0.0, x0_m};
	int rc;

	if (!(x0_m >= 0.0 && x0_m <= xmax))
		return pam_set_error(err, PAM_ERR_PARAM, "x0 = %g m: must be in [0, %g] m", x0_m, xmax);
	/* Q(dx) = +Q_max  <=>  T(x0 + dx) = load - Q_max, dx in [0, xmax - x0] */
	fe.target_N = load_N - Q_max_N;
	out->hi_at_stop = force_residual(xmax - x0_m, &fe) >= 0.0;
	if (out->hi_at_stop) {
		out->dx_hi_m = xmax - x0_m;
	} else if (force_residual(0.0, &fe) <= 0.0) {
		out->dx_hi_m = 0.0;
	} else {
		rc = brent(&fe, 0.0, xmax - x0_m, &out->dx_hi_m, err);
		if (rc != PAM_OK)
			return rc;
	}
	/* Q(dx) = -Q_max  <=>  T(x0 + dx) = load + Q_max, dx in [-x0, 0] */
	fe.target_N = load_N + Q_max_N;
	out->lo_at_stop = force_residual(-x0_m, &fe) <= 0.0;
	if (out->lo_at_stop) {
		out->dx_lo_m = -x0_m;
	} else if (force_residual(0.0, &fe) >= 0.0) {
		out->dx_lo_m = 0.0;
	} else {
		rc = brent(&fe, -x0_m, 0.0, &out->dx_lo_m, err);
		if (rc != PAM_OK)
			return rc;
	}
	return PAM_OK;
}

int pam_opforce_case_eval(const struct pam_opforce_case *c, const struct pam_params *base,
			  struct pam_opforce_result *out, struct pam_error *err)
{
	struct pam_muscle mu = base->muscle;
	const double pA = base->pneu.p_atm_Pa;
	const double g = base->manip.g_m_s2;

	mu.L0_m = c->L0_m;
	out->L0_m = c->L0_m;
	out->x0_m = c->x0_m;
	if (!isnan(c->p_gauge_MPa)) {
		/* pressure given (Fig. 9): the load is what it holds at x0 */
		out->p_abs_Pa = c->p_gauge_MPa * 1e6 + pA;
		out->load_kg = pam_force(&mu, c->x0_m, out->p_abs_Pa, pA) / g;
	} else {
		/* load given (Figs. 8, 10): the pressure that holds it at x0 */
		out->load_kg = c->load_kg;
		out->p_abs_Pa = pam_holding_pressure(&mu, pA, c->x0_m, c->load_kg * g);
	}
	if (!(out->load_kg > 0.0 && out->p_abs_Pa > pA))
		return pam_set_error(err, PAM_ERR_PARAM,
			       "%s %s: no positive load / pressure holds x0 = %g m "
			       "(load %g kg, p %g MPa abs)",
			       c->figure, c->label, c->x0_m, out->load_kg, out->p_abs_Pa / 1e6);
	int rc = pam_operator_range(&mu, pA, out->p_abs_Pa, out->load_kg * g, c->x0_m,
				    c->Q_max_N, &out->range, err);
	if (rc != PAM_OK)
		return rc;
	const double scale = c->relative ? 100.0 / c->L0_m : 1e3;
	out->lo = out->range.dx_lo_m * scale;
	out->hi = out->range.dx_hi_m * scale;
	return PAM_OK;
}

int pam_table6_eval(const struct pam_muscle *mu, double p_atm_Pa, double g_m_s2,
		    struct pam_table6_result *out, struct pam_error *err)
{
	const struct pam_table6 *t6 = &pam_table6_paper;
	double sum2 = 0.0;

	out->max_abs_mm = 0.0;
	out->points = 0;
	out->worst_mass = out->worst_pressure = 0;
	for (int i = 0; i < PAM_TABLE6_MASSES; i++) {
		for (int j = 0; j < PAM_TABLE6_PRESSURES; j++) {
			double x = 0.0;
			const double p = t6->p_gauge_MPa[j] * 1e6 + p_atm_Pa;
			int rc = pam_equilibrium_contraction(mu, p_atm_Pa, p,
							     t6->load_kg[i] * g_m_s2, &x, NULL,
							     err);
			if (rc != PAM_OK)
				return rc;
			out->x_mm[i][j] = x * 1e3;
			if (t6->p_gauge_MPa[j] <= 0.0)
				continue; /* 0 MPa: on the stop in both, not a point */
			const double d = out->x_mm[i][j] - t6->x_theory_mm[i][j];
			sum2 += d * d;
			out->points++;
			if (fabs(d) > out->max_abs_mm) {
				out->max_abs_mm = fabs(d);
				out->worst_mass = i;
				out->worst_pressure = j;
			}
		}
	}
	out->rms_mm = sqrt(sum2 / out->points);
	return PAM_OK;
}
