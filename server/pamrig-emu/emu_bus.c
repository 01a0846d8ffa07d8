/* emu_bus.c - the CAN side of the emulated node (emu_bus.h). The error
 * counter follows CAN 2.0: a transmit error adds 8, a success takes 1;
 * warning at 96, passive at 128, bus-off at 256, as SocketCAN reports them.
 */
#include <string.h>

#include "emu_bus.h"

void emu_bus_send(struct emu *e, const struct canfd_frame *f)
{
	int rc = pam_can_send(&e->sock, f, e->cfg.fd && !(f->can_id & CAN_ERR_FLAG));
	if (rc == 1)
		e->tx_drops++;
	else if (rc < 0)
		e->tx_errors++;
}

void emu_bus_send_error(struct emu *e, canid_t classes, uint8_t ctrl)
{
	struct canfd_frame f;
	memset(&f, 0, sizeof f);
	f.can_id = CAN_ERR_FLAG | classes | CAN_ERR_CNT;
	f.len = CAN_ERR_DLC;
	f.data[1] = ctrl;
	f.data[6] = (uint8_t)(e->tec > 255 ? 255 : e->tec);
	emu_bus_send(e, &f);
}

void emu_bus_boot(struct emu *e)
{
	struct canfd_frame f;
	pam_rig_node_boot(&e->node, &f);
	emu_bus_send(e, &f);
	e->next_hb_ns = emu_mono_ns() + e->hb_period_ns;
	emu_log(e, "BOOT node=%u state=%s", e->cfg.node_id, pam_co_state_name(e->node.state));
}

void emu_bus_send_garbage(struct emu *e)
{
	struct canfd_frame f;
	canid_t n = e->map.node_id;
	memset(&f, 0, sizeof f);
	f.can_id = 0x123; /* no id of the connection set */
	f.len = 1;
	emu_bus_send(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = PAM_CO_FC_TPDO2 + n; /* short */
	f.len = 3;
	emu_bus_send(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = PAM_CO_FC_TPDO2 + n; /* pressure raw 32767: beyond any default span */
	f.len = (uint8_t)(2 * e->map.ai_channels);
	f.data[2 * e->map.pressure_channel] = 0xFF;
	f.data[2 * e->map.pressure_channel + 1] = 0x7F;
	emu_bus_send(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = PAM_CO_FC_HEARTBEAT + n; /* no NMT state */
	f.len = 1;
	f.data[0] = 0x03;
	emu_bus_send(e, &f);
	memset(&f, 0, sizeof f);
	f.can_id = (PAM_CO_FC_TPDO1 + n) | CAN_RTR_FLAG;
	emu_bus_send(e, &f);
}

void emu_bus_error_burst(struct emu *e, int count)
{
	for (int i = 0; i < count && !e->silent; i++) {
		int before = e->tec;
		e->tec += 8; /* a transmit error (CAN 2.0: TEC += 8) */
		struct canfd_frame f;
		memset(&f, 0, sizeof f);
		f.can_id = CAN_ERR_FLAG | CAN_ERR_PROT | CAN_ERR_BUSERROR | CAN_ERR_CNT;
		f.len = CAN_ERR_DLC;
		f.data[2] = CAN_ERR_PROT_BIT0 | CAN_ERR_PROT_TX;
		f.data[6] = (uint8_t)(e->tec > 255 ? 255 : e->tec);
		emu_bus_send(e, &f);
		if (before < CAN_ERROR_WARNING_THRESHOLD && e->tec >= CAN_ERROR_WARNING_THRESHOLD)
			emu_bus_send_error(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);
		if (before < CAN_ERROR_PASSIVE_THRESHOLD && e->tec >= CAN_ERROR_PASSIVE_THRESHOLD)
			emu_bus_send_error(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
		if (e->tec >= 256) { /* bus off; the controller restarts after 100 ms */
			emu_bus_send_error(e, CAN_ERR_BUSOFF, 0);
			e->silent = true;
			e->silent_until_ns = emu_mono_ns() + EMU_NS_PER_S / 10;
			emu_log(e, "BUS_OFF tec=%d", e->tec);
		}
	}
}

void emu_bus_tec_recover(struct emu *e)
{
	if (e->tec <= 0 || e->passive_until_ns) /* error-passive fault: held for its time */
		return;
	int before = e->tec--;
	if (before >= CAN_ERROR_PASSIVE_THRESHOLD && e->tec < CAN_ERROR_PASSIVE_THRESHOLD) {
		emu_bus_send_error(e, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING);
		emu_log(e, "ERROR_WARNING tec=%d (down from passive)", e->tec);
	}
	if (before >= CAN_ERROR_WARNING_THRESHOLD && e->tec < CAN_ERROR_WARNING_THRESHOLD) {
		emu_bus_send_error(e, CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
		emu_log(e, "ERROR_ACTIVE tec=%d", e->tec);
	}
}

/* The ends of the timed bus faults: bus-off, error-passive, link down. */
static void fault_timers(struct emu *e, int64_t now)
{
	char msg[200];
	if (e->silent && e->silent_until_ns && now >= e->silent_until_ns) {
		e->silent = false;
		e->silent_until_ns = 0;
		e->tec = 0;
		emu_bus_send_error(e, CAN_ERR_RESTARTED, 0);
		emu_log(e, "RESTARTED (bus-off over)");
		e->next_hb_ns = now;
	}
	if (e->passive_until_ns && now >= e->passive_until_ns) {
		e->passive_until_ns = 0;
		e->tec = 0;
		emu_bus_send_error(e, CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
		emu_log(e, "ERROR_ACTIVE (error-passive over)");
	}
	if (e->link_up_ns && now >= e->link_up_ns) {
		e->link_up_ns = 0;
		if (pam_can_link_set(e->cfg.iface, true, msg, sizeof msg))
			emu_log(e, "LINK_ERROR %s", msg);
		else
			emu_log(e, "LINK up");
		e->next_hb_ns = now;
	}
}

void emu_bus_timers(struct emu *e, int64_t now)
{
	fault_timers(e, now);
	if (now >= e->next_hb_ns) {
		if (!e->hb_stopped && !e->silent && e->node.state != PAM_CO_STATE_BOOTUP) {
			struct canfd_frame f;
			pam_rig_node_heartbeat(&e->node, &f);
			emu_bus_send(e, &f);
		}
		e->next_hb_ns += e->hb_period_ns;
		if (e->next_hb_ns < now) /* late by more than a period: no burst of heartbeats */
			e->next_hb_ns = now + e->hb_period_ns;
	}
}
