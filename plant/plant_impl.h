/* plant_impl.h - what struct pam_plant holds and how an integrator kind
 * plugs into pam_plant_step(): one const ops table per kind (integrator.c
 * the real-time kind, sundials_kinds.c the offline SUNDIALS kinds). Private
 * to libpamplant. */
#ifndef PAM_PLANT_IMPL_H
#define PAM_PLANT_IMPL_H

#include <stdbool.h>
#include <stdio.h>

#include "pam_model.h"
#include "pam_plant.h"
#include "rt_step.h"

struct pam_plant;
struct sundials_solver; /* sundials_kinds.c */

struct pam_integrator_ops {
	const char *name;
	/* at create: allocate the kind's memory (pl->model, cfg, state are set) */
	int (*setup)(struct pam_plant *pl, struct pam_error *err);
	/* advance pl->state by dt with the inputs pl->in (contact settled at the
	 * period start); 0 or -1 with pl->solver_msg. Allocation-free. */
	int (*period)(struct pam_plant *pl, double dt);
	/* the state was set from outside (reset, a failed step): no history */
	void (*invalidate)(struct pam_plant *pl);
	void (*print_stats)(const struct pam_plant *pl, FILE *out);
	void (*destroy)(struct pam_plant *pl);
};

const struct pam_integrator_ops *pam_sundials_kind_ops(enum pam_integrator_kind kind);

struct pam_plant {
	struct pam_model model;
	struct pam_integrator_cfg cfg;
	const struct pam_integrator_ops *ops;
	struct pam_state state;
	struct pam_inputs in;     /* held over the current period */
	bool inputs_changed;      /* differ from the last period's: a discontinuity */
	bool have_inputs;
	struct pam_plant_stats stats;
	struct pam_rt_counters rt; /* the real-time kind's counters */
	struct sundials_solver *sun;
	char solver_msg[160];
};

#endif /* PAM_PLANT_IMPL_H */
