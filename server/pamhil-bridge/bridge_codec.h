/* bridge_codec.h - the pamhil topics as JSON: the one description of the
 * IDL types (idl/pamhil_types.h) gives the message encoder and the JSON
 * Schema the bridge advertises (idl/pamhil_json.h: every double %.17g, a
 * non-finite one as null; enums as named values), and the decoder of what a
 * client may publish (ValveCommand, OperatorInput, Disturbance). Pure: no
 * DDS calls, no threads.
 */
#ifndef BRIDGE_CODEC_H
#define BRIDGE_CODEC_H

#include <stdbool.h>
#include <stddef.h>

#include "pamhil_json.h"
#include "pamhil_topics.h"

/* Longest JSON of one sample (idl/pamhil_json.h) */
#define BRIDGE_JSON_MAX PAMHIL_JSON_MESSAGE_MAX

/* "pamhil::PlantState": the schemaName of a topic's channel. */
const char *bridge_schema_name(enum pamhil_topic_id id);

/* The JSON Schema (draft 2020-12) of a topic's messages, as a string the
 * caller free()s; NULL when out of memory. */
char *bridge_json_schema(enum pamhil_topic_id id);

/* One sample of topic id as a JSON object into buf (cap bytes, >=
 * BRIDGE_JSON_MAX is always enough). Its length without the NUL, or 0 when
 * it did not fit. */
size_t bridge_encode(enum pamhil_topic_id id, const void *sample, char *buf, size_t cap);

/* May a client publish on this topic (with --allow-publish)? */
bool bridge_publishable(enum pamhil_topic_id id);

/* A client's JSON (len bytes, not NUL-terminated) as a sample of a
 * publishable topic: the fields the client may set (ValveCommand mode, u;
 * OperatorInput force_N; Disturbance kind, at_time_s, value, channel),
 * each type-checked; rig_id, seq and source_time_ns are the bridge's to
 * fill (a rig_id given must equal rig_id). Values are not range-checked:
 * pamhild validates them as any other sample. 0, or -1 with msg naming the
 * field and what it must be. */
int bridge_decode(enum pamhil_topic_id id, const char *json, size_t len, uint32_t rig_id,
		  void *sample, char *msg, size_t msglen);

/* The topic of a pamhil_* name ("pamhil_PlantState" or "PlantState"), or
 * -1. */
int bridge_topic_by_name(const char *name);

#endif /* BRIDGE_CODEC_H */
