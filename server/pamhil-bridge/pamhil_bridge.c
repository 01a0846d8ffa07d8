/* pamhil_bridge.c - main of pamhil-bridge: the pamhil DDS topics served
 * over the Foxglove WebSocket protocol, and the web console
 * (docs/observability.md). A process of its own: pamhild knows nothing of
 * it. Exit status: 0 stopped by a signal, 1 could not start, 2 usage. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "bridge_args.h"
#include "bridge_server.h"

static struct bridge_server server;

static void on_signal(int sig)
{
	(void)sig;
	bridge_server_stop(&server);
}

int main(int argc, char **argv)
{
	struct bridge_opts o;
	char msg[640];
	int rc = bridge_parse_args(argc, argv, &o, msg, sizeof msg);
	if (rc == 1)
		return 0;
	if (rc != 0) {
		fprintf(stderr, "pamhil-bridge: %s\n", msg);
		return 2;
	}
	signal(SIGPIPE, SIG_IGN);
	struct sigaction sa;
	memset(&sa, 0, sizeof sa);
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	if (bridge_server_open(&server, &o, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamhil-bridge: %s\n", msg);
		bridge_server_close(&server);
		return 1;
	}
	fprintf(stderr,
		"pamhil-bridge: serving DDS domain %u on ws://%s:%d (Foxglove, %s), console http://%s:%d/%s\n",
		o.domain, o.bind, o.port, o.allow_publish ? "clients may publish" : "read-only", o.bind,
		o.port, o.web_root[0] ? "" : " (no --web-root: none)");
	bridge_server_run(&server);
	bridge_server_close(&server);
	return 0;
}
