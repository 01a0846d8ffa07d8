/* bridge_args.h - pamhil-bridge's command line. */
#ifndef BRIDGE_ARGS_H
#define BRIDGE_ARGS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <stdint.h>

#include "bridge_dds.h"
#include "pamhil_topics.h"

struct bridge_opts {
	uint32_t domain;
	char security[512];              /* DDS Security identity DIR/NAME, "" none */
	int port;
	char bind[64];                   /* address or interface; "" all */
	uint32_t rigs[BRIDGE_MAX_RIGS];  /* --rig-id: only these (none: every rig seen) */
	size_t nrigs;
	bool allow_publish;
	uint32_t decimate[PAMHIL_TOPIC_COUNT]; /* default decimation per topic (0: 1) */
	size_t queue_bytes;   /* a client's data queue bound */
	size_t control_bytes; /* a client's control queue bound: passed -> closed */
	int max_clients;
	double service_timeout_s;
	unsigned coalesce_us; /* DDS samples taken in batches this far apart (0: each at once) */
	char web_root[512];   /* "" none */
	bool verbose;
};

/* Parse argv into o (defaults first). 0 ok, 1 --help printed, -1 bad usage
 * (msg names the option and its bound). */
int bridge_parse_args(int argc, char **argv, struct bridge_opts *o, char *msg, size_t msglen);
void bridge_usage(FILE *f);

#endif /* BRIDGE_ARGS_H */
