/* emu_sync.c - the frames the node receives and its period (emu_sync.h).
 * Not RT code: the emulator is one thread under ppoll() (docs/can.md), and
 * its log and trace are stdio.
 */
#include <errno.h>

#include "emu_bus.h"
#include "emu_inject.h"
#include "emu_sync.h"
#include "emu_trace.h"

static const char *valve_name(int v)
{
	static const char *const n[] = { "exhaust", "hold", "fill", "proportional" };
	return v >= 0 && v < 4 ? n[v] : "invalid";
}

static void send_tpdos(struct emu *e)
{
	if (!pam_rig_node_operational(&e->node) || e->pdo_stopped || e->silent)
		return;
	const struct pam_state *s = pam_plant_state(e->plant);
	struct pam_co_inputs in = { 0 };
	emu_inject_readings(e, &in.pressure_Pa, &in.position_m);
	in.lower_stop = s->contact == PAM_CONTACT_LOWER;
	in.upper_stop = s->contact == PAM_CONTACT_UPPER;
	in.damper = e->node.applied.damper;
	struct canfd_frame t1, t2;
	int sat = pam_rig_node_tpdos(&e->node, &in, &t1, &t2);
	if (sat && e->saturations++ % 1000 == 0)
		emu_log(e, "SATURATED p_sensor=%g x_sensor=%g (count %llu)", in.pressure_Pa,
			in.position_m, (unsigned long long)e->saturations);
	emu_bus_send(e, &t1);
	emu_bus_send(e, &t2);
	e->tpdo_pairs++;
	emu_bus_tec_recover(e);
}

/* The outputs the RPDOs set, or the frozen valve of a valve-stuck fault;
 * a change of valve mode or damper is logged (and of u with --verbose). */
static struct pam_co_outputs apply_outputs(struct emu *e)
{
	struct pam_co_outputs out = *pam_rig_node_apply(&e->node);
	if (e->valve_stuck) {
		out.valve = e->stuck_out.valve;
		out.u = e->stuck_out.u;
	}
	bool changed = !e->have_out || out.valve != e->last_out.valve ||
		       out.damper != e->last_out.damper;
	if (changed || (e->verbose && out.u != e->last_out.u))
		emu_log(e, "APPLY valve=%s u=%.4f damper=%d%s", valve_name(out.valve), out.u,
			out.damper, e->valve_stuck ? " (stuck)" : "");
	e->last_out = out;
	e->have_out = true;
	return out;
}

static void step_plant(struct emu *e, const struct pam_co_outputs *out, double dt_s)
{
	struct pam_inputs in;
	struct pam_error err;
	pam_inputs_default(&e->params, &in);
	in.valve = (enum pam_valve_mode)out->valve;
	in.valve_u = out->u;
	in.damper_engaged = out->damper;
	in.load_kg = e->load_kg;
	in.leak_area_m2 = e->leak_m2;
	if (pam_plant_step(e->plant, &in, dt_s, &err)) {
		if (e->plant_errors++ < 10)
			emu_log(e, "PLANT_ERROR %s", err.msg);
	}
	e->t_plant = pam_plant_state(e->plant)->t_s;
}

static void on_sync(struct emu *e, int64_t now)
{
	double dt = e->period_s;
	if (dt <= 0) { /* measured: the master's period, clamped to the plant's range */
		dt = e->last_sync_ns ? (double)(now - e->last_sync_ns) * 1e-9 : 1e-3;
		dt = dt < 1e-5 ? 1e-5 : dt > 0.1 ? 0.1 : dt;
	}
	e->last_sync_ns = now;
	e->syncs++;
	emu_inject_schedule_run(e);
	struct pam_co_outputs out = apply_outputs(e);
	if (e->sample_at_sync)
		send_tpdos(e);
	step_plant(e, &out, dt);
	if (!e->sample_at_sync)
		send_tpdos(e);
	emu_trace_row(e, now, &out);
}

static void on_reject(struct emu *e, const struct canfd_frame *rx)
{
	struct pam_co_emcy em;
	struct canfd_frame f;
	emu_log(e, "REJECT %s frame id=0x%03X", pam_co_reject_name(e->node.last_reject),
		rx->can_id & CAN_SFF_MASK);
	pam_rig_node_reject_emcy(&e->node, &em);
	pam_co_encode_emcy(&e->map, &f, &em);
	if (!e->silent)
		emu_bus_send(e, &f);
}

static void handle_frame(struct emu *e, const struct canfd_frame *rx, int64_t now)
{
	switch (pam_rig_node_handle(&e->node, rx)) {
	case PAM_NODE_EV_SYNC:
		on_sync(e, now);
		break;
	case PAM_NODE_EV_RESET:
		emu_log(e, "NMT reset");
		emu_bus_boot(e);
		break;
	case PAM_NODE_EV_STATE:
		emu_log(e, "NMT state=%s", pam_co_state_name(e->node.state));
		e->next_hb_ns = now; /* report the new state at once */
		break;
	case PAM_NODE_EV_REJECT:
		on_reject(e, rx);
		break;
	default:
		break;
	}
}

void emu_sync_handle_frames(struct emu *e)
{
	for (int b = 0; b < 64; b++) { /* at most 64 batches: the timers get their turn */
		int n = pam_can_recv_batch(&e->sock);
		if (n == -ENETDOWN) {
			emu_log(e, "LINK down (ENETDOWN)");
			continue;
		}
		if (n <= 0)
			return;
		int64_t now = emu_mono_ns();
		for (int i = 0; i < n; i++)
			handle_frame(e, &e->sock.rx[i], now);
		if (n < PAM_CAN_RX_BATCH)
			return;
	}
}
