/* RT-SAFE (pam_plant_step with the default kind) */
/* integrator.c - pam_plant_step(): advances the plant by exactly one period
 * with the inputs held, whatever the integrator kind: validates the inputs,
 * settles the contact mode at the period start, lets the kind advance the
 * state (one const ops table per kind), and restores the period start if the
 * kind fails or the state is not finite. The default kind, PAM_INTEG_RT, is
 * the real-time integrator of rt_step.c (RK4 where explicit steps are stable,
 * backward Euler where the plant is stiff); the SUNDIALS kinds for offline
 * comparison and the tight reference are in sundials_kinds.c.
 * After pam_plant_create() returns, stepping allocates nothing
 * (tests/unit/plant/test_alloc.c counts malloc calls); no I/O, no locks. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_impl.h"

#define DT_MIN_S 1e-5
#define DT_MAX_S 0.1
#define LOAD_MAX_KG 1e4
#define Q_MAX_N 1e5
#define LEAK_MAX_M2 1e-2

void pam_integrator_cfg_default(struct pam_integrator_cfg *out)
{
	out->kind = PAM_INTEG_RT;
	out->h_max_s = 1e-3;
	out->rtol = 1e-6;
	out->atol_scale = 1.0;
}

void pam_inputs_default(const struct pam_params *params, struct pam_inputs *out)
{
	memset(out, 0, sizeof *out);
	out->valve = PAM_VALVE_HOLD;
	out->valve_u = 0.0;
	out->load_kg = params ? params->manip.load_kg : 0.0;
	out->operator_force_N = 0.0;
	out->damper_engaged = false;
	out->leak_area_m2 = 0.0;
}

const char *pam_valve_mode_name(enum pam_valve_mode m)
{
	switch (m) {
	case PAM_VALVE_EXHAUST:
		return "EXHAUST";
	case PAM_VALVE_HOLD:
		return "HOLD";
	case PAM_VALVE_FILL:
		return "FILL";
	case PAM_VALVE_PROPORTIONAL:
		return "PROPORTIONAL";
	}
	return "UNKNOWN";
}

/* ---- inputs ---- */


static int check_inputs(const struct pam_plant *pl, const struct pam_inputs *in,
			double dt, struct pam_error *err)
{
	if (!(dt >= DT_MIN_S && dt <= DT_MAX_S))
		return pam_set_error(err, PAM_ERR_INPUT, "dt = %g s: must be in [%g, %g] s", dt,
			       DT_MIN_S, DT_MAX_S);
	if ((unsigned)in->valve >= PAM_VALVE_MODE_COUNT)
		return pam_set_error(err, PAM_ERR_INPUT,
			       "valve = %d: must be EXHAUST, HOLD, FILL or PROPORTIONAL (0..3)",
			       (int)in->valve);
	if (!(in->valve_u >= -1.0 && in->valve_u <= 1.0))
		return pam_set_error(err, PAM_ERR_INPUT, "valve_u = %g: must be in [-1, 1]",
			       in->valve_u);
	if (!(in->load_kg >= 0.0 && in->load_kg <= LOAD_MAX_KG))
		return pam_set_error(err, PAM_ERR_INPUT, "load_kg = %g kg: must be in [0, %g] kg",
			       in->load_kg, LOAD_MAX_KG);
	if (!(in->load_kg + pl->model.p.manip.moving_kg > 0.0))
		return pam_set_error(err, PAM_ERR_INPUT,
			       "load_kg = %g kg with m_M = %g kg: the moving mass must be > 0 kg",
			       in->load_kg, pl->model.p.manip.moving_kg);
	if (!(fabs(in->operator_force_N) <= Q_MAX_N))
		return pam_set_error(err, PAM_ERR_INPUT,
			       "operator_force_N = %g N: must be in [-%g, %g] N",
			       in->operator_force_N, Q_MAX_N, Q_MAX_N);
	if (!(in->leak_area_m2 >= 0.0 && in->leak_area_m2 <= LEAK_MAX_M2))
		return pam_set_error(err, PAM_ERR_INPUT,
			       "leak_area_m2 = %g m^2: must be in [0, %g] m^2",
			       in->leak_area_m2, LEAK_MAX_M2);
	return PAM_OK;
}

static bool inputs_differ(const struct pam_inputs *a, const struct pam_inputs *b)
{
	return a->valve != b->valve || a->valve_u != b->valve_u ||
	       a->load_kg != b->load_kg || a->operator_force_N != b->operator_force_N ||
	       a->damper_engaged != b->damper_engaged || a->leak_area_m2 != b->leak_area_m2;
}

/* ---- the real-time kind ---- */

static int rt_setup(struct pam_plant *pl, struct pam_error *err)
{
	(void)pl;
	(void)err;
	return PAM_OK;
}

static int rt_period(struct pam_plant *pl, double dt)
{
	const uint64_t rhs0 = pl->rt.rhs_evals, steps0 = pl->rt.rk4_steps + pl->rt.implicit_steps;
	const uint64_t events0 = pl->rt.stop_events, impl0 = pl->rt.implicit_steps;
	const uint64_t split0 = pl->rt.split_steps;
	const int rc = pam_rt_advance(&pl->model, &pl->in, &pl->state, dt, pl->cfg.h_max_s, &pl->rt,
				      pl->solver_msg, sizeof pl->solver_msg);
	pl->stats.rhs_evals += pl->rt.rhs_evals - rhs0;
	pl->stats.internal_steps += pl->rt.rk4_steps + pl->rt.implicit_steps - steps0;
	pl->stats.stop_events += pl->rt.stop_events - events0;
	pl->stats.implicit_steps += pl->rt.implicit_steps - impl0;
	pl->stats.split_steps += pl->rt.split_steps - split0;
	return rc;
}

static void rt_print_stats(const struct pam_plant *pl, FILE *out)
{
	const struct pam_rt_counters *c = &pl->rt;
	fprintf(out,
		"Real-time integrator (RK4 / backward Euler by stiffness)\n"
		"RK4 steps             = %llu\n"
		"RK4 steps shortened   = %llu\n"
		"RK4 steps redone      = %llu\n"
		"Backward Euler steps  = %llu\n"
		"RHS evals             = %llu\n"
		"Stop events           = %llu\n"
		"Stop events unlocated = %llu\n",
		(unsigned long long)c->rk4_steps, (unsigned long long)c->split_steps,
		(unsigned long long)c->rk4_redone, (unsigned long long)c->implicit_steps,
		(unsigned long long)c->rhs_evals, (unsigned long long)c->stop_events,
		(unsigned long long)c->events_unlocated);
}

static const struct pam_integrator_ops rt_kind = {
	.name = "rt",
	.setup = rt_setup,
	.period = rt_period,
	.invalidate = NULL,
	.print_stats = rt_print_stats,
	.destroy = NULL,
};

static const struct pam_integrator_ops *kind_ops(enum pam_integrator_kind kind)
{
	return kind == PAM_INTEG_RT ? &rt_kind : pam_sundials_kind_ops(kind);
}

/* ---- the step ---- */

int pam_plant_step(struct pam_plant *pl, const struct pam_inputs *in, double dt_s,
		   struct pam_error *err)
{
	if (pl == NULL || in == NULL)
		return pam_set_error(err, PAM_ERR_INPUT, "plant or inputs: NULL");
	int rc = check_inputs(pl, in, dt_s, err);
	if (rc != PAM_OK) {
		pl->stats.rejected_inputs++;
		return rc;
	}

	const struct pam_state start = pl->state;
	const struct pam_inputs start_in = pl->in;
	const bool start_have = pl->have_inputs;
	const double t0 = pl->state.t_s;

	pl->inputs_changed = !pl->have_inputs || inputs_differ(&pl->in, in);
	pl->in = *in;
	pl->have_inputs = true;
	double y[3] = {pl->state.x_m, pl->state.v_m_s, pl->state.p_Pa};
	const enum pam_contact contact_before = pl->state.contact;
	if (pam_contact_settle(&pl->model, &pl->in, y, &pl->state.contact)) {
		pl->state.x_m = y[0], pl->state.v_m_s = y[1];
		pl->inputs_changed = true;
		if (pl->state.contact != contact_before)
			pl->stats.stop_events++;
	}
	pl->solver_msg[0] = '\0';
	const int flag = pl->ops->period(pl, dt_s);
	const struct pam_state *s = &pl->state;
	if (flag >= 0 && !(isfinite(s->x_m) && isfinite(s->v_m_s) && isfinite(s->p_Pa) &&
			   s->p_Pa > 0.0)) {
		snprintf(pl->solver_msg, sizeof pl->solver_msg,
			 "non-finite or non-positive state (x %g, v %g, p %g)", s->x_m, s->v_m_s,
			 s->p_Pa);
		goto out_restore;
	}
	if (flag < 0)
		goto out_restore;
	pl->state.t_s = t0 + dt_s;
	pl->stats.periods++;
	return PAM_OK;

out_restore:
	pl->state = start;
	pl->in = start_in;
	pl->have_inputs = start_have;
	if (pl->ops->invalidate)
		pl->ops->invalidate(pl);
	return pam_set_error(err, PAM_ERR_SOLVER, "plant step at t = %.6f s failed (flag %d): %s",
			     t0, flag, pl->solver_msg[0] ? pl->solver_msg : "solver error");
}

/* ---- lifecycle ---- */

static int check_cfg(const struct pam_integrator_cfg *c, struct pam_error *err)
{
	if ((unsigned)c->kind >= PAM_INTEG_KIND_COUNT)
		return pam_set_error(err, PAM_ERR_PARAM,
			       "integrator kind = %d: must be 0..%d (rt, erk-rk4, erk-dp, "
			       "erk-adaptive, cvode-bdf, cvode-adams)",
			       (int)c->kind, PAM_INTEG_KIND_COUNT - 1);
	if (!(c->h_max_s >= 1e-6 && c->h_max_s <= 0.1))
		return pam_set_error(err, PAM_ERR_PARAM, "h_max = %g s: must be in [1e-06, 0.1] s",
			       c->h_max_s);
	if (!(c->rtol >= 1e-14 && c->rtol <= 1e-2))
		return pam_set_error(err, PAM_ERR_PARAM, "rtol = %g: must be in [1e-14, 0.01]",
			       c->rtol);
	if (!(c->atol_scale > 0.0 && c->atol_scale <= 1e6))
		return pam_set_error(err, PAM_ERR_PARAM, "atol_scale = %g: must be in (0, 1e+06]",
			       c->atol_scale);
	return PAM_OK;
}

int pam_plant_create(const struct pam_params *params,
		     const struct pam_integrator_cfg *cfg, struct pam_plant **out,
		     struct pam_error *err)
{
	struct pam_integrator_cfg def;
	int rc;

	if (out == NULL)
		return pam_set_error(err, PAM_ERR_PARAM, "out: NULL");
	*out = NULL;
	rc = pam_params_validate(params, err);
	if (rc != PAM_OK)
		return rc;
	if (cfg == NULL) {
		pam_integrator_cfg_default(&def);
		cfg = &def;
	}
	rc = check_cfg(cfg, err);
	if (rc != PAM_OK)
		return rc;

	struct pam_plant *pl = calloc(1, sizeof *pl);
	if (pl == NULL)
		return pam_set_error(err, PAM_ERR_NOMEM, "plant: out of memory");
	pam_model_init(&pl->model, params);
	pl->cfg = *cfg;
	pl->ops = kind_ops(cfg->kind);
	pam_inputs_default(params, &pl->in);
	rc = pam_plant_reset(pl, NULL, err);
	if (rc == PAM_OK)
		rc = pl->ops->setup(pl, err);
	if (rc != PAM_OK)
		goto out_destroy;

	/* Warm up: SUNDIALS allocates some work memory lazily at the first
	 * evolve; do it here so that stepping allocates nothing afterwards. */
	struct pam_inputs warm;
	pam_inputs_default(params, &warm);
	warm.valve = PAM_VALVE_FILL;
	rc = pam_plant_step(pl, &warm, 1e-3, err);
	if (rc == PAM_OK)
		rc = pam_plant_reset(pl, NULL, err);
	if (rc != PAM_OK)
		goto out_destroy;
	memset(&pl->stats, 0, sizeof pl->stats);
	memset(&pl->rt, 0, sizeof pl->rt);
	pl->have_inputs = false;
	*out = pl;
	return PAM_OK;

out_destroy:
	pam_plant_destroy(pl);
	return rc;
}

void pam_plant_destroy(struct pam_plant *pl)
{
	if (pl == NULL)
		return;
	if (pl->ops && pl->ops->destroy)
		pl->ops->destroy(pl);
	free(pl);
}

int pam_plant_reset(struct pam_plant *pl, const struct pam_state *s,
		    struct pam_error *err)
{
	if (pl == NULL)
		return pam_set_error(err, PAM_ERR_INPUT, "plant: NULL");
	const double xmax = pl->model.x_max_m;
	struct pam_state rest = {
		.t_s = 0.0,
		.x_m = 0.0,
		.v_m_s = 0.0,
		.p_Pa = pl->model.p.pneu.p_atm_Pa,
		.contact = PAM_CONTACT_LOWER,
	};
	if (s == NULL)
		s = &rest;
	if (!isfinite(s->t_s))
		return pam_set_error(err, PAM_ERR_INPUT, "state t = %g s: must be finite", s->t_s);
	if (!(s->x_m >= 0.0 && s->x_m <= xmax))
		return pam_set_error(err, PAM_ERR_INPUT, "state x = %g m: must be in [0, %g] m",
			       s->x_m, xmax);
	if (!(fabs(s->v_m_s) <= 1e3))
		return pam_set_error(err, PAM_ERR_INPUT, "state x' = %g m/s: must be in [-1000, 1000]",
			       s->v_m_s);
	if (!(s->p_Pa > 0.0 && s->p_Pa <= 10.0 * pl->model.p.pneu.p_supply_Pa))
		return pam_set_error(err, PAM_ERR_INPUT, "state p = %g Pa: must be in (0, %g] Pa",
			       s->p_Pa, 10.0 * pl->model.p.pneu.p_supply_Pa);
	if ((unsigned)s->contact > PAM_CONTACT_UPPER)
		return pam_set_error(err, PAM_ERR_INPUT, "state contact = %d: must be 0..2",
			       (int)s->contact);
	if (s->contact == PAM_CONTACT_LOWER && (s->x_m != 0.0 || s->v_m_s != 0.0))
		return pam_set_error(err, PAM_ERR_INPUT,
			       "state contact = LOWER needs x = 0 and x' = 0 (x %g, x' %g)",
			       s->x_m, s->v_m_s);
	if (s->contact == PAM_CONTACT_UPPER && (s->x_m != xmax || s->v_m_s != 0.0))
		return pam_set_error(err, PAM_ERR_INPUT,
			       "state contact = UPPER needs x = %g m and x' = 0 (x %g, x' %g)",
			       xmax, s->x_m, s->v_m_s);
	pl->state = *s;
	if (pl->ops->invalidate)
		pl->ops->invalidate(pl);
	return PAM_OK;
}

const struct pam_state *pam_plant_state(const struct pam_plant *pl)
{
	return &pl->state;
}

const struct pam_params *pam_plant_params(const struct pam_plant *pl)
{
	return &pl->model.p;
}

void pam_plant_outputs(const struct pam_plant *pl, struct pam_outputs *o)
{
	const struct pam_model *m = &pl->model;
	const struct pam_state *s = &pl->state;
	struct pam_geometry g;
	struct pam_force_terms ft;
	const double y[3] = {s->x_m, s->v_m_s, s->p_Pa};
	double yd[3];

	pam_geometry_eval(&m->p.muscle, &m->mc, s->x_m, &g);
	pam_force_terms_eval(&m->p.muscle, &m->mc, &g, &ft);
	pam_rhs(m, &pl->in, s->contact, y, yd);
	o->t_s = s->t_s;
	o->x_m = s->x_m;
	o->v_m_s = s->v_m_s;
	o->a_m_s2 = yd[1];
	o->p_Pa = s->p_Pa;
	o->force_N = pam_force_from_terms(&m->p.muscle, &ft, s->p_Pa, m->p.pneu.p_atm_Pa);
	o->diameter_m = g.D_m;
	o->alpha_rad = pam_geometry_alpha(&g);
	o->volume_m3 = g.V_m3;
	o->arm_position_m = m->p.manip.K * s->x_m;
	o->arm_velocity_m_s = m->p.manip.K * s->v_m_s;
	o->arm_accel_m_s2 = m->p.manip.K * yd[1];
	o->damper_force_N = pam_damper_force(&m->p.manip, pl->in.damper_engaged, s->v_m_s);
	o->mass_flow_kg_s = pam_valve_mass_flow(m, pl->in.valve, pl->in.valve_u,
						pl->in.leak_area_m2, s->p_Pa);
	o->contact = s->contact;
}

void pam_plant_get_stats(const struct pam_plant *pl, struct pam_plant_stats *out)
{
	*out = pl->stats;
}

void pam_plant_print_solver_stats(const struct pam_plant *pl, FILE *out)
{
	pl->ops->print_stats(pl, out);
}

const struct pam_integrator_cfg *pam_plant_integrator(const struct pam_plant *pl)
{
	return &pl->cfg;
}
