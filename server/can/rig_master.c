/* rig_master.c - the rig's NMT master and PDO exchange, once per RT period
 * (see rig_master.h, docs/can.md). RT-SAFE after pam_rig_master_open(): the
 * per-period functions touch only the preallocated struct and make
 * non-blocking socket calls; time comes in as an argument.
 */
#include "rig_master.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct pam_rig_master {
	struct pam_can_config cfg;
	struct pam_co_map map;
	struct pam_rig_measurement meas;
	struct pam_rig_status st;
	bool have_socket;
	bool started;
	int64_t start_ns;
	/* NMT */
	bool nmt_pending;   /* the node needs a start */
	bool nmt_now;       /* ... at once (boot-up seen, or the first one) */
	int64_t last_nmt_ns;
	/* SYNC and TPDO2 freshness. The SYNCs not answered yet, oldest first: a
	 * TPDO2 answers the oldest of them, so a node that answers late (or two
	 * answers drained in one rx call) still gets the right sample times. At
	 * most pdo_stale_syncs are kept; older ones count as lost. */
	int64_t last_sync_ns;
	int64_t sync_q[PAM_RIG_SYNC_QUEUE];
	uint64_t sync_q_seq[PAM_RIG_SYNC_QUEUE]; /* 1, 2, ...: the SYNC's number */
	unsigned sync_q_head, sync_q_len;
	uint64_t drops_seen;  /* socket receive-queue drops already acted on */
	bool resync_pending;
	uint8_t sync_counter;
	bool have_prev_x;
	double prev_x_m;
	int64_t prev_sample_sync_ns;
	uint64_t prev_sample_seq;
	struct pam_rig_sample ring[PAM_RIG_SAMPLE_RING];
	/* error state from error frames */
	bool err_bus_off, err_passive, err_warning;
	/* edges */
	bool was_lost, was_bus_off, was_passive, was_stale;
	struct pam_can_socket sock; /* last: large receive buffers */
};

int pam_rig_master_create(const struct pam_can_config *cfg, struct pam_rig_master **out,
			  char *msg, size_t msglen)
{
	if (pam_can_config_validate(cfg, msg, msglen))
		return -EINVAL;
	struct pam_rig_master *m = calloc(1, sizeof *m);
	if (!m) {
		snprintf(msg, msglen, "rig master: out of memory");
		return -ENOMEM;
	}
	memset(m, 0, sizeof *m); /* pre-fault every page before the RT loop */
	m->cfg = *cfg;
	pam_can_config_to_map(cfg, &m->map);
	m->sock.fd = -1;
	m->st.node_state = PAM_CO_STATE_UNKNOWN;
	*out = m;
	return 0;
}

void pam_rig_master_destroy(struct pam_rig_master *m)
{
	if (!m)
		return;
	if (m->have_socket)
		pam_can_close(&m->sock);
	free(m);
}

int pam_rig_master_open(struct pam_rig_master *m, char *msg, size_t msglen)
{
	struct pam_can_open_opts o = {
		.iface = m->cfg.iface,
		.fd_frames = m->cfg.fd,
		.err_mask = PAM_CAN_ERR_MASK_DEFAULT,
		/* seconds of traffic: a stalled loop must not lose the node's answers */
		.rcvbuf_bytes = PAM_RIG_RCVBUF_BYTES,
	};
	if (!m->cfg.rx_all) {
		canid_t n = m->map.node_id;
		o.ids[o.n_ids++] = PAM_CO_FC_EMCY + n;
		o.ids[o.n_ids++] = PAM_CO_FC_TPDO1 + n;
		o.ids[o.n_ids++] = PAM_CO_FC_TPDO2 + n;
		o.ids[o.n_ids++] = PAM_CO_FC_HEARTBEAT + n;
	}
	if (pam_can_open(&m->sock, &o, msg, msglen))
		return -1;
	m->have_socket = true;
	return 0;
}

void pam_rig_master_start(struct pam_rig_master *m, int64_t now_ns)
{
	m->started = true;
	m->start_ns = now_ns;
	m->nmt_pending = true;
	m->nmt_now = true;
}

const struct pam_rig_measurement *pam_rig_master_measurement(const struct pam_rig_master *m)
{
	return &m->meas;
}

const struct pam_rig_status *pam_rig_master_status(const struct pam_rig_master *m)
{
	return &m->st;
}

const struct pam_can_config *pam_rig_master_config(const struct pam_rig_master *m)
{
	return &m->cfg;
}

unsigned pam_rig_master_samples(const struct pam_rig_master *m, uint64_t *cursor,
				struct pam_rig_sample *out, unsigned max)
{
	uint64_t newest = m->meas.samples, from = *cursor + 1;
	if (newest >= PAM_RIG_SAMPLE_RING && from <= newest - PAM_RIG_SAMPLE_RING)
		from = newest - PAM_RIG_SAMPLE_RING + 1; /* overwritten: skip to the oldest kept */
	unsigned n = 0;
	for (uint64_t s = from; s <= newest && n < max; s++)
		out[n++] = m->ring[s % PAM_RIG_SAMPLE_RING];
	if (n)
		*cursor = out[n - 1].seq;
	return n;
}

static void reject(struct pam_rig_master *m, int rc)
{
	int r = rc < 0 ? -rc : rc;
	if (r <= 0 || r >= PAM_CO_REJECT_COUNT)
		r = PAM_CO_REJECT_VALUE;
	m->st.c.rx_rejected[r]++;
	m->st.c.rx_rejected_total++;
}

static void handle_error_frame(struct pam_rig_master *m, const struct canfd_frame *f)
{
	struct pam_can_error_info e;
	if (pam_can_parse_error_frame(f, &e))
		return;
	m->st.c.error_frames++;
	if (e.bus_error || e.protocol)
		m->st.c.bus_errors++;
	if (e.have_counters) {
		m->st.tec = e.tec;
		m->st.rec = e.rec;
	}
	if (e.restarted) {
		/* the controller left bus-off and restarted error active */
		m->err_bus_off = false;
		m->err_passive = false;
		m->err_warning = false;
	}
	/* a controller-state frame reports the state it entered, up or down
	 * (passive -> warning is a frame with only the warning bits) */
	if (e.active || e.warning || e.passive) {
		m->err_passive = e.passive;
		m->err_warning = e.warning || e.passive;
	}
	if (e.bus_off)
		m->err_bus_off = true;
}

static void handle_tpdo2(struct pam_rig_master *m, const struct canfd_frame *f, int64_t now_ns)
{
	struct pam_co_inputs in;
	int rc = pam_co_decode_tpdo2(&m->map, f, &in);
	if (rc) {
		reject(m, rc);
		return;
	}
	struct pam_rig_measurement *ms = &m->meas;
	double x = pam_can_position_to_contraction_m(&m->cfg, in.position_m);
	int64_t t;
	uint64_t seq;
	if (m->sync_q_len) {
		t = m->sync_q[m->sync_q_head];
		seq = m->sync_q_seq[m->sync_q_head];
		m->sync_q_head = (m->sync_q_head + 1) % PAM_RIG_SYNC_QUEUE;
		m->sync_q_len--;
	} else { /* an answer to no SYNC we know of: the newest one's time */
		t = m->last_sync_ns ? m->last_sync_ns : now_ns;
		seq = m->st.c.syncs;
	}
	/* the time step: between the SYNCs' send times (a real node samples when
	 * the SYNC arrives), or a fixed one per SYNC (velocity_period_ms, e.g.
	 * against pamrig-emu stepping its plant by a fixed period per SYNC) */
	double dt = m->cfg.velocity_period_ms > 0
			    ? (double)(seq - m->prev_sample_seq) * m->cfg.velocity_period_ms * 1e-3
			    : (double)(t - m->prev_sample_sync_ns) * 1e-9;
	if (m->have_prev_x && t > m->prev_sample_sync_ns && seq > m->prev_sample_seq) {
		double raw_v = (x - m->prev_x_m) / dt;
		double tau = m->cfg.velocity_filter_ms * 1e-3;
		double a = dt / (tau + dt);
		ms->v_m_s += a * (raw_v - ms->v_m_s); /* first-order low pass */
	}
	/* a second sample for the same SYNC replaces the first as the base of
	 * the next difference (else the next one would span two steps) */
	m->prev_x_m = x;
	if (!m->have_prev_x || (t > m->prev_sample_sync_ns && seq > m->prev_sample_seq)) {
		m->prev_sample_sync_ns = t;
		m->prev_sample_seq = seq;
	}
	m->have_prev_x = true;
	ms->valid = true;
	ms->samples++;
	ms->sample_sync_ns = t;
	ms->sample_t_s = m->cfg.velocity_period_ms > 0
				 ? (double)seq * m->cfg.velocity_period_ms * 1e-3
				 : (double)t * 1e-9;
	ms->received_ns = now_ns;
	ms->p_Pa = pam_can_pressure_to_abs_Pa(&m->cfg, in.pressure_Pa);
	ms->x_m = x;
	ms->arm_m = m->cfg.lever_K * x;
	ms->arm_v_m_s = m->cfg.lever_K * ms->v_m_s;
	memcpy(ms->raw, in.raw, sizeof ms->raw);
	m->ring[ms->samples % PAM_RIG_SAMPLE_RING] = (struct pam_rig_sample){
		ms->samples, t, now_ns, ms->p_Pa, ms->x_m, ms->v_m_s };
	m->st.syncs_since_tpdo2 = 0;
	m->st.c.tpdo2++;
}

void pam_rig_master_handle_frame(struct pam_rig_master *m, const struct canfd_frame *f,
				 int64_t now_ns)
{
	m->st.c.rx_frames++;
	if (f->can_id & CAN_ERR_FLAG) {
		handle_error_frame(m, f);
		return;
	}
	struct pam_co_msg msg;
	int rc = pam_co_parse(&m->map, f, &msg);
	if (rc) {
		reject(m, rc);
		return;
	}
	switch (msg.kind) {
	case PAM_CO_KIND_HEARTBEAT:
		m->st.c.heartbeats++;
		m->st.node_seen = true;
		m->st.last_heartbeat_ns = now_ns;
		m->st.node_state = msg.u.state;
		if (msg.u.state != PAM_CO_STATE_OPERATIONAL)
			m->sync_q_len = 0; /* no PDOs outside operational: nothing will answer */
		if (msg.u.state == PAM_CO_STATE_BOOTUP) {
			m->st.c.bootups++;
			m->nmt_pending = true; /* a (re)booted node: start it at once */
			m->nmt_now = true;
		} else if (msg.u.state == PAM_CO_STATE_PREOP) {
			m->nmt_pending = true; /* rate-limited by nmt_retry_ms */
		} else {
			m->nmt_pending = false; /* operational, or stopped on purpose */
			m->nmt_now = false;
		}
		break;
	case PAM_CO_KIND_TPDO1: {
		struct pam_co_inputs in;
		rc = pam_co_decode_tpdo1(&m->map, f, &in);
		if (rc) {
			reject(m, rc);
			break;
		}
		m->meas.di_valid = true;
		m->meas.digital_inputs = in.digital;
		m->meas.lower_stop = in.lower_stop;
		m->meas.upper_stop = in.upper_stop;
		m->meas.damper_feedback = in.damper;
		m->st.c.tpdo1++;
		break;
	}
	case PAM_CO_KIND_TPDO2:
		handle_tpdo2(m, f, now_ns);
		break;
	case PAM_CO_KIND_EMCY:
		m->st.c.emcys++;
		m->st.emcy_code = msg.u.emcy.code;
		m->st.emcy_register = msg.u.emcy.error_register;
		m->st.emcy_active = msg.u.emcy.code != 0;
		m->st.emcy_ns = now_ns;
		break;
	default: /* NMT, SYNC, RPDOs: another master on the bus, or rx_filter = all */
		m->st.c.rx_unexpected++;
		break;
	}
}

void pam_rig_master_link(struct pam_rig_master *m, bool down)
{
	m->st.link_down = down;
}

void pam_rig_master_update(struct pam_rig_master *m, int64_t now_ns)
{
	struct pam_rig_status *st = &m->st;
	if (!m->started)
		pam_rig_master_start(m, now_ns);
	int64_t ref = st->node_seen ? st->last_heartbeat_ns : m->start_ns;
	st->heartbeat_lost = now_ns - ref > (int64_t)m->cfg.heartbeat_timeout_ms * 1000000;
	st->pdo_stale = st->syncs_since_tpdo2 >= m->cfg.pdo_stale_syncs;
	st->bus_off = m->err_bus_off || st->link_down;
	st->error_passive = m->err_passive;
	st->error_warning = m->err_warning;
	st->error_state = st->bus_off ? PAM_CAN_BUS_OFF
			: st->error_passive ? PAM_CAN_ERROR_PASSIVE
			: st->error_warning ? PAM_CAN_ERROR_WARNING
					    : PAM_CAN_ERROR_ACTIVE;
	st->ready = st->node_state == PAM_CO_STATE_OPERATIONAL && m->meas.valid &&
		    !st->heartbeat_lost && !st->pdo_stale && !st->bus_off;
	st->c.heartbeat_losses += st->heartbeat_lost && !m->was_lost;
	st->c.bus_offs += st->bus_off && !m->was_bus_off;
	st->c.error_passives += st->error_passive && !m->was_passive;
	st->c.stale_events += st->pdo_stale && !m->was_stale;
	m->was_lost = st->heartbeat_lost;
	m->was_bus_off = st->bus_off;
	m->was_passive = st->error_passive;
	m->was_stale = st->pdo_stale;
	if (m->have_socket)
		st->sock = m->sock.st;
}

int pam_rig_master_build_tx(struct pam_rig_master *m, const struct pam_rig_command *cmd,
			    int64_t now_ns, struct canfd_frame out[PAM_RIG_TX_MAX],
			    int *bad_command)
{
	int n = 0;
	*bad_command = 0;
	if (!m->started)
		pam_rig_master_start(m, now_ns);
	if (m->nmt_pending &&
	    (m->nmt_now || now_ns - m->last_nmt_ns >= (int64_t)m->cfg.nmt_retry_ms * 1000000)) {
		pam_co_encode_nmt(&out[n++], PAM_CO_NMT_START, m->map.node_id);
		m->sync_q_len = 0; /* SYNCs before the start go unanswered */
		m->nmt_pending = false;
		m->nmt_now = false;
		m->last_nmt_ns = now_ns;
		m->st.c.nmt_starts++;
	}
	struct pam_co_outputs o = { .valve = cmd->valve_mode, .u = cmd->valve_u,
				    .damper = cmd->damper };
	if (!(o.u >= -1.0 && o.u <= 1.0)) {
		*bad_command = -PAM_CO_REJECT_RANGE;
		o.u = 0.0;
		if (o.valve == PAM_CO_VALVE_PROPORTIONAL)
			o.valve = PAM_CO_VALVE_HOLD;
	}
	int rc = pam_co_encode_rpdo1(&m->map, &out[n], &o);
	if (rc) {
		*bad_command = rc;
		o.valve = PAM_CO_VALVE_HOLD; /* both ports closed: always encodable */
		rc = pam_co_encode_rpdo1(&m->map, &out[n], &o);
	}
	n++;
	rc = pam_co_encode_rpdo2(&m->map, &out[n], &o);
	if (rc) { /* u was checked above: only a config error gets here */
		*bad_command = rc;
		o.u = 0.0;
		pam_co_encode_rpdo2(&m->map, &out[n], &o);
	}
	n++;
	uint8_t counter = 0;
	if (m->cfg.sync_counter) {
		m->sync_counter = m->sync_counter >= m->cfg.sync_counter ? 1 : m->sync_counter + 1;
		counter = m->sync_counter;
	}
	pam_co_encode_sync(&out[n++], counter);
	return n;
}

void pam_rig_master_sync_sent(struct pam_rig_master *m, int64_t now_ns)
{
	unsigned keep = m->cfg.pdo_stale_syncs < PAM_RIG_SYNC_QUEUE ? m->cfg.pdo_stale_syncs
								     : PAM_RIG_SYNC_QUEUE;
	while (m->sync_q_len >= keep) { /* unanswered this long: the answer is lost */
		m->sync_q_head = (m->sync_q_head + 1) % PAM_RIG_SYNC_QUEUE;
		m->sync_q_len--;
	}
	unsigned tail = (m->sync_q_head + m->sync_q_len) % PAM_RIG_SYNC_QUEUE;
	m->sync_q[tail] = now_ns;
	m->sync_q_seq[tail] = m->st.c.syncs + 1; /* this SYNC's number */
	m->sync_q_len++;
	m->last_sync_ns = now_ns;
	m->st.syncs_since_tpdo2++;
	m->st.c.syncs++;
}

int pam_rig_master_rx(struct pam_rig_master *m, int64_t now_ns)
{
	if (!m->have_socket)
		return -EBADF;
	int total = 0, rc = 0, b;
	for (b = 0; b < PAM_RIG_RX_BUDGET; b++) {
		int n = pam_can_recv_batch(&m->sock);
		if (n == -ENETDOWN) {
			pam_rig_master_link(m, true);
			continue;
		}
		if (n < 0) {
			rc = n;
			break;
		}
		for (int i = 0; i < n; i++)
			pam_rig_master_handle_frame(m, &m->sock.rx[i], now_ns);
		total += n;
		if (n < PAM_CAN_RX_BATCH)
			break;
	}
	if (b == PAM_RIG_RX_BUDGET)
		m->st.c.rx_budget_hits++;
	/* The kernel dropped frames (receive queue full): answers may be lost, and
	 * the SYNC queue would credit every later sample to too old a SYNC. Once
	 * the backlog is drained, start over: later answers belong to later SYNCs. */
	if (m->sock.st.rx_queue_drops != m->drops_seen) {
		m->drops_seen = m->sock.st.rx_queue_drops;
		m->resync_pending = true;
	}
	if (m->resync_pending && b < PAM_RIG_RX_BUDGET) {
		m->resync_pending = false;
		m->sync_q_len = 0;
		m->st.c.sample_resyncs++;
	}
	pam_rig_master_update(m, now_ns);
	return rc ? rc : total;
}

int pam_rig_master_tx(struct pam_rig_master *m, const struct pam_rig_command *cmd,
		      int64_t now_ns)
{
	struct canfd_frame f[PAM_RIG_TX_MAX];
	int bad = 0;
	if (!m->have_socket)
		return -EBADF;
	int n = pam_rig_master_build_tx(m, cmd, now_ns, f, &bad);
	int sent = 0;
	for (int i = 0; i < n; i++) {
		int rc = pam_can_send(&m->sock, &f[i], m->cfg.fd);
		if (rc == 0) {
			sent++;
			pam_rig_master_link(m, false);
			canid_t id = f[i].can_id;
			if (id == PAM_CO_FC_RPDO1 + m->map.node_id)
				m->st.c.rpdo1++;
			else if (id == PAM_CO_FC_RPDO2 + m->map.node_id)
				m->st.c.rpdo2++;
		} else if (rc == 1) {
			m->st.c.tx_drops++;
		} else {
			if (rc == -ENETDOWN)
				pam_rig_master_link(m, true);
			m->st.c.tx_errors++;
		}
	}
	/* counted even if it was dropped: pdo_stale measures the data's age in
	 * periods, and a SYNC that never reached the node makes it no younger */
	pam_rig_master_sync_sent(m, now_ns);
	m->st.bus_off = m->err_bus_off || m->st.link_down;
	m->st.sock = m->sock.st;
	return bad ? bad : sent;
}
