/* bridge_client.h - one WebSocket client's output: what is queued for it,
 * the status messages it gets, and the frames written when its socket
 * takes them; plus the lookups every handler shares. */
#ifndef BRIDGE_CLIENT_H
#define BRIDGE_CLIENT_H

#include <jansson.h>

#include "bridge_state.h"

enum { BRIDGE_STATUS_INFO = 0, BRIDGE_STATUS_WARNING = 1, BRIDGE_STATUS_ERROR = 2 };

struct bridge_client *bridge_find_client(struct bridge_server *s, uint32_t id);
struct bridge_channel *bridge_find_channel(struct bridge_server *s, uint32_t id);
struct bridge_rig *bridge_find_rig(struct bridge_server *s, uint32_t rig_id);

/* Queue a control message (text or binary op); a client whose control
 * queue is past its bound is closed (counted). */
void bridge_send_ctl(struct bridge_server *s, struct bridge_client *c, struct bridge_msg *m);
void bridge_send_json(struct bridge_server *s, struct bridge_client *c, json_t *j); /* steals j */
/* A Foxglove status op; level error counts as a malformed request. */
void bridge_status(struct bridge_server *s, struct bridge_client *c, int level, const char *fmt, ...)
	__attribute__((format(printf, 4, 5)));
/* Queue a data frame for subscription sub_id (drops the oldest past the
 * bound). */
void bridge_send_data(struct bridge_server *s, struct bridge_client *c, struct bridge_msg *m,
		      uint32_t sub_id);

/* The client's socket can take a frame: write the next one. -1: close it. */
int bridge_client_write(struct bridge_server *s, struct bridge_client *c);

#endif /* BRIDGE_CLIENT_H */
