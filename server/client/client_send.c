/* client_send.c - the commands of a libpamhil-client session and their
 * confirmation from the server's echo (docs/client.md, "Delivery"):
 *   ValveCommand, OperatorInput  sim / rig: a writer's first sample until
 *       PlantState.last_valve_seq / last_operator_seq reaches it; lockstep:
 *       the step that names it (client_lockstep.c)
 *   Disturbance      until ServerStatus.last_disturbance_seq is its seq
 *   ServerCommand    until ServerStatus.command_seq is its seq (the answer)
 * A resend is the same sample (the same seq): pamhild ignores it, and
 * echoes or answers it again.
 */
#include <math.h>
#include <string.h>

#include "client_convert.h"
#include "client_session.h"
#include "pamhil_limits.h"

static int64_t deadline(double timeout_s)
{
	return client_now_ns() + (int64_t)(timeout_s * 1e9);
}

/* the server's mode, waiting for its status if none came yet */
static int server_mode(struct pamhil_client *c)
{
	int mode = pamhil_client_mode(c);
	if (mode >= 0)
		return mode;
	if (pamhil_client_status(c, c->opt.timeout_s, NULL) != 0)
		return -1;
	return pamhil_client_mode(c);
}

/* ---- ValveCommand, OperatorInput ---- */

static int write_valve(struct pamhil_client *c)
{
	pamhil_ValveCommand v = {.rig_id = c->opt.rig_id, .seq = c->valve_seq, .source_time_ns = client_now_ns(),
				 .mode = c->valve_mode, .u = c->valve_u};
	return client_write(c, PAMHIL_TOPIC_VALVE_COMMAND, &v);
}

static int write_operator(struct pamhil_client *c)
{
	pamhil_OperatorInput o = {.rig_id = c->opt.rig_id, .seq = c->op_seq, .source_time_ns = client_now_ns(),
				  .force_N = c->op_force_N};
	return client_write(c, PAMHIL_TOPIC_OPERATOR_INPUT, &o);
}

int client_send_valve(struct pamhil_client *c, int32_t mode, double u)
{
	c->valve_seq = c->next_valve_seq++;
	c->valve_mode = mode;
	c->valve_u = u;
	return write_valve(c);
}

int client_resend_commands(struct pamhil_client *c)
{
	if (!c->valve_known && c->valve_seq != 0) {
		c->resends++;
		if (write_valve(c) != 0)
			return -1;
	}
	if (!c->op_known && c->op_seq != 0) {
		c->resends++;
		if (write_operator(c) != 0)
			return -1;
	}
	return 0;
}

struct echo_arg {
	bool operator;
	uint64_t seq;
	uint64_t blocked_before; /* ServerStatus.rejected[BLOCKED] as it was sent */
};

/* The state echoes the command; or, while the safety layer blocks commands
 * (they still reach the server and keep its watchdog fed), the server
 * counts it as blocked: delivered either way. */
static bool echoed(struct pamhil_client *c, void *arg)
{
	const struct echo_arg *a = arg;
	if (c->have_status && c->status.rejected[PAMHIL_REJECT_BLOCKED] > a->blocked_before)
		return true;
	if (!c->have_state)
		return false;
	return (a->operator ? c->state.last_operator_seq : c->state.last_valve_seq) >= a->seq;
}

static int resend_echo(struct pamhil_client *c, void *arg)
{
	const struct echo_arg *a = arg;
	c->resends++;
	return a->operator ? write_operator(c) : write_valve(c);
}

static void note_blocked(struct pamhil_client *c)
{
	pthread_mutex_lock(&c->lock);
	c->blocked_before = c->have_status ? c->status.rejected[PAMHIL_REJECT_BLOCKED] : 0;
	pthread_mutex_unlock(&c->lock);
}

/* sim / rig: the writer's first sample until the state echoes it */
static int confirm_first(struct pamhil_client *c, bool op)
{
	struct echo_arg a = {.operator = op, .seq = op ? c->op_seq : c->valve_seq, .blocked_before = c->blocked_before};
	int rc = client_wait(c, echoed, resend_echo, &a, deadline(c->opt.timeout_s), CLIENT_COMMAND_RESEND_NS);
	if (rc < 0)
		return -1;
	if (rc > 0) {
		pthread_mutex_lock(&c->lock);
		int safety = c->have_status ? c->status.safety_state : -1;
		pthread_mutex_unlock(&c->lock);
		return client_fail(c, "%s seq %llu: not in PlantState.%s within %.1f s%s", op ? "OperatorInput" : "ValveCommand",
				   (unsigned long long)a.seq, op ? "last_operator_seq" : "last_valve_seq", c->opt.timeout_s,
				   safety == PAMHIL_SAFETY_TRIPPED ? " (the server's safety layer is tripped: commands "
								     "blocked until pamhil_client_safety_reset)" : "");
	}
	if (op)
		c->op_known = true;
	else
		c->valve_known = true;
	return 0;
}

int pamhil_client_valve(struct pamhil_client *c, int32_t mode, double u)
{
	if (mode < PAMHIL_VALVE_EXHAUST || mode > PAMHIL_VALVE_PROPORTIONAL)
		return client_fail(c, "valve mode = %d: must be 0..3 (EXHAUST, HOLD, FILL, PROPORTIONAL)", (int)mode);
	if (!isfinite(u) || u < -1.0 || u > 1.0)
		return client_fail(c, "valve u = %g: must be in [-1, 1]", u);
	int server = server_mode(c);
	if (server < 0)
		return -1;
	note_blocked(c);
	if (client_send_valve(c, mode, u) != 0)
		return -1;
	if (server == PAMHIL_MODE_LOCKSTEP || c->valve_known)
		return 0;
	return confirm_first(c, false);
}

int pamhil_client_operator_force(struct pamhil_client *c, double force_N)
{
	if (!isfinite(force_N) || fabs(force_N) > PAMHIL_OPERATOR_FORCE_MAX_LIMIT_N)
		return client_fail(c, "operator force_N = %g: |Q| must be <= %g N", force_N,
				   (double)PAMHIL_OPERATOR_FORCE_MAX_LIMIT_N);
	int server = server_mode(c);
	if (server < 0)
		return -1;
	c->op_seq = c->next_seq++;
	c->op_force_N = force_N;
	note_blocked(c);
	if (write_operator(c) != 0)
		return -1;
	if (server == PAMHIL_MODE_LOCKSTEP || c->op_known)
		return 0;
	return confirm_first(c, true);
}

/* ---- answered by ServerStatus ---- */

struct status_wait {
	enum pamhil_topic_id id;
	union {
		pamhil_Disturbance dist;
		pamhil_ServerCommand cmd;
	} u;
	uint64_t refused_before; /* Disturbance: the refusals a Disturbance can earn, when it was sent */
};

static uint64_t disturbance_refusals(const pamhil_ServerStatus *s)
{
	return s->rejected[PAMHIL_REJECT_FAULT_RANGE] + s->rejected[PAMHIL_REJECT_NOT_FINITE] +
	       s->rejected[PAMHIL_REJECT_OUT_OF_ORDER];
}

static bool status_answered(struct pamhil_client *c, void *arg)
{
	const struct status_wait *w = arg;
	if (!c->have_status)
		return false;
	if (w->id == PAMHIL_TOPIC_DISTURBANCE)
		return c->status.last_disturbance_seq == w->u.dist.seq ||
		       disturbance_refusals(&c->status) > w->refused_before;
	return c->status.command_seq == w->u.cmd.seq;
}

static int resend_status_wait(struct pamhil_client *c, void *arg)
{
	struct status_wait *w = arg;
	c->resends++;
	return client_write(c, w->id, &w->u);
}

int pamhil_client_disturb(struct pamhil_client *c, int32_t kind, double at_time_s, double value, int32_t channel)
{
	if (kind < 0 || kind >= PAMHIL_FAULT_KIND_COUNT)
		return client_fail(c, "disturbance kind = %d: must be 0..%d (PAMHIL_FAULT_*)", (int)kind,
				   PAMHIL_FAULT_KIND_COUNT - 1);
	if (channel != PAMHIL_SENSOR_PRESSURE && channel != PAMHIL_SENSOR_POSITION)
		return client_fail(c, "disturbance channel = %d: must be 0 (pressure) or 1 (position)", (int)channel);
	if (!isfinite(at_time_s) || !isfinite(value))
		return client_fail(c, "disturbance at_time_s or value is not finite");
	if (server_mode(c) < 0)
		return -1;
	struct status_wait w = {.id = PAMHIL_TOPIC_DISTURBANCE};
	w.u.dist = (pamhil_Disturbance){.rig_id = c->opt.rig_id, .seq = c->next_seq++,
					.source_time_ns = client_now_ns(), .kind = kind, .at_time_s = at_time_s,
					.value = value, .channel = channel};
	pthread_mutex_lock(&c->lock);
	w.refused_before = disturbance_refusals(&c->status);
	pthread_mutex_unlock(&c->lock);
	if (client_write(c, PAMHIL_TOPIC_DISTURBANCE, &w.u.dist) != 0)
		return -1;
	int rc = client_wait(c, status_answered, resend_status_wait, &w, deadline(c->opt.timeout_s),
			     CLIENT_STATUS_RESEND_NS);
	if (rc < 0)
		return -1;
	if (rc > 0)
		return client_fail(c, "Disturbance seq %llu: not in ServerStatus.last_disturbance_seq within %.1f s",
				   (unsigned long long)w.u.dist.seq, c->opt.timeout_s);
	pthread_mutex_lock(&c->lock);
	bool echoed_it = c->status.last_disturbance_seq == w.u.dist.seq;
	pthread_mutex_unlock(&c->lock);
	if (!echoed_it)
		return client_fail(c, "Disturbance kind %d value %g: refused by pamhild (its log names the bound)",
				   (int)kind, value);
	return 0;
}

int pamhil_client_server_command(struct pamhil_client *c, int32_t kind, const char *arg, double timeout_s,
				 struct pamhil_status *st)
{
	if (kind < PAMHIL_SERVER_SAFETY_RESET || kind > PAMHIL_SERVER_PLANT_RESET)
		return client_fail(c, "server command kind = %d: must be 0..3 (PAMHIL_SERVER_*)", (int)kind);
	struct status_wait w = {.id = PAMHIL_TOPIC_SERVER_COMMAND};
	if (arg != NULL && strlen(arg) >= sizeof w.u.cmd.arg)
		return client_fail(c, "server command arg: %zu bytes, must be <= %zu", strlen(arg),
				   sizeof w.u.cmd.arg - 1);
	if (!(timeout_s > 0.0))
		return client_fail(c, "server command timeout_s = %g: must be > 0", timeout_s);
	if (server_mode(c) < 0)
		return -1;
	w.u.cmd = (pamhil_ServerCommand){.rig_id = c->opt.rig_id, .seq = c->next_seq++, .kind = kind};
	if (arg != NULL)
		strcpy(w.u.cmd.arg, arg);
	if (client_write(c, PAMHIL_TOPIC_SERVER_COMMAND, &w.u.cmd) != 0)
		return -1;
	int rc = client_wait(c, status_answered, resend_status_wait, &w, deadline(timeout_s),
			     CLIENT_STATUS_RESEND_NS);
	if (rc < 0)
		return -1;
	if (rc > 0)
		return client_fail(c, "ServerCommand seq %llu: no answer in ServerStatus within %.1f s",
				   (unsigned long long)w.u.cmd.seq, timeout_s);
	pamhil_ServerStatus s;
	pthread_mutex_lock(&c->lock);
	s = c->status;
	pthread_mutex_unlock(&c->lock);
	if (st != NULL)
		client_status_of(st, &s);
	if (s.command_status != 0)
		return client_fail(c, "ServerCommand kind %d refused by pamhild: %.128s", (int)kind, s.command_reason);
	return 0;
}

int pamhil_client_reset_plant(struct pamhil_client *c)
{
	return pamhil_client_server_command(c, PAMHIL_SERVER_PLANT_RESET, NULL, c->opt.timeout_s, NULL);
}

int pamhil_client_safety_reset(struct pamhil_client *c)
{
	return pamhil_client_server_command(c, PAMHIL_SERVER_SAFETY_RESET, NULL, c->opt.timeout_s, NULL);
}
