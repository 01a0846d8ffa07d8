/* scenario.h - the paper's time-domain scenarios as data plus one runner
 * that steps the plant at a fixed rate, feeds the headline figures and
 * optionally writes a CSV trace. A per-period hook lets a caller change the
 * inputs before each step (e.g. a safety layer engaging the damper;
 * `separation-triggered` runs the server's own period instead: safety_run.c). */
#ifndef PAMSIM_SCENARIO_H
#define PAMSIM_SCENARIO_H

#include <stdbool.h>
#include <stdio.h>

#include "pam_headline.h"
#include "pam_plant.h"

enum pam_scenario_kind {
	PAM_SCN_DYNAMIC = 0,        /* time run: lift-lower, separation, ... */
	PAM_SCN_OPERATOR_FORCE = 1, /* Section 3.3 statics, Figs. 8-10 */
	PAM_SCN_TABLE6 = 2,         /* Table 6 theory rows */
};

#define PAM_SCENARIO_MAX_SETS 4

struct pam_scenario {
	const char *name;
	const char *figure;     /* the paper's figure it reproduces, plot titles */
	enum pam_scenario_kind kind;
	double t_end_s;
	double t_fill_s;        /* valve to FILL (before: HOLD); NAN = never */
	double t_exhaust_s;     /* valve to EXHAUST; NAN = never */
	double t_separation_s;  /* load drops to load_after_kg; NAN = never */
	double load_after_kg;
	bool damper_always;     /* hydraulic damper engaged the whole run */
	/* the scenario's own parameter overrides ("k1=1300"), applied before
	 * the user's --set */
	const char *sets[PAM_SCENARIO_MAX_SETS];
	/* run through the server's period logic with the safety layer
	 * (safety_run.h): the damper is engaged only when it trips */
	bool safety_layer;
};

extern const struct pam_scenario pam_scenarios[];
extern const int pam_scenario_count;
const struct pam_scenario *pam_scenario_find(const char *name);

/* Called before every step with the state at the period start and the
 * inputs the scenario schedules; may change *in. Non-zero aborts the run. */
typedef int (*pam_scenario_hook_fn)(void *user, const struct pam_outputs *now,
				    struct pam_inputs *in);

struct pam_run_cfg {
	double rate_hz;                 /* 1000 by default */
	struct pam_integrator_cfg integ;
	FILE *csv;                      /* trace, or NULL */
	pam_scenario_hook_fn hook;      /* or NULL */
	void *hook_user;
	FILE *verbose;                  /* SUNDIALS statistics at the end, or NULL */
};
void pam_run_cfg_default(struct pam_run_cfg *cfg);

struct pam_run_result {
	struct pam_headline_figures fig;
	struct pam_plant_stats stats;
	double max_arm_velocity_m_s;    /* over the whole run */
	double wall_s;                  /* wall-clock time of the run */
	long periods;
};

/* Apply the scenario's own overrides to *params. */
int pam_scenario_apply_sets(const struct pam_scenario *sc, struct pam_params *params,
			    struct pam_error *err);

/* Run a PAM_SCN_DYNAMIC scenario on params (the scenario's sets already
 * applied). hl is caller storage (it is large); it holds the trace figures. */
int pam_scenario_run(const struct pam_scenario *sc, const struct pam_params *params,
		     const struct pam_run_cfg *cfg, struct pam_headline *hl,
		     struct pam_run_result *res, struct pam_error *err);

/* The inputs the scenario schedules for the period starting at t. */
void pam_scenario_inputs(const struct pam_scenario *sc, const struct pam_params *params,
			 double t_s, struct pam_inputs *in);

#endif /* PAMSIM_SCENARIO_H */
