/* publisher.c - pamhild's publisher thread: drains the ring from the RT
 * thread (woken by its sem_post each period) into PlantState (each after
 * its Reference, when a stimulus gives one), SafetyEvent and StepReply
 * writes and the CSV recording, and publishes ServerStatus at
 * its rate from the RT thread's atomic statistics. Normal priority, on the
 * comms core; a slow disk or DDS write delays only this thread.
 */
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "comms.h"
#include "plant_state.h"
#include "publisher.h"
#include "pamhil_types.h"
#include "rec_tap.h"
#include "record_name.h"

struct publisher {
	/* the ring's consumer side and the recording: this thread's, and a
	 * lockstep stepping thread's (publisher_drain); never the RT thread's */
	pthread_mutex_t lock;
	struct recorder rec;
	uint64_t next_status_ns;
	uint64_t state_count;
	uint64_t status_seq, event_seq; /* the last ServerStatus / SafetyEvent seq written */
	struct command_answer answer;   /* the newest ServerCommand's */
	bool answered;                  /* answer holds one */
	struct command_answers past;    /* the answers a resend may ask for again */
};

static struct publisher pub = {.lock = PTHREAD_MUTEX_INITIALIZER}; /* one per process */

void publisher_fill_state(pamhil_PlantState *m, const struct hil_sample *x, uint32_t rig_id,
			  double p_atm_Pa)
{
	plant_state_of_sample(m, x, rig_id, p_atm_Pa);
}

void publisher_fill_event(pamhil_SafetyEvent *m, const struct rt_msg *msg, uint32_t rig_id,
			  uint64_t seq, double p_atm_Pa)
{
	const struct pam_safety_event *e = &msg->u.event.ev;
	*m = (pamhil_SafetyEvent){
		.rig_id = rig_id,
		.seq = seq,
		.period = e->period,
		.t_sim_s = e->t_s,
		.t_mono_ns = msg->u.event.t_mono_ns,
		.from_state = e->from,
		.to_state = e->to,
		.cause = e->cause,
		.actions = (int32_t)e->actions,
		.arm_position_m = e->arm_position_m,
		.arm_velocity_m_s = e->arm_velocity_m_s,
		.arm_accel_m_s2 = e->arm_accel_m_s2,
		.pressure_MPa_gauge = plant_state_gauge_MPa(e->p_Pa, p_atm_Pa),
		.load_estimate_kg = e->load_estimate_kg,
		.detail = e->value,
		.bound = e->bound,
		.faults = msg->u.event.faults,
		.fault_time_s = msg->u.event.fault_time_s,
	};
}

void publisher_format_event(char *buf, size_t len, const struct pam_safety_event *e)
{
	char actions[64];
	pam_safety_actions_format(e->actions, actions, sizeof actions);
	snprintf(buf, len, "safety %s -> %s: %s at t = %.4f s (period %llu): value %g, bound %g; actions %s",
		 pamhil_safety_state_name((int32_t)e->from), pamhil_safety_state_name((int32_t)e->to), pamhil_cause_name((int32_t)e->cause),
		 e->t_s, (unsigned long long)e->period, e->value, e->bound, actions);
}

void publisher_fill_reference(pamhil_Reference *m, const struct hil_sample *x, uint32_t rig_id)
{
	*m = (pamhil_Reference){
		.rig_id = rig_id,
		.seq = x->period,
		.t_from_s = x->t_s,
		.position_m = x->reference_position_m,
		.velocity_m_s = x->reference_has_velocity ? x->reference_velocity_m_s : 0.0,
		.has_velocity = x->reference_has_velocity,
	};
}

void publisher_fill_step_reply(pamhil_StepReply *m, const struct rt_msg *msg, uint32_t rig_id)
{
	*m = (pamhil_StepReply){
		.rig_id = rig_id,
		.seq = msg->u.step.seq,
		.period = msg->u.step.period,
		.t_sim_s = msg->u.step.t_s,
		.status = msg->u.step.status,
	};
}

static void fill_timing(pamhil_TimingStats *t, const struct timing_summary *x)
{
	t->min_us = x->min_us;
	t->mean_us = x->mean_us;
	t->p50_us = x->p50_us;
	t->p99_us = x->p99_us;
	t->max_us = x->max_us;
}

void publisher_fill_status(pamhil_ServerStatus *m, const struct server *s, uint64_t seq,
			   int64_t now_ns, bool recording, const struct command_answer *answer)
{
	const struct rt_stats *st = &s->stats;
	struct timing_summary w, c;
	timing_hist_summarize(&st->wake, &w);
	timing_hist_summarize(&st->compute, &c);
	memset(m, 0, sizeof *m);
	m->rig_id = s->cfg.rig_id;
	m->seq = seq;
	m->rate_hz = s->cfg.rate_hz;
	m->mode = s->cfg.mode;
	m->uptime_s = (double)(now_ns - s->start_mono_ns) * 1e-9;
	m->t_sim_s = (double)atomic_load(&st->t_sim_ns) * 1e-9;
	m->periods = atomic_load(&st->periods);
	m->overruns = atomic_load(&st->overruns);
	m->missed_periods = atomic_load(&st->missed_periods);
	fill_timing(&m->wake_latency, &w);
	fill_timing(&m->compute, &c);
	m->commands_applied = atomic_load(&st->commands_applied);
	m->commands_superseded = atomic_load(&st->commands_superseded) + atomic_load(&s->commands_unseen);
	for (int i = 0; i < pamhil_REJECT_COUNT; i++)
		m->rejected[i] = atomic_load(&s->rejected[i]);
	m->safety_state = atomic_load(&st->safety_state);
	m->safety_cause = atomic_load(&st->safety_cause);
	m->safety_trips = atomic_load(&st->safety_trips);
	m->rt_scheduling = atomic_load(&st->rt_granted);
	m->recording = recording;
	m->states_dropped = atomic_load(&st->states_dropped);
	m->reference_replayed = s->reference_replayed;
	if (answer != NULL) {
		m->command_seq = answer->seq;
		m->command_status = answer->status;
		_Static_assert(sizeof m->command_reason == sizeof answer->reason, "command_reason");
		memcpy(m->command_reason, answer->reason, sizeof m->command_reason);
	}
	m->secured = s->cfg.security[0] != '\0';
	m->insecure = s->core.backend.ops->needs_security && !m->secured && s->cfg.insecure;
	struct timing_summary rx, rp;
	timing_hist_summarize(&st->residual_x, &rx);
	timing_hist_summarize(&st->residual_p, &rp);
	m->residual_samples = rx.count;
	m->last_disturbance_seq = atomic_load(&s->last_disturbance_seq);
	/* the histograms' unit is 1 nm and 1 mPa: p99_us is in um and in Pa */
	m->residual_x_p99_m = rx.count ? rx.p99_us * 1e-6 : 0.0;
	m->residual_pressure_p99_MPa = rp.count ? rp.p99_us * 1e-6 : 0.0;
}

/* src into dst[cap], cut to fit */
static void copy_cut(char *dst, size_t cap, const char *src)
{
	size_t n = strnlen(src, cap - 1);
	memcpy(dst, src, n);
	dst[n] = '\0';
}

static void refuse_recording(struct server *s, const struct rec_request *rq, const char *reason,
			     struct command_answer *answer)
{
	char line[480];
	snprintf(line, sizeof line, "ServerCommand %llu RECORD_START: %.400s", (unsigned long long)rq->seq,
		 reason);
	server_count_reject(s, pamhil_REJECT_SERVER_COMMAND, line);
	answer->status = -pamhil_REJECT_SERVER_COMMAND - 1;
	copy_cut(answer->reason, sizeof answer->reason, reason);
}

static void start_recording(struct server *s, struct recorder *rec, const struct rec_request *rq,
			    struct command_answer *answer)
{
	char msg[400];
	/* the comms thread has checked both (validate.c); checked again where the file is made */
	if (!record_name_check(rq->name, msg, sizeof msg)) {
		refuse_recording(s, rq, msg, answer);
		return;
	}
	if (s->record_dirfd < 0) {
		refuse_recording(s, rq, "no record directory: set [log] record_dir", answer);
		return;
	}
	if (recorder_open_at(rec, s->record_dirfd, s->cfg.record_dir, rq->name, msg, sizeof msg) != 0) {
		refuse_recording(s, rq, msg, answer);
		return;
	}
	server_log(1, "recording every period to %s (RECORD_START %llu)", rec->path,
		   (unsigned long long)rq->seq);
}

static void stop_recording(struct recorder *rec, const struct rec_request *rq)
{
	if (!recorder_active(rec)) {
		server_log(1, "RECORD_STOP %llu: no recording was running", (unsigned long long)rq->seq);
		return;
	}
	server_log(1, "recording stopped (RECORD_STOP %llu%s): %llu rows in %s", (unsigned long long)rq->seq,
		   rec->by_command ? "" : ", the --record recording", rec->rows, rec->path);
	recorder_close(rec);
}

void publisher_recording_request(struct server *s, struct recorder *rec, const struct rec_request *rq,
				 struct command_answer *answer)
{
	*answer = (struct command_answer){.seq = rq->seq};
	switch (rq->kind) {
	case REC_REQ_START:
		start_recording(s, rec, rq, answer);
		break;
	case REC_REQ_STOP:
		stop_recording(rec, rq);
		break;
	default:
		answer->status = rq->status;
		copy_cut(answer->reason, sizeof answer->reason, rq->reason);
		break;
	}
}

static void write_state(struct server *s, const struct hil_sample *x)
{
	pamhil_PlantState m;
	publisher_fill_state(&m, x, s->cfg.rig_id, s->cfg.params.pneu.p_atm_Pa);
	dds_write(s->comms->wr_state, &m);
}

/* before the PlantState it holds for: a controller that has the state can
 * wait for its reference (docs/topics.md) */
static void write_reference(struct server *s, const struct hil_sample *x)
{
	pamhil_Reference m;
	publisher_fill_reference(&m, x, s->cfg.rig_id);
	dds_write(s->comms->wr_reference, &m);
}

static void write_event(struct server *s, struct publisher *p, const struct rt_msg *msg)
{
	pamhil_SafetyEvent m;
	char line[320];
	publisher_fill_event(&m, msg, s->cfg.rig_id, ++p->event_seq, s->cfg.params.pneu.p_atm_Pa);
	rec_tap_event(s, &p->rec, &m);
	publisher_format_event(line, sizeof line, &msg->u.event.ev);
	server_log(1, "%s", line);
	dds_write(s->comms->wr_event, &m);
}

static void write_step_reply(struct server *s, const struct rt_msg *msg)
{
	pamhil_StepReply m;
	publisher_fill_step_reply(&m, msg, s->cfg.rig_id);
	dds_write(s->comms->wr_step_reply, &m);
}

static void write_status(struct server *s, struct publisher *p)
{
	pamhil_ServerStatus m;
	int64_t now = server_now_ns();
	publisher_fill_status(&m, s, ++p->status_seq, now, recorder_active(&p->rec),
			      p->answered ? &p->answer : NULL);
	rec_tap_status(s, &p->rec, &m, now);
	dds_write(s->comms->wr_status, &m);
}

void command_answers_add(struct command_answers *a, const struct command_answer *x)
{
	a->item[a->next] = *x;
	a->next = (a->next + 1) % PUBLISHER_ANSWERS_KEPT;
	if (a->count < PUBLISHER_ANSWERS_KEPT)
		a->count++;
}

const struct command_answer *command_answers_find(const struct command_answers *a, uint64_t seq)
{
	for (unsigned i = 0; i < a->count; i++) {
		unsigned k = (a->next + PUBLISHER_ANSWERS_KEPT - 1 - i) % PUBLISHER_ANSWERS_KEPT;
		if (a->item[k].seq == seq)
			return &a->item[k];
	}
	return NULL;
}

static void handle_recording(struct server *s, struct publisher *p)
{
	struct rec_request rq;
	while (spsc_ring_pop(&s->rec_ring, &rq)) {
		if (rq.kind == REC_REQ_REPEAT) {
			/* a resend: the answer of the command it repeats, again */
			const struct command_answer *old = command_answers_find(&p->past, rq.seq);
			if (old != NULL) {
				p->answer = *old;
				p->answered = true;
			}
			continue;
		}
		publisher_recording_request(s, &p->rec, &rq, &p->answer);
		command_answers_add(&p->past, &p->answer);
		p->answered = true;
	}
}

static void drain_ring(struct server *s, struct publisher *p)
{
	static struct rt_msg msg;
	const double p_atm = s->cfg.params.pneu.p_atm_Pa;
	while (spsc_ring_pop(&s->out_ring, &msg)) {
		switch (msg.kind) {
		case RT_MSG_SAMPLE:
			recorder_write(&p->rec, &msg.u.sample, p_atm);
			rec_tap_sample(s, &p->rec, &msg.u.sample);
			if (p->state_count++ % s->cfg.state_decimation == 0) {
				if (msg.u.sample.has_reference)
					write_reference(s, &msg.u.sample);
				write_state(s, &msg.u.sample);
			}
			break;
		case RT_MSG_EVENT:
			write_event(s, p, &msg);
			break;
		case RT_MSG_STEP_REPLY:
			write_step_reply(s, &msg);
			break;
		case RT_MSG_VALVE:
			rec_tap_valve(s, &p->rec, &msg);
			break;
		}
	}
}

void publisher_drain(struct server *s)
{
	pthread_mutex_lock(&pub.lock);
	drain_ring(s, &pub);
	pthread_mutex_unlock(&pub.lock);
}

/* [log] record_dir, once: RECORD_START's files are created in this
 * descriptor's directory, whatever becomes of the path meanwhile */
static int open_record_dir(struct server *s)
{
	if (s->cfg.record_dir[0] == '\0')
		return 0;
	s->record_dirfd = open(s->cfg.record_dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (s->record_dirfd < 0) {
		server_log(0, "[log] record_dir = %s: %s", s->cfg.record_dir, strerror(errno));
		return -1;
	}
	return 0;
}

static void close_record_dir(struct server *s)
{
	if (s->record_dirfd >= 0)
		close(s->record_dirfd);
	s->record_dirfd = -1;
}

static void *publisher_main(void *arg)
{
	struct server *s = arg;
	struct publisher *p = &pub;
	const int64_t status_ns = (int64_t)(1e9 / s->cfg.status_hz);
	pthread_setname_np(pthread_self(), "pamhil-pub");
	p->next_status_ns = (uint64_t)server_now_ns();
	for (;;) {
		int64_t now = server_now_ns();
		int64_t until = (int64_t)p->next_status_ns;
		if (until - now > 50000000)
			until = now + 50000000;
		struct timespec t = {.tv_sec = until / 1000000000, .tv_nsec = until % 1000000000};
		if (until > now)
			sem_clockwait(&s->out_sem, CLOCK_MONOTONIC, &t);
		/* the lock: a lockstep step on the DDS thread drains the ring too
		 * (publisher_drain), and the recorder is written from both */
		pthread_mutex_lock(&p->lock);
		drain_ring(s, p);
		handle_recording(s, p);
		now = server_now_ns();
		rec_tap_inputs(s, &p->rec);
		rec_tap_tick(s, &p->rec, now);
		if (now >= (int64_t)p->next_status_ns) {
			write_status(s, p);
			p->next_status_ns += (uint64_t)status_ns;
			if ((int64_t)p->next_status_ns < now)
				p->next_status_ns = (uint64_t)now + (uint64_t)status_ns;
		}
		pthread_mutex_unlock(&p->lock);
		if (atomic_load(&s->rt_done) && spsc_ring_count(&s->out_ring) == 0)
			break;
	}
	pthread_mutex_lock(&p->lock);
	drain_ring(s, p);
	rec_tap_inputs(s, &p->rec);
	write_status(s, p);
	if (recorder_active(&p->rec)) {
		server_log(1, "recording: %llu rows in %s", p->rec.rows, p->rec.path);
		recorder_close(&p->rec);
	}
	rec_tap_close(s);
	close_record_dir(s);
	pthread_mutex_unlock(&p->lock);
	return NULL;
}

int publisher_open_recording(struct server *s)
{
	char msg[256];
	if (rec_tap_open(s, &pub.rec) != 0)
		return -1;
	if (open_record_dir(s) != 0) {
		rec_tap_close(s);
		return -1;
	}
	if (s->cfg.record_path[0] == '\0')
		return 0;
	if (recorder_open(&pub.rec, s->cfg.record_path, msg, sizeof msg) != 0) {
		server_log(0, "%s", msg);
		close_record_dir(s);
		rec_tap_close(s);
		return -1;
	}
	return 0;
}

void publisher_close_recording(struct server *s)
{
	recorder_close(&pub.rec);
	close_record_dir(s);
	rec_tap_close(s);
}

int publisher_start(struct server *s)
{
	if (pthread_create(&s->pub_thread, NULL, publisher_main, s) != 0)
		return -1;
	server_thread_priority(s->pub_thread, s->cfg.comms_priority, "publisher");
	return 0;
}

void publisher_join(struct server *s)
{
	pthread_join(s->pub_thread, NULL);
}
