/* rt_loop.c - pamhild's real-time thread. RT-SAFE (after rt_prepare()).
 *
 * SCHED_FIFO at the configured priority, pinned to its core, stack
 * pre-faulted (memory is mlockall'ed by main). Sim and rig: wake at absolute
 * times (clock_nanosleep TIMER_ABSTIME), so one late period never shifts the
 * next; an overrun (a period that ends after the next one should have
 * started) is counted, and the policy skips the missed periods or runs them
 * back to back. Lockstep: wait on a semaphore the comms thread posts with each
 * StepRequest (and, should the ring to the publisher be full, for room for
 * the StepReply: nothing there runs on wall-clock time); with [rt]
 * lockstep_thread = dds the DDS thread that received a request runs it with
 * the same code (rt_lockstep_on_caller) and this thread only waits for the
 * stop. Per period: newest inputs from the rings, hil_core_period(),
 * the sample into the ring to the publisher, wake latency and compute time
 * into the histograms. No DDS, no allocation, no lock, no I/O.
 */
#include <errno.h>
#include <sched.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include "pamhil.h"
#include "rt_plan.h"
#include "server.h"

#define RT_STACK_BYTES (1024 * 1024)
#define RT_PREFAULT_BYTES (256 * 1024)

static inline int64_t ts_ns(const struct timespec *t)
{
	return (int64_t)t->tv_sec * 1000000000 + t->tv_nsec;
}

static inline struct timespec ns_ts(int64_t ns)
{
	struct timespec t = {.tv_sec = ns / 1000000000, .tv_nsec = ns % 1000000000};
	return t;
}

static inline int64_t mono_ns(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t); /* vDSO: no syscall */
	return ts_ns(&t);
}

static inline void count(_Atomic uint64_t *c, uint64_t d)
{
	atomic_store_explicit(c, atomic_load_explicit(c, memory_order_relaxed) + d,
			      memory_order_relaxed);
}

/* Touch the stack once so that no page fault happens in the loop. */
static void __attribute__((noinline)) prefault_stack(void)
{
	volatile unsigned char buf[RT_PREFAULT_BYTES];
	for (size_t i = 0; i < sizeof buf; i += 4096)
		buf[i] = 0;
	(void)buf[0];
}

/* Newest commands up to a seq limit (0: no limit). A command beyond the
 * limit stays in the ring for a later step: lockstep stays reproducible even
 * when the controller's next command is already here. Returns how many were
 * taken: all but the newest are superseded. */
static unsigned take_valve(struct server *s, uint64_t limit, struct hil_valve_cmd *out)
{
	unsigned taken = 0;
	const struct hil_valve_cmd *p;
	while ((p = spsc_ring_peek(&s->valve_ring)) != NULL) {
		if (!rt_plan_releases(p->seq, limit))
			break;
		*out = *p;
		spsc_ring_drop(&s->valve_ring);
		taken++;
	}
	return taken;
}

static bool take_operator(struct server *s, uint64_t limit, struct hil_operator_cmd *out)
{
	bool have = false;
	const struct hil_operator_cmd *p;
	while ((p = spsc_ring_peek(&s->op_ring)) != NULL) {
		if (!rt_plan_releases(p->seq, limit))
			break;
		*out = *p;
		spsc_ring_drop(&s->op_ring);
		have = true;
	}
	return have;
}

static void publish(struct server *s, const struct rt_msg *m, _Atomic uint64_t *drops)
{
	if (!spsc_ring_push(&s->out_ring, m))
		count(drops, 1);
}

/* The period's inputs from the rings and the backend's hardware. The
 * commands and faults live in static storage: the RT thread's only. Returns
 * how many valve commands were taken (all but the newest are superseded). */
static unsigned take_inputs(struct server *s, int64_t now_ns, int64_t stall_ns,
			    uint64_t valve_limit, uint64_t op_limit, struct hil_period_in *in)
{
	static struct hil_fault faults[HIL_FAULT_QUEUE];
	static struct hil_valve_cmd vc;
	static struct hil_operator_cmd oc;
	int ctrl;

	memset(in, 0, sizeof *in);
	in->now_ns = now_ns;
	in->stall_ns = stall_ns;
	unsigned valves = take_valve(s, valve_limit, &vc);
	if (valves > 0)
		in->valve = &vc;
	if (take_operator(s, op_limit, &oc))
		in->op = &oc;
	while (in->n_faults < HIL_FAULT_QUEUE && spsc_ring_pop(&s->fault_ring, &faults[in->n_faults]))
		in->n_faults++;
	in->faults = faults;
	while (spsc_ring_pop(&s->ctrl_ring, &ctrl)) {
		if (ctrl == RT_CTRL_SAFETY_RESET)
			in->safety_reset = true;
		else if (ctrl == RT_CTRL_PLANT_RESET)
			in->plant_reset = true;
	}
	in->deadline_missed = atomic_load_explicit(&s->deadline_missed, memory_order_relaxed);
	struct hil_backend *b = &s->core.backend;
	struct hil_backend_status bst;
	b->ops->read(b, now_ns, &bst);
	/* malformed and unexpected frames: the RT thread is this counter's only writer */
	atomic_store_explicit(&s->rejected[pamhil_REJECT_CAN_FRAME], bst.frames_rejected,
			      memory_order_relaxed);
	return valves;
}

static void count_outcome(struct server *s, const struct hil_period_in *in, unsigned valves,
			  const struct hil_period_out *out)
{
	struct rt_stats *st = &s->stats;
	if (in->valve != NULL) {
		if (valves > 1)
			count(&st->commands_superseded, valves - 1);
		if (out->command_blocked)
			count(&s->rejected[pamhil_REJECT_BLOCKED], 1);
		else
			count(&st->commands_applied, 1);
	}
	if (out->plant_status != PAM_OK)
		count(&st->plant_errors, 1);
	if (out->reset_refused)
		count(&st->reset_refused, 1);
}

/* the period's safety events and its sample to the publisher, stamped with
 * the time the period ended */
static void publish_outcome(struct server *s, const struct hil_period_out *out)
{
	static struct rt_msg msg;
	struct rt_stats *st = &s->stats;
	int64_t end_ns = mono_ns();
	for (unsigned i = 0; i < out->n_events; i++) {
		msg.kind = RT_MSG_EVENT;
		msg.u.event.ev = out->safety_event[i];
		msg.u.event.faults = out->event_faults;
		msg.u.event.fault_time_s = out->event_fault_time_s;
		msg.u.event.t_mono_ns = end_ns;
		if (out->safety_event[i].to == PAM_SAFETY_TRIPPED)
			count(&st->safety_trips, 1);
		publish(s, &msg, &st->events_dropped);
	}
	msg.kind = RT_MSG_SAMPLE;
	msg.u.sample = out->sample;
	msg.u.sample.t_mono_ns = end_ns;
	publish(s, &msg, &st->states_dropped);
}

/* The valve command this period applied, for the MCAP recording and the
 * black box (the publisher turns it into a ValveCommand): only when one of
 * them is on; a full ring drops it (counted with the states). */
static void publish_applied_valve(struct server *s, const struct hil_period_in *in,
				  const struct hil_period_out *out)
{
	static struct rt_msg msg;
	if (in->valve == NULL || out->command_blocked ||
	    !atomic_load_explicit(&s->log_inputs, memory_order_relaxed))
		return;
	msg.kind = RT_MSG_VALVE;
	msg.u.valve.cmd = *in->valve;
	msg.u.valve.t_mono_ns = in->now_ns;
	publish(s, &msg, &s->stats.states_dropped);
}

/* |residual| into its histogram: x in nm, p in mPa (1 ns per unit), held
 * to the histogram's range; a non-finite residual counts as its top */
static void add_residual(struct rt_stats *st, const struct hil_sample *smp)
{
	const double top = 2.0e9;
	double x = fabs(smp->residual_x_m) * 1e9, p = fabs(smp->residual_p_Pa) * 1e3;
	timing_hist_add(&st->residual_x, (int64_t)(x < top ? x : top));
	timing_hist_add(&st->residual_p, (int64_t)(p < top ? p : top));
}

/* One period: the inputs, the core (read, period, write through the
 * backend), the counters, the outputs. */
static void run_period(struct server *s, int64_t now_ns, int64_t stall_ns, uint64_t valve_limit,
		       uint64_t op_limit)
{
	struct hil_period_in in;
	struct hil_period_out out;
	unsigned valves = take_inputs(s, now_ns, stall_ns, valve_limit, op_limit, &in);

	hil_core_period(&s->core, &in, &out);
	struct hil_backend *b = &s->core.backend;
	b->ops->write(b, hil_core_applied(&s->core), now_ns);

	count_outcome(s, &in, valves, &out);
	publish_applied_valve(s, &in, &out);
	publish_outcome(s, &out);

	struct rt_stats *st = &s->stats;
	atomic_store_explicit(&st->safety_state, out.sample.safety_state, memory_order_relaxed);
	atomic_store_explicit(&st->safety_cause, out.sample.safety_cause, memory_order_relaxed);
	atomic_store_explicit(&st->t_sim_ns, (int64_t)(out.sample.t_s * 1e9), memory_order_relaxed);
	if (out.sample.measured)
		add_residual(st, &out.sample);
	count(&st->periods, 1);
}

static void mark_steady(struct server *s)
{
	/* The thread's new name is also the marker the syscall test looks for. */
	pthread_setname_np(pthread_self(), "pamhil-rt");
	if (s->alloc_probe != NULL)
		s->alloc_probe();
	atomic_store(&s->stats.steady, true);
}

static void loop_timed(struct server *s)
{
	struct rt_stats *st = &s->stats;
	const int64_t period = s->period_ns;
	const uint64_t max_periods = rt_plan_periods(s->cfg.duration_s, s->cfg.rate_hz);
	const bool skip = s->cfg.overrun == OVERRUN_SKIP;
	uint64_t done = 0;
	int64_t next = mono_ns() + period;

	while (!atomic_load_explicit(&s->stop, memory_order_relaxed) && done < max_periods) {
		struct timespec t = ns_ts(next);
		while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) == EINTR)
			;
		int64_t wake = mono_ns();
		run_period(s, wake, rt_plan_stall_ns(wake, next, period), 0, 0);
		int64_t end = mono_ns();
		timing_hist_add(&st->wake, wake - next);
		timing_hist_add(&st->compute, end - wake);
		done++;
		if (done == s->cfg.warmup_periods)
			mark_steady(s);

		struct rt_plan_next n = rt_plan_after_period(next, end, period, skip);
		if (n.overrun)
			count(&st->overruns, 1);
		if (n.missed > 0)
			count(&st->missed_periods, n.missed);
		next = n.next_ns;
		sem_post(&s->out_sem); /* never blocks: wakes the publisher */
	}
}

/* Lockstep: a state may be dropped when the publisher falls behind (a
 * long step), its reply never: the client waits for it. Nothing runs on
 * wall-clock time here, so the loop may wait for room. */
static void publish_reply(struct server *s, const struct rt_msg *m)
{
	while (!spsc_ring_push(&s->out_ring, m) && !atomic_load_explicit(&s->stop, memory_order_relaxed)) {
		sem_post(&s->out_sem);
		struct timespec t = {.tv_sec = 0, .tv_nsec = 200000};
		clock_nanosleep(CLOCK_MONOTONIC, 0, &t, NULL);
	}
	sem_post(&s->out_sem);
}

/* The warm-up's end when a lockstep step runs on the DDS thread: that
 * thread keeps its name, and the allocation probe counts only its periods
 * (rt_lockstep_on_caller), not its DDS calls. */
static void mark_steady_caller(struct server *s)
{
	if (s->alloc_probe_section != NULL)
		s->alloc_probe_section(1);
	atomic_store(&s->stats.steady, true);
}

/* The allocation probe counts a caller's periods, not its DDS writes. */
static void probe_section(struct server *s, void (*drain)(struct server *s), int on)
{
	if (drain != NULL && s->alloc_probe_section != NULL &&
	    atomic_load_explicit(&s->stats.steady, memory_order_relaxed))
		s->alloc_probe_section(on);
}

/* One StepRequest: its periods, then its reply into the ring. On the RT
 * thread (drain NULL) the publisher thread writes them; on the caller's
 * thread, drain empties the ring (the PlantState writes) after every period
 * and after the reply, so the ring never fills and nothing is dropped. */
static void run_step(struct server *s, const struct rt_step_request *req, void (*drain)(struct server *s))
{
	static struct rt_msg msg;
	struct rt_stats *st = &s->stats;
	for (uint32_t i = 0; i < req->periods; i++) {
		probe_section(s, drain, 1);
		int64_t w = mono_ns();
		run_period(s, w, 0, req->valve_seq, req->operator_seq);
		timing_hist_add(&st->compute, mono_ns() - w);
		if (++s->lockstep_periods == s->cfg.warmup_periods) {
			if (drain == NULL)
				mark_steady(s);
			else
				mark_steady_caller(s);
		}
		probe_section(s, drain, 0);
		if (drain != NULL)
			drain(s);
	}
	msg.kind = RT_MSG_STEP_REPLY;
	msg.u.step.seq = req->seq;
	msg.u.step.period = s->core.period;
	msg.u.step.t_s = pam_plant_state(s->core.plant)->t_s;
	msg.u.step.status = 0;
	if (drain == NULL) {
		publish_reply(s, &msg);
		return;
	}
	spsc_ring_push(&s->out_ring, &msg); /* drained after every period: there is room */
	drain(s);
}

static void loop_lockstep(struct server *s)
{
	struct rt_step_request req;

	while (!atomic_load_explicit(&s->stop, memory_order_relaxed)) {
		struct timespec t = ns_ts(mono_ns() + 100 * 1000000LL);
		if (sem_clockwait(&s->step_sem, CLOCK_MONOTONIC, &t) != 0)
			continue; /* timeout or EINTR: look at the stop flag */
		while (spsc_ring_pop(&s->step_ring, &req))
			run_step(s, &req, NULL);
	}
}

bool rt_lockstep_on_caller(struct server *s, const struct rt_step_request *req,
			   void (*drain)(struct server *s))
{
	/* with the RT thread's wait in rt_main: either this sees the stop, or
	 * the RT thread sees this step and waits for its end (both seq_cst) */
	atomic_store(&s->stepping, true);
	if (atomic_load(&s->stop)) {
		atomic_store(&s->stepping, false);
		return false;
	}
	run_step(s, req, drain);
	atomic_store(&s->stepping, false);
	return true;
}

static void *rt_main(void *arg)
{
	struct server *s = arg;
	atomic_store(&s->stats.rt_tid, (int)syscall(SYS_gettid));
	pthread_setname_np(pthread_self(), "pamhil-rtwarm");
	prefault_stack();
	if (s->core.backend.ops->steps_on_request)
		loop_lockstep(s);
	else
		loop_timed(s);
	/* a lockstep step on the DDS thread ends before the core is touched
	 * here (shutdown only: never in sim or rig mode) */
	while (atomic_load(&s->stepping)) {
		struct timespec t = {.tv_sec = 0, .tv_nsec = 200000};
		clock_nanosleep(CLOCK_MONOTONIC, 0, &t, NULL);
	}
	/* the last word: one more period with the safe valve state, so that
	 * the actuators (rig) and the recording end in it */
	hil_core_safe_stop(&s->core);
	run_period(s, mono_ns(), 0, 0, 0);
	sem_post(&s->out_sem);
	atomic_store(&s->rt_done, true);
	sem_post(&s->main_sem);
	return NULL;
}

static void *rt_check_main(void *arg)
{
	return arg;
}

static int create_thread_fn(struct server *s, bool fifo, pthread_t *t, void *(*fn)(void *))
{
	pthread_attr_t attr;
	int rc = pthread_attr_init(&attr);
	if (rc != 0)
		return rc;
	pthread_attr_setstacksize(&attr, RT_STACK_BYTES);
	if (s->cfg.cpu >= 0) {
		cpu_set_t set;
		CPU_ZERO(&set);
		CPU_SET(s->cfg.cpu, &set);
		pthread_attr_setaffinity_np(&attr, sizeof set, &set);
	}
	if (fifo) {
		struct sched_param sp = {.sched_priority = s->cfg.priority};
		pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
		pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
		pthread_attr_setschedparam(&attr, &sp);
	}
	rc = pthread_create(t, &attr, fn, s);
	pthread_attr_destroy(&attr);
	return rc;
}

static int create_thread(struct server *s, bool fifo)
{
	return create_thread_fn(s, fifo, &s->rt_thread, rt_main);
}

int rt_check(struct server *s)
{
	pthread_t t;
	int rc = create_thread_fn(s, true, &t, rt_check_main);
	if (rc == 0) {
		pthread_join(t, NULL);
		return 0;
	}
	server_log(0, "no SCHED_FIFO priority %d on cpu %d (%s) and --require-rt given: giving up "
		   "(needs root, CAP_SYS_NICE or RLIMIT_RTPRIO >= %d)",
		   s->cfg.priority, s->cfg.cpu, strerror(rc), s->cfg.priority);
	return -1;
}

int rt_thread_start(struct server *s)
{
	s->period_ns = (int64_t)(1e9 / s->cfg.rate_hz + 0.5);
	int rc = create_thread(s, true);
	if (rc == 0) {
		atomic_store(&s->stats.rt_granted, true);
		server_log(1, "RT thread: SCHED_FIFO priority %d on cpu %d, %.0f Hz (%s)",
			   s->cfg.priority, s->cfg.cpu, s->cfg.rate_hz, config_mode_name(s->cfg.mode));
		return 0;
	}
	if (rc != EPERM && rc != EINVAL) {
		server_log(0, "cannot start the RT thread: %s", strerror(rc));
		return -1;
	}
	if (s->cfg.require_rt) {
		server_log(0, "no SCHED_FIFO (%s) and --require-rt given: giving up", strerror(rc));
		return -1;
	}
	server_log(0, "no SCHED_FIFO (%s): running at normal priority, timing figures are not real-time",
		   strerror(rc));
	rc = create_thread(s, false);
	if (rc != 0) {
		server_log(0, "cannot start the loop thread: %s", strerror(rc));
		return -1;
	}
	return 0;
}
