/* pamhil_topics.h - the DDS topics of idl/pamhil.idl with their QoS, shared
 * by pamhild, pamctl and the example controllers so that every party creates
 * them the same way (a QoS mismatch would silently keep them apart).
 * docs/topics.md documents the QoS chosen here.
 */
#ifndef PAMHIL_TOPICS_H
#define PAMHIL_TOPICS_H

#include <dds/dds.h>
#include <stdbool.h>

#include "pamhil.h"
#include "pamhil_types.h" /* pamhil_reject_name() and the other names */

enum pamhil_topic_id {
	PAMHIL_TOPIC_VALVE_COMMAND = 0,
	PAMHIL_TOPIC_OPERATOR_INPUT,
	PAMHIL_TOPIC_DISTURBANCE,
	PAMHIL_TOPIC_PLANT_STATE,
	PAMHIL_TOPIC_SAFETY_EVENT,
	PAMHIL_TOPIC_SERVER_STATUS,
	PAMHIL_TOPIC_STEP_REQUEST,
	PAMHIL_TOPIC_STEP_REPLY,
	PAMHIL_TOPIC_SERVER_COMMAND,
	PAMHIL_TOPIC_REFERENCE,
	PAMHIL_TOPIC_COUNT
};

/* Deadline a controller offers on ValveCommand unless told otherwise. DDS
 * matches a writer only if its offered deadline <= the reader's requested
 * one; pamhild requests its watchdog timeout (>= 10 ms), so 10 ms always
 * matches. */
#define PAMHIL_CLIENT_DEADLINE DDS_MSECS(10)

/* Depths of the KEEP_LAST histories (docs/topics.md). */
#define PAMHIL_SAFETY_EVENT_DEPTH 64
#define PAMHIL_COMMAND_READER_DEPTH 64 /* ValveCommand / OperatorInput readers */
#define PAMHIL_REFERENCE_DEPTH 8

struct pamhil_topics {
	dds_entity_t topic[PAMHIL_TOPIC_COUNT];
};

const char *pamhil_topic_name(enum pamhil_topic_id id);
const dds_topic_descriptor_t *pamhil_topic_descriptor(enum pamhil_topic_id id);

/* QoS of one topic's readers and writers. deadline: for ValveCommand only
 * (the reader's requested / the writer's offered deadline; DDS_INFINITY for
 * none), ignored elsewhere. The caller dds_delete_qos()es the result. */
dds_qos_t *pamhil_topic_qos(enum pamhil_topic_id id, dds_duration_t deadline);

/* Create every topic on a participant. Negative DDS return code on failure.
 * A topic DDS Security does not allow this participant keeps
 * DDS_RETCODE_NOT_ALLOWED_BY_SECURITY as its entity, and so do its readers and
 * writers from the functions below. */
dds_return_t pamhil_topics_create(dds_entity_t participant, struct pamhil_topics *out);

dds_entity_t pamhil_create_reader(dds_entity_t participant, const struct pamhil_topics *t,
				  enum pamhil_topic_id id, dds_duration_t deadline);
dds_entity_t pamhil_create_writer(dds_entity_t participant, const struct pamhil_topics *t,
				  enum pamhil_topic_id id, dds_duration_t deadline);

/* Current CLOCK_MONOTONIC in ns (the clock of source_time_ns fields). */
int64_t pamhil_monotonic_ns(void);

#endif /* PAMHIL_TOPICS_H */
