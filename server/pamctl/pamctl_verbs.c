/* pamctl_verbs.c - pamctl's one-shot commands (valve, operator, disturb,
 * safety, record-server, reset-plant, step) and its observers (status,
 * watch, record). Bounds checked here are pamhild's defaults
 * (idl/pamhil_limits.h) so that an obviously bad value is refused before it
 * is sent; the server checks again and counts what it rejects.
 */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pamctl_args.h"
#include "pamctl_json.h"
#include "pamctl_names.h"
#include "pamhil_limits.h"
#include "pamhil_topics.h"
#include "pamctl_verbs.h"

#define REPEAT_HZ_MAX 10000.0
#define FOR_MAX_S 86400.0
#define WATCH_LINE_PERIOD_NS DDS_MSECS(100) /* ~10 lines/s */

volatile sig_atomic_t pamctl_interrupted;

static void on_signal(int sig)
{
	(void)sig;
	pamctl_interrupted = 1;
}

void pamctl_catch_signals(void)
{
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
}

int pamctl_usage_error(const char *msg)
{
	fprintf(stderr, "pamctl: %s\n", msg);
	return PAMCTL_EXIT_USAGE;
}

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))

/* Scan the verb's words; on a bad one print it and return the usage code. */
#define SCAN_OR_USAGE(verb, flags, pos, npos)                                                    \
	do {                                                                                     \
		struct pamctl_err e_;                                                            \
		if (pamctl_scan_args((verb), argc, argv, (flags), N_OF(flags), (pos), N_OF(pos), \
				     &(npos), &e_) < 0)                                          \
			return pamctl_usage_error(e_.msg);                                       \
	} while (0)

/* The same for a verb without flags. */
#define SCAN_POS_OR_USAGE(verb, pos, npos)                                                       \
	do {                                                                                     \
		struct pamctl_err e_;                                                            \
		if (pamctl_scan_args((verb), argc, argv, NULL, 0, (pos), N_OF(pos), &(npos),     \
				     &e_) < 0)                                                   \
			return pamctl_usage_error(e_.msg);                                       \
	} while (0)

static void note_if_tripped(const struct pamctl_session *s)
{
	if (s->have_status && s->status.safety_state != pamhil_SAFETY_NORMAL)
		fprintf(stderr,
			"pamctl: note: safety is tripped (cause %s): controller commands are not "
			"applied until `pamctl safety reset`\n",
			pamctl_cause_name(s->status.safety_cause));
}

/* ---- valve ---- */

static void sleep_until_ns(int64_t t_ns)
{
	struct timespec ts = {.tv_sec = t_ns / 1000000000, .tv_nsec = t_ns % 1000000000};
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
		if (pamctl_interrupted)
			return;
}

int pamctl_verb_valve(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--repeat", .takes_value = true},
				      {.name = "--for", .takes_value = true}};
	const char *pos[2];
	size_t npos;
	struct pamctl_err err;
	SCAN_OR_USAGE("valve", flags, pos, npos);
	if (npos == 0)
		return pamctl_usage_error("valve: missing mode (fill, hold, exhaust or prop U)");
	int32_t mode = pamctl_valve_from_name(pos[0]);
	if (mode < 0) {
		snprintf(err.msg, sizeof err.msg,
			 "valve: mode '%s' is unknown: must be fill, hold, exhaust or prop", pos[0]);
		return pamctl_usage_error(err.msg);
	}
	double u = 0.0;
	if (mode == pamhil_VALVE_PROPORTIONAL) {
		if (npos < 2)
			return pamctl_usage_error("valve prop: missing U (a number in [-1, 1])");
		if (pamctl_parse_double(pos[1], "valve prop U", -1.0, 1.0, &u, &err) < 0)
			return pamctl_usage_error(err.msg);
	} else if (npos > 1) {
		snprintf(err.msg, sizeof err.msg, "valve %s: takes no U (only prop does), got '%s'",
			 pos[0], pos[1]);
		return pamctl_usage_error(err.msg);
	}
	double repeat_hz = 0.0, for_s = -1.0; /* for_s < 0: until interrupted */
	struct pamctl_flag *f = pamctl_flag_get(flags, N_OF(flags), "--repeat");
	if (f->present && pamctl_parse_double(f->value, "valve --repeat HZ", 1.0, REPEAT_HZ_MAX,
					      &repeat_hz, &err) < 0)
		return pamctl_usage_error(err.msg);
	f = pamctl_flag_get(flags, N_OF(flags), "--for");
	if (f->present) {
		if (pamctl_parse_duration(f->value, "valve --for", 1e-3, FOR_MAX_S, &for_s, &err) < 0)
			return pamctl_usage_error(err.msg);
		if (repeat_hz == 0.0)
			repeat_hz = 200.0; /* --for alone: stream at 200 Hz */
	}

	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	rc = pamctl_session_wait_server(&s);
	if (rc == PAMCTL_EXIT_OK)
		rc = pamctl_session_wait_matched(&s, PAMHIL_TOPIC_VALVE_COMMAND);
	if (rc != PAMCTL_EXIT_OK)
		goto out_close;
	pamhil_ValveCommand cmd = {.rig_id = opt->rig_id, .mode = mode, .u = u};
	uint64_t sent = 0;
	pamctl_catch_signals();
	int64_t start = pamhil_monotonic_ns();
	int64_t period_ns = repeat_hz > 0.0 ? (int64_t)(1e9 / repeat_hz) : 0;
	for (int64_t next = start;; next += period_ns) {
		cmd.seq = pamctl_session_next_valve_seq(&s);
		cmd.source_time_ns = pamhil_monotonic_ns();
		if (pamctl_session_write(&s, PAMHIL_TOPIC_VALVE_COMMAND, &cmd) < 0) {
			rc = PAMCTL_EXIT_NO_SERVER;
			goto out_close;
		}
		sent++;
		if (period_ns == 0 || pamctl_interrupted)
			break;
		if (for_s >= 0.0 && (double)(next + period_ns - start) * 1e-9 >= for_s)
			break;
		sleep_until_ns(next + period_ns);
		if (pamctl_interrupted)
			break;
	}
	rc = pamctl_session_wait_acks(&s, PAMHIL_TOPIC_VALVE_COMMAND);
	if (rc == PAMCTL_EXIT_OK) {
		if (mode == pamhil_VALVE_PROPORTIONAL)
			printf("valve proportional u %g: %" PRIu64 " command%s acknowledged by pamhild rig %u\n",
			       u, sent, sent == 1 ? "" : "s", opt->rig_id);
		else
			printf("valve %s: %" PRIu64 " command%s acknowledged by pamhild rig %u\n",
			       pamctl_valve_name(mode), sent, sent == 1 ? "" : "s", opt->rig_id);
		note_if_tripped(&s);
	}
out_close:
	pamctl_session_close(&s);
	return rc;
}

/* ---- operator ---- */

int pamctl_verb_operator(const struct pamctl_opts *opt, int argc, char **argv)
{
	const char *pos[1];
	size_t npos;
	struct pamctl_err err;
	SCAN_POS_OR_USAGE("operator", pos, npos);
	double q;
	if (pamctl_parse_double(npos ? pos[0] : NULL, "operator Q [N, up positive]",
				-PAMHIL_OPERATOR_FORCE_MAX_N, PAMHIL_OPERATOR_FORCE_MAX_N, &q, &err) < 0)
		return pamctl_usage_error(err.msg);
	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	pamhil_OperatorInput in = {
		.rig_id = opt->rig_id,
		.seq = pamctl_session_next_seq(&s),
		.source_time_ns = pamhil_monotonic_ns(),
		.force_N = q,
	};
	rc = pamctl_session_send_once(&s, PAMHIL_TOPIC_OPERATOR_INPUT, &in);
	if (rc == PAMCTL_EXIT_OK)
		printf("operator force %g N: acknowledged by pamhild rig %u\n", q, opt->rig_id);
	pamctl_session_close(&s);
	return rc;
}

/* ---- disturb ---- */

static int parse_channel(const char *verb, const char *text, int32_t *out)
{
	char msg[160];
	if (text == NULL) {
		snprintf(msg, sizeof msg, "%s: missing sensor (pressure or position)", verb);
		return pamctl_usage_error(msg);
	}
	*out = pamctl_sensor_from_name(text);
	if (*out < 0) {
		snprintf(msg, sizeof msg, "%s: sensor '%s' is unknown: must be pressure or position",
			 verb, text);
		return pamctl_usage_error(msg);
	}
	return 0;
}

int pamctl_verb_disturb(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--at", .takes_value = true}};
	const char *pos[3];
	size_t npos;
	struct pamctl_err err;
	SCAN_OR_USAGE("disturb", flags, pos, npos);
	if (npos == 0)
		return pamctl_usage_error("disturb: missing kind (separate, load, sensor-bias, "
					  "sensor-stuck, valve-stuck, leak or clear)");
	pamhil_Disturbance d = {.rig_id = opt->rig_id, .at_time_s = -1.0, .channel = 0};
	const char *kind = pos[0];
	size_t want_pos; /* words after the kind */
	if (strcmp(kind, "separate") == 0) {
		d.kind = pamhil_FAULT_LOAD_SEPARATION;
		want_pos = 0;
	} else if (strcmp(kind, "load") == 0) {
		d.kind = pamhil_FAULT_LOAD_CHANGE;
		want_pos = 1;
		if (pamctl_parse_double(npos > 1 ? pos[1] : NULL, "disturb load KG", 0.0, PAMHIL_LOAD_MAX_KG,
					&d.value, &err) < 0)
			return pamctl_usage_error(err.msg);
	} else if (strcmp(kind, "sensor-bias") == 0) {
		d.kind = pamhil_FAULT_SENSOR_BIAS;
		want_pos = 2;
		if (parse_channel("disturb sensor-bias", npos > 1 ? pos[1] : NULL, &d.channel) != 0)
			return PAMCTL_EXIT_USAGE;
		if (d.channel == pamhil_SENSOR_PRESSURE) {
			double mpa;
			if (pamctl_parse_double(npos > 2 ? pos[2] : NULL,
						"disturb sensor-bias pressure VALUE [MPa]",
						-PAMHIL_SENSOR_BIAS_MAX_PA * 1e-6, PAMHIL_SENSOR_BIAS_MAX_PA * 1e-6, &mpa, &err) < 0)
				return pamctl_usage_error(err.msg);
			d.value = mpa * 1e6; /* the topic carries SI: Pa */
		} else if (pamctl_parse_double(npos > 2 ? pos[2] : NULL,
					       "disturb sensor-bias position VALUE [m]",
					       -PAMHIL_SENSOR_BIAS_MAX_M, PAMHIL_SENSOR_BIAS_MAX_M, &d.value, &err) < 0) {
			return pamctl_usage_error(err.msg);
		}
	} else if (strcmp(kind, "sensor-stuck") == 0) {
		d.kind = pamhil_FAULT_SENSOR_STUCK;
		want_pos = 1;
		if (parse_channel("disturb sensor-stuck", npos > 1 ? pos[1] : NULL, &d.channel) != 0)
			return PAMCTL_EXIT_USAGE;
	} else if (strcmp(kind, "valve-stuck") == 0) {
		d.kind = pamhil_FAULT_VALVE_STUCK;
		want_pos = 0;
	} else if (strcmp(kind, "leak") == 0) {
		d.kind = pamhil_FAULT_LEAK;
		want_pos = 1;
		if (pamctl_parse_double(npos > 1 ? pos[1] : NULL, "disturb leak AREA_M2", 0.0,
					PAMHIL_LEAK_AREA_MAX_M2, &d.value, &err) < 0)
			return pamctl_usage_error(err.msg);
	} else if (strcmp(kind, "clear") == 0) {
		d.kind = pamhil_FAULT_CLEAR;
		want_pos = 0;
	} else {
		snprintf(err.msg, sizeof err.msg,
			 "disturb: kind '%s' is unknown: must be separate, load, sensor-bias, "
			 "sensor-stuck, valve-stuck, leak or clear",
			 kind);
		return pamctl_usage_error(err.msg);
	}
	if (npos > want_pos + 1) {
		snprintf(err.msg, sizeof err.msg, "disturb %s: unexpected argument '%s'", kind,
			 pos[want_pos + 1]);
		return pamctl_usage_error(err.msg);
	}
	struct pamctl_flag *at = pamctl_flag_get(flags, N_OF(flags), "--at");
	if (at->present && pamctl_parse_double(at->value, "disturb --at T [s of plant time]", 0.0,
					       PAMHIL_FAULT_TIME_MAX_S, &d.at_time_s, &err) < 0)
		return pamctl_usage_error(err.msg);

	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	d.seq = pamctl_session_next_seq(&s);
	d.source_time_ns = pamhil_monotonic_ns();
	rc = pamctl_session_send_once(&s, PAMHIL_TOPIC_DISTURBANCE, &d);
	if (rc == PAMCTL_EXIT_OK) {
		printf("disturb %s", pamctl_fault_name(d.kind));
		if (d.kind == pamhil_FAULT_SENSOR_BIAS || d.kind == pamhil_FAULT_SENSOR_STUCK)
			printf(" %s", pamctl_sensor_name(d.channel));
		if (d.kind == pamhil_FAULT_SENSOR_BIAS || d.kind == pamhil_FAULT_LOAD_CHANGE ||
		    d.kind == pamhil_FAULT_LEAK)
			printf(" %g", d.kind == pamhil_FAULT_SENSOR_BIAS &&
					      d.channel == pamhil_SENSOR_PRESSURE
				      ? d.value * 1e-6
				      : d.value);
		if (d.at_time_s >= 0.0)
			printf(" at plant time %g s", d.at_time_s);
		else
			printf(" now");
		printf(": acknowledged by pamhild rig %u\n", opt->rig_id);
	}
	pamctl_session_close(&s);
	return rc;
}

/* ---- status ---- */

int pamctl_verb_status(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--json"}};
	const char *pos[1];
	size_t npos;
	SCAN_OR_USAGE("status", flags, pos, npos);
	if (npos > 0) {
		char msg[160];
		snprintf(msg, sizeof msg, "status: unexpected argument '%s'", pos[0]);
		return pamctl_usage_error(msg);
	}
	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	rc = pamctl_session_wait_server(&s);
	if (rc == PAMCTL_EXIT_OK) {
		if (flags[0].present)
			pamctl_status_json(stdout, &s.status);
		else
			pamctl_status_text(stdout, &s.status);
	}
	pamctl_session_close(&s);
	return rc;
}

/* ---- watch ---- */

static void watch_header(void)
{
	printf("# %8s %9s %9s %10s %9s %12s %6s %6s %6s %s\n", "t_sim_s", "X_M_m", "X_M'_m/s",
	       "p_MPa_g", "T_N", "valve", "u", "load", "damper", "safety");
}

/* A value as printed with that resolution, without a sign on zero:
 * "-0.0 N" at rest reads like a fault. */
static double shown(double v, double resolution)
{
	return fabs(v) < 0.5 * resolution ? 0.0 : v;
}

static void watch_line(const pamhil_PlantState *st)
{
	printf("%10.3f %9.4f %9.4f %10.5f %9.1f %12s %+6.2f %6.1f %6s %s%s%s\n", st->t_sim_s,
	       shown(st->arm_position_m, 1e-4), shown(st->arm_velocity_m_s, 1e-4),
	       shown(st->pressure_MPa_gauge, 1e-5), shown(st->force_N, 0.1),
	       pamctl_valve_name(st->valve_mode), shown(st->valve_u, 0.01), st->load_kg,
	       st->damper_engaged ? "on" : "off", pamctl_safety_state_name(st->safety_state),
	       st->safety_state != pamhil_SAFETY_NORMAL ? ":" : "",
	       st->safety_state != pamhil_SAFETY_NORMAL ? pamctl_cause_name(st->safety_cause) : "");
}

int pamctl_verb_watch(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--all"}, {.name = "--for", .takes_value = true}};
	const char *pos[1];
	size_t npos;
	struct pamctl_err err;
	SCAN_OR_USAGE("watch", flags, pos, npos);
	if (npos > 0) {
		snprintf(err.msg, sizeof err.msg, "watch: unexpected argument '%s'", pos[0]);
		return pamctl_usage_error(err.msg);
	}
	bool all = flags[0].present;
	double for_s = -1.0;
	if (flags[1].present &&
	    pamctl_parse_duration(flags[1].value, "watch --for", 1e-3, FOR_MAX_S, &for_s, &err) < 0)
		return pamctl_usage_error(err.msg);

	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	if (pamctl_session_reader(&s, PAMHIL_TOPIC_PLANT_STATE) < 0) {
		rc = PAMCTL_EXIT_NO_SERVER;
		goto out_close;
	}
	rc = pamctl_session_wait_server(&s);
	if (rc != PAMCTL_EXIT_OK)
		goto out_close;
	pamctl_catch_signals();
	watch_header();
	int64_t start = pamhil_monotonic_ns(), last_state = start, last_line = 0;
	bool pending = false;
	pamhil_PlantState newest, st;
	while (!pamctl_interrupted) {
		int64_t now = pamhil_monotonic_ns();
		if (for_s >= 0.0 && (double)(now - start) * 1e-9 >= for_s)
			break;
		if (now - last_state > pamctl_session_timeout_ns(&s)) {
			fprintf(stderr, "pamctl: pamhild (rig %u, domain %u) published no PlantState "
					"for %.1f s\n",
				opt->rig_id, opt->domain, opt->timeout_s);
			rc = PAMCTL_EXIT_NO_SERVER;
			break;
		}
		int n = pamctl_session_poll(&s, all ? DDS_MSECS(50) : DDS_MSECS(20));
		if (n < 0) {
			rc = PAMCTL_EXIT_NO_SERVER;
			break;
		}
		while (pamctl_session_pop_state(&s, &st)) {
			last_state = pamhil_monotonic_ns();
			if (all) {
				watch_line(&st);
				continue;
			}
			newest = st;
			pending = true;
		}
		now = pamhil_monotonic_ns();
		if (pending && now - last_line >= WATCH_LINE_PERIOD_NS) {
			watch_line(&newest);
			pending = false;
			last_line = now;
		}
		fflush(stdout);
	}
out_close:
	pamctl_session_close(&s);
	return rc;
}

/* ---- record ---- */

static void csv_header(FILE *f)
{
	fputs("seq,t_sim_s,t_mono_ns,x_m,v_m_s,a_m_s2,pressure_MPa_gauge,force_N,"
	      "arm_position_m,arm_velocity_m_s,arm_accel_m_s2,load_kg,operator_force_N,"
	      "valve_mode,valve_u,damper_engaged,safety_state,safety_cause,last_valve_seq,"
	      "last_operator_seq,faults,measured,residual_x_m,residual_pressure_MPa\n",
	      f);
}

/* %.17g: the CSV round-trips every double bit for bit */
static void csv_row(FILE *f, const pamhil_PlantState *st)
{
	fprintf(f,
		"%" PRIu64 ",%.17g,%" PRId64 ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
		"%.17g,%.17g,%d,%.17g,%d,%d,%d,%" PRIu64 ",%" PRIu64 ",%u,%d,%.17g,%.17g\n",
		st->seq, st->t_sim_s, st->t_mono_ns, st->x_m, st->v_m_s, st->a_m_s2,
		st->pressure_MPa_gauge, st->force_N, st->arm_position_m, st->arm_velocity_m_s,
		st->arm_accel_m_s2, st->load_kg, st->operator_force_N, (int)st->valve_mode,
		st->valve_u, st->damper_engaged ? 1 : 0, (int)st->safety_state,
		(int)st->safety_cause, st->last_valve_seq, st->last_operator_seq,
		(unsigned)st->faults, st->measured ? 1 : 0, st->residual_x_m,
		st->residual_pressure_MPa);
}

int pamctl_verb_record(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--for", .takes_value = true}};
	const char *pos[1];
	size_t npos;
	struct pamctl_err err;
	SCAN_OR_USAGE("record", flags, pos, npos);
	if (npos == 0)
		return pamctl_usage_error("record: missing FILE.csv");
	if (!flags[0].present)
		return pamctl_usage_error("record: missing --for DURATION (e.g. --for 10s)");
	double for_s;
	if (pamctl_parse_duration(flags[0].value, "record --for", 1e-3, FOR_MAX_S, &for_s, &err) < 0)
		return pamctl_usage_error(err.msg);
	FILE *csv = fopen(pos[0], "w");
	if (csv == NULL) {
		snprintf(err.msg, sizeof err.msg, "record: cannot write '%s': %s", pos[0],
			 strerror(errno));
		return pamctl_usage_error(err.msg);
	}
	csv_header(csv);

	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		goto out_close_file;
	if (pamctl_session_reader(&s, PAMHIL_TOPIC_PLANT_STATE) < 0) {
		rc = PAMCTL_EXIT_NO_SERVER;
		goto out_close_session;
	}
	rc = pamctl_session_wait_server(&s);
	if (rc != PAMCTL_EXIT_OK)
		goto out_close_session;
	pamctl_catch_signals();
	uint64_t rows = 0, first = 0, last = 0;
	int64_t start = pamhil_monotonic_ns(), end = start + (int64_t)(for_s * 1e9);
	pamhil_PlantState st;
	while (!pamctl_interrupted) {
		int64_t now = pamhil_monotonic_ns();
		if (now >= end)
			break;
		int n = pamctl_session_poll(&s, end - now < DDS_MSECS(50) ? end - now : DDS_MSECS(50));
		if (n < 0) {
			rc = PAMCTL_EXIT_NO_SERVER;
			break;
		}
		while (pamctl_session_pop_state(&s, &st)) {
			if (rows > 0 && st.seq <= last)
				continue; /* a duplicate or an older period */
			if (rows == 0)
				first = st.seq;
			last = st.seq;
			rows++;
			csv_row(csv, &st);
		}
	}
	if (rows == 0) {
		fprintf(stderr, "pamctl: record: no PlantState received from pamhild rig %u in %.1f s\n",
			opt->rig_id, (double)(pamhil_monotonic_ns() - start) * 1e-9);
		if (rc == PAMCTL_EXIT_OK)
			rc = PAMCTL_EXIT_NO_SERVER;
	} else {
		uint64_t covered = last - first + 1;
		printf("recorded %" PRIu64 " PlantStates into %s: periods %" PRIu64 "..%" PRIu64
		       ", %" PRIu64 " covered, %" PRIu64 " missing (%.3f %%)\n",
		       rows, pos[0], first, last, covered, covered - rows,
		       100.0 * (double)(covered - rows) / (double)covered);
	}
out_close_session:
	pamctl_session_close(&s);
out_close_file:
	if (fclose(csv) != 0) {
		fprintf(stderr, "pamctl: record: writing '%s' failed: %s\n", pos[0], strerror(errno));
		if (rc == PAMCTL_EXIT_OK)
			rc = PAMCTL_EXIT_USAGE;
	}
	return rc;
}

/* ---- safety ---- */

/* Wait until the server publishes a ServerStatus that satisfies done(), or
 * `limit_ns` passes. The status at 10 Hz makes this take ~100-200 ms. */
static bool wait_status(struct pamctl_session *s, uint64_t newer_than, int64_t limit_ns,
			bool (*done)(const pamhil_ServerStatus *, const void *), const void *arg)
{
	int64_t give_up = pamhil_monotonic_ns() + limit_ns;
	for (;;) {
		if (s->have_status && s->status.seq > newer_than && done(&s->status, arg))
			return true;
		int64_t now = pamhil_monotonic_ns();
		if (now >= give_up)
			return false;
		if (pamctl_session_poll(s, give_up - now) < 0)
			return false;
	}
}

static bool is_normal(const pamhil_ServerStatus *st, const void *arg)
{
	(void)arg;
	return st->safety_state == pamhil_SAFETY_NORMAL;
}

static bool is_recording(const pamhil_ServerStatus *st, const void *arg)
{
	return st->recording == *(const bool *)arg;
}

static int safety_reset(struct pamctl_session *s)
{
	int rc = pamctl_session_wait_server(s);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	pamhil_ServerCommand cmd = {
		.rig_id = s->opt.rig_id,
		.seq = pamctl_session_next_seq(s),
		.kind = pamhil_SERVER_SAFETY_RESET,
	};
	rc = pamctl_session_send_once(s, PAMHIL_TOPIC_SERVER_COMMAND, &cmd);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	if (s->status.mode == pamhil_MODE_LOCKSTEP) {
		printf("safety reset sent; lockstep: it takes effect with the next step\n");
		return PAMCTL_EXIT_OK;
	}
	/* two status periods after the ack: the RT thread has seen it by then */
	uint64_t seq = s->status.seq;
	int64_t window = pamctl_session_timeout_ns(s) < DDS_SECS(2) ? pamctl_session_timeout_ns(s)
								     : DDS_SECS(2);
	bool first = wait_status(s, seq, window, is_normal, NULL);
	if (!first)
		wait_status(s, seq + 1, window / 2, is_normal, NULL);
	if (s->have_status && s->status.seq > seq && s->status.safety_state == pamhil_SAFETY_NORMAL) {
		printf("safety normal (%" PRIu64 " trips so far)\n", s->status.safety_trips);
		return PAMCTL_EXIT_OK;
	}
	fprintf(stderr, "pamctl: safety reset refused: still tripped (cause %s is still present)\n",
		pamctl_cause_name(s->status.safety_cause));
	return PAMCTL_EXIT_NO_SERVER;
}

/* The last SafetyEvent, if there is one, arrives as history some time after
 * the reader matched the server's writer, and that may be long after the
 * first ServerStatus (a slow machine: seconds). Wait until the newest event
 * received is the one the status says must exist, or the --timeout. */
static int safety_status(struct pamctl_session *s, bool json)
{
	/* the SafetyEvent history is TRANSIENT_LOCAL: subscribe before waiting */
	if (pamctl_session_reader(s, PAMHIL_TOPIC_SAFETY_EVENT) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	int rc = pamctl_session_wait_server(s);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	rc = pamctl_session_wait_history(s, PAMHIL_TOPIC_SAFETY_EVENT);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	while (!pamctl_session_events_complete(s)) {
		int64_t left = s->discovery_deadline_ns - pamhil_monotonic_ns();
		if (left <= 0) {
			const pamhil_SafetyEvent *ev = pamctl_session_last_event(s);
			char newest[32] = "none";
			if (ev != NULL)
				snprintf(newest, sizeof newest, "seq %" PRIu64, ev->seq);
			fprintf(stderr,
				"pamctl: the last SafetyEvent of rig %u (%" PRIu64 " trips, %s) did not "
				"arrive within %.1f s; newest received: %s\n",
				s->opt.rig_id, s->status.safety_trips,
				pamctl_safety_state_name(s->status.safety_state), s->opt.timeout_s,
				newest);
			rc = PAMCTL_EXIT_NO_SERVER;
			break;
		}
		if (pamctl_session_poll(s, left) < 0) {
			rc = PAMCTL_EXIT_NO_SERVER;
			break;
		}
	}
	const pamhil_SafetyEvent *ev = pamctl_session_last_event(s);
	if (json)
		pamctl_safety_json(stdout, &s->status, ev);
	else
		pamctl_safety_text(stdout, &s->status, ev);
	return rc;
}

int pamctl_verb_safety(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--json"}};
	const char *pos[2];
	size_t npos;
	char msg[160];
	SCAN_OR_USAGE("safety", flags, pos, npos);
	if (npos == 0)
		return pamctl_usage_error("safety: missing action (reset or status)");
	bool reset = strcmp(pos[0], "reset") == 0;
	if (!reset && strcmp(pos[0], "status") != 0) {
		snprintf(msg, sizeof msg, "safety: action '%s' is unknown: must be reset or status",
			 pos[0]);
		return pamctl_usage_error(msg);
	}
	if (npos > 1) {
		snprintf(msg, sizeof msg, "safety %s: unexpected argument '%s'", pos[0], pos[1]);
		return pamctl_usage_error(msg);
	}
	if (reset && flags[0].present)
		return pamctl_usage_error("safety reset: --json is for safety status");
	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	rc = reset ? safety_reset(&s) : safety_status(&s, flags[0].present);
	pamctl_session_close(&s);
	return rc;
}

/* ---- record-server, reset-plant ---- */

static int server_command(const struct pamctl_opts *opt, int32_t kind, const char *arg,
			  struct pamctl_session *s)
{
	int rc = pamctl_session_open(s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	pamhil_ServerCommand cmd = {
		.rig_id = opt->rig_id,
		.seq = pamctl_session_next_seq(s),
		.kind = kind,
	};
	if (arg != NULL)
		snprintf(cmd.arg, sizeof cmd.arg, "%s", arg);
	return pamctl_session_send_once(s, PAMHIL_TOPIC_SERVER_COMMAND, &cmd);
}

int pamctl_verb_record_server(const struct pamctl_opts *opt, int argc, char **argv)
{
	const char *pos[3];
	size_t npos;
	char msg[PATH_MAX + 96];
	SCAN_POS_OR_USAGE("record-server", pos, npos);
	if (npos == 0)
		return pamctl_usage_error("record-server: missing action (start FILE or stop)");
	bool start = strcmp(pos[0], "start") == 0;
	if (!start && strcmp(pos[0], "stop") != 0) {
		snprintf(msg, sizeof msg, "record-server: action '%s' is unknown: must be start or stop",
			 pos[0]);
		return pamctl_usage_error(msg);
	}
	if (start && npos < 2)
		return pamctl_usage_error("record-server start: missing FILE (a CSV path on the "
					  "server's machine)");
	if (npos > (start ? 2u : 1u)) {
		snprintf(msg, sizeof msg, "record-server %s: unexpected argument '%s'", pos[0],
			 pos[start ? 2 : 1]);
		return pamctl_usage_error(msg);
	}
	char path[PATH_MAX] = "";
	if (start) {
		/* relative to pamctl's directory: the usual case is a server on this machine */
		if (pos[1][0] != '/') {
			char cwd[PATH_MAX];
			if (getcwd(cwd, sizeof cwd) == NULL)
				return pamctl_usage_error("record-server start: cannot read the "
							  "working directory for a relative FILE");
			if ((size_t)snprintf(path, sizeof path, "%s/%s", cwd, pos[1]) >= sizeof path)
				path[0] = '\0';
		} else {
			snprintf(path, sizeof path, "%s", pos[1]);
		}
		size_t len = strlen(path);
		if (len == 0 || len > sizeof(((pamhil_ServerCommand *)0)->arg) - 1) {
			snprintf(msg, sizeof msg,
				 "record-server start FILE: the absolute path has %zu characters, "
				 "must be 1..256",
				 len);
			return pamctl_usage_error(msg);
		}
	}
	struct pamctl_session s;
	int rc = server_command(opt, start ? pamhil_SERVER_RECORD_START : pamhil_SERVER_RECORD_STOP,
				start ? path : NULL, &s);
	if (rc == PAMCTL_EXIT_OK) {
		bool want = start;
		if (wait_status(&s, s.status.seq, DDS_SECS(2), is_recording, &want)) {
			if (start)
				printf("pamhild rig %u records into %s\n", opt->rig_id, path);
			else
				printf("pamhild rig %u stopped recording\n", opt->rig_id);
		} else {
			fprintf(stderr, "pamctl: pamhild rig %u acknowledged, but %s recording "
					"(see its log)\n",
				opt->rig_id, start ? "did not start" : "is still");
			rc = PAMCTL_EXIT_NO_SERVER;
		}
	}
	pamctl_session_close(&s);
	return rc;
}

int pamctl_verb_reset_plant(const struct pamctl_opts *opt, int argc, char **argv)
{
	const char *pos[1];
	size_t npos;
	SCAN_POS_OR_USAGE("reset-plant", pos, npos);
	if (npos > 0) {
		char msg[160];
		snprintf(msg, sizeof msg, "reset-plant: unexpected argument '%s'", pos[0]);
		return pamctl_usage_error(msg);
	}
	struct pamctl_session s;
	int rc = server_command(opt, pamhil_SERVER_PLANT_RESET, NULL, &s);
	if (rc == PAMCTL_EXIT_OK)
		printf("plant reset: acknowledged by pamhild rig %u%s\n", opt->rig_id,
		       s.status.mode == pamhil_MODE_LOCKSTEP ? " (lockstep: applied at the next step)"
							     : "");
	pamctl_session_close(&s);
	return rc;
}

/* ---- step ---- */

int pamctl_verb_step(const struct pamctl_opts *opt, int argc, char **argv)
{
	const char *pos[2];
	size_t npos;
	struct pamctl_err err;
	SCAN_POS_OR_USAGE("step", pos, npos);
	uint64_t periods = 1;
	if (npos > 0 && pamctl_parse_u64(pos[0], "step N [periods]", 1, PAMHIL_STEP_PERIODS_MAX, &periods,
					 &err) < 0)
		return pamctl_usage_error(err.msg);
	if (npos > 1) {
		snprintf(err.msg, sizeof err.msg, "step: unexpected argument '%s'", pos[1]);
		return pamctl_usage_error(err.msg);
	}
	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	if (pamctl_session_reader(&s, PAMHIL_TOPIC_STEP_REPLY) < 0) {
		rc = PAMCTL_EXIT_NO_SERVER;
		goto out_close;
	}
	rc = pamctl_session_wait_server(&s);
	if (rc != PAMCTL_EXIT_OK)
		goto out_close;
	if (s.status.mode != pamhil_MODE_LOCKSTEP) {
		fprintf(stderr, "pamctl: step: pamhild rig %u runs in %s mode; step needs a server "
				"started with --mode lockstep\n",
			opt->rig_id, pamctl_mode_name(s.status.mode));
		rc = PAMCTL_EXIT_NO_SERVER;
		goto out_close;
	}
	pamhil_StepRequest req = {
		.rig_id = opt->rig_id,
		.seq = pamctl_session_next_seq(&s),
		.periods = (uint32_t)periods,
	};
	rc = pamctl_session_send_once(&s, PAMHIL_TOPIC_STEP_REQUEST, &req);
	if (rc != PAMCTL_EXIT_OK)
		goto out_close;
	pamhil_StepReply reply;
	int64_t give_up = pamhil_monotonic_ns() + pamctl_session_timeout_ns(&s);
	while (!pamctl_session_take_reply(&s, req.seq, &reply)) {
		int64_t now = pamhil_monotonic_ns();
		if (now >= give_up || pamctl_session_poll(&s, give_up - now) < 0) {
			fprintf(stderr, "pamctl: step: no StepReply from pamhild rig %u within %.1f s\n",
				opt->rig_id, opt->timeout_s);
			rc = PAMCTL_EXIT_NO_SERVER;
			goto out_close;
		}
	}
	if (reply.status < 0) {
		fprintf(stderr, "pamctl: step: pamhild rejected the request (%s)\n",
			pamhil_reject_name(-reply.status - 1));
		rc = PAMCTL_EXIT_NO_SERVER;
		goto out_close;
	}
	printf("stepped %" PRIu64 " period%s: period %" PRIu64 ", plant time %.6f s\n", periods,
	       periods == 1 ? "" : "s", reply.period, reply.t_sim_s);
out_close:
	pamctl_session_close(&s);
	return rc;
}
