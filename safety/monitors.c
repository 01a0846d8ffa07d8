/* monitors.c - the instantaneous conditions of the monitors other than
 * load separation (load_estimate.c and safety_fsm.c do that one): arm
 * over-speed, command watchdog, pressure / stroke / arm-position limits,
 * CAN flags and the rig residual. Debouncing and latching are
 * safety_fsm.c's. Every comparison is written so that a NaN measurement is
 * over its bound: a broken sensor trips rather than hides.
 * RT-SAFE: no allocation, no I/O, no locks; pure functions.
 */
#include <math.h>

#include "safety_internal.h"

double safety_p_max_Pa(const struct pam_safety_config *cfg)
{
	return isnan(cfg->p_max_Pa) ? cfg->model.p_supply_Pa + SAFETY_P_MAX_ABOVE_SUPPLY_PA
				    : cfg->p_max_Pa;
}

double safety_arm_max_m(const struct pam_safety_config *cfg)
{
	return isnan(cfg->arm_max_m) ? cfg->model.K * cfg->model.x_max_m + SAFETY_ARM_MAX_ABOVE_STOP_M
				     : cfg->arm_max_m;
}

uint32_t safety_periods_for(double t_s, double period_s)
{
	double n = t_s / period_s;
	if (!(n >= 1.0))
		return 1;
	if (n > 4.0e9)
		return 4000000000u;
	return (uint32_t)lround(n);
}

static void mark(uint32_t *bits, double value[], double bound[], enum pam_trip_cause c,
		 double v, double b)
{
	*bits |= CAUSE_BIT(c);
	value[c] = v;
	bound[c] = b;
}

uint32_t safety_conditions(const struct pam_safety_config *cfg,
			   const struct pam_safety_inputs *in, bool watchdog_armed,
			   double value[PAM_CAUSE_COUNT], double bound[PAM_CAUSE_COUNT])
{
	uint32_t bits = 0;
	double K = cfg->model.K;
	double arm_x_m = K * in->x_m;
	double arm_v_m_s = K * in->v_m_s;

	/* eq. (7): X_M' = K x' */
	if (cfg->overspeed_enabled && !(fabs(arm_v_m_s) <= cfg->v_max_m_s))
		mark(&bits, value, bound, PAM_CAUSE_OVERSPEED, fabs(arm_v_m_s), cfg->v_max_m_s);

	if (cfg->watchdog_enabled && (watchdog_armed || in->command_age_s >= 0.0)) {
		/* once armed, "no valid command" (age < 0) is as stale as it gets */
		bool fresh = in->command_age_s >= 0.0 && in->command_age_s <= cfg->watchdog_timeout_s;
		if (in->deadline_missed || !fresh)
			mark(&bits, value, bound, PAM_CAUSE_WATCHDOG,
			     in->deadline_missed && fresh ? cfg->watchdog_timeout_s : in->command_age_s,
			     cfg->watchdog_timeout_s);
	}

	if (cfg->limits_enabled) {
		double p_max_Pa = safety_p_max_Pa(cfg);
		if (!(in->p_Pa <= p_max_Pa))
			mark(&bits, value, bound, PAM_CAUSE_PRESSURE_LIMIT, in->p_Pa, p_max_Pa);
		double stroke_bound_m = cfg->model.x_max_m - cfg->stroke_margin_m;
		if (!(in->x_m <= stroke_bound_m) && !(in->v_m_s <= cfg->stroke_speed_m_s))
			mark(&bits, value, bound, PAM_CAUSE_STROKE_LIMIT, in->x_m, stroke_bound_m);
		double arm_max_m = safety_arm_max_m(cfg);
		if (!(arm_x_m <= arm_max_m))
			mark(&bits, value, bound, PAM_CAUSE_POSITION_LIMIT, arm_x_m, arm_max_m);
		else if (!(arm_x_m >= cfg->arm_min_m))
			mark(&bits, value, bound, PAM_CAUSE_POSITION_LIMIT, arm_x_m, cfg->arm_min_m);
	}

	if (cfg->can_enabled) {
		if (in->can_heartbeat_lost)
			mark(&bits, value, bound, PAM_CAUSE_CAN_HEARTBEAT, 1.0, 0.0);
		if (in->can_bus_off)
			mark(&bits, value, bound, PAM_CAUSE_CAN_BUS_OFF, 1.0, 0.0);
		if (in->can_error_passive)
			mark(&bits, value, bound, PAM_CAUSE_CAN_ERROR_PASSIVE, 1.0, 0.0);
		if (in->can_pdo_stale)
			mark(&bits, value, bound, PAM_CAUSE_CAN_STALE_PDO, 1.0, 0.0);
	}

	if (cfg->residual_enabled && !(fabs(in->residual_x_m) <= cfg->residual_max_m))
		mark(&bits, value, bound, PAM_CAUSE_RESIDUAL, fabs(in->residual_x_m),
		     cfg->residual_max_m);

	return bits;
}
