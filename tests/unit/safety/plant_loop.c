/* plant_loop.c - the safety layer closed around the plant (plant_loop.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pam_headline.h"
#include "plant_loop.h"

#define FILL_AT_S 0.0
#define EXHAUST_AT_S 4.0
#define LOAD_KG 30.0

static struct pam_headline headline; /* large: kept out of the stack */

void loop_run(const struct loop_case *c, struct loop_result *r)
{
	struct pam_params params;
	struct pam_plant *plant = NULL;
	struct pam_error err;
	struct pam_safety_config cfg;
	struct pam_safety s;
	struct pam_safety_output so;
	struct pam_headline_cfg hcfg;
	struct pam_headline_figures fig;
	double dt = 1.0 / c->rate_hz;
	bool safety_on = c->damper == LOOP_DAMPER_TRIGGERED;

	memset(r, 0, sizeof *r);
	r->cause = PAM_CAUSE_NONE;
	r->valve_after = -1;
	pam_params_table5(&params);
	params.manip.damper_velocity = c->damper_velocity;
	struct pam_integrator_cfg icfg;
	pam_integrator_cfg_default(&icfg);
	if (c->h_max_s > 0)
		icfg.h_max_s = c->h_max_s;
	if (pam_plant_create(&params, &icfg, &plant, &err) != PAM_OK) {
		r->error = err.code;
		snprintf(r->msg, sizeof r->msg, "plant: %s", err.msg);
		return;
	}

	/* the safety model from the plant's parameters, as the server does */
	pam_safety_config_default(&cfg, dt);
	cfg.model.K = params.manip.K;
	cfg.model.moving_kg = params.manip.moving_kg;
	cfg.model.nominal_load_kg = params.manip.load_kg;
	cfg.model.h_N_s_per_m = params.manip.h_N_s_per_m;
	cfg.model.inertia_factor = params.manip.inertia == PAM_INERTIA_PAPER     ? 1.0
				   : params.manip.inertia == PAM_INERTIA_PRINTED ? params.manip.K
										 : params.manip.K * params.manip.K;
	cfg.model.g_m_s2 = params.manip.g_m_s2;
	cfg.model.x_max_m = params.muscle.max_contraction * params.muscle.L0_m;
	cfg.model.p_supply_Pa = params.pneu.p_supply_Pa;
	cfg.p_atm_Pa = params.pneu.p_atm_Pa;
	for (int i = 0; i < 4 && c->safety_keys[i][0] != NULL; i++) {
		if (pam_safety_config_set(&cfg, c->safety_keys[i][0], c->safety_keys[i][1], r->msg,
					  sizeof r->msg) != 0) {
			r->error = -1;
			goto out_destroy_plant;
		}
	}
	if (pam_safety_config_validate(&cfg, r->msg, sizeof r->msg) != 0) {
		r->error = -1;
		goto out_destroy_plant;
	}
	pam_safety_init(&s, &cfg);
	memset(&so, 0, sizeof so);

	pam_headline_cfg_default(&hcfg);
	pam_headline_init(&headline, &hcfg);

	uint64_t n = (uint64_t)llround(c->t_end_s * c->rate_hz);
	double t_sep_s = c->separation_at_s > 0 ? c->separation_at_s : 3.0;
	uint64_t k_sep = (uint64_t)llround(t_sep_s * c->rate_hz);
	uint64_t k_exhaust = (uint64_t)llround(EXHAUST_AT_S * c->rate_hz);
	uint64_t k_stop = c->controller_stops_s > 0 ? (uint64_t)llround(c->controller_stops_s * c->rate_hz)
						    : UINT64_MAX;
	uint64_t k_late = k_sep + (uint64_t)llround(c->late_s * c->rate_hz);
	bool event_seen = false;
	struct pam_inputs in;
	pam_inputs_default(&params, &in);
	double x_prev_m = 0.0;

	for (uint64_t k = 0; k <= n; k++) {
		double t = (double)k * dt; /* the state is the one at the start of step k */
		struct pam_outputs o;
		pam_plant_outputs(plant, &o);

		/* the safety check on the state after the previous step */
		double v_meas_m_s = o.v_m_s;
		if (c->rig_velocity) {
			v_meas_m_s = k > 0 ? (o.x_m - x_prev_m) / dt : 0.0;
			x_prev_m = o.x_m;
		}
		if (safety_on) {
			struct pam_safety_inputs si = {
				.period = k,
				.t_s = t,
				.x_m = o.x_m,
				.v_m_s = v_meas_m_s,
				.a_m_s2 = o.a_m_s2,
				.accel_valid = c->accel_valid,
				.p_Pa = o.p_Pa,
				.muscle_force_N = pam_force(&params.muscle, o.x_m, o.p_Pa,
							    params.pneu.p_atm_Pa),
				.damper_force_N = o.damper_force_N,
				.command_age_s = k < k_stop ? 0.0 : (double)(k - k_stop + 1) * dt,
			};
			if (pam_safety_step(&s, &cfg, &si, &so) > 0 && so.event.to == PAM_SAFETY_TRIPPED) {
				if (r->trips == 0) {
					r->cause = so.event.cause;
					r->trip_t_s = t;
					r->event = so.event;
					r->latency_periods = c->separation && k >= k_sep ? k - k_sep : 0;
					r->x_at_trip_m = o.x_m;
				}
				r->trips++;
			}
			if (c->reset_at_s > 0 && t >= c->reset_at_s && s.state == PAM_SAFETY_TRIPPED) {
				struct pam_safety_output ro;
				if (pam_safety_reset(&s, &cfg, &si, &ro) > 0 && ro.transition) {
					r->reset_t_s = t;
					r->x_at_reset_m = o.x_m;
					so = ro;
				}
			}
			r->baseline_after_reset_kg = so.load_baseline_kg;
			if (!event_seen && so.load_estimate_valid)
				r->max_load_error_kg = fmax(r->max_load_error_kg,
							    fabs(so.load_estimate_kg - LOAD_KG));
		}

		/* headline figures and the monitors' view of the normal cycle */
		if (k == 0)
			pam_headline_command(&headline, PAM_HL_FILL, FILL_AT_S);
		if (k == k_exhaust)
			pam_headline_command(&headline, PAM_HL_EXHAUST, EXHAUST_AT_S);
		if (c->separation && k == k_sep)
			pam_headline_command(&headline, PAM_HL_SEPARATION, t_sep_s);
		pam_headline_sample(&headline, t, o.arm_position_m, o.arm_velocity_m_s);
		if (!event_seen) {
			bool clear = o.x_m > 2e-3 && o.x_m < cfg.model.x_max_m - 2e-3;
			r->max_abs_arm_velocity_m_s = fmax(r->max_abs_arm_velocity_m_s, fabs(o.arm_velocity_m_s));
			if (clear)
				r->max_arm_accel_up_m_s2 = fmax(r->max_arm_accel_up_m_s2, o.arm_accel_m_s2);
			r->max_p_Pa = fmax(r->max_p_Pa, o.p_Pa);
			r->max_x_m = fmax(r->max_x_m, o.x_m);
		}
		if (k == n)
			break;

		/* the inputs of step k: the scenario's commands, then the override */
		if (k < k_stop)
			in.valve = k < k_exhaust ? PAM_VALVE_FILL : PAM_VALVE_EXHAUST;
		/* (a dead controller leaves the last command in place) */
		in.valve_u = 0.0;
		in.load_kg = c->separation && k >= k_sep ? 0.0 : LOAD_KG;
		if (c->separation && k == k_sep)
			event_seen = true;
		struct pam_inputs applied = in;
		switch (c->damper) {
		case LOOP_DAMPER_TRIGGERED:
			if (so.override_valve) {
				applied.valve = (enum pam_valve_mode)so.valve_mode;
				applied.valve_u = so.valve_u;
			}
			applied.damper_engaged = so.engage_damper;
			break;
		case LOOP_DAMPER_NEVER:
			applied.damper_engaged = false;
			break;
		case LOOP_DAMPER_ALWAYS:
			applied.damper_engaged = true;
			break;
		case LOOP_DAMPER_LATE:
			applied.damper_engaged = c->separation && k >= k_late;
			break;
		}
		if (r->trips > 0) {
			r->damper_engaged_after = r->damper_engaged_after || applied.damper_engaged;
			r->valve_after = applied.valve;
			r->blocked_after = r->blocked_after || so.block_commands;
		}
		if (pam_plant_step(plant, &applied, dt, &err) != PAM_OK) {
			r->error = err.code;
			snprintf(r->msg, sizeof r->msg, "%s", err.msg);
			goto out_destroy_plant;
		}
	}

	r->x_end_m = pam_plant_state(plant)->x_m;
	pam_headline_figures(&headline, &fig);
	r->lift_time_s = fig.lift_time_s;
	r->max_arm_velocity_m_s = fig.max_arm_velocity_m_s;
	r->max_arm_position_m = fig.max_arm_position_m;
	r->lower_time_s = fig.lower_time_s;
	r->peak_after_separation_m_s = fig.peak_arm_velocity_after_separation_m_s;

out_destroy_plant:
	pam_plant_destroy(plant);
}
