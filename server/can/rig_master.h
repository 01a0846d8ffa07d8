/* rig_master.h - the CANopen NMT master of rig mode, called by pamhild's RT
 * thread once per period. It starts the CiA 401 node, sends SYNC and the
 * output PDOs, decodes the input PDOs into a measurement and watches the
 * heartbeat, the bus error state and PDO freshness for the safety layer.
 * RT-SAFE after pam_rig_master_open(): rx/tx allocate nothing, take no lock
 * and make only non-blocking syscalls. No clock is read inside: every call
 * takes the caller's CLOCK_MONOTONIC time in ns.
 *
 * Per period (the order matters: RPDOs are applied at the SYNC that follows
 * them, and the node answers the SYNC with TPDO1 + TPDO2):
 *
 *     t = clock_gettime(CLOCK_MONOTONIC)
 *     pam_rig_master_rx(m, t);                  // drain + decode, update flags
 *     st = pam_rig_master_status(m);            // -> pam_safety_inputs.can_*
 *     meas = pam_rig_master_measurement(m);     // -> PlantState (measured)
 *     ... safety step, digital twin step ...
 *     pam_rig_master_tx(m, &cmd, t);            // [NMT start] RPDO1 RPDO2 SYNC
 *
 * Safety mapping: can_heartbeat_lost = st->heartbeat_lost, can_bus_off =
 * st->bus_off, can_error_passive = st->error_passive, can_pdo_stale =
 * st->pdo_stale. All four are "present now"; the safety layer latches.
 * docs/can.md describes every frame and rule.
 */
#ifndef PAM_RIG_MASTER_H
#define PAM_RIG_MASTER_H

#include <stdbool.h>
#include <stdint.h>

#include "can_config.h"
#include "canopen401.h"
#include "socketcan.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PAM_RIG_TX_MAX 4          /* NMT, RPDO1, RPDO2, SYNC */
#define PAM_RIG_RX_BUDGET 8       /* recvmmsg batches per rx call (8 x 32 frames) */
#define PAM_RIG_SYNC_QUEUE 1024   /* unanswered SYNCs remembered (pdo_stale_syncs, capped) */
#define PAM_RIG_SAMPLE_RING 64    /* decoded TPDO2 samples kept for pam_rig_master_samples() */
#define PAM_RIG_RCVBUF_BYTES (4 << 20) /* socket receive buffer (SO_RCVBUFFORCE as root) */

/* What the RT loop commands this period (after the safety override). */
struct pam_rig_command {
	int valve_mode; /* enum pam_co_valve (= VALVE_* = pam_valve_mode) */
	double valve_u; /* [-1, 1], used in PROPORTIONAL */
	bool damper;
};

/* The newest decoded inputs, in plant quantities (SI, absolute pressure). */
struct pam_rig_measurement {
	bool valid;               /* at least one TPDO2 decoded since start */
	uint64_t samples;         /* TPDO2 decoded */
	int64_t sample_sync_ns;   /* time of the SYNC this sample answers: the oldest
				   * unanswered one of the last pdo_stale_syncs */
	int64_t received_ns;      /* rx call that decoded it */
	double sample_t_s;        /* its time on the base v is differentiated on: the
				   * answered SYNC's number x velocity_period_ms, or
				   * (velocity_period_ms = 0) the SYNC's send time [s] */
	double p_Pa;              /* absolute bladder pressure */
	double x_m;               /* muscle contraction */
	double arm_m;             /* X_M = K x */
	double v_m_s;             /* x', filtered difference of x over SYNC times */
	double arm_v_m_s;         /* K x' */
	int16_t raw[PAM_CO_ANALOG_CHANNELS_MAX];
	bool di_valid;            /* a TPDO1 decoded */
	uint64_t digital_inputs;
	bool lower_stop, upper_stop, damper_feedback;
};

/* One decoded TPDO2, for consumers that want every sample, not only the
 * newest (logging, tests): see pam_rig_master_samples(). */
struct pam_rig_sample {
	uint64_t seq;           /* 1, 2, ... (= measurement.samples when it was decoded) */
	int64_t sync_ns;        /* the SYNC it answers */
	int64_t received_ns;
	double p_Pa, x_m, v_m_s;
};

enum pam_can_error_state {
	PAM_CAN_ERROR_ACTIVE = 0,
	PAM_CAN_ERROR_WARNING = 1,
	PAM_CAN_ERROR_PASSIVE = 2,
	PAM_CAN_BUS_OFF = 3,
};

struct pam_rig_counters {
	uint64_t rx_frames;        /* every frame handled */
	uint64_t rx_rejected[PAM_CO_REJECT_COUNT]; /* by enum pam_co_reject */
	uint64_t rx_rejected_total;
	uint64_t rx_unexpected;    /* well-formed but not for a master (NMT, SYNC, RPDO) */
	uint64_t rx_budget_hits;   /* rx stopped at PAM_RIG_RX_BUDGET: more next period */
	uint64_t sample_resyncs;   /* SYNC answer queue restarted after kernel rx drops */
	uint64_t error_frames, bus_errors;
	uint64_t heartbeats, bootups, tpdo1, tpdo2, emcys;
	uint64_t syncs, rpdo1, rpdo2, nmt_starts;
	uint64_t tx_drops, tx_errors;
	uint64_t heartbeat_losses, bus_offs, error_passives, stale_events; /* rising edges */
};

struct pam_rig_status {
	uint8_t node_state;        /* enum pam_co_nmt_state; UNKNOWN before a heartbeat */
	bool node_seen;
	int64_t last_heartbeat_ns;
	bool heartbeat_lost;       /* no heartbeat for heartbeat_timeout_ms (also before the first) */
	bool bus_off;              /* CAN_ERR_BUSOFF until CAN_ERR_RESTARTED, or link down */
	bool error_passive;        /* controller error passive (or bus off) */
	bool error_warning;
	bool link_down;            /* ENETDOWN on send or receive, until a send succeeds */
	bool pdo_stale;            /* pdo_stale_syncs SYNCs without a TPDO2 */
	bool ready;                /* operational, fresh TPDO2, heartbeat, bus ok */
	enum pam_can_error_state error_state;
	uint8_t tec, rec;          /* error counters if the driver reports them */
	uint32_t syncs_since_tpdo2;
	bool emcy_active;          /* last EMCY code != 0 */
	uint16_t emcy_code;
	uint8_t emcy_register;
	int64_t emcy_ns;
	struct pam_rig_counters c;
	struct pam_can_socket_stats sock; /* zero without a socket */
};

struct pam_rig_master; /* opaque */

/* Not RT. Validates cfg (one clear line in msg on error), allocates and
 * pre-faults the master. No I/O yet. */
int pam_rig_master_create(const struct pam_can_config *cfg, struct pam_rig_master **out,
			  char *msg, size_t msglen);
void pam_rig_master_destroy(struct pam_rig_master *m);
/* Not RT. Opens the SocketCAN socket on cfg->iface with the node's ids (or
 * all, rx_filter = all), the error mask and FD as configured. */
int pam_rig_master_open(struct pam_rig_master *m, char *msg, size_t msglen);
/* Start the timers (heartbeat timeout counts from here) and queue the first
 * NMT start. rx/tx start the master themselves if this was not called. */
void pam_rig_master_start(struct pam_rig_master *m, int64_t now_ns);

/* RT-SAFE. Drain the socket (at most PAM_RIG_RX_BUDGET batches), decode every
 * frame, then evaluate the timeouts. Returns the frames handled, or -errno
 * on a socket error other than EAGAIN / ENETDOWN (ENETDOWN sets link_down). */
int pam_rig_master_rx(struct pam_rig_master *m, int64_t now_ns);
/* RT-SAFE. Send [NMT start if due] RPDO1 RPDO2 SYNC. A bad command (mode out
 * of range, u outside [-1, 1] or NaN) is replaced by HOLD, damper as asked,
 * and counted (-PAM_CO_REJECT_* returned after sending). Otherwise returns the
 * number of frames sent (drops counted, never blocking). */
int pam_rig_master_tx(struct pam_rig_master *m, const struct pam_rig_command *cmd,
		      int64_t now_ns);

const struct pam_rig_measurement *pam_rig_master_measurement(const struct pam_rig_master *m);
const struct pam_rig_status *pam_rig_master_status(const struct pam_rig_master *m);
const struct pam_can_config *pam_rig_master_config(const struct pam_rig_master *m);
/* RT-SAFE. Copy the samples decoded after *cursor (a seq; start with 0),
 * oldest first, at most max; advances *cursor. Returns the count; if more
 * than PAM_RIG_SAMPLE_RING arrived since, the oldest are gone (seq shows it). */
unsigned pam_rig_master_samples(const struct pam_rig_master *m, uint64_t *cursor,
				struct pam_rig_sample *out, unsigned max);

/* ---- the same master without a socket (host tests, replay) ----
 * rx = handle_frame for each received frame, then update; tx = build_tx,
 * send each frame, then sync_sent if the SYNC went out. */
void pam_rig_master_handle_frame(struct pam_rig_master *m, const struct canfd_frame *f,
				 int64_t now_ns);
void pam_rig_master_update(struct pam_rig_master *m, int64_t now_ns);
/* Fills out[] (PAM_RIG_TX_MAX) in send order; returns the count (SYNC last),
 * or the count and *bad_command = the reject reason if cmd was replaced. */
int pam_rig_master_build_tx(struct pam_rig_master *m, const struct pam_rig_command *cmd,
			    int64_t now_ns, struct canfd_frame out[PAM_RIG_TX_MAX],
			    int *bad_command);
void pam_rig_master_sync_sent(struct pam_rig_master *m, int64_t now_ns);
/* Link state from the transport (ENETDOWN seen / a send succeeded). */
void pam_rig_master_link(struct pam_rig_master *m, bool down);

#ifdef __cplusplus
}
#endif
#endif /* PAM_RIG_MASTER_H */
