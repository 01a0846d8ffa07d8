/* backend_rig.h - the rig backend (hil_backend.h): a physical rig over
 * CANopen (libpamcan's rig master), the model beside it as its twin. Only
 * the daemon links it; it adds hil_backend_rig to hil_core_config.backends. */
#ifndef BACKEND_RIG_H
#define BACKEND_RIG_H

#include <stdbool.h>
#include <stddef.h>

#include "hil_backend.h"

struct pam_rig_master;

extern const struct hil_backend_ops hil_backend_rig;

/* What the CAN side says at a period's start: what read() takes from the
 * master, hil_rig_backend_feed() from elsewhere. */
struct hil_rig_inputs {
	bool valid;              /* a fresh TPDO arrived */
	double x_m;              /* measured contraction */
	double p_Pa;             /* measured absolute pressure */
	bool v_valid;            /* the CAN side differentiated x itself (over SYNC times) */
	double v_m_s;
	double t_sample_s;       /* the sample's time on the base v was differentiated on */
	bool heartbeat_lost, bus_off, error_passive, pdo_stale;
};

/* The rig backend's state on a master the caller created (open() is
 * create, this, then the socket's open and the master's start): b owns m
 * from here on, even on failure, and close() destroys it. Allocates: 0, or -1
 * with msg. */
int hil_rig_backend_attach(struct hil_backend *b, struct pam_rig_master *m, char *msg, size_t msglen);

/* This period's CAN-side inputs from another source than the master's
 * socket (a master on an in-memory bus, a replayed log): what read() would
 * have taken. RT-SAFE. */
void hil_rig_backend_feed(struct hil_backend *b, const struct hil_rig_inputs *in);

#endif /* BACKEND_RIG_H */
