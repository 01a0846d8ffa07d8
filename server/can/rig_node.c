/* rig_node.c - the CiA 401 node's NMT state machine and PDO handling (see
 * rig_node.h). RT-SAFE: pure functions on the caller's struct.
 */
#include "rig_node.h"

#include <string.h>

static const struct pam_co_outputs safe_outputs = { .valve = PAM_CO_VALVE_HOLD, .u = 0.0,
						    .damper = false };

void pam_rig_node_init(struct pam_rig_node *n, const struct pam_co_map *map)
{
	memset(n, 0, sizeof *n);
	n->map = *map;
	n->state = PAM_CO_STATE_BOOTUP;
	n->received = safe_outputs;
	n->applied = safe_outputs;
}

void pam_rig_node_boot(struct pam_rig_node *n, struct canfd_frame *bootup)
{
	pam_co_encode_heartbeat(&n->map, bootup, PAM_CO_STATE_BOOTUP);
	n->state = PAM_CO_STATE_PREOP;
	n->received = safe_outputs;
	n->applied = safe_outputs;
}

bool pam_rig_node_operational(const struct pam_rig_node *n)
{
	return n->state == PAM_CO_STATE_OPERATIONAL;
}

void pam_rig_node_set_state(struct pam_rig_node *n, uint8_t state)
{
	n->state = state;
	if (state != PAM_CO_STATE_OPERATIONAL) {
		n->received = safe_outputs;
		n->applied = safe_outputs;
	}
}

static enum pam_rig_node_event reject(struct pam_rig_node *n, int rc, int kind)
{
	int r = rc < 0 ? -rc : rc;
	if (r <= 0 || r >= PAM_CO_REJECT_COUNT)
		r = PAM_CO_REJECT_VALUE;
	n->c.rejected[r]++;
	n->c.rejected_total++;
	n->last_reject = r;
	n->last_reject_kind = kind;
	return PAM_NODE_EV_REJECT;
}

static enum pam_rig_node_event handle_nmt(struct pam_rig_node *n, const struct pam_co_msg *m)
{
	if (m->u.nmt.node != 0 && m->u.nmt.node != n->map.node_id)
		return PAM_NODE_EV_IGNORED; /* for another node */
	n->c.nmt++;
	switch (m->u.nmt.command) {
	case PAM_CO_NMT_START:
		pam_rig_node_set_state(n, PAM_CO_STATE_OPERATIONAL);
		return PAM_NODE_EV_STATE;
	case PAM_CO_NMT_STOP:
		pam_rig_node_set_state(n, PAM_CO_STATE_STOPPED);
		return PAM_NODE_EV_STATE;
	case PAM_CO_NMT_PREOP:
		pam_rig_node_set_state(n, PAM_CO_STATE_PREOP);
		return PAM_NODE_EV_STATE;
	default: /* reset node / communication: back through boot-up */
		pam_rig_node_set_state(n, PAM_CO_STATE_BOOTUP);
		return PAM_NODE_EV_RESET;
	}
}

enum pam_rig_node_event pam_rig_node_handle(struct pam_rig_node *n, const struct canfd_frame *f)
{
	struct pam_co_msg m;
	n->c.frames++;
	int rc = pam_co_parse(&n->map, f, &m);
	if (rc) {
		if (rc == -PAM_CO_REJECT_UNKNOWN_ID) {
			n->c.ignored++; /* someone else's frame on a shared bus */
			return PAM_NODE_EV_IGNORED;
		}
		return reject(n, rc, pam_co_classify(&n->map, f->can_id));
	}
	if (n->state == PAM_CO_STATE_BOOTUP)
		return PAM_NODE_EV_IGNORED; /* not on the bus yet */
	switch (m.kind) {
	case PAM_CO_KIND_NMT:
		return handle_nmt(n, &m);
	case PAM_CO_KIND_SYNC:
		if (n->state == PAM_CO_STATE_STOPPED)
			return PAM_NODE_EV_IGNORED; /* stopped: NMT and heartbeat only */
		n->c.syncs++;
		n->sync_counter = m.u.sync_counter;
		return PAM_NODE_EV_SYNC;
	case PAM_CO_KIND_RPDO1:
	case PAM_CO_KIND_RPDO2: {
		if (n->state != PAM_CO_STATE_OPERATIONAL) {
			n->c.ignored++;
			return PAM_NODE_EV_IGNORED;
		}
		struct pam_co_outputs o = n->received;
		rc = m.kind == PAM_CO_KIND_RPDO1 ? pam_co_decode_rpdo1(&n->map, f, &o)
						 : pam_co_decode_rpdo2(&n->map, f, &o);
		if (rc)
			return reject(n, rc, m.kind);
		n->received = o;
		if (m.kind == PAM_CO_KIND_RPDO1)
			n->c.rpdo1++;
		else
			n->c.rpdo2++;
		return PAM_NODE_EV_NONE;
	}
	default: /* TPDOs, EMCY, heartbeat of this node id: another device claims our id */
		n->c.ignored++;
		return PAM_NODE_EV_IGNORED;
	}
}

const struct pam_co_outputs *pam_rig_node_apply(struct pam_rig_node *n)
{
	n->applied = n->state == PAM_CO_STATE_OPERATIONAL ? n->received : safe_outputs;
	return &n->applied;
}

void pam_rig_node_heartbeat(const struct pam_rig_node *n, struct canfd_frame *f)
{
	pam_co_encode_heartbeat(&n->map, f, n->state);
}

int pam_rig_node_tpdos(const struct pam_rig_node *n, const struct pam_co_inputs *in,
		       struct canfd_frame *tpdo1, struct canfd_frame *tpdo2)
{
	pam_co_encode_tpdo1(&n->map, tpdo1, in);
	return pam_co_encode_tpdo2(&n->map, tpdo2, in);
}

void pam_rig_node_reject_emcy(const struct pam_rig_node *n, struct pam_co_emcy *e)
{
	memset(e, 0, sizeof *e);
	if (n->last_reject == PAM_CO_REJECT_LENGTH) {
		e->code = 0x8210;         /* PDO not processed due to length error */
		e->error_register = 0x11; /* generic + communication */
	} else {
		e->code = 0xFF00;         /* device specific: bad PDO content */
		e->error_register = 0x81; /* generic + manufacturer specific */
	}
	e->vendor[0] = (uint8_t)n->last_reject;
	e->vendor[1] = (uint8_t)n->last_reject_kind;
}
