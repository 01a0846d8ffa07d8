/* safety_replay.c - pamhil-safety-replay: feed a pamhild recording (the CSV
 * of --record, as pamhil-soak --keep-recording keeps it) through
 * libpamsafety offline, period by period, the way hil_core.c fed the
 * monitors when the recording was made, and report every trip with the
 * monitored value, the load estimate and its baseline, and every period in
 * which the replay and the recording disagree.
 *
 *   pamhil-safety-replay [--rate HZ] [--set KEY=VALUE]... [--plant KEY=VALUE]...
 *                        [--trace FROM:TO] [--quiet] RECORDING.csv...
 *
 * --set takes pamhild's [safety] keys (pam_safety_config_set), --plant its
 * [plant] keys (pam_params_set); defaults are pamhild's (Table 5, the
 * safety defaults of the rate). --trace prints the monitors' inputs and
 * state for the periods FROM..TO. Several files are replayed one after
 * the other, each from a fresh safety state (one pamhild incarnation each).
 * An excerpt (a file whose first row is not period 1) starts from a fresh
 * safety state too (NORMAL, the nominal load as baseline), its first row
 * giving only the plant state the second row's period starts from.
 *
 * What row k of the recording gives (hil_core.c's order): the state at the
 * end of period k, the valve / damper / load applied in period k, the
 * safety state after period k's monitors, and the sensor faults in force.
 * So period k's monitors saw the plant state of row k-1 (x, x', x'', p:
 * true_x / true_pressure plus the sensor bias of row k, x - true_x), the
 * damper force of row k-1's damper at that x', and row k's operator force
 * (the command taken at the start of period k). A recorded reset
 * (TRIPPED -> NORMAL) is replayed with pam_safety_reset(), a plant reset
 * (t_s going back) with pam_safety_init() on the rest state, a recorded
 * watchdog trip with a command age over the timeout in that period (the
 * recording has no command times). CAN flags are not recorded: the CAN
 * monitors are off. Rig recordings (measured = 1) replay with the monitor
 * differentiating x' itself over the recorded plant time, not over the
 * CAN sample times pamhild used: close, not exact.
 *
 * Exit 0: the replay's safety state equals the recording's in every period;
 * 1: some period differs (listed), or a file could not be read; 2: usage.
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hil_core.h"
#include "pam_model.h"

#define PROG "pamhil-safety-replay"
#define MAX_SETS 64
#define MAX_FIELDS 64
#define LINE_MAX_CHARS 4096
#define MISMATCHES_LISTED 20

enum col {
	C_PERIOD, C_T, C_X, C_V, C_A, C_P, C_TRUE_X, C_TRUE_P, C_LOAD, C_OPERATOR, C_VALVE,
	C_DAMPER, C_CONTACT, C_STATE, C_CAUSE, C_FAULTS, C_MEASURED, C_RESIDUAL_X, C_COUNT
};

static const char *const col_name[C_COUNT] = {
	"period", "t_s", "x_m", "v_m_s", "a_m_s2", "pressure_MPa_gauge", "true_x_m",
	"true_pressure_MPa_gauge", "load_kg", "operator_force_N", "valve_mode", "damper",
	"contact", "safety_state", "safety_cause", "faults", "measured", "residual_x_m",
};

struct row {
	uint64_t period;
	double t_s, x_m, v_m_s, a_m_s2, p_Pa, true_x_m, true_p_Pa, load_kg, operator_N;
	int valve, damper, contact, state, cause;
	unsigned faults;
	bool measured;
	double residual_x_m;
};

struct options {
	double rate_hz; /* 0: from the recording's t_s */
	const char *sets[MAX_SETS];
	unsigned n_sets;
	const char *plant_sets[MAX_SETS];
	unsigned n_plant_sets;
	bool trace;
	uint64_t trace_from, trace_to;
	bool quiet;
};

struct replay {
	struct pam_params params;
	struct pam_safety_config cfg;
	struct pam_safety s;
	uint64_t rows, trips, recorded_trips, mismatches, gaps, plant_resets, resets;
	bool have_prev;
	struct row prev;
};

static int usage(FILE *f)
{
	fprintf(f, "usage: " PROG " [--rate HZ] [--set KEY=VALUE]... [--plant KEY=VALUE]...\n"
		   "       [--trace FROM:TO] [--quiet] RECORDING.csv...\n"
		   "(see the top of tests/soak/safety_replay.c and docs/realtime.md)\n");
	return 2;
}

static int split_key(const char *kv, char *key, size_t keylen, const char **value)
{
	const char *eq = strchr(kv, '=');
	if (eq == NULL || eq == kv || (size_t)(eq - kv) >= keylen)
		return -1;
	memcpy(key, kv, (size_t)(eq - kv));
	key[eq - kv] = '\0';
	*value = eq + 1;
	return 0;
}

static int parse_args(int argc, char **argv, struct options *o, int *first_file)
{
	memset(o, 0, sizeof *o);
	int i = 1;
	for (; i < argc && argv[i][0] == '-' && argv[i][1] == '-'; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (strcmp(a, "--help") == 0) {
			usage(stdout);
			exit(0);
		} else if (strcmp(a, "--quiet") == 0) {
			o->quiet = true;
			continue;
		}
		if (v == NULL) {
			fprintf(stderr, PROG ": %s needs a value\n", a);
			return -1;
		}
		i++;
		if (strcmp(a, "--rate") == 0) {
			char *end = NULL;
			o->rate_hz = strtod(v, &end);
			if (end == v || *end != '\0' || !(o->rate_hz >= 10.0 && o->rate_hz <= 1e5)) {
				fprintf(stderr, PROG ": --rate %s: must be a number in [10, 100000] Hz\n", v);
				return -1;
			}
		} else if (strcmp(a, "--set") == 0 || strcmp(a, "--plant") == 0) {
			bool plant = strcmp(a, "--plant") == 0;
			unsigned *n = plant ? &o->n_plant_sets : &o->n_sets;
			if (*n >= MAX_SETS) {
				fprintf(stderr, PROG ": %s: at most %d\n", a, MAX_SETS);
				return -1;
			}
			(plant ? o->plant_sets : o->sets)[(*n)++] = v;
		} else if (strcmp(a, "--trace") == 0) {
			unsigned long long from, to;
			if (sscanf(v, "%llu:%llu", &from, &to) != 2 || from > to) {
				fprintf(stderr, PROG ": --trace %s: must be FROM:TO periods, FROM <= TO\n", v);
				return -1;
			}
			o->trace = true;
			o->trace_from = from;
			o->trace_to = to;
		} else {
			fprintf(stderr, PROG ": unknown option '%s'\n", a);
			return -1;
		}
	}
	if (i >= argc) {
		fprintf(stderr, PROG ": no recording given\n");
		return -1;
	}
	*first_file = i;
	return 0;
}

/* ---- CSV ---- */

static int split_fields(char *line, char *field[MAX_FIELDS])
{
	int n = 0;
	line[strcspn(line, "\r\n")] = '\0';
	for (char *p = line;; p++) {
		if (n == MAX_FIELDS)
			return -1;
		field[n++] = p;
		p = strchr(p, ',');
		if (p == NULL)
			return n;
		*p = '\0';
	}
}

static int map_header(char *line, int map[C_COUNT], const char *path)
{
	char *field[MAX_FIELDS];
	int n = split_fields(line, field);
	for (int c = 0; c < C_COUNT; c++) {
		map[c] = -1;
		for (int i = 0; i < n; i++)
			if (strcmp(field[i], col_name[c]) == 0)
				map[c] = i;
		if (map[c] < 0 && c != C_RESIDUAL_X && c != C_MEASURED && c != C_OPERATOR) {
			fprintf(stderr, PROG ": %s: no column '%s' in the header\n", path, col_name[c]);
			return -1;
		}
	}
	return 0;
}

static double num(char *const field[], const int map[], int c, double dflt)
{
	return map[c] < 0 ? dflt : strtod(field[map[c]], NULL);
}

static int parse_row(char *line, const int map[C_COUNT], int n_cols, double p_atm_Pa, struct row *r)
{
	char *field[MAX_FIELDS];
	if (split_fields(line, field) != n_cols)
		return -1;
	r->period = strtoull(field[map[C_PERIOD]], NULL, 10);
	r->t_s = num(field, map, C_T, 0);
	r->x_m = num(field, map, C_X, 0);
	r->v_m_s = num(field, map, C_V, 0);
	r->a_m_s2 = num(field, map, C_A, 0);
	r->p_Pa = num(field, map, C_P, 0) * 1e6 + p_atm_Pa;
	r->true_x_m = num(field, map, C_TRUE_X, 0);
	r->true_p_Pa = num(field, map, C_TRUE_P, 0) * 1e6 + p_atm_Pa;
	r->load_kg = num(field, map, C_LOAD, 0);
	r->operator_N = num(field, map, C_OPERATOR, 0);
	r->valve = (int)num(field, map, C_VALVE, 0);
	r->damper = (int)num(field, map, C_DAMPER, 0);
	r->contact = (int)num(field, map, C_CONTACT, 0);
	r->state = (int)num(field, map, C_STATE, 0);
	r->cause = (int)num(field, map, C_CAUSE, 0);
	r->faults = (unsigned)num(field, map, C_FAULTS, 0);
	r->measured = num(field, map, C_MEASURED, 0) != 0.0;
	r->residual_x_m = num(field, map, C_RESIDUAL_X, 0);
	return 0;
}

/* ---- the replay ---- */

static int configure(struct replay *rp, const struct options *o, double period_s)
{
	struct pam_error err;
	char key[128], msg[256];
	const char *value;
	pam_params_table5(&rp->params);
	for (unsigned i = 0; i < o->n_plant_sets; i++) {
		if (split_key(o->plant_sets[i], key, sizeof key, &value) != 0) {
			fprintf(stderr, PROG ": --plant %s: must be KEY=VALUE\n", o->plant_sets[i]);
			return -1;
		}
		if (pam_params_set(&rp->params, key, value, &err) != PAM_OK) {
			fprintf(stderr, PROG ": --plant %s: %s\n", o->plant_sets[i], err.msg);
			return -1;
		}
	}
	hil_core_safety_defaults(&rp->cfg, &rp->params, period_s);
	for (unsigned i = 0; i < o->n_sets; i++) {
		if (split_key(o->sets[i], key, sizeof key, &value) != 0) {
			fprintf(stderr, PROG ": --set %s: must be KEY=VALUE\n", o->sets[i]);
			return -1;
		}
		const char *k = strncmp(key, "safety.", 7) == 0 ? key + 7 : key;
		if (pam_safety_config_set(&rp->cfg, k, value, msg, sizeof msg) != 0) {
			fprintf(stderr, PROG ": --set %s: %s\n", o->sets[i], msg);
			return -1;
		}
	}
	hil_core_safety_model(&rp->cfg, &rp->params);
	rp->cfg.can_enabled = false;
	if (pam_safety_config_validate(&rp->cfg, msg, sizeof msg) != 0) {
		fprintf(stderr, PROG ": safety config: %s\n", msg);
		return -1;
	}
	pam_safety_init(&rp->s, &rp->cfg);
	return 0;
}

/* What period k's monitors saw: the plant state of row k-1 (prev == NULL:
 * the rest state a start or a plant reset leaves), measured through the
 * sensor faults of row k. */
static void monitor_inputs(const struct replay *rp, const struct row *prev, const struct row *r,
			   bool watchdog_trip, struct pam_safety_inputs *si)
{
	const struct pam_params *p = &rp->params;
	double x_m = 0.0, v_m_s = 0.0, a_m_s2 = 0.0, p_Pa = p->pneu.p_atm_Pa, t_s = 0.0;
	bool damper = false;
	if (prev != NULL) {
		x_m = prev->true_x_m;
		v_m_s = prev->v_m_s;
		a_m_s2 = prev->a_m_s2;
		p_Pa = prev->true_p_Pa;
		t_s = prev->t_s;
		damper = prev->damper != 0;
	}
	double x_meas_m = x_m, p_meas_Pa = p_Pa;
	if (r->faults & (1u << HIL_FAULT_SENSOR_STUCK)) {
		x_meas_m = r->x_m; /* frozen at the value the row shows */
		p_meas_Pa = r->p_Pa;
	} else if (r->faults & (1u << HIL_FAULT_SENSOR_BIAS)) {
		x_meas_m = x_m + (r->x_m - r->true_x_m);
		p_meas_Pa = p_Pa + (r->p_Pa - r->true_p_Pa);
	}
	memset(si, 0, sizeof *si);
	si->period = r->period;
	si->t_s = t_s;
	si->x_m = x_meas_m;
	si->v_m_s = v_m_s;
	si->a_m_s2 = a_m_s2;
	si->accel_valid = !r->measured;
	si->p_Pa = p_meas_Pa;
	si->muscle_force_N = pam_force(&p->muscle, x_meas_m, p_meas_Pa, p->pneu.p_atm_Pa);
	si->damper_force_N = pam_damper_force(&p->manip, damper, v_m_s);
	si->operator_force_N = r->operator_N;
	si->command_age_s = watchdog_trip ? 2.0 * rp->cfg.watchdog_timeout_s : 0.0;
	si->residual_x_m = r->measured ? r->residual_x_m : 0.0;
}

static void print_event(const char *who, const struct replay *rp, const struct row *r,
			const struct pam_safety_event *ev, const struct pam_safety_inputs *si)
{
	printf("%s trip: period %llu t %.6f s cause %s value %.6g bound %.6g | arm x %.5f m v %.5f m/s"
	       " a %.3f m/s^2 p %.5f MPa gauge, load estimate %.4f kg, baseline %.4f kg;"
	       " recorded load %g kg, valve %d, damper %d, contact %d, faults 0x%x, x bias %.6g m\n",
	       who, (unsigned long long)r->period, si->t_s, pam_trip_cause_name(ev->cause), ev->value,
	       ev->bound, ev->arm_position_m, ev->arm_velocity_m_s, ev->arm_accel_m_s2,
	       (si->p_Pa - rp->params.pneu.p_atm_Pa) / 1e6, ev->load_estimate_kg,
	       rp->s.load_baseline_kg, r->load_kg, r->valve, r->damper, r->contact, r->faults,
	       r->x_m - r->true_x_m);
}

static void trace_line(const struct replay *rp, const struct row *r, const struct pam_safety_inputs *si,
		       const struct pam_safety_output *so)
{
	double K = rp->cfg.model.K;
	printf("  %llu t %.4f arm x %.5f v %.5f a %.3f p %.5f T %.2f PD %.2f Q %g | est %.4f%s base %.4f"
	       " state %d/%d cause %d active 0x%x | rec load %g valve %d damper %d contact %d faults 0x%x\n",
	       (unsigned long long)r->period, si->t_s, K * si->x_m, K * si->v_m_s, K * si->a_m_s2,
	       (si->p_Pa - rp->params.pneu.p_atm_Pa) / 1e6, si->muscle_force_N, si->damper_force_N,
	       si->operator_force_N, so->load_estimate_kg, so->load_estimate_valid ? "" : "(invalid)",
	       so->load_baseline_kg, so->state, r->state, so->cause, so->active_causes, r->load_kg,
	       r->valve, r->damper, r->contact, r->faults);
}

static void replay_row(struct replay *rp, const struct options *o, const struct row *r)
{
	/* row P is period P's end (hil_core counts the period done): a recording
	 * starts at 1, an excerpt later, and its first row is the lead-in */
	if (!rp->have_prev && r->period > 1) {
		rp->prev = *r;
		rp->have_prev = true;
		return;
	}
	const struct row *prev = rp->have_prev ? &rp->prev : NULL;
	bool plant_reset = prev != NULL && r->t_s < prev->t_s - 0.5 * rp->cfg.period_s;
	if (plant_reset) {
		pam_safety_init(&rp->s, &rp->cfg);
		rp->plant_resets++;
		prev = NULL;
	} else if (prev != NULL && r->period != prev->period + 1) {
		rp->gaps++; /* rows lost: the previous row stands in for the missing state */
	}
	int rec_prev_state = rp->have_prev ? rp->prev.state : PAM_SAFETY_NORMAL;
	bool watchdog_trip = r->state == PAM_SAFETY_TRIPPED && r->cause == PAM_CAUSE_WATCHDOG &&
			     (rec_prev_state == PAM_SAFETY_NORMAL || plant_reset);

	struct pam_safety_inputs si;
	struct pam_safety_output so;
	monitor_inputs(rp, prev, r, watchdog_trip, &si);
	if (pam_safety_step(&rp->s, &rp->cfg, &si, &so) > 0) {
		rp->trips++;
		if (!o->quiet)
			print_event("replay", rp, r, &so.event, &si);
	}
	if (r->state == PAM_SAFETY_NORMAL && rp->s.state == PAM_SAFETY_TRIPPED &&
	    rec_prev_state == PAM_SAFETY_TRIPPED) {
		struct pam_safety_output ro;
		if (pam_safety_reset(&rp->s, &rp->cfg, &si, &ro) > 0) {
			so = ro;
			rp->resets++;
		}
	}
	if (r->state == PAM_SAFETY_TRIPPED && (rec_prev_state == PAM_SAFETY_NORMAL || plant_reset)) {
		rp->recorded_trips++;
		if (!o->quiet)
			printf("recorded trip: period %llu t %.6f s cause %s\n", (unsigned long long)r->period,
			       si.t_s, pam_trip_cause_name((enum pam_trip_cause)r->cause));
	}
	bool differs = so.state != (enum pam_safety_state)r->state ||
		       (r->state == PAM_SAFETY_TRIPPED && so.cause != (enum pam_trip_cause)r->cause);
	if (differs) {
		if (rp->mismatches < MISMATCHES_LISTED)
			printf("differs: period %llu t %.6f s: replay %s/%s, recording %s/%s\n",
			       (unsigned long long)r->period, si.t_s, pam_safety_state_name(so.state),
			       pam_trip_cause_name(so.cause),
			       pam_safety_state_name((enum pam_safety_state)r->state),
			       pam_trip_cause_name((enum pam_trip_cause)r->cause));
		rp->mismatches++;
	}
	if (o->trace && r->period >= o->trace_from && r->period <= o->trace_to)
		trace_line(rp, r, &si, &so);
	rp->prev = *r;
	rp->have_prev = true;
	rp->rows++;
}

/* The period from the first rows' plant time steps (t_s of row k is the
 * end of period k: a constant step in sim, lockstep and rig mode). */
static double guess_period(FILE *f, const int map[C_COUNT], int n_cols, double p_atm_Pa)
{
	char line[LINE_MAX_CHARS];
	struct row a, b;
	long pos = ftell(f);
	double dt = 0.0;
	if (fgets(line, sizeof line, f) && parse_row(line, map, n_cols, p_atm_Pa, &a) == 0 &&
	    fgets(line, sizeof line, f) && parse_row(line, map, n_cols, p_atm_Pa, &b) == 0 &&
	    b.period == a.period + 1)
		dt = b.t_s - a.t_s;
	fseek(f, pos, SEEK_SET);
	return dt;
}

static int replay_file(const char *path, const struct options *o, struct replay *total)
{
	FILE *f = fopen(path, "r");
	if (f == NULL) {
		fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
		return -1;
	}
	char line[LINE_MAX_CHARS], header[LINE_MAX_CHARS];
	int map[C_COUNT];
	if (fgets(line, sizeof line, f) == NULL) {
		fprintf(stderr, PROG ": %s: empty\n", path);
		fclose(f);
		return -1;
	}
	snprintf(header, sizeof header, "%s", line);
	char *field[MAX_FIELDS];
	int n_cols = split_fields(header, field);
	if (n_cols < 0 || map_header(line, map, path) != 0) {
		fclose(f);
		return -1;
	}
	struct pam_params p;
	pam_params_table5(&p);
	double period_s = o->rate_hz > 0.0 ? 1.0 / o->rate_hz : guess_period(f, map, n_cols, p.pneu.p_atm_Pa);
	if (!(period_s >= 1e-5 && period_s <= 0.1)) {
		fprintf(stderr, PROG ": %s: cannot tell the period from the first rows: give --rate\n", path);
		fclose(f);
		return -1;
	}
	struct replay *rp = calloc(1, sizeof *rp);
	if (rp == NULL || configure(rp, o, period_s) != 0) {
		free(rp);
		fclose(f);
		return -1;
	}
	uint64_t bad = 0;
	struct row r;
	while (fgets(line, sizeof line, f) != NULL) {
		if (line[strlen(line) - 1] != '\n' || parse_row(line, map, n_cols, rp->params.pneu.p_atm_Pa, &r) != 0) {
			bad++; /* a SIGKILLed server's last row */
			continue;
		}
		replay_row(rp, o, &r);
	}
	fclose(f);
	printf("%s: %llu rows at %g Hz, %llu trips replayed, %llu recorded, %llu periods differ,"
	       " %llu resets, %llu plant resets, %llu row gaps, %llu bad rows\n",
	       path, (unsigned long long)rp->rows, 1.0 / period_s, (unsigned long long)rp->trips,
	       (unsigned long long)rp->recorded_trips, (unsigned long long)rp->mismatches,
	       (unsigned long long)rp->resets, (unsigned long long)rp->plant_resets,
	       (unsigned long long)rp->gaps, (unsigned long long)bad);
	total->rows += rp->rows;
	total->trips += rp->trips;
	total->recorded_trips += rp->recorded_trips;
	total->mismatches += rp->mismatches;
	free(rp);
	return 0;
}

int main(int argc, char **argv)
{
	struct options o;
	int first = 0;
	if (parse_args(argc, argv, &o, &first) != 0)
		return usage(stderr);
	struct replay total;
	memset(&total, 0, sizeof total);
	int status = 0;
	for (int i = first; i < argc; i++)
		if (replay_file(argv[i], &o, &total) != 0)
			status = 1;
	if (argc - first > 1)
		printf("total: %llu rows, %llu trips replayed, %llu recorded, %llu periods differ\n",
		       (unsigned long long)total.rows, (unsigned long long)total.trips,
		       (unsigned long long)total.recorded_trips, (unsigned long long)total.mismatches);
	return status != 0 || total.mismatches != 0 ? 1 : 0;
}
