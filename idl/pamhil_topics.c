/* pamhil_topics.c - topic names, type descriptors and QoS of the pamhil
 * topics (see pamhil_topics.h). Commands are reliable so none is lost;
 * PlantState is best effort KEEP_LAST 1 because a late state is worthless;
 * SafetyEvent and ServerStatus are TRANSIENT_LOCAL so a client that joins
 * late still sees the last trip and the current status; Reference is
 * reliable KEEP_LAST 8 (volatile: a set point is the plant time's, not a
 * late joiner's).
 */
#include <time.h>

#include "pamhil_topics.h"

static const struct {
	const char *name;
	const dds_topic_descriptor_t *desc;
} topic_table[PAMHIL_TOPIC_COUNT] = {
	[PAMHIL_TOPIC_VALVE_COMMAND] = {"pamhil_ValveCommand", &pamhil_ValveCommand_desc},
	[PAMHIL_TOPIC_OPERATOR_INPUT] = {"pamhil_OperatorInput", &pamhil_OperatorInput_desc},
	[PAMHIL_TOPIC_DISTURBANCE] = {"pamhil_Disturbance", &pamhil_Disturbance_desc},
	[PAMHIL_TOPIC_PLANT_STATE] = {"pamhil_PlantState", &pamhil_PlantState_desc},
	[PAMHIL_TOPIC_SAFETY_EVENT] = {"pamhil_SafetyEvent", &pamhil_SafetyEvent_desc},
	[PAMHIL_TOPIC_SERVER_STATUS] = {"pamhil_ServerStatus", &pamhil_ServerStatus_desc},
	[PAMHIL_TOPIC_STEP_REQUEST] = {"pamhil_StepRequest", &pamhil_StepRequest_desc},
	[PAMHIL_TOPIC_STEP_REPLY] = {"pamhil_StepReply", &pamhil_StepReply_desc},
	[PAMHIL_TOPIC_SERVER_COMMAND] = {"pamhil_ServerCommand", &pamhil_ServerCommand_desc},
	[PAMHIL_TOPIC_REFERENCE] = {"pamhil_Reference", &pamhil_Reference_desc},
};

const char *pamhil_topic_name(enum pamhil_topic_id id)
{
	return (unsigned)id < PAMHIL_TOPIC_COUNT ? topic_table[id].name : NULL;
}

const dds_topic_descriptor_t *pamhil_topic_descriptor(enum pamhil_topic_id id)
{
	return (unsigned)id < PAMHIL_TOPIC_COUNT ? topic_table[id].desc : NULL;
}

dds_qos_t *pamhil_topic_qos(enum pamhil_topic_id id, dds_duration_t deadline)
{
	dds_qos_t *qos = dds_create_qos();
	if (qos == NULL)
		return NULL;
	switch (id) {
	case PAMHIL_TOPIC_VALVE_COMMAND:
		dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
		dds_qset_deadline(qos, deadline);
		break;
	case PAMHIL_TOPIC_OPERATOR_INPUT:
		dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
		break;
	case PAMHIL_TOPIC_PLANT_STATE:
		dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
		break;
	case PAMHIL_TOPIC_SAFETY_EVENT:
		dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
		dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, PAMHIL_SAFETY_EVENT_DEPTH);
		/* what a late joiner gets is the durability service's history
		 * (default KEEP_LAST 1), not the writer's: keep the same depth */
		dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, PAMHIL_SAFETY_EVENT_DEPTH,
					    DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
					    DDS_LENGTH_UNLIMITED);
		break;
	case PAMHIL_TOPIC_SERVER_STATUS:
		dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
		dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
		break;
	case PAMHIL_TOPIC_REFERENCE:
		/* every sample holds from its own plant time: a reader that falls
		 * a few behind still gets them, a slow one the newest */
		dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, PAMHIL_REFERENCE_DEPTH);
		break;
	case PAMHIL_TOPIC_DISTURBANCE:
	case PAMHIL_TOPIC_STEP_REQUEST:
	case PAMHIL_TOPIC_STEP_REPLY:
	case PAMHIL_TOPIC_SERVER_COMMAND:
		/* every request counts: nothing may be overwritten */
		dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
		dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
		break;
	default:
		dds_delete_qos(qos);
		return NULL;
	}
	return qos;
}

dds_return_t pamhil_topics_create(dds_entity_t participant, struct pamhil_topics *out)
{
	for (int i = 0; i < PAMHIL_TOPIC_COUNT; i++) {
		dds_qos_t *qos = pamhil_topic_qos((enum pamhil_topic_id)i, DDS_INFINITY);
		if (qos == NULL)
			return DDS_RETCODE_OUT_OF_RESOURCES;
		/* topic QoS carries no deadline: readers and writers set their own */
		out->topic[i] = dds_create_topic(participant, topic_table[i].desc,
						 topic_table[i].name, qos, NULL);
		dds_delete_qos(qos);
		/* DDS Security: a topic the permissions neither publish nor
		 * subscribe stays refused; its readers and writers are refused too */
		if (out->topic[i] < 0 && out->topic[i] != DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
			return out->topic[i];
	}
	return DDS_RETCODE_OK;
}

dds_entity_t pamhil_create_reader(dds_entity_t participant, const struct pamhil_topics *t,
				  enum pamhil_topic_id id, dds_duration_t deadline)
{
	if (t->topic[id] < 0)
		return t->topic[id];
	dds_qos_t *qos = pamhil_topic_qos(id, deadline);
	if (qos == NULL)
		return DDS_RETCODE_BAD_PARAMETER;
	/* A reader's history is its own business (not matched against the
	 * writer's): commands keep a few samples so that two written between
	 * two takes both reach the server's validation and seq check instead
	 * of the newer silently replacing the older (lockstep applies exactly
	 * the commands a step names). */
	if (id == PAMHIL_TOPIC_VALVE_COMMAND || id == PAMHIL_TOPIC_OPERATOR_INPUT)
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, PAMHIL_COMMAND_READER_DEPTH);
	dds_entity_t rd = dds_create_reader(participant, t->topic[id], qos, NULL);
	dds_delete_qos(qos);
	return rd;
}

dds_entity_t pamhil_create_writer(dds_entity_t participant, const struct pamhil_topics *t,
				  enum pamhil_topic_id id, dds_duration_t deadline)
{
	if (t->topic[id] < 0)
		return t->topic[id];
	dds_qos_t *qos = pamhil_topic_qos(id, deadline);
	if (qos == NULL)
		return DDS_RETCODE_BAD_PARAMETER;
	dds_entity_t wr = dds_create_writer(participant, t->topic[id], qos, NULL);
	dds_delete_qos(qos);
	return wr;
}

int64_t pamhil_monotonic_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}
