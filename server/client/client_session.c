/* client_session.c - a libpamhil-client session: the participant, the
 * readers and their listener, the writers on demand, the wait and its
 * hand-off, and the calls that only read the inbox (client_session.h).
 */
#include <errno.h>
#include <limits.h>
#include <linux/futex.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "client_convert.h"
#include "client_session.h"
#include "pamhil_security.h"

/* a spin of this long before the caller sleeps on the futex
 * (docs/client.md: measured against none); PAMHIL_CLIENT_SPIN_US overrides */
#define CLIENT_SPIN_NS_DEFAULT (0)
#define CLIENT_SPIN_NS_MAX (1000 * 1000LL)

#define STR(x) #x
#define VERSION_OF(a, b, c) STR(a) "." STR(b) "." STR(c)

const char *pamhil_client_version(void)
{
	return VERSION_OF(PAMHIL_CLIENT_VERSION_MAJOR, PAMHIL_CLIENT_VERSION_MINOR, PAMHIL_CLIENT_VERSION_PATCH);
}

int64_t client_now_ns(void)
{
	return pamhil_monotonic_ns();
}

int client_fail(struct pamhil_client *c, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(c->err, sizeof c->err, fmt, ap);
	va_end(ap);
	for (char *p = c->err; *p; p++) /* one line */
		if (*p == '\n')
			*p = ' ';
	return -1;
}

const char *pamhil_client_error(const struct pamhil_client *c)
{
	return c == NULL ? "no session" : c->err;
}

static const char *topic_label(enum pamhil_topic_id id)
{
	return pamhil_topic_name(id);
}

/* ---- the inbox, filled on Cyclone's receive thread ---- */

#define SAME_TOPIC(name)                                                                                   \
	_Static_assert((int)PAMHIL_CLIENT_TOPIC_##name == (int)PAMHIL_TOPIC_##name, "PAMHIL_CLIENT_TOPIC_" #name);
SAME_TOPIC(VALVE_COMMAND)
SAME_TOPIC(OPERATOR_INPUT)
SAME_TOPIC(DISTURBANCE)
SAME_TOPIC(PLANT_STATE)
SAME_TOPIC(SAFETY_EVENT)
SAME_TOPIC(SERVER_STATUS)
SAME_TOPIC(STEP_REQUEST)
SAME_TOPIC(STEP_REPLY)
SAME_TOPIC(SERVER_COMMAND)
SAME_TOPIC(REFERENCE)
SAME_TOPIC(COUNT)

union client_sample {
	pamhil_PlantState state;
	pamhil_ServerStatus status;
	pamhil_SafetyEvent event;
	pamhil_StepReply reply;
	pamhil_Reference ref;
	pamhil_ValveCommand valve;
	pamhil_OperatorInput op;
	pamhil_Disturbance dist;
	pamhil_StepRequest req;
	pamhil_ServerCommand cmd;
};

union client_public {
	struct pamhil_state state;
	struct pamhil_status status;
	struct pamhil_safety_event event;
	struct pamhil_step_reply reply;
	struct pamhil_reference ref;
	struct pamhil_valve_command valve;
	struct pamhil_operator_input op;
	struct pamhil_disturbance dist;
	struct pamhil_step_request req;
	struct pamhil_server_command cmd;
};

/* the rig a sample is of: every topic's first field */
static uint32_t sample_rig(const union client_sample *u)
{
	return u->state.rig_id;
}

static void to_public(union client_public *out, enum pamhil_topic_id id, const union client_sample *u)
{
	switch (id) {
	case PAMHIL_TOPIC_PLANT_STATE: client_state_of(&out->state, &u->state); break;
	case PAMHIL_TOPIC_SERVER_STATUS: client_status_of(&out->status, &u->status); break;
	case PAMHIL_TOPIC_SAFETY_EVENT: client_event_of(&out->event, &u->event); break;
	case PAMHIL_TOPIC_STEP_REPLY: client_reply_of(&out->reply, &u->reply); break;
	case PAMHIL_TOPIC_REFERENCE: client_reference_of(&out->ref, &u->ref); break;
	case PAMHIL_TOPIC_VALVE_COMMAND: client_valve_of(&out->valve, &u->valve); break;
	case PAMHIL_TOPIC_OPERATOR_INPUT: client_operator_of(&out->op, &u->op); break;
	case PAMHIL_TOPIC_DISTURBANCE: client_disturbance_of(&out->dist, &u->dist); break;
	case PAMHIL_TOPIC_STEP_REQUEST: client_request_of(&out->req, &u->req); break;
	case PAMHIL_TOPIC_SERVER_COMMAND: client_command_of(&out->cmd, &u->cmd); break;
	default: break;
	}
}

static void take_sample(struct pamhil_client *c, enum pamhil_topic_id id, const union client_sample *u)
{
	if (c->sub[id].fn != NULL && sample_rig(u) == c->opt.rig_id) {
		union client_public p;
		to_public(&p, id, u);
		c->sub[id].fn(c->sub[id].ctx, (enum pamhil_client_topic)id, &p);
	}
	switch (id) {
	case PAMHIL_TOPIC_PLANT_STATE:
		if (u->state.rig_id == c->opt.rig_id && (!c->have_state || u->state.seq > c->state.seq)) {
			c->state = u->state;
			c->have_state = true;
		}
		break;
	case PAMHIL_TOPIC_SERVER_STATUS:
		if (u->status.rig_id == c->opt.rig_id) {
			c->status = u->status;
			c->have_status = true;
			c->statuses++;
		}
		break;
	case PAMHIL_TOPIC_SAFETY_EVENT:
		if (u->event.rig_id == c->opt.rig_id && (!c->have_event || u->event.seq >= c->event.seq)) {
			c->event = u->event;
			c->have_event = true;
			if (c->event_fn != NULL) {
				struct pamhil_safety_event ev;
				client_event_of(&ev, &u->event);
				c->event_fn(c->event_ctx, &ev);
			}
		}
		break;
	case PAMHIL_TOPIC_STEP_REPLY: {
		struct client_step *p = &c->step;
		const pamhil_StepReply *r = &u->reply;
		bool mine = p->probe ? r->seq >= p->probe_first && r->seq <= p->seq : r->seq == p->seq;
		if (r->rig_id == c->opt.rig_id && p->active && mine && !p->replied) {
			p->reply = *r;
			p->replied = true;
			p->reply_ns = client_now_ns();
		}
		break;
	}
	case PAMHIL_TOPIC_REFERENCE:
		if (u->ref.rig_id == c->opt.rig_id) {
			c->refs[c->ref_next] = u->ref;
			c->ref_next = (c->ref_next + 1) % CLIENT_REFERENCES;
			if (c->ref_count < CLIENT_REFERENCES)
				c->ref_count++;
		}
		break;
	default:
		break;
	}
}

static enum pamhil_topic_id reader_topic(const struct pamhil_client *c, dds_entity_t rd)
{
	for (int i = 0; i < PAMHIL_TOPIC_COUNT; i++)
		if (c->rd[i] == rd)
			return (enum pamhil_topic_id)i;
	return PAMHIL_TOPIC_COUNT;
}

static void on_data(dds_entity_t rd, void *arg)
{
	struct pamhil_client *c = arg;
	union client_sample u;
	void *ptr[1] = {&u};
	dds_sample_info_t info;
	pthread_mutex_lock(&c->lock);
	bool replied = c->step.replied;
	enum pamhil_topic_id id = reader_topic(c, rd);
	if (id != PAMHIL_TOPIC_COUNT)
		while (dds_take(rd, ptr, &info, 1, 1) == 1)
			if (info.valid_data)
				take_sample(c, id, &u);
	if (c->step.active && c->step_hooks.judge != NULL)
		c->step_hooks.judge(c);
	if (c->run.on && c->step_hooks.turn != NULL)
		c->step_hooks.turn(c);
	/* a caller waiting for a step is woken only by what ends it (or by its
	 * reply: its state may then be lost); in run_lockstep only at the end:
	 * a wake per step would take the other core from the server */
	bool wake = c->run.on ? false
		  : c->step.active ? c->step.outcome != STEP_PENDING || c->step.replied != replied
				   : true;
	pthread_mutex_unlock(&c->lock);
	if (wake)
		client_wake(c);
}

/* ---- the hand-off ---- */

static long futex(_Atomic uint32_t *addr, int op, uint32_t val, const struct timespec *t)
{
	return syscall(SYS_futex, (uint32_t *)addr, op, val, t, NULL, 0);
}

void client_wake(struct pamhil_client *c)
{
	atomic_fetch_add(&c->gen, 1);
	if (atomic_load(&c->waiters) > 0)
		futex(&c->gen, FUTEX_WAKE_PRIVATE, INT_MAX, NULL);
}

/* until gen moves from g or until_ns: a spin of spin_ns, then the futex */
static void wait_gen(struct pamhil_client *c, uint32_t g, int64_t until_ns)
{
	int64_t now = client_now_ns();
	if (c->spin_ns > 0) {
		int64_t spin_until = now + c->spin_ns < until_ns ? now + c->spin_ns : until_ns;
		while (atomic_load_explicit(&c->gen, memory_order_acquire) == g) {
			__builtin_ia32_pause();
			if ((now = client_now_ns()) >= spin_until)
				break;
		}
		if (atomic_load(&c->gen) != g)
			return;
	}
	if (now >= until_ns)
		return;
	int64_t left = until_ns - now;
	struct timespec t = {.tv_sec = left / 1000000000, .tv_nsec = left % 1000000000};
	atomic_fetch_add(&c->waiters, 1);
	futex(&c->gen, FUTEX_WAIT_PRIVATE, g, &t);
	atomic_fetch_sub(&c->waiters, 1);
}

int client_wait(struct pamhil_client *c, client_pred pred, client_resend resend, void *arg,
		int64_t deadline_ns, int64_t resend_ns)
{
	int64_t next_resend = resend_ns > 0 ? client_now_ns() + resend_ns : INT64_MAX;
	for (;;) {
		pthread_mutex_lock(&c->lock);
		bool ok = pred(c, arg);
		uint32_t g = atomic_load(&c->gen);
		pthread_mutex_unlock(&c->lock);
		if (ok)
			return 0;
		int64_t now = client_now_ns();
		if (now >= deadline_ns)
			return 1;
		if (now >= next_resend) {
			if (resend(c, arg) < 0)
				return -1;
			next_resend = now + resend_ns;
			continue;
		}
		wait_gen(c, g, next_resend < deadline_ns ? next_resend : deadline_ns);
	}
}

/* ---- entities ---- */

static int64_t timeout_ns(double timeout_s)
{
	return (int64_t)(timeout_s * 1e9);
}

dds_entity_t client_writer(struct pamhil_client *c, enum pamhil_topic_id id)
{
	if (c->wr[id] > 0)
		return c->wr[id];
	dds_duration_t deadline = id == PAMHIL_TOPIC_VALVE_COMMAND ? PAMHIL_CLIENT_DEADLINE : DDS_INFINITY;
	dds_entity_t wr = pamhil_create_writer(c->participant, &c->topics, id, deadline);
	if (wr < 0) {
		client_fail(c, "cannot create the %s writer: %s%s", topic_label(id), dds_strretcode(wr),
			    wr == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ? " (not in this identity's permissions)" : "");
		return wr;
	}
	c->wr[id] = wr;
	/* this side's match first: a sample written before it goes nowhere */
	int64_t give_up = client_now_ns() + timeout_ns(c->opt.timeout_s);
	for (;;) {
		dds_publication_matched_status_t m;
		if (dds_get_publication_matched_status(wr, &m) == 0 && m.current_count > 0)
			return wr;
		if (client_now_ns() >= give_up) {
			client_fail(c, "no pamhild reader of %s matched within %.1f s (domain %u)", topic_label(id),
				    c->opt.timeout_s, c->opt.domain);
			return DDS_RETCODE_TIMEOUT;
		}
		dds_sleepfor(DDS_MSECS(1));
	}
}

int client_write(struct pamhil_client *c, enum pamhil_topic_id id, const void *sample)
{
	dds_entity_t wr = client_writer(c, id);
	if (wr < 0)
		return -1;
	dds_return_t rc = dds_write(wr, sample);
	if (rc < 0)
		return client_fail(c, "writing %s: %s", topic_label(id), dds_strretcode(rc));
	return 0;
}

/* A reader of the topic. Its history is deeper than the topic's KEEP_LAST
 * (the server's best-effort PlantState at 10 kHz): on_data takes every
 * sample, and a subscription sees every one of a burst. */
static dds_entity_t create_reader(struct pamhil_client *c, enum pamhil_topic_id id)
{
	if (c->topics.topic[id] < 0)
		return c->topics.topic[id];
	dds_qos_t *qos = pamhil_topic_qos(id, DDS_INFINITY);
	if (qos == NULL)
		return DDS_RETCODE_BAD_PARAMETER;
	dds_history_kind_t kind;
	int32_t depth;
	if (dds_qget_history(qos, &kind, &depth) && kind == DDS_HISTORY_KEEP_LAST)
		dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, CLIENT_SUBSCRIPTION_DEPTH);
	dds_entity_t rd = dds_create_reader(c->participant, c->topics.topic[id], qos, NULL);
	dds_delete_qos(qos);
	return rd;
}

/* The reader of one topic with the session's listener, then what came
 * before the listener. A reader DDS Security does not allow this identity
 * stays unused (< 0); other failures are -1 with the error set. */
static int add_reader(struct pamhil_client *c, enum pamhil_topic_id id)
{
	dds_entity_t rd = create_reader(c, id);
	if (rd < 0 && rd != DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
		return client_fail(c, "cannot create the %s reader: %s", topic_label(id), dds_strretcode(rd));
	pthread_mutex_lock(&c->lock);
	c->rd[id] = rd; /* on_data knows a reader by its handle */
	pthread_mutex_unlock(&c->lock);
	if (rd < 0)
		return 0;
	dds_listener_t *l = dds_create_listener(c);
	if (l == NULL)
		return client_fail(c, "cannot create a DDS listener");
	dds_lset_data_available(l, on_data);
	dds_return_t rc = dds_set_listener(rd, l);
	dds_delete_listener(l);
	if (rc < 0)
		return client_fail(c, "cannot set the %s reader's listener: %s", topic_label(id), dds_strretcode(rc));
	on_data(rd, c);
	return 0;
}

static int create_readers(struct pamhil_client *c)
{
	uint32_t want = c->opt.readers != 0 ? c->opt.readers : PAMHIL_CLIENT_READERS_DEFAULT;
	want |= PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_SERVER_STATUS);
	for (int id = 0; id < PAMHIL_TOPIC_COUNT; id++)
		if ((want & PAMHIL_CLIENT_READ(id)) && add_reader(c, (enum pamhil_topic_id)id) != 0)
			return -1;
	if (c->rd[PAMHIL_TOPIC_SERVER_STATUS] < 0)
		return client_fail(c, "cannot read ServerStatus: not in this identity's permissions");
	return 0;
}

int pamhil_client_subscribe(struct pamhil_client *c, enum pamhil_client_topic topic, pamhil_sample_fn fn,
			    void *ctx)
{
	if (!((int)topic >= 0 && (int)topic < PAMHIL_CLIENT_TOPIC_COUNT))
		return client_fail(c, "pamhil_client_subscribe: topic = %d: must be in [0, %d)", (int)topic,
				   PAMHIL_CLIENT_TOPIC_COUNT);
	enum pamhil_topic_id id = (enum pamhil_topic_id)topic;
	pthread_mutex_lock(&c->lock);
	c->sub[id].fn = fn;
	c->sub[id].ctx = ctx;
	bool have = c->rd[id] != 0;
	pthread_mutex_unlock(&c->lock);
	if (!have && fn != NULL && add_reader(c, id) != 0)
		return -1;
	if (c->rd[id] < 0)
		return client_fail(c, "cannot read %s: not in this identity's permissions (DDS Security)",
				   topic_label(id));
	return 0;
}

static int64_t spin_from_env(void)
{
	const char *v = getenv("PAMHIL_CLIENT_SPIN_US");
	if (v == NULL || *v == '\0')
		return CLIENT_SPIN_NS_DEFAULT;
	char *end;
	double us = strtod(v, &end);
	if (*end != '\0' || !(us >= 0.0))
		return CLIENT_SPIN_NS_DEFAULT;
	int64_t ns = (int64_t)(us * 1e3);
	return ns > CLIENT_SPIN_NS_MAX ? CLIENT_SPIN_NS_MAX : ns;
}

static void copy_err(char *err, size_t len, const char *msg)
{
	if (err != NULL && len > 0)
		snprintf(err, len, "%s", msg);
}

static int check_options(const struct pamhil_client_options *o, char *msg, size_t len)
{
	if (!(o->timeout_s > 0.0 && o->timeout_s <= 3600.0)) {
		snprintf(msg, len, "pamhil_client_options.timeout_s = %g: must be in (0, 3600] s", o->timeout_s);
		return -1;
	}
	if (o->domain > 232) {
		snprintf(msg, len, "pamhil_client_options.domain = %u: must be in [0, 232]", o->domain);
		return -1;
	}
	if (o->readers >= PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_COUNT)) {
		snprintf(msg, len, "pamhil_client_options.readers = 0x%x: only PAMHIL_CLIENT_READ() bits below 0x%x",
			 o->readers, PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_COUNT));
		return -1;
	}
	if (o->security != NULL && strlen(o->security) >= 4096) {
		snprintf(msg, len, "pamhil_client_options.security: longer than 4095 bytes");
		return -1;
	}
	return 0;
}

struct pamhil_client *pamhil_client_open(const struct pamhil_client_options *o, char *err, size_t err_len)
{
	static const struct pamhil_client_options defaults = PAMHIL_CLIENT_OPTIONS_INIT;
	char msg[PAMHIL_SECURITY_MSG_MAX];
	if (o == NULL)
		o = &defaults;
	if (check_options(o, msg, sizeof msg) != 0) {
		copy_err(err, err_len, msg);
		return NULL;
	}
	struct pamhil_client *c = calloc(1, sizeof *c);
	if (c == NULL) {
		copy_err(err, err_len, "out of memory");
		return NULL;
	}
	c->opt = *o;
	if (o->security != NULL)
		snprintf(c->security, sizeof c->security, "%s", o->security);
	c->opt.security = c->security[0] ? c->security : NULL;
	c->spin_ns = spin_from_env();
	pthread_mutex_init(&c->lock, NULL);
	/* seqs grow across sessions too: from the wall clock in ns */
	struct timespec t;
	clock_gettime(CLOCK_REALTIME, &t);
	c->next_seq = (uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec;
	c->next_valve_seq = c->next_seq;

	c->participant = pamhil_participant_create((dds_domainid_t)o->domain, c->opt.security, msg, sizeof msg);
	if (c->participant < 0) {
		copy_err(err, err_len, msg);
		pthread_mutex_destroy(&c->lock);
		free(c);
		return NULL;
	}
	dds_return_t rc = pamhil_topics_create(c->participant, &c->topics);
	if (rc < 0)
		client_fail(c, "cannot create the pamhil topics: %s", dds_strretcode(rc));
	if (rc < 0 || create_readers(c) != 0) {
		copy_err(err, err_len, c->err);
		pamhil_client_close(c);
		return NULL;
	}
	return c;
}

void pamhil_client_close(struct pamhil_client *c)
{
	if (c == NULL)
		return;
	dds_delete(c->participant); /* waits for a listener still running */
	pthread_mutex_destroy(&c->lock);
	free(c);
}

/* ---- the server ---- */

int client_mode_locked(const struct pamhil_client *c)
{
	return c->have_status ? c->status.mode : -1;
}

int pamhil_client_mode(const struct pamhil_client *c)
{
	struct pamhil_client *m = (struct pamhil_client *)c; /* the lock only */
	pthread_mutex_lock(&m->lock);
	int mode = client_mode_locked(c);
	pthread_mutex_unlock(&m->lock);
	return mode;
}

static bool have_status(struct pamhil_client *c, void *arg)
{
	(void)arg;
	return c->have_status;
}

static int no_resend(struct pamhil_client *c, void *arg)
{
	(void)c;
	(void)arg;
	return 0;
}

int pamhil_client_status(struct pamhil_client *c, double timeout_s, struct pamhil_status *st)
{
	if (!(timeout_s >= 0.0))
		return client_fail(c, "pamhil_client_status: timeout_s = %g: must be >= 0", timeout_s);
	int rc = client_wait(c, have_status, no_resend, NULL, client_now_ns() + timeout_ns(timeout_s), 0);
	if (rc != 0)
		return client_fail(c, "no ServerStatus of rig %u on DDS domain %u within %.1f s (is pamhild running?)",
				   c->opt.rig_id, c->opt.domain, timeout_s);
	if (st != NULL) {
		pthread_mutex_lock(&c->lock);
		client_status_of(st, &c->status);
		pthread_mutex_unlock(&c->lock);
	}
	return 0;
}

struct after_arg {
	uint64_t seq;
};

static bool status_after(struct pamhil_client *c, void *arg)
{
	const struct after_arg *a = arg;
	return c->have_status && c->status.seq > a->seq;
}

int pamhil_client_status_after(struct pamhil_client *c, uint64_t seq, double timeout_s, struct pamhil_status *st)
{
	if (!(timeout_s >= 0.0))
		return client_fail(c, "pamhil_client_status_after: timeout_s = %g: must be >= 0", timeout_s);
	struct after_arg a = {.seq = seq};
	if (client_wait(c, status_after, no_resend, &a, client_now_ns() + timeout_ns(timeout_s), 0) != 0)
		return client_fail(c, "no ServerStatus of rig %u after seq %llu on DDS domain %u within %.1f s",
				   c->opt.rig_id, (unsigned long long)seq, c->opt.domain, timeout_s);
	if (st != NULL) {
		pthread_mutex_lock(&c->lock);
		client_status_of(st, &c->status);
		pthread_mutex_unlock(&c->lock);
	}
	return 0;
}

int pamhil_client_flush(struct pamhil_client *c, double timeout_s)
{
	if (!(timeout_s >= 0.0 && timeout_s <= 3600.0))
		return client_fail(c, "pamhil_client_flush: timeout_s = %g: must be in [0, 3600] s", timeout_s);
	int64_t until = client_now_ns() + timeout_ns(timeout_s);
	for (int id = 0; id < PAMHIL_TOPIC_COUNT; id++) {
		if (c->wr[id] <= 0)
			continue;
		int64_t left = until - client_now_ns();
		dds_return_t rc = dds_wait_for_acks(c->wr[id], left > 0 ? left : 0);
		if (rc == DDS_RETCODE_TIMEOUT)
			return client_fail(c, "%s: not every sample acknowledged within %.3f s", topic_label(id),
					   timeout_s);
		if (rc < 0)
			return client_fail(c, "%s: waiting for acknowledgements: %s", topic_label(id),
					   dds_strretcode(rc));
	}
	return 0;
}

int pamhil_client_wait_server(struct pamhil_client *c, double timeout_s, struct pamhil_status *st)
{
	if (pamhil_client_status(c, timeout_s, st) != 0)
		return -1;
	/* lockstep: the step's writer now, so that its discovery overlaps the
	 * caller's set-up; an identity that may not step (an observer) is told
	 * so by its first step, not here */
	if (pamhil_client_mode(c) == PAMHIL_MODE_LOCKSTEP && client_writer(c, PAMHIL_TOPIC_STEP_REQUEST) < 0)
		c->err[0] = '\0';
	return 0;
}

/* ---- the states ---- */

struct newer_arg {
	uint64_t after;
	bool any;
};

static bool newer_state(struct pamhil_client *c, void *arg)
{
	const struct newer_arg *a = arg;
	return c->have_state && (!a->any || c->state.seq > a->after);
}

int pamhil_client_latest(struct pamhil_client *c, double timeout_s, struct pamhil_state *s)
{
	if (!(timeout_s >= 0.0))
		return client_fail(c, "pamhil_client_latest: timeout_s = %g: must be >= 0", timeout_s);
	if (c->rd[PAMHIL_TOPIC_PLANT_STATE] == 0)
		return client_fail(c, "this session reads no PlantState (pamhil_client_options.readers, "
				      "pamhil_client_subscribe)");
	struct newer_arg a = {.after = c->returned_seq, .any = c->returned_any};
	if (client_wait(c, newer_state, no_resend, &a, client_now_ns() + timeout_ns(timeout_s), 0) != 0)
		return client_fail(c, "no PlantState of rig %u %swithin %.3f s", c->opt.rig_id,
				   c->returned_any ? "newer than the last one " : "", timeout_s);
	pthread_mutex_lock(&c->lock);
	c->returned = c->state;
	pthread_mutex_unlock(&c->lock);
	c->returned_seq = c->returned.seq;
	c->returned_any = true;
	if (s != NULL)
		client_state_of(s, &c->returned);
	return 0;
}

int pamhil_client_reference(struct pamhil_client *c, struct pamhil_reference *r)
{
	if (!c->returned_any)
		return client_fail(c, "pamhil_client_reference: no state handed out yet");
	const pamhil_Reference *best = NULL;
	pthread_mutex_lock(&c->lock);
	for (unsigned i = 0; i < c->ref_count; i++) {
		const pamhil_Reference *x = &c->refs[i];
		if (x->seq <= c->returned_seq && (best == NULL || x->seq > best->seq))
			best = x;
	}
	if (best != NULL && best->t_from_s > c->returned.t_sim_s) /* from before a plant reset */
		best = NULL;
	pamhil_Reference copy;
	if (best != NULL)
		copy = *best;
	pthread_mutex_unlock(&c->lock);
	if (best == NULL)
		return client_fail(c, "no Reference for the state of period %llu (pamhild --stimulus publishes them)",
				   (unsigned long long)c->returned_seq);
	if (r != NULL)
		client_reference_of(r, &copy);
	return 0;
}

uint64_t pamhil_client_resends(const struct pamhil_client *c)
{
	return c->resends;
}

int pamhil_client_last_event(struct pamhil_client *c, struct pamhil_safety_event *ev)
{
	pthread_mutex_lock(&c->lock);
	bool have = c->have_event;
	pamhil_SafetyEvent e = c->event;
	pthread_mutex_unlock(&c->lock);
	if (!have)
		return client_fail(c, "no SafetyEvent received from rig %u", c->opt.rig_id);
	if (ev != NULL)
		client_event_of(ev, &e);
	return 0;
}

int pamhil_client_on_safety_event(struct pamhil_client *c, pamhil_safety_event_fn fn, void *ctx)
{
	pthread_mutex_lock(&c->lock);
	c->event_fn = fn;
	c->event_ctx = ctx;
	pthread_mutex_unlock(&c->lock);
	return 0;
}
