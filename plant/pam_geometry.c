/* pam_geometry.c - bladder geometry D(x), alpha(x), V(x) and dV/dx of the
 * braided muscle with inextensible threads, eq. (1) and (4).
 * RT-SAFE: pure arithmetic, no allocation, no I/O. */
#include <math.h>

#include "pam_model.h"

/* cos(alpha) must stay below 1 for tan(alpha) > 0; only reached far beyond
 * the lower stop (x < -0.1 L0), e.g. by a Runge-Kutta stage overshooting. */
#define PAM_COS_ALPHA_MAX 0.999999

void pam_muscle_consts_init(const struct pam_muscle *mu, struct pam_muscle_consts *mc)
{
	mc->cos_a0 = cos(mu->alpha0_rad);
	mc->sin_a0 = sin(mu->alpha0_rad);
	mc->tan_a0 = tan(mu->alpha0_rad);
	mc->vol_C_m2 = M_PI * mu->D0_m * mu->D0_m / (4.0 * mc->sin_a0 * mc->sin_a0);
}

void pam_geometry_eval(const struct pam_muscle *mu, const struct pam_muscle_consts *mc,
		       double x_m, struct pam_geometry *g)
{
	const double L0 = mu->L0_m;

	g->eps = x_m / L0;
	g->s = 1.0 - g->eps;
	/* eq. (1): alpha = arccos[(1 - x/L0) cos(alpha0)] */
	double ca = g->s * mc->cos_a0;
	if (ca > PAM_COS_ALPHA_MAX)
		ca = PAM_COS_ALPHA_MAX;
	const double sa = sqrt(1.0 - ca * ca);
	g->cos_alpha = ca;
	g->tan_alpha = sa / ca;
	/* eq. (1): D = D0 (1 - x/L0) tan(a) / tan(a0), which equals D0 sin(a)/sin(a0) */
	g->D_m = mu->D0_m * sa / mc->sin_a0;
	/* eq. (4): V = pi D^2/4 (L0 - x) = C L0 (s - s^3 cos^2 a0),
	 * so dV/dx = -C (1 - 3 s^2 cos^2 a0) */
	g->V_m3 = M_PI * g->D_m * g->D_m / 4.0 * (L0 - x_m);
	g->dVdx_m2 = -mc->vol_C_m2 * (1.0 - 3.0 * g->s * g->s * mc->cos_a0 * mc->cos_a0);
}

double pam_geometry_alpha(const struct pam_geometry *g)
{
	return acos(g->cos_alpha);
}
