/* backend_impl.h - what the backends of server/core share; not an API. */
#ifndef BACKEND_IMPL_H
#define BACKEND_IMPL_H

#include "hil_backend.h"
#include "hil_core.h"

/* the model's state through the sensor faults (bias, stuck): what the
 * sensors of a simulated machine read */
void hil_measure_model(const struct hil_core *c, struct hil_measurement *m);

/* this period's draw of the sensor-noise fault on a channel: sigma N(0, 1)
 * of (seed, channel, period index); 0 without the fault */
double hil_sensor_noise(const struct hil_core *c, int channel);

/* the watchdog's age on the wall clock, without the server's own stalls */
double hil_command_age_wall_s(const struct hil_core *c, int64_t now_ns);

/* the DDS deadline as the monitors take it on the wall clock */
bool hil_deadline_missed_wall(const struct hil_core *c, const struct hil_period_in *in,
			      double command_age_s);

static inline double hil_plant_time_s(const struct hil_core *c)
{
	return pam_plant_state(c->plant)->t_s;
}

#endif /* BACKEND_IMPL_H */
