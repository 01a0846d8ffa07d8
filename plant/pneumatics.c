/* pneumatics.c - valve and line flow into / out of the bladder and the
 * pressure rate, eq. (3) as read in docs/model.md (sqrt(p_S^2 - p^2), zeta
 * under the root, sign for back-flow, the printed exhaust factor).
 * RT-SAFE: pure arithmetic, no allocation, no I/O. */
#include <math.h>

#include "pam_model.h"

double pam_line_mass_flow(const struct pam_model *m, double area_m2,
			  double p_up_Pa, double p_down_Pa)
{
	/* eq. (3): G = f sqrt((p_up^2 - p_down^2) / (zeta R T_S)), signed */
	const double d2 = p_up_Pa * p_up_Pa - p_down_Pa * p_down_Pa;
	const double G = area_m2 * sqrt(fabs(d2) * m->flow_scale);
	return d2 >= 0.0 ? G : -G;
}

/* eq. (3), exhaust branch: the printed factor (p/p_S)^((n-1)/(2n)); 1 for n = 1. */
static double exhaust_factor(const struct pam_model *m, double p_abs_Pa)
{
	if (m->exhaust_exp == 0.0 || p_abs_Pa <= 0.0)
		return 1.0;
	return pow(p_abs_Pa / m->p.pneu.p_supply_Pa, m->exhaust_exp);
}

static double exhaust_flow(const struct pam_model *m, double area_m2, double p_abs_Pa)
{
	/* eq. (3), a1 = 0: upstream the bladder, downstream the atmosphere */
	return -pam_line_mass_flow(m, area_m2, p_abs_Pa, m->p.pneu.p_atm_Pa) *
	       exhaust_factor(m, p_abs_Pa);
}

double pam_valve_mass_flow(const struct pam_model *m, enum pam_valve_mode mode,
			   double u, double leak_area_m2, double p_abs_Pa)
{
	const double f = m->port_area_m2;
	double G = 0.0;

	switch (mode) {
	case PAM_VALVE_FILL:
		/* eq. (3), a1 = 1: upstream the supply, downstream the bladder */
		G = pam_line_mass_flow(m, f, m->p.pneu.p_supply_Pa, p_abs_Pa);
		break;
	case PAM_VALVE_EXHAUST:
		G = exhaust_flow(m, f, p_abs_Pa);
		break;
	case PAM_VALVE_PROPORTIONAL:
		/* a proportional valve scales the flow area by |u| */
		if (u > 0.0)
			G = pam_line_mass_flow(m, u * f, m->p.pneu.p_supply_Pa, p_abs_Pa);
		else if (u < 0.0)
			G = exhaust_flow(m, -u * f, p_abs_Pa);
		break;
	case PAM_VALVE_HOLD:
	default:
		break;
	}
	if (leak_area_m2 > 0.0)
		G += exhaust_flow(m, leak_area_m2, p_abs_Pa);
	return G;
}

double pam_pressure_rate(const struct pam_model *m, double G_kg_s,
			 double p_abs_Pa, const struct pam_geometry *g, double v_m_s)
{
	/* eq. (3): p' = n R T G / V - n p V' / V, V' = dV/dx x' */
	return (m->nRT * G_kg_s - m->p.pneu.gas_index * p_abs_Pa * g->dVdx_m2 * v_m_s) /
	       g->V_m3;
}
