/* manipulator.c - the lever, masses, viscous damping, hydraulic damper and
 * operator force acting on the muscle coordinate, eq. (5)-(10), and the
 * right-hand side of the plant ODE y = (x, x', p).
 * RT-SAFE: pure arithmetic, no allocation, no I/O. */
#include <math.h>

#include "pam_model.h"

double pam_inertia_factor(const struct pam_manipulator *mp)
{
	switch (mp->inertia) {
	case PAM_INERTIA_PRINTED:
		return mp->K; /* eq. (5) as printed: (m_M + m) K x'' */
	case PAM_INERTIA_LEVER:
		return mp->K * mp->K; /* reflected inertia of X_M = K x */
	case PAM_INERTIA_PAPER:
	default:
		return 1.0; /* the reading that reproduces the paper's figures */
	}
}

void pam_model_init(struct pam_model *m, const struct pam_params *p)
{
	const struct pam_pneumatics *pn = &p->pneu;

	m->p = *p;
	pam_muscle_consts_init(&p->muscle, &m->mc);
	m->port_area_m2 = M_PI * pn->port_diameter_m * pn->port_diameter_m / 4.0;
	m->flow_scale = 1.0 / (pn->zeta * pn->R_J_per_kg_K * pn->T_supply_K);
	m->nRT = pn->gas_index * pn->R_J_per_kg_K * pn->T_supply_K;
	m->exhaust_exp = (pn->gas_index - 1.0) / (2.0 * pn->gas_index);
	m->inertia_mu = pam_inertia_factor(&p->manip);
	m->x_max_m = p->muscle.max_contraction * p->muscle.L0_m;
}

double pam_damper_force(const struct pam_manipulator *mp, bool engaged, double v_m_s)
{
	if (!engaged)
		return 0.0;
	/* eq. (8): P_D = k1 v^2 sign(v), v = x' (eq. 9 literally) or X_M' = K x' */
	const double v = mp->damper_velocity == PAM_DAMPER_ON_ARM ? mp->K * v_m_s : v_m_s;
	return mp->k1_N_s2_per_m2 * v * fabs(v);
}

double pam_net_force(const struct pam_manipulator *mp, const struct pam_inputs *in,
		     double T_N, double v_m_s)
{
	const double mass = mp->moving_kg + in->load_kg;
	/* eq. (9)/(10): T - (m_M + m) K g - h x' - P_D, plus the operator's hand
	 * force Q at the load point, which the muscle sees through the lever as K Q */
	return T_N - mass * mp->K * mp->g_m_s2 - mp->h_N_s_per_m * v_m_s -
	       pam_damper_force(mp, in->damper_engaged, v_m_s) +
	       mp->K * in->operator_force_N;
}

double pam_rest_force(const struct pam_model *m, const struct pam_inputs *in,
		      double x_m, double p_abs_Pa)
{
	struct pam_geometry g;
	struct pam_force_terms ft;

	pam_geometry_eval(&m->p.muscle, &m->mc, x_m, &g);
	pam_force_terms_eval(&m->p.muscle, &m->mc, &g, &ft);
	const double T = pam_force_from_terms(&m->p.muscle, &ft, p_abs_Pa,
					      m->p.pneu.p_atm_Pa);
	return pam_net_force(&m->p.manip, in, T, 0.0);
}

bool pam_contact_settle(const struct pam_model *m, const struct pam_inputs *in,
			double y[3], enum pam_contact *contact)
{
	const enum pam_contact before = *contact;
	const double xmax = m->x_max_m;

	switch (*contact) {
	case PAM_CONTACT_NONE:
		if (y[0] <= 0.0 && y[1] <= 0.0) { /* on the lower stop, moving down */
			y[0] = 0.0, y[1] = 0.0;
			if (pam_rest_force(m, in, 0.0, y[2]) <= 0.0)
				*contact = PAM_CONTACT_LOWER;
			return true;
		}
		if (y[0] >= xmax && y[1] >= 0.0) { /* at the contraction limit, contracting */
			y[0] = xmax, y[1] = 0.0;
			if (pam_rest_force(m, in, xmax, y[2]) >= 0.0)
				*contact = PAM_CONTACT_UPPER;
			return true;
		}
		return false;
	case PAM_CONTACT_LOWER:
		if (pam_rest_force(m, in, 0.0, y[2]) > 0.0)
			*contact = PAM_CONTACT_NONE;
		break;
	case PAM_CONTACT_UPPER:
		if (pam_rest_force(m, in, xmax, y[2]) < 0.0)
			*contact = PAM_CONTACT_NONE;
		break;
	}
	return *contact != before;
}

void pam_rhs(const struct pam_model *m, const struct pam_inputs *in,
	       enum pam_contact contact, const double y[3], double ydot[3])
{
	struct pam_geometry g;
	struct pam_force_terms ft;
	const double x = y[0], v = y[1], p = y[2];

	pam_geometry_eval(&m->p.muscle, &m->mc, x, &g);
	const double G = pam_valve_mass_flow(m, in->valve, in->valve_u,
					     in->leak_area_m2, p);
	if (contact != PAM_CONTACT_NONE) {
		/* resting on a stop: x and x' frozen, only the bladder pressure moves */
		ydot[0] = 0.0;
		ydot[1] = 0.0;
		ydot[2] = pam_pressure_rate(m, G, p, &g, 0.0);
		return;
	}
	pam_force_terms_eval(&m->p.muscle, &m->mc, &g, &ft);
	const double T = pam_force_from_terms(&m->p.muscle, &ft, p, m->p.pneu.p_atm_Pa);
	const double M = (m->p.manip.moving_kg + in->load_kg) * m->inertia_mu;
	ydot[0] = v;
	ydot[1] = pam_net_force(&m->p.manip, in, T, v) / M; /* eq. (5)/(9)/(10) */
	ydot[2] = pam_pressure_rate(m, G, p, &g, v);
}
