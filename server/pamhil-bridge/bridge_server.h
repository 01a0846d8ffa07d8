/* bridge_server.h - the WebSocket and HTTP server: one lws context on one
 * port, the Foxglove protocol (foxglove.websocket.v1) and the console's
 * static files (a libwebsockets mount); runs until bridge_server_stop(). */
#ifndef BRIDGE_SERVER_H
#define BRIDGE_SERVER_H

#include "bridge_state.h"

/* Join the DDS domain, listen. 0, or -1 with msg. */
int bridge_server_open(struct bridge_server *s, const struct bridge_opts *o, char *msg, size_t msglen);
/* Serve until stopped; 0. */
int bridge_server_run(struct bridge_server *s);
/* From a signal handler, too. */
void bridge_server_stop(struct bridge_server *s);
/* One line of the final counters on stderr; then everything freed. */
void bridge_server_close(struct bridge_server *s);

#endif /* BRIDGE_SERVER_H */
