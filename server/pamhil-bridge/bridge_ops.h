/* bridge_ops.h - a client's requests: subscribe / unsubscribe (with the
 * decimation of the subscription, the URL's ?decimate= or --decimate),
 * client advertise / unadvertise and message data (clientPublish, only
 * with --allow-publish), service calls. Every malformed or refused request
 * gets a status op, level error, and is counted. */
#ifndef BRIDGE_OPS_H
#define BRIDGE_OPS_H

#include "bridge_state.h"

/* The URL's query arguments, one "key=value" at a time (decimate=...). */
void bridge_client_query(struct bridge_server *s, struct bridge_client *c, const char *arg);
void bridge_client_text(struct bridge_server *s, struct bridge_client *c, const char *text, size_t len);
void bridge_client_binary(struct bridge_server *s, struct bridge_client *c, const unsigned char *b,
			  size_t len);

#endif /* BRIDGE_OPS_H */
