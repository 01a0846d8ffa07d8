/* bridge_codec.c - the pamhil topics as JSON for the bridge (see
 * bridge_codec.h): the encoder and the JSON Schema are idl/pamhil_json.c's,
 * over the one description of the types (idl/pamhil_types.h); the decoder
 * finds a client's fields in the same tables. What a client may set is the
 * bridge's policy, below. tests/unit/bridge checks that every field of
 * every type round-trips through jansson bit for bit.
 */
#include "bridge_codec.h"

#include <inttypes.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pamhil_json.h"

/* the fields a client may set when it publishes, and the one it must */
static const struct {
	enum pamhil_topic_id id;
	const char *settable[5];
	const char *required;
} publishable[] = {
	{PAMHIL_TOPIC_VALVE_COMMAND, {"mode", "u"}, "mode"},
	{PAMHIL_TOPIC_OPERATOR_INPUT, {"force_N"}, "force_N"},
	{PAMHIL_TOPIC_DISTURBANCE, {"kind", "at_time_s", "value", "channel"}, "kind"},
};
#define N_PUBLISHABLE (sizeof publishable / sizeof publishable[0])

static const struct pamhil_type *type_of(enum pamhil_topic_id id)
{
	return (unsigned)id < PAMHIL_TOPIC_COUNT ? pamhil_type_by_name(pamhil_topic_name(id)) : NULL;
}

const char *bridge_schema_name(enum pamhil_topic_id id)
{
	const struct pamhil_type *t = type_of(id);
	return t != NULL ? t->scoped_name : NULL;
}

static int publish_index(enum pamhil_topic_id id)
{
	for (unsigned i = 0; i < N_PUBLISHABLE; i++)
		if (publishable[i].id == id)
			return (int)i;
	return -1;
}

bool bridge_publishable(enum pamhil_topic_id id)
{
	return publish_index(id) >= 0;
}

int bridge_topic_by_name(const char *name)
{
	const struct pamhil_type *t = pamhil_type_by_name(name);
	for (int i = 0; t != NULL && i < PAMHIL_TOPIC_COUNT; i++)
		if (type_of((enum pamhil_topic_id)i) == t)
			return i;
	return -1;
}

size_t bridge_encode(enum pamhil_topic_id id, const void *sample, char *buf, size_t cap)
{
	const struct pamhil_type *t = type_of(id);
	if (t == NULL || cap == 0)
		return 0;
	return pamhil_json_encode(t, sample, buf, cap);
}

char *bridge_json_schema(enum pamhil_topic_id id)
{
	const struct pamhil_type *t = type_of(id);
	if (t == NULL)
		return NULL;
	size_t cap = 4096;
	for (;;) {
		char *buf = malloc(cap);
		if (buf == NULL)
			return NULL;
		if (pamhil_json_schema(t, buf, cap) > 0)
			return buf;
		free(buf);
		if (cap >= (size_t)1 << 20)
			return NULL;
		cap *= 2;
	}
}

/* ---- decoder ---- */

static bool settable(int pub, const char *name)
{
	for (unsigned i = 0; i < 5 && publishable[pub].settable[i] != NULL; i++)
		if (strcmp(publishable[pub].settable[i], name) == 0)
			return true;
	return false;
}

static int set_field(const struct pamhil_field *f, json_t *v, void *sample, const char *type, char *msg,
		     size_t msglen)
{
	char *p = (char *)sample + f->offset;
	if (f->kind == PAMHIL_KIND_F64) {
		if (!json_is_number(v)) {
			snprintf(msg, msglen, "%s.%s must be a number", type, f->name);
			return -1;
		}
		*(double *)(void *)p = json_number_value(v);
		return 0;
	}
	if (f->kind == PAMHIL_KIND_I32) {
		if (!json_is_integer(v) || json_integer_value(v) < INT32_MIN ||
		    json_integer_value(v) > INT32_MAX) {
			snprintf(msg, msglen, "%s.%s must be an integer in [%d, %d]", type, f->name, INT32_MIN,
				 INT32_MAX);
			return -1;
		}
		*(int32_t *)(void *)p = (int32_t)json_integer_value(v);
		return 0;
	}
	snprintf(msg, msglen, "%s.%s cannot be set by a client", type, f->name);
	return -1;
}

int bridge_decode(enum pamhil_topic_id id, const char *json, size_t len, uint32_t rig_id,
		  void *sample, char *msg, size_t msglen)
{
	int pub = publish_index(id);
	if (pub < 0) {
		snprintf(msg, msglen, "topic %s cannot be published by a client",
			 (unsigned)id < PAMHIL_TOPIC_COUNT ? pamhil_topic_name(id) : "?");
		return -1;
	}
	const struct pamhil_type *t = type_of(id);
	const char *type = t->name;
	memset(sample, 0, t->size);
	if (id == PAMHIL_TOPIC_DISTURBANCE)
		((pamhil_Disturbance *)sample)->at_time_s = -1.0; /* at once */
	json_error_t err;
	json_t *root = json_loadb(json, len, JSON_REJECT_DUPLICATES, &err);
	if (root == NULL) {
		snprintf(msg, msglen, "%s: not JSON (%s at byte %d)", type, err.text, err.position);
		return -1;
	}
	int rc = 0;
	if (!json_is_object(root)) {
		snprintf(msg, msglen, "%s: must be a JSON object", type);
		rc = -1;
	}
	const char *key;
	json_t *v;
	json_object_foreach(rc == 0 ? root : NULL, key, v)
	{
		const struct pamhil_field *f = pamhil_type_field(t, key);
		if (f == NULL) {
			snprintf(msg, msglen, "%s has no field '%s'", type, key);
			rc = -1;
		} else if (strcmp(key, "rig_id") == 0) {
			if (!json_is_integer(v) || json_integer_value(v) != (json_int_t)rig_id) {
				snprintf(msg, msglen, "%s.rig_id must be the channel's rig %" PRIu32, type, rig_id);
				rc = -1;
			}
		} else if (strcmp(key, "seq") == 0 || strcmp(key, "source_time_ns") == 0) {
			/* the bridge is the DDS writer: it numbers and stamps */
		} else if (!settable(pub, key)) {
			snprintf(msg, msglen, "%s.%s cannot be set by a client", type, key);
			rc = -1;
		} else {
			rc = set_field(f, v, sample, type, msg, msglen);
		}
		if (rc != 0)
			break;
	}
	if (rc == 0 && json_object_get(root, publishable[pub].required) == NULL) {
		snprintf(msg, msglen, "%s.%s is missing", type, publishable[pub].required);
		rc = -1;
	}
	json_decref(root);
	return rc;
}
