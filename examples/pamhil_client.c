/* pamhil_client.c - the example controllers' loop (pamhil_client.h) on
 * libpamhil-client (server/client/pamhil/client.h, docs/client.md): the
 * session, its confirmed commands and its lockstep loop on the DDS receive
 * thread are the library's; this file is the examples' schedule (the HOLD
 * before the run, the plant reset, the control instants, the statistics).
 */
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <pamhil/client.h>

#include "pamhil_client.h"
#include "pamhil_limits.h"

/* the library's structs are the wire types field for field (it asserts so) */
_Static_assert(sizeof(struct pamhil_state) == sizeof(pamhil_PlantState), "pamhil_state is PlantState");
_Static_assert(sizeof(struct pamhil_reference) == sizeof(pamhil_Reference), "pamhil_reference is Reference");

struct client {
	const struct pamhil_client_opts *opts;
	struct pamhil_client *s;
	struct pamhil_status status;
	bool have_state;
	pamhil_PlantState state; /* the newest */
	int32_t last_mode;       /* the newest command written, */
	double last_u;           /* re-sent while we wait */
	int64_t last_write_ns;
	uint64_t *sent_counter;  /* res->commands_sent */
	struct pamhil_client_result *res;
	struct pamhil_steptime *steptime; /* the control loop's steps, NULL: not timed */
};

#define RESEND_NS (5 * 1000000LL) /* within the 10 ms deadline we offer */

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

static void to_wire_state(pamhil_PlantState *out, const struct pamhil_state *in)
{
	memcpy(out, in, sizeof *out);
}

static int fail(const struct client *c, const char *what)
{
	fprintf(stderr, "pamhil client: %s: %s\n", what, pamhil_client_error(c->s));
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
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.domain = c->opts->domain;
	o.rig_id = c->opts->rig_id;
	o.security = c->opts->security;
	o.timeout_s = c->opts->timeout_s;
	char err[256];
	c->s = pamhil_client_open(&o, err, sizeof err);
	if (c->s == NULL) {
		fprintf(stderr, "pamhil client: %s\n", err);
		return PAMHIL_EXIT_NO_SERVER;
	}
	if (pamhil_client_wait_server(c->s, c->opts->timeout_s, &c->status) != 0)
		return no_server(c, "no ServerStatus");
	return PAMHIL_EXIT_OK;
}

static bool lockstep_mode(const struct client *c)
{
	return c->status.mode == PAMHIL_MODE_LOCKSTEP;
}

static int send_valve(struct client *c, int32_t mode, double u)
{
	if (pamhil_client_valve(c->s, mode, u) != 0)
		return fail(c, "ValveCommand");
	c->last_mode = mode;
	c->last_u = u;
	c->last_write_ns = now_ns();
	if (c->sent_counter != NULL)
		(*c->sent_counter)++;
	return PAMHIL_EXIT_OK;
}

/* Re-send the newest command if RESEND_NS passed: while a controller waits
 * (for a state, a plant reset) the server's watchdog must still see it
 * alive. Sim and rig only: lockstep has no wall-clock watchdog. */
static int keep_alive(struct client *c)
{
	if (lockstep_mode(c) || now_ns() - c->last_write_ns < RESEND_NS)
		return PAMHIL_EXIT_OK;
	return send_valve(c, c->last_mode, c->last_u);
}

/* sim / rig: a state newer than the one in hand (or the first), keeping
 * alive; false at give_up */
static bool next_state(struct client *c, int64_t give_up, int *rc)
{
	for (;;) {
		*rc = keep_alive(c);
		if (*rc != PAMHIL_EXIT_OK)
			return false;
		int64_t now = now_ns();
		if (now >= give_up)
			return false;
		int64_t wait = c->last_write_ns + RESEND_NS - now;
		if (wait > give_up - now)
			wait = give_up - now;
		struct pamhil_state s;
		if (pamhil_client_latest(c->s, wait > 0 ? (double)wait * 1e-9 : 0.0, &s) == 0) {
			to_wire_state(&c->state, &s);
			c->have_state = true;
			return true;
		}
	}
}

/* Write HOLD every 5 ms for `span_ns` (once if 0). */
static int hold_for(struct client *c, int64_t span_ns)
{
	int64_t end = now_ns() + span_ns;
	for (;;) {
		int rc = send_valve(c, PAMHIL_VALVE_HOLD, 0.0);
		if (rc != PAMHIL_EXIT_OK)
			return rc;
		if (now_ns() >= end)
			return PAMHIL_EXIT_OK;
		nanosleep(&(struct timespec){.tv_nsec = RESEND_NS}, NULL);
	}
}

/* Lockstep, on this thread: step `periods` periods with the newest command;
 * the state after it lands in c->state. */
static int step(struct client *c, uint32_t periods)
{
	struct pamhil_state s;
	c->res->steps++;
	if (pamhil_client_step(c->s, periods, &s) != 0)
		return fail(c, "StepRequest");
	to_wire_state(&c->state, &s);
	c->have_state = true;
	return PAMHIL_EXIT_OK;
}

/* The period index at which plant time last restarted: PlantState.seq
 * counts the server's periods, t_sim_s those since the last plant reset. */
static int64_t reset_period(const struct client *c, const pamhil_PlantState *st)
{
	return (int64_t)st->seq - (int64_t)llround(st->t_sim_s * c->status.rate_hz);
}

/* The newest state, one from before the reset is sent (lockstep: one HOLD
 * period). */
static int state_before_reset(struct client *c, uint64_t *seq_out)
{
	int rc = PAMHIL_EXIT_OK;
	if (lockstep_mode(c))
		rc = step(c, 1);
	else if (!c->have_state && !next_state(c, now_ns() + timeout_ns(c), &rc) && rc == PAMHIL_EXIT_OK)
		return no_server(c, "no PlantState");
	if (rc != PAMHIL_EXIT_OK)
		return rc;
	*seq_out = c->state.seq;
	return PAMHIL_EXIT_OK;
}

/* After PLANT_RESET: until a state shows it applied, i.e. plant time
 * restarted at a period at or after `before` (an acknowledged reset may
 * still act a few periods later on a loaded machine). Lockstep: one HOLD
 * period per step, so the run starts from the same state every time. */
static int await_reset(struct client *c, uint64_t before)
{
	bool lockstep = lockstep_mode(c);
	int64_t give_up = now_ns() + timeout_ns(c);
	int rc = PAMHIL_EXIT_OK;
	for (int k = 0; !lockstep || k < 20; k++) {
		if (lockstep)
			rc = step(c, 1);
		else if (!next_state(c, give_up, &rc) && rc == PAMHIL_EXIT_OK)
			break;
		if (rc != PAMHIL_EXIT_OK)
			return rc;
		if (c->have_state && reset_period(c, &c->state) >= (int64_t)before)
			return PAMHIL_EXIT_OK;
	}
	return no_server(c, "PLANT_RESET never applied");
}

static void observe(const struct pamhil_controller *ctl, const pamhil_PlantState *st,
		    const pamhil_Reference *ref, struct pamhil_client_result *res, uint64_t *last_seen)
{
	if (*last_seen != 0 && st->seq > *last_seen + 1)
		res->states_missing += st->seq - *last_seen - 1;
	*last_seen = st->seq;
	res->states++;
	res->last = *st;
	if (st->safety_state != PAMHIL_SAFETY_NORMAL) {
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
	uint64_t seq_start, last_act, last_seen;
	bool started;
	double t_last_control;
};

/* the law's command for st, and when it acted */
static void control_once(const struct pamhil_controller *ctl, const pamhil_PlantState *st,
			 const pamhil_Reference *ref, struct loop_state *ls, const struct pamhil_client_result *res,
			 int32_t *mode, double *u)
{
	*mode = PAMHIL_VALVE_HOLD;
	*u = 0.0;
	double dt = res->commands_sent == 0 ? 0.0 : st->t_sim_s - ls->t_last_control;
	ctl->control(ctl->ctx, st, ref, dt, mode, u);
	ls->t_last_control = st->t_sim_s;
	ls->last_act = st->seq;
}

/* One turn of the control loop on a state: observe it, end the run once it
 * is long enough (returns false), else say whether to act on it (*act; in
 * lockstep every turn: each step ends at a control instant). */
static bool loop_turn(const struct pamhil_controller *ctl, struct loop_state *ls, struct pamhil_client_result *res,
		      const pamhil_PlantState *st, const pamhil_Reference *ref, bool lockstep, bool *act)
{
	if (st->seq != ls->last_seen)
		observe(ctl, st, ref, res, &ls->last_seen);
	if (!ls->started) {
		ls->started = true;
		ls->seq_start = st->seq;
		ls->last_act = st->seq - ls->per; /* act on this first state */
		ls->t_last_control = st->t_sim_s;
	}
	if (st->seq - ls->seq_start >= ls->total)
		return false;
	*act = st->seq - ls->last_act >= ls->per || lockstep;
	return true;
}

/* lockstep: the periods up to the next control, at most the run's end */
static uint32_t periods_to_next_control(const pamhil_PlantState *st, const struct loop_state *ls)
{
	uint64_t left = ls->total - (st->seq - ls->seq_start);
	return (uint32_t)(left < ls->per ? left : ls->per);
}

/* Lockstep: the loop on Cyclone's receive thread (pamhil_client_run_lockstep):
 * once a step is done the library calls lockstep_turn with its state, and
 * writes the command and the StepRequest it returns right there. A wake of
 * this thread per step would cost about as much as the rest of the step
 * (docs/benchmarks.md, "Lockstep round trip"). The control law and
 * observe() therefore run on that thread, one call at a time. */
struct lockstep_run {
	struct client *c;
	const struct pamhil_controller *ctl;
	struct loop_state *ls;
	int64_t sent_ns; /* the pending step's StepRequest, about */
};

static int lockstep_turn(void *arg, const struct pamhil_state *s, const struct pamhil_reference *r, int32_t *mode,
			 double *u, uint32_t *periods)
{
	struct lockstep_run *lr = arg;
	struct client *c = lr->c;
	if (lr->sent_ns != 0 && c->steptime != NULL)
		pamhil_steptime_add(c->steptime, now_ns() - lr->sent_ns);
	pamhil_Reference ref;
	if (r != NULL)
		memcpy(&ref, r, sizeof ref);
	to_wire_state(&c->state, s);
	bool act;
	if (!loop_turn(lr->ctl, lr->ls, c->res, &c->state, r != NULL ? &ref : NULL, true, &act))
		return 1;
	control_once(lr->ctl, &c->state, r != NULL ? &ref : NULL, lr->ls, c->res, mode, u);
	c->last_mode = *mode;
	c->last_u = *u;
	c->res->commands_sent++; /* the library writes it */
	c->res->steps++;
	*periods = periods_to_next_control(&c->state, lr->ls);
	lr->sent_ns = now_ns();
	return 0;
}

static int run_loop(struct client *c, const struct pamhil_controller *ctl, struct pamhil_client_result *res)
{
	double rate = c->status.rate_hz;
	struct loop_state ls = {0};
	/* the controller's rate in plant time */
	ls.per = (uint64_t)llround(rate / c->opts->rate_hz);
	if (ls.per < 1)
		ls.per = 1;
	ls.total = (uint64_t)llround(c->opts->duration_s * rate);
	int rc = PAMHIL_EXIT_OK;

	if (lockstep_mode(c)) { /* one period under HOLD first: the state to start from */
		struct lockstep_run lr = {.c = c, .ctl = ctl, .ls = &ls};
		res->steps++;
		if (pamhil_client_run_lockstep(c->s, 1, lockstep_turn, &lr) != 0)
			rc = fail(c, "lockstep");
		res->loop_plant_s = (double)(ls.last_seen - ls.seq_start) / rate;
		return rc;
	}
	int64_t give_up = now_ns() + timeout_ns(c);
	for (;;) {
		if (!c->have_state && !next_state(c, give_up, &rc))
			return rc != PAMHIL_EXIT_OK ? rc : no_server(c, "no PlantState");
		give_up = now_ns() + timeout_ns(c);
		pamhil_PlantState st = c->state;
		struct pamhil_reference r;
		pamhil_Reference ref;
		bool has_ref = pamhil_client_reference(c->s, &r) == 0;
		if (has_ref)
			memcpy(&ref, &r, sizeof ref);
		bool act;
		if (!loop_turn(ctl, &ls, res, &st, has_ref ? &ref : NULL, false, &act))
			break;
		if (act) {
			int32_t mode;
			double u;
			control_once(ctl, &st, has_ref ? &ref : NULL, &ls, res, &mode, &u);
			if ((rc = send_valve(c, mode, u)) != PAMHIL_EXIT_OK)
				return rc;
		}
		if (!next_state(c, give_up, &rc))
			return rc != PAMHIL_EXIT_OK ? rc : no_server(c, "no PlantState");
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
	c.res = res;
	int rc = setup(&c);
	if (rc != PAMHIL_EXIT_OK)
		goto out_close;
	res->server_mode = c.status.mode;
	res->server_rate_hz = c.status.rate_hz;
	if (!(c.status.rate_hz > 0.0)) {
		fprintf(stderr, "pamhil client: server rate %g Hz: must be > 0\n", c.status.rate_hz);
		rc = PAMHIL_EXIT_NO_SERVER;
		goto out_close;
	}
	/* HOLD for a few comms periods of the server first: that also clears a
	 * DDS deadline a previous controller left missed (it would trip the
	 * watchdog as soon as the plant reset re-arms it) */
	c.sent_counter = &res->commands_sent;
	if ((rc = hold_for(&c, 30 * 1000000LL)) != PAMHIL_EXIT_OK)
		goto out_close;
	if (opts->reset_plant) {
		uint64_t before;
		if ((rc = state_before_reset(&c, &before)) != PAMHIL_EXIT_OK)
			goto out_close;
		if (pamhil_client_reset_plant(c.s) != 0) {
			rc = fail(&c, "PLANT_RESET");
			goto out_close;
		}
		if ((rc = await_reset(&c, before)) != PAMHIL_EXIT_OK)
			goto out_close;
	}
	rc = timed_run_loop(&c, ctl, res);
	/* leave the valve closed rather than in the last command (the session's
	 * close waits for the server to acknowledge it) */
	c.sent_counter = NULL; /* not part of the run's count */
	if (rc == PAMHIL_EXIT_OK)
		(void)pamhil_client_valve(c.s, PAMHIL_VALVE_HOLD, 0.0);
out_close:
	pamhil_client_close(c.s);
	return rc;
}
