/* integrator.c - pam_plant_step(): advances the plant by exactly one period
 * with SUNDIALS. Default (real time): ARKODE ERKStep Dormand-Prince 5(4) at a
 * fixed step h = dt / ceil(dt / h_max) (smaller while the hydraulic damper
 * makes the motion stiff, see stable_step()), restarted at every period boundary
 * (inputs are held over a period, so each boundary is a potential
 * discontinuity). The stops (landing on x = 0, hitting x_max) and lift-off /
 * leaving the upper stop are root functions inside the period: at a root the
 * state is clamped, the contact mode switched and the integration restarted
 * there. Offline kinds (adaptive ERK, CVODE BDF / Adams) share the code.
 * RT-SAFE: after pam_plant_create() returns, stepping allocates nothing
 * (tests/unit/plant/test_alloc.c counts malloc calls); no I/O, no locks. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "pam_model.h"
#include "pam_plant.h"

/* A stop root fires DELTA beyond the stop so that g is never exactly zero at
 * a restart on the stop (SUNDIALS would deactivate such a root). */
#define STOP_DELTA_M 1e-12
#define MAX_EVENTS_PER_PERIOD 16
#define MAX_STEPS_PER_CALL 500000L
#define DT_MIN_S 1e-5
#define DT_MAX_S 0.1
#define LOAD_MAX_KG 1e4
#define Q_MAX_N 1e5
#define LEAK_MAX_M2 1e-2

struct pam_plant {
	struct pam_model model;
	struct pam_integrator_cfg cfg;
	struct pam_state state;
	struct pam_inputs in; /* held over the current period; the RHS reads it */
	bool have_inputs;
	bool need_reset;
	double h_fixed_s;
	SUNContext ctx;
	N_Vector y;
	N_Vector atol;
	void *mem; /* ERKStep or CVODE memory */
	SUNMatrix A;
	SUNLinearSolver LS;
	bool is_cvode;
	long nst_mark; /* solver step counter at the last accounting */
	struct pam_plant_stats stats;
	char solver_msg[160];
};


void pam_integrator_cfg_default(struct pam_integrator_cfg *out)
{
	out->kind = PAM_INTEG_ERK_FIXED;
	out->h_max_s = 1e-3;
	out->rtol = 1e-6;
	out->atol_scale = 1.0;
	out->erk_table = PAM_ERK_CLASSIC_RK4;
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

/* ---- SUNDIALS callbacks ---- */

static int rhs_cb(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
	struct pam_plant *pl = user;
	(void)t;
	pl->stats.rhs_evals++;
	pam_rhs(&pl->model, &pl->in, pl->state.contact, N_VGetArrayPointer(y),
		N_VGetArrayPointer(ydot));
	return 0;
}

static int roots_cb(sunrealtype t, N_Vector y, sunrealtype *g, void *user)
{
	struct pam_plant *pl = user;
	const double *yv = N_VGetArrayPointer(y);
	(void)t;
	switch (pl->state.contact) {
	case PAM_CONTACT_LOWER: /* lift-off when the net force at rest turns upward */
		g[0] = pam_rest_force(&pl->model, &pl->in, 0.0, yv[2]);
		g[1] = 1.0;
		break;
	case PAM_CONTACT_UPPER: /* leave the contraction limit when it turns downward */
		g[0] = pam_rest_force(&pl->model, &pl->in, pl->model.x_max_m, yv[2]);
		g[1] = 1.0;
		break;
	case PAM_CONTACT_NONE:
	default: /* landing on x = 0, hitting x = x_max */
		g[0] = yv[0] + STOP_DELTA_M;
		g[1] = pl->model.x_max_m + STOP_DELTA_M - yv[0];
		break;
	}
	return 0;
}

static void err_cb(int error_code, const char *module, const char *function, char *msg,
		   void *user)
{
	struct pam_plant *pl = user;
	snprintf(pl->solver_msg, sizeof pl->solver_msg, "%s %s (%d): %s", module, function,
		 error_code, msg);
}

/* ---- solver control ---- */

static void set_root_directions(struct pam_plant *pl)
{
	int dir[2] = {-1, -1};
	if (pl->state.contact == PAM_CONTACT_LOWER)
		dir[0] = +1, dir[1] = 0;
	else if (pl->state.contact == PAM_CONTACT_UPPER)
		dir[0] = -1, dir[1] = 0;
	if (pl->is_cvode)
		(void)CVodeSetRootDirection(pl->mem, dir);
	else
		(void)ERKStepSetRootDirection(pl->mem, dir);
}

static void load_state(struct pam_plant *pl)
{
	double *yv = N_VGetArrayPointer(pl->y);
	yv[0] = pl->state.x_m;
	yv[1] = pl->state.v_m_s;
	yv[2] = pl->state.p_Pa;
}

static int solver_restart(struct pam_plant *pl, double t)
{
	int flag;

	load_state(pl);
	if (pl->is_cvode) {
		flag = CVodeReInit(pl->mem, t, pl->y);
		pl->nst_mark = 0;
	} else {
		flag = ERKStepReset(pl->mem, t, pl->y);
	}
	if (flag < 0)
		return flag;
	set_root_directions(pl);
	pl->need_reset = false;
	return 0;
}

static long solver_steps(struct pam_plant *pl)
{
	long n = 0;
	if (pl->is_cvode)
		(void)CVodeGetNumSteps(pl->mem, &n);
	else
		(void)ERKStepGetNumSteps(pl->mem, &n);
	return n;
}

static int solver_advance(struct pam_plant *pl, double t_end, double *t_ret, bool *root)
{
	int flag;
	sunrealtype tr = 0.0;

	*root = false;
	if (pl->is_cvode) {
		flag = CVodeSetStopTime(pl->mem, t_end);
		if (flag >= 0)
			flag = CVode(pl->mem, t_end, pl->y, &tr, CV_NORMAL);
		*root = flag == CV_ROOT_RETURN;
	} else {
		flag = ERKStepSetStopTime(pl->mem, t_end);
		if (flag >= 0)
			flag = ERKStepEvolve(pl->mem, t_end, pl->y, &tr, ARK_NORMAL);
		*root = flag == ARK_ROOT_RETURN;
	}
	const long nst = solver_steps(pl);
	pl->stats.internal_steps += (uint64_t)(nst - pl->nst_mark);
	pl->nst_mark = nst;
	*t_ret = tr;
	return flag;
}

/* Make the contact mode consistent with the state at a period start (inputs
 * may have changed: a load drop lifts the arm off, an exhaust releases the
 * upper stop). Returns true if anything changed. */
static bool settle_contact(struct pam_plant *pl)
{
	struct pam_state *s = &pl->state;
	const double xmax = pl->model.x_max_m;
	const enum pam_contact before = s->contact;

	switch (s->contact) {
	case PAM_CONTACT_NONE:
		if (s->x_m <= 0.0 && s->v_m_s <= 0.0) {
			s->x_m = 0.0, s->v_m_s = 0.0;
			if (pam_rest_force(&pl->model, &pl->in, 0.0, s->p_Pa) <= 0.0) {
				s->contact = PAM_CONTACT_LOWER;
				pl->stats.stop_events++;
			}
			return true;
		}
		if (s->x_m >= xmax && s->v_m_s >= 0.0) {
			s->x_m = xmax, s->v_m_s = 0.0;
			if (pam_rest_force(&pl->model, &pl->in, xmax, s->p_Pa) >= 0.0) {
				s->contact = PAM_CONTACT_UPPER;
				pl->stats.stop_events++;
			}
			return true;
		}
		return false;
	case PAM_CONTACT_LOWER:
		if (pam_rest_force(&pl->model, &pl->in, 0.0, s->p_Pa) > 0.0)
			s->contact = PAM_CONTACT_NONE;
		break;
	case PAM_CONTACT_UPPER:
		if (pam_rest_force(&pl->model, &pl->in, xmax, s->p_Pa) < 0.0)
			s->contact = PAM_CONTACT_NONE;
		break;
	}
	if (s->contact != before)
		pl->stats.stop_events++;
	return s->contact != before;
}

/* A root inside the period: clamp onto the stop (plastic: x' = 0) or release it. */
static void handle_stop_event(struct pam_plant *pl, double t)
{
	struct pam_state *s = &pl->state;
	const double *yv = N_VGetArrayPointer(pl->y);
	const double xmax = pl->model.x_max_m;
	int found[2] = {0, 0};

	if (pl->is_cvode)
		(void)CVodeGetRootInfo(pl->mem, found);
	else
		(void)ERKStepGetRootInfo(pl->mem, found);
	s->t_s = t;
	s->x_m = yv[0];
	s->v_m_s = yv[1];
	s->p_Pa = yv[2];
	switch (s->contact) {
	case PAM_CONTACT_NONE:
		if (found[0]) { /* landing on the rigid lower stop */
			s->x_m = 0.0, s->v_m_s = 0.0;
			s->contact = pam_rest_force(&pl->model, &pl->in, 0.0, s->p_Pa) > 0.0
					     ? PAM_CONTACT_NONE
					     : PAM_CONTACT_LOWER;
		} else if (found[1]) { /* hitting the contraction limit */
			s->x_m = xmax, s->v_m_s = 0.0;
			s->contact = pam_rest_force(&pl->model, &pl->in, xmax, s->p_Pa) < 0.0
					     ? PAM_CONTACT_NONE
					     : PAM_CONTACT_UPPER;
		}
		break;
	case PAM_CONTACT_LOWER: /* lift-off */
		s->x_m = 0.0, s->v_m_s = 0.0;
		s->contact = PAM_CONTACT_NONE;
		break;
	case PAM_CONTACT_UPPER: /* leaving the upper stop */
		s->x_m = xmax, s->v_m_s = 0.0;
		s->contact = PAM_CONTACT_NONE;
		break;
	}
	pl->stats.stop_events++;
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

/* ---- the step ---- */

/* The largest fixed step that keeps the explicit method stable. The
 * hydraulic damper makes the motion stiff: d(P_D)/dx' = 2 k1 c^2 |x'| (c = 1
 * on the muscle, K on the arm) over the moved mass mu (m_M + m), e.g. about
 * 7700 1/s right after a separation with the damper on X_M'. Dormand-Prince
 * is stable to h lambda ~ 3.3 on the negative real axis; keep h lambda <= 2,
 * with |x'| taken 50 % above its value at the period start (the arm may
 * still accelerate within the period). Without the damper h_max rules. */
static double stable_step(const struct pam_plant *pl, const struct pam_inputs *in)
{
	const struct pam_manipulator *mp = &pl->model.p.manip;
	double h = pl->cfg.h_max_s;
	if (!in->damper_engaged || mp->k1_N_s2_per_m2 <= 0.0)
		return h;
	const double c = mp->damper_velocity == PAM_DAMPER_ON_ARM ? mp->K : 1.0;
	const double mass = pl->model.inertia_mu * (mp->moving_kg + in->load_kg);
	const double v = 1.5 * fabs(pl->state.v_m_s) + 0.01;
	const double lambda = (mp->h_N_s_per_m + 2.0 * mp->k1_N_s2_per_m2 * c * c * v) / mass;
	const double h_stable = 2.0 / lambda;
	return h_stable < h ? h_stable : h;
}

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
	const bool changed = !pl->have_inputs || inputs_differ(&pl->in, in);
	const double t0 = pl->state.t_s;
	const double t_end = t0 + dt_s;
	int flag = 0;

	pl->in = *in;
	pl->have_inputs = true;
	bool restart = settle_contact(pl) || changed || pl->need_reset;
	if (pl->cfg.kind == PAM_INTEG_ERK_FIXED) {
		const double h = dt_s / ceil(dt_s / stable_step(pl, in) - 1e-9);
		if (h != pl->h_fixed_s) {
			flag = ERKStepSetFixedStep(pl->mem, h);
			if (flag < 0)
				goto out_restore;
			pl->h_fixed_s = h;
			restart = true;
		}
		/* No restart when nothing changed: the method's last stage carries
		 * over (FSAL), which is what a continuous run would do anyway. */
	}
	if (restart) {
		flag = solver_restart(pl, t0);
		if (flag < 0)
			goto out_restore;
	}

	for (int events = 0;; events++) {
		double t_ret = t0;
		bool root = false;

		flag = solver_advance(pl, t_end, &t_ret, &root);
		if (flag < 0)
			goto out_restore;
		if (!root)
			break;
		if (events >= MAX_EVENTS_PER_PERIOD) {
			snprintf(pl->solver_msg, sizeof pl->solver_msg,
				 "more than %d stop events in one period", MAX_EVENTS_PER_PERIOD);
			flag = -1;
			goto out_restore;
		}
		handle_stop_event(pl, t_ret);
		flag = solver_restart(pl, t_ret);
		if (flag < 0)
			goto out_restore;
	}

	const double *yv = N_VGetArrayPointer(pl->y);
	pl->state.t_s = t_end;
	pl->state.x_m = yv[0];
	pl->state.v_m_s = yv[1];
	pl->state.p_Pa = yv[2];
	if (!(isfinite(yv[0]) && isfinite(yv[1]) && isfinite(yv[2]) && yv[2] > 0.0)) {
		snprintf(pl->solver_msg, sizeof pl->solver_msg,
			 "non-finite or non-positive state (x %g, v %g, p %g)", yv[0], yv[1],
			 yv[2]);
		flag = -1;
		goto out_restore;
	}
	pl->stats.periods++;
	return PAM_OK;

out_restore:
	pl->state = start;
	pl->in = start_in;
	pl->have_inputs = start_have;
	pl->need_reset = true;
	return pam_set_error(err, PAM_ERR_SOLVER, "plant step at t = %.6f s failed (flag %d): %s",
		       t0, flag, pl->solver_msg[0] ? pl->solver_msg : "solver error");
}

/* ---- lifecycle ---- */

static int check_cfg(const struct pam_integrator_cfg *c, struct pam_error *err)
{
	if ((unsigned)c->kind > PAM_INTEG_CVODE_ADAMS)
		return pam_set_error(err, PAM_ERR_PARAM,
			       "integrator kind = %d: must be 0..3 (erk-fixed, erk-adaptive, "
			       "cvode-bdf, cvode-adams)",
			       (int)c->kind);
	if (!(c->h_max_s >= 1e-6 && c->h_max_s <= 0.1))
		return pam_set_error(err, PAM_ERR_PARAM, "h_max = %g s: must be in [1e-06, 0.1] s",
			       c->h_max_s);
	if (!(c->rtol >= 1e-14 && c->rtol <= 1e-2))
		return pam_set_error(err, PAM_ERR_PARAM, "rtol = %g: must be in [1e-14, 0.01]",
			       c->rtol);
	if ((unsigned)c->erk_table > PAM_ERK_CLASSIC_RK4)
		return pam_set_error(err, PAM_ERR_PARAM,
			       "erk_table = %d: must be 0 (Dormand-Prince) or 1 (classic RK4)",
			       (int)c->erk_table);
	if (!(c->atol_scale > 0.0 && c->atol_scale <= 1e6))
		return pam_set_error(err, PAM_ERR_PARAM, "atol_scale = %g: must be in (0, 1e+06]",
			       c->atol_scale);
	return PAM_OK;
}

static int setup_erk(struct pam_plant *pl)
{
	const bool fixed = pl->cfg.kind == PAM_INTEG_ERK_FIXED;
	/* the table applies to the fixed step; adaptive stepping needs the
	 * embedded error estimate of Dormand-Prince */
	const enum pam_erk_table table = fixed ? pl->cfg.erk_table : PAM_ERK_DORMAND_PRINCE;
	int flag;

	pl->mem = ERKStepCreate(rhs_cb, 0.0, pl->y, pl->ctx);
	if (pl->mem == NULL)
		return -1;
	if ((flag = ERKStepSetErrHandlerFn(pl->mem, err_cb, pl)) < 0 ||
	    (flag = ERKStepSetUserData(pl->mem, pl)) < 0 ||
	    (table == PAM_ERK_DORMAND_PRINCE &&
	     (flag = ERKStepSetTableNum(pl->mem, ARKODE_DORMAND_PRINCE_7_4_5)) < 0) ||
	    (flag = ERKStepSVtolerances(pl->mem, pl->cfg.rtol, pl->atol)) < 0 ||
	    (flag = ERKStepSetMaxNumSteps(pl->mem, MAX_STEPS_PER_CALL)) < 0 ||
	    (flag = ERKStepRootInit(pl->mem, 2, roots_cb)) < 0 ||
	    (flag = ERKStepSetNoInactiveRootWarn(pl->mem)) < 0)
		return flag;
	/* Cubic Hermite dense output (y and y' at both ends of a step) is enough
	 * to locate the stop events; the default quintic costs extra work. */
	if ((flag = ERKStepSetInterpolantDegree(pl->mem, 3)) < 0)
		return flag;
	if (fixed) {
		pl->h_fixed_s = pl->cfg.h_max_s;
		if ((flag = ERKStepSetFixedStep(pl->mem, pl->h_fixed_s)) < 0)
			return flag;
	}
	if (table == PAM_ERK_CLASSIC_RK4) {
		/* classic RK4 as a custom Butcher table (no embedding: fixed step only) */
		static const sunrealtype c4[4] = {0.0, 0.5, 0.5, 1.0};
		static const sunrealtype A4[16] = {0, 0, 0, 0, 0.5, 0, 0, 0,
						   0, 0.5, 0, 0, 0, 0, 1.0, 0};
		static const sunrealtype b4[4] = {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6};
		ARKodeButcherTable B = ARKodeButcherTable_Create(4, 4, 0, (sunrealtype *)c4,
								 (sunrealtype *)A4, (sunrealtype *)b4,
								 NULL);
		if (B == NULL)
			return -1;
		flag = ERKStepSetTable(pl->mem, B);
		ARKodeButcherTable_Free(B);
		if (flag < 0)
			return flag;
	}
	return 0;
}

static int setup_cvode(struct pam_plant *pl)
{
	const int lmm = pl->cfg.kind == PAM_INTEG_CVODE_BDF ? CV_BDF : CV_ADAMS;
	int flag;

	pl->is_cvode = true;
	pl->mem = CVodeCreate(lmm, pl->ctx);
	if (pl->mem == NULL)
		return -1;
	if ((flag = CVodeSetErrHandlerFn(pl->mem, err_cb, pl)) < 0 ||
	    (flag = CVodeInit(pl->mem, rhs_cb, 0.0, pl->y)) < 0 ||
	    (flag = CVodeSetUserData(pl->mem, pl)) < 0 ||
	    (flag = CVodeSVtolerances(pl->mem, pl->cfg.rtol, pl->atol)) < 0 ||
	    (flag = CVodeSetMaxNumSteps(pl->mem, MAX_STEPS_PER_CALL)) < 0)
		return flag;
	pl->A = SUNDenseMatrix(3, 3, pl->ctx);
	if (pl->A == NULL)
		return -1;
	pl->LS = SUNLinSol_Dense(pl->y, pl->A, pl->ctx);
	if (pl->LS == NULL)
		return -1;
	if ((flag = CVodeSetLinearSolver(pl->mem, pl->LS, pl->A)) < 0 ||
	    (flag = CVodeRootInit(pl->mem, 2, roots_cb)) < 0 ||
	    (flag = CVodeSetNoInactiveRootWarn(pl->mem)) < 0)
		return flag;
	return 0;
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
	pam_inputs_default(params, &pl->in);

	if (SUNContext_Create(NULL, &pl->ctx) != 0) {
		rc = pam_set_error(err, PAM_ERR_NOMEM, "SUNContext_Create failed");
		goto out_free_plant;
	}
	pl->y = N_VNew_Serial(3, pl->ctx);
	pl->atol = N_VNew_Serial(3, pl->ctx);
	if (pl->y == NULL || pl->atol == NULL) {
		rc = pam_set_error(err, PAM_ERR_NOMEM, "N_VNew_Serial failed");
		goto out_free_solver;
	}
	/* Fused vector operations: without them every Runge-Kutta stage
	 * combination is a chain of N_VLinearSum calls, which for a vector of 3
	 * costs several times the right-hand side. The solver clones y, so this
	 * must come before ERKStepCreate / CVodeInit. */
	if (N_VEnableFusedOps_Serial(pl->y, SUNTRUE) != 0) {
		rc = pam_set_error(err, PAM_ERR_SOLVER, "N_VEnableFusedOps_Serial failed");
		goto out_free_solver;
	}
	/* absolute tolerances: rtol times a scale of each component */
	double *at = N_VGetArrayPointer(pl->atol);
	at[0] = cfg->atol_scale * cfg->rtol * params->muscle.L0_m;
	at[1] = cfg->atol_scale * cfg->rtol * 1.0;
	at[2] = cfg->atol_scale * cfg->rtol * params->pneu.p_atm_Pa;

	rc = pam_plant_reset(pl, NULL, err);
	if (rc != PAM_OK)
		goto out_free_solver;
	load_state(pl);
	const int flag = cfg->kind == PAM_INTEG_CVODE_BDF || cfg->kind == PAM_INTEG_CVODE_ADAMS
				 ? setup_cvode(pl)
				 : setup_erk(pl);
	if (flag < 0) {
		rc = pam_set_error(err, PAM_ERR_SOLVER, "SUNDIALS setup failed (flag %d): %s", flag,
			     pl->solver_msg);
		goto out_free_solver;
	}

	/* Warm up: SUNDIALS allocates some work memory lazily at the first
	 * evolve; do it here so that stepping allocates nothing afterwards. */
	struct pam_inputs warm;
	pam_inputs_default(params, &warm);
	warm.valve = PAM_VALVE_FILL;
	rc = pam_plant_step(pl, &warm, 1e-3, err);
	if (rc != PAM_OK)
		goto out_free_solver;
	rc = pam_plant_reset(pl, NULL, err);
	if (rc != PAM_OK)
		goto out_free_solver;
	memset(&pl->stats, 0, sizeof pl->stats);
	pl->nst_mark = solver_steps(pl);
	pl->have_inputs = false;
	*out = pl;
	return PAM_OK;

out_free_solver:
	pam_plant_destroy(pl);
	return rc;
out_free_plant:
	free(pl);
	return rc;
}

void pam_plant_destroy(struct pam_plant *pl)
{
	if (pl == NULL)
		return;
	if (pl->mem) {
		if (pl->is_cvode)
			CVodeFree(&pl->mem);
		else
			ERKStepFree(&pl->mem);
	}
	if (pl->LS)
		SUNLinSolFree(pl->LS);
	if (pl->A)
		SUNMatDestroy(pl->A);
	if (pl->atol)
		N_VDestroy(pl->atol);
	if (pl->y)
		N_VDestroy(pl->y);
	if (pl->ctx)
		SUNContext_Free(&pl->ctx);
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
	pl->need_reset = true;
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
	if (pl->is_cvode)
		(void)CVodePrintAllStats(pl->mem, out, SUN_OUTPUTFORMAT_TABLE);
	else
		(void)ERKStepPrintAllStats(pl->mem, out, SUN_OUTPUTFORMAT_TABLE);
}

const struct pam_integrator_cfg *pam_plant_integrator(const struct pam_plant *pl)
{
	return &pl->cfg;
}
