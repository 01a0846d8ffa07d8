/* load_estimate.c - the load the arm carries, estimated every period from
 * the measured motion and the known muscle force: the motion equation of
 * eq. (5)/(9), (m_M + m) (mu x'' + K g) = T - h x' - P_D + K Q, solved for m.
 * At or near the stops (x = 0, x_max) a reaction force acts that the
 * balance does not know, so the estimate is not valid there; nor at rest,
 * where a stop that a position offset hides from the stop margin, or a
 * support under the load, may carry part of the weight.
 * RT-SAFE: no allocation, no I/O, no locks; a pure function of its inputs.
 */
#include <math.h>

#include "safety_internal.h"

/* Differentiated samples further apart than this many periods are not a
 * derivative any more (the server skipped periods): start afresh. */
#define MAX_GAP_PERIODS 10.0
/* Below this fraction of K g the denominator mu a + K g makes the estimate
 * ill-conditioned (the arm near free fall: never so in normal work). */
#define MIN_DENOMINATOR_FRACTION 0.1

static bool clear_of_stops(const struct pam_safety_config *cfg, double x_m)
{
	double margin = cfg->separation_stop_margin_m;
	return isfinite(x_m) && x_m > margin && x_m < cfg->model.x_max_m - margin;
}

/* Net force on the muscle apart from gravity and inertia. eq. (9) with the
 * operator's Q at the load point seen as K Q at the muscle. */
static double balance_force_N(const struct pam_safety_model *m,
			      const struct pam_safety_inputs *in)
{
	return in->muscle_force_N - m->h_N_s_per_m * in->v_m_s - in->damper_force_N +
	       m->K * in->operator_force_N;
}

void safety_load_balance(const struct pam_safety *s, const struct pam_safety_config *cfg,
			 const struct pam_safety_inputs *in, struct load_balance *lb)
{
	const struct pam_safety_model *m = &cfg->model;
	double force_N = balance_force_N(m, in);
	double force_used_N = force_N;

	lb->accel_known = false;
	lb->accel_m_s2 = 0.0;
	lb->clear_of_stops = false;
	lb->at_rest = !(fabs(m->K * in->v_m_s) >= cfg->separation_rest_speed_m_s);
	lb->valid = false;
	lb->force_N = force_N;
	lb->load_kg = NAN;

	if (in->accel_valid && isfinite(in->a_m_s2)) {
		/* measured (or the plant's) acceleration: the balance at this instant */
		lb->accel_known = true;
		lb->accel_m_s2 = in->a_m_s2;
		lb->clear_of_stops = clear_of_stops(cfg, in->x_m);
	} else if (s->have_prev) {
		double dt_s = in->t_s - s->prev_t_s;
		if (!(dt_s > 0.0 && dt_s <= MAX_GAP_PERIODS * cfg->period_s))
			return;
		/* Integrated over the last period: (m_M + m) mu (v_k - v_k-1) =
		 * integral of the forces, by the trapezoid rule. Both sides are
		 * centred on the middle of the period, so the error is O(dt^2),
		 * where a backward difference against the end-of-period forces
		 * would be off by half a period of jerk. */
		lb->accel_known = true;
		lb->accel_m_s2 = (in->v_m_s - s->prev_v_m_s) / dt_s;
		force_used_N = 0.5 * (force_N + s->prev_force_N);
		lb->clear_of_stops = clear_of_stops(cfg, in->x_m) && clear_of_stops(cfg, s->prev_x_m);
	} else {
		return;
	}

	/* At rest the balance cannot tell a lost load from a support: a stop or
	 * a support under the arm reads as a lighter load (a drop), the upper
	 * stop as a heavier one (a baseline that normal readings then fall
	 * below). A lost load does not stay at rest, it accelerates the arm at
	 * once: the estimate is back by the time the arm moves at the rest speed
	 * (0.05 m/s, 1/60 of the over-speed bound), and the acceleration
	 * criterion does not wait for it. */
	double denominator = m->inertia_factor * lb->accel_m_s2 + m->K * m->g_m_s2;
	if (!lb->clear_of_stops || lb->at_rest || !isfinite(force_used_N) || !isfinite(lb->accel_m_s2) ||
	    !(denominator > MIN_DENOMINATOR_FRACTION * m->K * m->g_m_s2))
		return;
	lb->load_kg = force_used_N / denominator - m->moving_kg;
	lb->valid = isfinite(lb->load_kg);
}
