/* bridge_state.h - the WebSocket side's state: channels, rigs, clients,
 * pending service calls, counters. Everything here belongs to the one
 * thread that runs lws_service(); the DDS thread reaches it only through
 * the inbox. */
#ifndef BRIDGE_STATE_H
#define BRIDGE_STATE_H

#include <libwebsockets.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>

#include "bridge_args.h"
#include "bridge_dds.h"
#include "bridge_msg.h"
#include "bridge_sendq.h"
#include "bridge_services.h"
#include "bridge_stats.h"

#define BRIDGE_MAX_SUBS 256   /* subscriptions of one client */
#define BRIDGE_MAX_CCHANS 64  /* client-advertised channels of one client */
#define BRIDGE_RX_MAX 65536   /* largest client message */
#define BRIDGE_STATS_CHANNEL 1
#define BRIDGE_MAX_CHANNELS (1 + BRIDGE_MAX_RIGS * PAMHIL_TOPIC_COUNT)

struct bridge_sub {
	uint32_t id, channel, decimation;
	uint64_t seen;
};

struct bridge_cchan {
	uint32_t id, rig;
	int topic;
};

struct bridge_client {
	struct bridge_client *next;
	struct lws *wsi;
	uint32_t id;
	char peer[64];
	struct bridge_sendq q;
	struct bridge_sub subs[BRIDGE_MAX_SUBS];
	size_t nsubs;
	struct bridge_cchan cchans[BRIDGE_MAX_CCHANS];
	size_t ncchans;
	uint32_t decimate[PAMHIL_TOPIC_COUNT]; /* from the URL's ?decimate= */
	unsigned char *rx;
	size_t rxlen;
	bool rx_too_big;
	bool closing;
	uint64_t malformed, published, dropped_noticed;
};

struct bridge_channel {
	uint32_t id, rig;
	int topic; /* pamhil_topic_id, or BRIDGE_TOPIC_STATS */
	unsigned subscribers;
};

struct bridge_rig {
	uint32_t id;
	struct bridge_rig_view view;
	uint64_t stamp_ns;       /* its newest plant time */
	uint32_t first_channel;  /* + topic */
	uint32_t first_service;  /* + bridge_service */
	uint64_t seq[PAMHIL_TOPIC_COUNT]; /* what the bridge wrote on its behalf */
};

struct bridge_pending {
	struct bridge_pending *next;
	struct bridge_call call;
	uint32_t client_id, service_id, call_id;
};

struct bridge_counters {
	uint64_t clients_total, clients_refused, clients_dropped;
	uint64_t malformed;        /* requests answered with an error status */
	uint64_t frames, bytes;    /* handed to lws_write */
	uint64_t published, publish_failed;
	uint64_t service_calls;
	uint64_t rigs_ignored;     /* samples of rigs past BRIDGE_MAX_RIGS */
	uint64_t dropped_closed;   /* data drops of clients since gone */
};

struct bridge_server {
	struct bridge_opts opts;
	struct lws_context *ctx;
	struct bridge_dds dds;
	struct bridge_inbox inbox;
	char *schema[PAMHIL_TOPIC_COUNT + 1]; /* + the stats channel's */
	struct bridge_channel channels[BRIDGE_MAX_CHANNELS];
	size_t nchannels;
	struct bridge_rig rigs[BRIDGE_MAX_RIGS];
	size_t nrigs;
	struct bridge_client *clients;
	int nclients;
	uint32_t next_client_id;
	struct bridge_pending *pending;
	struct bridge_counters n;
	struct bridge_latency latency;
	struct bridge_latency_summary last_latency;
	int64_t last_time_ns, start_ns;
	unsigned char *scratch;
	size_t scratch_cap;
	lws_sorted_usec_list_t tick;
	unsigned ticks;
	volatile sig_atomic_t stop;
};

#endif /* BRIDGE_STATE_H */
