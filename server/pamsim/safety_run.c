/* safety_run.c - offline scenario runs through hil_core (safety_run.h).
 * Each period plays the scenario's valve command as a fresh ValveCommand (a
 * controller streaming at the rate, so the watchdog is content) and the
 * separation as a scheduled Disturbance, exactly what pamctl sends pamhild.
 * Lockstep mode: the watchdog counts plant time, nothing depends on the
 * wall clock. */
#include <math.h>
#include <string.h>

#include "safety_run.h"
#include "pamhil_types.h"

static int valve_at(const struct pam_scenario *sc, double t)
{
	if (isfinite(sc->t_exhaust_s) && t >= sc->t_exhaust_s - 1e-9)
		return PAM_VALVE_EXHAUST;
	if (isfinite(sc->t_fill_s) && t >= sc->t_fill_s - 1e-9)
		return PAM_VALVE_FILL;
	return PAM_VALVE_HOLD;
}

static int init_core(struct hil_core *core, const struct pam_scenario *sc,
		     const struct pam_params *params, double rate_hz,
		     const struct pam_safety_config *safety, struct pam_error *err)
{
	struct hil_core_config cc = {
		.period_s = 1.0 / rate_hz,
		.mode = HIL_MODE_LOCKSTEP,
		.safety_enabled = true,
	};
	if (safety != NULL)
		cc.safety = *safety;
	else
		hil_core_safety_defaults(&cc.safety, params, cc.period_s);
	cc.shutdown_valve_mode = cc.safety.safe_valve_mode;
	cc.damper_always_on = sc->damper_always;
	return hil_core_init(core, &cc, params, err);
}

/* what the run has told the headline so far, and when the separation came */
struct run_marks {
	bool fill_seen, exhaust_seen, sep_seen;
	unsigned long sep_period;
};

static void mark_commands(struct pam_headline *hl, struct run_marks *m,
			  const struct pam_scenario *sc, int valve, double t, unsigned long k,
			  double rate_hz)
{
	if (!m->fill_seen && valve == PAM_VALVE_FILL) {
		pam_headline_command(hl, PAM_HL_FILL, t);
		m->fill_seen = true;
	}
	if (!m->exhaust_seen && valve == PAM_VALVE_EXHAUST) {
		pam_headline_command(hl, PAM_HL_EXHAUST, t);
		m->exhaust_seen = true;
	}
	if (!m->sep_seen && isfinite(sc->t_separation_s) && t >= sc->t_separation_s - 0.5 / rate_hz) {
		pam_headline_command(hl, PAM_HL_SEPARATION, t);
		m->sep_seen = true;
		m->sep_period = k;
	}
}

/* the first trip of the run, its latency counted from the separation */
static void note_trips(struct pam_safety_run_result *res, const struct hil_period_out *out,
		       const struct run_marks *m, unsigned long k, double rate_hz)
{
	for (unsigned e = 0; e < out->n_events; e++) {
		const struct pam_safety_event *ev = &out->safety_event[e];
		if (ev->to == PAM_SAFETY_TRIPPED && !res->tripped) {
			res->tripped = true;
			res->trip_cause = ev->cause;
			res->t_trip_s = ev->t_s;
			res->actions = ev->actions;
			res->latency_periods = m->sep_seen ? k - m->sep_period : 0;
			res->detection_latency_ms = (double)res->latency_periods * 1e3 / rate_hz;
		}
	}
}

static void csv_row(FILE *csv, const struct hil_sample *s, const struct pam_params *params)
{
	fprintf(csv, "%.6f,%.9g,%.9g,%.9g,%g,%d,%d,%d,%d\n", s->t_s, s->arm_position_m,
		s->arm_velocity_m_s, (s->p_Pa - params->pneu.p_atm_Pa) / 1e6, s->load_kg,
		s->valve_mode, s->damper_engaged, s->safety_state, s->safety_cause);
}

static int run_periods(struct hil_core *core, const struct pam_scenario *sc,
		       const struct pam_params *params, double rate_hz, FILE *csv,
		       struct pam_headline *hl, struct pam_safety_run_result *res,
		       struct pam_error *err)
{
	const unsigned long n = (unsigned long)(sc->t_end_s * rate_hz + 0.5);
	bool sep_scheduled = false;
	struct run_marks m = {0};
	for (unsigned long k = 0; k < n; k++) {
		const double t = (double)k / rate_hz;
		struct hil_valve_cmd vc = {.seq = k + 1, .mode = valve_at(sc, t)};
		struct hil_fault sep = {.seq = 1, .kind = HIL_FAULT_LOAD_SEPARATION,
					.at_time_s = sc->t_separation_s};
		struct hil_period_in in = {.now_ns = 0, .valve = &vc};
		struct hil_period_out out;
		/* scheduled once, at the start: the core fires it at its time */
		if (!sep_scheduled && isfinite(sc->t_separation_s)) {
			in.faults = &sep;
			in.n_faults = 1;
			sep_scheduled = true;
		}
		mark_commands(hl, &m, sc, vc.mode, t, k, rate_hz);
		int rc = hil_core_period(core, &in, &out);
		if (rc != PAM_OK) {
			*err = core->err;
			return rc;
		}
		const struct hil_sample *s = &out.sample;
		pam_headline_sample(hl, s->t_s, s->arm_position_m, s->arm_velocity_m_s);
		if (fabs(s->arm_velocity_m_s) > res->max_arm_velocity_m_s)
			res->max_arm_velocity_m_s = fabs(s->arm_velocity_m_s);
		if (m.sep_seen && s->damper_engaged)
			res->damper_engaged = true;
		note_trips(res, &out, &m, k, rate_hz);
		if (csv)
			csv_row(csv, s, params);
		res->periods++;
	}
	return PAM_OK;
}

int pam_safety_run(const struct pam_scenario *sc, const struct pam_params *params,
		   double rate_hz, const struct pam_safety_config *safety, FILE *csv,
		   struct pam_headline *hl, struct pam_safety_run_result *res,
		   struct pam_error *err)
{
	static struct hil_core core; /* large; one run at a time */
	int rc = init_core(&core, sc, params, rate_hz, safety, err);
	if (rc != PAM_OK)
		return rc;

	struct pam_headline_cfg hc;
	pam_headline_cfg_default(&hc);
	pam_headline_init(hl, &hc);
	memset(res, 0, sizeof *res);
	res->trip_cause = PAM_CAUSE_NONE;
	if (csv)
		fprintf(csv, "t_s,arm_position_m,arm_velocity_m_s,pressure_MPa_gauge,load_kg,valve,"
			     "damper,safety_state,safety_cause\n");
	rc = run_periods(&core, sc, params, rate_hz, csv, hl, res, err);
	if (rc == PAM_OK)
		pam_headline_figures(hl, &res->fig);
	hil_core_fini(&core);
	return rc;
}

void pam_safety_run_write_json(FILE *out, const struct pam_safety_run_result *r)
{
	char actions[64];
	pam_safety_actions_format(r->actions, actions, sizeof actions);
	fputc('{', out);
	pam_headline_write_json_members(out, &r->fig);
	fprintf(out, ", \"trip_cause\": \"%s\"", pamhil_cause_name((int32_t)r->trip_cause));
	if (r->tripped)
		fprintf(out, ", \"detection_latency_ms\": %.6g, \"detection_latency_periods\": %lu, "
			     "\"t_trip_s\": %.6f", r->detection_latency_ms, r->latency_periods, r->t_trip_s);
	else
		fprintf(out, ", \"detection_latency_ms\": null, \"detection_latency_periods\": null, "
			     "\"t_trip_s\": null");
	fprintf(out, ", \"damper_engaged\": %s, \"actions\": \"%s\"}\n",
		r->damper_engaged ? "true" : "false", actions);
}
