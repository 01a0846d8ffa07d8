/* rig_node.h - the CiA 401 slave side of the rig's CANopen link: NMT state
 * machine, synchronous RPDO latching and the TPDOs answering a SYNC. Used
 * by pamrig-emu (the rig emulator) and by host tests that run master and
 * node over an in-memory bus. RT-SAFE: pure, no I/O, no allocation, no clock.
 *
 * CiA 301 behaviour modelled: after init the node sends its boot-up message
 * and is pre-operational; PDOs are processed only when operational; RPDO data
 * is latched on reception and applied at the next SYNC (synchronous RPDOs);
 * outside operational the outputs are the safe value (HOLD, damper off).
 */
#ifndef PAM_RIG_NODE_H
#define PAM_RIG_NODE_H

#include <stdbool.h>
#include <stdint.h>

#include "canopen401.h"

#ifdef __cplusplus
extern "C" {
#endif

enum pam_rig_node_event {
	PAM_NODE_EV_NONE = 0,
	PAM_NODE_EV_SYNC,    /* apply outputs, step the plant, send the TPDOs */
	PAM_NODE_EV_RESET,   /* NMT reset: send boot-up again (pam_rig_node_boot) */
	PAM_NODE_EV_STATE,   /* NMT start / stop / pre-op changed the state */
	PAM_NODE_EV_REJECT,  /* a malformed frame for this node: pam_rig_node_last_reject() */
	PAM_NODE_EV_IGNORED, /* well-formed but not processed (PDO outside operational, other node) */
};

struct pam_rig_node_counters {
	uint64_t frames, syncs, nmt, rpdo1, rpdo2, ignored;
	uint64_t rejected[PAM_CO_REJECT_COUNT];
	uint64_t rejected_total;
};

struct pam_rig_node {
	struct pam_co_map map;
	uint8_t state;                     /* enum pam_co_nmt_state */
	struct pam_co_outputs received;    /* latched RPDO data */
	struct pam_co_outputs applied;     /* in force since the last SYNC */
	uint8_t sync_counter;              /* of the last SYNC (0: none) */
	int last_reject;                   /* enum pam_co_reject of the last reject */
	int last_reject_kind;              /* enum pam_co_kind it was aimed at */
	struct pam_rig_node_counters c;
};

/* State BOOTUP (silent) until pam_rig_node_boot(). */
void pam_rig_node_init(struct pam_rig_node *n, const struct pam_co_map *map);
/* The boot-up message (heartbeat id, 0x00); the node is pre-operational after. */
void pam_rig_node_boot(struct pam_rig_node *n, struct canfd_frame *bootup);
/* One received frame. */
enum pam_rig_node_event pam_rig_node_handle(struct pam_rig_node *n, const struct canfd_frame *f);
/* Apply the latched outputs (at a SYNC); returns the outputs now in force. */
const struct pam_co_outputs *pam_rig_node_apply(struct pam_rig_node *n);
bool pam_rig_node_operational(const struct pam_rig_node *n);
/* Fault injection: the node changes state on its own (e.g. to pre-op). */
void pam_rig_node_set_state(struct pam_rig_node *n, uint8_t state);
void pam_rig_node_heartbeat(const struct pam_rig_node *n, struct canfd_frame *f);
/* TPDO1 and TPDO2 for a SYNC; returns the number of saturated channels. */
int pam_rig_node_tpdos(const struct pam_rig_node *n, const struct pam_co_inputs *in,
		       struct canfd_frame *tpdo1, struct canfd_frame *tpdo2);
/* EMCY code for a rejected RPDO: 0x8210 (PDO length error) or 0xFF00 (device
 * specific: bad content; vendor byte 0 = the reject reason). */
void pam_rig_node_reject_emcy(const struct pam_rig_node *n, struct pam_co_emcy *e);

#ifdef __cplusplus
}
#endif
#endif /* PAM_RIG_NODE_H */
