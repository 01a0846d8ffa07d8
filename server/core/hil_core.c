/* hil_core.c - one period of pamhil (see hil_core.h).
 * RT-SAFE: no allocation after hil_core_init(), no I/O, no locks, no syscalls.
 *
 * Order inside a period k that starts at plant time t_k:
 *   1. newest controller commands (refused while the safety layer blocks them;
 *      any valid command still feeds the watchdog: the controller is alive);
 *   2. faults due at t_k (a separation at 3 s changes the load of the step
 *      that starts at 3 s);
 *   3. measurement of the state at t_k by the mode's backend (hil_backend.h:
 *      the model through the sensor faults, or the rig's newest sample);
 *   4. safety monitors on that measurement, then an explicit reset if asked;
 *   5. plant inputs = commands, overridden by the safety layer, then by a
 *      stuck valve (a stuck valve ignores everybody); a stimulus's force at
 *      t_k is added to the operator's;
 *   6. plant step t_k -> t_k + dt; the sample is the measurement at t_k + dt
 *      (a rig's: its newest sample, the next one is the next period's), with
 *      a stimulus's reference at t_k + dt (it holds for the next command).
 * So a separation applied in period k is seen by the monitors in period k+1
 * and the damper acts from the step that starts at t_k + dt.
 */
#include <stdio.h>
#include <string.h>

#include "backend_impl.h"

static double plant_time(const struct hil_core *c)
{
	return hil_plant_time_s(c);
}

void hil_core_safety_model(struct pam_safety_config *s, const struct pam_params *p)
{
	const struct pam_manipulator *m = &p->manip;
	s->model.K = m->K;
	s->model.moving_kg = m->moving_kg;
	s->model.nominal_load_kg = m->load_kg;
	s->model.h_N_s_per_m = m->h_N_s_per_m;
	s->model.inertia_factor = m->inertia == PAM_INERTIA_PAPER ? 1.0
				  : m->inertia == PAM_INERTIA_PRINTED ? m->K : m->K * m->K;
	s->model.g_m_s2 = m->g_m_s2;
	s->model.x_max_m = p->muscle.max_contraction * p->muscle.L0_m;
	s->model.p_supply_Pa = p->pneu.p_supply_Pa;
	s->p_atm_Pa = p->pneu.p_atm_Pa;
}

void hil_core_safety_defaults(struct pam_safety_config *s, const struct pam_params *p,
			      double period_s)
{
	pam_safety_config_default(s, period_s);
	hil_core_safety_model(s, p);
}

/* The configured initial state, at rest (x' 0, plant time 0); the plant's
 * own rest (the lower stop, p_A) when neither is set, so that the default
 * start is exactly the plant's. */
static int reset_to_initial(struct hil_core *c, struct pam_error *err)
{
	const struct hil_core_config *cfg = &c->cfg;
	if (cfg->initial_x_m == 0.0 && cfg->initial_p_gauge_Pa == 0.0)
		return pam_plant_reset(c->plant, NULL, err);
	const double x_max = c->params.muscle.max_contraction * c->params.muscle.L0_m;
	struct pam_state st = {
		.t_s = 0.0,
		.x_m = cfg->initial_x_m < x_max ? cfg->initial_x_m : x_max,
		.v_m_s = 0.0,
		.p_Pa = c->params.pneu.p_atm_Pa + cfg->initial_p_gauge_Pa,
		.contact = cfg->initial_x_m <= 0.0     ? PAM_CONTACT_LOWER
			   : cfg->initial_x_m >= x_max ? PAM_CONTACT_UPPER
						       : PAM_CONTACT_NONE,
	};
	return pam_plant_reset(c->plant, &st, err);
}

int hil_core_init(struct hil_core *c, const struct hil_core_config *cfg,
		  const struct pam_params *params, struct pam_error *err)
{
	memset(c, 0, sizeof *c);
	c->backend.ops = hil_backend_for_mode(cfg->mode, cfg->backends);
	if (c->backend.ops == NULL) {
		err->code = PAM_ERR_PARAM;
		snprintf(err->msg, sizeof err->msg, "mode = %d: no backend serves it (0 sim, 1 lockstep%s)",
			 (int)cfg->mode, cfg->backends != NULL ? ", or a program's own" : "");
		return PAM_ERR_PARAM;
	}
	c->cfg = *cfg;
	c->params = *params;
	int rc = pam_plant_create(params, NULL, &c->plant, err);
	if (rc == PAM_OK)
		rc = reset_to_initial(c, err);
	if (rc != PAM_OK)
		return rc;
	hil_stimulus_cursor_init(&c->stimulus_cursor);
	pam_inputs_default(params, &c->cmd);
	c->applied = c->cmd;
	pam_plant_outputs(c->plant, &c->plant_out);
	pam_safety_init(&c->safety, &cfg->safety);
	memset(&c->safety_out, 0, sizeof c->safety_out);
	c->faults.last_fault_time_s = -1.0;
	return PAM_OK;
}

void hil_core_fini(struct hil_core *c)
{
	pam_plant_destroy(c->plant);
	c->plant = NULL;
}

const struct pam_inputs *hil_core_applied(const struct hil_core *c)
{
	return &c->applied;
}

/* ---- faults ---- */

static void fault_apply(struct hil_core *c, const struct hil_fault *f)
{
	struct hil_fault_state *fs = &c->faults;
	switch (f->kind) {
	case HIL_FAULT_LOAD_SEPARATION:
		c->cmd.load_kg = 0.0;
		break;
	case HIL_FAULT_LOAD_CHANGE:
		c->cmd.load_kg = f->value;
		break;
	case HIL_FAULT_SENSOR_BIAS:
		fs->bias[f->channel] = f->value;
		break;
	case HIL_FAULT_SENSOR_STUCK:
		fs->stuck[f->channel] = true;
		fs->stuck_value[f->channel] = f->channel == HIL_SENSOR_POSITION
			? c->plant_out.x_m + fs->bias[HIL_SENSOR_POSITION]
			: c->plant_out.p_Pa + fs->bias[HIL_SENSOR_PRESSURE];
		if (fs->noise_sigma[f->channel] > 0.0) /* frozen at its reading, noise and all */
			fs->stuck_value[f->channel] += hil_sensor_noise(c, f->channel);
		break;
	case HIL_FAULT_SENSOR_NOISE:
		fs->noise_sigma[f->channel] = f->value;
		break;
	case HIL_FAULT_VALVE_STUCK:
		fs->valve_stuck = true;
		fs->stuck_mode = c->applied.valve;
		fs->stuck_u = c->applied.valve_u;
		break;
	case HIL_FAULT_LEAK:
		fs->leak_area_m2 = f->value;
		break;
	case HIL_FAULT_CLEAR:
		memset(fs->bias, 0, sizeof fs->bias);
		memset(fs->noise_sigma, 0, sizeof fs->noise_sigma);
		memset(fs->stuck, 0, sizeof fs->stuck);
		fs->valve_stuck = false;
		fs->leak_area_m2 = 0.0;
		fs->active &= (1u << HIL_FAULT_LOAD_SEPARATION) | (1u << HIL_FAULT_LOAD_CHANGE);
		break;
	default:
		return; /* validated upstream; ignore anything else */
	}
	if (f->kind != HIL_FAULT_CLEAR)
		fs->active |= 1u << f->kind;
	if (f->kind == HIL_FAULT_LEAK && f->value == 0.0)
		fs->active &= ~(1u << HIL_FAULT_LEAK);
	if (f->kind == HIL_FAULT_SENSOR_NOISE && fs->noise_sigma[HIL_SENSOR_PRESSURE] == 0.0 &&
	    fs->noise_sigma[HIL_SENSOR_POSITION] == 0.0)
		fs->active &= ~(1u << HIL_FAULT_SENSOR_NOISE);
	fs->last_fault_time_s = plant_time(c);
	fs->last_fault_period = c->period;
}

/* due when the period that starts at t covers at_time (half a period of slack
 * absorbs the rounding of t = sum of dt) */
static bool fault_due(const struct hil_core *c, const struct hil_fault *f)
{
	return f->at_time_s < 0.0 || f->at_time_s < plant_time(c) + 0.5 * c->cfg.period_s;
}

static void faults_take(struct hil_core *c, const struct hil_period_in *in)
{
	struct hil_fault_state *fs = &c->faults;
	for (unsigned i = 0; i < in->n_faults; i++) {
		const struct hil_fault *f = &in->faults[i];
		if (fault_due(c, f))
			fault_apply(c, f);
		else if (fs->n_pending < HIL_FAULT_QUEUE)
			fs->pending[fs->n_pending++] = *f;
		else
			fs->dropped++;
	}
	for (unsigned i = 0; i < fs->n_pending;) {
		if (fault_due(c, &fs->pending[i])) {
			fault_apply(c, &fs->pending[i]);
			fs->pending[i] = fs->pending[--fs->n_pending];
		} else {
			i++;
		}
	}
}

/* ---- the period ---- */

static void take_commands(struct hil_core *c, const struct hil_period_in *in,
			  struct hil_period_out *out)
{
	if (in->valve != NULL) {
		if (c->safety_out.block_commands) {
			out->command_blocked = true;
		} else {
			c->cmd.valve = (enum pam_valve_mode)in->valve->mode;
			c->cmd.valve_u = in->valve->mode == PAM_VALVE_PROPORTIONAL ? in->valve->u : 0.0;
			c->last_valve_seq = in->valve->seq;
		}
		c->have_command = true;
		c->last_command_ns = in->now_ns;
		c->stalled_since_command_ns = 0;
		c->last_command_period = c->period;
	}
	if (in->op != NULL) {
		c->cmd.operator_force_N = in->op->force_N;
		c->last_operator_seq = in->op->seq;
	}
}

static void plant_reset(struct hil_core *c, struct hil_period_out *out)
{
	enum pam_safety_state was = c->safety.state;
	enum pam_trip_cause cause = c->safety.cause;
	reset_to_initial(c, &c->err); /* validated at init: cannot fail here */
	pam_inputs_default(&c->params, &c->cmd);
	c->applied = c->cmd;
	pam_plant_outputs(c->plant, &c->plant_out);
	memset(&c->faults, 0, sizeof c->faults);
	c->faults.last_fault_time_s = -1.0;
	c->have_command = false;
	pam_safety_init(&c->safety, &c->cfg.safety);
	memset(&c->safety_out, 0, sizeof c->safety_out);
	if (was != PAM_SAFETY_NORMAL && out->n_events < 2) {
		struct pam_safety_event *e = &out->safety_event[out->n_events++];
		memset(e, 0, sizeof *e);
		e->period = c->period;
		e->t_s = plant_time(c);
		e->from = was;
		e->to = PAM_SAFETY_NORMAL;
		e->cause = cause;
		e->p_Pa = c->plant_out.p_Pa; /* the rest state the reset produced */
		e->load_estimate_kg = c->cmd.load_kg;
	}
}

static void run_safety(struct hil_core *c, const struct hil_period_in *in,
		       const struct hil_measurement *m, struct hil_period_out *out)
{
	struct pam_safety_inputs si = {
		.period = c->period,
		.x_m = m->x_m,
		.v_m_s = m->v_m_s,
		.a_m_s2 = m->a_m_s2,
		.accel_valid = m->accel_valid,
		.p_Pa = m->p_Pa,
		.muscle_force_N = pam_force(&c->params.muscle, m->x_m, m->p_Pa, c->params.pneu.p_atm_Pa),
		.damper_force_N = c->plant_out.damper_force_N,
		.operator_force_N = c->cmd.operator_force_N,
		.command_age_s = c->backend.ops->command_age_s(c, in->now_ns),
	};
	/* the time base, the DDS deadline, the twin residual and the bus: the mode's */
	c->backend.ops->safety_inputs(c, in, m, &si);
	struct pam_safety_output so;
	if (pam_safety_step(&c->safety, &c->cfg.safety, &si, &so) > 0 && out->n_events < 2) {
		so.event.t_s = plant_time(c);
		out->safety_event[out->n_events++] = so.event;
	}
	if (in->safety_reset) {
		struct pam_safety_output ro;
		if (pam_safety_reset(&c->safety, &c->cfg.safety, &si, &ro) > 0) {
			ro.event.t_s = plant_time(c);
			if (out->n_events < 2)
				out->safety_event[out->n_events++] = ro.event;
			so = ro;
		} else if (c->safety.state != PAM_SAFETY_NORMAL) {
			out->reset_refused = true;
		}
	}
	c->safety_out = so;
	out->active_causes = so.active_causes;
}

static void compose_inputs(struct hil_core *c, struct pam_inputs *pin)
{
	const struct pam_safety_output *so = &c->safety_out;
	*pin = c->cmd;
	if (so->override_valve) {
		pin->valve = (enum pam_valve_mode)so->valve_mode;
		pin->valve_u = so->valve_u;
	}
	pin->damper_engaged = c->cfg.damper_always_on || so->engage_damper;
	if (c->faults.valve_stuck) {
		pin->valve = c->faults.stuck_mode;
		pin->valve_u = c->faults.stuck_u;
	}
	pin->leak_area_m2 = c->faults.leak_area_m2;
	if (c->cfg.stimulus != NULL && c->cfg.stimulus->force_N != NULL)
		pin->operator_force_N += c->stimulus_force_N; /* two sources, added */
	if (c->shutting_down) {
		pin->valve = (enum pam_valve_mode)c->cfg.shutdown_valve_mode;
		pin->valve_u = 0.0;
	}
}

/* The stimulus's force of the period that starts now (at t_k). */
static void stimulus_force(struct hil_core *c)
{
	struct hil_stimulus_value v;
	hil_stimulus_at(c->cfg.stimulus, &c->stimulus_cursor, plant_time(c), 0.5 * c->cfg.period_s, &v);
	c->stimulus_force_N = v.force_N;
}

/* The reference at the sample's time t_k+1: what holds for the command a
 * controller computes from it, applied in the period that starts then. */
static void stimulus_reference(struct hil_core *c, struct hil_sample *s)
{
	struct hil_stimulus_value v;
	hil_stimulus_at(c->cfg.stimulus, &c->stimulus_cursor, s->t_s, 0.5 * c->cfg.period_s, &v);
	s->has_reference = v.has_reference;
	s->reference_has_velocity = v.has_velocity;
	s->reference_position_m = v.position_m;
	s->reference_velocity_m_s = v.velocity_m_s;
}

static void fill_sample(const struct hil_core *c, const struct hil_measurement *m, struct hil_sample *s)
{
	const struct pam_outputs *o = &c->plant_out;
	double K = c->params.manip.K;
	s->period = c->period;
	s->t_s = o->t_s;
	s->x_m = m->x_m;
	s->v_m_s = m->v_m_s;
	s->a_m_s2 = m->a_m_s2;
	s->p_Pa = m->p_Pa;
	s->force_N = pam_force(&c->params.muscle, m->x_m, m->p_Pa, c->params.pneu.p_atm_Pa);
	s->arm_position_m = K * m->x_m;
	s->arm_velocity_m_s = K * m->v_m_s;
	s->arm_accel_m_s2 = K * m->a_m_s2;
	s->true_x_m = o->x_m;
	s->true_p_Pa = o->p_Pa;
	s->load_kg = c->applied.load_kg;
	s->operator_force_N = c->applied.operator_force_N;
	s->valve_mode = c->applied.valve;
	s->valve_u = c->applied.valve_u;
	s->damper_engaged = c->applied.damper_engaged;
	s->contact = o->contact;
	s->safety_state = c->safety_out.state;
	s->safety_cause = c->safety_out.cause;
	s->last_valve_seq = c->last_valve_seq;
	s->last_operator_seq = c->last_operator_seq;
	s->faults = c->faults.active;
	s->measured = m->measured; /* only a machine's backend measures */
	s->residual_x_m = s->measured ? m->x_m - o->x_m : 0.0;
	s->residual_p_Pa = s->measured ? m->p_Pa - o->p_Pa : 0.0;
	s->has_reference = s->reference_has_velocity = false; /* a stimulus's, below */
	s->reference_position_m = s->reference_velocity_m_s = 0.0;
}

int hil_core_period(struct hil_core *c, const struct hil_period_in *in, struct hil_period_out *out)
{
	const struct hil_backend_ops *ops = c->backend.ops;
	struct hil_measurement m;
	struct pam_inputs pin;

	out->n_events = 0;
	out->command_blocked = false;
	out->reset_refused = false;
	out->plant_status = PAM_OK;

	if (in->plant_reset && ops->plant_resettable)
		plant_reset(c, out);
	if (in->stall_ns > 0)
		c->stalled_since_command_ns += in->stall_ns;
	take_commands(c, in, out);
	faults_take(c, in);

	ops->measure(c, in, &m);

	if (c->cfg.safety_enabled)
		run_safety(c, in, &m, out);

	if (c->cfg.stimulus != NULL)
		stimulus_force(c);
	compose_inputs(c, &pin);
	out->plant_status = pam_plant_step(c->plant, &pin, c->cfg.period_s, &c->err);
	if (out->plant_status != PAM_OK)
		c->plant_errors++;
	c->applied = pin;
	pam_plant_outputs(c->plant, &c->plant_out);
	c->period++;

	ops->measure_after_step(c, &m);
	fill_sample(c, &m, &out->sample);
	if (c->cfg.stimulus != NULL)
		stimulus_reference(c, &out->sample);
	out->event_faults = c->faults.active;
	out->event_fault_time_s = c->faults.last_fault_time_s;
	return out->plant_status;
}

void hil_core_safe_stop(struct hil_core *c)
{
	c->shutting_down = true;
}
