/* bridge_dds.c - readers, writers and the taking thread (see bridge_dds.h).
 * The thread's only contact with the WebSocket side is the inbox push (a
 * mutex held for a pointer store) and the wake callback. */
#include "bridge_dds.h"

#include <stdio.h>
#include <time.h>
#include <string.h>

#include "bridge_codec.h"
#include "pamhil_security.h"

#define TAKE_BATCH 64

static bool rig_wanted(const struct bridge_dds *d, uint32_t rig)
{
	if (d->nrigs == 0)
		return true;
	for (size_t i = 0; i < d->nrigs; i++)
		if (d->rigs[i] == rig)
			return true;
	return false;
}

/* the plant time a sample carries, -1 for none */
static double sample_time_s(int topic, const void *s)
{
	switch (topic) {
	case PAMHIL_TOPIC_PLANT_STATE:
		return ((const pamhil_PlantState *)s)->t_sim_s;
	case PAMHIL_TOPIC_SAFETY_EVENT:
		return ((const pamhil_SafetyEvent *)s)->t_sim_s;
	case PAMHIL_TOPIC_SERVER_STATUS:
		return ((const pamhil_ServerStatus *)s)->t_sim_s;
	case PAMHIL_TOPIC_STEP_REPLY:
		return ((const pamhil_StepReply *)s)->t_sim_s;
	case PAMHIL_TOPIC_REFERENCE:
		return ((const pamhil_Reference *)s)->t_from_s;
	default:
		return -1.0;
	}
}

/* The sample as it came: the WebSocket side encodes it only for a channel
 * with subscribers, so a topic nobody watches costs a copy. */
static struct bridge_msg *make_msg(int topic, const void *s)
{
	size_t size = pamhil_topic_descriptor(topic)->m_size;
	struct bridge_msg *m = bridge_msg_new(BRIDGE_MSG_DATA, NULL, 0);
	if (m == NULL || size > sizeof m->sample) {
		bridge_msg_unref(m);
		return NULL;
	}
	m->topic = topic;
	m->rig_id = *(const uint32_t *)s; /* rig_id is every type's first field */
	double t = sample_time_s(topic, s);
	/* no time of its own: the WebSocket side stamps it with the rig's */
	m->stamp_ns = t >= 0 && t < 1.8e10 ? (uint64_t)(t * 1e9 + 0.5) : UINT64_MAX;
	m->has_sample = true;
	memcpy(&m->sample, s, size);
	if (topic == PAMHIL_TOPIC_PLANT_STATE)
		m->t_mono_ns = m->sample.state.t_mono_ns;
	return m;
}

/* Take everything a reader has; true if the inbox needs a wake-up. */
static bool drain(struct bridge_dds *d, int topic)
{
	bool wake = false;
	for (;;) {
		void *ptrs[TAKE_BATCH] = {NULL};
		dds_sample_info_t info[TAKE_BATCH];
		dds_return_t n = dds_take(d->reader[topic], ptrs, info, TAKE_BATCH, TAKE_BATCH);
		if (n <= 0)
			break;
		for (int i = 0; i < n; i++) {
			if (!info[i].valid_data)
				continue;
			atomic_fetch_add(&d->samples, 1);
			if (!rig_wanted(d, *(const uint32_t *)ptrs[i])) {
				atomic_fetch_add(&d->filtered, 1);
				continue;
			}
			struct bridge_msg *m = make_msg(topic, ptrs[i]);
			if (m == NULL) {
				atomic_fetch_add(&d->failed, 1);
				continue;
			}
			wake |= bridge_inbox_push(d->inbox, m);
		}
		dds_return_loan(d->reader[topic], ptrs, n);
		if (n < TAKE_BATCH)
			break;
	}
	return wake;
}

static void *take_thread(void *arg)
{
	struct bridge_dds *d = arg;
	for (;;) {
		dds_attach_t trig[PAMHIL_TOPIC_COUNT + 1];
		dds_return_t n = dds_waitset_wait(d->waitset, trig, PAMHIL_TOPIC_COUNT + 1, DDS_MSECS(500));
		bool stop = false;
		if (dds_read_guardcondition(d->stop_guard, &stop) == 0 && stop)
			break;
		if (n < 0)
			break;
		bool wake = false;
		for (int i = 0; i < n; i++)
			if (trig[i] < PAMHIL_TOPIC_COUNT)
				wake |= drain(d, (int)trig[i]);
		if (wake && d->wake != NULL)
			d->wake(d->wake_arg);
		if (d->coalesce_ns > 0) {
			struct timespec ts = {0, (long)d->coalesce_ns};
			nanosleep(&ts, NULL);
		}
	}
	return NULL;
}

static dds_entity_t make_reader(struct bridge_dds *d, int topic)
{
	dds_qos_t *qos = pamhil_topic_qos((enum pamhil_topic_id)topic, DDS_INFINITY);
	if (qos == NULL)
		return DDS_RETCODE_OUT_OF_RESOURCES;
	/* a reader's history is not matched against the writer's: keep enough
	 * states to cover a late take at 10 kHz, and the commands' few */
	if (topic == PAMHIL_TOPIC_PLANT_STATE)
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, BRIDGE_STATE_READER_DEPTH);
	else if (topic == PAMHIL_TOPIC_VALVE_COMMAND || topic == PAMHIL_TOPIC_OPERATOR_INPUT)
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, PAMHIL_COMMAND_READER_DEPTH);
	dds_entity_t rd = dds_create_reader(d->participant, d->topics.topic[topic], qos, NULL);
	dds_delete_qos(qos);
	return rd;
}

int bridge_dds_open(struct bridge_dds *d, uint32_t domain, const char *security, bool publish, const uint32_t *rigs,
		    size_t nrigs, char *msg, size_t msglen)
{
	memset(d, 0, sizeof *d);
	if (nrigs > BRIDGE_MAX_RIGS) {
		snprintf(msg, msglen, "--rig-id: at most %d rigs", BRIDGE_MAX_RIGS);
		return -1;
	}
	memcpy(d->rigs, rigs, nrigs * sizeof *rigs);
	d->nrigs = nrigs;
	d->participant = pamhil_participant_create(domain, security, msg, msglen);
	if (d->participant < 0)
		return -1;
	dds_return_t rc = pamhil_topics_create(d->participant, &d->topics);
	d->waitset = dds_create_waitset(d->participant);
	d->stop_guard = dds_create_guardcondition(d->participant);
	if (rc < 0 || d->waitset < 0 || d->stop_guard < 0) {
		snprintf(msg, msglen, "DDS topics: %s", dds_strretcode(rc < 0 ? rc : d->waitset));
		return -1;
	}
	dds_waitset_attach(d->waitset, d->stop_guard, PAMHIL_TOPIC_COUNT);
	for (int t = 0; t < PAMHIL_TOPIC_COUNT; t++) {
		d->reader[t] = make_reader(d, t);
		dds_entity_t cond = d->reader[t] < 0 ? d->reader[t]
						      : dds_create_readcondition(d->reader[t], DDS_ANY_STATE);
		if (cond < 0 || dds_waitset_attach(d->waitset, cond, t) < 0) {
			snprintf(msg, msglen, "DDS reader %s: %s", pamhil_topic_name(t), dds_strretcode(cond));
			return -1;
		}
	}
	for (int t = 0; t < PAMHIL_TOPIC_COUNT; t++) {
		bool want = t == PAMHIL_TOPIC_SERVER_COMMAND || (publish && bridge_publishable(t));
		if (!want)
			continue;
		/* created now, long before a client writes: a sample written before
		 * pamhild has discovered its writer would be lost (docs/topics.md) */
		d->writer[t] = pamhil_create_writer(d->participant, &d->topics, t,
						    t == PAMHIL_TOPIC_VALVE_COMMAND ? PAMHIL_CLIENT_DEADLINE
										   : DDS_INFINITY);
		if (d->writer[t] == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
			d->writer[t] = 0;
			continue;
		}
		if (d->writer[t] < 0) {
			snprintf(msg, msglen, "DDS writer %s: %s", pamhil_topic_name(t),
				 dds_strretcode(d->writer[t]));
			return -1;
		}
	}
	return 0;
}

int bridge_dds_start(struct bridge_dds *d, struct bridge_inbox *inbox, void (*wake)(void *arg),
		     void *arg)
{
	d->inbox = inbox;
	d->wake = wake;
	d->wake_arg = arg;
	if (pthread_create(&d->thread, NULL, take_thread, d) != 0)
		return -1;
	d->running = true;
	return 0;
}

void bridge_dds_close(struct bridge_dds *d)
{
	if (d->running) {
		dds_set_guardcondition(d->stop_guard, true);
		pthread_join(d->thread, NULL);
		d->running = false;
	}
	if (d->participant > 0)
		dds_delete(d->participant);
	d->participant = 0;
}

dds_return_t bridge_dds_write(struct bridge_dds *d, enum pamhil_topic_id id, const void *sample)
{
	if ((unsigned)id >= PAMHIL_TOPIC_COUNT || d->writer[id] <= 0)
		return DDS_RETCODE_PRECONDITION_NOT_MET;
	return dds_write(d->writer[id], sample);
}
