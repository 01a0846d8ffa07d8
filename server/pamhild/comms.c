/* comms.c - pamhild's comms thread: one DDS waitset over every reader.
 * The readers let in only this server's rig (a topic filter; another rig's
 * sample is counted as unknown_rig and does nothing else). Each sample is
 * validated (validate.c) and, if good, pushed into the ring of the RT
 * thread; a bad one is counted by cause and logged (rate-limited) and never
 * reaches the plant. Lockstep step requests wait here until the commands
 * they name have arrived, so that the RT thread applies exactly those; a
 * request refused here is answered here. The thread runs on the non-RT core
 * with normal priority. In lockstep with [rt] lockstep_thread = dds the
 * readers' listeners do the same on Cyclone's receive thread as samples
 * arrive, and run a released step right there (on_input_available).
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "comms.h"
#include "pamhil_security.h"

#define TAKE_MAX 32

_Static_assert(HIL_FAULT_LOAD_SEPARATION == pamhil_FAULT_LOAD_SEPARATION &&
	       HIL_FAULT_CLEAR == pamhil_FAULT_CLEAR && HIL_FAULT_SENSOR_NOISE == pamhil_FAULT_SENSOR_NOISE &&
	       HIL_FAULT_KIND_COUNT == pamhil_FAULT_KIND_COUNT &&
	       HIL_SENSOR_POSITION == pamhil_SENSOR_POSITION,
	       "hil_core and the IDL must number faults alike");
_Static_assert((int)PAM_VALVE_PROPORTIONAL == pamhil_VALVE_PROPORTIONAL &&
	       (int)PAM_VALVE_HOLD == pamhil_VALVE_HOLD, "valve modes: plant and IDL alike");
_Static_assert((int)PAM_CAUSE_COUNT == pamhil_CAUSE_COUNT, "trip causes: safety and IDL alike");
_Static_assert(sizeof(((pamhil_ServerStatus *)0)->rejected) / sizeof(((pamhil_ServerStatus *)0)->rejected[0]) ==
		       sizeof(((struct server *)0)->rejected) / sizeof(((struct server *)0)->rejected[0]),
	       "one counter per REJECT_* cause, as ServerStatus.rejected[] carries them");

static void count_reject(struct server *s, const struct validate_result *r)
{
	server_count_reject(s, r->cause, r->msg);
}

static bool push_or_count(struct server *s, struct spsc_ring *ring, const void *elem, const char *what)
{
	if (!spsc_ring_push(ring, elem)) {
		struct validate_result r = {.cause = pamhil_REJECT_MAILBOX_FULL};
		snprintf(r.msg, sizeof r.msg, "%s: mailbox to the RT thread is full (%zu)", what,
			 spsc_ring_capacity(ring));
		count_reject(s, &r);
		return false;
	}
	return true;
}

/* An accepted input for the MCAP recording and the black box (the
 * publisher writes it): only when one of them is on; never blocks. */
static void log_input(struct server *s, int topic, const void *sample)
{
	if (!atomic_load_explicit(&s->log_inputs, memory_order_relaxed))
		return;
	struct input_log_msg m = {.topic = topic, .t_ns = server_now_ns()};
	if (topic == PAMHIL_TOPIC_OPERATOR_INPUT)
		m.u.op = *(const pamhil_OperatorInput *)sample;
	else
		m.u.dist = *(const pamhil_Disturbance *)sample;
	if (!spsc_ring_push(&s->input_log_ring, &m))
		atomic_fetch_add(&s->inputs_unlogged, 1);
}

static void refuse_command(struct server *s, struct comms_seqs *q, uint64_t seq,
			   const struct validate_result *r)
{
	count_reject(s, r);
	q->refused = seq;
	q->refused_cause = r->cause;
}

static void on_valve(struct server *s, const pamhil_ValveCommand *v, const dds_sample_info_t *info)
{
	struct comms *c = s->comms;
	struct validate_result r;
	if (!validate_valve_sample(v, info->publication_handle, server_now_ns(), &c->limits, &c->valve_seqs,
				   &r)) {
		refuse_command(s, &c->gate.valve, v->seq, &r);
		return;
	}
	if (r.resend) /* in its ring already (gate.valve.pushed): the step gate sees it here */
		return;
	/* gaps in a writer's seqs: commands superseded before this thread saw them (see server.h) */
	if (r.gap > 0)
		atomic_fetch_add(&s->commands_unseen, r.gap);
	struct hil_valve_cmd cmd = {.seq = v->seq, .source_time_ns = v->source_time_ns,
				    .mode = v->mode, .u = v->u};
	atomic_store(&s->deadline_missed, false);
	if (!push_or_count(s, &s->valve_ring, &cmd, "ValveCommand")) {
		c->gate.valve.refused = v->seq;
		c->gate.valve.refused_cause = pamhil_REJECT_MAILBOX_FULL;
		return;
	}
	c->gate.valve.pushed = v->seq;
}

static void on_operator(struct server *s, const pamhil_OperatorInput *o, const dds_sample_info_t *info)
{
	struct comms *c = s->comms;
	struct validate_result r;
	if (!validate_operator_sample(o, info->publication_handle, server_now_ns(), &c->limits,
				      &c->operator_seqs, &r)) {
		refuse_command(s, &c->gate.op, o->seq, &r);
		return;
	}
	if (r.resend)
		return;
	struct hil_operator_cmd cmd = {.seq = o->seq, .force_N = o->force_N};
	if (!push_or_count(s, &s->op_ring, &cmd, "OperatorInput")) {
		c->gate.op.refused = o->seq;
		c->gate.op.refused_cause = pamhil_REJECT_MAILBOX_FULL;
		return;
	}
	c->gate.op.pushed = o->seq;
	log_input(s, PAMHIL_TOPIC_OPERATOR_INPUT, o);
}

static void on_disturbance(struct server *s, const pamhil_Disturbance *d, const dds_sample_info_t *info)
{
	struct comms *c = s->comms;
	struct validate_result r;
	if (!validate_disturbance_sample(d, info->publication_handle, &c->limits, &c->disturbance_seqs, &r)) {
		count_reject(s, &r);
		return;
	}
	/* the echo a client waits for (ServerStatus.last_disturbance_seq), also
	 * for a resend: the client may not have seen the first echo */
	atomic_store(&s->last_disturbance_seq, d->seq);
	if (r.resend)
		return;
	struct hil_fault f = {.seq = d->seq, .kind = d->kind, .at_time_s = d->at_time_s,
			      .value = d->value, .channel = d->channel};
	server_log(1, "fault injected: kind %d value %g channel %d at %s%g s", (int)d->kind, d->value,
		   (int)d->channel, d->at_time_s < 0 ? "once (" : "", d->at_time_s < 0 ? -1.0 : d->at_time_s);
	if (push_or_count(s, &s->fault_ring, &f, "Disturbance"))
		log_input(s, PAMHIL_TOPIC_DISTURBANCE, d);
}

/* The publisher answers every ServerCommand in ServerStatus, in the order
 * they came: a recording request once it is carried out, any other now. */
static void to_publisher(struct server *s, const struct rec_request *rq)
{
	push_or_count(s, &s->rec_ring, rq, "ServerCommand");
}

static void answer_command(struct server *s, uint64_t seq, int cause, const char *reason)
{
	struct rec_request rq = {.seq = seq, .kind = REC_REQ_ANSWER, .status = cause < 0 ? 0 : -cause - 1};
	if (cause >= 0)
		snprintf(rq.reason, sizeof rq.reason, "%s", reason);
	to_publisher(s, &rq);
}

/* A ServerCommand resend (its writer's last seq again) is not carried out
 * again: the publisher answers it again with that command's answer. */
static bool command_resend(struct server *s, const pamhil_ServerCommand *cmd, uint64_t writer)
{
	struct seq_tracker *t = &s->comms->command_seqs;
	uint64_t last;
	if (seq_tracker_last(t, writer, &last) && last == cmd->seq && cmd->rig_id == s->cfg.rig_id) {
		struct rec_request rq = {.seq = cmd->seq, .kind = REC_REQ_REPEAT};
		to_publisher(s, &rq);
		return true;
	}
	if (!seq_tracker_accept(t, writer, cmd->seq)) { /* an older seq: carried out as before */
		seq_tracker_forget(t, writer);
		seq_tracker_accept(t, writer, cmd->seq);
	}
	return false;
}

static void on_server_command(struct server *s, const pamhil_ServerCommand *cmd, const dds_sample_info_t *info)
{
	struct validate_result r;
	if (command_resend(s, cmd, info->publication_handle))
		return;
	if (!validate_server_command(cmd, &s->comms->limits, &r)) {
		count_reject(s, &r);
		if (r.cause != pamhil_REJECT_UNKNOWN_RIG) /* that rig's server's to answer */
			answer_command(s, cmd->seq, r.cause, r.msg);
		return;
	}
	int ctrl;
	struct rec_request rq = {.seq = cmd->seq};
	switch (cmd->kind) {
	case pamhil_SERVER_SAFETY_RESET:
	case pamhil_SERVER_PLANT_RESET:
		ctrl = cmd->kind == pamhil_SERVER_SAFETY_RESET ? RT_CTRL_SAFETY_RESET : RT_CTRL_PLANT_RESET;
		if (push_or_count(s, &s->ctrl_ring, &ctrl, "ServerCommand")) {
			if (cmd->kind == pamhil_SERVER_SAFETY_RESET)
				server_log(1, "safety reset requested");
			answer_command(s, cmd->seq, -1, "");
		} else {
			answer_command(s, cmd->seq, pamhil_REJECT_MAILBOX_FULL,
				       "the mailbox to the RT thread is full");
		}
		break;
	case pamhil_SERVER_RECORD_START:
		rq.kind = REC_REQ_START;
		snprintf(rq.name, sizeof rq.name, "%s", cmd->arg);
		to_publisher(s, &rq);
		break;
	case pamhil_SERVER_RECORD_STOP:
		rq.kind = REC_REQ_STOP;
		to_publisher(s, &rq);
		break;
	}
	if (s->core.backend.ops->steps_on_request)
		sem_post(&s->step_sem); /* let a waiting RT thread see it with the next step */
}

/* A StepRequest refused: its reply says why (status = -cause - 1) and that
 * nothing was stepped (the plant's period and time as it is refused). From
 * the comms thread: the RT thread never sees a refused request. */
static void reply_refused(struct server *s, const pamhil_StepRequest *q, int cause)
{
	pamhil_StepReply m = {
		.rig_id = s->cfg.rig_id,
		.seq = q->seq,
		.period = atomic_load(&s->stats.periods),
		.t_sim_s = (double)atomic_load(&s->stats.t_sim_ns) * 1e-9,
		.status = -cause - 1,
	};
	dds_write(s->comms->wr_step_reply, &m);
}

/* A probe (periods 0): answered at once with where the plant is, nothing
 * stepped or counted. Its reply tells a client that its StepRequest writer
 * and its StepReply reader are both matched (docs/topics.md). */
static void reply_probe(struct server *s, const pamhil_StepRequest *q)
{
	pamhil_StepReply m = {
		.rig_id = s->cfg.rig_id,
		.seq = q->seq,
		.period = atomic_load(&s->stats.periods),
		.t_sim_s = (double)atomic_load(&s->stats.t_sim_ns) * 1e-9,
		.status = 0,
	};
	dds_write(s->comms->wr_step_reply, &m);
}

static void refuse_step(struct server *s, const pamhil_StepRequest *q, int reply_cause,
			const struct validate_result *r)
{
	count_reject(s, r);
	reply_refused(s, q, reply_cause);
}

bool step_gate_hold(struct step_gate *g, const pamhil_StepRequest *q, int64_t now_ns,
		    struct validate_result *r)
{
	if (g->n_pending >= COMMS_PENDING_STEPS) {
		r->cause = pamhil_REJECT_MAILBOX_FULL;
		snprintf(r->msg, sizeof r->msg, "StepRequest %llu: %d requests already wait for their commands",
			 (unsigned long long)q->seq, COMMS_PENDING_STEPS);
		return false;
	}
	g->pending[g->n_pending].req = *q;
	g->pending[g->n_pending].since_ns = now_ns;
	g->n_pending++;
	return true;
}

enum step_verdict step_gate_verdict(const struct step_gate *g, const struct comms_pending_step *p,
				    int64_t now_ns, int *reply_cause, struct validate_result *r)
{
	const pamhil_StepRequest *q = &p->req;
	if (q->valve_seq <= g->valve.pushed && q->operator_seq <= g->op.pushed)
		return STEP_GO;
	static const char *const names[2] = {"ValveCommand", "OperatorInput"};
	const uint64_t want[2] = {q->valve_seq, q->operator_seq};
	const struct comms_seqs *have[2] = {&g->valve, &g->op};
	for (int i = 0; i < 2; i++) {
		if (want[i] <= have[i]->pushed || want[i] != have[i]->refused)
			continue;
		r->cause = pamhil_REJECT_LOCKSTEP;
		snprintf(r->msg, sizeof r->msg, "StepRequest %llu: its %s seq %llu was refused (%s): not stepped",
			 (unsigned long long)q->seq, names[i], (unsigned long long)want[i],
			 pamhil_reject_name(have[i]->refused_cause));
		*reply_cause = have[i]->refused_cause;
		return STEP_REFUSED;
	}
	if (now_ns - p->since_ns <= COMMS_STEP_WAIT_NS)
		return STEP_WAIT;
	r->cause = pamhil_REJECT_LOCKSTEP;
	snprintf(r->msg, sizeof r->msg,
		 "StepRequest %llu: ValveCommand seq %llu / OperatorInput seq %llu not here after %.0f s: not stepped",
		 (unsigned long long)q->seq, (unsigned long long)q->valve_seq,
		 (unsigned long long)q->operator_seq, COMMS_STEP_WAIT_NS * 1e-9);
	*reply_cause = pamhil_REJECT_LOCKSTEP;
	return STEP_REFUSED;
}

/* A released step: run here, on this DDS thread ([rt] lockstep_thread =
 * dds: no hand-off, its PlantStates and reply written as they are made), or
 * handed to the RT thread. */
static void go_step(struct server *s, const pamhil_StepRequest *q)
{
	struct rt_step_request rq = {.seq = q->seq, .periods = q->periods,
				     .valve_seq = q->valve_seq, .operator_seq = q->operator_seq};
	if (s->cfg.lockstep_thread == LOCKSTEP_THREAD_DDS) {
		rt_lockstep_on_caller(s, &rq, publisher_drain);
		return;
	}
	if (push_or_count(s, &s->step_ring, &rq, "StepRequest"))
		sem_post(&s->step_sem);
	else
		reply_refused(s, q, pamhil_REJECT_MAILBOX_FULL);
}

/* Lockstep: a step goes once the commands it names are here; it is refused
 * (answered, not stepped) if one of them was refused or never comes. */
static void release_steps(struct server *s)
{
	struct step_gate *g = &s->comms->gate;
	unsigned kept = 0;
	int64_t now = server_now_ns();
	for (unsigned i = 0; i < g->n_pending; i++) {
		const pamhil_StepRequest *q = &g->pending[i].req;
		struct validate_result r;
		int cause;
		switch (step_gate_verdict(g, &g->pending[i], now, &cause, &r)) {
		case STEP_GO:
			go_step(s, q);
			break;
		case STEP_REFUSED:
			refuse_step(s, q, cause, &r);
			break;
		case STEP_WAIT:
			g->pending[kept++] = g->pending[i];
			break;
		}
	}
	g->n_pending = kept;
}

static void on_step(struct server *s, const pamhil_StepRequest *q)
{
	struct comms *c = s->comms;
	struct validate_result r;
	if (!validate_step_request(q, &c->limits, &r)) {
		/* another rig's request is that rig's server's to answer (the topic
		 * filter keeps them out; this is the validator's own check) */
		if (r.cause == pamhil_REJECT_UNKNOWN_RIG)
			count_reject(s, &r);
		else
			refuse_step(s, q, r.cause, &r);
		return;
	}
	if (q->periods == 0) {
		reply_probe(s, q);
		return;
	}
	if (!step_gate_hold(&c->gate, q, server_now_ns(), &r))
		refuse_step(s, q, r.cause, &r);
}

typedef void (*sample_fn)(struct server *s, const void *sample, const dds_sample_info_t *info);

static void drain(struct server *s, dds_entity_t rd, sample_fn fn)
{
	void *buf[TAKE_MAX] = {NULL};
	dds_sample_info_t info[TAKE_MAX];
	for (;;) {
		int n = dds_take(rd, buf, info, TAKE_MAX, TAKE_MAX);
		if (n <= 0)
			break;
		for (int i = 0; i < n; i++)
			if (info[i].valid_data)
				fn(s, buf[i], &info[i]);
		dds_return_loan(rd, buf, n);
		if (n < TAKE_MAX)
			break;
	}
}

static void fn_valve(struct server *s, const void *p, const dds_sample_info_t *i) { on_valve(s, p, i); }
static void fn_operator(struct server *s, const void *p, const dds_sample_info_t *i) { on_operator(s, p, i); }
static void fn_disturbance(struct server *s, const void *p, const dds_sample_info_t *i) { on_disturbance(s, p, i); }
static void fn_step(struct server *s, const void *p, const dds_sample_info_t *i) { (void)i; on_step(s, p); }
static void fn_server_cmd(struct server *s, const void *p, const dds_sample_info_t *i) { on_server_command(s, p, i); }

static void check_valve_status(struct server *s)
{
	struct comms *c = s->comms;
	uint32_t st = 0;
	if (dds_take_status(c->rd_valve, &st, DDS_REQUESTED_DEADLINE_MISSED_STATUS |
			    DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS) < 0)
		return;
	if (st & DDS_REQUESTED_DEADLINE_MISSED_STATUS) {
		dds_requested_deadline_missed_status_t d;
		if (dds_get_requested_deadline_missed_status(c->rd_valve, &d) == 0 && d.total_count_change > 0)
			atomic_store(&s->deadline_missed, true);
	}
	if (st & DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS) {
		dds_requested_incompatible_qos_status_t q;
		if (dds_get_requested_incompatible_qos_status(c->rd_valve, &q) == 0)
			server_log(0, "a ValveCommand writer has incompatible QoS (policy id %u): it must offer a "
				   "deadline <= the watchdog timeout (%.0f ms) and be reliable",
				   q.last_policy_id, s->cfg.safety.watchdog_timeout_s * 1e3);
	}
	if (st & DDS_SUBSCRIPTION_MATCHED_STATUS) {
		dds_subscription_matched_status_t m;
		if (dds_get_subscription_matched_status(c->rd_valve, &m) == 0) {
			if (m.current_count_change < 0)
				seq_tracker_forget(&c->valve_seqs, m.last_publication_handle);
			server_log(1, "controllers on ValveCommand: %u", m.current_count);
		}
	}
}

/* Every input reader once: the samples waiting, then the steps they release. */
static void service_inputs(struct server *s)
{
	struct comms *c = s->comms;
	drain(s, c->rd_valve, fn_valve);
	drain(s, c->rd_operator, fn_operator);
	drain(s, c->rd_disturbance, fn_disturbance);
	drain(s, c->rd_server_cmd, fn_server_cmd);
	drain(s, c->rd_step, fn_step);
	if (c->gate.n_pending > 0)
		release_steps(s);
}

static sample_fn input_fn(const struct comms *c, dds_entity_t rd)
{
	return rd == c->rd_valve ? fn_valve
	       : rd == c->rd_operator ? fn_operator
	       : rd == c->rd_disturbance ? fn_disturbance
	       : rd == c->rd_server_cmd ? fn_server_cmd
				  : fn_step;
}

/* Lockstep on the DDS thread: a listener on every input reader takes a
 * sample on Cyclone's receive thread the moment it is in, and a step it
 * releases runs and is answered there, so no thread is woken between a
 * StepRequest and its PlantState (as ddsperf's pong answers a ping). The
 * comms thread keeps the ValveCommand status, the 2 s wait of a held step
 * and a sweep every 20 ms for a sample that came before the listener; the
 * lock keeps the two threads apart (neither is the RT thread). */
static void on_input_available(dds_entity_t rd, void *arg)
{
	struct server *s = arg;
	struct comms *c = s->comms;
	pthread_mutex_lock(&c->lock);
	drain(s, rd, input_fn(c, rd)); /* only this reader: a take costs about a microsecond */
	if (c->gate.n_pending > 0)
		release_steps(s);
	pthread_mutex_unlock(&c->lock);
}

static bool inputs_on_listener(const struct server *s)
{
	return s->core.backend.ops->steps_on_request && s->cfg.lockstep_thread == LOCKSTEP_THREAD_DDS;
}

static void *comms_main(void *arg)
{
	struct server *s = arg;
	struct comms *c = s->comms;
	dds_attach_t triggered[8];
	pthread_setname_np(pthread_self(), "pamhil-comms");
	while (!atomic_load(&s->stop)) {
		dds_return_t n = dds_waitset_wait(c->waitset, triggered, 8, DDS_MSECS(20));
		if (n < 0) {
			/* blind to every command: stop (exit 1) rather than run on */
			server_log(0, "DDS waitset: %s: stopping", dds_strretcode(n));
			atomic_store(&s->failed, true);
			sem_post(&s->main_sem);
			break;
		}
		pthread_mutex_lock(&c->lock);
		/* the deadline status first: a miss left from before must not set
		 * the flag again after a fresh command has cleared it */
		check_valve_status(s);
		service_inputs(s);
		pthread_mutex_unlock(&c->lock);
	}
	return NULL;
}

/* An input reader: its samples wake the comms thread's waitset, or (lockstep
 * on the DDS thread) its listener, on_input_available. */
static dds_entity_t make_reader(struct server *s, struct comms *c, enum pamhil_topic_id id,
				dds_duration_t deadline)
{
	dds_entity_t rd = pamhil_create_reader(c->participant, &c->topics, id, deadline);
	if (rd < 0)
		return rd;
	if (inputs_on_listener(s))
		return rd; /* set_input_listeners, once every handle is known */
	dds_entity_t cond = dds_create_readcondition(rd, DDS_ANY_STATE);
	if (cond < 0)
		return cond;
	dds_return_t rc = dds_waitset_attach(c->waitset, cond, rd);
	return rc < 0 ? rc : rd;
}

static dds_return_t set_input_listeners(struct server *s, struct comms *c)
{
	const dds_entity_t rds[COMMS_INPUT_TOPICS] = {c->rd_valve, c->rd_operator, c->rd_disturbance,
						      c->rd_step, c->rd_server_cmd};
	dds_listener_t *l = dds_create_listener(s);
	if (l == NULL)
		return DDS_RETCODE_OUT_OF_RESOURCES;
	dds_lset_data_available(l, on_input_available);
	dds_return_t rc = DDS_RETCODE_OK;
	for (int i = 0; i < COMMS_INPUT_TOPICS && rc >= 0; i++)
		rc = dds_set_listener(rds[i], l);
	dds_delete_listener(l);
	return rc;
}

/* Cyclone's own complaint (a CYCLONEDDS_URI that is not there or not valid,
 * an interface or a port it refuses) is the cause of a failed set-up: caught
 * during the set-up to become part of the one line that says it failed.
 * Warnings go on to stderr as they would. */
struct dds_log_catch {
	atomic_uint errors;
	char first[240];
};

static void catch_dds_log(void *arg, const dds_log_data_t *d)
{
	struct dds_log_catch *k = arg;
	const char *m = d->message; /* after Cyclone's header (time, domain, thread) */
	int len = (int)d->size;
	while (len > 0 && (m[len - 1] == '\n' || m[len - 1] == ' '))
		len--;
	if (d->priority & (DDS_LC_FATAL | DDS_LC_ERROR)) {
		if (atomic_fetch_add(&k->errors, 1) == 0)
			snprintf(k->first, sizeof k->first, "%.*s", len, m);
	} else {
		server_log(0, "DDS: %.*s", len, m);
	}
}

/* A sample for another rig never enters this server's readers: it creates
 * no instance there, so the ValveCommand reader's DEADLINE (which DDS keeps
 * per instance, but reports per reader) can only ever be missed by this
 * rig's own controller, and no other rig's traffic fills a reader history.
 * It is still counted as unknown_rig. The rig_id key is the first member of
 * every input type. Runs in Cyclone's receive thread. */
_Static_assert(offsetof(pamhil_ValveCommand, rig_id) == 0 && offsetof(pamhil_OperatorInput, rig_id) == 0 &&
	       offsetof(pamhil_Disturbance, rig_id) == 0 && offsetof(pamhil_StepRequest, rig_id) == 0 &&
	       offsetof(pamhil_ServerCommand, rig_id) == 0, "rig_id first in every input type");

static bool rig_filter(const void *sample, void *arg)
{
	const struct comms_rig_filter *f = arg;
	struct server *s = f->s;
	uint32_t rig = *(const uint32_t *)sample;
	if (rig == s->cfg.rig_id)
		return true;
	uint64_t n = atomic_fetch_add(&s->rejected[pamhil_REJECT_UNKNOWN_RIG], 1) + 1;
	if (server_log_reject(n))
		server_log(1, "rejected (unknown_rig, %llu so far): %s.rig_id = %u: this server is rig %u",
			   (unsigned long long)n, f->topic, rig, s->cfg.rig_id);
	return false;
}

static dds_return_t set_rig_filters(struct server *s, struct comms *c)
{
	static const struct {
		enum pamhil_topic_id id;
		const char *name;
	} inputs[COMMS_INPUT_TOPICS] = {
		{PAMHIL_TOPIC_VALVE_COMMAND, "ValveCommand"},
		{PAMHIL_TOPIC_OPERATOR_INPUT, "OperatorInput"},
		{PAMHIL_TOPIC_DISTURBANCE, "Disturbance"},
		{PAMHIL_TOPIC_STEP_REQUEST, "StepRequest"},
		{PAMHIL_TOPIC_SERVER_COMMAND, "ServerCommand"},
	};
	for (int i = 0; i < COMMS_INPUT_TOPICS; i++) {
		c->filters[i].s = s;
		c->filters[i].topic = inputs[i].name;
		dds_return_t rc = dds_set_topic_filter_and_arg(c->topics.topic[inputs[i].id], rig_filter,
							       &c->filters[i]);
		if (rc < 0)
			return rc;
	}
	return DDS_RETCODE_OK;
}

static int dds_setup(struct server *s, struct comms *c)
{
	dds_return_t rc;
	char msg[PAMHIL_SECURITY_MSG_MAX]; /* the files were checked at start-up; Cyclone's reason is caught */
	c->participant = pamhil_participant_create(s->cfg.domain, s->cfg.security, msg, sizeof msg);
	if (c->participant < 0)
		return c->participant;
	/* the filters before the readers: a reader sees only this rig from its first sample on */
	if ((rc = pamhil_topics_create(c->participant, &c->topics)) < 0 || (rc = set_rig_filters(s, c)) < 0)
		return rc;
	if ((c->waitset = dds_create_waitset(c->participant)) < 0)
		return c->waitset;
	/* the watchdog's DDS half: the reader requests the watchdog timeout as
	 * its deadline (controllers offer <= it); off -> infinite. Lockstep
	 * has no wall-clock deadline: its watchdog counts plant time. */
	dds_duration_t deadline = s->cfg.safety_enabled && s->cfg.safety.watchdog_enabled &&
					  !s->core.backend.ops->steps_on_request
		? (dds_duration_t)(s->cfg.safety.watchdog_timeout_s * 1e9) : DDS_INFINITY;
	if ((rc = c->rd_valve = make_reader(s, c, PAMHIL_TOPIC_VALVE_COMMAND, deadline)) < 0 ||
	    (rc = c->rd_operator = make_reader(s, c, PAMHIL_TOPIC_OPERATOR_INPUT, DDS_INFINITY)) < 0 ||
	    (rc = c->rd_disturbance = make_reader(s, c, PAMHIL_TOPIC_DISTURBANCE, DDS_INFINITY)) < 0 ||
	    (rc = c->rd_step = make_reader(s, c, PAMHIL_TOPIC_STEP_REQUEST, DDS_INFINITY)) < 0 ||
	    (rc = c->rd_server_cmd = make_reader(s, c, PAMHIL_TOPIC_SERVER_COMMAND, DDS_INFINITY)) < 0)
		return rc;
	if (inputs_on_listener(s) && (rc = set_input_listeners(s, c)) < 0)
		return rc;
	if ((rc = dds_set_status_mask(c->rd_valve, DDS_REQUESTED_DEADLINE_MISSED_STATUS |
				      DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS | DDS_SUBSCRIPTION_MATCHED_STATUS |
				      DDS_DATA_AVAILABLE_STATUS)) < 0)
		return rc;
	if ((rc = dds_waitset_attach(c->waitset, c->rd_valve, 0)) < 0)
		return rc;
	if ((c->guard = dds_create_guardcondition(c->participant)) < 0)
		return c->guard;
	if ((rc = dds_waitset_attach(c->waitset, c->guard, 0)) < 0)
		return rc;
	if ((rc = c->wr_state = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_PLANT_STATE, DDS_INFINITY)) < 0 ||
	    (rc = c->wr_event = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_SAFETY_EVENT, DDS_INFINITY)) < 0 ||
	    (rc = c->wr_status = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_SERVER_STATUS, DDS_INFINITY)) < 0 ||
	    (rc = c->wr_step_reply = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_STEP_REPLY, DDS_INFINITY)) < 0 ||
	    (rc = c->wr_reference = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_REFERENCE, DDS_INFINITY)) < 0)
		return rc;
	return DDS_RETCODE_OK;
}

int comms_start(struct server *s)
{
	struct comms *c = calloc(1, sizeof *c);
	if (c == NULL) {
		server_log(0, "DDS set-up failed: out of memory");
		return -1;
	}
	s->comms = c;
	pthread_mutex_init(&c->lock, NULL);
	validate_limits_default(&c->limits);
	c->limits.rig_id = s->cfg.rig_id;
	c->limits.operator_force_max_N = s->cfg.operator_force_max_N;
	c->limits.command_max_age_s = s->cfg.command_max_age_s;
	const struct hil_backend_ops *mode = s->core.backend.ops;
	c->limits.lockstep = mode->steps_on_request;
	c->limits.faults_possible = mode->faults_possible;
	c->limits.plant_resettable = mode->plant_resettable;
	c->limits.record_dir_set = s->cfg.record_dir[0] != '\0';
	seq_tracker_init(&c->valve_seqs);
	seq_tracker_init(&c->operator_seqs);
	seq_tracker_init(&c->disturbance_seqs);
	seq_tracker_init(&c->command_seqs);

	static struct dds_log_catch caught;
	dds_set_log_sink(catch_dds_log, &caught);
	dds_return_t rc = dds_setup(s, c);
	dds_set_log_sink(NULL, NULL);
	if (rc >= 0 && pthread_create(&s->comms_thread, NULL, comms_main, s) != 0)
		rc = DDS_RETCODE_OUT_OF_RESOURCES;
	if (rc < 0) {
		const char *uri = getenv("CYCLONEDDS_URI");
		if (atomic_load(&caught.errors) > 0)
			server_log(0, "DDS set-up failed on domain %u: %s (CYCLONEDDS_URI=%s)", s->cfg.domain,
				   caught.first, uri != NULL ? uri : "unset");
		else
			server_log(0, "DDS set-up failed on domain %u: %s (CYCLONEDDS_URI=%s)", s->cfg.domain,
				   dds_strretcode(rc), uri != NULL ? uri : "unset");
		if (c->participant > 0)
			dds_delete(c->participant);
		pthread_mutex_destroy(&c->lock);
		free(c);
		s->comms = NULL;
		return -1;
	}
	server_thread_priority(s->comms_thread, s->cfg.comms_priority, "comms");
	return 0;
}

void comms_stop(struct server *s)
{
	struct comms *c = s->comms;
	if (c == NULL)
		return;
	atomic_store(&s->stop, true);
	dds_set_guardcondition(c->guard, true);
	pthread_join(s->comms_thread, NULL);
	dds_delete(c->participant); /* waits for a listener still running */
	pthread_mutex_destroy(&c->lock);
	free(c);
	s->comms = NULL;
}
