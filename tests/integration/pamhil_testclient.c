/* pamhil_testclient.c - a test-only DDS client of pamhild for what pamctl
 * deliberately cannot do: publish samples WITHOUT local validation (to prove
 * the server rejects and counts them), drive a fixed lockstep schedule and
 * write every PlantState it receives (to prove two runs are identical), and
 * time the ValveCommand -> PlantState round trip (benchmark).
 *
 *   pamhil_testclient [--domain N] [--rig-id N] raw-valve MODE U [SEQ...]  (one writer)
 *   pamhil_testclient ... raw-operator FORCE_N
 *   pamhil_testclient ... raw-disturb KIND VALUE CHANNEL AT_S
 *   pamhil_testclient ... raw-step PERIODS
 *   pamhil_testclient ... raw-servercmd KIND [ARG]
 *   pamhil_testclient ... status                 (JSON: periods, rejected[], ...)
 *   pamhil_testclient ... lockstep-run PERIODS OUT.csv
 *   pamhil_testclient ... roundtrip COUNT OUT.txt   (one latency in ns per line)
 *   pamhil_testclient ... flood COUNT            (HOLD seq 1..COUNT as fast as possible; JSON)
 *   pamhil_testclient ... hold-stream RATE_HZ DURATION_S [WATCHDOG_S]   (a HOLD controller; JSON;
 *       with WATCHDOG_S it notes each trip, whether its own silence explains it, and resets)
 *   pamhil_testclient ... stray-stream RATE_HZ DURATION_S  (the same, for a rig nobody hosts)
 *   pamhil_testclient ... step-probe COUNT INTERVAL_S PERIODS VALVE_SEQ WAIT_S [U]
 *       COUNT StepRequests, each waiting up to WAIT_S for its reply; with U, first one
 *       ValveCommand PROPORTIONAL u = U with seq VALVE_SEQ (JSON: every reply's status)
 *   pamhil_testclient ... reference-log OUT.csv SECONDS
 *       every Reference sample (seq,t_from_s,position_m,velocity_m_s,has_velocity, %.17g)
 *       until SIGTERM / SIGINT or SECONDS; "matched" on stdout once the server's writer is
 *   pamhil_testclient [--security DIR/NAME | --security-unchecked DIR/NAME] ...
 *       probe valve|command|none SECONDS   (unchecked: the files go to Cyclone unchecked)
 *       DDS Security: a PlantState reader and a writer of ValveCommand (FILL, every 10 ms) or
 *       ServerCommand (SAFETY_RESET, every 100 ms) for SECONDS; one JSON line: whether each
 *       was created or refused, the most matches each saw, the states received
 */
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pamhil_security.h"
#include "pamhil_topics.h"

static uint32_t rig_id = 1, domain = 0;
static const char *security;
static bool unchecked; /* --security-unchecked: the QoS without pamhil's own check (an attacker's) */
static dds_entity_t participant;
static struct pamhil_topics topics;

static void die(const char *what, dds_return_t rc)
{
	fprintf(stderr, "pamhil_testclient: %s: %s\n", what, rc < 0 ? dds_strretcode(rc) : "failed");
	exit(1);
}

static void sleep_ms(int ms)
{
	struct timespec t = {.tv_sec = ms / 1000, .tv_nsec = (ms % 1000) * 1000000L};
	nanosleep(&t, NULL);
}

/* wait until the writer sees a reader (the server) */
static void wait_matched_writer(dds_entity_t wr, int timeout_ms)
{
	for (int t = 0; t < timeout_ms; t += 10) {
		dds_publication_matched_status_t st;
		if (dds_get_publication_matched_status(wr, &st) == 0 && st.current_count > 0)
			return;
		sleep_ms(10);
	}
	die("no server matched", 0);
}

static void wait_matched_reader(dds_entity_t rd, int timeout_ms)
{
	for (int t = 0; t < timeout_ms; t += 10) {
		dds_subscription_matched_status_t st;
		if (dds_get_subscription_matched_status(rd, &st) == 0 && st.current_count > 0)
			return;
		sleep_ms(10);
	}
	die("no server matched", 0);
}

static dds_entity_t writer(enum pamhil_topic_id id)
{
	dds_entity_t wr = pamhil_create_writer(participant, &topics, id, PAMHIL_CLIENT_DEADLINE);
	if (wr < 0)
		die("create writer", wr);
	wait_matched_writer(wr, 10000);
	return wr;
}

static void write_and_ack(dds_entity_t wr, const void *sample)
{
	dds_return_t rc = dds_write(wr, sample);
	if (rc < 0)
		die("write", rc);
	dds_wait_for_acks(wr, DDS_SECS(5));
}

static int cmd_status(void)
{
	dds_entity_t rd = pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_SERVER_STATUS, DDS_INFINITY);
	wait_matched_reader(rd, 10000);
	/* the newest status is transient-local history, or the next one comes
	 * (10 Hz); Cyclone 0.10.2 returns at once here, so the loop waits too,
	 * with room for a slow machine */
	dds_return_t hrc = dds_reader_wait_for_historical_data(rd, DDS_SECS(10));
	if (hrc < 0 && hrc != DDS_RETCODE_TIMEOUT)
		die("wait for historical data", hrc);
	for (int t = 0; t < 10000; t += 20) {
		void *buf[1] = {NULL};
		dds_sample_info_t info;
		if (dds_take(rd, buf, &info, 1, 1) > 0 && info.valid_data) {
			const pamhil_ServerStatus *s = buf[0];
			if (s->rig_id == rig_id) {
				printf("{\"periods\": %" PRIu64 ", \"commands_applied\": %" PRIu64
				       ", \"commands_superseded\": %" PRIu64 ", \"safety_state\": %d, \"safety_trips\": %"
				       PRIu64 ", \"rejected\": [", s->periods, s->commands_applied, s->commands_superseded,
				       (int)s->safety_state, s->safety_trips);
				for (int i = 0; i < pamhil_REJECT_COUNT; i++)
					printf("%s%" PRIu64, i ? ", " : "", s->rejected[i]);
				printf("]}\n");
				dds_return_loan(rd, buf, 1);
				return 0;
			}
			dds_return_loan(rd, buf, 1);
		}
		sleep_ms(20);
	}
	die("no ServerStatus", 0);
	return 1;
}

/* The fixed lockstep schedule: fill 1.5 s, hold 0.5 s, proportional -0.3,
 * exhaust; one ValveCommand and one StepRequest per period. */
static void schedule(uint64_t k, uint32_t periods, pamhil_ValveCommand *v)
{
	double f = (double)k / periods;
	v->u = 0.0;
	if (f < 0.4)
		v->mode = pamhil_VALVE_FILL;
	else if (f < 0.55)
		v->mode = pamhil_VALVE_HOLD;
	else if (f < 0.75) {
		v->mode = pamhil_VALVE_PROPORTIONAL;
		v->u = -0.3;
	} else
		v->mode = pamhil_VALVE_EXHAUST;
}

static int cmd_lockstep_run(uint32_t periods, const char *out_path)
{
	FILE *out = fopen(out_path, "w");
	if (out == NULL)
		die("open output", 0);
	dds_entity_t rd_state = pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_PLANT_STATE, DDS_INFINITY);
	dds_entity_t rd_reply = pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_STEP_REPLY, DDS_INFINITY);
	dds_entity_t wr_valve = writer(PAMHIL_TOPIC_VALVE_COMMAND);
	dds_entity_t wr_step = writer(PAMHIL_TOPIC_STEP_REQUEST);
	dds_entity_t wr_cmd = writer(PAMHIL_TOPIC_SERVER_COMMAND);
	wait_matched_reader(rd_state, 10000);
	wait_matched_reader(rd_reply, 10000);

	/* start from rest, whatever ran before */
	pamhil_ServerCommand reset = {.rig_id = rig_id, .seq = 1, .kind = pamhil_SERVER_PLANT_RESET};
	write_and_ack(wr_cmd, &reset);

	uint64_t states = 0;
	for (uint64_t k = 1; k <= periods; k++) {
		pamhil_ValveCommand v = {.rig_id = rig_id, .seq = k, .source_time_ns = pamhil_monotonic_ns()};
		schedule(k - 1, periods, &v);
		pamhil_StepRequest q = {.rig_id = rig_id, .seq = k, .periods = 1, .valve_seq = k};
		if (dds_write(wr_valve, &v) < 0 || dds_write(wr_step, &q) < 0)
			die("write", 0);
		/* wait for the reply of this step; collect the states meanwhile */
		bool replied = false;
		for (int spin = 0; !replied && spin < 50000; spin++) {
			void *buf[16] = {NULL};
			dds_sample_info_t info[16];
			int n = dds_take(rd_state, buf, info, 16, 16);
			for (int i = 0; i < n; i++) {
				const pamhil_PlantState *s = buf[i];
				if (!info[i].valid_data || s->rig_id != rig_id)
					continue;
				fprintf(out, "%" PRIu64 ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%" PRIu64 ",%d\n",
					s->seq, s->t_sim_s, s->x_m, s->v_m_s, s->pressure_MPa_gauge, s->force_N,
					s->arm_position_m, (int)s->valve_mode, s->valve_u, s->last_valve_seq,
					(int)s->safety_state);
				states++;
			}
			if (n > 0)
				dds_return_loan(rd_state, buf, n);
			n = dds_take(rd_reply, buf, info, 16, 16);
			for (int i = 0; i < n; i++) {
				const pamhil_StepReply *r = buf[i];
				if (info[i].valid_data && r->rig_id == rig_id && r->seq == k) {
					if (r->status < 0) {
						fprintf(stderr, "pamhil_testclient: StepRequest %" PRIu64 " refused: %s\n",
							k, pamhil_reject_name(-r->status - 1));
						exit(1);
					}
					replied = true;
				}
			}
			if (n > 0)
				dds_return_loan(rd_reply, buf, n);
			if (!replied)
				usleep(20);
		}
		if (!replied)
			die("no StepReply", 0);
	}
	/* the last PlantState may trail its reply by a moment */
	sleep_ms(100);
	void *buf[16] = {NULL};
	dds_sample_info_t info[16];
	int n = dds_take(rd_state, buf, info, 16, 16);
	for (int i = 0; i < n; i++)
		if (info[i].valid_data)
			states++;
	if (n > 0)
		dds_return_loan(rd_state, buf, n);
	fclose(out);
	fprintf(stderr, "pamhil_testclient: %u steps, %" PRIu64 " PlantStates received\n", periods, states);
	return 0;
}

/* ValveCommand -> the first PlantState whose last_valve_seq shows it. */
static int cmd_roundtrip(unsigned count, const char *out_path)
{
	FILE *out = fopen(out_path, "w");
	if (out == NULL)
		die("open output", 0);
	dds_entity_t rd_state = pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_PLANT_STATE, DDS_INFINITY);
	dds_entity_t wr_valve = writer(PAMHIL_TOPIC_VALVE_COMMAND);
	wait_matched_reader(rd_state, 10000);
	dds_entity_t ws = dds_create_waitset(participant);
	dds_entity_t cond = dds_create_readcondition(rd_state, DDS_ANY_STATE);
	dds_waitset_attach(ws, cond, 0);
	unsigned lost = 0;
	for (unsigned k = 1; k <= count; k++) {
		pamhil_ValveCommand v = {.rig_id = rig_id, .seq = k, .mode = pamhil_VALVE_HOLD,
					 .source_time_ns = pamhil_monotonic_ns()};
		int64_t t0 = pamhil_monotonic_ns();
		dds_write(wr_valve, &v);
		bool seen = false;
		while (!seen && pamhil_monotonic_ns() - t0 < 200000000LL) {
			dds_waitset_wait(ws, NULL, 0, DDS_MSECS(50));
			void *buf[16] = {NULL};
			dds_sample_info_t info[16];
			int n = dds_take(rd_state, buf, info, 16, 16);
			int64_t t1 = pamhil_monotonic_ns();
			for (int i = 0; i < n; i++) {
				const pamhil_PlantState *s = buf[i];
				if (info[i].valid_data && s->rig_id == rig_id && s->last_valve_seq >= k && !seen) {
					fprintf(out, "%" PRId64 "\n", t1 - t0);
					seen = true;
				}
			}
			if (n > 0)
				dds_return_loan(rd_state, buf, n);
		}
		if (!seen)
			lost++;
		usleep(3000 + (unsigned)(rand() % 1000)); /* de-phase from the server's period */
	}
	fclose(out);
	fprintf(stderr, "pamhil_testclient: %u round trips, %u without an answer\n", count, lost);
	return lost == count;
}

/* The first commands of a writer, one at a time, until a PlantState shows
 * one applied. A command written before the server's reader has discovered
 * this writer is never delivered (the reader is volatile), so the server
 * cannot count it: `unseen` says how many were. From the command seen on,
 * the server counts every one (applied, superseded or rejected). */
static uint64_t first_command(dds_entity_t rd_state, dds_entity_t wr, uint64_t *sent, uint64_t *unseen)
{
	for (uint64_t seq = 1; seq <= 20; seq++) {
		pamhil_ValveCommand v = {.rig_id = rig_id, .seq = seq, .source_time_ns = pamhil_monotonic_ns(),
					 .mode = pamhil_VALVE_HOLD};
		write_and_ack(wr, &v);
		++*sent;
		for (int t = 0; t < 1000; t += 2) {
			void *buf[16] = {NULL};
			dds_sample_info_t info[16];
			bool seen = false;
			int n = dds_take(rd_state, buf, info, 16, 16);
			for (int i = 0; i < n; i++) {
				const pamhil_PlantState *st = buf[i];
				if (info[i].valid_data && st->rig_id == rig_id && st->last_valve_seq >= seq)
					seen = true;
			}
			if (n > 0)
				dds_return_loan(rd_state, buf, n);
			if (seen)
				return seq;
			sleep_ms(2);
		}
		++*unseen;
	}
	die("no command of this writer was ever applied", 0);
	return 0;
}

static dds_entity_t state_reader(void)
{
	dds_entity_t rd = pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_PLANT_STATE, DDS_INFINITY);
	wait_matched_reader(rd, 10000);
	/* a state from the server: discovery is done both ways, or nearly */
	for (int t = 0; t < 10000; t += 5) {
		void *buf[1] = {NULL};
		dds_sample_info_t info;
		if (dds_read(rd, buf, &info, 1, 1) > 0) {
			dds_return_loan(rd, buf, 1);
			break;
		}
		sleep_ms(5);
	}
	return rd;
}

/* As fast as the writer takes them: KEEP_LAST 1 never blocks, so most are
 * superseded on the way; the server's counters must still add up. */
static int cmd_flood(uint64_t count)
{
	dds_entity_t rd = state_reader();
	dds_entity_t wr = writer(PAMHIL_TOPIC_VALVE_COMMAND);
	uint64_t sent = 0, unseen = 0;
	uint64_t seq = first_command(rd, wr, &sent, &unseen);
	int64_t t0 = pamhil_monotonic_ns();
	for (uint64_t k = seq + 1; sent < count; k++, sent++) {
		pamhil_ValveCommand v = {.rig_id = rig_id, .seq = k, .source_time_ns = pamhil_monotonic_ns(),
					 .mode = pamhil_VALVE_HOLD};
		dds_return_t rc = dds_write(wr, &v);
		if (rc < 0)
			die("write", rc);
	}
	double dt = (double)(pamhil_monotonic_ns() - t0) * 1e-9;
	dds_return_t rc = dds_wait_for_acks(wr, DDS_SECS(10));
	printf("{\"sent\": %" PRIu64 ", \"unseen\": %" PRIu64 ", \"seconds\": %.3f, \"acked\": %s}\n", sent,
	       unseen, dt, rc == 0 ? "true" : "false");
	return rc == 0 ? 0 : 1;
}

/* The controller's view of its trips: every SafetyEvent to TRIPPED (reliable,
 * with the server's CLOCK_MONOTONIC, the same clock on one machine), and the
 * gaps of at least the watchdog timeout between two of its own writes. A
 * watchdog trip within such a gap (or one period after it) is explained by
 * the controller's own silence (the machine stopped it); any other is not. */
#define TRIPS_KEPT 256
#define GAPS_KEPT 1024

struct trip_log {
	int64_t trip_ns[TRIPS_KEPT];
	int cause[TRIPS_KEPT];
	uint64_t trips;
	int64_t gap_from_ns[GAPS_KEPT], gap_to_ns[GAPS_KEPT];
	unsigned gaps;
};

static void take_events(dds_entity_t rd, int64_t since_ns, struct trip_log *l, bool *tripped)
{
	void *buf[16] = {NULL};
	dds_sample_info_t info[16];
	int n;
	while ((n = dds_take(rd, buf, info, 16, 16)) > 0) {
		for (int i = 0; i < n; i++) {
			const pamhil_SafetyEvent *e = buf[i];
			if (!info[i].valid_data || e->rig_id != rig_id || e->t_mono_ns < since_ns)
				continue;
			*tripped = e->to_state == pamhil_SAFETY_TRIPPED;
			if (*tripped && l->trips < TRIPS_KEPT) {
				l->trip_ns[l->trips] = e->t_mono_ns;
				l->cause[l->trips] = (int)e->cause;
			}
			l->trips += *tripped;
		}
		dds_return_loan(rd, buf, n);
	}
}

static bool trip_explained(const struct trip_log *l, uint64_t i, int64_t period_ns)
{
	if (l->cause[i] != pamhil_CAUSE_WATCHDOG)
		return false;
	for (unsigned g = 0; g < l->gaps; g++)
		if (l->trip_ns[i] >= l->gap_from_ns[g] && l->trip_ns[i] <= l->gap_to_ns[g] + period_ns)
			return true;
	return false;
}

/* A live controller at RATE_HZ (absolute wake times), HOLD every time. With
 * WATCHDOG_S > 0 it follows its SafetyEvents: each trip is noted (and judged,
 * see struct trip_log) and answered with a safety reset every 250 ms until
 * the plant is normal again, so that a soak goes on. A stray writer (for a
 * rig nobody hosts) streams without any of that. */
static int cmd_hold_stream(double rate_hz, double duration_s, double watchdog_s, bool stray)
{
	const bool judge = !stray && watchdog_s > 0.0;
	dds_entity_t rd = stray ? 0 : state_reader();
	dds_entity_t rd_ev = judge ? pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_SAFETY_EVENT,
							  DDS_INFINITY) : 0;
	dds_entity_t wr_cmd = judge ? writer(PAMHIL_TOPIC_SERVER_COMMAND) : 0;
	dds_entity_t wr = writer(PAMHIL_TOPIC_VALVE_COMMAND);
	static struct trip_log log;
	uint64_t sent = 0, unseen = 0, resets = 0, cmd_seq = 0;
	int64_t start = pamhil_monotonic_ns();
	uint64_t k = stray ? 0 : first_command(rd, wr, &sent, &unseen);
	const int64_t period = (int64_t)(1e9 / rate_hz), watchdog_ns = (int64_t)(watchdog_s * 1e9);
	int64_t t0 = pamhil_monotonic_ns(), next = t0 + period, late_max = 0, gap_max = 0;
	int64_t last_write = t0, last_reset = 0;
	bool tripped = false;
	while (next - t0 < (int64_t)(duration_s * 1e9)) {
		struct timespec t = {.tv_sec = next / 1000000000, .tv_nsec = next % 1000000000};
		while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) != 0)
			;
		int64_t now = pamhil_monotonic_ns();
		if (now - next > late_max)
			late_max = now - next;
		pamhil_ValveCommand v = {.rig_id = rig_id, .seq = ++k, .source_time_ns = now,
					 .mode = pamhil_VALVE_HOLD};
		dds_return_t rc = dds_write(wr, &v);
		if (rc < 0)
			die("write", rc);
		sent++;
		if (now - last_write > gap_max)
			gap_max = now - last_write;
		if (judge && now - last_write >= watchdog_ns && log.gaps < GAPS_KEPT) {
			log.gap_from_ns[log.gaps] = last_write;
			log.gap_to_ns[log.gaps++] = now;
		}
		last_write = now;
		next += period;
		/* the states are not needed past the first command: keep the history small */
		void *buf[16] = {NULL};
		dds_sample_info_t info[16];
		int n;
		while (rd > 0 && (n = dds_take(rd, buf, info, 16, 16)) > 0)
			dds_return_loan(rd, buf, n);
		if (!judge)
			continue;
		take_events(rd_ev, start, &log, &tripped);
		if (tripped && now - last_reset > 250000000LL) {
			pamhil_ServerCommand c = {.rig_id = rig_id, .seq = ++cmd_seq, .kind = pamhil_SERVER_SAFETY_RESET};
			dds_write(wr_cmd, &c);
			last_reset = now;
			resets++;
		}
	}
	dds_wait_for_acks(wr, DDS_SECS(5));
	if (judge)
		take_events(rd_ev, start, &log, &tripped);
	uint64_t unexplained = log.trips > TRIPS_KEPT ? log.trips - TRIPS_KEPT : 0;
	for (uint64_t i = 0; i < log.trips && i < TRIPS_KEPT; i++)
		unexplained += !trip_explained(&log, i, period);
	printf("{\"rig_id\": %u, \"sent\": %" PRIu64 ", \"unseen\": %" PRIu64 ", \"late_max_ms\": %.3f, "
	       "\"gap_max_ms\": %.3f, \"gaps_over_watchdog\": %u, \"trips\": %" PRIu64 ", \"trips_unexplained\": %"
	       PRIu64 ", \"resets\": %" PRIu64 ", \"trip_list\": [", rig_id, sent, unseen, (double)late_max * 1e-6,
	       (double)gap_max * 1e-6, log.gaps, log.trips, unexplained, resets);
	for (uint64_t i = 0; i < log.trips && i < TRIPS_KEPT; i++)
		printf("%s{\"t_s\": %.3f, \"cause\": %d, \"own_gap\": %s}", i ? ", " : "",
		       (double)(log.trip_ns[i] - start) * 1e-9, log.cause[i],
		       trip_explained(&log, i, period) ? "true" : "false");
	printf("]}\n");
	return 0;
}

/* The first contact of a StepRequest writer (docs/topics.md, "Confirmed
 * delivery"): a writer matches at once when it is created (this side knew
 * the server's readers already), but the server learns of it only when its
 * announcement arrives and drops what comes before. So probes (periods 0,
 * a new seq each) until one is answered: then the server's reader has
 * matched this writer, and the ValveCommand writer created before it (its
 * announcement went out first, in the same reliable stream), and our
 * StepReply reader is matched by the server's writer. A server not in
 * lockstep refuses the probe (counted there: the JSON's
 * "contact_refused"); a rig nobody hosts gives no answer within wait_s. */
#define PROBE_SEQ0 (UINT64_C(1) << 40)

static unsigned first_contact(dds_entity_t wr_step, dds_entity_t rd, double wait_s)
{
	int64_t t0 = pamhil_monotonic_ns(), last = 0;
	uint64_t seq = PROBE_SEQ0;
	while (pamhil_monotonic_ns() - t0 < (int64_t)(wait_s * 1e9)) {
		if (pamhil_monotonic_ns() - last > 20000000) {
			pamhil_StepRequest q = {.rig_id = rig_id, .seq = ++seq, .periods = 0};
			if (dds_write(wr_step, &q) < 0)
				die("write a probe", 0);
			last = pamhil_monotonic_ns();
		}
		void *buf[8] = {NULL};
		dds_sample_info_t info[8];
		int n = dds_take(rd, buf, info, 8, 8);
		unsigned refused = 0;
		bool answered = false;
		for (int i = 0; i < n; i++) {
			const pamhil_StepReply *r = buf[i];
			if (info[i].valid_data && r->rig_id == rig_id && r->seq > PROBE_SEQ0 && r->seq <= seq) {
				answered = true;
				refused += r->status < 0;
			}
		}
		if (n > 0)
			dds_return_loan(rd, buf, n);
		if (answered) {
			/* the replies of the probes still in flight: their refusals count too */
			int64_t until = pamhil_monotonic_ns() + 200000000;
			while (pamhil_monotonic_ns() < until) {
				n = dds_take(rd, buf, info, 8, 8);
				for (int i = 0; i < n; i++) {
					const pamhil_StepReply *r = buf[i];
					if (info[i].valid_data && r->rig_id == rig_id && r->seq > PROBE_SEQ0 &&
					    r->seq <= seq)
						refused += r->status < 0;
				}
				if (n > 0)
					dds_return_loan(rd, buf, n);
				sleep_ms(10);
			}
			return refused;
		}
		sleep_ms(1);
	}
	return 0;
}

static int cmd_step_probe(unsigned count, double interval_s, uint32_t periods, uint64_t valve_seq,
			  double wait_s, const char *u)
{
	dds_entity_t rd = pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_STEP_REPLY, DDS_INFINITY);
	dds_entity_t wr_valve = u != NULL ? writer(PAMHIL_TOPIC_VALVE_COMMAND) : 0;
	dds_entity_t wr_step = writer(PAMHIL_TOPIC_STEP_REQUEST);
	unsigned contact_refused = first_contact(wr_step, rd, wait_s);
	if (u != NULL) {
		pamhil_ValveCommand v = {.rig_id = rig_id, .seq = valve_seq, .source_time_ns = pamhil_monotonic_ns(),
					 .mode = pamhil_VALVE_PROPORTIONAL, .u = strtod(u, NULL)};
		write_and_ack(wr_valve, &v);
	}
	unsigned answered = 0;
	printf("{\"rig_id\": %u, \"sent\": %u, \"replies\": [", rig_id, count);
	for (unsigned k = 1; k <= count; k++) {
		pamhil_StepRequest q = {.rig_id = rig_id, .seq = k, .periods = periods, .valve_seq = valve_seq};
		int64_t t0 = pamhil_monotonic_ns();
		if (dds_write(wr_step, &q) < 0)
			die("write", 0);
		bool replied = false;
		while (!replied && pamhil_monotonic_ns() - t0 < (int64_t)(wait_s * 1e9)) {
			void *buf[8] = {NULL};
			dds_sample_info_t info[8];
			int n = dds_take(rd, buf, info, 8, 8);
			for (int i = 0; i < n; i++) {
				const pamhil_StepReply *r = buf[i];
				if (!info[i].valid_data || r->rig_id != rig_id || r->seq != k)
					continue;
				printf("%s{\"seq\": %" PRIu64 ", \"status\": %d, \"cause\": \"%s\", \"period\": %" PRIu64
				       ", \"t_sim_s\": %.9g, \"after_s\": %.3f}", answered ? ", " : "", r->seq,
				       (int)r->status, r->status < 0 ? pamhil_reject_name(-r->status - 1) : "none",
				       r->period, r->t_sim_s, (double)(pamhil_monotonic_ns() - t0) * 1e-9);
				replied = true;
				answered++;
			}
			if (n > 0)
				dds_return_loan(rd, buf, n);
			if (!replied)
				sleep_ms(2);
		}
		if (k < count)
			sleep_ms((int)(interval_s * 1000));
	}
	printf("], \"answered\": %u, \"contact_refused\": %u}\n", answered, contact_refused);
	fflush(stdout);
	return 0;
}

static volatile sig_atomic_t stop_logging;

static void on_stop(int sig)
{
	(void)sig;
	stop_logging = 1;
}

/* A reader that keeps every sample (KEEP_ALL: reader history is not
 * matched), so that a test sees each Reference the server wrote. */
static int cmd_reference_log(const char *out_path, double seconds)
{
	FILE *out = fopen(out_path, "w");
	if (out == NULL)
		die("open the output", 0);
	signal(SIGTERM, on_stop);
	signal(SIGINT, on_stop);
	dds_qos_t *qos = pamhil_topic_qos(PAMHIL_TOPIC_REFERENCE, DDS_INFINITY);
	dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
	dds_entity_t rd = dds_create_reader(participant, topics.topic[PAMHIL_TOPIC_REFERENCE], qos, NULL);
	dds_delete_qos(qos);
	if (rd < 0)
		die("create reader", rd);
	wait_matched_reader(rd, 10000);
	printf("matched\n");
	fflush(stdout);
	fprintf(out, "seq,t_from_s,position_m,velocity_m_s,has_velocity\n");
	int64_t end = pamhil_monotonic_ns() + (int64_t)(seconds * 1e9);
	uint64_t n = 0;
	while (!stop_logging && pamhil_monotonic_ns() < end) {
		void *buf[64] = {NULL};
		dds_sample_info_t info[64];
		int k = dds_take(rd, buf, info, 64, 64);
		for (int j = 0; j < k; j++) {
			const pamhil_Reference *r = buf[j];
			if (info[j].valid_data && r->rig_id == rig_id) {
				fprintf(out, "%" PRIu64 ",%.17g,%.17g,%.17g,%d\n", r->seq, r->t_from_s,
					r->position_m, r->velocity_m_s, r->has_velocity ? 1 : 0);
				n++;
			}
		}
		if (k > 0)
			dds_return_loan(rd, buf, k);
		else
			sleep_ms(5);
	}
	fclose(out);
	fprintf(stderr, "pamhil_testclient: %" PRIu64 " References logged\n", n);
	return 0;
}

static void probe_write(dds_entity_t wr, enum pamhil_topic_id id, uint64_t k)
{
	if (id == PAMHIL_TOPIC_VALVE_COMMAND) {
		pamhil_ValveCommand v = {.rig_id = rig_id, .seq = k + 1, .source_time_ns = pamhil_monotonic_ns(),
					 .mode = pamhil_VALVE_FILL, .u = 0.0};
		dds_write(wr, &v);
	} else if (k % 10 == 0) {
		pamhil_ServerCommand c = {.rig_id = rig_id, .seq = k + 1, .kind = pamhil_SERVER_SAFETY_RESET};
		dds_write(wr, &c);
	}
}

/* what an identity may do: writer and reader created or refused, matches seen */
static int cmd_probe(const char *what, double seconds)
{
	enum pamhil_topic_id id = !strcmp(what, "valve") ? PAMHIL_TOPIC_VALVE_COMMAND : PAMHIL_TOPIC_SERVER_COMMAND;
	dds_entity_t wr = 0;
	if (strcmp(what, "none") != 0)
		wr = pamhil_create_writer(participant, &topics, id, id == PAMHIL_TOPIC_VALVE_COMMAND ? PAMHIL_CLIENT_DEADLINE : DDS_INFINITY);
	dds_entity_t rd = pamhil_create_reader(participant, &topics, PAMHIL_TOPIC_PLANT_STATE, DDS_INFINITY);
	uint32_t wmatch = 0, rmatch = 0;
	uint64_t states = 0, k = 0;
	int64_t end = pamhil_monotonic_ns() + (int64_t)(seconds * 1e9);
	while (pamhil_monotonic_ns() < end) {
		dds_publication_matched_status_t ps;
		dds_subscription_matched_status_t ss;
		if (wr > 0 && dds_get_publication_matched_status(wr, &ps) == 0 && ps.current_count > wmatch)
			wmatch = ps.current_count;
		if (rd > 0 && dds_get_subscription_matched_status(rd, &ss) == 0 && ss.current_count > rmatch)
			rmatch = ss.current_count;
		if (wr > 0)
			probe_write(wr, id, k++);
		if (rd > 0) {
			void *buf[16] = {NULL};
			dds_sample_info_t info[16];
			dds_return_t n = dds_take(rd, buf, info, 16, 16);
			for (dds_return_t j = 0; j < n; j++)
				states += info[j].valid_data;
			if (n > 0)
				dds_return_loan(rd, buf, n);
		}
		sleep_ms(10);
	}
	printf("{\"writer\": \"%s\", \"writer_error\": \"%s\", \"writer_matched\": %u, \"reader\": \"%s\", "
	       "\"reader_matched\": %u, \"states\": %" PRIu64 "}\n",
	       wr > 0 ? "created" : wr == 0 ? "none" : "refused", wr < 0 ? dds_strretcode(wr) : "", wmatch,
	       rd > 0 ? "created" : "refused", rmatch, states);
	return 0;
}

int main(int argc, char **argv)
{
	int i = 1;
	for (; i + 1 < argc && argv[i][0] == '-' && argv[i][1] == '-'; i += 2) {
		if (!strcmp(argv[i], "--domain"))
			domain = (uint32_t)atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--rig-id"))
			rig_id = (uint32_t)atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--security"))
			security = argv[i + 1];
		else if (!strcmp(argv[i], "--security-unchecked")) {
			security = argv[i + 1];
			unchecked = true;
		}
		else
			break;
	}
	if (i >= argc) {
		fprintf(stderr, "usage: see the top of tests/integration/pamhil_testclient.c\n");
		return 2;
	}
	const char *verb = argv[i++];
	char msg[PAMHIL_SECURITY_MSG_MAX];
	if (unchecked) {
		struct pamhil_security sec;
		dds_qos_t *qos = dds_create_qos();
		if (pamhil_security_resolve(&sec, security, msg, sizeof msg) != 0) {
			fprintf(stderr, "pamhil_testclient: %s\n", msg);
			return 1;
		}
		pamhil_security_set_qos(&sec, qos);
		participant = dds_create_participant(domain, qos, NULL);
		dds_delete_qos(qos);
		snprintf(msg, sizeof msg, "participant: %s", dds_strretcode(participant));
	} else
		participant = pamhil_participant_create(domain, security, msg, sizeof msg);
	if (participant < 0) {
		fprintf(stderr, "pamhil_testclient: %s\n", msg);
		return 1;
	}
	dds_return_t rc = pamhil_topics_create(participant, &topics);
	if (rc < 0)
		die("topics", rc);
	int status = 0;
	if (!strcmp(verb, "raw-valve") && argc - i >= 2) {
		dds_entity_t wr = writer(PAMHIL_TOPIC_VALVE_COMMAND);
		int j = i + 2;
		do {
			pamhil_ValveCommand v = {.rig_id = rig_id, .seq = j < argc ? strtoull(argv[j], NULL, 0) : 1,
						 .source_time_ns = pamhil_monotonic_ns(), .mode = atoi(argv[i]),
						 .u = strtod(argv[i + 1], NULL)};
			write_and_ack(wr, &v);
			sleep_ms(50); /* KEEP_LAST 1: let the server take each one */
		} while (++j < argc);
	} else if (!strcmp(verb, "raw-operator") && argc - i >= 1) {
		pamhil_OperatorInput o = {.rig_id = rig_id, .seq = 1, .source_time_ns = pamhil_monotonic_ns(),
					  .force_N = strtod(argv[i], NULL)};
		write_and_ack(writer(PAMHIL_TOPIC_OPERATOR_INPUT), &o);
	} else if (!strcmp(verb, "raw-disturb") && argc - i >= 4) {
		pamhil_Disturbance d = {.rig_id = rig_id, .seq = 1, .source_time_ns = pamhil_monotonic_ns(),
					.kind = atoi(argv[i]), .value = strtod(argv[i + 1], NULL),
					.channel = atoi(argv[i + 2]), .at_time_s = strtod(argv[i + 3], NULL)};
		write_and_ack(writer(PAMHIL_TOPIC_DISTURBANCE), &d);
	} else if (!strcmp(verb, "raw-step") && argc - i >= 1) {
		pamhil_StepRequest q = {.rig_id = rig_id, .seq = 1, .periods = (uint32_t)strtoul(argv[i], NULL, 0)};
		write_and_ack(writer(PAMHIL_TOPIC_STEP_REQUEST), &q);
	} else if (!strcmp(verb, "raw-servercmd") && argc - i >= 1) {
		pamhil_ServerCommand c = {.rig_id = rig_id, .seq = 1, .kind = atoi(argv[i])};
		if (argc - i >= 2)
			snprintf(c.arg, sizeof c.arg, "%s", argv[i + 1]);
		write_and_ack(writer(PAMHIL_TOPIC_SERVER_COMMAND), &c);
	} else if (!strcmp(verb, "status")) {
		status = cmd_status();
	} else if (!strcmp(verb, "lockstep-run") && argc - i >= 2) {
		status = cmd_lockstep_run((uint32_t)strtoul(argv[i], NULL, 0), argv[i + 1]);
	} else if (!strcmp(verb, "roundtrip") && argc - i >= 2) {
		status = cmd_roundtrip((unsigned)strtoul(argv[i], NULL, 0), argv[i + 1]);
	} else if (!strcmp(verb, "flood") && argc - i >= 1) {
		status = cmd_flood(strtoull(argv[i], NULL, 0));
	} else if (!strcmp(verb, "hold-stream") && argc - i >= 2) {
		status = cmd_hold_stream(strtod(argv[i], NULL), strtod(argv[i + 1], NULL),
					 argc - i >= 3 ? strtod(argv[i + 2], NULL) : 0.0, false);
	} else if (!strcmp(verb, "stray-stream") && argc - i >= 2) {
		status = cmd_hold_stream(strtod(argv[i], NULL), strtod(argv[i + 1], NULL), 0.0, true);
	} else if (!strcmp(verb, "step-probe") && argc - i >= 5) {
		status = cmd_step_probe((unsigned)strtoul(argv[i], NULL, 0), strtod(argv[i + 1], NULL),
					(uint32_t)strtoul(argv[i + 2], NULL, 0), strtoull(argv[i + 3], NULL, 0),
					strtod(argv[i + 4], NULL), argc - i >= 6 ? argv[i + 5] : NULL);
	} else if (!strcmp(verb, "probe") && argc - i >= 2) {
		status = cmd_probe(argv[i], strtod(argv[i + 1], NULL));
	} else if (!strcmp(verb, "reference-log") && argc - i >= 2) {
		status = cmd_reference_log(argv[i], strtod(argv[i + 1], NULL));
	} else {
		fprintf(stderr, "pamhil_testclient: unknown verb or missing arguments: %s\n", verb);
		status = 2;
	}
	dds_delete(participant);
	return status;
}
