/* pamctl_session.c - pamctl's DDS participant, discovery, one-shot writes
 * and the samples received for our rig (pamctl_session.h).
 *
 * Readers and writers get their QoS from pamhil_topic_qos() so they match
 * the server. The one deviation: our PlantState reader keeps a deeper
 * KEEP_LAST history (PAMCTL_PLANT_STATE_DEPTH) so that `record` and the
 * scenarios see every period even when pamctl is scheduled late; history
 * depth is not a requested/offered QoS, so matching is unaffected.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pamctl_client.h"
#include "pamctl_session.h"
#include "pamhil_security.h"

static size_t max_sample_size(void)
{
	size_t n = sizeof(pamhil_PlantState);
	const size_t others[] = {sizeof(pamhil_ServerStatus), sizeof(pamhil_SafetyEvent),
				 sizeof(pamhil_StepReply), sizeof(pamhil_ValveCommand),
				 sizeof(pamhil_OperatorInput), sizeof(pamhil_Disturbance),
				 sizeof(pamhil_StepRequest), sizeof(pamhil_ServerCommand)};
	for (size_t i = 0; i < sizeof others / sizeof others[0]; i++)
		if (others[i] > n)
			n = others[i];
	return n;
}

int64_t pamctl_session_timeout_ns(const struct pamctl_session *s)
{
	return (int64_t)(s->opt.timeout_s * 1e9);
}

int pamctl_session_open(struct pamctl_session *s, const struct pamctl_opts *opt)
{
	memset(s, 0, sizeof *s);
	s->opt = *opt;
	s->states = calloc(PAMCTL_STATE_QUEUE, sizeof *s->states);
	s->take_buffer = calloc(PAMCTL_TAKE_BATCH, max_sample_size());
	if (s->states == NULL || s->take_buffer == NULL) {
		fprintf(stderr, "pamctl: out of memory\n");
		goto out_free_buffers;
	}
	char msg[PAMHIL_SECURITY_MSG_MAX];
	s->participant = pamhil_participant_create((dds_domainid_t)opt->domain, opt->security, msg, sizeof msg);
	if (s->participant < 0) {
		fprintf(stderr, "pamctl: %s\n", msg);
		goto out_free_buffers;
	}
	dds_return_t rc = pamhil_topics_create(s->participant, &s->topics);
	if (rc < 0) {
		fprintf(stderr, "pamctl: cannot create the pamhil topics: %s\n", dds_strretcode(rc));
		goto out_delete_participant;
	}
	s->waitset = dds_create_waitset(s->participant);
	if (s->waitset < 0) {
		fprintf(stderr, "pamctl: cannot create a waitset: %s\n", dds_strretcode(s->waitset));
		goto out_delete_participant;
	}
	struct timespec now;
	clock_gettime(CLOCK_REALTIME, &now);
	s->next_seq = (uint64_t)now.tv_sec * 1000000000u + (uint64_t)now.tv_nsec;
	s->next_valve_seq = s->next_seq;
	s->discovery_deadline_ns = pamhil_monotonic_ns() + pamctl_session_timeout_ns(s);
	return PAMCTL_EXIT_OK;

out_delete_participant:
	dds_delete(s->participant);
	s->participant = 0;
out_free_buffers:
	free(s->take_buffer);
	free(s->states);
	s->take_buffer = NULL;
	s->states = NULL;
	return PAMCTL_EXIT_NO_SERVER;
}

void pamctl_session_close(struct pamctl_session *s)
{
	if (s->participant > 0)
		dds_delete(s->participant); /* deletes every child entity */
	s->participant = 0;
	free(s->take_buffer);
	free(s->states);
	s->take_buffer = NULL;
	s->states = NULL;
}

uint64_t pamctl_session_next_seq(struct pamctl_session *s)
{
	return s->next_seq++;
}

uint64_t pamctl_session_next_valve_seq(struct pamctl_session *s)
{
	return s->next_valve_seq++;
}

dds_entity_t pamctl_session_writer_try(struct pamctl_session *s, enum pamhil_topic_id id)
{
	if (s->writer[id] > 0)
		return s->writer[id];
	dds_duration_t deadline =
		id == PAMHIL_TOPIC_VALVE_COMMAND ? PAMHIL_CLIENT_DEADLINE : DDS_INFINITY;
	dds_entity_t wr = pamhil_create_writer(s->participant, &s->topics, id, deadline);
	if (wr > 0)
		s->writer[id] = wr;
	return wr;
}

dds_entity_t pamctl_session_writer(struct pamctl_session *s, enum pamhil_topic_id id)
{
	dds_entity_t wr = pamctl_session_writer_try(s, id);
	if (wr == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
		fprintf(stderr, "pamctl: the permissions of %s do not allow writing %s (DDS Security)\n",
			s->opt.security, pamhil_topic_name(id));
	else if (wr < 0)
		fprintf(stderr, "pamctl: cannot create a writer for %s: %s\n", pamhil_topic_name(id),
			dds_strretcode(wr));
	return wr;
}

dds_entity_t pamctl_session_reader(struct pamctl_session *s, enum pamhil_topic_id id)
{
	if (s->reader[id] > 0)
		return s->reader[id];
	dds_qos_t *qos = pamhil_topic_qos(id, DDS_INFINITY);
	if (qos == NULL)
		return DDS_RETCODE_OUT_OF_RESOURCES;
	if (id == PAMHIL_TOPIC_PLANT_STATE || id == PAMHIL_TOPIC_VALVE_COMMAND ||
	    id == PAMHIL_TOPIC_OPERATOR_INPUT)
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, PAMCTL_PLANT_STATE_DEPTH);
	dds_entity_t rd = dds_create_reader(s->participant, s->topics.topic[id], qos, NULL);
	dds_delete_qos(qos);
	if (rd < 0) {
		fprintf(stderr, "pamctl: cannot create a reader for %s: %s\n", pamhil_topic_name(id),
			dds_strretcode(rd));
		return rd;
	}
	dds_entity_t cond = dds_create_readcondition(rd, DDS_ANY_STATE);
	dds_return_t rc = cond < 0 ? cond : dds_waitset_attach(s->waitset, cond, rd);
	if (rc < 0) {
		fprintf(stderr, "pamctl: cannot wait on %s: %s\n", pamhil_topic_name(id),
			dds_strretcode(rc));
		dds_delete(rd);
		return rc;
	}
	s->reader[id] = rd;
	return rd;
}

static void queue_state(struct pamctl_session *s, const pamhil_PlantState *st)
{
	s->states_received++;
	if (s->state_count == PAMCTL_STATE_QUEUE) { /* drop the oldest */
		s->state_head = (s->state_head + 1) % PAMCTL_STATE_QUEUE;
		s->state_count--;
		s->states_overflowed++;
	}
	s->states[(s->state_head + s->state_count) % PAMCTL_STATE_QUEUE] = *st;
	s->state_count++;
}

static void queue_reply(struct pamctl_session *s, const pamhil_StepReply *r)
{
	if (s->reply_count == PAMCTL_REPLY_QUEUE) {
		memmove(&s->replies[0], &s->replies[1], (PAMCTL_REPLY_QUEUE - 1) * sizeof s->replies[0]);
		s->reply_count--;
	}
	s->replies[s->reply_count++] = *r;
}

/* rig_id is the first member of every pamhil type */
static uint32_t sample_rig(const void *sample)
{
	uint32_t rig;
	memcpy(&rig, sample, sizeof rig);
	return rig;
}

static int drain_reader(struct pamctl_session *s, enum pamhil_topic_id id, size_t size)
{
	void *ptrs[PAMCTL_TAKE_BATCH];
	dds_sample_info_t infos[PAMCTL_TAKE_BATCH];
	int taken = 0;
	for (size_t i = 0; i < PAMCTL_TAKE_BATCH; i++)
		ptrs[i] = (char *)s->take_buffer + i * size;
	for (;;) {
		dds_return_t n = dds_take(s->reader[id], ptrs, infos, PAMCTL_TAKE_BATCH,
					  PAMCTL_TAKE_BATCH);
		if (n < 0)
			return n;
		for (dds_return_t i = 0; i < n; i++) {
			if (!infos[i].valid_data)
				continue;
			if (sample_rig(ptrs[i]) != s->opt.rig_id) {
				s->foreign_samples++;
				continue;
			}
			taken++;
			if (s->on_sample != NULL)
				s->on_sample(s->on_sample_arg, id, ptrs[i]);
			switch (id) {
			case PAMHIL_TOPIC_PLANT_STATE:
				queue_state(s, ptrs[i]);
				break;
			case PAMHIL_TOPIC_SERVER_STATUS:
				s->status = *(const pamhil_ServerStatus *)ptrs[i];
				s->have_status = true;
				s->statuses_received++;
				break;
			case PAMHIL_TOPIC_SAFETY_EVENT:
				s->events[s->events_received % PAMCTL_EVENT_RING] =
					*(const pamhil_SafetyEvent *)ptrs[i];
				s->events_received++;
				break;
			case PAMHIL_TOPIC_STEP_REPLY:
				queue_reply(s, ptrs[i]);
				break;
			default:
				break;
			}
		}
		if (n < PAMCTL_TAKE_BATCH)
			return taken;
	}
}

int pamctl_session_poll(struct pamctl_session *s, int64_t timeout_ns)
{
	static const struct {
		enum pamhil_topic_id id;
		size_t size;
	} readable[] = {
		{PAMHIL_TOPIC_PLANT_STATE, sizeof(pamhil_PlantState)},
		{PAMHIL_TOPIC_SERVER_STATUS, sizeof(pamhil_ServerStatus)},
		{PAMHIL_TOPIC_SAFETY_EVENT, sizeof(pamhil_SafetyEvent)},
		{PAMHIL_TOPIC_STEP_REPLY, sizeof(pamhil_StepReply)},
		{PAMHIL_TOPIC_VALVE_COMMAND, sizeof(pamhil_ValveCommand)},
		{PAMHIL_TOPIC_OPERATOR_INPUT, sizeof(pamhil_OperatorInput)},
		{PAMHIL_TOPIC_DISTURBANCE, sizeof(pamhil_Disturbance)},
	};
	if (timeout_ns < 0)
		timeout_ns = 0;
	dds_return_t rc = dds_waitset_wait(s->waitset, NULL, 0, timeout_ns);
	if (rc < 0)
		return rc;
	int total = 0;
	for (size_t i = 0; i < sizeof readable / sizeof readable[0]; i++) {
		if (s->reader[readable[i].id] <= 0)
			continue;
		int n = drain_reader(s, readable[i].id, readable[i].size);
		if (n < 0)
			return n;
		total += n;
	}
	return total;
}

static void print_no_server(const struct pamctl_session *s, const char *what)
{
	pamctl_print_no_server(&s->opt, what);
}

int pamctl_session_wait_server(struct pamctl_session *s)
{
	if (pamctl_session_reader(s, PAMHIL_TOPIC_SERVER_STATUS) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	/* TRANSIENT_LOCAL: the newest status, or the next one (10 Hz) */
	if (pamctl_session_wait_history(s, PAMHIL_TOPIC_SERVER_STATUS) != PAMCTL_EXIT_OK)
		return PAMCTL_EXIT_NO_SERVER;
	while (!s->have_status) {
		int64_t left = s->discovery_deadline_ns - pamhil_monotonic_ns();
		if (left <= 0) {
			print_no_server(s, "no ServerStatus received");
			return PAMCTL_EXIT_NO_SERVER;
		}
		int rc = pamctl_session_poll(s, left);
		if (rc < 0) {
			fprintf(stderr, "pamctl: DDS error while waiting for the server: %s\n",
				dds_strretcode(rc));
			return PAMCTL_EXIT_NO_SERVER;
		}
	}
	return PAMCTL_EXIT_OK;
}

int pamctl_session_wait_history(struct pamctl_session *s, enum pamhil_topic_id id)
{
	if (s->reader[id] <= 0)
		return PAMCTL_EXIT_OK;
	int64_t left = s->discovery_deadline_ns - pamhil_monotonic_ns();
	dds_return_t rc = dds_reader_wait_for_historical_data(s->reader[id], left > 0 ? left : 0);
	if (rc == DDS_RETCODE_OK)
		return PAMCTL_EXIT_OK;
	if (rc == DDS_RETCODE_TIMEOUT)
		print_no_server(s, "the history of a TRANSIENT_LOCAL topic did not arrive");
	else
		fprintf(stderr, "pamctl: waiting for the history of %s failed: %s\n",
			pamhil_topic_name(id), dds_strretcode(rc));
	return PAMCTL_EXIT_NO_SERVER;
}

bool pamctl_session_events_complete(const struct pamctl_session *s)
{
	return pamctl_events_agree(s->have_status ? &s->status : NULL, pamctl_session_last_event(s));
}

int pamctl_session_wait_matched(struct pamctl_session *s, enum pamhil_topic_id id)
{
	dds_entity_t wr = pamctl_session_writer(s, id);
	if (wr < 0)
		return PAMCTL_EXIT_NO_SERVER;
	for (;;) {
		dds_publication_matched_status_t st;
		dds_return_t rc = dds_get_publication_matched_status(wr, &st);
		if (rc < 0) {
			fprintf(stderr, "pamctl: cannot read the match status of %s: %s\n",
				pamhil_topic_name(id), dds_strretcode(rc));
			return PAMCTL_EXIT_NO_SERVER;
		}
		if (st.current_count > 0)
			return PAMCTL_EXIT_OK;
		if (pamhil_monotonic_ns() >= s->discovery_deadline_ns) {
			char what[96];
			snprintf(what, sizeof what, "no reader of %s matched", pamhil_topic_name(id));
			print_no_server(s, what);
			return PAMCTL_EXIT_NO_SERVER;
		}
		/* keep taking what arrives meanwhile; 5 ms steps: discovery is slower */
		if (pamctl_session_poll(s, DDS_MSECS(5)) < 0)
			dds_sleepfor(DDS_MSECS(5));
	}
}

int pamctl_session_write(struct pamctl_session *s, enum pamhil_topic_id id, const void *sample)
{
	dds_entity_t wr = pamctl_session_writer(s, id);
	if (wr < 0)
		return wr;
	dds_return_t rc = dds_write(wr, sample);
	if (rc < 0)
		fprintf(stderr, "pamctl: writing %s failed: %s\n", pamhil_topic_name(id),
			dds_strretcode(rc));
	return rc;
}

int pamctl_session_wait_acks(struct pamctl_session *s, enum pamhil_topic_id id)
{
	if (s->writer[id] <= 0)
		return PAMCTL_EXIT_OK;
	dds_return_t rc = dds_wait_for_acks(s->writer[id], pamctl_session_timeout_ns(s));
	if (rc == DDS_RETCODE_OK)
		return PAMCTL_EXIT_OK;
	if (rc == DDS_RETCODE_TIMEOUT)
		fprintf(stderr, "pamctl: pamhild (rig %u, domain %u) did not acknowledge %s within %.1f s\n",
			s->opt.rig_id, s->opt.domain, pamhil_topic_name(id), s->opt.timeout_s);
	else
		fprintf(stderr, "pamctl: waiting for acknowledgement of %s failed: %s\n",
			pamhil_topic_name(id), dds_strretcode(rc));
	return PAMCTL_EXIT_NO_SERVER;
}

int pamctl_session_send_once(struct pamctl_session *s, enum pamhil_topic_id id, const void *sample)
{
	int rc = pamctl_session_wait_server(s);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	rc = pamctl_session_wait_matched(s, id);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	if (pamctl_session_write(s, id, sample) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	return pamctl_session_wait_acks(s, id);
}

bool pamctl_session_pop_state(struct pamctl_session *s, pamhil_PlantState *out)
{
	if (s->state_count == 0)
		return false;
	*out = s->states[s->state_head];
	s->state_head = (s->state_head + 1) % PAMCTL_STATE_QUEUE;
	s->state_count--;
	return true;
}

bool pamctl_session_take_reply(struct pamctl_session *s, uint64_t seq, pamhil_StepReply *out)
{
	for (size_t i = 0; i < s->reply_count; i++) {
		if (s->replies[i].seq != seq)
			continue;
		*out = s->replies[i];
		memmove(&s->replies[i], &s->replies[i + 1],
			(s->reply_count - i - 1) * sizeof s->replies[0]);
		s->reply_count--;
		return true;
	}
	return false;
}

const pamhil_SafetyEvent *pamctl_session_event(const struct pamctl_session *s, size_t i)
{
	uint64_t held = s->events_received < PAMCTL_EVENT_RING ? s->events_received
							      : PAMCTL_EVENT_RING;
	if (i >= held)
		return NULL;
	return &s->events[(s->events_received - 1 - i) % PAMCTL_EVENT_RING];
}

const pamhil_SafetyEvent *pamctl_session_last_event(const struct pamctl_session *s)
{
	return pamctl_session_event(s, 0);
}
