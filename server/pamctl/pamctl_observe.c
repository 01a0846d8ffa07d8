/* pamctl_observe.c - pamctl's observers: `status` (the latest ServerStatus),
 * `watch` (one line per PlantState) and `record` (every PlantState into a
 * CSV in the columns of pamhild's own recording, idl/pamhil_recording.h; or,
 * for FILE.mcap, every topic of the rig: pamctl_mcap.c).
 * They only read topics; the server does not know they are there.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pamctl_json.h"
#include "pamctl_client.h"
#include "pamctl_names.h"
#include "pamctl_stream.h"
#include "pamhil_mcap.h"
#include "pamhil_recording.h"
#include "pamhil_topics.h"
#include "pamctl_verb_scan.h"

#define WATCH_LINE_PERIOD_NS DDS_MSECS(100) /* ~10 lines/s */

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
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	pamhil_ServerStatus st;
	int rc = pamctl_client_wait_server(c, opt, &st);
	if (rc == PAMCTL_EXIT_OK) {
		if (flags[0].present)
			pamctl_status_json(stdout, &st);
		else
			pamctl_status_text(stdout, &st);
	}
	pamhil_client_close(c);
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
	       pamhil_valve_name(st->valve_mode), shown(st->valve_u, 0.01), st->load_kg,
	       st->damper_engaged ? "on" : "off", pamhil_safety_state_name(st->safety_state),
	       st->safety_state != pamhil_SAFETY_NORMAL ? ":" : "",
	       st->safety_state != pamhil_SAFETY_NORMAL ? pamhil_cause_name(st->safety_cause) : "");
}

/* Lines until --for is over, an interrupt, or the server falls silent for
 * the --timeout. Without --all, the newest state at most every 100 ms. */
static int watch_loop(struct pamctl_stream *s, const struct pamctl_opts *opt, bool all, double for_s)
{
	int64_t start = pamhil_monotonic_ns(), last_state = start, last_line = 0;
	bool pending = false;
	pamhil_PlantState newest, st;
	while (!pamctl_interrupted) {
		int64_t now = pamhil_monotonic_ns();
		if (for_s >= 0.0 && (double)(now - start) * 1e-9 >= for_s)
			break;
		if (now - last_state > (int64_t)(opt->timeout_s * 1e9)) {
			fprintf(stderr, "pamctl: pamhild (rig %u, domain %u) published no PlantState "
					"for %.1f s\n",
				opt->rig_id, opt->domain, opt->timeout_s);
			return PAMCTL_EXIT_NO_SERVER;
		}
		pamctl_stream_wait(s, all ? DDS_MSECS(50) : DDS_MSECS(20));
		while (pamctl_stream_pop(s, &st)) {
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
	return PAMCTL_EXIT_OK;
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
	double for_s = -1.0;
	if (flags[1].present &&
	    pamctl_parse_duration(flags[1].value, "watch --for", 1e-3, FOR_MAX_S, &for_s, &err) < 0)
		return pamctl_usage_error(err.msg);
	struct pamctl_stream s;
	int rc = pamctl_stream_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	pamctl_catch_signals();
	watch_header();
	rc = watch_loop(&s, opt, flags[0].present, for_s);
	pamctl_stream_close(&s);
	return rc;
}

/* ---- record ---- */

/* A PlantState as a row of the recording schema: the server's own columns
 * (true x and p, contact) are not on the wire and stay empty. */
static void csv_row(FILE *f, const pamhil_PlantState *st)
{
	struct pamhil_recording_row row = {.state = *st, .have_server_columns = false};
	pamhil_recording_write_row(f, &row);
}

/* The periods a recording holds: first..last, rows of them (a gap is lost). */
struct record_span {
	uint64_t rows, first, last;
};

/* Every new PlantState into csv until end (monotonic ns) or an interrupt. */
static int record_loop(struct pamctl_stream *s, FILE *csv, int64_t end, struct record_span *sp)
{
	pamhil_PlantState st;
	while (!pamctl_interrupted) {
		int64_t now = pamhil_monotonic_ns();
		if (now >= end)
			break;
		pamctl_stream_wait(s, end - now < DDS_MSECS(50) ? end - now : DDS_MSECS(50));
		while (pamctl_stream_pop(s, &st)) {
			if (sp->rows > 0 && st.seq <= sp->last)
				continue; /* a duplicate or an older period */
			if (sp->rows == 0)
				sp->first = st.seq;
			sp->last = st.seq;
			sp->rows++;
			csv_row(csv, &st);
		}
	}
	return PAMCTL_EXIT_OK;
}

/* Open the session and record; the report line or the reason for none. */
static int record_session(const struct pamctl_opts *opt, FILE *csv, const char *path, double for_s)
{
	struct pamctl_stream s;
	struct record_span sp = {0};
	int rc = pamctl_stream_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	pamctl_catch_signals();
	int64_t start = pamhil_monotonic_ns();
	rc = record_loop(&s, csv, start + (int64_t)(for_s * 1e9), &sp);
	if (sp.rows == 0) {
		fprintf(stderr, "pamctl: record: no PlantState received from pamhild rig %u in %.1f s\n",
			opt->rig_id, (double)(pamhil_monotonic_ns() - start) * 1e-9);
		if (rc == PAMCTL_EXIT_OK)
			rc = PAMCTL_EXIT_NO_SERVER;
	} else {
		uint64_t covered = sp.last - sp.first + 1;
		printf("recorded %" PRIu64 " PlantStates into %s: periods %" PRIu64 "..%" PRIu64
		       ", %" PRIu64 " covered, %" PRIu64 " missing (%.3f %%)\n",
		       sp.rows, path, sp.first, sp.last, covered, covered - sp.rows,
		       100.0 * (double)(covered - sp.rows) / (double)covered);
	}
	pamctl_stream_close(&s);
	return rc;
}

int pamctl_verb_record(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--for", .takes_value = true}};
	const char *pos[1];
	size_t npos;
	struct pamctl_err err;
	SCAN_OR_USAGE("record", flags, pos, npos);
	if (npos == 0)
		return pamctl_usage_error("record: missing FILE.csv (or FILE.mcap)");
	if (!flags[0].present)
		return pamctl_usage_error("record: missing --for DURATION (e.g. --for 10s)");
	double for_s;
	if (pamctl_parse_duration(flags[0].value, "record --for", 1e-3, FOR_MAX_S, &for_s, &err) < 0)
		return pamctl_usage_error(err.msg);
	if (pamhil_mcap_is_mcap_path(pos[0]))
		return pamctl_record_mcap(opt, pos[0], for_s);
	FILE *csv = fopen(pos[0], "w");
	if (csv == NULL) {
		snprintf(err.msg, sizeof err.msg, "record: cannot write '%s': %s", pos[0],
			 strerror(errno));
		return pamctl_usage_error(err.msg);
	}
	pamhil_recording_write_header(csv);
	int rc = record_session(opt, csv, pos[0], for_s);
	if (fclose(csv) != 0) {
		fprintf(stderr, "pamctl: record: writing '%s' failed: %s\n", pos[0], strerror(errno));
		if (rc == PAMCTL_EXIT_OK)
			rc = PAMCTL_EXIT_USAGE;
	}
	return rc;
}
