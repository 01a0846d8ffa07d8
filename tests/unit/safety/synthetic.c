/* synthetic.c - hand-made trajectories (see synthetic.h). */
#include <math.h>
#include <string.h>

#include "synthetic.h"

#define LIFT_OFF_S 0.2
#define LIFT_S 1.0
#define TOP_M 0.24
#define LOWER_START_S 4.1
#define LOWER_S 0.9
#define P_ATM_PA 1.0e5
#define P_TOP_PA 7.0e5

void synthetic_healthy(struct pam_safety_inputs *in)
{
	in->command_age_s = 0.0;
	in->deadline_missed = false;
	in->can_heartbeat_lost = false;
	in->can_bus_off = false;
	in->can_error_passive = false;
	in->can_pdo_stale = false;
	in->residual_x_m = 0.0;
	in->operator_force_N = 0.0;
	in->damper_force_N = 0.0;
}

/* the force the prescribed motion needs: eq. (5) read forwards */
static double needed_force_N(const struct pam_safety_model *m, double load_kg, double v,
			     double a)
{
	return (m->moving_kg + load_kg) * (m->inertia_factor * a + m->K * m->g_m_s2) +
	       m->h_N_s_per_m * v;
}

void synthetic_lift_lower(const struct pam_safety_model *m, double load_kg, double t_s,
			  struct pam_safety_inputs *in)
{
	double weight_N = (m->moving_kg + load_kg) * m->K * m->g_m_s2;
	double x = 0.0, v = 0.0, a = 0.0, T, p;

	memset(in, 0, sizeof *in);
	synthetic_healthy(in);
	in->t_s = t_s;
	if (t_s < LIFT_OFF_S) {
		/* on the lower stop, pressure (and force) rising; the stop
		 * carries the rest of the weight */
		double s = t_s / LIFT_OFF_S;
		T = weight_N * s * s;
		p = P_ATM_PA + (P_TOP_PA - P_ATM_PA) * 0.6 * s;
	} else if (t_s < LIFT_OFF_S + LIFT_S) {
		double s = (t_s - LIFT_OFF_S) / LIFT_S;
		double w = M_PI / LIFT_S;
		x = TOP_M * 0.5 * (1.0 - cos(M_PI * s));
		v = TOP_M * 0.5 * w * sin(M_PI * s);
		a = TOP_M * 0.5 * w * w * cos(M_PI * s);
		T = needed_force_N(m, load_kg, v, a);
		p = P_ATM_PA + (P_TOP_PA - P_ATM_PA) * (0.6 + 0.4 * s);
	} else if (t_s < LOWER_START_S) {
		x = TOP_M;
		T = weight_N;
		p = P_TOP_PA;
	} else if (t_s < LOWER_START_S + LOWER_S) {
		/* x = X (1 - s^2): constant deceleration, lands with x' = -2X/LOWER_S */
		double s = (t_s - LOWER_START_S) / LOWER_S;
		x = TOP_M * (1.0 - s * s);
		v = -2.0 * TOP_M * s / LOWER_S;
		a = -2.0 * TOP_M / (LOWER_S * LOWER_S);
		T = needed_force_N(m, load_kg, v, a);
		p = P_TOP_PA - (P_TOP_PA - P_ATM_PA) * 0.5 * s;
	} else {
		/* landed (plastic): at rest on the stop, exhausting */
		double s = fmin(1.0, (t_s - LOWER_START_S - LOWER_S) / 0.5);
		T = 0.4 * weight_N * (1.0 - s);
		p = P_ATM_PA + (P_TOP_PA - P_ATM_PA) * 0.5 * (1.0 - s);
	}
	in->x_m = x;
	in->v_m_s = v;
	in->a_m_s2 = a;
	in->accel_valid = true;
	in->p_Pa = p;
	in->muscle_force_N = T;
}

void synthetic_separation(const struct pam_safety_model *m, double load_kg, double x0_m,
			  double t0_s, double t_s, struct pam_safety_inputs *in)
{
	double weight_N = (m->moving_kg + load_kg) * m->K * m->g_m_s2;
	memset(in, 0, sizeof *in);
	synthetic_healthy(in);
	in->t_s = t_s;
	in->x_m = x0_m;
	in->accel_valid = true;
	in->p_Pa = P_TOP_PA;
	in->muscle_force_N = weight_N;
	if (t_s <= t0_s)
		return;
	/* m_M mu x'' = F - h x', F = T - m_M K g: first-order in x' */
	double tau = m->moving_kg * m->inertia_factor / m->h_N_s_per_m;
	double F = weight_N - m->moving_kg * m->K * m->g_m_s2;
	double t = t_s - t0_s;
	double e = exp(-t / tau);
	in->v_m_s = F / m->h_N_s_per_m * (1.0 - e);
	in->a_m_s2 = F / (m->moving_kg * m->inertia_factor) * e;
	in->x_m = x0_m + F / m->h_N_s_per_m * (t - tau * (1.0 - e));
}
