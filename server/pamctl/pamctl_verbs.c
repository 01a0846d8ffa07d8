/* pamctl_verbs.c - pamctl's one-shot commands (valve, operator, safety,
 * record-server, reset-plant, step) and what every verb shares (signals, the
 * usage error). disturb is in pamctl_disturb.c, the observers status, watch
 * and record in pamctl_observe.c. Bounds checked here are pamhild's defaults
 * (idl/pamhil_limits.h) so that an obviously bad value is refused before it
 * is sent; the server checks again and counts what it rejects.
 */
#include <errno.h>
#include <inttypes.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pamctl_json.h"
#include "pamctl_client.h"
#include "pamctl_names.h"
#include "pamhil_limits.h"
#include "pamhil_topics.h"
#include "pamctl_verb_scan.h"

#define REPEAT_HZ_MAX 10000.0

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

static void note_if_tripped(const pamhil_ServerStatus *st)
{
	if (st->safety_state != pamhil_SAFETY_NORMAL)
		fprintf(stderr,
			"pamctl: note: safety is tripped (cause %s): controller commands are not "
			"applied until `pamctl safety reset`\n",
			pamhil_cause_name(st->safety_cause));
}

/* ---- valve ---- */

/* What `valve` sends: the command, and how often for how long. */
struct valve_plan {
	int32_t mode;
	double u;
	double repeat_hz; /* 0: once */
	double for_s;     /* < 0: until interrupted */
};

/* The mode and U words. 0, or the usage code (printed). */
static int parse_valve_mode(const char *const *pos, size_t npos, struct valve_plan *p)
{
	struct pamctl_err err;
	if (npos == 0)
		return pamctl_usage_error("valve: missing mode (fill, hold, exhaust or prop U)");
	p->mode = pamctl_valve_from_name(pos[0]);
	if (p->mode < 0) {
		snprintf(err.msg, sizeof err.msg,
			 "valve: mode '%s' is unknown: must be fill, hold, exhaust or prop", pos[0]);
		return pamctl_usage_error(err.msg);
	}
	p->u = 0.0;
	if (p->mode == pamhil_VALVE_PROPORTIONAL) {
		if (npos < 2)
			return pamctl_usage_error("valve prop: missing U (a number in [-1, 1])");
		if (pamctl_parse_double(pos[1], "valve prop U", -1.0, 1.0, &p->u, &err) < 0)
			return pamctl_usage_error(err.msg);
	} else if (npos > 1) {
		snprintf(err.msg, sizeof err.msg, "valve %s: takes no U (only prop does), got '%s'",
			 pos[0], pos[1]);
		return pamctl_usage_error(err.msg);
	}
	return 0;
}

/* --repeat HZ and --for DURATION. 0, or the usage code (printed). */
static int parse_valve_timing(struct pamctl_flag *flags, size_t nflags, struct valve_plan *p)
{
	struct pamctl_err err;
	p->repeat_hz = 0.0;
	p->for_s = -1.0;
	struct pamctl_flag *f = pamctl_flag_get(flags, nflags, "--repeat");
	if (f->present && pamctl_parse_double(f->value, "valve --repeat HZ", 1.0, REPEAT_HZ_MAX,
					      &p->repeat_hz, &err) < 0)
		return pamctl_usage_error(err.msg);
	f = pamctl_flag_get(flags, nflags, "--for");
	if (f->present) {
		if (pamctl_parse_duration(f->value, "valve --for", 1e-3, FOR_MAX_S, &p->for_s, &err) < 0)
			return pamctl_usage_error(err.msg);
		if (p->repeat_hz == 0.0)
			p->repeat_hz = 200.0; /* --for alone: stream at 200 Hz */
	}
	return 0;
}

static void sleep_until_ns(int64_t t_ns)
{
	struct timespec ts = {.tv_sec = t_ns / 1000000000, .tv_nsec = t_ns % 1000000000};
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
		if (pamctl_interrupted)
			return;
}

/* One ValveCommand with a fresh seq, 1 after the last: 0, or -1 (one line printed). */
typedef int (*valve_send_fn)(void *arg, int32_t mode, double u);

/* Lockstep: on pamctl's own writer (the client holds a lockstep command
 * for its own next step), acknowledged at the end. */
static int send_on_session(void *arg, int32_t mode, double u)
{
	struct pamctl_session *s = arg;
	pamhil_ValveCommand cmd = {.rig_id = s->opt.rig_id, .seq = pamctl_session_next_valve_seq(s),
				   .source_time_ns = pamhil_monotonic_ns(), .mode = mode, .u = u};
	return pamctl_session_write(s, PAMHIL_TOPIC_VALVE_COMMAND, &cmd) < 0 ? -1 : 0;
}

/* Sim / rig: the client confirms the first command by its echo
 * (PlantState.last_valve_seq, or counted blocked while tripped). */
static int send_on_client(void *arg, int32_t mode, double u)
{
	struct pamhil_client *c = arg;
	if (pamhil_client_valve(c, mode, u) == 0)
		return 0;
	pamctl_client_fail(c, "valve");
	return -1;
}

/* Send the command once, or at repeat_hz for for_s or until interrupted;
 * each with a fresh seq. PAMCTL_EXIT_OK, or NO_SERVER when a send fails. */
static int stream_valve(valve_send_fn send, void *arg, const struct valve_plan *p, uint64_t *sent)
{
	pamctl_catch_signals();
	int64_t start = pamhil_monotonic_ns();
	int64_t period_ns = p->repeat_hz > 0.0 ? (int64_t)(1e9 / p->repeat_hz) : 0;
	for (int64_t next = start;; next += period_ns) {
		if (send(arg, p->mode, p->u) != 0)
			return PAMCTL_EXIT_NO_SERVER;
		(*sent)++;
		if (period_ns == 0 || pamctl_interrupted)
			break;
		if (p->for_s >= 0.0 && (double)(next + period_ns - start) * 1e-9 >= p->for_s)
			break;
		sleep_until_ns(next + period_ns);
		if (pamctl_interrupted)
			break;
	}
	return PAMCTL_EXIT_OK;
}

static int valve_lockstep(const struct pamctl_opts *opt, const struct valve_plan *p, uint64_t *sent,
			  pamhil_ServerStatus *st)
{
	struct pamctl_session s;
	int rc = pamctl_session_open(&s, opt);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	rc = pamctl_session_wait_server(&s);
	if (rc == PAMCTL_EXIT_OK)
		rc = pamctl_session_wait_matched(&s, PAMHIL_TOPIC_VALVE_COMMAND);
	if (rc == PAMCTL_EXIT_OK)
		rc = stream_valve(send_on_session, &s, p, sent);
	if (rc == PAMCTL_EXIT_OK)
		rc = pamctl_session_wait_acks(&s, PAMHIL_TOPIC_VALVE_COMMAND);
	if (s.have_status)
		*st = s.status;
	pamctl_session_close(&s);
	return rc;
}

int pamctl_verb_valve(const struct pamctl_opts *opt, int argc, char **argv)
{
	struct pamctl_flag flags[] = {{.name = "--repeat", .takes_value = true},
				      {.name = "--for", .takes_value = true}};
	const char *pos[2];
	size_t npos;
	struct valve_plan p;
	SCAN_OR_USAGE("valve", flags, pos, npos);
	int rc = parse_valve_mode(pos, npos, &p);
	if (rc == 0)
		rc = parse_valve_timing(flags, N_OF(flags), &p);
	if (rc != 0)
		return rc;
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	pamhil_ServerStatus st;
	rc = pamctl_client_wait_server(c, opt, &st);
	uint64_t sent = 0;
	if (rc == PAMCTL_EXIT_OK && st.mode == pamhil_MODE_LOCKSTEP) {
		pamhil_client_close(c);
		c = NULL;
		rc = valve_lockstep(opt, &p, &sent, &st);
	} else if (rc == PAMCTL_EXIT_OK) {
		rc = stream_valve(send_on_client, c, &p, &sent);
		struct pamhil_status newest;
		if (pamhil_client_status(c, 0.0, &newest) == 0)
			pamctl_status_from_client(&newest, &st);
	}
	if (rc == PAMCTL_EXIT_OK) {
		if (p.mode == pamhil_VALVE_PROPORTIONAL)
			printf("valve proportional u %g: %" PRIu64 " command%s acknowledged by pamhild rig %u\n",
			       p.u, sent, sent == 1 ? "" : "s", opt->rig_id);
		else
			printf("valve %s: %" PRIu64 " command%s acknowledged by pamhild rig %u\n",
			       pamhil_valve_name(p.mode), sent, sent == 1 ? "" : "s", opt->rig_id);
		note_if_tripped(&st);
	}
	pamhil_client_close(c); /* its writer lingers until the last command is acknowledged */
	return rc;
}

/* ---- operator ---- */

/* Lockstep: the input written and acknowledged; it is applied with the next
 * step, whoever asks for it (the client holds a lockstep input for its own
 * next step, so this one is written here). */
static int operator_lockstep(const struct pamctl_opts *opt, double q)
{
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
	pamctl_session_close(&s);
	return rc;
}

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
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	pamhil_ServerStatus st;
	int rc = pamctl_client_wait_server(c, opt, &st);
	bool lockstep = rc == PAMCTL_EXIT_OK && st.mode == pamhil_MODE_LOCKSTEP;
	if (lockstep) {
		pamhil_client_close(c);
		c = NULL;
		rc = operator_lockstep(opt, q);
	} else if (rc == PAMCTL_EXIT_OK && pamhil_client_operator_force(c, q) != 0) {
		/* confirmed: a PlantState's last_operator_seq shows it applied */
		pamctl_client_fail(c, "operator");
		rc = PAMCTL_EXIT_NO_SERVER;
	}
	if (rc == PAMCTL_EXIT_OK)
		printf("operator force %g N: %s by pamhild rig %u\n", q,
		       lockstep ? "acknowledged" : "acknowledged and applied", opt->rig_id);
	pamhil_client_close(c);
	return rc;
}

/* ---- safety ---- */

/* A reset is answered once it is handed to the RT thread; the statuses of
 * the next periods show whether it took. */
#define RESET_WINDOW_NS 2000000000LL

static int safety_reset(struct pamhil_client *c, const struct pamctl_opts *opt)
{
	pamhil_ServerStatus st;
	int rc = pamctl_client_wait_server(c, opt, &st);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	struct pamhil_status answer;
	if (pamhil_client_server_command(c, pamhil_SERVER_SAFETY_RESET, NULL, opt->timeout_s, &answer) != 0) {
		pamctl_client_fail(c, "safety reset");
		return PAMCTL_EXIT_NO_SERVER;
	}
	if (st.mode == pamhil_MODE_LOCKSTEP) {
		printf("safety reset sent; lockstep: it takes effect with the next step\n");
		return PAMCTL_EXIT_OK;
	}
	pamctl_status_from_client(&answer, &st);
	int64_t window = (int64_t)(opt->timeout_s * 1e9) < RESET_WINDOW_NS ? (int64_t)(opt->timeout_s * 1e9)
									     : RESET_WINDOW_NS;
	int64_t give_up = pamhil_monotonic_ns() + window + window / 2;
	while (st.safety_state != pamhil_SAFETY_NORMAL &&
	       pamctl_client_status_after(c, st.seq, give_up, &st))
		;
	if (st.safety_state == pamhil_SAFETY_NORMAL) {
		printf("safety normal (%" PRIu64 " trips so far)\n", st.safety_trips);
		return PAMCTL_EXIT_OK;
	}
	fprintf(stderr, "pamctl: safety reset refused: still tripped (cause %s is still present)\n",
		pamhil_cause_name(st.safety_cause));
	return PAMCTL_EXIT_NO_SERVER;
}

/* The last SafetyEvent, if there is one, arrives as history some time after
 * the reader matched the server's writer, and that may be long after the
 * first ServerStatus (a slow machine: seconds). Wait until the newest event
 * received is the one the status says must exist, or the --timeout. */
static int safety_status(struct pamhil_client *c, const struct pamctl_opts *opt, bool json)
{
	int64_t give_up = pamhil_monotonic_ns() + (int64_t)(opt->timeout_s * 1e9);
	pamhil_ServerStatus st;
	int rc = pamctl_client_wait_server(c, opt, &st);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	pamhil_SafetyEvent ev;
	struct pamhil_safety_event got;
	bool have_event = false;
	for (;;) {
		have_event = pamhil_client_last_event(c, &got) == 0;
		if (have_event)
			pamctl_event_from_client(&got, &ev);
		if (pamctl_events_agree(&st, have_event ? &ev : NULL))
			break;
		if (!pamctl_client_status_after(c, st.seq, give_up, &st)) {
			char newest[32] = "none";
			if (have_event)
				snprintf(newest, sizeof newest, "seq %" PRIu64, ev.seq);
			fprintf(stderr,
				"pamctl: the last SafetyEvent of rig %u (%" PRIu64 " trips, %s) did not "
				"arrive within %.1f s; newest received: %s\n",
				opt->rig_id, st.safety_trips, pamhil_safety_state_name(st.safety_state),
				opt->timeout_s, newest);
			rc = PAMCTL_EXIT_NO_SERVER;
			break;
		}
	}
	if (json)
		pamctl_safety_json(stdout, &st, have_event ? &ev : NULL);
	else
		pamctl_safety_text(stdout, &st, have_event ? &ev : NULL);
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
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	int rc = reset ? safety_reset(c, opt) : safety_status(c, opt, flags[0].present);
	pamhil_client_close(c);
	return rc;
}

/* ---- record-server, reset-plant ---- */

/* A ServerCommand and pamhild's answer to it (ServerStatus.command_seq),
 * into *answer. PAMCTL_EXIT_OK when done; a refusal is one line on stderr
 * with the server's reason, a missing answer the client's line: exit 1. */
static int server_command(struct pamhil_client *c, const struct pamctl_opts *opt, int32_t kind,
			  const char *arg, const char *what, pamhil_ServerStatus *st)
{
	int rc = pamctl_client_wait_server(c, opt, st);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	struct pamhil_status answer = {0};
	if (pamhil_client_server_command(c, kind, arg, opt->timeout_s, &answer) == 0) {
		pamctl_status_from_client(&answer, st);
		return PAMCTL_EXIT_OK;
	}
	if (answer.command_seq != 0 && answer.command_status < 0)
		fprintf(stderr, "pamctl: %s: pamhild rig %u refused (%s): %s\n", what, opt->rig_id,
			pamhil_reject_name(-answer.command_status - 1), answer.command_reason);
	else
		pamctl_client_fail(c, what);
	return PAMCTL_EXIT_NO_SERVER;
}

/* RECORD_START NAME / RECORD_STOP and the server's answer: printed; a
 * refusal is one line on stderr with the server's reason, exit 1. */
static int record_command(const struct pamctl_opts *opt, bool start, const char *name)
{
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	pamhil_ServerStatus st;
	int rc = server_command(c, opt, start ? pamhil_SERVER_RECORD_START : pamhil_SERVER_RECORD_STOP, name,
				start ? "record-server start" : "record-server stop", &st);
	if (rc == PAMCTL_EXIT_OK && start)
		printf("pamhild rig %u records into %s in its [log] record_dir\n", opt->rig_id, name);
	else if (rc == PAMCTL_EXIT_OK)
		printf("pamhild rig %u stopped recording\n", opt->rig_id);
	pamhil_client_close(c);
	return rc;
}

int pamctl_verb_record_server(const struct pamctl_opts *opt, int argc, char **argv)
{
	const char *pos[3];
	size_t npos;
	char msg[PATH_MAX + 96];
	SCAN_POS_OR_USAGE("record-server", pos, npos);
	if (npos == 0)
		return pamctl_usage_error("record-server: missing action (start NAME or stop)");
	bool start = strcmp(pos[0], "start") == 0;
	if (!start && strcmp(pos[0], "stop") != 0) {
		snprintf(msg, sizeof msg, "record-server: action '%s' is unknown: must be start or stop",
			 pos[0]);
		return pamctl_usage_error(msg);
	}
	if (start && npos < 2)
		return pamctl_usage_error("record-server start: missing NAME (a file name in the "
					  "server's [log] record_dir, ending in .csv or .mcap)");
	if (npos > (start ? 2u : 1u)) {
		snprintf(msg, sizeof msg, "record-server %s: unexpected argument '%s'", pos[0],
			 pos[start ? 2 : 1]);
		return pamctl_usage_error(msg);
	}
	/* the name as given: the server alone judges it (its reason is printed) */
	size_t len = start ? strlen(pos[1]) : 0;
	if (len > sizeof(((pamhil_ServerCommand *)0)->arg) - 1) {
		snprintf(msg, sizeof msg, "record-server start NAME: %zu characters, must be <= 256", len);
		return pamctl_usage_error(msg);
	}
	return record_command(opt, start, start ? pos[1] : NULL);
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
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	pamhil_ServerStatus st;
	int rc = server_command(c, opt, pamhil_SERVER_PLANT_RESET, NULL, "reset-plant", &st);
	if (rc == PAMCTL_EXIT_OK)
		printf("plant reset: acknowledged by pamhild rig %u%s\n", opt->rig_id,
		       st.mode == pamhil_MODE_LOCKSTEP ? " (lockstep: applied at the next step)" : "");
	pamhil_client_close(c);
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
	struct pamhil_client *c = pamctl_client_open(opt);
	if (c == NULL)
		return PAMCTL_EXIT_NO_SERVER;
	pamhil_ServerStatus st;
	int rc = pamctl_client_wait_server(c, opt, &st);
	if (rc == PAMCTL_EXIT_OK && st.mode != pamhil_MODE_LOCKSTEP) {
		fprintf(stderr, "pamctl: step: pamhild rig %u runs in %s mode; step needs a server "
				"started with --mode lockstep\n",
			opt->rig_id, pamhil_mode_name(st.mode));
		rc = PAMCTL_EXIT_NO_SERVER;
	}
	struct pamhil_state after;
	if (rc == PAMCTL_EXIT_OK && pamhil_client_step(c, (uint32_t)periods, &after) != 0) {
		pamctl_client_fail(c, "step");
		rc = PAMCTL_EXIT_NO_SERVER;
	}
	if (rc == PAMCTL_EXIT_OK)
		printf("stepped %" PRIu64 " period%s: period %" PRIu64 ", plant time %.6f s\n", periods,
		       periods == 1 ? "" : "s", after.seq, after.t_sim_s);
	pamhil_client_close(c);
	return rc;
}
