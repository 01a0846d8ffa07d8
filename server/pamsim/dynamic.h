/* dynamic.h - running one time-stepped scenario with the user's options
 * (the parameter sets, rate, integrator) and printing its headline figures. */
#ifndef PAMSIM_DYNAMIC_H
#define PAMSIM_DYNAMIC_H

#include "cli.h"
#include "pam_headline.h"
#include "scenario.h"

extern struct pam_headline g_headline; /* the accumulator every run uses (large) */

/* Table 5, then the scenario's own sets, then the user's, then extra_set. */
void scenario_params(const struct pam_scenario *sc, const struct run_opts *o,
		     const char *extra_set, struct pam_params *params);
/* Runs it (CSV to csv_path if not NULL); dies on bad input, exits 1 on a failure. */
int run_dynamic(const struct pam_scenario *sc, const struct run_opts *o, const char *extra_set,
		const char *csv_path, struct pam_run_result *res);
void print_dynamic_human(const struct pam_scenario *sc, const struct pam_run_result *r);

#endif /* PAMSIM_DYNAMIC_H */
