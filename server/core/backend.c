/* backend.c - the table of backends, one per mode (see hil_backend.h). */
#include "hil_backend.h"
#include "hil_core.h"

const struct hil_backend_ops *hil_backend_for_mode(int mode)
{
	switch (mode) {
	case HIL_MODE_SIM: return &hil_backend_sim;
	case HIL_MODE_LOCKSTEP: return &hil_backend_lockstep;
	case HIL_MODE_RIG: return &hil_backend_rig;
	default: return NULL;
	}
}
