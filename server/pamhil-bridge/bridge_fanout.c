/* bridge_fanout.c - rigs, advertisements, fan-out, time, stats and
 * service replies (see bridge_fanout.h). */
#include "bridge_fanout.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bridge_client.h"
#include "bridge_codec.h"
#include "bridge_proto.h"

#define TIME_INTERVAL_NS 50000000 /* a time op at most every 50 ms */
#define STATS_EVERY_TICKS 20      /* ticks of 50 ms */

static const char stats_schema[] =
	"{\"$schema\":\"https://json-schema.org/draft/2020-12/schema\",\"title\":\"pamhil_bridge::Stats\","
	"\"type\":\"object\",\"description\":\"pamhil-bridge's own figures, once a second "
	"(docs/observability.md)\",\"properties\":{"
	"\"uptime_s\":{\"type\":\"number\"},\"clients\":{\"type\":\"integer\"},"
	"\"clients_total\":{\"type\":\"integer\"},\"clients_refused\":{\"type\":\"integer\"},"
	"\"clients_dropped\":{\"type\":\"integer\"},\"malformed\":{\"type\":\"integer\"},"
	"\"dropped\":{\"type\":\"integer\",\"description\":\"data frames dropped for a client's queue "
	"bound, all clients\"},\"inbox_dropped\":{\"type\":\"integer\"},"
	"\"dds_samples\":{\"type\":\"integer\"},\"frames\":{\"type\":\"integer\"},"
	"\"bytes\":{\"type\":\"integer\"},\"published\":{\"type\":\"integer\"},"
	"\"publish_failed\":{\"type\":\"integer\"},\"service_calls\":{\"type\":\"integer\"},"
	"\"rss_kB\":{\"type\":\"integer\"},\"cpu_s\":{\"type\":\"number\"},"
	"\"latency_us\":{\"type\":\"object\",\"description\":\"PlantState: server's end of period -> "
	"frame handed to the socket, since the last stats\",\"properties\":{"
	"\"count\":{\"type\":\"integer\"},\"window\":{\"type\":\"integer\"},\"p50\":{\"type\":\"number\"},"
	"\"p99\":{\"type\":\"number\"},\"max\":{\"type\":\"number\"}}},"
	"\"per_client\":{\"type\":\"array\",\"items\":{\"type\":\"object\",\"properties\":{"
	"\"id\":{\"type\":\"integer\"},\"peer\":{\"type\":\"string\"},\"queued_bytes\":{\"type\":\"integer\"},"
	"\"dropped\":{\"type\":\"integer\"},\"malformed\":{\"type\":\"integer\"},"
	"\"subscriptions\":{\"type\":\"integer\"},\"published\":{\"type\":\"integer\"}}}}}}";

static json_t *channel_json(const struct bridge_server *s, const struct bridge_channel *ch)
{
	char topic[BRIDGE_TOPIC_MAX];
	const char *schema_name = "pamhil_bridge::Stats";
	if (ch->topic == BRIDGE_TOPIC_STATS) {
		snprintf(topic, sizeof topic, "/bridge/stats");
	} else {
		snprintf(topic, sizeof topic, "/rig%" PRIu32 "/%s", ch->rig, pamhil_topic_name(ch->topic));
		schema_name = bridge_schema_name(ch->topic);
	}
	return json_pack("{s:I, s:s, s:s, s:s, s:s, s:s}", "id", (json_int_t)ch->id, "topic", topic,
			 "encoding", "json", "schemaName", schema_name, "schema", s->schema[ch->topic],
			 "schemaEncoding", "jsonschema");
}

static json_t *service_json(const struct bridge_rig *r, enum bridge_service k)
{
	char name[64], req_name[64], res_name[64];
	snprintf(name, sizeof name, "/rig%" PRIu32 "/%s", r->id, bridge_service_name(k));
	snprintf(req_name, sizeof req_name, "%s_Request", bridge_service_type(k));
	snprintf(res_name, sizeof res_name, "%s_Response", bridge_service_type(k));
	return json_pack("{s:I, s:s, s:s, s:s, s:s, s:{s:s, s:s, s:s, s:s}, s:{s:s, s:s, s:s, s:s}}", "id",
			 (json_int_t)(r->first_service + k), "name", name, "type", bridge_service_type(k),
			 "requestSchema", bridge_service_request_schema(k), "responseSchema",
			 bridge_service_response_schema(), "request", "encoding", "json", "schemaName",
			 req_name, "schemaEncoding", "jsonschema", "schema", bridge_service_request_schema(k),
			 "response", "encoding", "json", "schemaName", res_name, "schemaEncoding",
			 "jsonschema", "schema", bridge_service_response_schema());
}

static void broadcast_json(struct bridge_server *s, json_t *j)
{
	char *text = j ? json_dumps(j, JSON_COMPACT | JSON_PRESERVE_ORDER) : NULL;
	json_decref(j);
	struct bridge_msg *m = text ? bridge_msg_new(BRIDGE_MSG_TEXT, text, strlen(text)) : NULL;
	free(text);
	for (struct bridge_client *c = s->clients; m != NULL && c != NULL; c = c->next)
		bridge_send_ctl(s, c, m);
	bridge_msg_unref(m);
}

static struct bridge_rig *add_rig(struct bridge_server *s, uint32_t rig_id)
{
	if (s->nrigs == BRIDGE_MAX_RIGS)
		return NULL;
	struct bridge_rig *r = &s->rigs[s->nrigs++];
	memset(r, 0, sizeof *r);
	r->id = rig_id;
	r->first_channel = (uint32_t)s->nchannels + 1;
	r->first_service = (uint32_t)(s->nrigs - 1) * BRIDGE_SVC_COUNT + 1;
	json_t *chans = json_array();
	for (int t = 0; t < PAMHIL_TOPIC_COUNT; t++) {
		struct bridge_channel *ch = &s->channels[s->nchannels];
		*ch = (struct bridge_channel){.id = (uint32_t)++s->nchannels, .rig = rig_id, .topic = t};
		json_array_append_new(chans, channel_json(s, ch));
	}
	json_t *svcs = json_array();
	for (int k = 0; k < BRIDGE_SVC_COUNT; k++)
		json_array_append_new(svcs, service_json(r, (enum bridge_service)k));
	lwsl_user("rig %" PRIu32 ": channels %u..%u, services %u..%u\n", rig_id, r->first_channel,
		  r->first_channel + PAMHIL_TOPIC_COUNT - 1, r->first_service,
		  r->first_service + BRIDGE_SVC_COUNT - 1);
	broadcast_json(s, json_pack("{s:s, s:o}", "op", "advertise", "channels", chans));
	broadcast_json(s, json_pack("{s:s, s:o}", "op", "advertiseServices", "services", svcs));
	return r;
}

int bridge_fanout_init(struct bridge_server *s)
{
	for (int t = 0; t < PAMHIL_TOPIC_COUNT; t++)
		if ((s->schema[t] = bridge_json_schema(t)) == NULL)
			return -1;
	s->schema[BRIDGE_TOPIC_STATS] = strdup(stats_schema);
	s->channels[0] = (struct bridge_channel){.id = BRIDGE_STATS_CHANNEL, .topic = BRIDGE_TOPIC_STATS};
	s->nchannels = 1;
	for (size_t i = 0; i < s->opts.nrigs; i++)
		add_rig(s, s->opts.rigs[i]);
	return s->schema[BRIDGE_TOPIC_STATS] ? 0 : -1;
}

void bridge_fanout_free(struct bridge_server *s)
{
	for (int t = 0; t <= PAMHIL_TOPIC_COUNT; t++) {
		free(s->schema[t]);
		s->schema[t] = NULL;
	}
	while (s->pending != NULL) {
		struct bridge_pending *p = s->pending;
		s->pending = p->next;
		free(p);
	}
}

void bridge_client_hello(struct bridge_server *s, struct bridge_client *c)
{
	char name[96], session[32], domain[16], id[16], rigs[16 * 12] = "";
	snprintf(name, sizeof name, "pamhil-bridge (DDS domain %" PRIu32 ")", s->opts.domain);
	snprintf(session, sizeof session, "%" PRId64, s->start_ns);
	snprintf(domain, sizeof domain, "%" PRIu32, s->opts.domain);
	snprintf(id, sizeof id, "%" PRIu32, c->id); /* as in /bridge/stats per_client */
	for (size_t i = 0; i < s->opts.nrigs; i++)
		snprintf(rigs + strlen(rigs), sizeof rigs - strlen(rigs), "%s%" PRIu32, i ? "," : "",
			 s->opts.rigs[i]);
	json_t *caps = json_pack("[s, s]", "time", "services");
	if (s->opts.allow_publish)
		json_array_append_new(caps, json_string("clientPublish"));
	bridge_send_json(s, c,
			 json_pack("{s:s, s:s, s:o, s:[s], s:{s:s, s:s, s:s, s:s}, s:s}", "op", "serverInfo",
				   "name", name, "capabilities", caps, "supportedEncodings", "json", "metadata",
				   "dds_domain", domain, "rig_ids", rigs[0] ? rigs : "any", "allow_publish",
				   s->opts.allow_publish ? "true" : "false", "client_id", id, "sessionId",
				   session));
	json_t *chans = json_array();
	for (size_t i = 0; i < s->nchannels; i++)
		json_array_append_new(chans, channel_json(s, &s->channels[i]));
	bridge_send_json(s, c, json_pack("{s:s, s:o}", "op", "advertise", "channels", chans));
	if (s->nrigs > 0) {
		json_t *svcs = json_array();
		for (size_t i = 0; i < s->nrigs; i++)
			for (int k = 0; k < BRIDGE_SVC_COUNT; k++)
				json_array_append_new(svcs, service_json(&s->rigs[i], (enum bridge_service)k));
		bridge_send_json(s, c, json_pack("{s:s, s:o}", "op", "advertiseServices", "services", svcs));
	}
}

void bridge_client_forget(struct bridge_server *s, struct bridge_client *c)
{
	for (size_t i = 0; i < c->nsubs; i++) {
		struct bridge_channel *ch = bridge_find_channel(s, c->subs[i].channel);
		if (ch != NULL && ch->subscribers > 0)
			ch->subscribers--;
	}
	c->nsubs = 0;
	s->n.dropped_closed += c->q.dropped;
}

static void update_view(struct bridge_rig *r, const struct bridge_msg *m)
{
	if (m->topic == PAMHIL_TOPIC_PLANT_STATE) {
		r->view.state = m->sample.state;
		r->view.have_state = true;
		r->stamp_ns = m->stamp_ns;
	} else if (m->topic == PAMHIL_TOPIC_SERVER_STATUS) {
		r->view.status = m->sample.status;
		r->view.have_status = true;
		if (!r->view.have_state)
			r->stamp_ns = m->stamp_ns;
	} else if (m->topic == PAMHIL_TOPIC_SAFETY_EVENT &&
		   (!r->view.have_event || m->sample.event.seq > r->view.event.seq)) {
		r->view.event = m->sample.event;
		r->view.have_event = true;
	}
}

static void send_time(struct bridge_server *s, uint64_t stamp_ns)
{
	int64_t now = pamhil_monotonic_ns();
	if (now - s->last_time_ns < TIME_INTERVAL_NS || s->clients == NULL)
		return;
	s->last_time_ns = now;
	unsigned char b[9] = {0x02};
	for (int i = 0; i < 8; i++)
		b[1 + i] = (unsigned char)(stamp_ns >> (8 * i));
	struct bridge_msg *m = bridge_msg_new(BRIDGE_MSG_BINARY, b, sizeof b);
	for (struct bridge_client *c = s->clients; m != NULL && c != NULL; c = c->next)
		bridge_send_data(s, c, m, 0);
	bridge_msg_unref(m);
}

static void fan_out(struct bridge_server *s, const struct bridge_channel *ch, struct bridge_msg *m)
{
	if (ch->subscribers == 0)
		return;
	for (struct bridge_client *c = s->clients; c != NULL; c = c->next)
		for (size_t i = 0; i < c->nsubs; i++) {
			struct bridge_sub *sub = &c->subs[i];
			if (sub->channel == ch->id && sub->seen++ % sub->decimation == 0)
				bridge_send_data(s, c, m, sub->id);
		}
}

static void distribute(struct bridge_server *s, struct bridge_msg *m)
{
	struct bridge_rig *r = bridge_find_rig(s, m->rig_id);
	if (r == NULL && (r = add_rig(s, m->rig_id)) == NULL) {
		s->n.rigs_ignored++;
		return;
	}
	update_view(r, m);
	if (m->stamp_ns == UINT64_MAX)
		m->stamp_ns = r->stamp_ns;
	const struct bridge_channel *ch = &s->channels[r->first_channel - 1 + (uint32_t)m->topic];
	if (ch->subscribers > 0) {
		/* encoded once, here, for every subscriber: nobody watching, no cost */
		char buf[BRIDGE_JSON_MAX];
		size_t len = bridge_encode((enum pamhil_topic_id)m->topic, &m->sample, buf, sizeof buf);
		struct bridge_msg *out = len ? bridge_msg_new(BRIDGE_MSG_DATA, buf, len) : NULL;
		if (out != NULL) {
			out->topic = m->topic;
			out->rig_id = m->rig_id;
			out->stamp_ns = m->stamp_ns;
			out->t_mono_ns = m->t_mono_ns;
			fan_out(s, ch, out);
			bridge_msg_unref(out);
		}
	}
	if (m->topic == PAMHIL_TOPIC_PLANT_STATE && r == &s->rigs[0])
		send_time(s, m->stamp_ns);
	if (s->pending != NULL && (m->topic == PAMHIL_TOPIC_PLANT_STATE || m->topic == PAMHIL_TOPIC_SERVER_STATUS ||
				   m->topic == PAMHIL_TOPIC_SAFETY_EVENT))
		bridge_poll_calls(s, r->id);
}

void bridge_drain_inbox(struct bridge_server *s)
{
	struct bridge_msg *batch[256];
	size_t n;
	while ((n = bridge_inbox_take(&s->inbox, batch, 256)) > 0)
		for (size_t i = 0; i < n; i++) {
			distribute(s, batch[i]);
			bridge_msg_unref(batch[i]);
		}
}

void bridge_service_reply(struct bridge_server *s, struct bridge_client *c, uint32_t service_id,
			  uint32_t call_id, const char *json)
{
	size_t len = strlen(json);
	unsigned char *b = malloc(17 + len);
	if (b == NULL)
		return;
	uint32_t fields[3] = {service_id, call_id, 4};
	b[0] = 0x03;
	for (int f = 0; f < 3; f++)
		for (int i = 0; i < 4; i++)
			b[1 + 4 * f + i] = (unsigned char)(fields[f] >> (8 * i));
	memcpy(b + 13, "json", 4);
	memcpy(b + 17, json, len);
	struct bridge_msg *m = bridge_msg_new(BRIDGE_MSG_BINARY, b, 17 + len);
	free(b);
	if (m != NULL) {
		bridge_send_ctl(s, c, m);
		bridge_msg_unref(m);
	}
}

/* rig_id: only that rig's calls; UINT64_MAX: every rig's (timeouts) */
static void poll_calls(struct bridge_server *s, uint64_t rig_id)
{
	int64_t now = pamhil_monotonic_ns();
	for (struct bridge_pending **pp = &s->pending; *pp != NULL;) {
		struct bridge_pending *p = *pp;
		struct bridge_client *c = bridge_find_client(s, p->client_id);
		struct bridge_rig *r = bridge_find_rig(s, p->call.rig_id);
		char reply[1024];
		bool done = c == NULL || r == NULL;
		if (!done && (rig_id == UINT64_MAX || rig_id == p->call.rig_id) &&
		    bridge_call_poll(&p->call, &r->view, now, reply, sizeof reply) == 1) {
			bridge_service_reply(s, c, p->service_id, p->call_id, reply);
			done = true;
		}
		if (done) {
			*pp = p->next;
			free(p);
		} else {
			pp = &p->next;
		}
	}
}

void bridge_poll_calls(struct bridge_server *s, uint32_t rig_id)
{
	poll_calls(s, rig_id);
}

static void publish_stats(struct bridge_server *s)
{
	bridge_latency_take(&s->latency, &s->last_latency);
	const struct bridge_latency_summary *l = &s->last_latency;
	uint64_t dropped = s->n.dropped_closed;
	json_t *per = json_array();
	for (struct bridge_client *c = s->clients; c != NULL; c = c->next) {
		dropped += c->q.dropped;
		json_array_append_new(
			per, json_pack("{s:I, s:s, s:I, s:I, s:I, s:I, s:I}", "id", (json_int_t)c->id, "peer",
				       c->peer, "queued_bytes", (json_int_t)bridge_sendq_bytes(&c->q),
				       "dropped", (json_int_t)c->q.dropped, "malformed",
				       (json_int_t)c->malformed, "subscriptions", (json_int_t)c->nsubs,
				       "published", (json_int_t)c->published));
	}
	json_t *j = json_pack(
		"{s:f, s:i, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:I, s:f, "
		"s:{s:I, s:I, s:f, s:f, s:f}, s:o}",
		"uptime_s", (double)(pamhil_monotonic_ns() - s->start_ns) / 1e9, "clients", s->nclients,
		"clients_total", (json_int_t)s->n.clients_total, "clients_refused",
		(json_int_t)s->n.clients_refused, "clients_dropped", (json_int_t)s->n.clients_dropped,
		"malformed", (json_int_t)s->n.malformed, "dropped", (json_int_t)dropped, "inbox_dropped",
		(json_int_t)bridge_inbox_dropped(&s->inbox), "dds_samples",
		(json_int_t)atomic_load(&s->dds.samples), "frames", (json_int_t)s->n.frames, "bytes",
		(json_int_t)s->n.bytes, "published", (json_int_t)s->n.published, "publish_failed",
		(json_int_t)s->n.publish_failed, "service_calls", (json_int_t)s->n.service_calls, "rss_kB",
		(json_int_t)bridge_rss_kb(), "cpu_s", bridge_cpu_s(), "latency_us", "count",
		(json_int_t)l->count, "window", (json_int_t)l->window, "p50", l->p50_us, "p99", l->p99_us,
		"max", l->max_us, "per_client", per);
	char *text = j ? json_dumps(j, JSON_COMPACT | JSON_PRESERVE_ORDER) : NULL;
	json_decref(j);
	struct bridge_msg *m = text ? bridge_msg_new(BRIDGE_MSG_DATA, text, strlen(text)) : NULL;
	free(text);
	if (m == NULL)
		return;
	m->topic = BRIDGE_TOPIC_STATS;
	m->stamp_ns = s->nrigs > 0 ? s->rigs[0].stamp_ns : 0;
	fan_out(s, &s->channels[0], m);
	bridge_msg_unref(m);
}

static void notice_drops(struct bridge_server *s)
{
	for (struct bridge_client *c = s->clients; c != NULL; c = c->next) {
		if (c->q.dropped == c->dropped_noticed)
			continue;
		bridge_status(s, c, BRIDGE_STATUS_WARNING,
			      "%" PRIu64 " messages dropped for you (%" PRIu64 " in all): your send queue "
			      "reached its bound of %zu bytes; subscribe with a decimation or read faster",
			      c->q.dropped - c->dropped_noticed, c->q.dropped, c->q.data_bound);
		c->dropped_noticed = c->q.dropped;
	}
}

void bridge_tick(struct bridge_server *s)
{
	if (s->pending != NULL)
		poll_calls(s, UINT64_MAX);
	if (++s->ticks % STATS_EVERY_TICKS == 0) {
		publish_stats(s);
		notice_drops(s);
	}
}
