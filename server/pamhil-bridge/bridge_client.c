/* bridge_client.c - a client's queue and frames (see bridge_client.h).
 * lws writes one frame per writable callback; a frame lws could not send
 * at once it keeps and finishes before the next callback, so the queue
 * here is the only backlog a client has in the bridge. */
#include "bridge_client.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct bridge_client *bridge_find_client(struct bridge_server *s, uint32_t id)
{
	for (struct bridge_client *c = s->clients; c != NULL; c = c->next)
		if (c->id == id)
			return c;
	return NULL;
}

struct bridge_channel *bridge_find_channel(struct bridge_server *s, uint32_t id)
{
	return id >= 1 && id <= s->nchannels ? &s->channels[id - 1] : NULL;
}

struct bridge_rig *bridge_find_rig(struct bridge_server *s, uint32_t rig_id)
{
	for (size_t i = 0; i < s->nrigs; i++)
		if (s->rigs[i].id == rig_id)
			return &s->rigs[i];
	return NULL;
}

static void want_write(struct bridge_client *c)
{
	if (c->wsi != NULL)
		lws_callback_on_writable(c->wsi);
}

void bridge_send_ctl(struct bridge_server *s, struct bridge_client *c, struct bridge_msg *m)
{
	if (c->closing)
		return;
	if (bridge_sendq_ctl(&c->q, m) != 0) {
		/* it asks for replies faster than it reads them */
		c->closing = true;
		s->n.clients_dropped++;
		lwsl_user("client %u (%s): control queue past %zu bytes: closed\n", c->id, c->peer,
			  c->q.ctl_bound);
	}
	want_write(c);
}

void bridge_send_json(struct bridge_server *s, struct bridge_client *c, json_t *j)
{
	char *text = j ? json_dumps(j, JSON_COMPACT | JSON_PRESERVE_ORDER) : NULL;
	json_decref(j);
	if (text == NULL)
		return;
	struct bridge_msg *m = bridge_msg_new(BRIDGE_MSG_TEXT, text, strlen(text));
	free(text);
	if (m != NULL) {
		bridge_send_ctl(s, c, m);
		bridge_msg_unref(m);
	}
}

void bridge_status(struct bridge_server *s, struct bridge_client *c, int level, const char *fmt, ...)
{
	char text[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(text, sizeof text, fmt, ap);
	va_end(ap);
	if (level == BRIDGE_STATUS_ERROR) {
		c->malformed++;
		s->n.malformed++;
	}
	if (s->opts.verbose)
		lwsl_user("client %u (%s): status %d: %s\n", c->id, c->peer, level, text);
	bridge_send_json(s, c, json_pack("{s:s, s:i, s:s}", "op", "status", "level", level, "message", text));
}

void bridge_send_data(struct bridge_server *s, struct bridge_client *c, struct bridge_msg *m,
		      uint32_t sub_id)
{
	(void)s;
	if (c->closing)
		return;
	bridge_sendq_data(&c->q, m, sub_id);
	want_write(c);
}

static void le32(unsigned char *p, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		p[i] = (unsigned char)(v >> (8 * i));
}

static void le64(unsigned char *p, uint64_t v)
{
	for (int i = 0; i < 8; i++)
		p[i] = (unsigned char)(v >> (8 * i));
}

static unsigned char *scratch(struct bridge_server *s, size_t need)
{
	if (need > s->scratch_cap) {
		unsigned char *p = realloc(s->scratch, need);
		if (p == NULL)
			return NULL;
		s->scratch = p;
		s->scratch_cap = need;
	}
	return s->scratch;
}

int bridge_client_write(struct bridge_server *s, struct bridge_client *c)
{
	if (c->closing) {
		lws_close_reason(c->wsi, LWS_CLOSE_STATUS_POLICY_VIOLATION,
				 (unsigned char *)"send queue bound", 16);
		return -1;
	}
	struct bridge_sendq_item it;
	if (!bridge_sendq_pop(&c->q, &it))
		return 0;
	struct bridge_msg *m = it.msg;
	size_t head = m->kind == BRIDGE_MSG_DATA ? BRIDGE_DATA_HEADER : 0;
	unsigned char *buf = scratch(s, LWS_PRE + head + m->len);
	int rc = 0;
	if (buf != NULL) {
		unsigned char *p = buf + LWS_PRE;
		if (head) {
			p[0] = 0x01; /* message data */
			le32(p + 1, it.sub_id);
			le64(p + 5, m->stamp_ns);
		}
		memcpy(p + head, m->data, m->len);
		size_t len = head + m->len;
		int n = lws_write(c->wsi, p, len, m->kind == BRIDGE_MSG_TEXT ? LWS_WRITE_TEXT : LWS_WRITE_BINARY);
		if (n < 0) {
			rc = -1;
		} else {
			s->n.frames++;
			s->n.bytes += len;
			if (m->t_mono_ns > 0)
				bridge_latency_add(&s->latency, pamhil_monotonic_ns() - m->t_mono_ns);
		}
	}
	bridge_msg_unref(m);
	if (rc == 0 && !bridge_sendq_empty(&c->q))
		want_write(c);
	return rc;
}
