/* bridge_args.c - pamhil-bridge's command line (bridge_args.h). */
#include "bridge_args.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bridge_proto.h"

#ifndef PAMHIL_BRIDGE_WEB_ROOT
#define PAMHIL_BRIDGE_WEB_ROOT ""
#endif
#ifndef PAMHIL_BRIDGE_WEB_ROOT_INSTALLED
#define PAMHIL_BRIDGE_WEB_ROOT_INSTALLED ""
#endif

void bridge_usage(FILE *f)
{
	fprintf(f,
		"usage: pamhil-bridge [--domain N] [--security DIR/NAME] [--port P] [--bind ADDR] [--rig-id N]...\n"
		"                     [--allow-publish] [--decimate TOPIC:N]... [--queue-bytes B]\n"
		"                     [--control-bytes B] [--max-clients N] [--service-timeout S]\n"
		"                     [--coalesce-us N] [--web-root DIR] [--verbose]\n"
		"Serves the pamhil topics of a DDS domain over the Foxglove WebSocket protocol\n"
		"(ws://ADDR:P, subprotocol foxglove.websocket.v1) and the web console (http://ADDR:P/).\n"
		"  --domain N          DDS domain (default 0)\n"
		"  --security DIR/NAME DDS Security with the identity pamhil-keys made (docs/security.md)\n"
		"  --port P            TCP port (default 8765)\n"
		"  --bind ADDR         listen address or interface (default 127.0.0.1; 0.0.0.0: all)\n"
		"  --rig-id N          serve only rig N (repeat for more, at most %d; default: every rig seen)\n"
		"  --allow-publish     clients may publish ValveCommand, OperatorInput, Disturbance\n"
		"  --decimate TOPIC:N  send every N-th sample of TOPIC (e.g. PlantState:10) unless a\n"
		"                      client asks otherwise (docs/observability.md)\n"
		"  --queue-bytes B     a client's data queue bound; past it the oldest go (default 1048576)\n"
		"  --control-bytes B   a client's control queue bound; past it the client is closed\n"
		"                      (default 4194304)\n"
		"  --max-clients N     connections at once, more are refused (default 32)\n"
		"  --service-timeout S a service call's reply waits at most S s (default 3)\n"
		"  --coalesce-us N     take DDS samples in batches N us apart (default 500; 0: each at once)\n"
		"  --web-root DIR      the console's files (default: the build's, else the installed)\n",
		BRIDGE_MAX_RIGS);
}

static int parse_ull(const char *s, unsigned long long lo, unsigned long long hi,
		     unsigned long long *out)
{
	char *end;
	if (s == NULL || s[0] < '0' || s[0] > '9')
		return -1;
	errno = 0;
	unsigned long long v = strtoull(s, &end, 10);
	if (errno != 0 || *end != '\0' || v < lo || v > hi)
		return -1;
	*out = v;
	return 0;
}

static bool has_index(const char *dir)
{
	char p[600];
	snprintf(p, sizeof p, "%s/index.html", dir);
	return dir[0] != '\0' && access(p, R_OK) == 0;
}

static void defaults(struct bridge_opts *o)
{
	memset(o, 0, sizeof *o);
	o->port = 8765;
	snprintf(o->bind, sizeof o->bind, "127.0.0.1");
	o->queue_bytes = 1u << 20;
	o->control_bytes = 4u << 20;
	o->max_clients = 32;
	o->service_timeout_s = 3.0;
	o->coalesce_us = 500;
	const char *root = has_index(PAMHIL_BRIDGE_WEB_ROOT) ? PAMHIL_BRIDGE_WEB_ROOT
							     : PAMHIL_BRIDGE_WEB_ROOT_INSTALLED;
	snprintf(o->web_root, sizeof o->web_root, "%s", root);
}

#define BAD(...) (snprintf(msg, msglen, __VA_ARGS__), -1)

int bridge_parse_args(int argc, char **argv, struct bridge_opts *o, char *msg, size_t msglen)
{
	defaults(o);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		const char *v = i + 1 < argc ? argv[i + 1] : NULL;
		unsigned long long n;
		if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
			bridge_usage(stdout);
			return 1;
		} else if (strcmp(a, "--allow-publish") == 0) {
			o->allow_publish = true;
			continue;
		} else if (strcmp(a, "--verbose") == 0) {
			o->verbose = true;
			continue;
		} else if (strncmp(a, "--", 2) != 0) {
			return BAD("unexpected argument '%s' (see --help)", a);
		}
		if (v == NULL)
			return BAD("%s: missing value (see --help)", a);
		i++;
		if (strcmp(a, "--domain") == 0) {
			if (parse_ull(v, 0, 232, &n) != 0)
				return BAD("--domain '%s': must be an integer in [0, 232]", v);
			o->domain = (uint32_t)n;
		} else if (strcmp(a, "--security") == 0) {
			if (strlen(v) == 0 || strlen(v) >= sizeof o->security)
				return BAD("--security: DIR/NAME of 1..%zu characters", sizeof o->security - 1);
			snprintf(o->security, sizeof o->security, "%s", v);
		} else if (strcmp(a, "--port") == 0) {
			if (parse_ull(v, 1, 65535, &n) != 0)
				return BAD("--port '%s': must be an integer in [1, 65535]", v);
			o->port = (int)n;
		} else if (strcmp(a, "--bind") == 0) {
			if (strlen(v) == 0 || strlen(v) >= sizeof o->bind)
				return BAD("--bind: 1..%zu characters", sizeof o->bind - 1);
			snprintf(o->bind, sizeof o->bind, "%s", v);
		} else if (strcmp(a, "--rig-id") == 0) {
			if (parse_ull(v, 0, UINT32_MAX, &n) != 0)
				return BAD("--rig-id '%s': must be an integer in [0, 4294967295]", v);
			if (o->nrigs == BRIDGE_MAX_RIGS)
				return BAD("--rig-id: at most %d rigs", BRIDGE_MAX_RIGS);
			for (size_t k = 0; k < o->nrigs; k++)
				if (o->rigs[k] == n)
					return BAD("--rig-id %llu given twice", n);
			o->rigs[o->nrigs++] = (uint32_t)n;
		} else if (strcmp(a, "--decimate") == 0) {
			char why[160];
			if (bridge_parse_decimate(v, o->decimate, why, sizeof why) != 0)
				return BAD("--%s", why);
		} else if (strcmp(a, "--queue-bytes") == 0) {
			if (parse_ull(v, 4096, 1ull << 30, &n) != 0)
				return BAD("--queue-bytes '%s': must be an integer in [4096, 1073741824]", v);
			o->queue_bytes = (size_t)n;
		} else if (strcmp(a, "--control-bytes") == 0) {
			if (parse_ull(v, 65536, 1ull << 30, &n) != 0)
				return BAD("--control-bytes '%s': must be an integer in [65536, 1073741824]", v);
			o->control_bytes = (size_t)n;
		} else if (strcmp(a, "--max-clients") == 0) {
			if (parse_ull(v, 1, 1000, &n) != 0)
				return BAD("--max-clients '%s': must be an integer in [1, 1000]", v);
			o->max_clients = (int)n;
		} else if (strcmp(a, "--service-timeout") == 0) {
			char *end;
			double s = strtod(v, &end);
			if (end == v || *end != '\0' || !isfinite(s) || s < 0.1 || s > 60)
				return BAD("--service-timeout '%s': must be seconds in [0.1, 60]", v);
			o->service_timeout_s = s;
		} else if (strcmp(a, "--coalesce-us") == 0) {
			if (parse_ull(v, 0, 100000, &n) != 0)
				return BAD("--coalesce-us '%s': must be an integer in [0, 100000]", v);
			o->coalesce_us = (unsigned)n;
		} else if (strcmp(a, "--web-root") == 0) {
			if (strlen(v) >= sizeof o->web_root)
				return BAD("--web-root: at most %zu characters", sizeof o->web_root - 1);
			snprintf(o->web_root, sizeof o->web_root, "%s", v);
		} else {
			return BAD("unknown option '%s' (see --help)", a);
		}
	}
	return 0;
}
