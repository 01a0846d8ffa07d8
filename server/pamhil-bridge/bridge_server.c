/* bridge_server.c - the lws context, its two protocols and the console
 * mount (see bridge_server.h). lws does all HTTP and WebSocket framing;
 * this file routes its callbacks: a client's frames are reassembled (at
 * most BRIDGE_RX_MAX bytes) and handed to bridge_ops, the inbox is drained
 * when the DDS thread cancels the service wait, and a 50 ms timer drives
 * service timeouts and the stats. */
#include "bridge_server.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bridge_client.h"
#include "bridge_fanout.h"
#include "bridge_ops.h"
#include "bridge_proto.h"

#define TICK_US (50 * LWS_US_PER_MS)

static struct bridge_server *server_of(struct lws *wsi)
{
	return lws_context_user(lws_get_context(wsi));
}

static void tick_cb(lws_sorted_usec_list_t *sul)
{
	struct bridge_server *s = lws_container_of(sul, struct bridge_server, tick);
	bridge_tick(s);
	lws_sul_schedule(s->ctx, 0, &s->tick, tick_cb, TICK_US);
}

static void wake(void *arg)
{
	struct bridge_server *s = arg;
	lws_cancel_service(s->ctx);
}

static struct bridge_client *client_new(struct bridge_server *s, struct lws *wsi)
{
	struct bridge_client *c = calloc(1, sizeof *c);
	if (c == NULL)
		return NULL;
	c->rx = malloc(BRIDGE_RX_MAX);
	if (c->rx == NULL) {
		free(c);
		return NULL;
	}
	c->wsi = wsi;
	c->id = ++s->next_client_id;
	lws_get_peer_simple(wsi, c->peer, sizeof c->peer);
	bridge_sendq_init(&c->q, s->opts.control_bytes, s->opts.queue_bytes);
	c->next = s->clients;
	s->clients = c;
	s->nclients++;
	s->n.clients_total++;
	return c;
}

static void client_free(struct bridge_server *s, struct bridge_client *c)
{
	bridge_client_forget(s, c);
	for (struct bridge_client **pp = &s->clients; *pp != NULL; pp = &(*pp)->next)
		if (*pp == c) {
			*pp = c->next;
			break;
		}
	s->nclients--;
	bridge_sendq_clear(&c->q);
	if (s->opts.verbose)
		lwsl_user("client %u (%s) gone: %" PRIu64 " dropped, %" PRIu64 " malformed\n", c->id,
			  c->peer, c->q.dropped, c->malformed);
	free(c->rx);
	free(c);
}

static void read_query(struct bridge_server *s, struct bridge_client *c, struct lws *wsi)
{
	char arg[300];
	for (int i = 0; i < 16; i++) {
		if (lws_hdr_copy_fragment(wsi, arg, sizeof arg, WSI_TOKEN_HTTP_URI_ARGS, i) < 0)
			break;
		bridge_client_query(s, c, arg);
	}
}

static void receive(struct bridge_server *s, struct bridge_client *c, struct lws *wsi,
		    const void *in, size_t len)
{
	if (c->rxlen + len > BRIDGE_RX_MAX)
		c->rx_too_big = true;
	if (!c->rx_too_big) {
		memcpy(c->rx + c->rxlen, in, len);
		c->rxlen += len;
	}
	if (!lws_is_final_fragment(wsi))
		return;
	if (c->rx_too_big)
		bridge_status(s, c, BRIDGE_STATUS_ERROR, "a message of more than %d bytes: ignored",
			      BRIDGE_RX_MAX);
	else if (lws_frame_is_binary(wsi))
		bridge_client_binary(s, c, c->rx, c->rxlen);
	else
		bridge_client_text(s, c, (const char *)c->rx, c->rxlen);
	c->rxlen = 0;
	c->rx_too_big = false;
}

static int foxglove_cb(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in,
		       size_t len)
{
	struct bridge_server *s = server_of(wsi);
	struct bridge_client **pc = user;
	struct bridge_client *c = pc ? *pc : NULL;
	switch (reason) {
	case LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION:
		if (s->nclients >= s->opts.max_clients) {
			s->n.clients_refused++;
			lwsl_user("refused a client: %d connected (--max-clients)\n", s->nclients);
			return 1;
		}
		return 0;
	case LWS_CALLBACK_ESTABLISHED:
		if ((*pc = client_new(s, wsi)) == NULL)
			return -1;
		if (s->opts.verbose)
			lwsl_user("client %u (%s) connected\n", (*pc)->id, (*pc)->peer);
		bridge_client_hello(s, *pc);
		read_query(s, *pc, wsi);
		return 0;
	case LWS_CALLBACK_RECEIVE:
		if (c != NULL)
			receive(s, c, wsi, in, len);
		return 0;
	case LWS_CALLBACK_SERVER_WRITEABLE:
		return c != NULL ? bridge_client_write(s, c) : 0;
	case LWS_CALLBACK_CLOSED:
		if (c != NULL) {
			client_free(s, c);
			*pc = NULL;
		}
		return 0;
	case LWS_CALLBACK_EVENT_WAIT_CANCELLED:
		bridge_drain_inbox(s);
		return 0;
	default:
		return 0;
	}
}

static int http_cb(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
	/* a WebSocket without the subprotocol lands here: the Foxglove protocol
	 * requires it, so refuse the upgrade */
	if (reason == LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION || reason == LWS_CALLBACK_ESTABLISHED) {
		server_of(wsi)->n.clients_refused++;
		return -1;
	}
	return lws_callback_http_dummy(wsi, reason, user, in, len);
}

static const struct lws_protocols protocols[] = {
	{"http", http_cb, 0, 0, 0, NULL, 0},
	{BRIDGE_SUBPROTOCOL, foxglove_cb, sizeof(struct bridge_client *), 16384, 0, NULL, 0},
	{NULL, NULL, 0, 0, 0, NULL, 0},
};

static struct lws_http_mount console_mount = {
	.mountpoint = "/",
	.def = "index.html",
	.origin_protocol = LWSMPRO_FILE,
	.mountpoint_len = 1,
};

int bridge_server_open(struct bridge_server *s, const struct bridge_opts *o, char *msg, size_t msglen)
{
	memset(s, 0, sizeof *s);
	s->opts = *o;
	s->start_ns = pamhil_monotonic_ns();
	lws_set_log_level(LLL_ERR | LLL_USER | (o->verbose ? LLL_WARN : 0), NULL);
	if (bridge_inbox_init(&s->inbox, 8192) != 0 || bridge_fanout_init(s) != 0) {
		snprintf(msg, msglen, "out of memory");
		return -1;
	}
	if (bridge_dds_open(&s->dds, o->domain, o->security[0] ? o->security : NULL, o->allow_publish, o->rigs, o->nrigs, msg, msglen) != 0)
		return -1;
	struct lws_context_creation_info info;
	memset(&info, 0, sizeof info);
	info.port = o->port;
	info.iface = strcmp(o->bind, "0.0.0.0") == 0 ? NULL : o->bind;
	info.protocols = protocols;
	info.vhost_name = "pamhil-bridge";
	info.user = s;
	info.options = LWS_SERVER_OPTION_DISABLE_IPV6;
	if (o->web_root[0] != '\0') {
		console_mount.origin = s->opts.web_root;
		info.mounts = &console_mount;
	}
	s->ctx = lws_create_context(&info);
	if (s->ctx == NULL) {
		snprintf(msg, msglen, "cannot listen on %s:%d (in use, or not an address here)", o->bind,
			 o->port);
		return -1;
	}
	s->dds.coalesce_ns = (int64_t)o->coalesce_us * 1000;
	if (bridge_dds_start(&s->dds, &s->inbox, wake, s) != 0) {
		snprintf(msg, msglen, "cannot start the DDS thread");
		return -1;
	}
	lws_sul_schedule(s->ctx, 0, &s->tick, tick_cb, TICK_US);
	return 0;
}

int bridge_server_run(struct bridge_server *s)
{
	while (!s->stop)
		if (lws_service(s->ctx, 0) < 0)
			break;
	return 0;
}

void bridge_server_stop(struct bridge_server *s)
{
	s->stop = 1;
	if (s->ctx != NULL)
		lws_cancel_service(s->ctx);
}

void bridge_server_close(struct bridge_server *s)
{
	bridge_dds_close(&s->dds);
	uint64_t dropped = s->n.dropped_closed;
	for (struct bridge_client *c = s->clients; c != NULL; c = c->next)
		dropped += c->q.dropped;
	if (s->ctx != NULL) /* a start-up failure is its one line, without a summary */
		fprintf(stderr,
			"pamhil-bridge: %" PRIu64 " clients served (%" PRIu64 " refused, %" PRIu64
			" closed for their queue), %" PRIu64 " malformed requests, %" PRIu64 " DDS samples, %" PRIu64
			" frames sent, %" PRIu64 " dropped for slow clients, %" PRIu64 " published, %" PRIu64
			" service calls\n",
			s->n.clients_total, s->n.clients_refused, s->n.clients_dropped, s->n.malformed,
			(uint64_t)atomic_load(&s->dds.samples), s->n.frames, dropped, s->n.published,
			s->n.service_calls);
	if (s->ctx != NULL)
		lws_context_destroy(s->ctx); /* closes the clients: CLOSED frees each */
	s->ctx = NULL;
	bridge_fanout_free(s);
	bridge_inbox_destroy(&s->inbox);
	free(s->scratch);
}
