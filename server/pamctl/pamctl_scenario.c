/* pamctl_scenario.c - `pamctl scenario lift-lower|separation`: pamctl plays
 * the paper's command sequences as a controller would, against a running
 * pamhild (sim: real time; lockstep: pamctl steps it, reproducible bit for
 * bit), and computes the headline figures from the PlantStates it receives
 * with libpamplant's pam_headline, the same code as `pamsim scenario`.
 *
 * lift-lower: plant reset, FILL at t = 0, EXHAUST at t = 4 s, run to 8 s,
 * or to 4 s after the EXHAUST took effect if that was late (a controller on
 * a slow machine works through its states behind the plant).
 * separation: plant reset, FILL at t = 0, the load separated at t = 3 s by
 * a Disturbance (issue 4), run to 5 s; the safety layer's reaction is read
 * from PlantState (damper) and SafetyEvent (cause, time); --json prints the
 * members of `pamsim scenario separation-triggered --json`.
 * t is plant time from the period in which the FILL was first applied.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pam_headline.h"
#include "pam_safety.h"
#include "pamctl_args.h"
#include "pamctl_drive.h"
#include "pamctl_json.h"
#include "pamctl_names.h"
#include "pamctl_verbs.h"

#define LIFT_LOWER_EXHAUST_S 4.0
#define LIFT_LOWER_END_S 8.0
#define LIFT_LOWER_LOWER_S 4.0 /* run at least this long after the EXHAUST took effect */
#define LIFT_LOWER_GIVE_UP_S 30.0 /* plant time after which a missing EXHAUST is an error */
#define SEPARATION_AT_S 3.0
#define SEPARATION_END_S 5.0

struct scenario_run {
	struct pamctl_drive d;
	struct pam_headline *hl; /* large (its sample record): on the heap */
	double t_fill_s;         /* plant time at the start of the first FILL period */
	double t_exhaust_s;      /* ... of the first EXHAUST period, NAN if none */
	double t_separation_s;   /* ... of the first period without the load */
	uint64_t start_period;   /* PlantState.seq of the rest state the run starts from */
	uint64_t samples;
	uint64_t tripped_states; /* states with the safety layer tripped */
	bool damper_after_separation;
	bool verbose;
};

/* half a period of slack: plant time is a sum of periods */
static bool reached(const struct scenario_run *r, double t_sim_s, double t_rel_s)
{
	return t_sim_s - r->t_fill_s >= t_rel_s - 0.5 / r->d.rate_hz;
}

static void sample(struct scenario_run *r, const pamhil_PlantState *st)
{
	pam_headline_sample(r->hl, st->t_sim_s, st->arm_position_m, st->arm_velocity_m_s);
	r->samples++;
	if (st->safety_state != pamhil_SAFETY_NORMAL)
		r->tripped_states++;
}

/* Reset, then FILL until the first state with the FILL applied: registers
 * the fill at the start of that period and samples the rest state before it
 * (t = 0 of the run) and that first state. */
static int start_lift(struct scenario_run *r)
{
	pamhil_PlantState rest, st;
	int rc = pamctl_drive_reset_to_rest(&r->d, &rest);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	rc = pamctl_drive_set_valve(&r->d, pamhil_VALVE_FILL, 0.0);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	pamhil_PlantState prev = rest;
	for (;;) {
		rc = pamctl_drive_next(&r->d, &st);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
		if (pamctl_drive_applied(&r->d, &st))
			break;
		if (st.safety_state != pamhil_SAFETY_NORMAL) {
			fprintf(stderr, "pamctl: scenario: safety tripped (%s) before the lift began\n",
				pamhil_cause_name(st.safety_cause));
			return PAMCTL_EXIT_NO_SERVER;
		}
		prev = st;
	}
	r->t_fill_s = prev.t_sim_s;
	r->start_period = rest.seq;
	pam_headline_command(r->hl, PAM_HL_FILL, r->t_fill_s);
	sample(r, &prev);
	sample(r, &st);
	return PAMCTL_EXIT_OK;
}

static int run_lift_lower(struct scenario_run *r)
{
	int rc = start_lift(r);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	bool exhaust_sent = false, exhaust_applied = false;
	pamhil_PlantState st, prev;
	prev.t_sim_s = r->t_fill_s;
	for (;;) {
		if (pamctl_interrupted) {
			fprintf(stderr, "pamctl: scenario interrupted\n");
			return PAMCTL_EXIT_NO_SERVER;
		}
		if (!exhaust_sent && reached(r, r->d.last.t_sim_s, LIFT_LOWER_EXHAUST_S)) {
			rc = pamctl_drive_set_valve(&r->d, pamhil_VALVE_EXHAUST, 0.0);
			if (rc != PAMCTL_EXIT_OK)
				return rc;
			exhaust_sent = true;
		}
		prev = r->d.last;
		rc = pamctl_drive_next(&r->d, &st);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
		if (exhaust_sent && !exhaust_applied && pamctl_drive_applied(&r->d, &st)) {
			/* it acted from the start of this period: the previous state's time,
			 * exact unless states were lost in between */
			r->t_exhaust_s = st.seq == prev.seq + 1 ? prev.t_sim_s
							      : st.t_sim_s - 1.0 / r->d.rate_hz;
			pam_headline_command(r->hl, PAM_HL_EXHAUST, r->t_exhaust_s);
			exhaust_applied = true;
		}
		sample(r, &st);
		if (exhaust_applied && reached(r, st.t_sim_s, LIFT_LOWER_END_S) &&
		    reached(r, st.t_sim_s, r->t_exhaust_s - r->t_fill_s + LIFT_LOWER_LOWER_S))
			break;
		if (reached(r, st.t_sim_s, LIFT_LOWER_GIVE_UP_S))
			break;
	}
	if (!exhaust_applied) {
		fprintf(stderr, "pamctl: scenario: the EXHAUST command was never applied\n");
		return PAMCTL_EXIT_NO_SERVER;
	}
	return PAMCTL_EXIT_OK;
}

/* The first trip to TRIPPED in or after period `period` and at or after
 * plant time t_s among the events received, or NULL. The period index keeps
 * counting across plant resets (plant time does not), so it is what tells
 * this run's events from the history of earlier runs. */
static const pamhil_SafetyEvent *trip_after(const struct pamctl_session *s, uint64_t period,
					    double t_s)
{
	const pamhil_SafetyEvent *found = NULL;
	for (size_t i = 0;; i++) {
		const pamhil_SafetyEvent *ev = pamctl_session_event(s, i);
		if (ev == NULL)
			break;
		if (ev->to_state == pamhil_SAFETY_TRIPPED && ev->period >= period &&
		    ev->t_sim_s >= t_s - 1e-9)
			found = ev; /* walking from the newest: keep the oldest match */
	}
	return found;
}

static int run_separation(struct scenario_run *r, const pamhil_SafetyEvent **trip)
{
	int rc = start_lift(r);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	/* the server applies it at plant time t_fill + 3 s: exact in both modes */
	pamhil_Disturbance dist = {
		.kind = pamhil_FAULT_LOAD_SEPARATION,
		.at_time_s = r->t_fill_s + SEPARATION_AT_S,
	};
	rc = pamctl_drive_disturb(&r->d, &dist);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	bool separated = false, tripped_before = false, tripped_after = false;
	pamhil_PlantState st, prev;
	for (;;) {
		if (pamctl_interrupted) {
			fprintf(stderr, "pamctl: scenario interrupted\n");
			return PAMCTL_EXIT_NO_SERVER;
		}
		prev = r->d.last;
		rc = pamctl_drive_next(&r->d, &st);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
		bool load_lost = (st.faults & (1u << pamhil_FAULT_LOAD_SEPARATION)) != 0 ||
				 st.load_kg == 0.0;
		if (!separated && load_lost) {
			r->t_separation_s = st.seq == prev.seq + 1 ? prev.t_sim_s
								 : st.t_sim_s - 1.0 / r->d.rate_hz;
			pam_headline_command(r->hl, PAM_HL_SEPARATION, r->t_separation_s);
			separated = true;
		}
		sample(r, &st);
		if (separated && st.damper_engaged)
			r->damper_after_separation = true;
		if (st.safety_state != pamhil_SAFETY_NORMAL)
			*(separated ? &tripped_after : &tripped_before) = true;
		if (reached(r, st.t_sim_s, SEPARATION_END_S))
			break;
	}
	if (!separated) {
		fprintf(stderr, "pamctl: scenario: the load separation was never applied\n");
		return PAMCTL_EXIT_NO_SERVER;
	}
	/* the SafetyEvent is reliable and published with its period's state:
	 * take what is still in flight; a trip after the separation says it
	 * exists: then wait for it up to the --timeout (a slow machine delays
	 * it) */
	bool expected = tripped_after && !tripped_before;
	int64_t until = pamhil_monotonic_ns() +
			(expected ? pamctl_session_timeout_ns(r->d.s) : DDS_MSECS(200));
	*trip = trip_after(r->d.s, r->start_period, r->t_separation_s);
	while (*trip == NULL && pamhil_monotonic_ns() < until) {
		if (pamctl_session_poll(r->d.s, DDS_MSECS(20)) < 0)
			break;
		*trip = trip_after(r->d.s, r->start_period, r->t_separation_s);
	}
	return PAMCTL_EXIT_OK;
}

static void print_verbose(const struct scenario_run *r)
{
	fprintf(stderr,
		"pamctl: scenario on rig %u (%s, %.0f Hz): fill at %.6f s, %" PRIu64
		" states, %" PRIu64 " missing, %" PRIu64 " commands, %" PRIu64 " steps",
		r->d.s->opt.rig_id, pamhil_mode_name(r->d.s->status.mode), r->d.rate_hz, r->t_fill_s,
		r->samples, r->d.states_missing, r->d.commands_sent, r->d.steps);
	if (!isnan(r->t_exhaust_s))
		fprintf(stderr, ", exhaust applied at %.6f s (t = %.4f s)", r->t_exhaust_s,
			r->t_exhaust_s - r->t_fill_s);
	if (!isnan(r->t_separation_s))
		fprintf(stderr, ", load lost at %.6f s (t = %.4f s)", r->t_separation_s,
			r->t_separation_s - r->t_fill_s);
	fputc('\n', stderr);
}

static void print_lift_lower(const struct scenario_run *r, bool json)
{
	struct pam_headline_figures f;
	pam_headline_figures(r->hl, &f);
	if (json) {
		pam_headline_write_json(stdout, &f);
		fflush(stdout);
		return;
	}
	printf("lift-lower on pamhild rig %u (%s, %.0f Hz)\n", r->d.s->opt.rig_id,
	       pamhil_mode_name(r->d.s->status.mode), r->d.rate_hz);
	printf("  max arm position   %.4f m\n", f.max_arm_position_m);
	printf("  max arm velocity   %.4f m/s\n", f.max_arm_velocity_m_s);
	printf("  lift time (2 %%)    %.4f s\n", f.lift_time_s);
	printf("  lower time         %.4f s\n", f.lower_time_s);
}

static void print_separation(const struct scenario_run *r, const pamhil_SafetyEvent *trip,
			     bool json)
{
	struct pam_headline_figures f;
	pam_headline_figures(r->hl, &f);
	/* latency from the fault's own plant time as the server logged it */
	double t_fault = trip != NULL && trip->fault_time_s >= 0.0 ? trip->fault_time_s
								  : r->t_separation_s;
	double latency_ms = trip != NULL ? (trip->t_sim_s - t_fault) * 1e3 : NAN;
	const char *cause = pamhil_cause_name(trip != NULL ? trip->cause : pamhil_CAUSE_NONE);
	long latency_periods = trip != NULL ? lround((trip->t_sim_s - t_fault) * r->d.rate_hz) : 0;
	char actions[64] = "";
	if (trip != NULL)
		pam_safety_actions_format((uint32_t)trip->actions, actions, sizeof actions);
	if (json) {
		/* the members of `pamsim scenario separation-triggered --json`, in its
		 * order; times from the start of the fill, as pamsim counts them */
		fputc('{', stdout);
		pam_headline_write_json_members(stdout, &f);
		printf(", \"trip_cause\": \"%s\"", cause);
		if (trip != NULL)
			printf(", \"detection_latency_ms\": %.6g, \"detection_latency_periods\": %ld, "
			       "\"t_trip_s\": %.6f",
			       latency_ms, latency_periods, trip->t_sim_s - r->t_fill_s);
		else
			printf(", \"detection_latency_ms\": null, \"detection_latency_periods\": null, "
			       "\"t_trip_s\": null");
		printf(", \"damper_engaged\": %s, \"actions\": \"%s\"}\n",
		       r->damper_after_separation ? "true" : "false", actions);
		fflush(stdout);
		return;
	}
	printf("separation on pamhild rig %u (%s, %.0f Hz)\n", r->d.s->opt.rig_id,
	       pamhil_mode_name(r->d.s->status.mode), r->d.rate_hz);
	printf("  peak arm velocity after separation  %.4f m/s\n",
	       f.peak_arm_velocity_after_separation_m_s);
	printf("  trip cause                          %s\n", cause);
	if (trip != NULL)
		printf("  detection latency                   %.3f ms (%.1f periods)\n", latency_ms,
		       latency_ms * 1e-3 * r->d.rate_hz);
	printf("  damper engaged                      %s\n", r->damper_after_separation ? "yes" : "no");
}

int pamctl_verb_scenario(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--json"}, {.name = "--verbose"}};
	const char *pos[2];
	size_t npos;
	struct pamctl_err err;
	if (pamctl_scan_args("scenario", argc, argv, flags, 2, pos, 2, &npos, &err) < 0)
		return pamctl_usage_error(err.msg);
	if (npos == 0)
		return pamctl_usage_error("scenario: missing name (lift-lower or separation)");
	bool lift_lower = strcmp(pos[0], "lift-lower") == 0;
	if (!lift_lower && strcmp(pos[0], "separation") != 0) {
		snprintf(err.msg, sizeof err.msg,
			 "scenario: '%s' is unknown: must be lift-lower or separation", pos[0]);
		return pamctl_usage_error(err.msg);
	}
	if (npos > 1) {
		snprintf(err.msg, sizeof err.msg, "scenario %s: unexpected argument '%s'", pos[0],
			 pos[1]);
		return pamctl_usage_error(err.msg);
	}
	bool json = flags[0].present;

	struct scenario_run r;
	memset(&r, 0, sizeof r);
	r.verbose = flags[1].present;
	r.t_exhaust_s = NAN;
	r.t_separation_s = NAN;
	r.hl = malloc(sizeof *r.hl);
	if (r.hl == NULL) {
		fprintf(stderr, "pamctl: out of memory\n");
		return PAMCTL_EXIT_NO_SERVER;
	}
	struct pam_headline_cfg cfg;
	pam_headline_cfg_default(&cfg);
	pam_headline_init(r.hl, &cfg);

	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		goto out_free;
	pamctl_catch_signals();
	rc = pamctl_drive_start(&r.d, &s);
	if (rc != PAMCTL_EXIT_OK)
		goto out_close;
	const pamhil_SafetyEvent *trip = NULL;
	rc = lift_lower ? run_lift_lower(&r) : run_separation(&r, &trip);
	if (rc == PAMCTL_EXIT_OK) {
		if (r.verbose)
			print_verbose(&r);
		if (r.d.states_missing > 0)
			fprintf(stderr, "pamctl: warning: %" PRIu64 " PlantStates of the run were lost "
					"(best effort; a loaded machine drops UDP): the figures may be off\n",
				r.d.states_missing);
		if (lift_lower && r.tripped_states > 0)
			fprintf(stderr, "pamctl: warning: the safety layer was tripped in %" PRIu64
					" periods of the run (see pamctl safety status)\n",
				r.tripped_states);
		if (lift_lower)
			print_lift_lower(&r, json);
		else
			print_separation(&r, trip, json);
	}
	/* leave the valve in HOLD rather than in the last scenario command */
	if (rc == PAMCTL_EXIT_OK && !r.d.lockstep &&
	    pamctl_drive_set_valve(&r.d, pamhil_VALVE_HOLD, 0.0) == PAMCTL_EXIT_OK)
		pamctl_session_wait_acks(&s, PAMHIL_TOPIC_VALVE_COMMAND);
out_close:
	pamctl_session_close(&s);
out_free:
	free(r.hl);
	return rc;
}
