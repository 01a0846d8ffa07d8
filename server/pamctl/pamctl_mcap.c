/* pamctl_mcap.c - `pamctl record FILE.mcap`: what pamctl sees on DDS for its
 * rig into an MCAP file (server/mcap/pamhil_mcap.h), one channel per topic:
 * every PlantState (duplicates and older periods dropped, as the CSV
 * recording does), the SafetyEvents (the server's history of up to 64 comes
 * first), every ServerStatus, and the ValveCommands, OperatorInputs and
 * Disturbances any client sends on the wire, a resend (the same seq again,
 * docs/topics.md "Confirmed delivery") once (pamhild's own recording has
 * the commands it applied and the inputs it accepted instead). Log time:
 * pamctl's CLOCK_MONOTONIC as it took the sample; publish time: the
 * sample's own stamp (t_mono_ns, source_time_ns), else the log time.
 */
#include <inttypes.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include <pamhil/client.h>

#include "pamctl_client.h"
#include "pamctl_verbs.h"
#include "pamhil_mcap.h"

/* the client's structs are the wire types field for field (the library
 * asserts each against the IDL): a subscription's sample is written as is */
_Static_assert(sizeof(struct pamhil_state) == sizeof(pamhil_PlantState), "PlantState");
_Static_assert(sizeof(struct pamhil_status) == sizeof(pamhil_ServerStatus), "ServerStatus");
_Static_assert(sizeof(struct pamhil_safety_event) == sizeof(pamhil_SafetyEvent), "SafetyEvent");
_Static_assert(sizeof(struct pamhil_valve_command) == sizeof(pamhil_ValveCommand), "ValveCommand");
_Static_assert(sizeof(struct pamhil_operator_input) == sizeof(pamhil_OperatorInput), "OperatorInput");
_Static_assert(sizeof(struct pamhil_disturbance) == sizeof(pamhil_Disturbance), "Disturbance");
_Static_assert((int)PAMHIL_CLIENT_TOPIC_PLANT_STATE == (int)PAMHIL_TOPIC_PLANT_STATE &&
		       (int)PAMHIL_CLIENT_TOPIC_DISTURBANCE == (int)PAMHIL_TOPIC_DISTURBANCE &&
		       (int)PAMHIL_CLIENT_TOPIC_SERVER_STATUS == (int)PAMHIL_TOPIC_SERVER_STATUS,
	       "the client's topics are pamhil_topics.h's");

#define RECENT_SEQS 8 /* per input channel: a resend follows its first send closely */

struct mcap_record {
	pthread_mutex_t lock; /* the session's listener writes, the verb ticks */
	struct pamhil_mcap *m;
	bool failed;
	bool done; /* --for is over: what comes later is not recorded */
	uint64_t rows, first, last; /* PlantStates: the periods they cover */
	uint64_t recent[PAMHIL_MCAP_CHANNELS][RECENT_SEQS]; /* inputs: the seqs written last */
	unsigned recent_next[PAMHIL_MCAP_CHANNELS];
};

/* A client's input with a seq recorded just before: its resend. */
static bool resent(struct mcap_record *r, enum pamhil_mcap_channel ch, uint64_t seq)
{
	for (unsigned i = 0; i < RECENT_SEQS; i++)
		if (r->recent[ch][i] == seq && seq != 0)
			return true;
	r->recent[ch][r->recent_next[ch]] = seq;
	r->recent_next[ch] = (r->recent_next[ch] + 1) % RECENT_SEQS;
	return false;
}

static enum pamhil_mcap_channel channel_of(enum pamhil_topic_id id)
{
	switch (id) {
	case PAMHIL_TOPIC_PLANT_STATE: return PAMHIL_MCAP_PLANT_STATE;
	case PAMHIL_TOPIC_VALVE_COMMAND: return PAMHIL_MCAP_VALVE_COMMAND;
	case PAMHIL_TOPIC_OPERATOR_INPUT: return PAMHIL_MCAP_OPERATOR_INPUT;
	case PAMHIL_TOPIC_DISTURBANCE: return PAMHIL_MCAP_DISTURBANCE;
	case PAMHIL_TOPIC_SAFETY_EVENT: return PAMHIL_MCAP_SAFETY_EVENT;
	case PAMHIL_TOPIC_SERVER_STATUS: return PAMHIL_MCAP_SERVER_STATUS;
	default: return PAMHIL_MCAP_CHANNELS;
	}
}

/* the sample's own CLOCK_MONOTONIC stamp, 0 if it has none */
static int64_t own_stamp(enum pamhil_topic_id id, const void *sample)
{
	switch (id) {
	case PAMHIL_TOPIC_PLANT_STATE: return ((const pamhil_PlantState *)sample)->t_mono_ns;
	case PAMHIL_TOPIC_SAFETY_EVENT: return ((const pamhil_SafetyEvent *)sample)->t_mono_ns;
	case PAMHIL_TOPIC_VALVE_COMMAND: return ((const pamhil_ValveCommand *)sample)->source_time_ns;
	case PAMHIL_TOPIC_OPERATOR_INPUT: return ((const pamhil_OperatorInput *)sample)->source_time_ns;
	case PAMHIL_TOPIC_DISTURBANCE: return ((const pamhil_Disturbance *)sample)->source_time_ns;
	default: return 0;
	}
}

static void on_sample_locked(struct mcap_record *r, enum pamhil_topic_id id, const void *sample)
{
	enum pamhil_mcap_channel ch = channel_of(id);
	if (r->failed || r->done || ch == PAMHIL_MCAP_CHANNELS)
		return;
	if (id == PAMHIL_TOPIC_PLANT_STATE) {
		uint64_t seq = ((const pamhil_PlantState *)sample)->seq;
		if (r->rows > 0 && seq <= r->last)
			return; /* a duplicate or an older period */
		if (r->rows == 0)
			r->first = seq;
		r->last = seq;
		r->rows++;
	} else if (id == PAMHIL_TOPIC_VALVE_COMMAND || id == PAMHIL_TOPIC_OPERATOR_INPUT ||
		   id == PAMHIL_TOPIC_DISTURBANCE) {
		uint64_t seq;
		/* every input type starts rig_id, seq */
		memcpy(&seq, (const char *)sample + offsetof(pamhil_ValveCommand, seq), sizeof seq);
		_Static_assert(offsetof(pamhil_ValveCommand, seq) == offsetof(pamhil_OperatorInput, seq) &&
				       offsetof(pamhil_ValveCommand, seq) == offsetof(pamhil_Disturbance, seq),
			       "inputs start rig_id, seq");
		if (resent(r, ch, seq))
			return;
	}
	int64_t log = pamhil_monotonic_ns(), own = own_stamp(id, sample);
	if (pamhil_mcap_write(r->m, ch, sample, log, own > 0 ? own : log) != 0) {
		fprintf(stderr, "pamctl: record: %s\n", pamhil_mcap_error(r->m));
		r->failed = true;
	}
}

/* every sample of the rig, on the session's listener thread */
static void on_sample(void *arg, enum pamhil_client_topic topic, const void *sample)
{
	struct mcap_record *r = arg;
	pthread_mutex_lock(&r->lock);
	on_sample_locked(r, (enum pamhil_topic_id)topic, sample);
	pthread_mutex_unlock(&r->lock);
}

/* ServerStatus first: its reader is the session's own (read since the
 * open, before discovery can bring a sample) */
static int subscribe_all(struct pamhil_client *c, struct mcap_record *r)
{
	static const enum pamhil_client_topic topics[] = {
		PAMHIL_CLIENT_TOPIC_SERVER_STATUS,  PAMHIL_CLIENT_TOPIC_PLANT_STATE,
		PAMHIL_CLIENT_TOPIC_SAFETY_EVENT,   PAMHIL_CLIENT_TOPIC_VALVE_COMMAND,
		PAMHIL_CLIENT_TOPIC_OPERATOR_INPUT, PAMHIL_CLIENT_TOPIC_DISTURBANCE,
	};
	for (size_t i = 0; i < sizeof topics / sizeof topics[0]; i++)
		if (pamhil_client_subscribe(c, topics[i], on_sample, r) != 0) {
			pamctl_client_fail(c, "record");
			return PAMCTL_EXIT_NO_SERVER;
		}
	return PAMCTL_EXIT_OK;
}

static int record_loop(struct mcap_record *r, int64_t end)
{
	pthread_mutex_lock(&r->lock);
	while (!pamctl_interrupted && !r->failed) {
		int64_t now = pamhil_monotonic_ns();
		if (now >= end)
			break;
		pthread_mutex_unlock(&r->lock);
		struct timespec ts = {0, (long)(end - now < DDS_MSECS(50) ? end - now : DDS_MSECS(50))};
		nanosleep(&ts, NULL); /* the listener writes the samples */
		pthread_mutex_lock(&r->lock);
		if (pamhil_mcap_tick(r->m, pamhil_monotonic_ns()) != 0) {
			fprintf(stderr, "pamctl: record: %s\n", pamhil_mcap_error(r->m));
			r->failed = true;
		}
	}
	bool failed = r->failed;
	r->done = true;
	pthread_mutex_unlock(&r->lock);
	return failed ? PAMCTL_EXIT_USAGE : PAMCTL_EXIT_OK;
}

static void report(const struct mcap_record *r, const char *path)
{
	uint64_t covered = r->last - r->first + 1;
	printf("recorded %" PRIu64 " PlantStates into %s: periods %" PRIu64 "..%" PRIu64 ", %" PRIu64
	       " covered, %" PRIu64 " missing (%.3f %%); %" PRIu64 " ValveCommand, %" PRIu64
	       " OperatorInput, %" PRIu64 " Disturbance, %" PRIu64 " SafetyEvent, %" PRIu64
	       " ServerStatus messages\n",
	       r->rows, path, r->first, r->last, covered, covered - r->rows,
	       100.0 * (double)(covered - r->rows) / (double)covered,
	       pamhil_mcap_count(r->m, PAMHIL_MCAP_VALVE_COMMAND),
	       pamhil_mcap_count(r->m, PAMHIL_MCAP_OPERATOR_INPUT),
	       pamhil_mcap_count(r->m, PAMHIL_MCAP_DISTURBANCE),
	       pamhil_mcap_count(r->m, PAMHIL_MCAP_SAFETY_EVENT),
	       pamhil_mcap_count(r->m, PAMHIL_MCAP_SERVER_STATUS));
}

static const char *const metadata[] = {"writer", "pamctl", "log_time",
				       "pamctl CLOCK_MONOTONIC ns as the sample was taken", NULL};

int pamctl_record_mcap(const struct pamctl_opts *opt, const char *path, double for_s)
{
	static const struct pamhil_mcap_options o = {
		.library = "pamctl (libpammcap)",
		.source = {
			[PAMHIL_MCAP_PLANT_STATE] = "pamctl: every PlantState received",
			[PAMHIL_MCAP_VALVE_COMMAND] = "pamctl: every ValveCommand on the wire (sent, not necessarily applied)",
			[PAMHIL_MCAP_OPERATOR_INPUT] = "pamctl: every OperatorInput on the wire",
			[PAMHIL_MCAP_DISTURBANCE] = "pamctl: every Disturbance on the wire",
			[PAMHIL_MCAP_SAFETY_EVENT] = "pamctl: the SafetyEvents received (history first)",
			[PAMHIL_MCAP_SERVER_STATUS] = "pamctl: every ServerStatus received",
		},
		.metadata = metadata,
	};
	char msg[600];
	struct mcap_record r = {0};
	r.m = pamhil_mcap_open(path, &o, msg, sizeof msg);
	if (r.m == NULL) {
		char line[700];
		snprintf(line, sizeof line, "record: cannot write %s", msg);
		return pamctl_usage_error(line);
	}
	pthread_mutex_init(&r.lock, NULL);
	struct pamhil_client *c = pamctl_client_open_readers(opt, PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_SERVER_STATUS));
	int rc = c == NULL ? PAMCTL_EXIT_NO_SERVER : subscribe_all(c, &r);
	if (rc == PAMCTL_EXIT_OK)
		rc = pamctl_client_wait_server(c, opt, NULL);
	if (c != NULL) {
		if (rc == PAMCTL_EXIT_OK) {
			pamctl_catch_signals();
			int64_t start = pamhil_monotonic_ns();
			rc = record_loop(&r, start + (int64_t)(for_s * 1e9));
			if (r.rows == 0 && rc == PAMCTL_EXIT_OK) {
				fprintf(stderr, "pamctl: record: no PlantState received from pamhild rig %u in %.1f s\n",
					opt->rig_id, (double)(pamhil_monotonic_ns() - start) * 1e-9);
				rc = PAMCTL_EXIT_NO_SERVER;
			} else if (r.rows > 0) {
				report(&r, path);
			}
		}
		pamhil_client_close(c); /* its listener has written its last */
	}
	pthread_mutex_destroy(&r.lock);
	if (pamhil_mcap_close(r.m, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamctl: record: writing '%s' failed: %s\n", path, msg);
		if (rc == PAMCTL_EXIT_OK)
			rc = PAMCTL_EXIT_USAGE;
	}
	return rc;
}
