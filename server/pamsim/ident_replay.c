/* ident_replay.c - the replay of a recording (ident_replay.h). A row carries
 * the inputs of the period that ended at its t_s (idl/pamhil_recording.c):
 * row k is stepped over t_k - t_{k-1} with row k's applied inputs, exactly
 * what pamhild stepped. */
#include <math.h>
#include <stdio.h>

#include "ident_replay.h"

#define SENSOR_FAULTS ((1u << 2) | (1u << 3)) /* FAULT_SENSOR_BIAS, FAULT_SENSOR_STUCK */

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

/* the applied inputs of row i */
static void row_inputs(const struct recin *r, const struct pam_params *p, size_t i,
		       struct pam_inputs *in)
{
	pam_inputs_default(p, in);
	in->valve = (enum pam_valve_mode)r->valve_mode[i];
	in->valve_u = in->valve == PAM_VALVE_PROPORTIONAL ? r->valve_u[i] : 0.0;
	in->load_kg = r->load_kg[i];
	in->operator_force_N = r->operator_force_N[i];
	in->damper_engaged = r->damper[i];
}

bool ident_replay(const struct recin *r, const struct pam_params *p, double sigma_x,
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
			row_inputs(r, p, i, &in);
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

bool ident_row_used(const struct recin *r, size_t i, int lag)
{
	return i > (size_t)lag && (r->faults[i] & SENSOR_FAULTS) == 0;
}
