/* pamctl_excite.c - `pamctl excite [--duration S] [--seed N] [--record FILE]
 * [--range LO,HI] [--noise-position M] [--noise-pressure MPA]
 * [--signal prbs|chirp|mixed]`: plays an
 * excitation for identification (pamsim identify, docs/identification.md)
 * on a running pamhild and records every PlantState of it in the recording
 * schema (idl/pamhil_recording.c).
 *
 * The run: the plant reset to rest under HOLD (sim, lockstep; a rig starts
 * from the rest it is in), the optional seeded sensor noise injected (sim,
 * lockstep), then
 *   1. lift-off: FILL until the arm is inside the range;
 *   2. a pseudo-random sequence of valve modes (mixed: the first 60 % of
 *      the time, prbs: all of it, chirp: none):
 *      FILL, HOLD or EXHAUST, each held 40..400 ms, seeded;
 *   3. a proportional-valve chirp (the rest but 2 s): u = 0.8 sin(phase),
 *      the frequency swept 0.2 -> 3 Hz;
 *   4. EXHAUST for 2 s: the lowering and the landing on the stop.
 * A command that would carry the arm out of the range [LO, HI] of X_M, or
 * beyond half the default over-speed bound in its direction, is reversed
 * (FILL <-> EXHAUST, u -> -u), so that the safety layer never trips. A trip
 * ends the run with an error.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pamctl_args.h"
#include "pamctl_drive.h"
#include "pamctl_names.h"
#include "pamctl_verbs.h"
#include "pamhil_limits.h"
#include "pamhil_recording.h"

#define EXCITE_DURATION_MAX_S 3600.0
#define PRBS_SHARE 0.6
#define LOWER_S 2.0
#define BIT_MIN_S 0.04
#define BIT_MAX_S 0.4
#define CHIRP_F0_HZ 0.2
#define CHIRP_F1_HZ 3.0
#define CHIRP_AMPLITUDE 0.8
#define SPEED_GUARD_M_S 1.5 /* half the default v_max of 3 m/s: the pressure lags a reversal */
#define LIFT_GIVE_UP_S 10.0

struct excite {
	struct pamctl_drive d;
	FILE *csv;
	uint64_t rng;
	double lo_m, hi_m;     /* range of X_M */
	double duration_s;
	double t0_s;           /* plant time of the rest state the run starts from */
	uint64_t rows, reversals;
	int32_t mode;          /* the current command */
	double u;
	double prbs_share;     /* of the time before the lowering */
};

static uint64_t splitmix64(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

static double uniform01(uint64_t *s)
{
	return (double)(splitmix64(s) >> 11) * 0x1.0p-53;
}

static int command(struct excite *e, int32_t mode, double u)
{
	if (mode == e->mode && u == e->u)
		return PAMCTL_EXIT_OK;
	e->mode = mode;
	e->u = u;
	return pamctl_drive_set_valve(&e->d, mode, u);
}

/* The command with the range and speed guards applied: a fill (u > 0)
 * never drives the arm beyond HI or faster up than the guard, an exhaust
 * (u < 0) never below LO or faster down. */
static void guard(struct excite *e, const pamhil_PlantState *st, int32_t *mode, double *u)
{
	const double X = st->arm_position_m, V = st->arm_velocity_m_s;
	const double dir = *mode == pamhil_VALVE_FILL ? 1.0 : *mode == pamhil_VALVE_EXHAUST ? -1.0
		: *mode == pamhil_VALVE_PROPORTIONAL ? (*u > 0.0 ? 1.0 : *u < 0.0 ? -1.0 : 0.0) : 0.0;
	bool reverse = (dir > 0.0 && (X > e->hi_m || V > SPEED_GUARD_M_S)) ||
		       (dir < 0.0 && (X < e->lo_m || V < -SPEED_GUARD_M_S));
	if (!reverse)
		return;
	e->reversals++;
	if (*mode == pamhil_VALVE_PROPORTIONAL)
		*u = -*u;
	else
		*mode = *mode == pamhil_VALVE_FILL ? pamhil_VALVE_EXHAUST : pamhil_VALVE_FILL;
}

static int next(struct excite *e, pamhil_PlantState *st)
{
	int rc = pamctl_drive_next(&e->d, st);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	struct pamhil_recording_row row = {.state = *st, .have_server_columns = false};
	pamhil_recording_write_row(e->csv, &row);
	e->rows++;
	if (st->safety_state != pamhil_SAFETY_NORMAL) {
		fprintf(stderr, "pamctl: excite: the safety layer tripped (%s) at t = %.3f s: the run "
				"is cut there\n",
			pamhil_cause_name(st->safety_cause), st->t_sim_s - e->t0_s);
		return PAMCTL_EXIT_NO_SERVER;
	}
	if (pamctl_interrupted) {
		fprintf(stderr, "pamctl: excite interrupted\n");
		return PAMCTL_EXIT_NO_SERVER;
	}
	return PAMCTL_EXIT_OK;
}

static int inject_noise(struct excite *e, int32_t channel, double sigma_si)
{
	if (!(sigma_si > 0.0))
		return PAMCTL_EXIT_OK;
	pamhil_Disturbance dist = {.kind = pamhil_FAULT_SENSOR_NOISE, .channel = channel,
				   .value = sigma_si, .at_time_s = -1.0};
	return pamctl_drive_disturb(&e->d, &dist);
}

static int run(struct excite *e, double noise_x_m, double noise_p_Pa)
{
	pamhil_PlantState rest, st;
	int rc = pamctl_drive_reset_to_rest(&e->d, &rest);
	if (rc == PAMCTL_EXIT_OK && (noise_x_m > 0.0 || noise_p_Pa > 0.0) &&
	    e->d.s->status.mode == pamhil_MODE_RIG) {
		fprintf(stderr, "pamctl: excite: --noise-* is for a simulated plant (a rig's sensors "
				"have their own)\n");
		return PAMCTL_EXIT_USAGE;
	}
	if (rc == PAMCTL_EXIT_OK)
		rc = inject_noise(e, pamhil_SENSOR_POSITION, noise_x_m);
	if (rc == PAMCTL_EXIT_OK)
		rc = inject_noise(e, pamhil_SENSOR_PRESSURE, noise_p_Pa);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	e->t0_s = rest.t_sim_s;
	e->mode = pamhil_VALVE_HOLD;
	e->u = 0.0;
	pamhil_recording_write_header(e->csv);
	/* the rest state: the replay's start */
	struct pamhil_recording_row row = {.state = rest, .have_server_columns = false};
	pamhil_recording_write_row(e->csv, &row);
	e->rows++;

	/* 1. lift-off into the range, under the speed guard */
	rc = command(e, pamhil_VALVE_FILL, 0.0);
	double t = 0.0;
	while (rc == PAMCTL_EXIT_OK) {
		rc = next(e, &st);
		if (rc == PAMCTL_EXIT_OK) {
			int32_t mode = pamhil_VALVE_FILL;
			double u = 0.0;
			if (st.arm_velocity_m_s > SPEED_GUARD_M_S)
				mode = pamhil_VALVE_EXHAUST, e->reversals++;
			rc = command(e, mode, u);
		}
		t = st.t_sim_s - e->t0_s;
		if (rc != PAMCTL_EXIT_OK || st.arm_position_m >= e->lo_m)
			break;
		if (t > LIFT_GIVE_UP_S) {
			fprintf(stderr, "pamctl: excite: the arm did not reach X_M = %g m within %g s of "
					"FILL (X_M %.4f m)\n", e->lo_m, LIFT_GIVE_UP_S, st.arm_position_m);
			return PAMCTL_EXIT_NO_SERVER;
		}
	}
	const double t_prbs_end = e->prbs_share * (e->duration_s - LOWER_S);
	const double t_chirp_end = e->duration_s - LOWER_S;
	double bit_end = t, phase = 0.0, t_chirp0 = -1.0;
	int32_t want = pamhil_VALVE_FILL;
	while (rc == PAMCTL_EXIT_OK && t < e->duration_s) {
		int32_t mode;
		double u = 0.0;
		if (t < t_prbs_end) {
			/* 2. PRBS of valve modes */
			if (t >= bit_end) {
				const double r = uniform01(&e->rng);
				want = r < 0.4 ? pamhil_VALVE_FILL : r < 0.8 ? pamhil_VALVE_EXHAUST
									 : pamhil_VALVE_HOLD;
				bit_end = t + BIT_MIN_S + (BIT_MAX_S - BIT_MIN_S) * uniform01(&e->rng);
			}
			mode = want;
		} else if (t < t_chirp_end) {
			/* 3. chirp on the proportional valve */
			if (t_chirp0 < 0.0)
				t_chirp0 = t;
			const double span = t_chirp_end - t_chirp0;
			const double f = CHIRP_F0_HZ + (CHIRP_F1_HZ - CHIRP_F0_HZ) * (t - t_chirp0) / span;
			phase += 2.0 * M_PI * f / e->d.rate_hz;
			mode = pamhil_VALVE_PROPORTIONAL;
			u = CHIRP_AMPLITUDE * sin(phase);
		} else {
			/* 4. lower to the stop */
			mode = pamhil_VALVE_EXHAUST;
		}
		if (t < t_chirp_end)
			guard(e, &st, &mode, &u);
		rc = command(e, mode, u);
		if (rc == PAMCTL_EXIT_OK)
			rc = next(e, &st);
		t = st.t_sim_s - e->t0_s;
	}
	return rc;
}

static int parse_range(const char *text, double *lo, double *hi, struct pamctl_err *err)
{
	char buf[64];
	if (strlen(text) >= sizeof buf)
		return pamctl_err_set(err, "excite --range '%.30s...': too long", text);
	strcpy(buf, text);
	char *comma = strchr(buf, ',');
	if (comma == NULL)
		return pamctl_err_set(err, "excite --range '%s': expected LO,HI (X_M in m)", text);
	*comma = '\0';
	if (pamctl_parse_double(buf, "excite --range LO", 0.0, 10.0, lo, err) < 0 ||
	    pamctl_parse_double(comma + 1, "excite --range HI", 0.0, 10.0, hi, err) < 0)
		return -1;
	if (!(*hi > *lo + 0.05))
		return pamctl_err_set(err, "excite --range %g,%g: HI must exceed LO by more than 0.05 m",
				      *lo, *hi);
	return 0;
}

int pamctl_verb_excite(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {
		{.name = "--duration", .takes_value = true}, {.name = "--seed", .takes_value = true},
		{.name = "--record", .takes_value = true},   {.name = "--range", .takes_value = true},
		{.name = "--noise-position", .takes_value = true},
		{.name = "--noise-pressure", .takes_value = true},
		{.name = "--signal", .takes_value = true},
	};
	const size_t nflags = sizeof flags / sizeof flags[0];
	const char *pos[1];
	size_t npos;
	struct pamctl_err err;
	if (pamctl_scan_args("excite", argc, argv, flags, nflags, pos, 1, &npos, &err) < 0)
		return pamctl_usage_error(err.msg);
	if (npos > 0) {
		snprintf(err.msg, sizeof err.msg, "excite: unexpected argument '%s'", pos[0]);
		return pamctl_usage_error(err.msg);
	}
	struct excite e;
	memset(&e, 0, sizeof e);
	e.duration_s = 20.0;
	e.lo_m = 0.25;
	e.hi_m = 0.85;
	uint64_t seed = 1;
	double noise_x = 0.0, noise_p_MPa = 0.0;
	const char *path = "excite.csv";
	if ((flags[0].present && pamctl_parse_duration(flags[0].value, "excite --duration", 4.0,
						       EXCITE_DURATION_MAX_S, &e.duration_s, &err) < 0) ||
	    (flags[1].present &&
	     pamctl_parse_u64(flags[1].value, "excite --seed", 0, UINT64_MAX, &seed, &err) < 0) ||
	    (flags[3].present && parse_range(flags[3].value, &e.lo_m, &e.hi_m, &err) < 0) ||
	    (flags[4].present && pamctl_parse_double(flags[4].value, "excite --noise-position", 0.0,
						     PAMHIL_SENSOR_NOISE_MAX_M, &noise_x, &err) < 0) ||
	    (flags[5].present &&
	     pamctl_parse_double(flags[5].value, "excite --noise-pressure", 0.0,
				 PAMHIL_SENSOR_NOISE_MAX_PA * 1e-6, &noise_p_MPa, &err) < 0))
		return pamctl_usage_error(err.msg);
	if (flags[2].present)
		path = flags[2].value;
	e.prbs_share = PRBS_SHARE;
	if (flags[6].present) {
		if (strcmp(flags[6].value, "prbs") == 0) {
			e.prbs_share = 1.0;
		} else if (strcmp(flags[6].value, "chirp") == 0) {
			e.prbs_share = 0.0;
		} else if (strcmp(flags[6].value, "mixed") != 0) {
			snprintf(err.msg, sizeof err.msg,
				 "excite --signal '%s': must be prbs, chirp or mixed", flags[6].value);
			return pamctl_usage_error(err.msg);
		}
	}
	e.rng = seed;
	e.csv = fopen(path, "w");
	if (e.csv == NULL) {
		snprintf(err.msg, sizeof err.msg, "excite --record %s: cannot create it", path);
		return pamctl_usage_error(err.msg);
	}

	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc == PAMCTL_EXIT_OK) {
		pamctl_catch_signals();
		rc = pamctl_drive_start(&e.d, &s);
		if (rc == PAMCTL_EXIT_OK)
			rc = run(&e, noise_x, noise_p_MPa * 1e6);
		/* leave the valve in HOLD */
		if (e.d.s != NULL && !e.d.lockstep &&
		    pamctl_drive_set_valve(&e.d, pamhil_VALVE_HOLD, 0.0) == PAMCTL_EXIT_OK)
			pamctl_session_wait_acks(&s, PAMHIL_TOPIC_VALVE_COMMAND);
		pamctl_session_close(&s);
	}
	if (fclose(e.csv) != 0 && rc == PAMCTL_EXIT_OK) {
		fprintf(stderr, "pamctl: excite --record %s: write error\n", path);
		rc = PAMCTL_EXIT_NO_SERVER;
	}
	if (rc == PAMCTL_EXIT_OK)
		printf("excite: %" PRIu64 " states of %.1f s into %s (seed %" PRIu64 ", X_M in [%g, %g] m, "
		       "%" PRIu64 " commands reversed by the range and speed guards, %" PRIu64
		       " states lost)\n",
		       e.rows, e.duration_s, path, seed, e.lo_m, e.hi_m, e.reversals, e.d.states_missing);
	return rc;
}
