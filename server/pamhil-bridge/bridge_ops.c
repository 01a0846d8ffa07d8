/* bridge_ops.c - a client's requests (see bridge_ops.h). */
#include "bridge_ops.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bridge_client.h"
#include "bridge_codec.h"
#include "bridge_fanout.h"
#include "bridge_proto.h"

#define ERR(...) bridge_status(s, c, BRIDGE_STATUS_ERROR, __VA_ARGS__)

void bridge_client_query(struct bridge_server *s, struct bridge_client *c, const char *arg)
{
	char msg[200];
	if (strncmp(arg, "decimate=", 9) != 0)
		return; /* other arguments are the page's business */
	uint32_t d[PAMHIL_TOPIC_COUNT] = {0};
	if (bridge_parse_decimate(arg + 9, d, msg, sizeof msg) != 0) {
		ERR("URL ?%s (ignored)", msg);
		return;
	}
	for (int t = 0; t < PAMHIL_TOPIC_COUNT; t++)
		if (d[t] != 0)
			c->decimate[t] = d[t];
}

static struct bridge_sub *find_sub(struct bridge_client *c, uint32_t id)
{
	for (size_t i = 0; i < c->nsubs; i++)
		if (c->subs[i].id == id)
			return &c->subs[i];
	return NULL;
}

static uint32_t decimation_of(const struct bridge_server *s, const struct bridge_client *c,
			      const struct bridge_channel *ch, uint32_t asked)
{
	if (asked != 0)
		return asked;
	if (ch->topic < PAMHIL_TOPIC_COUNT) {
		if (c->decimate[ch->topic] != 0)
			return c->decimate[ch->topic];
		if (s->opts.decimate[ch->topic] != 0)
			return s->opts.decimate[ch->topic];
	}
	return 1;
}

static void subscribe(struct bridge_server *s, struct bridge_client *c, const struct bridge_request *r)
{
	for (size_t i = 0; i < r->n; i++) {
		const struct bridge_sub_item *it = &r->u.subs[i];
		struct bridge_channel *ch = bridge_find_channel(s, it->channel_id);
		if (ch == NULL) {
			ERR("subscribe: channel %" PRIu32 " does not exist (advertised: 1..%zu)", it->channel_id,
			    s->nchannels);
		} else if (find_sub(c, it->id) != NULL) {
			ERR("subscribe: subscription id %" PRIu32 " is in use", it->id);
		} else if (c->nsubs == BRIDGE_MAX_SUBS) {
			ERR("subscribe: at most %d subscriptions per client", BRIDGE_MAX_SUBS);
		} else {
			for (size_t k = 0; k < c->nsubs; k++)
				if (c->subs[k].channel == ch->id) {
					ERR("subscribe: channel %" PRIu32 " already has subscription %" PRIu32,
					    ch->id, c->subs[k].id);
					ch = NULL;
					break;
				}
			if (ch == NULL)
				continue;
			c->subs[c->nsubs++] = (struct bridge_sub){
				.id = it->id, .channel = ch->id, .decimation = decimation_of(s, c, ch, it->decimation)};
			ch->subscribers++;
		}
	}
}

static void unsubscribe(struct bridge_server *s, struct bridge_client *c, const struct bridge_request *r)
{
	for (size_t i = 0; i < r->n; i++) {
		struct bridge_sub *sub = find_sub(c, r->u.ids[i]);
		if (sub == NULL) {
			ERR("unsubscribe: no subscription %" PRIu32, r->u.ids[i]);
			continue;
		}
		struct bridge_channel *ch = bridge_find_channel(s, sub->channel);
		if (ch != NULL && ch->subscribers > 0)
			ch->subscribers--;
		*sub = c->subs[--c->nsubs];
	}
}

static struct bridge_cchan *find_cchan(struct bridge_client *c, uint32_t id)
{
	for (size_t i = 0; i < c->ncchans; i++)
		if (c->cchans[i].id == id)
			return &c->cchans[i];
	return NULL;
}

static bool rig_allowed(const struct bridge_server *s, uint32_t rig)
{
	if (s->opts.nrigs == 0)
		return true;
	for (size_t i = 0; i < s->opts.nrigs; i++)
		if (s->opts.rigs[i] == rig)
			return true;
	return false;
}

static void advertise(struct bridge_server *s, struct bridge_client *c, const struct bridge_request *r)
{
	char msg[200];
	for (size_t i = 0; i < r->n; i++) {
		const struct bridge_adv_item *it = &r->u.advs[i];
		uint32_t rig;
		int topic;
		if (bridge_parse_topic(it->topic, &rig, &topic, msg, sizeof msg) != 0) {
			ERR("advertise: %s", msg);
		} else if (!bridge_publishable(topic)) {
			ERR("advertise: %s: clients may publish only pamhil_ValveCommand, "
			    "pamhil_OperatorInput and pamhil_Disturbance",
			    it->topic);
		} else if (!rig_allowed(s, rig)) {
			ERR("advertise: %s: this bridge serves only the rigs of its --rig-id", it->topic);
		} else if (strcmp(it->encoding, "json") != 0) {
			ERR("advertise: channel %" PRIu32 " encoding '%s': the bridge takes only json", it->id,
			    it->encoding);
		} else if (find_cchan(c, it->id) != NULL) {
			ERR("advertise: client channel %" PRIu32 " is advertised already", it->id);
		} else if (c->ncchans == BRIDGE_MAX_CCHANS) {
			ERR("advertise: at most %d client channels", BRIDGE_MAX_CCHANS);
		} else {
			c->cchans[c->ncchans++] = (struct bridge_cchan){.id = it->id, .rig = rig, .topic = topic};
		}
	}
}

static void unadvertise(struct bridge_server *s, struct bridge_client *c, const struct bridge_request *r)
{
	for (size_t i = 0; i < r->n; i++) {
		struct bridge_cchan *ch = find_cchan(c, r->u.ids[i]);
		if (ch == NULL)
			ERR("unadvertise: no client channel %" PRIu32, r->u.ids[i]);
		else
			*ch = c->cchans[--c->ncchans];
	}
}

void bridge_client_text(struct bridge_server *s, struct bridge_client *c, const char *text, size_t len)
{
	static struct bridge_request r; /* the WebSocket thread's only: too big for a frame */
	char msg[300];
	if (bridge_parse_text(text, len, &r, msg, sizeof msg) != 0) {
		ERR("%s", msg);
		return;
	}
	bool pub = r.op == BRIDGE_OP_ADVERTISE || r.op == BRIDGE_OP_UNADVERTISE;
	if (pub && !s->opts.allow_publish) {
		ERR("%s: clientPublish is off: pamhil-bridge was started without --allow-publish", r.op_name);
		return;
	}
	switch (r.op) {
	case BRIDGE_OP_SUBSCRIBE:
		subscribe(s, c, &r);
		break;
	case BRIDGE_OP_UNSUBSCRIBE:
		unsubscribe(s, c, &r);
		break;
	case BRIDGE_OP_ADVERTISE:
		advertise(s, c, &r);
		break;
	case BRIDGE_OP_UNADVERTISE:
		unadvertise(s, c, &r);
		break;
	case BRIDGE_OP_UNSUPPORTED:
		ERR("op '%s' is of a capability this bridge does not have (it has time, services%s)",
		    r.op_name, s->opts.allow_publish ? ", clientPublish" : "");
		break;
	}
}

static void publish(struct bridge_server *s, struct bridge_client *c, const struct bridge_binary *b)
{
	char msg[300];
	if (!s->opts.allow_publish) {
		ERR("message data: clientPublish is off: pamhil-bridge was started without --allow-publish");
		return;
	}
	struct bridge_cchan *ch = find_cchan(c, b->channel_id);
	if (ch == NULL) {
		ERR("message data: client channel %" PRIu32 " was not advertised", b->channel_id);
		return;
	}
	union {
		pamhil_ValveCommand v;
		pamhil_OperatorInput o;
		pamhil_Disturbance d;
	} u;
	if (bridge_decode(ch->topic, (const char *)b->payload, b->payload_len, ch->rig, &u, msg,
			  sizeof msg) != 0) {
		ERR("message data on client channel %" PRIu32 ": %s", b->channel_id, msg);
		return;
	}
	/* the bridge is one DDS writer for all its clients: it numbers their
	 * samples 1 apart per rig so pamhild's seq check sees one writer */
	struct bridge_rig *r = bridge_find_rig(s, ch->rig);
	static uint64_t seq_unknown_rig[PAMHIL_TOPIC_COUNT];
	uint64_t *seq = r ? &r->seq[ch->topic] : &seq_unknown_rig[ch->topic];
	u.v.rig_id = ch->rig; /* every publishable type starts rig_id, seq, source_time_ns */
	u.v.seq = ++*seq;
	u.v.source_time_ns = pamhil_monotonic_ns();
	dds_return_t rc = bridge_dds_write(&s->dds, ch->topic, &u);
	if (rc < 0) {
		s->n.publish_failed++;
		ERR("message data: DDS write of %s failed: %s", pamhil_topic_name(ch->topic), dds_strretcode(rc));
		return;
	}
	c->published++;
	s->n.published++;
}

static void service_failure(struct bridge_server *s, struct bridge_client *c, const struct bridge_binary *b,
			    const char *msg)
{
	ERR("service call %" PRIu32 " (service %" PRIu32 "): %s", b->call_id, b->service_id, msg);
	bridge_send_json(s, c,
			 json_pack("{s:s, s:I, s:I, s:s}", "op", "serviceCallFailure", "serviceId",
				   (json_int_t)b->service_id, "callId", (json_int_t)b->call_id, "message", msg));
}

static void call_service(struct bridge_server *s, struct bridge_client *c, const struct bridge_binary *b)
{
	char msg[300], reply[1024];
	struct bridge_rig *r = NULL;
	for (size_t i = 0; i < s->nrigs && r == NULL; i++)
		if (b->service_id >= s->rigs[i].first_service &&
		    b->service_id < s->rigs[i].first_service + BRIDGE_SVC_COUNT)
			r = &s->rigs[i];
	if (r == NULL) {
		snprintf(msg, sizeof msg, "service %" PRIu32 " does not exist", b->service_id);
		service_failure(s, c, b, msg);
		return;
	}
	if (strcmp(b->encoding, "json") != 0) {
		snprintf(msg, sizeof msg, "encoding '%s': the bridge's services take json", b->encoding);
		service_failure(s, c, b, msg);
		return;
	}
	struct bridge_pending *p = calloc(1, sizeof *p);
	if (p == NULL)
		return;
	pamhil_ServerCommand cmd;
	enum bridge_service kind = (enum bridge_service)(b->service_id - r->first_service);
	int rc = bridge_call_begin(&p->call, kind, r->id, &r->view, b->payload, b->payload_len,
				   pamhil_monotonic_ns(), (int64_t)(s->opts.service_timeout_s * 1e9), &cmd,
				   reply, sizeof reply, msg, sizeof msg);
	s->n.service_calls++;
	if (rc < 0) {
		service_failure(s, c, b, msg);
	} else if (rc == 1) {
		bridge_service_reply(s, c, b->service_id, b->call_id, reply);
	} else {
		/* from the wall clock on: a restarted bridge's first command is
		 * not taken for the answer to an earlier bridge's */
		uint64_t *seq = &r->seq[PAMHIL_TOPIC_SERVER_COMMAND];
		if (*seq == 0) {
			struct timespec now;
			clock_gettime(CLOCK_REALTIME, &now);
			*seq = (uint64_t)now.tv_sec * 1000000000u + (uint64_t)now.tv_nsec;
		}
		cmd.seq = ++*seq;
		bridge_call_sent(&p->call, cmd.seq);
		dds_return_t w = bridge_dds_write(&s->dds, PAMHIL_TOPIC_SERVER_COMMAND, &cmd);
		if (w < 0) {
			snprintf(msg, sizeof msg, "DDS write of the ServerCommand failed: %s", dds_strretcode(w));
			service_failure(s, c, b, msg);
		} else {
			p->client_id = c->id;
			p->service_id = b->service_id;
			p->call_id = b->call_id;
			p->next = s->pending;
			s->pending = p;
			return;
		}
	}
	free(p);
}

void bridge_client_binary(struct bridge_server *s, struct bridge_client *c, const unsigned char *b,
			  size_t len)
{
	struct bridge_binary bin;
	char msg[300];
	if (bridge_parse_binary(b, len, &bin, msg, sizeof msg) != 0) {
		ERR("%s", msg);
		return;
	}
	if (bin.op == BRIDGE_BIN_MESSAGE_DATA)
		publish(s, c, &bin);
	else
		call_service(s, c, &bin);
}
