/* soak_controller.c - pamhil-soak-controller: the controller pamhil-soak runs
 * against pamhild for hours. It follows soak_program (lift-lower, random set
 * points with a PID on the proportional valve, scheduled faults, recovery of
 * every trip), writes one ValveCommand per PlantState it receives (and a
 * keep-alive copy when no state comes for --keepalive-ms), and reports:
 *   stdout        one JSON object per line: start, step, expect, fault,
 *                 server_cmd, trip, recovered, server_restart, status (every
 *                 ServerStatus), progress (counters, every second), end;
 *   --send-log F  one line per command written: "SEQ T_SEND_NS FLAG"
 *                 (FLAG n normal, s deliberately stale), appended with one
 *                 write(2) each so a SIGKILL loses at most the line of the
 *                 command being written; lines starting with '#' describe an
 *                 incarnation.
 * Command seqs start at this process's CLOCK_MONOTONIC time in ns, so they
 * keep increasing across restarts of the controller (a restarted controller
 * is a new DDS writer; the server's per-writer tracker starts a new baseline,
 * the recording still shows one increasing sequence).
 *
 *   pamhil-soak-controller [--domain N] [--rig-id N] [--duration S] [--cpu N]
 *       [--priority N] [--faults separation,bias,pause|none] [--fault-every S]
 *       [--pause S] [--watchdog S] [--bias M] [--setpoint-hold S] [--no-lift-lower]
 *       [--seed N] [--send-log FILE] [--stale-every N] [--stale-age S]
 *       [--keepalive-ms N]
 */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pamhil_security.h"
#include "pamhil_topics.h"
#include "soak_program.h"

#define PROG "pamhil-soak-controller"
#define WAIT_MAX_NS DDS_MSECS(2)
#define STATE_DEPTH 64 /* PlantStates kept for us: 64 ms at 1 kHz */

struct options {
	uint32_t domain, rig_id;
	double duration_s;
	int cpu, priority;
	const char *send_log;
	const char *security; /* --security DIR/NAME, NULL: none */
	uint32_t stale_every;
	double stale_age_s;
	double keepalive_s;
	struct soak_program_config prog;
};

struct controller {
	struct options o;
	dds_entity_t participant, waitset;
	struct pamhil_topics topics;
	dds_entity_t rd_state, rd_status;
	dds_entity_t wr_valve, wr_cmd, wr_fault;
	int send_log_fd;
	uint64_t seq_base, next_seq, aux_seq;
	int64_t last_send_ns;
	/* states */
	bool have_state;
	pamhil_PlantState state;
	uint64_t states, states_lost, server_restarts;
	/* commands */
	uint64_t commands_sent, stale_sent, send_errors, faults_sent, server_cmds_sent;
	struct soak_program prog;
};

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
	(void)sig;
	stop_requested = 1;
}

static int usage(FILE *f)
{
	fprintf(f, "usage: " PROG " [--domain N] [--rig-id N] [--duration S] [--cpu N] [--priority N]\n"
		   "       [--faults separation,bias,pause|none] [--fault-every S] [--pause S] [--watchdog S]\n"
		   "       [--bias M] [--setpoint-hold S] [--no-lift-lower] [--seed N] [--send-log FILE]\n"
		   "       [--stale-every N] [--stale-age S] [--keepalive-ms N] [--security DIR/NAME]\n"
		   "(see the top of tests/soak/soak_controller.c and docs/realtime.md)\n");
	return 2;
}

static int parse_num(const char *name, const char *text, double lo, double hi, double *out)
{
	char *end = NULL;
	if (text == NULL) {
		fprintf(stderr, PROG ": %s needs a value in [%g, %g]\n", name, lo, hi);
		return -1;
	}
	errno = 0;
	double v = strtod(text, &end);
	if (end == text || *end != '\0' || errno != 0 || !isfinite(v) || v < lo || v > hi) {
		fprintf(stderr, PROG ": %s = '%s': must be a number in [%g, %g]\n", name, text, lo, hi);
		return -1;
	}
	*out = v;
	return 0;
}

static int parse_faults(const char *text, unsigned *out)
{
	if (text == NULL) {
		fprintf(stderr, PROG ": --faults needs a list of separation,bias,pause or none\n");
		return -1;
	}
	*out = 0;
	if (strcmp(text, "none") == 0)
		return 0;
	char buf[128];
	snprintf(buf, sizeof buf, "%s", text);
	for (char *save = NULL, *t = strtok_r(buf, ",", &save); t != NULL; t = strtok_r(NULL, ",", &save)) {
		if (strcmp(t, "separation") == 0)
			*out |= SOAK_FAULT_SEPARATION;
		else if (strcmp(t, "bias") == 0)
			*out |= SOAK_FAULT_BIAS;
		else if (strcmp(t, "pause") == 0)
			*out |= SOAK_FAULT_PAUSE;
		else {
			fprintf(stderr, PROG ": --faults: '%s' is not one of separation, bias, pause, none\n", t);
			return -1;
		}
	}
	return 0;
}

static int parse_args(int argc, char **argv, struct options *o)
{
	memset(o, 0, sizeof *o);
	o->rig_id = 1;
	o->duration_s = 60.0;
	o->cpu = -1;
	o->stale_age_s = 1.0;
	o->keepalive_s = 0.005;
	soak_program_config_default(&o->prog);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		double x = 0.0;
		int rc = 0;
		bool takes_value = true;
		if (strcmp(a, "--help") == 0) {
			usage(stdout);
			exit(0);
		} else if (strcmp(a, "--no-lift-lower") == 0) {
			o->prog.lift_lower = false;
			takes_value = false;
		} else if (strcmp(a, "--domain") == 0) {
			if ((rc = parse_num(a, v, 0, 232, &x)) == 0)
				o->domain = (uint32_t)x;
		} else if (strcmp(a, "--security") == 0) {
			if (v == NULL || v[0] == '\0') {
				fprintf(stderr, PROG ": --security needs DIR/NAME\n");
				rc = -1;
			}
			o->security = v;
		} else if (strcmp(a, "--rig-id") == 0) {
			if ((rc = parse_num(a, v, 0, 65535, &x)) == 0)
				o->rig_id = (uint32_t)x;
		} else if (strcmp(a, "--duration") == 0) {
			rc = parse_num(a, v, 0.1, 1e7, &o->duration_s);
		} else if (strcmp(a, "--cpu") == 0) {
			if ((rc = parse_num(a, v, -1, 1023, &x)) == 0)
				o->cpu = (int)x;
		} else if (strcmp(a, "--priority") == 0) {
			if ((rc = parse_num(a, v, 0, 99, &x)) == 0)
				o->priority = (int)x;
		} else if (strcmp(a, "--faults") == 0) {
			rc = parse_faults(v, &o->prog.faults);
		} else if (strcmp(a, "--fault-every") == 0) {
			rc = parse_num(a, v, 0, 1e7, &o->prog.fault_every_s);
		} else if (strcmp(a, "--pause") == 0) {
			rc = parse_num(a, v, 0.001, 60, &o->prog.pause_s);
		} else if (strcmp(a, "--watchdog") == 0) {
			rc = parse_num(a, v, 0.001, 60, &o->prog.watchdog_timeout_s);
		} else if (strcmp(a, "--bias") == 0) {
			rc = parse_num(a, v, -0.05, 0.05, &o->prog.bias_m);
		} else if (strcmp(a, "--setpoint-hold") == 0) {
			rc = parse_num(a, v, 0.1, 3600, &o->prog.setpoint_hold_s);
		} else if (strcmp(a, "--seed") == 0) {
			if ((rc = parse_num(a, v, 0, 9007199254740992.0, &x)) == 0)
				o->prog.seed = (uint64_t)x;
		} else if (strcmp(a, "--send-log") == 0) {
			if (v == NULL) {
				fprintf(stderr, PROG ": --send-log needs a file name\n");
				rc = -1;
			}
			o->send_log = v;
		} else if (strcmp(a, "--stale-every") == 0) {
			if ((rc = parse_num(a, v, 0, 1e9, &x)) == 0)
				o->stale_every = (uint32_t)x;
		} else if (strcmp(a, "--stale-age") == 0) {
			rc = parse_num(a, v, 0.001, 3600, &o->stale_age_s);
		} else if (strcmp(a, "--keepalive-ms") == 0) {
			if ((rc = parse_num(a, v, 1, 1000, &x)) == 0)
				o->keepalive_s = x * 1e-3;
		} else {
			fprintf(stderr, PROG ": unknown option '%s'\n", a);
			return usage(stderr), -1;
		}
		if (rc != 0)
			return -1;
		if (takes_value)
			i++;
	}
	if ((o->prog.faults & SOAK_FAULT_PAUSE) && o->prog.pause_s <= o->prog.watchdog_timeout_s) {
		fprintf(stderr, PROG ": --pause %g s must be longer than --watchdog %g s (the pause must trip it)\n",
			o->prog.pause_s, o->prog.watchdog_timeout_s);
		return -1;
	}
	return 0;
}

static double mono_s(void)
{
	return (double)pamhil_monotonic_ns() * 1e-9;
}

static int fail(const char *what, dds_return_t rc)
{
	fprintf(stderr, PROG ": %s: %s\n", what, dds_strretcode(rc));
	return 1;
}

/* Pin (and optionally SCHED_FIFO) the process before DDS starts its
 * threads, so they inherit both. */
static void place_process(const struct options *o)
{
	if (o->cpu >= 0) {
		cpu_set_t set;
		CPU_ZERO(&set);
		CPU_SET(o->cpu, &set);
		if (sched_setaffinity(0, sizeof set, &set) != 0)
			fprintf(stderr, PROG ": cannot pin to cpu %d: %s\n", o->cpu, strerror(errno));
	}
	if (o->priority > 0) {
		struct sched_param sp = {.sched_priority = o->priority};
		if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
			fprintf(stderr, PROG ": no SCHED_FIFO %d: %s (running at normal priority)\n",
				o->priority, strerror(errno));
	}
}

/* depth: the reader's own history (a local QoS, no effect on matching).
 * PlantState is KEEP_LAST 1 elsewhere; here a deeper history lets a
 * controller that was late by a few periods still count every state the
 * network delivered, so states_lost counts what DDS lost, not our lateness. */
static dds_entity_t attach_reader(struct controller *c, enum pamhil_topic_id id, int32_t depth)
{
	dds_qos_t *qos = pamhil_topic_qos(id, DDS_INFINITY);
	if (qos == NULL)
		return DDS_RETCODE_OUT_OF_RESOURCES;
	if (depth > 1)
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
	dds_entity_t rd = dds_create_reader(c->participant, c->topics.topic[id], qos, NULL);
	dds_delete_qos(qos);
	if (rd < 0)
		return rd;
	dds_entity_t cond = dds_create_readcondition(rd, DDS_ANY_STATE);
	if (cond < 0)
		return cond;
	dds_return_t rc = dds_waitset_attach(c->waitset, cond, rd);
	return rc < 0 ? rc : rd;
}

static int setup_dds(struct controller *c)
{
	dds_return_t rc;
	char msg[PAMHIL_SECURITY_MSG_MAX];
	c->participant = pamhil_participant_create((dds_domainid_t)c->o.domain, c->o.security, msg, sizeof msg);
	if (c->participant < 0) {
		fprintf(stderr, PROG ": %s (is CYCLONEDDS_URI set?)\n", msg);
		return 1;
	}
	if ((rc = pamhil_topics_create(c->participant, &c->topics)) < 0)
		return fail("cannot create the topics", rc);
	if ((c->waitset = dds_create_waitset(c->participant)) < 0)
		return fail("cannot create a waitset", c->waitset);
	if ((c->rd_state = attach_reader(c, PAMHIL_TOPIC_PLANT_STATE, STATE_DEPTH)) < 0)
		return fail("PlantState reader", c->rd_state);
	if ((c->rd_status = attach_reader(c, PAMHIL_TOPIC_SERVER_STATUS, 1)) < 0)
		return fail("ServerStatus reader", c->rd_status);
	c->wr_valve = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_VALVE_COMMAND,
					   PAMHIL_CLIENT_DEADLINE);
	c->wr_cmd = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_SERVER_COMMAND, DDS_INFINITY);
	c->wr_fault = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_DISTURBANCE, DDS_INFINITY);
	if (c->wr_valve < 0 || c->wr_cmd < 0 || c->wr_fault < 0)
		return fail("cannot create the writers",
			    c->wr_valve < 0 ? c->wr_valve : c->wr_cmd < 0 ? c->wr_cmd : c->wr_fault);
	return 0;
}

static void log_send(struct controller *c, uint64_t seq, int64_t t_ns, char flag)
{
	if (c->send_log_fd < 0)
		return;
	char line[64];
	int n = snprintf(line, sizeof line, "%" PRIu64 " %" PRId64 " %c\n", seq, t_ns, flag);
	if (write(c->send_log_fd, line, (size_t)n) != n)
		c->send_errors++;
}

static void send_valve(struct controller *c, int32_t mode, double u)
{
	int64_t now = pamhil_monotonic_ns();
	bool stale = c->o.stale_every > 0 && (c->commands_sent + 1) % c->o.stale_every == 0;
	pamhil_ValveCommand v = {
		.rig_id = c->o.rig_id,
		.seq = c->next_seq++,
		.source_time_ns = stale ? now - (int64_t)(c->o.stale_age_s * 1e9) : now,
		.mode = mode,
		.u = mode == pamhil_VALVE_PROPORTIONAL ? u : 0.0,
	};
	if (dds_write(c->wr_valve, &v) < 0) {
		c->send_errors++;
		return;
	}
	c->commands_sent++;
	if (stale)
		c->stale_sent++;
	c->last_send_ns = now;
	log_send(c, v.seq, now, stale ? 's' : 'n');
}

static const char *cause_name(int32_t cause)
{
	static const char *const names[pamhil_CAUSE_COUNT] = {
		"none", "overspeed", "load_separation", "watchdog", "pressure_limit", "stroke_limit",
		"position_limit", "can_heartbeat", "can_bus_off", "can_error_passive", "can_stale_pdo",
		"residual"};
	return cause >= 0 && cause < pamhil_CAUSE_COUNT ? names[cause] : "unknown";
}

static const char *server_cmd_name(int32_t kind)
{
	switch (kind) {
	case pamhil_SERVER_SAFETY_RESET: return "safety_reset";
	case pamhil_SERVER_PLANT_RESET: return "plant_reset";
	default: return "other";
	}
}

static void print_timing(const char *name, const pamhil_TimingStats *t)
{
	printf(",\"%s\":{\"min\":%.3f,\"mean\":%.3f,\"p50\":%.3f,\"p99\":%.3f,\"max\":%.3f}", name, t->min_us,
	       t->mean_us, t->p50_us, t->p99_us, t->max_us);
}

static void print_status(const pamhil_ServerStatus *s)
{
	printf("{\"ev\":\"status\",\"t_ns\":%" PRId64 ",\"seq\":%" PRIu64 ",\"uptime_s\":%.6f,\"t_sim_s\":%.6f,"
	       "\"rate_hz\":%g,\"periods\":%" PRIu64 ",\"overruns\":%" PRIu64 ",\"missed_periods\":%" PRIu64,
	       pamhil_monotonic_ns(), s->seq, s->uptime_s, s->t_sim_s, s->rate_hz, s->periods, s->overruns,
	       s->missed_periods);
	print_timing("wake_us", &s->wake_latency);
	print_timing("compute_us", &s->compute);
	printf(",\"commands_applied\":%" PRIu64 ",\"commands_superseded\":%" PRIu64 ",\"rejected\":[",
	       s->commands_applied, s->commands_superseded);
	for (int i = 0; i < pamhil_REJECT_COUNT; i++)
		printf("%s%" PRIu64, i ? "," : "", s->rejected[i]);
	printf("],\"safety_state\":%d,\"safety_cause\":\"%s\",\"safety_trips\":%" PRIu64
	       ",\"rt_scheduling\":%s,\"recording\":%s,\"states_dropped\":%" PRIu64 "}\n",
	       (int)s->safety_state, cause_name(s->safety_cause), s->safety_trips,
	       s->rt_scheduling ? "true" : "false", s->recording ? "true" : "false", s->states_dropped);
}

static void take_states(struct controller *c, bool *fresh)
{
	void *ptr[1];
	dds_sample_info_t info;
	pamhil_PlantState st;
	ptr[0] = &st;
	while (dds_take(c->rd_state, ptr, &info, 1, 1) == 1) {
		if (!info.valid_data || st.rig_id != c->o.rig_id)
			continue;
		if (c->have_state && st.seq <= c->state.seq) {
			/* the period index went back: a new pamhild (a late duplicate
			 * cannot happen, the topic is KEEP_LAST 1 best effort) */
			c->server_restarts++;
			printf("{\"ev\":\"server_restart\",\"t_ns\":%" PRId64 ",\"old_period\":%" PRIu64
			       ",\"new_period\":%" PRIu64 "}\n",
			       pamhil_monotonic_ns(), c->state.seq, st.seq);
			soak_program_server_restarted(&c->prog, mono_s());
		} else if (c->have_state && st.seq > c->state.seq + 1) {
			c->states_lost += st.seq - c->state.seq - 1;
		}
		c->state = st;
		c->have_state = true;
		c->states++;
		*fresh = true;
	}
}

static void take_statuses(struct controller *c)
{
	void *ptr[1];
	dds_sample_info_t info;
	pamhil_ServerStatus s;
	ptr[0] = &s;
	while (dds_take(c->rd_status, ptr, &info, 1, 1) == 1)
		if (info.valid_data && s.rig_id == c->o.rig_id)
			print_status(&s);
}

static void act(struct controller *c, const struct soak_request *rq)
{
	int64_t now = pamhil_monotonic_ns();
	if (rq->trip_cause >= 0)
		printf("{\"ev\":\"trip\",\"t_ns\":%" PRId64 ",\"cause\":\"%s\",\"expected\":%s,\"period\":%" PRIu64 "}\n",
		       now, cause_name(rq->trip_cause), rq->trip_expected ? "true" : "false", c->state.seq);
	if (rq->recovered)
		printf("{\"ev\":\"recovered\",\"t_ns\":%" PRId64 ",\"period\":%" PRIu64 "}\n", now, c->state.seq);
	if (rq->reset_gave_up)
		printf("{\"ev\":\"reset_gave_up\",\"t_ns\":%" PRId64 "}\n", now);
	if (rq->note != NULL)
		printf("{\"ev\":\"step\",\"t_ns\":%" PRId64 ",\"name\":\"%s\",\"cycle\":%u,\"setpoint_m\":%.4f}\n",
		       now, rq->note, c->prog.cycles,
		       c->prog.cur < c->prog.n_steps ? c->prog.steps[c->prog.cur].x_m : 0.0);
	if (rq->expect_cause >= 0)
		printf("{\"ev\":\"expect\",\"t_ns\":%" PRId64 ",\"cause\":\"%s\",\"until_ns\":%" PRId64 "}\n", now,
		       cause_name(rq->expect_cause), now + (int64_t)(rq->expect_window_s * 1e9));
	if (rq->fault >= 0) {
		pamhil_Disturbance d = {.rig_id = c->o.rig_id, .seq = c->aux_seq++, .source_time_ns = now,
					.kind = rq->fault, .at_time_s = -1.0, .value = rq->fault_value,
					.channel = rq->fault_channel};
		dds_return_t rc = dds_write(c->wr_fault, &d);
		c->faults_sent++;
		printf("{\"ev\":\"fault\",\"t_ns\":%" PRId64 ",\"kind\":%d,\"value\":%g,\"channel\":%d,\"ok\":%s}\n", now,
		       (int)rq->fault, rq->fault_value, (int)rq->fault_channel, rc < 0 ? "false" : "true");
	}
	if (rq->server_cmd >= 0) {
		pamhil_ServerCommand sc = {.rig_id = c->o.rig_id, .seq = c->aux_seq++, .kind = rq->server_cmd};
		dds_return_t rc = dds_write(c->wr_cmd, &sc);
		c->server_cmds_sent++;
		printf("{\"ev\":\"server_cmd\",\"t_ns\":%" PRId64 ",\"kind\":\"%s\",\"ok\":%s}\n", now,
		       server_cmd_name(rq->server_cmd), rc < 0 ? "false" : "true");
	}
	if (rq->send)
		send_valve(c, rq->mode, rq->u);
}

static void print_end(const struct controller *c)
{
	const struct soak_program *p = &c->prog;
	printf("{\"ev\":\"end\",\"t_ns\":%" PRId64 ",\"seq_base\":%" PRIu64 ",\"seq_last\":%" PRIu64
	       ",\"commands_sent\":%" PRIu64 ",\"stale_sent\":%" PRIu64 ",\"send_errors\":%" PRIu64
	       ",\"states\":%" PRIu64 ",\"states_lost\":%" PRIu64 ",\"server_restarts\":%" PRIu64
	       ",\"cycles\":%u,\"faults_injected\":%" PRIu64 ",\"trips_expected\":%" PRIu64
	       ",\"trips_unexpected\":%" PRIu64 ",\"expectations_missed\":%" PRIu64 ",\"resets_sent\":%" PRIu64
	       ",\"plant_resets\":%" PRIu64 ",\"recoveries\":%" PRIu64 "}\n",
	       pamhil_monotonic_ns(), c->seq_base, c->next_seq - 1, c->commands_sent, c->stale_sent,
	       c->send_errors, c->states, c->states_lost, c->server_restarts, p->cycles, p->faults_injected,
	       p->trips_expected, p->trips_unexpected, p->expectations_missed, p->resets_sent, p->plant_resets,
	       p->recoveries);
}

/* the counters so far, once a second: a killed controller leaves its last */
static void print_progress(const struct controller *c)
{
	printf("{\"ev\":\"progress\",\"t_ns\":%" PRId64 ",\"commands_sent\":%" PRIu64 ",\"states\":%" PRIu64
	       ",\"states_lost\":%" PRIu64 ",\"server_restarts\":%" PRIu64 "}\n",
	       pamhil_monotonic_ns(), c->commands_sent, c->states, c->states_lost, c->server_restarts);
}

static void run(struct controller *c)
{
	int64_t t0 = pamhil_monotonic_ns();
	int64_t next_progress = t0 + DDS_SECS(1);
	int64_t t_end = t0 + (int64_t)(c->o.duration_s * 1e9);
	int64_t keepalive_ns = (int64_t)(c->o.keepalive_s * 1e9);
	soak_program_init(&c->prog, &c->o.prog, mono_s());
	while (!stop_requested) {
		int64_t now = pamhil_monotonic_ns();
		if (now >= t_end)
			break;
		int64_t wait = c->last_send_ns + keepalive_ns - now;
		if (wait > WAIT_MAX_NS)
			wait = WAIT_MAX_NS;
		if (wait > 0)
			dds_waitset_wait(c->waitset, NULL, 0, wait);
		bool fresh = false;
		take_states(c, &fresh);
		take_statuses(c);
		now = pamhil_monotonic_ns();
		if (now >= next_progress) {
			print_progress(c);
			next_progress += DDS_SECS(1);
		}
		if (!fresh && now - c->last_send_ns < keepalive_ns)
			continue;
		struct soak_request rq;
		soak_program_tick(&c->prog, (double)now * 1e-9, c->have_state ? &c->state : NULL, &rq);
		if (!rq.send)
			c->last_send_ns = now; /* a pause: tick again after the keep-alive time */
		act(c, &rq);
	}
	/* leave the valve closed; let the last samples be acknowledged */
	send_valve(c, pamhil_VALVE_HOLD, 0.0);
	dds_wait_for_acks(c->wr_valve, DDS_MSECS(500));
}

int main(int argc, char **argv)
{
	static struct controller c; /* the program's step table: off the stack */
	if (parse_args(argc, argv, &c.o) != 0)
		return 2;
	setvbuf(stdout, NULL, _IOLBF, 0);
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);

	c.send_log_fd = -1;
	if (c.o.send_log != NULL) {
		c.send_log_fd = open(c.o.send_log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
		if (c.send_log_fd < 0) {
			fprintf(stderr, PROG ": --send-log %s: %s\n", c.o.send_log, strerror(errno));
			return 2;
		}
	}
	place_process(&c.o);
	c.seq_base = (uint64_t)pamhil_monotonic_ns();
	c.next_seq = c.seq_base + 1;
	c.aux_seq = c.seq_base + 1;
	int status = setup_dds(&c);
	if (status == 0) {
		char line[160];
		int n = snprintf(line, sizeof line, "# start pid %d seq_base %" PRIu64 "\n", (int)getpid(), c.seq_base);
		if (c.send_log_fd >= 0 && write(c.send_log_fd, line, (size_t)n) != n)
			c.send_errors++;
		printf("{\"ev\":\"start\",\"t_ns\":%" PRId64 ",\"pid\":%d,\"seq_base\":%" PRIu64 ",\"cpu\":%d,"
		       "\"priority\":%d,\"faults\":%u,\"seed\":%" PRIu64 "}\n",
		       pamhil_monotonic_ns(), (int)getpid(), c.seq_base, c.o.cpu, c.o.priority, c.o.prog.faults,
		       c.o.prog.seed);
		run(&c);
		print_end(&c);
	}
	if (c.participant > 0)
		dds_delete(c.participant);
	if (c.send_log_fd >= 0)
		close(c.send_log_fd);
	return status;
}
