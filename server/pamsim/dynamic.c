/* dynamic.c - one time-stepped scenario with the user's options (dynamic.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "dynamic.h"
#include "pam_presets.h"

struct pam_headline g_headline; /* large: static storage */

void scenario_params(const struct pam_scenario *sc, const struct run_opts *o,
			    const char *extra_set, struct pam_params *params)
{
	struct pam_error err = {0};
	pam_params_table5(params);
	if (pam_scenario_apply_sets(sc, params, &err) != PAM_OK)
		die("scenario %s: %s", sc->name, err.msg);
	apply_sets(o, params);
	if (extra_set) {
		struct run_opts one;
		run_opts_init(&one);
		add_set(&one, extra_set);
		apply_sets(&one, params);
	}
}

int run_dynamic(const struct pam_scenario *sc, const struct run_opts *o,
		       const char *extra_set, const char *csv_path, struct pam_run_result *res)
{
	struct pam_params params;
	struct pam_run_cfg cfg;
	struct pam_error err = {0};

	scenario_params(sc, o, extra_set, &params);
	pam_run_cfg_default(&cfg);
	cfg.rate_hz = o->rate_hz;
	cfg.integ = o->integ;
	cfg.verbose = o->verbose ? stderr : NULL;
	FILE *csv = csv_path ? open_out(csv_path) : NULL;
	cfg.csv = csv;
	const int rc = pam_scenario_run(sc, &params, &cfg, &g_headline, res, &err);
	if (csv)
		fclose(csv);
	if (rc == PAM_ERR_INPUT || rc == PAM_ERR_PARAM)
		die("scenario %s: %s", sc->name, err.msg);
	if (rc != PAM_OK) {
		fprintf(stderr, "pamsim: scenario %s: %s\n", sc->name, err.msg);
		exit(1);
	}
	return 0;
}

static void human_row(const char *key, double ours, double paper)
{
	char a[32], b[32];
	if (isfinite(ours))
		snprintf(a, sizeof a, "%.4f", ours);
	else
		snprintf(a, sizeof a, "-");
	if (isfinite(paper))
		snprintf(b, sizeof b, "%.2f", paper);
	else
		snprintf(b, sizeof b, "-");
	printf("  %-42s %10s %10s\n", key, a, b);
}

void print_dynamic_human(const struct pam_scenario *sc, const struct pam_run_result *r)
{
	const struct pam_paper_headline *ph = &pam_paper_headline;
	const double sep = isfinite(r->fig.peak_arm_velocity_after_separation_m_s)
				   ? (sc->damper_always ? ph->peak_after_separation_damped_m_s
							: ph->peak_after_separation_m_s)
				   : NAN;

	printf("%s - %s\n", sc->name, sc->figure);
	printf("  %-42s %10s %10s\n", "figure", "pamsim", "paper");
	human_row("max_arm_position_m", r->fig.max_arm_position_m, ph->max_arm_position_m);
	human_row("max_arm_velocity_m_s", r->fig.max_arm_velocity_m_s, ph->max_arm_velocity_m_s);
	human_row("lift_time_s", r->fig.lift_time_s, ph->lift_time_s);
	human_row("lower_time_s", r->fig.lower_time_s,
		  isfinite(r->fig.lower_time_s) ? ph->lower_time_s : NAN);
	human_row("peak_arm_velocity_after_separation_m_s",
		  r->fig.peak_arm_velocity_after_separation_m_s, sep);
}

