/* plant_test_util.h - small helpers shared by the plant tests: run a paper
 * scenario with overrides, compare with a tolerance and print the paper's
 * number beside ours. */
#ifndef PLANT_TEST_UTIL_H
#define PLANT_TEST_UTIL_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "pam_headline.h"
#include "pam_plant.h"
#include "scenario.h"

static struct pam_headline util_headline;

/* Runs scenario `name` on Table 5 with its own sets, then `sets` (NULL-ended
 * "k=v" list), with integrator kind/rtol at rate_hz. */
static inline void util_run(const char *name, const char *const *sets,
			    enum pam_integrator_kind kind, double rtol, double rate_hz,
			    FILE *csv, struct pam_run_result *res)
{
	const struct pam_scenario *sc = pam_scenario_find(name);
	struct pam_params p;
	struct pam_run_cfg cfg;
	struct pam_error err = {0};

	assert_non_null(sc);
	pam_params_table5(&p);
	assert_int_equal(pam_scenario_apply_sets(sc, &p, &err), PAM_OK);
	for (int i = 0; sets && sets[i]; i++) {
		char name_buf[64];
		const char *eq = strchr(sets[i], '=');
		assert_non_null(eq);
		snprintf(name_buf, sizeof name_buf, "%.*s", (int)(eq - sets[i]), sets[i]);
		if (pam_params_set(&p, name_buf, eq + 1, &err) != PAM_OK)
			fail_msg("set %s: %s", sets[i], err.msg);
	}
	pam_run_cfg_default(&cfg);
	cfg.integ.kind = kind;
	cfg.integ.rtol = rtol;
	cfg.rate_hz = rate_hz;
	cfg.csv = csv;
	if (pam_scenario_run(sc, &p, &cfg, &util_headline, res, &err) != PAM_OK)
		fail_msg("scenario %s: %s", name, err.msg);
}

/* |got - want| <= rel * |want|, printed with the paper's value. */
static inline void util_check_rel(const char *what, double got, double want, double rel,
				  const char *paper)
{
	const double d = fabs(got - want) / fabs(want);
	print_message("  %-44s pamsim %9.4f  reading %9.4f  (%+.2f %%)  paper %s\n", what, got,
		      want, 100.0 * (got - want) / want, paper);
	if (!(d <= rel))
		fail_msg("%s = %g: not within %g %% of %g", what, got, 100.0 * rel, want);
}

static inline void util_check_abs(const char *what, double got, double want, double tol,
				  const char *unit, const char *paper)
{
	print_message("  %-44s pamsim %9.4f  reading %9.4f %s  paper %s\n", what, got, want, unit,
		      paper);
	if (!(fabs(got - want) <= tol))
		fail_msg("%s = %g %s: not within %g %s of %g", what, got, unit, tol, unit, want);
}

#endif /* PLANT_TEST_UTIL_H */
