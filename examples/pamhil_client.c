/* pamhil_client.c - the example controllers' DDS loop (pamhil_client.h).
 * Only the topics of idl/pamhil.idl and the QoS of pamhil_topics.h are used.
 */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <semaphore.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pamhil_client.h"
#include "pamhil_limits.h"
#include "pamhil_security.h"

struct client {
	const struct pamhil_client_opts *opts;
	dds_entity_t participant, waitset;
	struct pamhil_topics topics;
	dds_entity_t rd_state, rd_status, rd_reply;
	dds_entity_t rd_reference;
	struct pamhil_reference_book refs;
	dds_entity_t wr_valve, wr_step, wr_server;
	uint64_t next_seq;        /* StepRequest, ServerCommand */
	uint64_t next_valve_seq;  /* ValveCommand: 1 apart, so that a gap is a superseded command */
	pamhil_ServerStatus status;
	bool have_status;
	bool have_state;
	pamhil_PlantState state; /* the newest */
	bool have_reply;
	pamhil_StepReply reply;  /* the newest */
	bool period_known;       /* lockstep: the server's period after our last step */
	uint64_t period;
	uint64_t first_valve_seq; /* the HOLD written before the loop */
	int32_t last_mode;        /* the newest command written, */
	double last_u;            /* re-sent while we wait */
	int64_t last_write_ns;
	uint64_t last_valve_seq;
	uint64_t *sent_counter;   /* res->commands_sent */
	struct pamhil_steptime *steptime; /* the control loop's steps, NULL: not timed */
};

#define RESEND_NS DDS_MSECS(5) /* within the 10 ms deadline we offer */

void pamhil_client_opts_default(struct pamhil_client_opts *o)
{
	o->rig_id = 1;
	o->domain = 0;
	o->rate_hz = 1000.0;
	o->duration_s = 5.0;
	o->timeout_s = 5.0;
	o->reset_plant = false;
	o->priority = 0;
	o->security = NULL;
}

int pamhil_parse_number(const char *prog, const char *name, const char *text, double lo,
			double hi, double *out)
{
	char *end = NULL;
	if (text == NULL) {
		fprintf(stderr, "%s: %s needs a value in [%g, %g]\n", prog, name, lo, hi);
		return -1;
	}
	errno = 0;
	double v = strtod(text, &end);
	if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v) || v < lo || v > hi) {
		fprintf(stderr, "%s: %s = '%s': must be a number in [%g, %g]\n", prog, name, text, lo,
			hi);
		return -1;
	}
	*out = v;
	return 0;
}

/* An integer option in [lo, hi]. */
static int parse_integer(const char *prog, const char *name, const char *text, double lo,
			 double hi, uint32_t *out)
{
	double x;
	if (pamhil_parse_number(prog, name, text, lo, hi, &x) < 0)
		return -1;
	if (x != floor(x)) {
		fprintf(stderr, "%s: %s = '%s': must be an integer in [%g, %g]\n", prog, name, text,
			lo, hi);
		return -1;
	}
	*out = (uint32_t)x;
	return 0;
}

int pamhil_client_parse_opt(struct pamhil_client_opts *o, int argc, char **argv, int *i)
{
	const char *a = argv[*i];
	const char *v = *i + 1 < argc ? argv[*i + 1] : NULL;
	int rc;
	if (strcmp(a, "--reset") == 0) {
		o->reset_plant = true;
		return 1;
	}
	if (strcmp(a, "--rig-id") == 0)
		rc = parse_integer(argv[0], "--rig-id", v, 0, PAMHIL_RIG_ID_MAX, &o->rig_id);
	else if (strcmp(a, "--domain") == 0)
		rc = parse_integer(argv[0], "--domain", v, 0, PAMHIL_DOMAIN_MAX, &o->domain);
	else if (strcmp(a, "--security") == 0) {
		if (v == NULL || v[0] == '\0') {
			fprintf(stderr, "%s: --security needs DIR/NAME (made by pamhil-keys add)\n", argv[0]);
			return -1;
		}
		o->security = v;
		rc = 0;
	} else if (strcmp(a, "--rate") == 0)
		rc = pamhil_parse_number(argv[0], "--rate HZ", v, 100, 10000, &o->rate_hz);
	else if (strcmp(a, "--duration") == 0)
		rc = pamhil_parse_number(argv[0], "--duration S", v, 0.01, 86400, &o->duration_s);
	else if (strcmp(a, "--timeout") == 0)
		rc = pamhil_parse_number(argv[0], "--timeout S", v, 0.1, 3600, &o->timeout_s);
	else if (strcmp(a, "--priority") == 0) {
		uint32_t prio;
		rc = parse_integer(argv[0], "--priority", v, 1, 99, &prio);
		o->priority = (int)prio;
	}
	else
		return 0;
	if (rc < 0)
		return -1;
	*i += 1;
	return 1;
}

static int64_t now_ns(void)
{
	return pamhil_monotonic_ns();
}

static int64_t timeout_ns(const struct client *c)
{
	return (int64_t)(c->opts->timeout_s * 1e9);
}

static void take_all(struct client *c)
{
	void *ptr[1];
	dds_sample_info_t info;
	pamhil_PlantState st;
	pamhil_ServerStatus ss;
	pamhil_StepReply sr;
	ptr[0] = &st;
	while (dds_take(c->rd_state, ptr, &info, 1, 1) == 1)
		if (info.valid_data && st.rig_id == c->opts->rig_id &&
		    (!c->have_state || st.seq > c->state.seq)) {
			c->state = st;
			c->have_state = true;
		}
	ptr[0] = &ss;
	while (dds_take(c->rd_status, ptr, &info, 1, 1) == 1)
		if (info.valid_data && ss.rig_id == c->opts->rig_id) {
			c->status = ss;
			c->have_status = true;
		}
	if (c->rd_reply > 0) {
		ptr[0] = &sr;
		while (dds_take(c->rd_reply, ptr, &info, 1, 1) == 1)
			if (info.valid_data && sr.rig_id == c->opts->rig_id) {
				c->reply = sr;
				c->have_reply = true;
			}
	}
}

/* the Reference samples of this rig into the book */
static void take_references(struct client *c)
{
	void *ptr[1];
	dds_sample_info_t info;
	pamhil_Reference r;
	ptr[0] = &r;
	while (c->rd_reference > 0 && dds_take(c->rd_reference, ptr, &info, 1, 1) == 1)
		if (info.valid_data && r.rig_id == c->opts->rig_id)
			pamhil_reference_book_add(&c->refs, &r);
}

static bool wait_data(struct client *c, int64_t until_ns)
{
	int64_t left = until_ns - now_ns();
	if (left <= 0)
		return false;
	if (dds_waitset_wait(c->waitset, NULL, 0, left) < 0)
		return false;
	take_all(c);
	take_references(c);
	return true;
}

static dds_entity_t attach_reader(struct client *c, enum pamhil_topic_id id)
{
	dds_entity_t rd = pamhil_create_reader(c->participant, &c->topics, id, DDS_INFINITY);
	if (rd < 0)
		return rd;
	dds_entity_t cond = dds_create_readcondition(rd, DDS_ANY_STATE);
	if (cond < 0)
		return cond;
	dds_return_t rc = dds_waitset_attach(c->waitset, cond, rd);
	return rc < 0 ? rc : rd;
}

static int fail(const char *what, dds_return_t rc)
{
	fprintf(stderr, "pamhil client: %s: %s\n", what, dds_strretcode(rc));
	return PAMHIL_EXIT_NO_SERVER;
}

static int no_server(const struct client *c, const char *what)
{
	fprintf(stderr, "pamhil client: no pamhild for rig %u on DDS domain %u within %.1f s (%s)\n",
		c->opts->rig_id, c->opts->domain, c->opts->timeout_s, what);
	return PAMHIL_EXIT_NO_SERVER;
}

/* A controller reacts to every period: SCHED_FIFO keeps a loaded machine
 * from making it miss them. Before DDS starts, so that its receive threads
 * inherit it. Without the right to it: one line, and on at normal priority. */
static void set_priority(int priority)
{
	struct sched_param sp = {.sched_priority = priority};
	if (priority > 0 && sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
		fprintf(stderr, "pamhil client: SCHED_FIFO priority %d refused (%s): normal priority\n",
			priority, strerror(errno));
}

static int setup(struct client *c)
{
	set_priority(c->opts->priority);
	char msg[PAMHIL_SECURITY_MSG_MAX];
	c->participant = pamhil_participant_create((dds_domainid_t)c->opts->domain, c->opts->security, msg,
						   sizeof msg);
	if (c->participant < 0) {
		fprintf(stderr, "pamhil client: %s\n", msg);
		return PAMHIL_EXIT_NO_SERVER;
	}
	dds_return_t rc = pamhil_topics_create(c->participant, &c->topics);
	if (rc < 0)
		return fail("cannot create the topics", rc);
	c->waitset = dds_create_waitset(c->participant);
	if (c->waitset < 0)
		return fail("cannot create a waitset", c->waitset);
	c->rd_state = attach_reader(c, PAMHIL_TOPIC_PLANT_STATE);
	c->rd_status = attach_reader(c, PAMHIL_TOPIC_SERVER_STATUS);
	if ((c->rd_reference = attach_reader(c, PAMHIL_TOPIC_REFERENCE)) < 0)
		return fail("cannot create the Reference reader", c->rd_reference);
	if (c->rd_state < 0 || c->rd_status < 0)
		return fail("cannot create the readers", c->rd_state < 0 ? c->rd_state : c->rd_status);
	c->wr_valve = pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_VALVE_COMMAND,
					   PAMHIL_CLIENT_DEADLINE);
	/* only for --reset: a controller's DDS Security permissions do not allow it */
	c->wr_server = !c->opts->reset_plant ? 0
		: pamhil_create_writer(c->participant, &c->topics, PAMHIL_TOPIC_SERVER_COMMAND, DDS_INFINITY);
	if (c->wr_valve < 0 || c->wr_server < 0)
		return fail("cannot create the writers", c->wr_valve < 0 ? c->wr_valve : c->wr_server);
	/* seqs must grow across runs too: start from the wall clock in ns */
	struct timespec t;
	clock_gettime(CLOCK_REALTIME, &t);
	c->next_seq = (uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec;
	c->next_valve_seq = c->next_seq;

	int64_t give_up = now_ns() + timeout_ns(c);
	while (!c->have_status)
		if (!wait_data(c, give_up))
			return no_server(c, "no ServerStatus");
	if (c->status.mode == pamhil_MODE_LOCKSTEP) {
		c->rd_reply = attach_reader(c, PAMHIL_TOPIC_STEP_REPLY);
		c->wr_step = pamhil_create_writer(c->participant, &c->topics,
						  PAMHIL_TOPIC_STEP_REQUEST, DDS_INFINITY);
		if (c->rd_reply < 0 || c->wr_step < 0)
			return fail("cannot create the lockstep reader/writer",
				    c->rd_reply < 0 ? c->rd_reply : c->wr_step);
	}
	/* the server's readers must match ours before the first command */
	dds_entity_t writers[] = {c->wr_valve, c->wr_server, c->wr_step};
	for (size_t i = 0; i < sizeof writers / sizeof writers[0]; i++) {
		if (writers[i] <= 0)
			continue;
		for (;;) {
			dds_publication_matched_status_t m;
			if (dds_get_publication_matched_status(writers[i], &m) == 0 && m.current_count > 0)
				break;
			if (now_ns() >= give_up)
				return no_server(c, "its readers did not match");
			dds_sleepfor(DDS_MSECS(5));
		}
	}
	return PAMHIL_EXIT_OK;
}

static int send_valve(struct client *c, int32_t mode, double u, uint64_t *seq_out)
{
	pamhil_ValveCommand cmd = {
		.rig_id = c->opts->rig_id,
		.seq = c->next_valve_seq++,
		.source_time_ns = now_ns(),
		.mode = mode,
		.u = u,
	};
	dds_return_t rc = dds_write(c->wr_valve, &cmd);
	if (rc < 0)
		return fail("writing ValveCommand", rc);
	*seq_out = cmd.seq;
	c->last_mode = mode;
	c->last_u = u;
	c->last_write_ns = cmd.source_time_ns;
	c->last_valve_seq = cmd.seq;
	if (c->sent_counter != NULL)
		(*c->sent_counter)++;
	return PAMHIL_EXIT_OK;
}

/* Re-send the newest command if RESEND_NS passed: while a controller waits
 * (for an acknowledgement, a plant reset) the server's watchdog must still
 * see it alive. Never while a lockstep step is pending (see step()). */
static int keep_alive(struct client *c)
{
	uint64_t seq;
	if (now_ns() - c->last_write_ns < RESEND_NS)
		return PAMHIL_EXIT_OK;
	return send_valve(c, c->last_mode, c->last_u, &seq);
}

/* Wait for the samples of a writer (not the ValveCommand writer: keeping
 * alive writes on it) to be acknowledged, keeping alive. Acknowledgements
 * come with the writer's heartbeats: up to ~200 ms here. */
static int wait_acks(struct client *c, dds_entity_t wr, const char *what)
{
	int64_t give_up = now_ns() + timeout_ns(c);
	for (;;) {
		dds_return_t rc = dds_wait_for_acks(wr, RESEND_NS);
		if (rc == DDS_RETCODE_OK)
			return PAMHIL_EXIT_OK;
		if (rc != DDS_RETCODE_TIMEOUT || now_ns() >= give_up)
			return no_server(c, what);
		int k = keep_alive(c);
		if (k != PAMHIL_EXIT_OK)
			return k;
	}
}

/* wait_data, but never longer than the next keep-alive. */
static bool wait_data_alive(struct client *c, int64_t until_ns, int *rc)
{
	int64_t next = c->last_write_ns + RESEND_NS;
	bool got = wait_data(c, until_ns < next ? until_ns : next);
	*rc = keep_alive(c);
	return got;
}

/* Write HOLD every 5 ms for `span_ns` (once if 0). */
static int hold_for(struct client *c, int64_t span_ns, uint64_t *seq_out,
		    struct pamhil_client_result *res)
{
	int64_t end = now_ns() + span_ns;
	for (;;) {
		int rc = send_valve(c, pamhil_VALVE_HOLD, 0.0, seq_out);
		if (rc != PAMHIL_EXIT_OK)
			return rc;
		(void)res;
		if (now_ns() >= end)
			return PAMHIL_EXIT_OK;
		dds_sleepfor(DDS_MSECS(5));
	}
}

/* A StepRequest in flight and what completes it. */
struct pending_step {
	pamhil_StepRequest req;
	uint64_t expect;   /* the server's period once it is done */
	int64_t sent_ns;
	int64_t reply_ns;  /* its StepReply came before its PlantState: when (0: not so) */
	bool timed;        /* its round trip counted (a step may be seen done twice) */
};

enum step_progress {
	STEP_PENDING,      /* neither its reply nor its last state is here */
	STEP_AWAIT_STATE,  /* replied, its last state (best effort) not yet here */
	STEP_DONE,         /* its last state is here: c->state */
	STEP_FAILED,       /* refused (one line printed) */
};

/* Write a StepRequest for `periods` periods once command valve_seq (0:
 * none) is in. No keep-alive copies while it is pending: the server's
 * ValveCommand reader keeps the newest sample only, so a copy (seq beyond
 * the one named) arriving before the named one is taken would replace it,
 * and the step would run with the previous command. */
static int step_send(struct client *c, uint32_t periods, uint64_t valve_seq, struct pending_step *p,
		     struct pamhil_client_result *res)
{
	p->req = (pamhil_StepRequest){
		.rig_id = c->opts->rig_id,
		.seq = c->next_seq++,
		.periods = periods,
		.valve_seq = valve_seq,
	};
	p->expect = c->period + periods;
	p->reply_ns = 0;
	p->timed = false;
	c->have_reply = false;
	p->sent_ns = now_ns();
	dds_return_t rc = dds_write(c->wr_step, &p->req);
	if (rc < 0)
		return fail("writing StepRequest", rc);
	res->steps++;
	return PAMHIL_EXIT_OK;
}

/* What the samples in hand say of the step. It is done with the PlantState
 * of its last period, which the server writes before the StepReply: with a
 * single controller (lockstep has one) a state that far on can only come
 * from this step, which was therefore not refused, so the reply need not be
 * waited for (it is taken later). Before the first reply the period the
 * server is at is not known: then the reply comes first. */
static enum step_progress step_progress(struct client *c, struct pending_step *p)
{
	if (!(c->have_reply && c->reply.seq == p->req.seq)) {
		if (!(c->period_known && c->have_state && c->state.seq >= p->expect))
			return STEP_PENDING;
		c->period = p->expect;
	} else if (c->reply.status < 0) {
		fprintf(stderr, "pamhil client: StepRequest refused by pamhild: %s (status %d)\n",
			pamhil_reject_name(-c->reply.status - 1), (int)c->reply.status);
		return STEP_FAILED;
	} else {
		c->period = c->reply.period;
		c->period_known = true;
		if (!(c->have_state && c->state.seq >= c->reply.period)) {
			if (p->reply_ns == 0)
				p->reply_ns = now_ns();
			return STEP_AWAIT_STATE;
		}
	}
	if (c->steptime != NULL && !p->timed)
		pamhil_steptime_add(c->steptime, now_ns() - p->sent_ns);
	p->timed = true;
	return STEP_DONE;
}

/* the state of a replied step travels best effort beside the reply: it may
 * be lost, or late on a loaded machine */
#define STATE_AFTER_REPLY_NS DDS_SECS(1)

/* Lockstep, on this thread: step `periods` periods once command valve_seq
 * (0: none) is in; the state after it lands in c->state. */
static int step(struct client *c, uint32_t periods, uint64_t valve_seq,
		struct pamhil_client_result *res)
{
	struct pending_step p;
	int rc = step_send(c, periods, valve_seq, &p, res);
	if (rc != PAMHIL_EXIT_OK)
		return rc;
	int64_t give_up = now_ns() + timeout_ns(c);
	for (;;) {
		switch (step_progress(c, &p)) {
		case STEP_DONE:
			return PAMHIL_EXIT_OK;
		case STEP_FAILED:
			return PAMHIL_EXIT_NO_SERVER;
		case STEP_AWAIT_STATE:
			if (!wait_data(c, p.reply_ns + STATE_AFTER_REPLY_NS)) {
				res->states_missing++;
				return PAMHIL_EXIT_OK;
			}
			break;
		case STEP_PENDING:
			if (!wait_data(c, give_up))
				return no_server(c, "no StepReply");
			break;
		}
	}
}

/* The period index at which plant time last restarted: PlantState.seq
 * counts the server's periods, t_sim_s those since the last plant reset. */
static int64_t reset_period(const struct client *c, const pamhil_PlantState *st)
{
	return (int64_t)st->seq - (int64_t)llround(st->t_sim_s * c->status.rate_hz);
}

/* The newest state, one from before the reset is sent (lockstep: one HOLD
 * period). */
static int state_before_reset(struct client *c, struct pamhil_client_result *res,
			      uint64_t *seq_out)
{
	if (c->status.mode == pamhil_MODE_LOCKSTEP) {
		int rc = step(c, 1, c->last_valve_seq, res);
		if (rc != PAMHIL_EXIT_OK)
			return rc;
	}
	int64_t give_up = now_ns() + timeout_ns(c);
	int rc = PAMHIL_EXIT_OK;
	while (!c->have_state) {
		wait_data_alive(c, give_up, &rc);
		if (rc != PAMHIL_EXIT_OK)
			return rc;
		if (!c->have_state && now_ns() >= give_up)
			return no_server(c, "no PlantState");
	}
	*seq_out = c->state.seq;
	return PAMHIL_EXIT_OK;
}

/* After PLANT_RESET: until a state shows it applied, i.e. plant time
 * restarted at a period at or after `before` (an acknowledged reset may
 * still act a few periods later on a loaded machine). Lockstep: one HOLD
 * period per step, so the run starts from the same state every time. */
static int await_reset(struct client *c, uint64_t before, struct pamhil_client_result *res)
{
	bool lockstep = c->status.mode == pamhil_MODE_LOCKSTEP;
	int64_t give_up = now_ns() + timeout_ns(c);
	int rc = PAMHIL_EXIT_OK;
	for (int k = 0; !lockstep || k < 20; k++) {
		if (lockstep && (rc = step(c, 1, c->last_valve_seq, res)) != PAMHIL_EXIT_OK)
			return rc;
		if (!lockstep)
			wait_data_alive(c, give_up, &rc);
		if (rc != PAMHIL_EXIT_OK)
			return rc;
		if (c->have_state && reset_period(c, &c->state) >= (int64_t)before)
			return PAMHIL_EXIT_OK;
		if (!lockstep && now_ns() >= give_up)
			break;
	}
	return no_server(c, "PLANT_RESET never applied");
}

/* The Reference that holds for st (NULL: none). Lockstep with the server
 * replaying one for every state: first wait (up to --timeout) for the one
 * published with st, so that what the controller sees does not depend on
 * timing. */
/* Lockstep with a replayed reference: the state's period has its Reference
 * in the book (it is published just before the state, by another writer, so
 * it may come after it). */
static bool reference_ready(const struct client *c, const pamhil_PlantState *st)
{
	return !(c->status.mode == pamhil_MODE_LOCKSTEP && c->status.reference_replayed) ||
	       pamhil_reference_book_has(&c->refs, st->seq);
}

static void observe(const struct pamhil_controller *ctl, const pamhil_PlantState *st,
		    const pamhil_Reference *ref, struct pamhil_client_result *res, uint64_t *last_seen)
{
	if (*last_seen != 0 && st->seq > *last_seen + 1)
		res->states_missing += st->seq - *last_seen - 1;
	*last_seen = st->seq;
	res->states++;
	res->last = *st;
	if (st->safety_state != pamhil_SAFETY_NORMAL) {
		res->tripped_states++;
		res->last_cause = st->safety_cause;
	}
	if (ctl->observe != NULL)
		ctl->observe(ctl->ctx, st, ref);
}

/* run_loop's bookkeeping, in PlantState seqs: where the run started, when
 * the controller last acted */
struct loop_state {
	uint64_t per;   /* control every `per` plant periods */
	uint64_t total; /* periods of the run */
	uint64_t seq_start, last_act, last_seen, valve_seq;
	bool started;
	double t_last_control;
};

static int control_once(struct client *c, const struct pamhil_controller *ctl,
			const pamhil_PlantState *st, const pamhil_Reference *ref,
			struct loop_state *ls, struct pamhil_client_result *res)
{
	int32_t mode = pamhil_VALVE_HOLD;
	double u = 0.0;
	double dt = res->commands_sent == 0 ? 0.0 : st->t_sim_s - ls->t_last_control;
	ctl->control(ctl->ctx, st, ref, dt, &mode, &u);
	ls->t_last_control = st->t_sim_s;
	ls->last_act = st->seq;
	return send_valve(c, mode, u, &ls->valve_seq);
}

/* the next state; the 200 ms bound keeps the loop live if the state stream
 * pauses, give_up ends it */
static int await_next_state(struct client *c, int64_t give_up)
{
	int rc;
	uint64_t seen = c->state.seq;
	while (c->state.seq == seen) {
		wait_data_alive(c, give_up, &rc);
		if (rc != PAMHIL_EXIT_OK)
			return rc;
		if (c->state.seq == seen && now_ns() >= give_up)
			return no_server(c, "no PlantState");
	}
	return PAMHIL_EXIT_OK;
}

/* lockstep: the periods up to the next control, at most the run's end */
static uint32_t periods_to_next_control(const pamhil_PlantState *st, const struct loop_state *ls)
{
	uint64_t left = ls->total - (st->seq - ls->seq_start);
	return (uint32_t)(left < ls->per ? left : ls->per);
}

/* One turn of the control loop on the newest state: observe it, end the run
 * once it is long enough (*end), else act on it if it is time (in lockstep
 * every turn: each step ends at a control instant). */
static int loop_act(struct client *c, const struct pamhil_controller *ctl, struct loop_state *ls,
		    struct pamhil_client_result *res, bool lockstep, bool *end)
{
	pamhil_PlantState st = c->state;
	const pamhil_Reference *ref = pamhil_reference_book_for(&c->refs, &st);
	if (st.seq != ls->last_seen)
		observe(ctl, &st, ref, res, &ls->last_seen);
	if (!ls->started) {
		ls->started = true;
		ls->seq_start = st.seq;
		ls->last_act = st.seq - ls->per; /* act on this first state */
		ls->t_last_control = st.t_sim_s;
	}
	*end = st.seq - ls->seq_start >= ls->total;
	if (*end || !(st.seq - ls->last_act >= ls->per || lockstep))
		return PAMHIL_EXIT_OK;
	return control_once(c, ctl, &st, ref, ls, res);
}

/* Lockstep on Cyclone's receive thread: a listener on the PlantState and
 * StepReply readers takes the samples as they come in and, once a step is
 * done, runs the next turn of the loop and writes the next ValveCommand and
 * StepRequest right there. A waitset would wake this thread for every step
 * instead, which costs about as much as the rest of the step (docs/
 * benchmarks.md, "Lockstep round trip"). The control law and observe()
 * therefore run on that thread, one call at a time; this thread waits for
 * the end and keeps the time-outs. lock: the client's state, between the
 * two. */
struct lockstep_run {
	struct client *c;
	const struct pamhil_controller *ctl;
	struct pamhil_client_result *res;
	struct loop_state *ls;
	struct pending_step p;
	pthread_mutex_t lock;
	sem_t ended;
	bool finished;
	int rc;
};

static void lockstep_finish(struct lockstep_run *lr, int rc)
{
	lr->finished = true;
	lr->rc = rc;
	sem_post(&lr->ended);
}

/* The step is done: the next turn, and its StepRequest. Under lr->lock. */
static void lockstep_turn(struct lockstep_run *lr)
{
	bool end;
	int rc = loop_act(lr->c, lr->ctl, lr->ls, lr->res, true, &end);
	if (rc == PAMHIL_EXIT_OK && !end)
		rc = step_send(lr->c, periods_to_next_control(&lr->c->state, lr->ls), lr->ls->valve_seq, &lr->p,
			       lr->res);
	if (rc != PAMHIL_EXIT_OK || end)
		lockstep_finish(lr, rc);
}

static void lockstep_on_data(dds_entity_t rd, void *arg)
{
	struct lockstep_run *lr = arg;
	(void)rd;
	pthread_mutex_lock(&lr->lock);
	if (!lr->finished) {
		take_all(lr->c);
		take_references(lr->c);
		bool replied = lr->p.reply_ns != 0;
		enum step_progress g = step_progress(lr->c, &lr->p);
		/* done, and the Reference of its state in: two runs see the same reference at the same period */
		if (g == STEP_DONE && reference_ready(lr->c, &lr->c->state))
			lockstep_turn(lr);
		else if (g == STEP_FAILED)
			lockstep_finish(lr, PAMHIL_EXIT_NO_SERVER);
		else if (g == STEP_AWAIT_STATE && !replied)
			sem_post(&lr->ended); /* the waiting thread's time-out is now the state's */
	}
	pthread_mutex_unlock(&lr->lock);
}

static dds_return_t lockstep_listen(struct client *c, struct lockstep_run *lr)
{
	dds_listener_t *l = NULL;
	if (lr != NULL && (l = dds_create_listener(lr)) == NULL)
		return DDS_RETCODE_OUT_OF_RESOURCES;
	if (l != NULL)
		dds_lset_data_available(l, lockstep_on_data);
	/* NULL: off; Cyclone waits for a call under way */
	dds_return_t rc = dds_set_listener(c->rd_state, l);
	if (rc >= 0)
		rc = dds_set_listener(c->rd_reply, l);
	if (rc >= 0 && c->rd_reference > 0)
		rc = dds_set_listener(c->rd_reference, l);
	dds_delete_listener(l);
	return rc;
}

/* The pending step's time-out: its reply within opts->timeout_s of the
 * request, then its state within STATE_AFTER_REPLY_NS of the reply. */
static int64_t lockstep_deadline(const struct lockstep_run *lr)
{
	return lr->p.reply_ns != 0 ? lr->p.reply_ns + STATE_AFTER_REPLY_NS : lr->p.sent_ns + timeout_ns(lr->c);
}

/* This thread while the listener runs the loop: the end, or the pending
 * step's time-out (each step has its own: the loop may run for hours). */
static void lockstep_wait(struct lockstep_run *lr)
{
	pthread_mutex_lock(&lr->lock);
	while (!lr->finished) {
		int64_t until = lockstep_deadline(lr);
		if (now_ns() < until) {
			pthread_mutex_unlock(&lr->lock);
			struct timespec t = {.tv_sec = until / 1000000000, .tv_nsec = until % 1000000000};
			while (sem_clockwait(&lr->ended, CLOCK_MONOTONIC, &t) != 0 && errno == EINTR)
				;
			pthread_mutex_lock(&lr->lock);
		} else if (lr->p.reply_ns == 0) {
			lockstep_finish(lr, no_server(lr->c, "no StepReply"));
		} else { /* as step() does: on with the state in hand */
			lr->res->states_missing++;
			lockstep_turn(lr);
		}
	}
	pthread_mutex_unlock(&lr->lock);
}

static int lockstep_loop(struct client *c, const struct pamhil_controller *ctl, struct loop_state *ls,
			 struct pamhil_client_result *res)
{
	if (!c->have_state) /* the first step's state lost, and none before: nothing to act on */
		return no_server(c, "no PlantState");
	int64_t give_up = now_ns() + timeout_ns(c);
	while (!reference_ready(c, &c->state)) /* the first state's Reference, on this thread */
		if (!wait_data(c, give_up))
			return no_server(c, "no Reference for the state");
	/* the listener's argument: off again before this returns */
	struct lockstep_run lr = {.c = c, .ctl = ctl, .res = res, .ls = ls};
	if (pthread_mutex_init(&lr.lock, NULL) != 0 || sem_init(&lr.ended, 0, 0) != 0)
		return fail("lockstep loop", DDS_RETCODE_OUT_OF_RESOURCES);
	pthread_mutex_lock(&lr.lock);
	dds_return_t rc = lockstep_listen(c, &lr);
	if (rc >= 0)
		lockstep_turn(&lr); /* the first state is in: the first turn from here */
	pthread_mutex_unlock(&lr.lock);
	if (rc >= 0)
		lockstep_wait(&lr);
	lockstep_listen(c, NULL);
	pthread_mutex_destroy(&lr.lock);
	sem_destroy(&lr.ended);
	return rc < 0 ? fail("setting the lockstep listener", rc) : lr.rc;
}

static int run_loop(struct client *c, const struct pamhil_controller *ctl,
		    struct pamhil_client_result *res)
{
	double rate = c->status.rate_hz;
	bool lockstep = c->status.mode == pamhil_MODE_LOCKSTEP;
	struct loop_state ls = {0};
	/* the controller's rate in plant time */
	ls.per = (uint64_t)llround(rate / c->opts->rate_hz);
	if (ls.per < 1)
		ls.per = 1;
	ls.total = (uint64_t)llround(c->opts->duration_s * rate);
	int rc;

	if (lockstep) { /* one period under the first HOLD: the state to start from */
		if ((rc = step(c, 1, c->first_valve_seq, res)) != PAMHIL_EXIT_OK)
			return rc;
		rc = lockstep_loop(c, ctl, &ls, res);
		res->loop_plant_s = (double)(ls.last_seen - ls.seq_start) / rate;
		return rc;
	}
	int64_t give_up = now_ns() + timeout_ns(c);
	for (;;) {
		if (!c->have_state) {
			wait_data_alive(c, give_up, &rc);
			if (rc != PAMHIL_EXIT_OK)
				return rc;
			if (!c->have_state && now_ns() >= give_up)
				return no_server(c, "no PlantState");
			continue;
		}
		if (c->state.seq != ls.last_seen)
			give_up = now_ns() + timeout_ns(c);
		bool end;
		if ((rc = loop_act(c, ctl, &ls, res, false, &end)) != PAMHIL_EXIT_OK)
			return rc;
		if (end)
			break;
		if ((rc = await_next_state(c, give_up)) != PAMHIL_EXIT_OK)
			return rc;
	}
	res->loop_plant_s = (double)(ls.last_seen - ls.seq_start) / rate;
	return PAMHIL_EXIT_OK;
}

/* run_loop with its wall time, plant time and step round trips */
static int timed_run_loop(struct client *c, const struct pamhil_controller *ctl,
			  struct pamhil_client_result *res)
{
	static struct pamhil_steptime steptime; /* 44 kB: not on the stack */
	pamhil_steptime_init(&steptime);
	c->steptime = &steptime;
	int64_t t0 = now_ns();
	int rc = run_loop(c, ctl, res);
	res->loop_wall_s = (double)(now_ns() - t0) * 1e-9;
	c->steptime = NULL;
	pamhil_steptime_summarize(&steptime, &res->step_rtt);
	return rc;
}

int pamhil_client_run(const struct pamhil_client_opts *opts, const struct pamhil_controller *ctl,
		      struct pamhil_client_result *res)
{
	struct client c;
	memset(&c, 0, sizeof c);
	memset(res, 0, sizeof *res);
	c.opts = opts;
	pamhil_reference_book_init(&c.refs);
	int rc = setup(&c);
	if (rc != PAMHIL_EXIT_OK)
		goto out_delete;
	res->server_mode = c.status.mode;
	res->server_rate_hz = c.status.rate_hz;
	if (!(c.status.rate_hz > 0.0)) {
		fprintf(stderr, "pamhil client: server rate %g Hz: must be > 0\n", c.status.rate_hz);
		rc = PAMHIL_EXIT_NO_SERVER;
		goto out_delete;
	}
	/* HOLD for a few comms periods of the server first: that also clears a
	 * DDS deadline a previous controller left missed (it would trip the
	 * watchdog as soon as the plant reset re-arms it) */
	uint64_t hold_seq = 0;
	c.sent_counter = &res->commands_sent;
	if ((rc = hold_for(&c, DDS_MSECS(30), &hold_seq, res)) != PAMHIL_EXIT_OK)
		goto out_delete;
	if (opts->reset_plant) {
		uint64_t before;
		if ((rc = state_before_reset(&c, res, &before)) != PAMHIL_EXIT_OK)
			goto out_delete;
		pamhil_ServerCommand cmd = {.rig_id = opts->rig_id,
					    .seq = c.next_seq++,
					    .kind = pamhil_SERVER_PLANT_RESET};
		dds_return_t w = dds_write(c.wr_server, &cmd);
		if (w < 0) {
			rc = fail("writing ServerCommand", w);
			goto out_delete;
		}
		if ((rc = wait_acks(&c, c.wr_server, "PLANT_RESET not acknowledged")) != PAMHIL_EXIT_OK)
			goto out_delete;
		if ((rc = await_reset(&c, before, res)) != PAMHIL_EXIT_OK)
			goto out_delete;
	}
	c.first_valve_seq = c.last_valve_seq;
	rc = timed_run_loop(&c, ctl, res);
	/* leave the valve closed rather than in the last command */
	if (rc == PAMHIL_EXIT_OK) {
		uint64_t seq;
		c.sent_counter = NULL; /* not part of the run's count */
		if (send_valve(&c, pamhil_VALVE_HOLD, 0.0, &seq) == PAMHIL_EXIT_OK)
			dds_wait_for_acks(c.wr_valve, DDS_MSECS(500));
	}
out_delete:
	if (c.participant > 0)
		dds_delete(c.participant);
	return rc;
}
