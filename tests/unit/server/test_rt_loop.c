/* test_rt_loop.c - pamhild's RT thread (server/pamhild/rt_loop.c) on its own,
 * without DDS: the rings stand in for the comms and publisher threads.
 * Timed (sim): --duration's periods and one last safe-stop period, each a
 * sample in the ring to the publisher. Lockstep: a StepRequest runs its
 * periods and is answered; a command newer than the request's valve_seq
 * stays in its ring for a later step; the last command is applied. A step
 * run on the caller's thread (lockstep on the DDS thread) gives the same
 * samples, handed over one period at a time, and nothing once stopping.
 * Waits on the thread's own signals (its end, its replies), never on sleeps. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <time.h>
#include <cmocka.h>

#include "server.h"

static struct server srv;

static void start(const char *mode, const char *duration)
{
	struct config_builder b;
	char msg[256];
	memset(&srv, 0, sizeof srv);
	config_builder_init(&b);
	assert_int_equal(config_builder_add(&b, "server", "mode", mode, "test", msg, sizeof msg), 0);
	assert_int_equal(config_builder_add(&b, "server", "duration_s", duration, "test", msg, sizeof msg), 0);
	assert_int_equal(config_builder_add(&b, "rt", "cpu", "-1", "test", msg, sizeof msg), 0);
	assert_int_equal(config_build(&b, &srv.cfg, msg, sizeof msg), 0);
	assert_int_equal(server_rings_init(&srv), 0);
	assert_int_equal(sem_init(&srv.main_sem, 0, 0), 0);
	timing_hist_init(&srv.stats.wake);
	timing_hist_init(&srv.stats.compute);
	struct hil_core_config hc = {.period_s = 1.0 / srv.cfg.rate_hz, .mode = srv.cfg.mode,
				     .safety_enabled = srv.cfg.safety_enabled, .safety = srv.cfg.safety,
				     .shutdown_valve_mode = srv.cfg.safety.safe_valve_mode};
	struct pam_error err;
	assert_int_equal(hil_core_init(&srv.core, &hc, &srv.cfg.params, &err), PAM_OK);
	assert_int_equal(rt_thread_start(&srv), 0);
}

static void stop(void)
{
	atomic_store(&srv.stop, true);
	sem_post(&srv.step_sem);
	pthread_join(srv.rt_thread, NULL);
	hil_core_fini(&srv.core);
	server_rings_fini(&srv);
	sem_destroy(&srv.main_sem);
}

/* the next message of the RT thread, waiting for it (the thread posts out_sem) */
static void next_msg(struct rt_msg *m)
{
	while (!spsc_ring_pop(&srv.out_ring, m))
		assert_int_equal(sem_wait(&srv.out_sem), 0);
}

static void test_timed_runs_the_duration_and_a_safe_stop(void **state)
{
	(void)state;
	start("sim", "0.05"); /* 50 periods at the default 1 kHz */
	while (!atomic_load(&srv.rt_done))
		sem_wait(&srv.main_sem);
	unsigned samples = 0;
	struct rt_msg m;
	struct hil_sample last = {0};
	while (spsc_ring_pop(&srv.out_ring, &m)) {
		if (m.kind != RT_MSG_SAMPLE)
			continue;
		assert_int_equal(m.u.sample.period, samples + 1); /* periods done: in order, none lost */
		last = m.u.sample;
		samples++;
	}
	assert_int_equal(samples, 51);
	assert_int_equal(last.period, 51);
	assert_int_equal(atomic_load(&srv.stats.periods), 51);
	/* the last word is the safe valve state */
	assert_int_equal(last.valve_mode, srv.cfg.safety.safe_valve_mode);
	stop();
}

static void push_valve(uint64_t seq, int mode)
{
	struct hil_valve_cmd v = {.seq = seq, .mode = mode};
	assert_true(spsc_ring_push(&srv.valve_ring, &v));
}

/* one StepRequest; returns the last sample before its reply */
static struct hil_sample step(uint64_t seq, uint32_t periods, uint64_t valve_seq)
{
	struct rt_step_request q = {.seq = seq, .periods = periods, .valve_seq = valve_seq};
	assert_true(spsc_ring_push(&srv.step_ring, &q));
	sem_post(&srv.step_sem);
	struct rt_msg m;
	struct hil_sample last = {0};
	for (;;) {
		next_msg(&m);
		if (m.kind == RT_MSG_SAMPLE)
			last = m.u.sample;
		if (m.kind == RT_MSG_STEP_REPLY)
			break;
	}
	assert_int_equal(m.u.step.seq, seq);
	assert_int_equal(m.u.step.status, 0);
	assert_int_equal(m.u.step.period, last.period);
	return last;
}

static void test_lockstep_releases_commands_up_to_the_request(void **state)
{
	(void)state;
	start("lockstep", "0");
	push_valve(1, PAM_VALVE_FILL);
	push_valve(2, PAM_VALVE_EXHAUST); /* the controller's next one, already here */
	struct hil_sample s = step(1, 10, 1);
	assert_int_equal(s.period, 10);
	assert_int_equal(s.valve_mode, PAM_VALVE_FILL);
	assert_int_equal(s.last_valve_seq, 1);
	assert_int_equal(spsc_ring_count(&srv.valve_ring), 1); /* seq 2 waits */
	s = step(2, 5, 2);
	assert_int_equal(s.period, 15);
	assert_int_equal(s.valve_mode, PAM_VALVE_EXHAUST);
	assert_int_equal(s.last_valve_seq, 2);
	assert_int_equal(spsc_ring_count(&srv.valve_ring), 0);
	assert_int_equal(atomic_load(&srv.stats.commands_applied), 2);
	assert_int_equal(atomic_load(&srv.stats.periods), 15);
	stop();
}

/* the caller's drain: what each call found in the ring */
#define DRAINED_MAX 64
static struct rt_msg drained[DRAINED_MAX];
static unsigned n_drained, n_drain_calls, most_per_call;

static void drain_into(struct server *s)
{
	struct rt_msg m;
	unsigned here = 0;
	n_drain_calls++;
	while (spsc_ring_pop(&s->out_ring, &m)) {
		assert_true(n_drained < DRAINED_MAX);
		drained[n_drained++] = m;
		here++;
	}
	if (here > most_per_call)
		most_per_call = here;
}

static void test_lockstep_on_the_caller_is_the_rt_threads_step(void **state)
{
	(void)state;
	/* on the RT thread: the reference */
	start("lockstep", "0");
	push_valve(1, PAM_VALVE_FILL);
	struct hil_sample ref[12];
	for (uint32_t k = 0; k < 12; k++)
		ref[k] = step(k + 1, 1, 1);
	stop();

	start("lockstep", "0");
	n_drained = n_drain_calls = most_per_call = 0;
	push_valve(1, PAM_VALVE_FILL);
	struct rt_step_request q = {.seq = 1, .periods = 2, .valve_seq = 1};
	assert_true(rt_lockstep_on_caller(&srv, &q, drain_into));
	q = (struct rt_step_request){.seq = 2, .periods = 10, .valve_seq = 1};
	assert_true(rt_lockstep_on_caller(&srv, &q, drain_into));
	assert_int_equal(n_drain_calls, 2 + 1 + 10 + 1); /* after every period and every reply */
	assert_int_equal(most_per_call, 1);              /* so the ring never fills */
	assert_int_equal(n_drained, 12 + 2);
	unsigned k = 0;
	for (unsigned i = 0; i < n_drained; i++) {
		const struct rt_msg *m = &drained[i];
		if (m->kind == RT_MSG_STEP_REPLY) {
			assert_int_equal(m->u.step.status, 0);
			assert_int_equal(m->u.step.period, k); /* after its periods' samples */
			continue;
		}
		assert_int_equal(m->kind, RT_MSG_SAMPLE);
		assert_true(k < 12);
		assert_int_equal(m->u.sample.period, ref[k].period);
		assert_memory_equal(&m->u.sample.x_m, &ref[k].x_m, sizeof ref[k].x_m);
		assert_memory_equal(&m->u.sample.p_Pa, &ref[k].p_Pa, sizeof ref[k].p_Pa);
		assert_int_equal(m->u.sample.valve_mode, ref[k].valve_mode);
		k++;
	}
	assert_int_equal(k, 12);
	assert_int_equal(atomic_load(&srv.stats.periods), 12);

	/* stopping: nothing is stepped, nothing answered */
	atomic_store(&srv.stop, true);
	q = (struct rt_step_request){.seq = 3, .periods = 1, .valve_seq = 1};
	assert_false(rt_lockstep_on_caller(&srv, &q, drain_into));
	assert_int_equal(n_drained, 12 + 2);
	assert_false(atomic_load(&srv.stepping));
	stop();
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_timed_runs_the_duration_and_a_safe_stop),
		cmocka_unit_test(test_lockstep_releases_commands_up_to_the_request),
		cmocka_unit_test(test_lockstep_on_the_caller_is_the_rt_threads_step),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
