/* backend_impl.h - what the core's own backends and the period share; not an API. */
#ifndef BACKEND_IMPL_H
#define BACKEND_IMPL_H

#include "hil_backend.h"
#include "hil_core.h"

/* this period's draw of the sensor-noise fault on a channel: sigma N(0, 1)
 * of (seed, channel, period index); 0 without the fault */
double hil_sensor_noise(const struct hil_core *c, int channel);

static inline double hil_plant_time_s(const struct hil_core *c)
{
	return pam_plant_state(c->plant)->t_s;
}

#endif /* BACKEND_IMPL_H */
