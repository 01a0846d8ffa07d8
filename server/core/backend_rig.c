/* RT-SAFE (every op but open and close) */
/* backend_rig.c - the rig backend: a physical rig over CANopen (libpamcan's
 * rig master), the model beside it as its twin. See hil_backend.h. */

#include <stdio.h>
#include <time.h>

#include "backend_impl.h"
#include "can_config.h"
#include "rig_master.h"

/* a real rig's load cannot be changed by a sample (the twin's could); the
 * noise fault is the model's sensors' (a rig's have noise of their own) */
#define RIG_FAULTS ((1u << HIL_FAULT_CLEAR) | (1u << HIL_FAULT_SENSOR_BIAS) | \
		    (1u << HIL_FAULT_SENSOR_STUCK))

static int64_t mono_ns(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

/* the node's boot-up and heartbeat timers start once the socket is open */
static int rig_open(struct hil_backend *b, const struct pam_can_config *can, char *msg,
		    size_t msglen)
{
	if (pam_rig_master_create(can, &b->rig, msg, msglen) != 0 ||
	    pam_rig_master_open(b->rig, msg, msglen) != 0)
		return -1;
	pam_rig_master_start(b->rig, mono_ns());
	b->rig_samples_seen = 0;
	snprintf(msg, msglen, "CANopen node %u on %s", can->node_id, can->iface);
	return 0;
}

static void rig_close(struct hil_backend *b)
{
	pam_rig_master_destroy(b->rig);
	b->rig = NULL;
}

/* Drain the CAN socket and hand the newest measurement and the bus / node
 * state to the core. Non-blocking (rig_master.h). */
static void rig_read(struct hil_backend *b, int64_t now_ns, struct hil_rig_inputs *r,
		     struct hil_backend_status *bst)
{
	pam_rig_master_rx(b->rig, now_ns);
	const struct pam_rig_measurement *m = pam_rig_master_measurement(b->rig);
	const struct pam_rig_status *st = pam_rig_master_status(b->rig);
	r->valid = m->valid && m->samples != b->rig_samples_seen;
	b->rig_samples_seen = m->samples;
	r->x_m = m->x_m;
	r->p_Pa = m->p_Pa;
	r->v_valid = m->valid;
	r->v_m_s = m->v_m_s;
	r->t_sample_s = m->sample_t_s;
	r->heartbeat_lost = st->heartbeat_lost;
	r->bus_off = st->bus_off;
	r->error_passive = st->error_passive;
	r->pdo_stale = st->pdo_stale;
	bst->frames_rejected = st->c.rx_rejected_total + st->c.rx_unexpected;
}

static void rig_write(struct hil_backend *b, const struct pam_inputs *a, int64_t now_ns)
{
	struct pam_rig_command rc = {.valve_mode = a->valve, .valve_u = a->valve_u,
				     .damper = a->damper_engaged};
	pam_rig_master_tx(b->rig, &rc, now_ns);
}

/* Only x and p are measured; x' from the CAN side (differentiated over the
 * SYNC times of the samples) or else a backward difference here; x'' is left
 * to the safety layer (accel_valid false). */
static void rig_measure(struct hil_core *c, const struct hil_period_in *in,
			struct hil_measurement *m)
{
	const struct hil_rig_inputs *rig = &in->rig;
	double dt = c->cfg.period_s;
	if (!rig->valid && !c->meas_have_prev) {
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
		m->v_m_s = c->meas_have_prev ? (rig->x_m - c->meas_x_prev_m) / dt : 0.0;
	m->a_m_s2 = c->meas_have_prev ? (m->v_m_s - c->meas_v_prev_m_s) / dt : 0.0;
	m->accel_valid = false;
	if (rig->valid) {
		c->meas_x_prev_m = m->x_m;
		c->meas_v_prev_m_s = m->v_m_s;
		c->meas_have_prev = true;
		c->meas_t_s = rig->t_sample_s;
	}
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
	si->t_s = c->meas_t_s;
	si->deadline_missed = hil_deadline_missed_wall(c, in, si->command_age_s);
	si->residual_x_m = m->x_m - c->plant_out.x_m;
}

const struct hil_backend_ops hil_backend_rig = {
	.name = "rig",
	.steps_on_request = false,
	.plant_resettable = false, /* a real rig's arm is not reset by software */
	.faults_possible = RIG_FAULTS,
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
