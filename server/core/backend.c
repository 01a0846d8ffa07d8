/* backend.c - the core's own backends, one per mode (see hil_backend.h), and
 * the lookup over them and a program's extra tables. */
#include "hil_backend.h"

static const struct hil_backend_ops *const core_backends[] = {
	&hil_backend_sim,
	&hil_backend_lockstep,
	NULL,
};

static const struct hil_backend_ops *find(const struct hil_backend_ops *const *t, int mode)
{
	for (; t != NULL && *t != NULL; t++)
		if ((*t)->mode == mode)
			return *t;
	return NULL;
}

const struct hil_backend_ops *hil_backend_for_mode(int mode, const struct hil_backend_ops *const *extra)
{
	const struct hil_backend_ops *ops = find(core_backends, mode);
	return ops != NULL ? ops : find(extra, mode);
}
