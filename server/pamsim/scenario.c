/* scenario.c - the paper's time-domain scenarios (Figs. 4-6) and the runner
 * that steps the plant through one of them (scenario.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "scenario.h"

const struct pam_scenario pam_scenarios[] = {
	{"lift-lower", "Figs. 4-5 (Table 5): lift and lower", PAM_SCN_DYNAMIC, 6.0, 0.0, 4.0,
	 NAN, 0.0, false, {NULL}, false},
	{"separation", "Fig. 6 (red): load separation at 3 s, no damper", PAM_SCN_DYNAMIC, 4.0,
	 0.0, NAN, 3.0, 0.0, false, {NULL}, false},
	/* eq. (9) literally: P_D = k1 x'^2 sign x' on the muscle's x' */
	{"separation-damped", "Fig. 6 (blue): load separation at 3 s, damper k1 = 1300",
	 PAM_SCN_DYNAMIC, 4.0, 0.0, NAN, 3.0, 0.0, true,
	 {"k1=1300", "damper_velocity=muscle", NULL}, false},
	/* the safety layer's answer to Fig. 6: the damper engages when the
	 * separation is detected (docs/safety.md) */
	{"separation-triggered", "Fig. 6 with the safety layer: damper engaged on detection",
	 PAM_SCN_DYNAMIC, 4.0, 0.0, NAN, 3.0, 0.0, false,
	 {"k1=1300", NULL}, true},
	{"operator-force", "Figs. 8-10: operator force vs position error",
	 PAM_SCN_OPERATOR_FORCE, 0, NAN, NAN, NAN, 0, false, {NULL}, false},
	{"table6", "Table 6: contraction vs pressure, DMSP-10-400", PAM_SCN_TABLE6, 0, NAN, NAN,
	 NAN, 0, false, {NULL}, false},
};
const int pam_scenario_count = (int)(sizeof pam_scenarios / sizeof pam_scenarios[0]);

const struct pam_scenario *pam_scenario_find(const char *name)
{
	for (int i = 0; i < pam_scenario_count; i++)
		if (name && strcmp(pam_scenarios[i].name, name) == 0)
			return &pam_scenarios[i];
	return NULL;
}

void pam_run_cfg_default(struct pam_run_cfg *cfg)
{
	memset(cfg, 0, sizeof *cfg);
	cfg->rate_hz = 1000.0;
	pam_integrator_cfg_default(&cfg->integ);
}

int pam_scenario_apply_sets(const struct pam_scenario *sc, struct pam_params *params,
			    struct pam_error *err)
{
	for (int i = 0; i < PAM_SCENARIO_MAX_SETS && sc->sets[i]; i++) {
		char name[64];
		const char *eq = strchr(sc->sets[i], '=');
		if (eq == NULL || (size_t)(eq - sc->sets[i]) >= sizeof name)
			continue;
		memcpy(name, sc->sets[i], (size_t)(eq - sc->sets[i]));
		name[eq - sc->sets[i]] = '\0';
		int rc = pam_params_set(params, name, eq + 1, err);
		if (rc != PAM_OK)
			return rc;
	}
	return PAM_OK;
}

void pam_scenario_inputs(const struct pam_scenario *sc, const struct pam_params *params,
			 double t, struct pam_inputs *in)
{
	pam_inputs_default(params, in);
	if (!isnan(sc->t_exhaust_s) && t >= sc->t_exhaust_s)
		in->valve = PAM_VALVE_EXHAUST;
	else if (!isnan(sc->t_fill_s) && t >= sc->t_fill_s)
		in->valve = PAM_VALVE_FILL;
	else
		in->valve = PAM_VALVE_HOLD;
	if (!isnan(sc->t_separation_s) && t >= sc->t_separation_s)
		in->load_kg = sc->load_after_kg;
	in->damper_engaged = sc->damper_always;
}

static void csv_header(FILE *f)
{
	fputs("t_s,x_m,v_m_s,p_gauge_MPa,force_N,arm_position_m,arm_velocity_m_s,"
	      "arm_accel_m_s2,valve,load_kg,damper,contact\n",
	      f);
}

static void csv_row(FILE *f, const struct pam_outputs *o, const struct pam_inputs *in,
		    double p_atm_Pa)
{
	fprintf(f, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%s,%g,%d,%d\n", o->t_s, o->x_m,
		o->v_m_s, (o->p_Pa - p_atm_Pa) / 1e6, o->force_N, o->arm_position_m,
		o->arm_velocity_m_s, o->arm_accel_m_s2, pam_valve_mode_name(in->valve),
		in->load_kg, in->damper_engaged ? 1 : 0, (int)o->contact);
}

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int check_run(const struct pam_scenario *sc, const struct pam_run_cfg *cfg,
		     struct pam_error *err)
{
	if (sc->kind != PAM_SCN_DYNAMIC) {
		snprintf(err->msg, sizeof err->msg, "scenario %s: not a time run", sc->name);
		return err->code = PAM_ERR_INPUT;
	}
	if (!(cfg->rate_hz >= 10.0 && cfg->rate_hz <= 1e5)) {
		snprintf(err->msg, sizeof err->msg, "rate = %g Hz: must be in [10, 100000] Hz",
			 cfg->rate_hz);
		return err->code = PAM_ERR_INPUT;
	}
	return PAM_OK;
}

/* the headline's command times: the period at which an input first changes */
static void mark_commands(struct pam_headline *hl, const struct pam_inputs *in,
			  const struct pam_inputs *prev, double t)
{
	if (in->valve == PAM_VALVE_FILL && prev->valve != PAM_VALVE_FILL)
		pam_headline_command(hl, PAM_HL_FILL, t);
	if (in->valve == PAM_VALVE_EXHAUST && prev->valve != PAM_VALVE_EXHAUST)
		pam_headline_command(hl, PAM_HL_EXHAUST, t);
	if (in->load_kg < prev->load_kg)
		pam_headline_command(hl, PAM_HL_SEPARATION, t);
}

static int call_hook(const struct pam_scenario *sc, const struct pam_run_cfg *cfg,
		     const struct pam_outputs *o, struct pam_inputs *in, struct pam_error *err)
{
	if (!cfg->hook)
		return PAM_OK;
	int rc = cfg->hook(cfg->hook_user, o, in);
	if (rc != 0) {
		snprintf(err->msg, sizeof err->msg, "scenario %s: hook stopped the run at t = %g s (%d)",
			 sc->name, o->t_s, rc);
		return err->code = PAM_ERR_INPUT;
	}
	return PAM_OK;
}

/* periods + 1 samples: the CSV row of period k shows the inputs that led to
 * it (the first row its own) */
static int run_periods(const struct pam_scenario *sc, const struct pam_params *params,
		       const struct pam_run_cfg *cfg, struct pam_plant *plant, long periods,
		       struct pam_headline *hl, struct pam_run_result *res, struct pam_error *err)
{
	const double dt = 1.0 / cfg->rate_hz;
	const double pA = params->pneu.p_atm_Pa;
	struct pam_outputs o;
	struct pam_inputs in, prev;

	pam_inputs_default(params, &prev);
	prev.valve = PAM_VALVE_HOLD;
	for (long k = 0; k <= periods; k++) {
		pam_plant_outputs(plant, &o);
		const double t = o.t_s;
		pam_scenario_inputs(sc, params, t, &in);
		mark_commands(hl, &in, &prev, t);
		int rc = call_hook(sc, cfg, &o, &in, err);
		if (rc != PAM_OK)
			return rc;
		pam_headline_sample(hl, t, o.arm_position_m, o.arm_velocity_m_s);
		if (o.arm_velocity_m_s > res->max_arm_velocity_m_s)
			res->max_arm_velocity_m_s = o.arm_velocity_m_s;
		if (cfg->csv)
			csv_row(cfg->csv, &o, k == 0 ? &in : &prev, pA);
		if (k == periods)
			break;
		rc = pam_plant_step(plant, &in, dt, err);
		if (rc != PAM_OK)
			return rc;
		prev = in;
	}
	return PAM_OK;
}

static void print_stats(const struct pam_scenario *sc, struct pam_plant *plant, long periods,
			const struct pam_run_result *res, FILE *f)
{
	fprintf(f,
		"scenario %s: %ld periods, %llu internal steps, %llu RHS evaluations, "
		"%llu stop events, %.3f s wall (%.0fx real time)\n",
		sc->name, periods, (unsigned long long)res->stats.internal_steps,
		(unsigned long long)res->stats.rhs_evals, (unsigned long long)res->stats.stop_events,
		res->wall_s, sc->t_end_s / res->wall_s);
	pam_plant_print_solver_stats(plant, f);
}

int pam_scenario_run(const struct pam_scenario *sc, const struct pam_params *params,
		     const struct pam_run_cfg *cfg, struct pam_headline *hl,
		     struct pam_run_result *res, struct pam_error *err)
{
	struct pam_plant *plant = NULL;
	int rc = check_run(sc, cfg, err);
	if (rc != PAM_OK)
		return rc;
	rc = pam_plant_create(params, &cfg->integ, &plant, err);
	if (rc != PAM_OK)
		return rc;

	const long periods = lround(sc->t_end_s * cfg->rate_hz);
	const double t_start = now_s();

	memset(res, 0, sizeof *res);
	res->max_arm_velocity_m_s = -INFINITY;
	pam_headline_init(hl, NULL);
	if (cfg->csv)
		csv_header(cfg->csv);
	rc = run_periods(sc, params, cfg, plant, periods, hl, res, err);
	if (rc == PAM_OK) {
		res->wall_s = now_s() - t_start;
		res->periods = periods;
		pam_headline_figures(hl, &res->fig);
		pam_plant_get_stats(plant, &res->stats);
		if (cfg->verbose)
			print_stats(sc, plant, periods, res, cfg->verbose);
	}
	pam_plant_destroy(plant);
	return rc;
}
