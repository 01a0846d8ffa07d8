/* rec_tap.c - the publisher's hooks for the MCAP recording and the black
 * box (see rec_tap.h). */
#include <stdio.h>
#include <string.h>

#include "blackbox.h"
#include "pamhil_topics.h"
#include "plant_state.h"
#include "rec_tap.h"

static struct {
	struct blackbox *bb;
	char rig[16], mode[16], rate[32], status[32], decimation[16], domain[16];
	const char *meta[32];
} tap; /* one per process, as the publisher */

static void make_metadata(const struct server *s)
{
	snprintf(tap.rig, sizeof tap.rig, "%u", s->cfg.rig_id);
	snprintf(tap.mode, sizeof tap.mode, "%s", config_mode_name(s->cfg.mode));
	snprintf(tap.rate, sizeof tap.rate, "%g", s->cfg.rate_hz);
	snprintf(tap.status, sizeof tap.status, "%g", s->cfg.status_hz);
	snprintf(tap.decimation, sizeof tap.decimation, "%u", s->cfg.state_decimation);
	snprintf(tap.domain, sizeof tap.domain, "%u", s->cfg.domain);
	const char *kv[] = {
		"writer", "pamhild",
		"rig_id", tap.rig,
		"mode", tap.mode,
		"rate_hz", tap.rate,
		"status_hz", tap.status,
		"state_decimation", tap.decimation,
		"dds_domain", tap.domain,
		"log_time", "server CLOCK_MONOTONIC ns: PlantState and SafetyEvent at the end of their period, "
			    "ValveCommand at the start of the period that applied it, inputs on arrival, "
			    "ServerStatus as published",
		"publish_time", "the sample's own stamp (t_mono_ns; inputs: the writer's source_time_ns), else the log time",
		NULL,
	};
	memcpy(tap.meta, kv, sizeof kv);
}

static void update_flag(struct server *s, const struct recorder *rec)
{
	bool on = tap.bb != NULL || recorder_is_mcap(rec);
	if (atomic_load_explicit(&s->log_inputs, memory_order_relaxed) != on)
		atomic_store(&s->log_inputs, on);
}

int rec_tap_open(struct server *s, struct recorder *rec)
{
	make_metadata(s);
	rec->mcap_metadata = tap.meta;
	if (s->cfg.blackbox_s > 0) {
		struct blackbox_config c = {
			.before_s = s->cfg.blackbox_s,
			.after_s = s->cfg.blackbox_after_s,
			.rate_hz = s->cfg.rate_hz,
			.status_hz = s->cfg.status_hz,
			.metadata = tap.meta,
		};
		char msg[PATH_MAX + 200];
		snprintf(c.dir, sizeof c.dir, "%s", s->cfg.record_dir[0] != '\0' ? s->cfg.record_dir : ".");
		tap.bb = blackbox_create(&c, msg, sizeof msg);
		if (tap.bb == NULL) {
			server_log(0, "%s", msg);
			return -1;
		}
		server_log(1, "black box: %g s before and %g s after each trip into %s/ (%.1f MB)",
			   c.before_s, c.after_s, c.dir, (double)blackbox_memory_bytes(tap.bb) / 1e6);
	}
	/* the first period's command and the first input already go to an open MCAP file */
	atomic_store(&s->log_inputs, tap.bb != NULL || pamhil_mcap_is_mcap_path(s->cfg.record_path));
	return 0;
}

void rec_tap_close(struct server *s)
{
	atomic_store(&s->log_inputs, false);
	blackbox_destroy(tap.bb);
	tap.bb = NULL;
}

/* one message to both */
static void put(struct recorder *rec, enum pamhil_mcap_channel ch, const void *m, int64_t log_ns,
		int64_t pub_ns)
{
	recorder_put(rec, ch, m, log_ns, pub_ns);
	if (tap.bb != NULL)
		blackbox_put(tap.bb, ch, m, log_ns, pub_ns);
}

static bool wanted(const struct recorder *rec)
{
	return tap.bb != NULL || recorder_is_mcap(rec);
}

void rec_tap_sample(struct server *s, struct recorder *rec, const struct hil_sample *x)
{
	if (!wanted(rec))
		return;
	pamhil_PlantState m;
	plant_state_of_sample(&m, x, s->cfg.rig_id, s->cfg.params.pneu.p_atm_Pa);
	put(rec, PAMHIL_MCAP_PLANT_STATE, &m, m.t_mono_ns, m.t_mono_ns);
}

void rec_tap_valve(struct server *s, struct recorder *rec, const struct rt_msg *msg)
{
	if (!wanted(rec))
		return;
	const struct hil_valve_cmd *c = &msg->u.valve.cmd;
	pamhil_ValveCommand m = {.rig_id = s->cfg.rig_id, .seq = c->seq, .source_time_ns = c->source_time_ns,
				 .mode = c->mode, .u = c->u};
	int64_t log = msg->u.valve.t_mono_ns;
	put(rec, PAMHIL_MCAP_VALVE_COMMAND, &m, log, m.source_time_ns > 0 ? m.source_time_ns : log);
}

void rec_tap_event(struct server *s, struct recorder *rec, const pamhil_SafetyEvent *m)
{
	(void)s;
	if (!wanted(rec))
		return;
	put(rec, PAMHIL_MCAP_SAFETY_EVENT, m, m->t_mono_ns, m->t_mono_ns);
	if (tap.bb != NULL && m->to_state == pamhil_SAFETY_TRIPPED)
		blackbox_trip(tap.bb, m, m->t_mono_ns);
}

void rec_tap_status(struct server *s, struct recorder *rec, const pamhil_ServerStatus *m, int64_t now_ns)
{
	(void)s;
	if (wanted(rec))
		put(rec, PAMHIL_MCAP_SERVER_STATUS, m, now_ns, now_ns);
}

void rec_tap_inputs(struct server *s, struct recorder *rec)
{
	struct input_log_msg m;
	while (spsc_ring_pop(&s->input_log_ring, &m)) {
		if (!wanted(rec))
			continue;
		if (m.topic == PAMHIL_TOPIC_OPERATOR_INPUT)
			put(rec, PAMHIL_MCAP_OPERATOR_INPUT, &m.u.op, m.t_ns,
			    m.u.op.source_time_ns > 0 ? m.u.op.source_time_ns : m.t_ns);
		else
			put(rec, PAMHIL_MCAP_DISTURBANCE, &m.u.dist, m.t_ns,
			    m.u.dist.source_time_ns > 0 ? m.u.dist.source_time_ns : m.t_ns);
	}
}

void rec_tap_tick(struct server *s, struct recorder *rec, int64_t now_ns)
{
	update_flag(s, rec);
	recorder_tick(rec, now_ns);
}
