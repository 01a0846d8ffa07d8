/* client_lockstep.c - the lockstep step of a libpamhil-client session.
 *
 * First contact: probes (StepRequest periods 0, a new seq each, every
 * CLIENT_RESEND_NS) until one is answered; then the server's StepRequest
 * reader has matched this writer and our StepReply reader is matched by its
 * writer, and later requests are not resent. The answer gives the period.
 *
 * A step names the newest ValveCommand and OperatorInput; until a step
 * named a command of a writer, that command is resent (same seq) while the
 * step waits: the server's step gate takes the resend as the command.
 *
 * A step is done with the PlantState of its last period, which the server
 * writes before the StepReply: with one controller (lockstep has one) a
 * state that far on can only come from this step, so the reply need not be
 * waited for. When ServerStatus.reference_replayed, the state's Reference
 * must be in too. The judgement runs in on_data, on Cyclone's receive
 * thread, the moment the state is taken; the caller is woken from there
 * (client_wait), or in pamhil_client_run_lockstep the next step is sent
 * from there.
 */
#include <string.h>

#include "client_convert.h"
#include "client_session.h"
#include "pamhil_limits.h"

/* the Reference of the state of period seq is in (or a later one: they come in order) */
static bool reference_in(const struct pamhil_client *c, uint64_t seq)
{
	if (!(c->have_status && c->status.reference_replayed))
		return true;
	for (unsigned i = 0; i < c->ref_count; i++)
		if (c->refs[i].seq >= seq)
			return true;
	return false;
}

/* the step's judgement on the inbox (under lock) */
static void client_step_judge(struct pamhil_client *c)
{
	struct client_step *p = &c->step;
	if (!p->active || p->outcome != STEP_PENDING)
		return;
	if (p->probe) {
		if (p->replied)
			p->outcome = p->reply.status == 0 ? STEP_DONE : STEP_REFUSED;
		return;
	}
	if (p->replied) {
		if (p->reply.status < 0) {
			p->outcome = STEP_REFUSED;
			return;
		}
		p->expect = p->reply.period;
	}
	if (c->have_state && c->state.seq >= p->expect && reference_in(c, c->state.seq)) {
		p->outcome = STEP_DONE;
		return;
	}
	if (p->replied && client_now_ns() - p->reply_ns > CLIENT_STATE_AFTER_REPLY_NS)
		p->outcome = STEP_LOST;
}

static bool step_over(struct pamhil_client *c, void *arg)
{
	(void)arg;
	client_step_judge(c);
	return c->step.outcome != STEP_PENDING;
}

/* the step as it ends: the caller's view updated; 0 done, -1 not */
static int step_end(struct pamhil_client *c, struct pamhil_step_reply *reply)
{
	struct client_step *p = &c->step;
	p->active = false;
	if (reply != NULL) {
		if (p->replied) {
			client_reply_of(reply, &p->reply);
		} else { /* done by its state before its reply came */
			memset(reply, 0, sizeof *reply);
			reply->rig_id = c->opt.rig_id;
			reply->seq = p->seq;
			reply->period = p->expect;
			reply->t_sim_s = c->state.t_sim_s;
		}
	}
	switch (p->outcome) {
	case STEP_DONE:
		c->period = p->expect;
		c->returned = c->state;
		c->returned_seq = c->state.seq;
		c->returned_any = true;
		if (c->valve_seq != 0)
			c->valve_known = true;
		if (c->op_seq != 0)
			c->op_known = true;
		return 0;
	case STEP_REFUSED:
		c->period = p->reply.period;
		return client_fail(c, "StepRequest %llu refused by pamhild: %s (status %d)", (unsigned long long)p->seq,
				   pamhil_reject_name(-p->reply.status - 1), (int)p->reply.status);
	case STEP_LOST:
		c->period = p->reply.period;
		return client_fail(c, "StepRequest %llu: replied, but the PlantState of period %llu did not come "
				   "within %.1f s (best effort: lost)", (unsigned long long)p->seq,
				   (unsigned long long)p->reply.period, CLIENT_STATE_AFTER_REPLY_NS * 1e-9);
	case STEP_PENDING:
		c->step_known = false; /* the server's period is not known now: probe again first */
		break;
	}
	return client_fail(c, "no StepReply to StepRequest %llu from rig %u within %.1f s", (unsigned long long)p->seq,
			   c->opt.rig_id, c->opt.timeout_s);
}

/* the next StepRequest (under lock: the pending step is set before the
 * sample can be answered) */
static int send_step_locked(struct pamhil_client *c, uint32_t periods)
{
	pamhil_StepRequest q = {.rig_id = c->opt.rig_id, .seq = c->next_seq++, .periods = periods,
				.valve_seq = c->valve_seq, .operator_seq = c->op_seq};
	c->step = (struct client_step){.active = true, .seq = q.seq, .expect = c->period + periods,
				       .sent_ns = client_now_ns()};
	dds_return_t rc = dds_write(c->wr[PAMHIL_TOPIC_STEP_REQUEST], &q);
	if (rc < 0) {
		c->step.active = false;
		return client_fail(c, "writing StepRequest: %s", dds_strretcode(rc));
	}
	return 0;
}

static void client_run_turn(struct pamhil_client *c);

static int resend_probe(struct pamhil_client *c, void *arg)
{
	(void)arg;
	pamhil_StepRequest q = {.rig_id = c->opt.rig_id, .seq = c->next_seq++, .periods = 0};
	pthread_mutex_lock(&c->lock);
	c->step.seq = q.seq;
	pthread_mutex_unlock(&c->lock);
	dds_return_t rc = dds_write(c->wr[PAMHIL_TOPIC_STEP_REQUEST], &q);
	return rc < 0 ? client_fail(c, "writing a StepRequest probe: %s", dds_strretcode(rc)) : 0;
}

static int resend_probe_counted(struct pamhil_client *c, void *arg)
{
	c->resends++;
	return resend_probe(c, arg);
}

static int first_contact(struct pamhil_client *c)
{
	if (client_writer(c, PAMHIL_TOPIC_STEP_REQUEST) < 0)
		return -1;
	if (c->rd[PAMHIL_TOPIC_STEP_REPLY] < 0)
		return client_fail(c, "cannot read StepReply: not in this identity's permissions");
	uint64_t first = c->next_seq;
	pthread_mutex_lock(&c->lock);
	c->step_hooks.judge = client_step_judge;
	c->step_hooks.turn = client_run_turn;
	c->step = (struct client_step){.active = true, .probe = true, .probe_first = first, .seq = first - 1};
	pthread_mutex_unlock(&c->lock);
	int rc = resend_probe(c, NULL);
	if (rc == 0)
		rc = client_wait(c, step_over, resend_probe_counted, NULL, client_now_ns() + (int64_t)(c->opt.timeout_s * 1e9),
				 CLIENT_RESEND_NS);
	pthread_mutex_lock(&c->lock);
	struct client_step p = c->step;
	c->step.active = false;
	pthread_mutex_unlock(&c->lock);
	if (rc < 0)
		return -1;
	if (rc > 0)
		return client_fail(c, "no StepReply to %llu StepRequest probes within %.1f s (is pamhild of rig %u in "
				   "lockstep?)", (unsigned long long)(p.seq - first + 1), c->opt.timeout_s, c->opt.rig_id);
	if (p.outcome != STEP_DONE)
		return client_fail(c, "StepRequest refused by pamhild: %s (status %d)",
				   pamhil_reject_name(-p.reply.status - 1), (int)p.reply.status);
	c->period = p.reply.period;
	c->step_known = true;
	return 0;
}

static int resend_commands(struct pamhil_client *c, void *arg)
{
	(void)arg;
	return client_resend_commands(c);
}

static int check_lockstep(struct pamhil_client *c, uint32_t periods)
{
	if (periods < 1 || periods > PAMHIL_STEP_PERIODS_MAX)
		return client_fail(c, "step periods = %u: must be in [1, %u]", periods, PAMHIL_STEP_PERIODS_MAX);
	if (c->rd[PAMHIL_TOPIC_PLANT_STATE] == 0 || c->rd[PAMHIL_TOPIC_STEP_REPLY] == 0)
		return client_fail(c, "this session reads no %s (pamhil_client_options.readers): no steps",
				   c->rd[PAMHIL_TOPIC_PLANT_STATE] == 0 ? "PlantState" : "StepReply");
	int mode = pamhil_client_mode(c);
	if (mode < 0) {
		if (pamhil_client_status(c, c->opt.timeout_s, NULL) != 0)
			return -1;
		mode = pamhil_client_mode(c);
	}
	if (mode != PAMHIL_MODE_LOCKSTEP)
		return client_fail(c, "pamhild of rig %u is not in lockstep mode (mode %d): no steps", c->opt.rig_id, mode);
	return c->step_known ? 0 : first_contact(c);
}

static int step_reply(struct pamhil_client *c, uint32_t periods, struct pamhil_state *s,
		      struct pamhil_step_reply *reply)
{
	pthread_mutex_lock(&c->lock);
	int rc = send_step_locked(c, periods);
	pthread_mutex_unlock(&c->lock);
	if (rc != 0)
		return -1;
	/* every CLIENT_RESEND_NS: the commands of a writer not confirmed yet
	 * again, and the clock of a replied step whose state may be lost */
	rc = client_wait(c, step_over, resend_commands, NULL, client_now_ns() + (int64_t)(c->opt.timeout_s * 1e9),
			 CLIENT_RESEND_NS);
	if (rc < 0) {
		c->step.active = false;
		return -1;
	}
	pthread_mutex_lock(&c->lock);
	rc = step_end(c, reply);
	pamhil_PlantState st = c->returned;
	pthread_mutex_unlock(&c->lock);
	if (rc == 0 && s != NULL)
		client_state_of(s, &st);
	return rc;
}

int pamhil_client_step(struct pamhil_client *c, uint32_t periods, struct pamhil_state *s)
{
	if (check_lockstep(c, periods) != 0)
		return -1;
	return step_reply(c, periods, s, NULL);
}

int pamhil_client_step_reply(struct pamhil_client *c, uint32_t periods, struct pamhil_state *s,
			     struct pamhil_step_reply *reply)
{
	if (check_lockstep(c, periods) != 0)
		return -1;
	return step_reply(c, periods, s, reply);
}

int pamhil_client_step_with(struct pamhil_client *c, int32_t mode, double u, uint32_t periods,
			    struct pamhil_state *s, struct pamhil_step_reply *reply)
{
	if (check_lockstep(c, periods) != 0 || pamhil_client_valve(c, mode, u) != 0)
		return -1;
	return step_reply(c, periods, s, reply);
}

/* ---- the loop on the receive thread ---- */

/* the Reference that holds for state st: the newest published with it or
 * before, unless it is from before a plant reset (t_from_s ahead of st) */
static const pamhil_Reference *reference_for(const struct pamhil_client *c, const pamhil_PlantState *st)
{
	const pamhil_Reference *best = NULL;
	for (unsigned i = 0; i < c->ref_count; i++)
		if (c->refs[i].seq <= st->seq && (best == NULL || c->refs[i].seq > best->seq))
			best = &c->refs[i];
	return best != NULL && best->t_from_s <= st->t_sim_s ? best : NULL;
}

static void run_finish(struct pamhil_client *c, int rc)
{
	c->run.on = false;
	c->run.finished = true;
	c->run.rc = rc;
}

/* the control law on the state in hand, and the next step sent (under lock) */
static void run_control(struct pamhil_client *c, uint32_t *periods)
{
	struct pamhil_state s;
	struct pamhil_reference ref;
	client_state_of(&s, &c->returned);
	const pamhil_Reference *r = reference_for(c, &c->returned);
	if (r != NULL)
		client_reference_of(&ref, r);
	int32_t mode = c->valve_mode;
	double u = c->valve_u;
	if (c->run.fn(c->run.ctx, &s, r != NULL ? &ref : NULL, &mode, &u, periods) != 0) {
		run_finish(c, 0);
		return;
	}
	if (mode < PAMHIL_VALVE_EXHAUST || mode > PAMHIL_VALVE_PROPORTIONAL || !(u >= -1.0 && u <= 1.0) ||
	    *periods < 1 || *periods > PAMHIL_STEP_PERIODS_MAX) {
		client_fail(c, "run_lockstep: the control law set mode %d, u %g, periods %u: mode 0..3, u in [-1, 1], "
			    "periods in [1, %u]", (int)mode, u, *periods, PAMHIL_STEP_PERIODS_MAX);
		run_finish(c, -1);
		return;
	}
	if (client_send_valve(c, mode, u) != 0 || send_step_locked(c, *periods) != 0)
		run_finish(c, -1);
}

/* the listener's turn after a batch (under lock): the run's next step */
static void client_run_turn(struct pamhil_client *c)
{
	struct client_step *p = &c->step;
	if (!c->run.on || !p->active || p->outcome == STEP_PENDING)
		return;
	if (step_end(c, NULL) != 0) {
		run_finish(c, -1);
		return;
	}
	c->run.progress_ns = client_now_ns();
	run_control(c, &c->run.periods);
}

static bool run_over(struct pamhil_client *c, void *arg)
{
	(void)arg;
	if (c->run.finished)
		return true;
	client_step_judge(c); /* a lost state is a matter of time, not of data */
	client_run_turn(c);
	if (!c->run.finished && client_now_ns() - c->run.progress_ns > (int64_t)(c->opt.timeout_s * 1e9)) {
		step_end(c, NULL);
		run_finish(c, -1);
	}
	return c->run.finished;
}

int pamhil_client_run_lockstep(struct pamhil_client *c, uint32_t first_periods, pamhil_lockstep_fn fn, void *ctx)
{
	if (fn == NULL)
		return client_fail(c, "run_lockstep: no control law (fn NULL)");
	if (pamhil_client_step_with(c, PAMHIL_VALVE_HOLD, 0.0, first_periods, NULL, NULL) != 0)
		return -1;
	pthread_mutex_lock(&c->lock);
	c->run = (struct client_run){.on = true, .fn = fn, .ctx = ctx, .progress_ns = client_now_ns(),
				     .periods = first_periods};
	run_control(c, &c->run.periods);
	pthread_mutex_unlock(&c->lock);
	for (;;) {
		/* woken by every batch the listener takes; at least every 100 ms for the clock */
		int rc = client_wait(c, run_over, NULL, NULL, client_now_ns() + 100 * 1000000LL, 0);
		if (rc == 0)
			break;
	}
	pthread_mutex_lock(&c->lock);
	c->run.on = false;
	int rc = c->run.rc;
	pthread_mutex_unlock(&c->lock);
	return rc;
}
