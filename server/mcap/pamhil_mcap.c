/* pamhil_mcap.c - the pamhil channels on an MCAP writer (see pamhil_mcap.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "pamhil_mcap.h"

static const struct pamhil_type *const types[PAMHIL_MCAP_CHANNELS] = {
	[PAMHIL_MCAP_PLANT_STATE] = &pamhil_type_PlantState,
	[PAMHIL_MCAP_VALVE_COMMAND] = &pamhil_type_ValveCommand,
	[PAMHIL_MCAP_OPERATOR_INPUT] = &pamhil_type_OperatorInput,
	[PAMHIL_MCAP_DISTURBANCE] = &pamhil_type_Disturbance,
	[PAMHIL_MCAP_SAFETY_EVENT] = &pamhil_type_SafetyEvent,
	[PAMHIL_MCAP_SERVER_STATUS] = &pamhil_type_ServerStatus,
};

struct pamhil_mcap {
	struct mcap_writer *w;
	uint16_t channel[PAMHIL_MCAP_CHANNELS];
	size_t seq_offset[PAMHIL_MCAP_CHANNELS];
	uint64_t count[PAMHIL_MCAP_CHANNELS];
	char json[PAMHIL_JSON_MESSAGE_MAX];
	char schema[16384];
};

const struct pamhil_type *pamhil_mcap_type(enum pamhil_mcap_channel ch)
{
	return ch < PAMHIL_MCAP_CHANNELS ? types[ch] : NULL;
}

bool pamhil_mcap_is_mcap_path(const char *path)
{
	size_t n = strlen(path);
	return n > 5 && strcasecmp(path + n - 5, ".mcap") == 0;
}

/* the member "seq" of a type: every pamhil type has one, after rig_id */
static size_t seq_offset(const struct pamhil_type *t)
{
	const struct pamhil_field *f = pamhil_type_field(t, "seq");
	return f != NULL ? f->offset : (size_t)-1;
}

static int add_channel(struct pamhil_mcap *r, enum pamhil_mcap_channel ch, const char *source)
{
	const struct pamhil_type *t = types[ch];
	size_t n = pamhil_json_schema(t, r->schema, sizeof r->schema);
	if (n == 0)
		return -1;
	int schema = mcap_writer_schema(r->w, t->scoped_name, "jsonschema", r->schema, n);
	if (schema < 0)
		return -1;
	const char *meta[] = {"source", source, NULL};
	char topic[64];
	snprintf(topic, sizeof topic, "pamhil_%s", t->name); /* the DDS topic's name */
	int id = mcap_writer_channel(r->w, (uint16_t)schema, topic, "json", source ? meta : NULL);
	if (id < 0)
		return -1;
	r->channel[ch] = (uint16_t)id;
	r->seq_offset[ch] = seq_offset(t);
	return 0;
}

struct pamhil_mcap *pamhil_mcap_open(const char *path, const struct pamhil_mcap_options *o,
				     char *msg, size_t len)
{
	struct pamhil_mcap *r = calloc(1, sizeof *r);
	if (r == NULL) {
		snprintf(msg, len, "%s: out of memory", path);
		if (o->writer.file != NULL)
			fclose(o->writer.file);
		return NULL;
	}
	struct mcap_writer_options wo = o->writer;
	wo.profile = "";
	wo.library = o->library;
	r->w = mcap_writer_open(path, &wo, msg, len);
	if (r->w == NULL) {
		free(r);
		return NULL;
	}
	for (int ch = 0; ch < PAMHIL_MCAP_CHANNELS; ch++) {
		if (add_channel(r, ch, o->source[ch]) != 0) {
			snprintf(msg, len, "%s: channel pamhil_%s: %s", path, types[ch]->name,
				 mcap_writer_error(r->w)[0] ? mcap_writer_error(r->w) : "schema too long");
			pamhil_mcap_abandon(r);
			return NULL;
		}
	}
	if ((o->metadata != NULL && mcap_writer_metadata(r->w, "pamhil", o->metadata) != 0) ||
	    mcap_writer_flush(r->w) != 0) {
		snprintf(msg, len, "%s: %s", path, mcap_writer_error(r->w));
		pamhil_mcap_abandon(r);
		return NULL;
	}
	return r;
}

int pamhil_mcap_write(struct pamhil_mcap *r, enum pamhil_mcap_channel ch, const void *sample,
		      int64_t log_time_ns, int64_t publish_time_ns)
{
	if (ch >= PAMHIL_MCAP_CHANNELS)
		return -1;
	size_t n = pamhil_json_encode(types[ch], sample, r->json, sizeof r->json);
	if (n == 0)
		return -1;
	uint64_t seq;
	memcpy(&seq, (const unsigned char *)sample + r->seq_offset[ch], sizeof seq);
	if (mcap_writer_message(r->w, r->channel[ch], (uint32_t)seq,
				log_time_ns > 0 ? (uint64_t)log_time_ns : 0,
				publish_time_ns > 0 ? (uint64_t)publish_time_ns : 0, r->json, n) != 0)
		return -1;
	r->count[ch]++;
	return 0;
}

int pamhil_mcap_tick(struct pamhil_mcap *r, int64_t now_ns)
{
	return mcap_writer_flush_older(r->w, now_ns > 0 ? (uint64_t)now_ns : 0);
}

int pamhil_mcap_close(struct pamhil_mcap *r, char *msg, size_t len)
{
	int rc = mcap_writer_close(r->w, msg, len);
	free(r);
	return rc;
}

void pamhil_mcap_abandon(struct pamhil_mcap *r)
{
	mcap_writer_abandon(r->w);
	free(r);
}

uint64_t pamhil_mcap_count(const struct pamhil_mcap *r, enum pamhil_mcap_channel ch)
{
	return ch < PAMHIL_MCAP_CHANNELS ? r->count[ch] : 0;
}

void pamhil_mcap_stats(const struct pamhil_mcap *r, struct mcap_writer_stats *st)
{
	mcap_writer_get_stats(r->w, st);
}

const char *pamhil_mcap_error(const struct pamhil_mcap *r)
{
	return mcap_writer_error(r->w);
}
