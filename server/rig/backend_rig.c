/* RT-SAFE (every op but open and close, and hil_rig_backend_attach) */
/* backend_rig.c - the rig backend: a physical rig over CANopen (libpamcan's
 * rig master), the model beside it as its twin. See hil_backend.h. */

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "backend_rig.h"
#include "can_config.h"
#include "hil_core.h"
#include "rig_master.h"

/* a real rig's load cannot be changed by a sample (the twin's could); the
 * noise fault is the model's sensors' (a rig's have noise of their own) */
#define RIG_FAULTS ((1u << HIL_FAULT_CLEAR) | (1u << HIL_FAULT_SENSOR_BIAS) | \
		    (1u << HIL_FAULT_SENSOR_STUCK))

/* the backend's own state (hil_backend.state) */
struct rig_state {
	struct pam_rig_master *master;
	uint64_t samples_seen;          /* TPDO2 samples already handed to the core */
	struct hil_rig_inputs in;       /* this period's, from read() or feed() */
	double x_prev_m, v_prev_m_s;    /* the newest sample's, for the differences */
	bool have_prev;
	double t_sample_s;              /* the newest sample's t_sample_s */
};

static struct rig_state *state_of(const struct hil_core *c)
{
	return c->backend.state;
}

static int64_t mono_ns(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

int hil_rig_backend_attach(struct hil_backend *b, struct pam_rig_master *m, char *msg, size_t msglen)
{
	struct rig_state *r = calloc(1, sizeof *r);
	if (r == NULL) {
		pam_rig_master_destroy(m);
		snprintf(msg, msglen, "out of memory for the rig backend's state");
		return -1;
	}
	r->master = m;
	b->state = r;
	return 0;
}

void hil_rig_backend_feed(struct hil_backend *b, const struct hil_rig_inputs *in)
{
	struct rig_state *r = b->state;
	r->in = *in;
}

/* the node's boot-up and heartbeat timers start once the socket is open */
static int rig_open(struct hil_backend *b, const void *hw_config, char *msg, size_t msglen)
{
	const struct pam_can_config *can = hw_config;
	struct pam_rig_master *m;
	if (pam_rig_master_create(can, &m, msg, msglen) != 0 ||
	    hil_rig_backend_attach(b, m, msg, msglen) != 0)
		return -1;
	if (pam_rig_master_open(m, msg, msglen) != 0)
		return -1;
	pam_rig_master_start(m, mono_ns());
	snprintf(msg, msglen, "CANopen node %u on %s", can->node_id, can->iface);
	return 0;
}

static void rig_close(struct hil_backend *b)
{
	struct rig_state *r = b->state;
	if (r != NULL)
		pam_rig_master_destroy(r->master);
	free(r);
	b->state = NULL;
}

/* Drain the CAN socket and keep the newest measurement and the bus / node
 * state for the period. Non-blocking (rig_master.h). */
static void rig_read(struct hil_backend *b, int64_t now_ns, struct hil_backend_status *bst)
{
	struct rig_state *r = b->state;
	pam_rig_master_rx(r->master, now_ns);
	const struct pam_rig_measurement *m = pam_rig_master_measurement(r->master);
	const struct pam_rig_status *st = pam_rig_master_status(r->master);
	struct hil_rig_inputs *in = &r->in;
	in->valid = m->valid && m->samples != r->samples_seen;
	r->samples_seen = m->samples;
	in->x_m = m->x_m;
	in->p_Pa = m->p_Pa;
	in->v_valid = m->valid;
	in->v_m_s = m->v_m_s;
	in->t_sample_s = m->sample_t_s;
	in->heartbeat_lost = st->heartbeat_lost;
	in->bus_off = st->bus_off;
	in->error_passive = st->error_passive;
	in->pdo_stale = st->pdo_stale;
	bst->frames_rejected = st->c.rx_rejected_total + st->c.rx_unexpected;
}

static void rig_write(struct hil_backend *b, const struct pam_inputs *a, int64_t now_ns)
{
	struct rig_state *r = b->state;
	struct pam_rig_command rc = {.valve_mode = a->valve, .valve_u = a->valve_u,
				     .damper = a->damper_engaged};
	pam_rig_master_tx(r->master, &rc, now_ns);
}

/* Only x and p are measured; x' from the CAN side (differentiated over the
 * SYNC times of the samples) or else a backward difference here; x'' is left
 * to the safety layer (accel_valid false). */
static void rig_measure(struct hil_core *c, const struct hil_period_in *in,
			struct hil_measurement *m)
{
	(void)in;
	struct rig_state *r = state_of(c);
	const struct hil_rig_inputs *rig = &r->in;
	double dt = c->cfg.period_s;
	if (!rig->valid && !r->have_prev) {
		/* no sensor sample yet: the twin's rest, and the sample says it is
		 * not measured (else it would read 0 Pa absolute) */
		hil_measure_model(c, m);
		m->accel_valid = false;
		return;
	}
	m->x_m = rig->x_m;
	m->p_Pa = rig->p_Pa;
	if (rig->v_valid)
		m->v_m_s = rig->v_m_s;
	else
		m->v_m_s = r->have_prev ? (rig->x_m - r->x_prev_m) / dt : 0.0;
	m->a_m_s2 = r->have_prev ? (m->v_m_s - r->v_prev_m_s) / dt : 0.0;
	m->accel_valid = false;
	if (rig->valid) {
		r->x_prev_m = m->x_m;
		r->v_prev_m_s = m->v_m_s;
		r->have_prev = true;
		r->t_sample_s = rig->t_sample_s;
	}
	m->measured = r->have_prev;
}

/* the sample carries the rig's newest measurement: the next one is the
 * next period's */
static void rig_measure_after_step(struct hil_core *c, struct hil_measurement *m)
{
	(void)c;
	(void)m;
}

/* The monitors differentiate v over the samples' own times (the base the
 * CAN side differentiated x on), not over periods: answers that come late
 * and several in one period (a node that lags, then catches up) would read
 * as a jump in acceleration, a false load drop. A period without a new
 * sample has dt = 0 (no estimate). */
static void rig_safety_inputs(const struct hil_core *c, const struct hil_period_in *in,
			      const struct hil_measurement *m, struct pam_safety_inputs *si)
{
	const struct rig_state *r = state_of(c);
	si->t_s = r->t_sample_s;
	si->deadline_missed = hil_deadline_missed_wall(c, in, si->command_age_s);
	si->residual_x_m = m->x_m - c->plant_out.x_m;
	si->can_heartbeat_lost = r->in.heartbeat_lost;
	si->can_bus_off = r->in.bus_off;
	si->can_error_passive = r->in.error_passive;
	si->can_pdo_stale = r->in.pdo_stale;
}

const struct hil_backend_ops hil_backend_rig = {
	.name = "rig",
	.mode = HIL_MODE_RIG,
	.steps_on_request = false,
	.plant_resettable = false, /* a real rig's arm is not reset by software */
	.faults_possible = RIG_FAULTS,
	.needs_security = true,    /* whoever reaches the DDS domain could move it */
	.has_can_bus = true,
	.measures_sensors = true,
	.open_phase = "rig master",
	.open = rig_open,
	.close = rig_close,
	.read = rig_read,
	.write = rig_write,
	.measure = rig_measure,
	.measure_after_step = rig_measure_after_step,
	.command_age_s = hil_command_age_wall_s,
	.safety_inputs = rig_safety_inputs,
};
