/* backends.c - the daemon's backends (backends.h). */
#include "backends.h"
#include "backend_rig.h"
#include "hil_core.h"
#include "pamhil.h"

/* ServerStatus.mode is the backend table's mode */
_Static_assert(HIL_MODE_SIM == pamhil_MODE_SIM && HIL_MODE_LOCKSTEP == pamhil_MODE_LOCKSTEP &&
	       HIL_MODE_RIG == pamhil_MODE_RIG, "hil_core and the IDL must number modes alike");

const struct hil_backend_ops *const pamhild_backends[] = {
	&hil_backend_rig,
	NULL,
};

const struct hil_backend_ops *pamhild_backend_for_mode(int mode)
{
	return hil_backend_for_mode(mode, pamhild_backends);
}
