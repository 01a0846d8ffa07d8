/* bridge_proto.c - parse and check a Foxglove client's requests (see
 * bridge_proto.h). The ops of capabilities the bridge does not announce
 * (parameters, connection graph, assets) are recognised so that the reply
 * can say so instead of "unknown op". */
#include "bridge_proto.h"

#include <errno.h>
#include <inttypes.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bridge_codec.h"

static const char *const unsupported_ops[] = {
	"getParameters",	    "setParameters",		"subscribeParameterUpdates",
	"unsubscribeParameterUpdates", "subscribeConnectionGraph", "unsubscribeConnectionGraph",
	"fetchAsset",
};

static int get_u32(json_t *obj, const char *key, uint32_t *out, const char *where, char *msg,
		   size_t msglen)
{
	json_t *v = json_object_get(obj, key);
	if (!json_is_integer(v) || json_integer_value(v) < 0 ||
	    json_integer_value(v) > (json_int_t)UINT32_MAX) {
		snprintf(msg, msglen, "%s.%s must be an integer in [0, 4294967295]", where, key);
		return -1;
	}
	*out = (uint32_t)json_integer_value(v);
	return 0;
}

static int get_str(json_t *obj, const char *key, char *out, size_t cap, const char *where,
		   char *msg, size_t msglen)
{
	json_t *v = json_object_get(obj, key);
	if (!json_is_string(v) || json_string_length(v) == 0 || json_string_length(v) >= cap) {
		snprintf(msg, msglen, "%s.%s must be a string of 1..%zu characters", where, key, cap - 1);
		return -1;
	}
	memcpy(out, json_string_value(v), json_string_length(v) + 1);
	return 0;
}

static json_t *get_array(json_t *root, const char *op, const char *key, char *msg, size_t msglen)
{
	json_t *a = json_object_get(root, key);
	if (!json_is_array(a) || json_array_size(a) > BRIDGE_MAX_ITEMS) {
		snprintf(msg, msglen, "%s: '%s' must be an array of at most %d entries", op, key,
			 BRIDGE_MAX_ITEMS);
		return NULL;
	}
	return a;
}

static int parse_items(json_t *root, struct bridge_request *r, char *msg, size_t msglen)
{
	static const char *const keys[] = {
		[BRIDGE_OP_SUBSCRIBE] = "subscriptions",
		[BRIDGE_OP_UNSUBSCRIBE] = "subscriptionIds",
		[BRIDGE_OP_ADVERTISE] = "channels",
		[BRIDGE_OP_UNADVERTISE] = "channelIds",
	};
	json_t *a = get_array(root, r->op_name, keys[r->op], msg, msglen);
	if (a == NULL)
		return -1;
	r->n = json_array_size(a);
	for (size_t i = 0; i < r->n; i++) {
		json_t *it = json_array_get(a, i);
		char where[80];
		snprintf(where, sizeof where, "%s: %s[%zu]", r->op_name, keys[r->op], i);
		if (r->op == BRIDGE_OP_UNSUBSCRIBE || r->op == BRIDGE_OP_UNADVERTISE) {
			if (!json_is_integer(it) || json_integer_value(it) < 0 ||
			    json_integer_value(it) > (json_int_t)UINT32_MAX) {
				snprintf(msg, msglen, "%s must be an integer in [0, 4294967295]", where);
				return -1;
			}
			r->u.ids[i] = (uint32_t)json_integer_value(it);
			continue;
		}
		if (!json_is_object(it)) {
			snprintf(msg, msglen, "%s must be an object", where);
			return -1;
		}
		if (r->op == BRIDGE_OP_SUBSCRIBE) {
			struct bridge_sub_item *s = &r->u.subs[i];
			if (get_u32(it, "id", &s->id, where, msg, msglen) != 0 ||
			    get_u32(it, "channelId", &s->channel_id, where, msg, msglen) != 0)
				return -1;
			s->decimation = 0;
			if (json_object_get(it, "decimation") != NULL &&
			    (get_u32(it, "decimation", &s->decimation, where, msg, msglen) != 0 ||
			     s->decimation < 1 || s->decimation > BRIDGE_DECIMATION_MAX)) {
				snprintf(msg, msglen, "%s.decimation must be an integer in [1, %u]", where,
					 BRIDGE_DECIMATION_MAX);
				return -1;
			}
		} else {
			struct bridge_adv_item *c = &r->u.advs[i];
			if (get_u32(it, "id", &c->id, where, msg, msglen) != 0 ||
			    get_str(it, "topic", c->topic, sizeof c->topic, where, msg, msglen) != 0 ||
			    get_str(it, "encoding", c->encoding, sizeof c->encoding, where, msg, msglen) != 0)
				return -1;
		}
	}
	return 0;
}

int bridge_parse_text(const char *text, size_t len, struct bridge_request *out, char *msg,
		      size_t msglen)
{
	json_error_t err;
	json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &err);
	if (root == NULL) {
		snprintf(msg, msglen, "malformed JSON: %s at byte %d", err.text, err.position);
		return -1;
	}
	int rc = -1;
	json_t *op = json_object_get(root, "op");
	if (!json_is_object(root)) {
		snprintf(msg, msglen, "a text message must be a JSON object");
	} else if (!json_is_string(op) || json_string_length(op) >= sizeof out->op_name) {
		snprintf(msg, msglen, "a text message needs \"op\": a string of at most %zu characters",
			 sizeof out->op_name - 1);
	} else {
		memset(out, 0, offsetof(struct bridge_request, u));
		snprintf(out->op_name, sizeof out->op_name, "%s", json_string_value(op));
		const char *name = out->op_name;
		if (strcmp(name, "subscribe") == 0)
			out->op = BRIDGE_OP_SUBSCRIBE;
		else if (strcmp(name, "unsubscribe") == 0)
			out->op = BRIDGE_OP_UNSUBSCRIBE;
		else if (strcmp(name, "advertise") == 0)
			out->op = BRIDGE_OP_ADVERTISE;
		else if (strcmp(name, "unadvertise") == 0)
			out->op = BRIDGE_OP_UNADVERTISE;
		else
			out->op = BRIDGE_OP_UNSUPPORTED;
		if (out->op != BRIDGE_OP_UNSUPPORTED) {
			rc = parse_items(root, out, msg, msglen);
		} else {
			for (size_t i = 0; i < sizeof unsupported_ops / sizeof *unsupported_ops; i++)
				if (strcmp(name, unsupported_ops[i]) == 0)
					rc = 0;
			if (rc != 0)
				snprintf(msg, msglen, "unknown op '%.40s'", name);
		}
	}
	json_decref(root);
	return rc;
}

static uint32_t le32(const unsigned char *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

int bridge_parse_binary(const unsigned char *b, size_t len, struct bridge_binary *out, char *msg,
			size_t msglen)
{
	memset(out, 0, sizeof *out);
	if (len == 0) {
		snprintf(msg, msglen, "empty binary message");
		return -1;
	}
	out->op = b[0];
	if (out->op == BRIDGE_BIN_MESSAGE_DATA) {
		if (len < 5) {
			snprintf(msg, msglen, "client message data: %zu bytes, needs at least 5 (op, channel id)",
				 len);
			return -1;
		}
		out->channel_id = le32(b + 1);
		out->payload = b + 5;
		out->payload_len = len - 5;
		return 0;
	}
	if (out->op == BRIDGE_BIN_SERVICE_CALL) {
		if (len < 13) {
			snprintf(msg, msglen,
				 "service call request: %zu bytes, needs at least 13 (op, service id, call "
				 "id, encoding length)",
				 len);
			return -1;
		}
		out->service_id = le32(b + 1);
		out->call_id = le32(b + 5);
		uint32_t elen = le32(b + 9);
		if (elen == 0 || elen >= sizeof out->encoding || elen > len - 13) {
			snprintf(msg, msglen,
				 "service call request: encoding length %" PRIu32 " must be 1..%zu and "
				 "within the message",
				 elen, sizeof out->encoding - 1);
			return -1;
		}
		memcpy(out->encoding, b + 13, elen);
		out->encoding[elen] = '\0';
		if (strlen(out->encoding) != elen) {
			snprintf(msg, msglen, "service call request: the encoding has a NUL byte");
			return -1;
		}
		out->payload = b + 13 + elen;
		out->payload_len = len - 13 - elen;
		return 0;
	}
	snprintf(msg, msglen, "unknown binary opcode 0x%02x (1 message data, 2 service call)", out->op);
	return -1;
}

static int parse_count(const char *s, uint32_t *out)
{
	char *end;
	errno = 0;
	unsigned long long v = strtoull(s, &end, 10);
	if (errno != 0 || end == s || *end != '\0' || s[0] == '-' || v < 1 || v > BRIDGE_DECIMATION_MAX)
		return -1;
	*out = (uint32_t)v;
	return 0;
}

int bridge_parse_decimate(const char *spec, uint32_t out[PAMHIL_TOPIC_COUNT], char *msg,
			  size_t msglen)
{
	char buf[256];
	if (strlen(spec) >= sizeof buf || spec[0] == '\0') {
		snprintf(msg, msglen, "decimate: must be TOPIC:N[,TOPIC:N...] of at most %zu characters",
			 sizeof buf - 1);
		return -1;
	}
	snprintf(buf, sizeof buf, "%s", spec);
	char *save = NULL;
	for (char *tok = strtok_r(buf, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
		char *colon = strchr(tok, ':');
		const char *count = colon ? colon + 1 : tok;
		int topic = PAMHIL_TOPIC_PLANT_STATE;
		if (colon != NULL) {
			*colon = '\0';
			topic = bridge_topic_by_name(tok);
			if (topic < 0) {
				snprintf(msg, msglen, "decimate: '%.40s' is not a pamhil topic (e.g. PlantState)",
					 tok);
				return -1;
			}
		}
		uint32_t n;
		if (parse_count(count, &n) != 0) {
			snprintf(msg, msglen, "decimate: '%.40s' must be an integer in [1, %u]", count,
				 BRIDGE_DECIMATION_MAX);
			return -1;
		}
		out[topic] = n;
	}
	return 0;
}

int bridge_parse_topic(const char *topic, uint32_t *rig_id, int *topic_id, char *msg, size_t msglen)
{
	unsigned long long rig;
	int n = 0;
	if (sscanf(topic, "/rig%llu/%n", &rig, &n) != 1 || n == 0 || rig > UINT32_MAX ||
	    topic[4] < '0' || topic[4] > '9') {
		snprintf(msg, msglen, "topic '%.60s' must be /rig<N>/pamhil_<Type>", topic);
		return -1;
	}
	int id = strncmp(topic + n, "pamhil_", 7) == 0 ? bridge_topic_by_name(topic + n) : -1;
	if (id < 0) {
		snprintf(msg, msglen, "topic '%.60s': '%.40s' is not a pamhil topic", topic, topic + n);
		return -1;
	}
	*rig_id = (uint32_t)rig;
	*topic_id = id;
	return 0;
}
