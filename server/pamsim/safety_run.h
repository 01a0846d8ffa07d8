/* safety_run.h - a paper scenario run offline through the server's own
 * period logic (hil_core: commands, faults, measurement, safety monitors,
 * override, plant step), so that `pamsim scenario separation-triggered`
 * shows what pamhild does in real time, with the same code. */
#ifndef PAMSIM_SAFETY_RUN_H
#define PAMSIM_SAFETY_RUN_H

#include <stdbool.h>
#include <stdio.h>

#include "hil_core.h"
#include "pam_headline.h"
#include "scenario.h"

struct pam_safety_run_result {
	struct pam_headline_figures fig;
	bool tripped;
	enum pam_trip_cause trip_cause;    /* first trip */
	double t_trip_s;
	unsigned long latency_periods;     /* trip period - separation period */
	double detection_latency_ms;
	uint32_t actions;                  /* PAM_ACTION_* of the trip */
	bool damper_engaged;               /* in any period after the separation */
	double max_arm_velocity_m_s;       /* over the whole run */
	unsigned long periods;
};

/* safety: NULL = the defaults for the rate and params. csv: trace or NULL. */
int pam_safety_run(const struct pam_scenario *sc, const struct pam_params *params,
		   double rate_hz, const struct pam_safety_config *safety, FILE *csv,
		   struct pam_headline *hl, struct pam_safety_run_result *res,
		   struct pam_error *err);

/* The JSON object: the headline keys plus trip_cause, detection_latency_ms,
 * detection_latency_periods, damper_engaged, t_trip_s, actions. */
void pam_safety_run_write_json(FILE *out, const struct pam_safety_run_result *r);

#endif /* PAMSIM_SAFETY_RUN_H */
