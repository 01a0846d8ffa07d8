/* safety_fsm.c - the latched safety state machine of pamhil:
 *   NORMAL --(any cause present)--> TRIPPED(first cause)
 *   TRIPPED --(pam_safety_reset() while no cause is present)--> NORMAL
 * It debounces the monitors of monitors.c, runs the load-separation monitor
 * on the force balance of load_estimate.c, tracks the load baseline, and
 * turns the per-cause actions into the override the server applies to the
 * next plant step. docs/safety.md has the diagram and the reasons.
 * RT-SAFE: no allocation, no I/O, no locks; state lives in struct pam_safety.
 */
#include <math.h>
#include <string.h>

#include "safety_internal.h"

/* When several causes appear in the same period, the first one named is
 * the one this list puts first: the fast mechanical ones lead. */
static const enum pam_trip_cause cause_priority[] = {
	PAM_CAUSE_LOAD_SEPARATION, PAM_CAUSE_OVERSPEED,     PAM_CAUSE_STROKE_LIMIT,
	PAM_CAUSE_PRESSURE_LIMIT,  PAM_CAUSE_POSITION_LIMIT, PAM_CAUSE_WATCHDOG,
	PAM_CAUSE_CAN_BUS_OFF,     PAM_CAUSE_CAN_HEARTBEAT, PAM_CAUSE_CAN_ERROR_PASSIVE,
	PAM_CAUSE_CAN_STALE_PDO,   PAM_CAUSE_RESIDUAL,
};

static uint32_t saturating_inc(uint32_t n)
{
	return n == UINT32_MAX ? n : n + 1;
}

static enum pam_trip_cause first_cause(uint32_t bits)
{
	for (size_t i = 0; i < sizeof cause_priority / sizeof cause_priority[0]; i++)
		if (bits & CAUSE_BIT(cause_priority[i]))
			return cause_priority[i];
	return PAM_CAUSE_NONE;
}

static uint32_t actions_of(const struct pam_safety_config *cfg, uint32_t bits)
{
	uint32_t actions = 0;
	for (int c = 1; c < PAM_CAUSE_COUNT; c++)
		if (bits & CAUSE_BIT(c))
			actions |= cfg->actions[c];
	return actions;
}

void pam_safety_init(struct pam_safety *s, const struct pam_safety_config *cfg)
{
	memset(s, 0, sizeof *s);
	s->state = PAM_SAFETY_NORMAL;
	s->cause = PAM_CAUSE_NONE;
	s->load_baseline_kg = cfg->model.nominal_load_kg;
	s->load_estimate_kg = cfg->model.nominal_load_kg;
}

void pam_safety_declare_load(struct pam_safety *s, double kg)
{
	s->load_baseline_kg = kg;
	s->baseline_relearn = false;
	s->separation_count = 0;
}

/* The separation monitor: a drop of the load estimate below the tracked
 * baseline, or an upward arm acceleration no normal lift reaches. Once seen
 * it stays present until the arm has been at rest for rest_time; then the
 * baseline re-learns the (smaller) load at the next valid balance. */
static bool separation_monitor(struct pam_safety *s, const struct pam_safety_config *cfg,
			       const struct pam_safety_inputs *in, const struct load_balance *lb,
			       double *value, double *bound)
{
	double arm_v_m_s = cfg->model.K * in->v_m_s;

	if (!cfg->separation_enabled) {
		s->separation_count = 0;
		s->separation_latched = false;
		return false;
	}
	if (s->separation_latched) {
		s->rest_count = fabs(arm_v_m_s) < cfg->separation_rest_speed_m_s
					? saturating_inc(s->rest_count)
					: 0;
		if (s->rest_count >= safety_periods_for(cfg->separation_rest_time_s, cfg->period_s)) {
			s->separation_latched = false;
			s->baseline_relearn = true;
			return false;
		}
		*value = fabs(arm_v_m_s);
		*bound = cfg->separation_rest_speed_m_s;
		return true;
	}
	if (s->baseline_relearn) {
		if (lb->valid) {
			s->load_baseline_kg = lb->load_kg;
			s->baseline_relearn = false;
		}
		s->separation_count = 0;
		return false;
	}

	double drop_kg = lb->valid ? s->load_baseline_kg - lb->load_kg : 0.0;
	double arm_accel_m_s2 = cfg->model.K * lb->accel_m_s2;
	bool by_drop = lb->valid && drop_kg >= cfg->separation_drop_kg;
	bool by_accel = cfg->separation_accel_m_s2 > 0.0 && lb->accel_known && lb->clear_of_stops &&
			arm_accel_m_s2 >= cfg->separation_accel_m_s2;

	if (by_drop || by_accel) {
		s->separation_count = saturating_inc(s->separation_count);
		if (s->separation_count >= cfg->separation_debounce) {
			s->separation_latched = true;
			s->rest_count = 0;
			*value = by_drop ? drop_kg : arm_accel_m_s2;
			*bound = by_drop ? cfg->separation_drop_kg : cfg->separation_accel_m_s2;
			return true;
		}
		return false;
	}
	s->separation_count = 0;

	/* Track the baseline slowly (what the monitor looks for is a sudden
	 * loss). Not while a drop is being debounced: the count above is then
	 * non-zero and we returned. */
	if (lb->valid) {
		double w = cfg->period_s / cfg->separation_baseline_tau_s;
		if (w > 1.0)
			w = 1.0;
		s->load_baseline_kg += w * (lb->load_kg - s->load_baseline_kg);
	}
	return false;
}

static void fill_output(const struct pam_safety *s, const struct pam_safety_config *cfg,
			uint32_t present, struct pam_safety_output *out)
{
	out->state = s->state;
	out->cause = s->cause;
	out->active_causes = present;
	out->latched_causes = s->latched_causes;
	out->actions = s->state == PAM_SAFETY_TRIPPED ? s->actions : 0;
	out->engage_damper = (out->actions & PAM_ACTION_DAMPER) != 0;
	out->block_commands = (out->actions & PAM_ACTION_BLOCK_COMMANDS) != 0;
	/* HOLD before the safe command: an explicit "no flow" is never worse
	 * than a configured flow when both are asked for. */
	if (out->actions & PAM_ACTION_VALVE_HOLD) {
		out->override_valve = true;
		out->valve_mode = PAM_SAFETY_VALVE_HOLD;
		out->valve_u = 0.0;
	} else if (out->actions & PAM_ACTION_VALVE_SAFE) {
		out->override_valve = true;
		out->valve_mode = cfg->safe_valve_mode;
		out->valve_u = cfg->safe_valve_u;
	} else {
		out->override_valve = false;
		out->valve_mode = PAM_SAFETY_VALVE_HOLD;
		out->valve_u = 0.0;
	}
	out->load_estimate_kg = s->load_estimate_kg;
	out->load_baseline_kg = s->load_baseline_kg;
}

static void fill_event(const struct pam_safety_config *cfg, const struct pam_safety_inputs *in,
		       const struct load_balance *lb, enum pam_safety_state from,
		       enum pam_safety_state to, enum pam_trip_cause cause, uint32_t actions,
		       uint32_t present, double load_kg, double value, double bound,
		       struct pam_safety_event *ev)
{
	double K = cfg->model.K;
	ev->period = in->period;
	ev->t_s = in->t_s;
	ev->from = from;
	ev->to = to;
	ev->cause = cause;
	ev->actions = actions;
	ev->arm_position_m = K * in->x_m;
	ev->arm_velocity_m_s = K * in->v_m_s;
	ev->arm_accel_m_s2 = lb != NULL && lb->accel_known ? K * lb->accel_m_s2 : 0.0;
	ev->p_Pa = in->p_Pa;
	ev->load_estimate_kg = load_kg;
	ev->value = value;
	ev->bound = bound;
	ev->active_causes = present;
}

static void remember_sample(struct pam_safety *s, const struct pam_safety_inputs *in,
			    const struct load_balance *lb)
{
	s->prev_v_m_s = in->v_m_s;
	s->prev_x_m = in->x_m;
	s->prev_force_N = lb->force_N;
	s->prev_t_s = in->t_s;
	s->have_prev = isfinite(in->v_m_s) && isfinite(in->x_m) && isfinite(lb->force_N) &&
		       isfinite(in->t_s);
}

int pam_safety_step(struct pam_safety *s, const struct pam_safety_config *cfg,
		    const struct pam_safety_inputs *in, struct pam_safety_output *out)
{
	double value[PAM_CAUSE_COUNT] = {0}, bound[PAM_CAUSE_COUNT] = {0};
	struct load_balance lb;

	safety_load_balance(s, cfg, in, &lb);
	if (lb.valid)
		s->load_estimate_kg = lb.load_kg;

	if (cfg->watchdog_enabled && in->command_age_s >= 0.0)
		s->watchdog_armed = true;
	uint32_t now = safety_conditions(cfg, in, s->watchdog_armed, value, bound);

	/* debounced causes: present after N consecutive periods over the bound */
	uint32_t present = now & ~(CAUSE_BIT(PAM_CAUSE_OVERSPEED) | CAUSE_BIT(PAM_CAUSE_RESIDUAL));
	s->overspeed_count = now & CAUSE_BIT(PAM_CAUSE_OVERSPEED) ? saturating_inc(s->overspeed_count) : 0;
	if (s->overspeed_count >= cfg->overspeed_debounce && s->overspeed_count > 0)
		present |= CAUSE_BIT(PAM_CAUSE_OVERSPEED);
	s->residual_count = now & CAUSE_BIT(PAM_CAUSE_RESIDUAL) ? saturating_inc(s->residual_count) : 0;
	if (s->residual_count >= cfg->residual_debounce && s->residual_count > 0)
		present |= CAUSE_BIT(PAM_CAUSE_RESIDUAL);

	if (separation_monitor(s, cfg, in, &lb, &value[PAM_CAUSE_LOAD_SEPARATION],
			       &bound[PAM_CAUSE_LOAD_SEPARATION]))
		present |= CAUSE_BIT(PAM_CAUSE_LOAD_SEPARATION);

	remember_sample(s, in, &lb);
	s->active_causes = present;

	int transition = 0;
	memset(out, 0, sizeof *out);
	if (s->state == PAM_SAFETY_NORMAL && present != 0) {
		enum pam_trip_cause cause = first_cause(present);
		s->state = PAM_SAFETY_TRIPPED;
		s->cause = cause;
		s->actions = actions_of(cfg, present);
		s->latched_causes = present;
		s->trips++;
		fill_event(cfg, in, &lb, PAM_SAFETY_NORMAL, PAM_SAFETY_TRIPPED, cause, s->actions,
			   present, s->load_estimate_kg, value[cause], bound[cause], &out->event);
		transition = 1;
	} else if (s->state == PAM_SAFETY_TRIPPED) {
		uint32_t added = present & ~s->latched_causes;
		s->actions |= actions_of(cfg, added);
		s->latched_causes |= present;
	}
	fill_output(s, cfg, present, out);
	out->load_estimate_valid = lb.valid;
	out->transition = transition != 0;
	return transition;
}

int pam_safety_reset(struct pam_safety *s, const struct pam_safety_config *cfg,
		     const struct pam_safety_inputs *in, struct pam_safety_output *out)
{
	double value[PAM_CAUSE_COUNT] = {0}, bound[PAM_CAUSE_COUNT] = {0};

	/* what is present now, without debounce (a reset is a judgement on
	 * this sample), plus a separation whose arm is not yet at rest */
	uint32_t present = safety_conditions(cfg, in, s->watchdog_armed, value, bound);
	if (cfg->separation_enabled && (s->separation_latched || s->separation_count > 0))
		present |= CAUSE_BIT(PAM_CAUSE_LOAD_SEPARATION);

	memset(out, 0, sizeof *out);
	if (s->state == PAM_SAFETY_NORMAL) {
		fill_output(s, cfg, present, out);
		return 0; /* nothing latched: no transition, no event */
	}
	if (present != 0) {
		fill_output(s, cfg, present, out);
		return 0;
	}

	fill_event(cfg, in, NULL, PAM_SAFETY_TRIPPED, PAM_SAFETY_NORMAL, s->cause, s->actions, 0,
		   s->load_estimate_kg, 0.0, 0.0, &out->event);
	s->state = PAM_SAFETY_NORMAL;
	s->cause = PAM_CAUSE_NONE;
	s->actions = 0;
	s->latched_causes = 0;
	s->active_causes = 0;
	s->overspeed_count = 0;
	s->separation_count = 0;
	s->residual_count = 0;
	/* the load may have changed while tripped (it has, after a separation):
	 * take the next valid balance as the new baseline */
	s->baseline_relearn = true;
	fill_output(s, cfg, 0, out);
	out->transition = true;
	return 1;
}
