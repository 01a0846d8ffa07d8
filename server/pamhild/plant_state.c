/* plant_state.c - a period's sample as a PlantState (see plant_state.h). */
#include "plant_state.h"

void plant_state_of_sample(pamhil_PlantState *m, const struct hil_sample *x, uint32_t rig_id,
			   double p_atm_Pa)
{
	*m = (pamhil_PlantState){
		.rig_id = rig_id,
		.seq = x->period,
		.t_sim_s = x->t_s,
		.t_mono_ns = x->t_mono_ns,
		.x_m = x->x_m,
		.v_m_s = x->v_m_s,
		.a_m_s2 = x->a_m_s2,
		.pressure_MPa_gauge = plant_state_gauge_MPa(x->p_Pa, p_atm_Pa),
		.force_N = x->force_N,
		.arm_position_m = x->arm_position_m,
		.arm_velocity_m_s = x->arm_velocity_m_s,
		.arm_accel_m_s2 = x->arm_accel_m_s2,
		.load_kg = x->load_kg,
		.operator_force_N = x->operator_force_N,
		.valve_mode = x->valve_mode,
		.valve_u = x->valve_u,
		.damper_engaged = x->damper_engaged,
		.safety_state = x->safety_state,
		.safety_cause = x->safety_cause,
		.last_valve_seq = x->last_valve_seq,
		.last_operator_seq = x->last_operator_seq,
		.faults = x->faults,
		.measured = x->measured,
		.residual_x_m = x->residual_x_m,
		.residual_pressure_MPa = x->residual_p_Pa / 1e6,
	};
}
