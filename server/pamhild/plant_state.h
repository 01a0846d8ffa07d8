/* plant_state.h - a period's sample (hil_core) as the PlantState of the
 * wire: the one mapping the publisher sends and the recorder writes. */
#ifndef PAMHILD_PLANT_STATE_H
#define PAMHILD_PLANT_STATE_H

#include <stdint.h>

#include "hil_core.h"
#include "pamhil.h"

/* pressures as gauge MPa (p - p_atm): the wire's unit; everything else SI */
void plant_state_of_sample(pamhil_PlantState *m, const struct hil_sample *x, uint32_t rig_id,
			   double p_atm_Pa);

static inline double plant_state_gauge_MPa(double p_Pa, double p_atm_Pa)
{
	return (p_Pa - p_atm_Pa) / 1e6;
}

#endif /* PAMHILD_PLANT_STATE_H */
