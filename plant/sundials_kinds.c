/* sundials_kinds.c - the offline integrator kinds of pam_plant_step() on
 * SUNDIALS 6.4.1: ARKODE ERKStep at a fixed step (classic RK4 or
 * Dormand-Prince 5(4)), ERKStep adaptive (Dormand-Prince, the tight
 * reference), CVODE BDF and Adams. The stops are root functions: at a root
 * the state is clamped, the contact switched and the solver restarted there.
 * ERKStep and CVODE differ only in the calls of struct solver_ops.
 * Allocation-free after create for the ERK kinds; CVODE allocates per
 * Jacobian (offline only). Explicit fixed steps are not stable for every
 * configuration: a diverging step is reported as PAM_ERR_SOLVER. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "plant_impl.h"

/* A stop root fires DELTA beyond the stop so that g is never exactly zero at
 * a restart on the stop (SUNDIALS would deactivate such a root). */
#define STOP_DELTA_M 1e-12
#define MAX_EVENTS_PER_PERIOD 16
#define MAX_STEPS_PER_CALL 500000L

/* The calls in which ERKStep and CVODE differ. */
struct solver_ops {
	int (*reinit)(void *mem, double t, N_Vector y);
	int (*set_root_direction)(void *mem, int *dir);
	int (*set_stop_time)(void *mem, double t);
	int (*evolve)(void *mem, double t_out, N_Vector y, double *t_ret); /* > 0: root */
	int (*root_info)(void *mem, int *found);
	int (*set_fixed_step)(void *mem, double h); /* NULL: adaptive only */
	long (*num_steps)(void *mem);
	void (*print_stats)(void *mem, FILE *out);
	void (*free_mem)(void **mem);
};

struct sundials_solver {
	const struct solver_ops *ops;
	SUNContext ctx;
	N_Vector y;
	N_Vector atol;
	void *mem;
	SUNMatrix A;
	SUNLinearSolver LS;
	bool need_reset;
	bool fixed_step;  /* the fixed-step ERK kinds */
	double h_fixed_s; /* their step: dt / ceil(dt / h_max) */
	long nst_mark; /* solver step counter at the last accounting */
};

/* ---- ERKStep ---- */

static int erk_reinit(void *mem, double t, N_Vector y) { return ERKStepReset(mem, t, y); }
static int erk_root_dir(void *mem, int *dir) { return ERKStepSetRootDirection(mem, dir); }
static int erk_stop(void *mem, double t) { return ERKStepSetStopTime(mem, t); }
static int erk_evolve(void *mem, double t_out, N_Vector y, double *t_ret)
{
	sunrealtype tr = 0.0;
	const int flag = ERKStepEvolve(mem, t_out, y, &tr, ARK_NORMAL);
	*t_ret = tr;
	return flag == ARK_ROOT_RETURN ? 1 : flag < 0 ? flag : 0;
}
static int erk_root_info(void *mem, int *found) { return ERKStepGetRootInfo(mem, found); }
static long erk_steps(void *mem)
{
	long n = 0;
	(void)ERKStepGetNumSteps(mem, &n);
	return n;
}
static void erk_print(void *mem, FILE *out) { (void)ERKStepPrintAllStats(mem, out, SUN_OUTPUTFORMAT_TABLE); }
static void erk_free(void **mem) { ERKStepFree(mem); }

static int erk_fixed(void *mem, double h) { return ERKStepSetFixedStep(mem, h); }

static const struct solver_ops erk_ops = {
	erk_reinit, erk_root_dir, erk_stop, erk_evolve, erk_root_info, erk_fixed, erk_steps,
	erk_print, erk_free,
};

/* ---- CVODE ---- */

static int cv_reinit(void *mem, double t, N_Vector y) { return CVodeReInit(mem, t, y); }
static int cv_root_dir(void *mem, int *dir) { return CVodeSetRootDirection(mem, dir); }
static int cv_stop(void *mem, double t) { return CVodeSetStopTime(mem, t); }
static int cv_evolve(void *mem, double t_out, N_Vector y, double *t_ret)
{
	sunrealtype tr = 0.0;
	const int flag = CVode(mem, t_out, y, &tr, CV_NORMAL);
	*t_ret = tr;
	return flag == CV_ROOT_RETURN ? 1 : flag < 0 ? flag : 0;
}
static int cv_root_info(void *mem, int *found) { return CVodeGetRootInfo(mem, found); }
static long cv_steps(void *mem)
{
	long n = 0;
	(void)CVodeGetNumSteps(mem, &n);
	return n;
}
static void cv_print(void *mem, FILE *out) { (void)CVodePrintAllStats(mem, out, SUN_OUTPUTFORMAT_TABLE); }
static void cv_free(void **mem) { CVodeFree(mem); }

static const struct solver_ops cvode_ops = {
	cv_reinit, cv_root_dir, cv_stop, cv_evolve, cv_root_info, NULL, cv_steps, cv_print,
	cv_free,
};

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

/* ---- the period ---- */

static void load_state(struct pam_plant *pl)
{
	double *yv = N_VGetArrayPointer(pl->sun->y);
	yv[0] = pl->state.x_m;
	yv[1] = pl->state.v_m_s;
	yv[2] = pl->state.p_Pa;
}

static int restart(struct pam_plant *pl, double t)
{
	struct sundials_solver *sv = pl->sun;
	int dir[2] = {-1, -1};

	load_state(pl);
	const int flag = sv->ops->reinit(sv->mem, t, sv->y);
	if (flag < 0)
		return flag;
	if (sv->ops == &cvode_ops)
		sv->nst_mark = 0; /* CVodeReInit zeroes the counter */
	if (pl->state.contact == PAM_CONTACT_LOWER)
		dir[0] = +1, dir[1] = 0;
	else if (pl->state.contact == PAM_CONTACT_UPPER)
		dir[0] = -1, dir[1] = 0;
	(void)sv->ops->set_root_direction(sv->mem, dir);
	sv->need_reset = false;
	return 0;
}

/* A root inside the period: clamp onto the stop (plastic: x' = 0) or release it. */
static void handle_stop_event(struct pam_plant *pl, double t)
{
	struct pam_state *s = &pl->state;
	const double *yv = N_VGetArrayPointer(pl->sun->y);
	const double xmax = pl->model.x_max_m;
	int found[2] = {0, 0};

	(void)pl->sun->ops->root_info(pl->sun->mem, found);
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

static int advance(struct pam_plant *pl, double t_end)
{
	struct sundials_solver *sv = pl->sun;
	int flag = sv->ops->set_stop_time(sv->mem, t_end);
	double t_ret = pl->state.t_s;
	if (flag >= 0)
		flag = sv->ops->evolve(sv->mem, t_end, sv->y, &t_ret);
	const long nst = sv->ops->num_steps(sv->mem);
	pl->stats.internal_steps += (uint64_t)(nst - sv->nst_mark);
	sv->nst_mark = nst;
	if (flag == 1)
		handle_stop_event(pl, t_ret);
	return flag;
}

static int sundials_period(struct pam_plant *pl, double dt)
{
	struct sundials_solver *sv = pl->sun;
	const double t0 = pl->state.t_s, t_end = t0 + dt;
	int flag;

	if (sv->fixed_step) {
		const double h = dt / ceil(dt / pl->cfg.h_max_s - 1e-9);
		if (h != sv->h_fixed_s) {
			if ((flag = sv->ops->set_fixed_step(sv->mem, h)) < 0)
				return flag;
			sv->h_fixed_s = h;
			sv->need_reset = true;
		}
	}
	if (pl->inputs_changed || sv->need_reset) {
		/* No restart when nothing changed: the method's last stage carries
		 * over (FSAL), which is what a continuous run would do anyway. */
		if ((flag = restart(pl, t0)) < 0)
			return flag;
	}
	for (int events = 0;; events++) {
		flag = advance(pl, t_end);
		if (flag < 0)
			return flag;
		if (flag == 0)
			break;
		if (events >= MAX_EVENTS_PER_PERIOD) {
			snprintf(pl->solver_msg, sizeof pl->solver_msg,
				 "more than %d stop events in one period", MAX_EVENTS_PER_PERIOD);
			return -1;
		}
		if ((flag = restart(pl, pl->state.t_s)) < 0)
			return flag;
	}
	const double *yv = N_VGetArrayPointer(sv->y);
	pl->state.x_m = yv[0];
	pl->state.v_m_s = yv[1];
	pl->state.p_Pa = yv[2];
	return 0;
}

static void sundials_invalidate(struct pam_plant *pl)
{
	if (pl->sun != NULL)
		pl->sun->need_reset = true;
}

static void sundials_print_stats(const struct pam_plant *pl, FILE *out)
{
	pl->sun->ops->print_stats(pl->sun->mem, out);
}

/* ---- lifecycle ---- */

static int setup_erk(struct pam_plant *pl)
{
	struct sundials_solver *sv = pl->sun;
	const enum pam_integrator_kind kind = pl->cfg.kind;
	int flag;

	sv->ops = &erk_ops;
	sv->mem = ERKStepCreate(rhs_cb, 0.0, sv->y, sv->ctx);
	if (sv->mem == NULL)
		return -1;
	if ((flag = ERKStepSetErrHandlerFn(sv->mem, err_cb, pl)) < 0 ||
	    (flag = ERKStepSetUserData(sv->mem, pl)) < 0 ||
	    (kind != PAM_INTEG_ERK_RK4 &&
	     (flag = ERKStepSetTableNum(sv->mem, ARKODE_DORMAND_PRINCE_7_4_5)) < 0) ||
	    (flag = ERKStepSVtolerances(sv->mem, pl->cfg.rtol, sv->atol)) < 0 ||
	    (flag = ERKStepSetMaxNumSteps(sv->mem, MAX_STEPS_PER_CALL)) < 0 ||
	    (flag = ERKStepRootInit(sv->mem, 2, roots_cb)) < 0 ||
	    (flag = ERKStepSetNoInactiveRootWarn(sv->mem)) < 0)
		return flag;
	/* Cubic Hermite dense output (y and y' at both ends of a step) is enough
	 * to locate the stop events; the default quintic costs extra work. */
	if ((flag = ERKStepSetInterpolantDegree(sv->mem, 3)) < 0)
		return flag;
	sv->fixed_step = kind != PAM_INTEG_ERK_ADAPTIVE;
	sv->h_fixed_s = pl->cfg.h_max_s;
	if (sv->fixed_step && (flag = ERKStepSetFixedStep(sv->mem, sv->h_fixed_s)) < 0)
		return flag;
	if (kind == PAM_INTEG_ERK_RK4) {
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
		flag = ERKStepSetTable(sv->mem, B);
		ARKodeButcherTable_Free(B);
		if (flag < 0)
			return flag;
	}
	return 0;
}

static int setup_cvode(struct pam_plant *pl)
{
	struct sundials_solver *sv = pl->sun;
	const int lmm = pl->cfg.kind == PAM_INTEG_CVODE_BDF ? CV_BDF : CV_ADAMS;
	int flag;

	sv->ops = &cvode_ops;
	sv->mem = CVodeCreate(lmm, sv->ctx);
	if (sv->mem == NULL)
		return -1;
	if ((flag = CVodeSetErrHandlerFn(sv->mem, err_cb, pl)) < 0 ||
	    (flag = CVodeInit(sv->mem, rhs_cb, 0.0, sv->y)) < 0 ||
	    (flag = CVodeSetUserData(sv->mem, pl)) < 0 ||
	    (flag = CVodeSVtolerances(sv->mem, pl->cfg.rtol, sv->atol)) < 0 ||
	    (flag = CVodeSetMaxNumSteps(sv->mem, MAX_STEPS_PER_CALL)) < 0)
		return flag;
	sv->A = SUNDenseMatrix(3, 3, sv->ctx);
	if (sv->A == NULL)
		return -1;
	sv->LS = SUNLinSol_Dense(sv->y, sv->A, sv->ctx);
	if (sv->LS == NULL)
		return -1;
	if ((flag = CVodeSetLinearSolver(sv->mem, sv->LS, sv->A)) < 0 ||
	    (flag = CVodeRootInit(sv->mem, 2, roots_cb)) < 0 ||
	    (flag = CVodeSetNoInactiveRootWarn(sv->mem)) < 0)
		return flag;
	return 0;
}

static void sundials_destroy(struct pam_plant *pl)
{
	struct sundials_solver *sv = pl->sun;
	if (sv == NULL)
		return;
	if (sv->mem && sv->ops)
		sv->ops->free_mem(&sv->mem);
	if (sv->LS)
		SUNLinSolFree(sv->LS);
	if (sv->A)
		SUNMatDestroy(sv->A);
	if (sv->atol)
		N_VDestroy(sv->atol);
	if (sv->y)
		N_VDestroy(sv->y);
	if (sv->ctx)
		SUNContext_Free(&sv->ctx);
	free(sv);
	pl->sun = NULL;
}

static int sundials_setup(struct pam_plant *pl, struct pam_error *err)
{
	const struct pam_integrator_cfg *cfg = &pl->cfg;
	const struct pam_params *params = &pl->model.p;
	struct sundials_solver *sv = calloc(1, sizeof *sv);
	if (sv == NULL)
		return pam_set_error(err, PAM_ERR_NOMEM, "SUNDIALS solver: out of memory");
	pl->sun = sv;
	sv->need_reset = true;
	if (SUNContext_Create(NULL, &sv->ctx) != 0)
		return pam_set_error(err, PAM_ERR_NOMEM, "SUNContext_Create failed");
	sv->y = N_VNew_Serial(3, sv->ctx);
	sv->atol = N_VNew_Serial(3, sv->ctx);
	if (sv->y == NULL || sv->atol == NULL)
		return pam_set_error(err, PAM_ERR_NOMEM, "N_VNew_Serial failed");
	/* Fused vector operations: without them every Runge-Kutta stage
	 * combination is a chain of N_VLinearSum calls, which for a vector of 3
	 * costs several times the right-hand side. The solver clones y, so this
	 * must come before ERKStepCreate / CVodeInit. */
	if (N_VEnableFusedOps_Serial(sv->y, SUNTRUE) != 0)
		return pam_set_error(err, PAM_ERR_SOLVER, "N_VEnableFusedOps_Serial failed");
	/* absolute tolerances: rtol times a scale of each component */
	double *at = N_VGetArrayPointer(sv->atol);
	at[0] = cfg->atol_scale * cfg->rtol * params->muscle.L0_m;
	at[1] = cfg->atol_scale * cfg->rtol * 1.0;
	at[2] = cfg->atol_scale * cfg->rtol * params->pneu.p_atm_Pa;
	load_state(pl);
	const int flag = cfg->kind == PAM_INTEG_CVODE_BDF || cfg->kind == PAM_INTEG_CVODE_ADAMS
				 ? setup_cvode(pl)
				 : setup_erk(pl);
	if (flag < 0)
		return pam_set_error(err, PAM_ERR_SOLVER, "SUNDIALS setup failed (flag %d): %s", flag,
				     pl->solver_msg);
	sv->nst_mark = sv->ops->num_steps(sv->mem);
	return PAM_OK;
}

static const struct pam_integrator_ops sundials_kind = {
	.name = "sundials",
	.setup = sundials_setup,
	.period = sundials_period,
	.invalidate = sundials_invalidate,
	.print_stats = sundials_print_stats,
	.destroy = sundials_destroy,
};

const struct pam_integrator_ops *pam_sundials_kind_ops(enum pam_integrator_kind kind)
{
	switch (kind) {
	case PAM_INTEG_ERK_RK4:
	case PAM_INTEG_ERK_DP:
	case PAM_INTEG_ERK_ADAPTIVE:
	case PAM_INTEG_CVODE_BDF:
	case PAM_INTEG_CVODE_ADAMS:
		return &sundials_kind;
	case PAM_INTEG_RT:
	default:
		return NULL;
	}
}
