/* pamctl_session.h - one pamctl run's DDS side: the participant, the pamhil
 * topics, readers and writers created on demand through pamhil_topics.h (so
 * their QoS match the server's), discovery of the server, one-shot writes
 * that wait for acknowledgement, and the samples received for our rig
 * (newest ServerStatus, recent SafetyEvents, a queue of PlantStates and of
 * StepReplies).
 */
#ifndef PAMCTL_SESSION_H
#define PAMCTL_SESSION_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil_topics.h"

/* pamctl's exit codes (an interface: scripts test them). */
#define PAMCTL_EXIT_OK 0
#define PAMCTL_EXIT_NO_SERVER 1 /* no server, or it stopped answering (timeout) */
#define PAMCTL_EXIT_USAGE 2     /* bad command line */

struct pamctl_opts {
	uint32_t rig_id;
	uint32_t domain;
	double timeout_s; /* discovery and each wait for an answer */
	const char *security; /* DDS Security identity DIR/NAME, NULL: none */
};

#define PAMCTL_STATE_QUEUE 8192 /* PlantStates buffered between two pops */
#define PAMCTL_PLANT_STATE_DEPTH 1024 /* reader history: 1 s at 1 kHz (also ValveCommand, OperatorInput) */
#define PAMCTL_REPLY_QUEUE 64
#define PAMCTL_EVENT_RING 64
#define PAMCTL_TAKE_BATCH 64

struct pamctl_session {
	struct pamctl_opts opt;
	dds_entity_t participant;
	dds_entity_t waitset;
	struct pamhil_topics topics;
	dds_entity_t writer[PAMHIL_TOPIC_COUNT];
	dds_entity_t reader[PAMHIL_TOPIC_COUNT];
	int64_t discovery_deadline_ns; /* CLOCK_MONOTONIC: open + timeout */
	uint64_t next_seq;
	uint64_t next_valve_seq; /* ValveCommand: 1 apart, so that a gap is a superseded command */

	bool have_status;
	pamhil_ServerStatus status; /* newest */
	uint64_t statuses_received;

	pamhil_SafetyEvent events[PAMCTL_EVENT_RING]; /* the newest, oldest first */
	uint64_t events_received;

	pamhil_PlantState *states; /* ring of PAMCTL_STATE_QUEUE */
	size_t state_head, state_count;
	uint64_t states_received, states_overflowed;

	pamhil_StepReply replies[PAMCTL_REPLY_QUEUE];
	size_t reply_count;

	uint64_t foreign_samples; /* samples of other rigs, ignored */
	void *take_buffer;        /* PAMCTL_TAKE_BATCH samples of the largest type */

	/* if set: every sample of our rig taken, of any topic, as it is taken
	 * (record FILE.mcap) */
	void (*on_sample)(void *arg, enum pamhil_topic_id id, const void *sample);
	void *on_sample_arg;
};

/* Create the participant and topics. 0, or PAMCTL_EXIT_NO_SERVER after
 * printing one line (DDS could not start). */
int pamctl_session_open(struct pamctl_session *s, const struct pamctl_opts *opt);
void pamctl_session_close(struct pamctl_session *s);

/* The writer / reader of a topic, created on first use; < 0 on failure.
 * The ValveCommand writer offers PAMHIL_CLIENT_DEADLINE. */
dds_entity_t pamctl_session_writer(struct pamctl_session *s, enum pamhil_topic_id id);
/* the same without a message: DDS_RETCODE_NOT_ALLOWED_BY_SECURITY when the
 * identity's permissions do not allow the topic */
dds_entity_t pamctl_session_writer_try(struct pamctl_session *s, enum pamhil_topic_id id);
dds_entity_t pamctl_session_reader(struct pamctl_session *s, enum pamhil_topic_id id);

/* Next sequence number for any sample this run writes. Seeded from
 * CLOCK_REALTIME in ns so that a later pamctl run never writes a seq an
 * earlier one has used (the server rejects seqs that do not increase). */
uint64_t pamctl_session_next_seq(struct pamctl_session *s);
uint64_t pamctl_session_next_valve_seq(struct pamctl_session *s);

/* Wait up to timeout_ns for data on any subscribed reader, then take
 * everything into the session. Returns the number of samples taken for our
 * rig (0 on timeout), or a negative DDS code. */
int pamctl_session_poll(struct pamctl_session *s, int64_t timeout_ns);

/* Wait (until the discovery deadline) for a ServerStatus of our rig.
 * PAMCTL_EXIT_OK, or PAMCTL_EXIT_NO_SERVER after printing one line. */
int pamctl_session_wait_server(struct pamctl_session *s);
/* Wait (until the discovery deadline) for the history of a TRANSIENT_LOCAL
 * reader (created before): dds_reader_wait_for_historical_data. Cyclone
 * 0.10.2 returns at once for TRANSIENT_LOCAL, so callers also wait on a
 * condition of their own (pamctl_session_events_complete). PAMCTL_EXIT_OK,
 * or PAMCTL_EXIT_NO_SERVER (one line printed). */
int pamctl_session_wait_history(struct pamctl_session *s, enum pamhil_topic_id id);
/* pamctl_events_agree() on the newest ServerStatus and SafetyEvent received. */
bool pamctl_session_events_complete(const struct pamctl_session *s);
/* Wait (until the discovery deadline) until the writer of id matches a
 * reader. PAMCTL_EXIT_OK or PAMCTL_EXIT_NO_SERVER (one line printed). */
int pamctl_session_wait_matched(struct pamctl_session *s, enum pamhil_topic_id id);
/* Write one sample (rig_id and seq already set). 0 or a negative DDS code
 * (one line printed). */
int pamctl_session_write(struct pamctl_session *s, enum pamhil_topic_id id, const void *sample);
/* Wait up to the --timeout for every sample written on id to be acknowledged.
 * PAMCTL_EXIT_OK or PAMCTL_EXIT_NO_SERVER (one line printed). */
int pamctl_session_wait_acks(struct pamctl_session *s, enum pamhil_topic_id id);
/* wait_server + wait_matched + write + wait_acks: a one-shot command. */
int pamctl_session_send_once(struct pamctl_session *s, enum pamhil_topic_id id, const void *sample);

/* Oldest queued PlantState into *out; false if none. */
bool pamctl_session_pop_state(struct pamctl_session *s, pamhil_PlantState *out);
/* The StepReply with this seq, removed from the queue; false if not there. */
bool pamctl_session_take_reply(struct pamctl_session *s, uint64_t seq, pamhil_StepReply *out);
/* The newest SafetyEvent received (NULL if none). */
const pamhil_SafetyEvent *pamctl_session_last_event(const struct pamctl_session *s);
/* The i-th newest SafetyEvent, i in [0, min(events_received, ring)), else NULL. */
const pamhil_SafetyEvent *pamctl_session_event(const struct pamctl_session *s, size_t i);

/* Seconds of --timeout as a DDS duration. */
int64_t pamctl_session_timeout_ns(const struct pamctl_session *s);

#endif /* PAMCTL_SESSION_H */
