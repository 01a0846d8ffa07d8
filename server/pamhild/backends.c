/* backends.c - the daemon's backends (backends.h). */
#include "backends.h"
#include "backend_rig.h"

const struct hil_backend_ops *const pamhild_backends[] = {
	&hil_backend_rig,
	NULL,
};

const struct hil_backend_ops *pamhild_backend_for_mode(int mode)
{
	return hil_backend_for_mode(mode, pamhild_backends);
}
