/* pam_force.c - static force T(x, p) of the muscle, eq. (1)/(5) as read in
 * docs/model.md (c = r p + q with p absolute; dp = p - p_A; end cap outside
 * the fraction), and the Tondu-Lopez model the paper compares in Fig. 2a.
 * RT-SAFE: pure arithmetic, no allocation, no I/O. */
#include <math.h>

#include "pam_model.h"

double pam_rigidity(const struct pam_muscle *mu, double p_abs_Pa)
{
	return mu->r_m * p_abs_Pa + mu->q_N_per_m; /* eq. (1): c(p) = r p + q */
}

void pam_force_terms_eval(const struct pam_muscle *mu, const struct pam_muscle_consts *mc,
			  const struct pam_geometry *g, struct pam_force_terms *out)
{
	const double D0 = mu->D0_m;
	const double ta0 = mc->tan_a0;
	const double ta = g->tan_alpha;
	/* eq. (5) bracket, pressure part over tan a0 tan a, minus the end cap:
	 * pi D0 dp D s / (2 ta0 ta) - pi D0^2 dp / 4 */
	out->pressure_m2 = M_PI * D0 * g->D_m * g->s / (2.0 * ta0 * ta) -
			   M_PI * D0 * D0 / 4.0;
	/* eq. (5) bracket, rigidity part: c/ta0 (s ta - ta0) + c ta0 ta eps */
	out->rigidity_m = M_PI * D0 *
			  ((g->s * ta - ta0) / ta0 + ta0 * ta * g->eps) / (ta0 * ta);
}

double pam_force_from_terms(const struct pam_muscle *mu,
			    const struct pam_force_terms *ft, double p_abs_Pa,
			    double p_atm_Pa)
{
	return ft->pressure_m2 * (p_abs_Pa - p_atm_Pa) -
	       ft->rigidity_m * pam_rigidity(mu, p_abs_Pa);
}

void pam_force_terms_at(const struct pam_muscle *mu, double x_m,
			struct pam_force_terms *out)
{
	struct pam_muscle_consts mc;
	struct pam_geometry g;

	pam_muscle_consts_init(mu, &mc);
	pam_geometry_eval(mu, &mc, x_m, &g);
	pam_force_terms_eval(mu, &mc, &g, out);
}

double pam_force(const struct pam_muscle *mu, double x_m, double p_abs_Pa,
		 double p_atm_Pa)
{
	struct pam_force_terms ft;

	pam_force_terms_at(mu, x_m, &ft);
	return pam_force_from_terms(mu, &ft, p_abs_Pa, p_atm_Pa);
}

double pam_force_tondu_lopez(const struct pam_muscle *mu, double x_m,
			     double dp_gauge_Pa, double k)
{
	const double r0 = mu->D0_m / 2.0;
	const double ta0 = tan(mu->alpha0_rad);
	const double sa0 = sin(mu->alpha0_rad);
	const double a = 3.0 / (ta0 * ta0);
	const double b = 1.0 / (sa0 * sa0);
	const double e = 1.0 - k * x_m / mu->L0_m;

	return M_PI * r0 * r0 * dp_gauge_Pa * (a * e * e - b);
}
