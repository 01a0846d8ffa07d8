/* pamctl_drive.c - pamctl as a controller in sim and lockstep modes
 * (pamctl_drive.h).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pamctl_drive.h"
#include "pamctl_names.h"
#include "pamhil_topics.h"

#define STREAM_PERIOD_NS ((int64_t)(1e9 / PAMCTL_STREAM_HZ))
/* Settling of a plant reset: this many HOLD periods at rest in a row, after
 * the reset was acknowledged, so that the reset has surely been applied. */
#define REST_PERIODS 20
#define SAFETY_RESET_EVERY_NS DDS_MSECS(250)

static int write_command(struct pamctl_drive *d)
{
	d->cmd.seq = pamctl_session_next_valve_seq(d->s);
	d->cmd.source_time_ns = pamhil_monotonic_ns();
	if (pamctl_session_write(d->s, PAMHIL_TOPIC_VALVE_COMMAND, &d->cmd) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	d->last_write_ns = d->cmd.source_time_ns;
	d->commands_sent++;
	if (d->cmd_changed)
		d->cmd_first_seq = d->cmd.seq;
	d->cmd_changed = false;
	return PAMCTL_EXIT_OK;
}

bool pamctl_drive_applied(const struct pamctl_drive *d, const pamhil_PlantState *st)
{
	return !d->cmd_changed && st->valve_mode == d->cmd.mode &&
	       st->last_valve_seq >= d->cmd_first_seq;
}

int pamctl_drive_start(struct pamctl_drive *d, struct pamctl_session *s)
{
	memset(d, 0, sizeof *d);
	d->s = s;
	int rc = pamctl_session_wait_server(s);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	if (s->status.mode != pamhil_MODE_SIM && s->status.mode != pamhil_MODE_LOCKSTEP &&
	    s->status.mode != pamhil_MODE_RIG) {
		fprintf(stderr, "pamctl: server mode %d is unknown\n", (int)s->status.mode);
		return PAMCTL_EXIT_NO_SERVER;
	}
	if (!(s->status.rate_hz > 0.0)) {
		fprintf(stderr, "pamctl: server reports rate %g Hz: must be > 0\n", s->status.rate_hz);
		return PAMCTL_EXIT_NO_SERVER;
	}
	d->lockstep = s->status.mode == pamhil_MODE_LOCKSTEP;
	d->rate_hz = s->status.rate_hz;
	d->cmd.rig_id = s->opt.rig_id;
	d->cmd.mode = pamhil_VALVE_HOLD;
	d->cmd.u = 0.0;
	d->cmd_changed = true;
	if (pamctl_session_reader(s, PAMHIL_TOPIC_PLANT_STATE) < 0 ||
	    pamctl_session_reader(s, PAMHIL_TOPIC_SAFETY_EVENT) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	if (d->lockstep && pamctl_session_reader(s, PAMHIL_TOPIC_STEP_REPLY) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	static const enum pamhil_topic_id sim_writers[] = {PAMHIL_TOPIC_VALVE_COMMAND,
							   PAMHIL_TOPIC_SERVER_COMMAND,
							   PAMHIL_TOPIC_DISTURBANCE};
	for (size_t i = 0; i < sizeof sim_writers / sizeof sim_writers[0]; i++) {
		/* a controller identity may not write ServerCommand or Disturbance: its
		 * scenario runs without them, and a reset or fault is refused when asked */
		if (sim_writers[i] != PAMHIL_TOPIC_VALVE_COMMAND &&
		    pamctl_session_writer_try(s, sim_writers[i]) == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
			continue;
		rc = pamctl_session_wait_matched(s, sim_writers[i]);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
	}
	if (d->lockstep) {
		rc = pamctl_session_wait_matched(s, PAMHIL_TOPIC_STEP_REQUEST);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
	}
	return PAMCTL_EXIT_OK;
}

int pamctl_drive_set_valve(struct pamctl_drive *d, int32_t mode, double u)
{
	d->cmd.mode = mode;
	d->cmd.u = u;
	d->cmd_changed = true;
	if (d->lockstep)
		return PAMCTL_EXIT_OK; /* goes out with the next step */
	return write_command(d);
}

static void print_stopped(const struct pamctl_drive *d, const char *what)
{
	fprintf(stderr, "pamctl: pamhild (rig %u, domain %u) stopped answering: %s within %.1f s\n",
		d->s->opt.rig_id, d->s->opt.domain, what, d->s->opt.timeout_s);
}

/* Keep the newest of the queued states newer than what was handed out. */
static bool pop_newer(struct pamctl_drive *d, pamhil_PlantState *out)
{
	pamhil_PlantState st;
	while (pamctl_session_pop_state(d->s, &st)) {
		if (d->have_last && st.seq <= d->last.seq)
			continue; /* a duplicate or an old period */
		*out = st;
		return true;
	}
	return false;
}

static void hand_out(struct pamctl_drive *d, const pamhil_PlantState *st, pamhil_PlantState *out)
{
	if (d->have_last && !d->lockstep && st->seq > d->last.seq + 1)
		d->states_missing += st->seq - d->last.seq - 1;
	d->last = *st;
	d->have_last = true;
	*out = *st;
}

static int next_sim(struct pamctl_drive *d, pamhil_PlantState *out)
{
	int64_t give_up = pamhil_monotonic_ns() + pamctl_session_timeout_ns(d->s);
	for (;;) {
		int64_t now = pamhil_monotonic_ns();
		if (now - d->last_write_ns >= STREAM_PERIOD_NS) {
			int rc = write_command(d);
			if (rc != PAMCTL_EXIT_OK)
				return rc;
			now = d->last_write_ns;
		}
		pamhil_PlantState st;
		if (pop_newer(d, &st)) {
			hand_out(d, &st, out);
			return PAMCTL_EXIT_OK;
		}
		if (now >= give_up) {
			print_stopped(d, "no PlantState");
			return PAMCTL_EXIT_NO_SERVER;
		}
		int64_t wait = d->last_write_ns + STREAM_PERIOD_NS - now;
		if (wait > give_up - now)
			wait = give_up - now;
		int n = pamctl_session_poll(d->s, wait);
		if (n < 0) {
			fprintf(stderr, "pamctl: DDS error: %s\n", dds_strretcode(n));
			return PAMCTL_EXIT_NO_SERVER;
		}
	}
}

/* The StepReply to step_seq and the state of the period it ended on: the
 * state whose plant time is the reply's (the same double from the server) or
 * whose seq is the reply's period index. */
static int next_lockstep(struct pamctl_drive *d, pamhil_PlantState *out)
{
	for (;;) {
		/* a command every step: the watchdog sees a live controller */
		int rc = write_command(d);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
		pamhil_StepRequest req = {
			.rig_id = d->s->opt.rig_id,
			.seq = pamctl_session_next_seq(d->s),
			.periods = 1,
			.valve_seq = d->cmd.seq,
			.operator_seq = 0,
		};
		if (pamctl_session_write(d->s, PAMHIL_TOPIC_STEP_REQUEST, &req) < 0)
			return PAMCTL_EXIT_NO_SERVER;
		d->steps++;

		int64_t give_up = pamhil_monotonic_ns() + pamctl_session_timeout_ns(d->s);
		int64_t state_give_up = 0; /* set once the reply is in */
		bool have_reply = false, have_state = false;
		pamhil_StepReply reply;
		pamhil_PlantState newest, st;
		for (;;) {
			while (pop_newer(d, &st)) {
				newest = st;
				have_state = true;
			}
			if (!have_reply && pamctl_session_take_reply(d->s, req.seq, &reply)) {
				have_reply = true;
				if (reply.status < 0) {
					fprintf(stderr, "pamctl: pamhild rejected step request %llu (%s)\n",
						(unsigned long long)req.seq,
						pamhil_reject_name(-reply.status - 1));
					return PAMCTL_EXIT_NO_SERVER;
				}
				/* the state is published with the reply; it travels best
				 * effort and may be lost: allow 1 s (a loaded machine delays
				 * it; a reproducible run needs it) */
				state_give_up = pamhil_monotonic_ns() + DDS_SECS(1);
			}
			if (have_reply && have_state &&
			    (newest.t_sim_s == reply.t_sim_s || newest.seq == reply.period)) {
				hand_out(d, &newest, out);
				return PAMCTL_EXIT_OK;
			}
			int64_t now = pamhil_monotonic_ns();
			if (have_reply && now >= state_give_up) {
				d->states_missing++; /* best effort: this state was lost */
				break;                /* step on */
			}
			if (!have_reply && now >= give_up) {
				print_stopped(d, "no StepReply");
				return PAMCTL_EXIT_NO_SERVER;
			}
			/* no keep-alive copies while the step is pending: the server's
			 * ValveCommand reader keeps the newest sample only, so a copy
			 * could replace the command the step names before it is taken */
			int n = pamctl_session_poll(d->s, (have_reply ? state_give_up : give_up) - now);
			if (n < 0) {
				fprintf(stderr, "pamctl: DDS error: %s\n", dds_strretcode(n));
				return PAMCTL_EXIT_NO_SERVER;
			}
		}
	}
}

int pamctl_drive_next(struct pamctl_drive *d, pamhil_PlantState *out)
{
	return d->lockstep ? next_lockstep(d, out) : next_sim(d, out);
}

/* An acknowledgement comes with the writer's next heartbeat, up to ~200 ms
 * here: keep the current command streaming meanwhile, so the server's
 * watchdog (and the DDS deadline our ValveCommand writer offers) sees no gap.
 * Not for the ValveCommand writer itself: the stream would never be all
 * acknowledged. */
static int wait_acks_streaming(struct pamctl_drive *d, enum pamhil_topic_id id)
{
	int64_t give_up = pamhil_monotonic_ns() + pamctl_session_timeout_ns(d->s);
	for (;;) {
		dds_return_t rc = dds_wait_for_acks(d->s->writer[id], STREAM_PERIOD_NS);
		if (rc == DDS_RETCODE_OK)
			return PAMCTL_EXIT_OK;
		if (rc != DDS_RETCODE_TIMEOUT || pamhil_monotonic_ns() >= give_up)
			return pamctl_session_wait_acks(d->s, id); /* says why, once */
		int wrc = write_command(d);
		if (wrc != PAMCTL_EXIT_OK)
			return wrc;
	}
}

int pamctl_drive_server_command(struct pamctl_drive *d, int32_t kind, const char *arg)
{
	pamhil_ServerCommand cmd = {
		.rig_id = d->s->opt.rig_id,
		.seq = pamctl_session_next_seq(d->s),
		.kind = kind,
	};
	if (arg != NULL)
		snprintf(cmd.arg, sizeof cmd.arg, "%s", arg);
	if (pamctl_session_write(d->s, PAMHIL_TOPIC_SERVER_COMMAND, &cmd) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	return wait_acks_streaming(d, PAMHIL_TOPIC_SERVER_COMMAND);
}

int pamctl_drive_disturb(struct pamctl_drive *d, pamhil_Disturbance *dist)
{
	dist->rig_id = d->s->opt.rig_id;
	dist->seq = pamctl_session_next_seq(d->s);
	dist->source_time_ns = pamhil_monotonic_ns();
	if (pamctl_session_write(d->s, PAMHIL_TOPIC_DISTURBANCE, dist) < 0)
		return PAMCTL_EXIT_NO_SERVER;
	return wait_acks_streaming(d, PAMHIL_TOPIC_DISTURBANCE);
}

/* The simulated plant rests exactly (x = 0 on the stop, p = p_A); a real
 * rig's sensors read noise around it: 1 mm, 5 mm/s, 5 kPa. */
static bool at_rest(const pamhil_PlantState *st, bool rig)
{
	const double x_tol = rig ? 1e-3 : 1e-9, v_tol = rig ? 5e-3 : 1e-9, p_tol = rig ? 5e-3 : 1e-9;
	return fabs(st->x_m) < x_tol && fabs(st->v_m_s) < v_tol &&
	       fabs(st->pressure_MPa_gauge) < p_tol;
}

/* The period index at which plant time last restarted: PlantState.seq
 * counts the server's periods, t_sim_s those since the last plant reset. */
static int64_t reset_period(const struct pamctl_drive *d, const pamhil_PlantState *st)
{
	return (int64_t)st->seq - (int64_t)llround(st->t_sim_s * d->rate_hz);
}

/* DDS Security: a controller identity may not write ServerCommand; it starts
 * from the rest the plant is in (a fresh server's initial state) */
static bool may_reset(struct pamctl_drive *d)
{
	if (pamctl_session_writer_try(d->s, PAMHIL_TOPIC_SERVER_COMMAND) != DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
		return true;
	fprintf(stderr, "pamctl: %s may not write ServerCommand: no plant reset, the run starts "
		"from the plant's present rest\n", d->s->opt.security);
	return false;
}

int pamctl_drive_reset_to_rest(struct pamctl_drive *d, pamhil_PlantState *rest)
{
	/* HOLD, written now in both modes (the reset's acknowledgement wait
	 * streams it) */
	int rc = pamctl_drive_set_valve(d, pamhil_VALVE_HOLD, 0.0);
	if (rc == PAMCTL_EXIT_OK && d->cmd_changed)
		rc = write_command(d);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	/* a state from before the reset is sent: the reset acts in a period at
	 * or after its seq, while an earlier reset acted before it. Counting the
	 * rest from an acknowledged reset is not enough: on a loaded machine the
	 * server may apply it after states that merely look like rest. */
	pamhil_PlantState before;
	rc = pamctl_drive_next(d, &before);
	if (rc != PAMCTL_EXIT_OK)
		return rc;
	/* rig mode: a real rig cannot be reset (pamhild refuses PLANT_RESET);
	 * the run starts from the rest the rig is in, with HOLD applied */
	bool rig = d->s->status.mode == pamhil_MODE_RIG, no_reset = rig || !may_reset(d);
	if (!no_reset) {
		rc = pamctl_drive_server_command(d, pamhil_SERVER_PLANT_RESET, NULL);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
	}
	int64_t give_up = pamhil_monotonic_ns() + pamctl_session_timeout_ns(d->s);
	int64_t last_safety_reset = 0;
	int resting = 0;
	while (resting < REST_PERIODS) {
		pamhil_PlantState st;
		rc = pamctl_drive_next(d, &st);
		if (rc != PAMCTL_EXIT_OK)
			return rc;
		bool normal = st.safety_state == pamhil_SAFETY_NORMAL;
		bool reset_seen = no_reset || reset_period(d, &st) >= (int64_t)before.seq;
		if (normal && reset_seen && pamctl_drive_applied(d, &st) && at_rest(&st, rig)) {
			resting++;
			*rest = st;
			continue;
		}
		resting = 0;
		int64_t now = pamhil_monotonic_ns();
		if (now >= give_up) {
			fprintf(stderr,
				"pamctl: the plant did not come to rest under HOLD within %.1f s "
				"(X_M %.4f m, p %.4f MPa, safety %s, cause %s%s)\n",
				d->s->opt.timeout_s, st.arm_position_m, st.pressure_MPa_gauge,
				pamhil_safety_state_name(st.safety_state),
				pamhil_cause_name(st.safety_cause),
				reset_seen ? "" : ", the plant reset not applied");
			return PAMCTL_EXIT_NO_SERVER;
		}
		if (!normal && now - last_safety_reset >= SAFETY_RESET_EVERY_NS) {
			/* a latched trip (e.g. the watchdog of an earlier controller);
			 * the HOLD streaming on refreshes the command age, so the cause
			 * goes away and the reset is accepted */
			rc = pamctl_drive_server_command(d, pamhil_SERVER_SAFETY_RESET, NULL);
			if (rc != PAMCTL_EXIT_OK)
				return rc;
			last_safety_reset = pamhil_monotonic_ns();
		}
	}
	return PAMCTL_EXIT_OK;
}
