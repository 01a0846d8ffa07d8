/* bridge_sendq.h - one client's frames waiting for its socket, bounded in
 * bytes. Two FIFOs: control (protocol replies: advertise, status, service
 * responses), which is never dropped from (a client that lets it grow past
 * its bound is closed), and data (channel messages, time), from which the
 * oldest frames go when a new one would pass the bound, so a slow client
 * sees the newest data and never grows the bridge's memory. Pure.
 */
#ifndef BRIDGE_SENDQ_H
#define BRIDGE_SENDQ_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "bridge_msg.h"

/* The frame bytes a queued message costs (messageData's header included). */
#define BRIDGE_DATA_HEADER 13

struct bridge_sendq_item {
	struct bridge_msg *msg;
	uint32_t sub_id; /* DATA: the client's subscription */
};

struct bridge_fifo {
	struct bridge_sendq_item *ring;
	size_t cap, head, count, bytes;
};

struct bridge_sendq {
	struct bridge_fifo ctl, data;
	size_t ctl_bound, data_bound; /* bytes */
	uint64_t dropped;             /* data frames dropped for the bound */
	uint64_t dropped_bytes;
};

void bridge_sendq_init(struct bridge_sendq *q, size_t ctl_bound, size_t data_bound);
void bridge_sendq_clear(struct bridge_sendq *q); /* drops every reference */

/* Queue a control message (a reference is taken). -1 when the control
 * bound would be passed: the caller closes the client. */
int bridge_sendq_ctl(struct bridge_sendq *q, struct bridge_msg *m);
/* Queue a data frame (a reference is taken), dropping the oldest data
 * frames as needed; the number dropped for it (a frame larger than the
 * bound itself is dropped, and counted). -1 when out of memory. */
int bridge_sendq_data(struct bridge_sendq *q, struct bridge_msg *m, uint32_t sub_id);

/* The next frame to send (control first), or false; the caller owns the
 * reference it gets. */
bool bridge_sendq_pop(struct bridge_sendq *q, struct bridge_sendq_item *out);

size_t bridge_sendq_bytes(const struct bridge_sendq *q);
bool bridge_sendq_empty(const struct bridge_sendq *q);
/* the bytes a message costs in the queue */
size_t bridge_sendq_cost(const struct bridge_msg *m);

#endif /* BRIDGE_SENDQ_H */
