/* lifecycle.c - how pamhild starts and stops (see lifecycle.h). */
#include <dlfcn.h>
#include <signal.h>
#include <stdint.h>
#include <time.h>
#include <unistd.h>

#include "lifecycle.h"

/* ---- stop signals ----
 * SIGINT and SIGTERM are blocked in every thread from the first line of
 * main on (Cyclone's threads inherit the mask), so none is lost or kills a
 * half-started server; the signal thread alone takes them. The first one
 * asks for a stop: start-up gives up at its next phase, a running server
 * shuts down as usual. Should the process still be there after the grace
 * (a phase stuck in a call that cannot be interrupted), or should a second
 * signal come, it ends at once with one line and exit 1. */

#define STOP_GRACE_STARTUP_NS (3 * 1000000000LL)
#define STOP_GRACE_RUNNING_NS (10 * 1000000000LL)

void lifecycle_stop_signals(sigset_t *set)
{
	sigemptyset(set);
	sigaddset(set, SIGINT);
	sigaddset(set, SIGTERM);
}

const char *lifecycle_signal_name(int sig)
{
	return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal";
}

static void *signal_main(void *arg)
{
	struct server *s = arg;
	sigset_t set;
	int sig;
	lifecycle_stop_signals(&set);
	pthread_setname_np(pthread_self(), "pamhil-sig");
	while (sigwait(&set, &sig) != 0)
		;
	atomic_store(&s->stop_signal, sig);
	atomic_store(&s->stop, true);
	sem_post(&s->main_sem);
	const int64_t t0 = server_now_ns();
	for (;;) {
		struct timespec t = {.tv_sec = 0, .tv_nsec = 100 * 1000000};
		int again = sigtimedwait(&set, NULL, &t);
		if (again > 0) {
			server_log(0, "%s again while stopping (%s): exiting at once, without a clean stop",
				   lifecycle_signal_name(again), atomic_load(&s->phase));
			_exit(1);
		}
		int64_t grace = atomic_load(&s->serving) ? STOP_GRACE_RUNNING_NS : STOP_GRACE_STARTUP_NS;
		if (server_now_ns() - t0 > grace) {
			server_log(0, "%s %.0f s ago and still in %s: exiting without a clean stop",
				   lifecycle_signal_name(sig), (double)grace * 1e-9, atomic_load(&s->phase));
			_exit(1);
		}
	}
	return NULL;
}

/* A start-up phase begins, unless a stop was asked for. Tests may hold a
 * phase (pamhil_startup_phase_hook, found with dlsym only when preloaded). */
bool lifecycle_enter_phase(struct server *s, const char *name)
{
	static void (*hook)(const char *);
	static bool looked;
	if (!looked) {
		hook = (void (*)(const char *))dlsym(RTLD_DEFAULT, "pamhil_startup_phase_hook");
		looked = true;
	}
	atomic_store(&s->phase, name);
	if (hook != NULL)
		hook(name);
	if (!atomic_load(&s->stop))
		return true;
	server_log(0, "%s during start-up (%s): stopping",
		   lifecycle_signal_name(atomic_load(&s->stop_signal)), name);
	return false;
}

int lifecycle_start_signal_thread(struct server *s)
{
	pthread_t t;
	if (sem_init(&s->main_sem, 0, 0) != 0 || pthread_create(&t, NULL, signal_main, s) != 0)
		return -1;
	pthread_detach(t);
	return 0;
}

/* Sim and rig: until a signal, the end of the RT thread (--duration) or a
 * failed thread; lockstep: also the end of --duration in wall time. */
void lifecycle_wait_for_stop(struct server *s)
{
	int64_t end_ns = s->cfg.duration_s > 0 && s->core.backend.ops->steps_on_request
		? s->start_mono_ns + (int64_t)(s->cfg.duration_s * 1e9) : INT64_MAX;
	while (!atomic_load(&s->stop) && !atomic_load(&s->rt_done) && !atomic_load(&s->failed) &&
	       server_now_ns() < end_ns) {
		struct timespec t;
		clock_gettime(CLOCK_MONOTONIC, &t);
		t.tv_nsec += 100 * 1000000;
		if (t.tv_nsec >= 1000000000) {
			t.tv_sec++;
			t.tv_nsec -= 1000000000;
		}
		sem_clockwait(&s->main_sem, CLOCK_MONOTONIC, &t);
	}
	int sig = atomic_load(&s->stop_signal);
	if (sig != 0)
		server_log(1, "%s: stopping", lifecycle_signal_name(sig));
}
