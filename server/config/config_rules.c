/* config_rules.c - the cross-field rules of pamhild's configuration that
 * libpamconfig owns (server_config.h): the start state within the plant's
 * stroke and supply, the threads' priorities and cores. The [safety] and [can] sections' own cross-field rules
 * are pam_safety_config_validate() and pam_can_config_validate(). */
#include <stdio.h>

#include "server_config.h"

double pam_config_initial_x_max_m(const struct pam_params *p)
{
	return p->muscle.max_contraction * p->muscle.L0_m;
}

double pam_config_initial_pressure_max_MPa_gauge(const struct pam_params *p)
{
	return (p->pneu.p_supply_Pa - p->pneu.p_atm_Pa) / 1e6;
}

int pam_config_check_initial_state(const struct server_config *c, char *msg, size_t len)
{
	const double x_max = pam_config_initial_x_max_m(&c->params);
	const double p_max = pam_config_initial_pressure_max_MPa_gauge(&c->params);
	if (c->initial_x_m > x_max) {
		snprintf(msg, len, "[server] initial_x_m = %g: must be in [0, %g] m (max_contraction L0 of [plant])",
			 c->initial_x_m, x_max);
		return -1;
	}
	if (c->initial_pressure_MPa_gauge > p_max) {
		snprintf(msg, len, "[server] initial_pressure_MPa_gauge = %g: must be in [0, %g] MPa (p_S of [plant])",
			 c->initial_pressure_MPa_gauge, p_max);
		return -1;
	}
	return 0;
}

int pam_config_check_threads(const struct server_config *c, long ncpu, char *msg, size_t len)
{
	if (c->comms_priority >= c->priority) {
		snprintf(msg, len, "[rt] comms_priority = %d: must be below the RT thread's priority %d",
			 c->comms_priority, c->priority);
		return -1;
	}
	if (c->cpu >= ncpu || c->comms_cpu >= ncpu) {
		snprintf(msg, len, "[rt] cpu = %d, comms_cpu = %d: this machine has cores 0..%ld",
			 c->cpu, c->comms_cpu, ncpu - 1);
		return -1;
	}
	return 0;
}
