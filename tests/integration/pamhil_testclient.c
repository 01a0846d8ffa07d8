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
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pamhil_topics.h"

static uint32_t rig_id = 1, domain = 0;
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
				       ", \"safety_state\": %d, \"rejected\": [", s->periods, s->commands_applied,
				       (int)s->safety_state);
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
				if (info[i].valid_data && r->rig_id == rig_id && r->seq == k)
					replied = true;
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

int main(int argc, char **argv)
{
	int i = 1;
	for (; i + 1 < argc && argv[i][0] == '-' && argv[i][1] == '-'; i += 2) {
		if (!strcmp(argv[i], "--domain"))
			domain = (uint32_t)atoi(argv[i + 1]);
		else if (!strcmp(argv[i], "--rig-id"))
			rig_id = (uint32_t)atoi(argv[i + 1]);
		else
			break;
	}
	if (i >= argc) {
		fprintf(stderr, "usage: see the top of tests/integration/pamhil_testclient.c\n");
		return 2;
	}
	const char *verb = argv[i++];
	participant = dds_create_participant(domain, NULL, NULL);
	if (participant < 0)
		die("participant", participant);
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
	} else {
		fprintf(stderr, "pamhil_testclient: unknown verb or missing arguments: %s\n", verb);
		status = 2;
	}
	dds_delete(participant);
	return status;
}
