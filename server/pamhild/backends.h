/* backends.h - the daemon's backends: the core's own (sim, lockstep) and the
 * rig's (server/rig/), one table per mode (hil_backend.h). */
#ifndef PAMHILD_BACKENDS_H
#define PAMHILD_BACKENDS_H

#include "hil_backend.h"

/* the tables the daemon adds to the core's (hil_core_config.backends),
 * NULL-terminated */
extern const struct hil_backend_ops *const pamhild_backends[];

/* the table of a mode (enum hil_mode), NULL for an unknown one: what the
 * mode needs and allows, before the core exists */
const struct hil_backend_ops *pamhild_backend_for_mode(int mode);

#endif /* PAMHILD_BACKENDS_H */
