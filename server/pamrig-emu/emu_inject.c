/* emu_inject.c - fault injection (emu_inject.h). A plant or sensor fault
 * changes what the next SYNC steps or reports; a bus fault acts on the bus
 * at once and its end, if timed, is one of the bus timers (emu_bus.c).
 */
#include <string.h>

#include "emu_bus.h"
#include "emu_inject.h"

static double sensor_reading(struct emu *e, int ch, double raw_value)
{
	if (e->sensor_stuck[ch])
		return e->stuck_reading[ch];
	return raw_value + e->bias[ch];
}

void emu_inject_readings(struct emu *e, double *p_sensor, double *x_sensor)
{
	const struct pam_state *s = pam_plant_state(e->plant);
	*p_sensor = sensor_reading(e, PAM_EMU_CH_PRESSURE, pam_can_pressure_from_abs_Pa(&e->cfg, s->p_Pa));
	*x_sensor = sensor_reading(e, PAM_EMU_CH_POSITION,
				   pam_can_position_from_contraction_m(&e->cfg, s->x_m));
}

/* The faults of the plant, the valve and the sensors. false: not one of them. */
static bool apply_plant_fault(struct emu *e, const struct pam_emu_fault *f)
{
	switch (f->kind) {
	case PAM_EMU_VALVE_STUCK:
		e->valve_stuck = true;
		e->stuck_out = e->have_out ? e->last_out
					   : (struct pam_co_outputs){ .valve = PAM_CO_VALVE_HOLD };
		return true;
	case PAM_EMU_SENSOR_BIAS:
		e->bias[f->channel] = f->value;
		return true;
	case PAM_EMU_SENSOR_STUCK: {
		double p, x;
		e->sensor_stuck[f->channel] = false; /* frozen at the true reading + bias */
		emu_inject_readings(e, &p, &x);
		e->stuck_reading[f->channel] = f->channel == PAM_EMU_CH_PRESSURE ? p : x;
		e->sensor_stuck[f->channel] = true;
		return true;
	}
	case PAM_EMU_LEAK: e->leak_m2 = f->value; return true;
	case PAM_EMU_LOAD: e->load_kg = f->value; return true;
	case PAM_EMU_LOAD_SEPARATION: e->load_kg = 0.0; return true;
	case PAM_EMU_CLEAR:
		e->valve_stuck = false;
		e->bias[0] = e->bias[1] = 0.0;
		e->sensor_stuck[0] = e->sensor_stuck[1] = false;
		e->leak_m2 = 0.0;
		e->hb_stopped = e->pdo_stopped = false;
		return true;
	default:
		return false;
	}
}

/* The faults of the bus and the node that end after a time (f->value s). */
static bool apply_timed_bus_fault(struct emu *e, const struct pam_emu_fault *f, int64_t now)
{
	char msg[200];
	switch (f->kind) {
	case PAM_EMU_BUS_OFF:
		emu_bus_send_error(e, CAN_ERR_BUSOFF, 0);
		e->silent = true;
		e->silent_until_ns = now + (int64_t)(f->value * 1e9);
		return true;
	case PAM_EMU_ERROR_PASSIVE:
		e->tec = 136;
		emu_bus_send_error(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
		e->passive_until_ns = now + (int64_t)(f->value * 1e9);
		return true;
	case PAM_EMU_LINK_DOWN:
		if (pam_can_link_set(e->cfg.iface, false, msg, sizeof msg))
			emu_log(e, "LINK_ERROR %s", msg);
		else
			e->link_up_ns = now + (int64_t)(f->value * 1e9);
		return true;
	default:
		return false;
	}
}

/* The faults of the bus and the node that act once. */
static void apply_bus_fault(struct emu *e, const struct pam_emu_fault *f, int64_t now)
{
	switch (f->kind) {
	case PAM_EMU_HEARTBEAT_STOP: e->hb_stopped = true; break;
	case PAM_EMU_HEARTBEAT_RESUME:
		e->hb_stopped = false;
		e->next_hb_ns = now; /* at once: the master sees the node again */
		break;
	case PAM_EMU_PDO_STOP: e->pdo_stopped = true; break;
	case PAM_EMU_PDO_RESUME: e->pdo_stopped = false; break;
	case PAM_EMU_ERROR_BURST: emu_bus_error_burst(e, (int)f->value); break;
	case PAM_EMU_RESET:
		pam_rig_node_set_state(&e->node, PAM_CO_STATE_BOOTUP);
		emu_bus_boot(e);
		break;
	case PAM_EMU_PREOP: pam_rig_node_set_state(&e->node, PAM_CO_STATE_PREOP); break;
	case PAM_EMU_EMCY: {
		struct pam_co_emcy em = { .code = (uint16_t)f->value,
					  .error_register = f->value ? 0x01 : 0x00 };
		struct canfd_frame fr;
		pam_co_encode_emcy(&e->map, &fr, &em);
		emu_bus_send(e, &fr);
		break;
	}
	case PAM_EMU_GARBAGE: emu_bus_send_garbage(e); break;
	case PAM_EMU_QUIT: e->quit = true; break;
	default: break;
	}
}

void emu_inject_apply(struct emu *e, const struct pam_emu_fault *f, const char *text)
{
	int64_t now = emu_mono_ns();
	e->faults++;
	emu_log(e, "FAULT %s", text);
	if (!apply_plant_fault(e, f) && !apply_timed_bus_fault(e, f, now))
		apply_bus_fault(e, f, now);
}

static double fault_clock(const struct emu *e)
{
	return e->wall_clock_faults ? (double)(emu_mono_ns() - e->start_ns) * 1e-9 : e->t_plant;
}

void emu_inject_schedule_run(struct emu *e)
{
	double now = fault_clock(e);
	while (e->next_sched < e->n_sched && e->sched[e->next_sched].t_s <= now + 1e-12) {
		emu_inject_apply(e, &e->sched[e->next_sched], e->sched_text[e->next_sched]);
		e->next_sched++;
	}
}

int emu_inject_schedule_add(struct emu *e, const struct pam_emu_fault *f, const char *text)
{
	if (e->n_sched >= EMU_SCHEDULE_MAX)
		return -1;
	int i = e->n_sched++;
	/* keep the schedule sorted; equal times stay in the given order */
	while (i > e->next_sched && e->sched[i - 1].t_s > f->t_s) {
		e->sched[i] = e->sched[i - 1];
		memcpy(e->sched_text[i], e->sched_text[i - 1], sizeof e->sched_text[i]);
		i--;
	}
	e->sched[i] = *f;
	snprintf(e->sched_text[i], sizeof e->sched_text[i], "%s", text);
	return 0;
}
