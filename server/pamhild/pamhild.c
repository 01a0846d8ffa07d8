/* pamhild.c - the pamhil real-time HIL server: configuration, start-up and
 * shutdown. The work is done by the RT thread (rt_loop.c), the comms thread
 * (comms.c) and the publisher thread (publisher.c); this file wires them,
 * waits for SIGINT/SIGTERM or the end of --duration, and shuts down safely:
 * the RT thread leaves the valve in its safe state, the publisher flushes the
 * recording and the last ServerStatus, then DDS goes away. Exit 0 on a clean
 * stop, 1 on a runtime failure, 2 on bad usage or configuration.
 */
#include <dlfcn.h>
#include <errno.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>

#include "args.h"
#include "backends.h"
#include "pamhil.h"
#include "lifecycle.h"
#include "pamhil_security.h"
#include "server.h"

static void pin_self(int cpu)
{
	if (cpu < 0)
		return;
	cpu_set_t set;
	CPU_ZERO(&set);
	CPU_SET(cpu, &set);
	if (sched_setaffinity(0, sizeof set, &set) != 0)
		server_log(0, "cannot pin the DDS threads to cpu %d: %s", cpu, strerror(errno));
}

static void print_summary(struct server *s)
{
	struct timing_summary w, c;
	timing_hist_summarize(&s->stats.wake, &w);
	timing_hist_summarize(&s->stats.compute, &c);
	uint64_t rejected = 0;
	for (int i = 0; i < pamhil_REJECT_COUNT; i++)
		rejected += atomic_load(&s->rejected[i]);
	server_log(1, "%llu periods, %llu overruns (%llu periods skipped), wake latency p50 %.1f p99 %.1f "
		   "max %.1f us, compute p50 %.1f p99 %.1f max %.1f us, %llu commands applied, %llu superseded, "
		   "%llu rejected, %llu safety trips, %llu states dropped",
		   (unsigned long long)atomic_load(&s->stats.periods),
		   (unsigned long long)atomic_load(&s->stats.overruns),
		   (unsigned long long)atomic_load(&s->stats.missed_periods), w.p50_us, w.p99_us, w.max_us,
		   c.p50_us, c.p99_us, c.max_us, (unsigned long long)atomic_load(&s->stats.commands_applied),
		   (unsigned long long)(atomic_load(&s->stats.commands_superseded) + atomic_load(&s->commands_unseen)),
		   (unsigned long long)rejected, (unsigned long long)atomic_load(&s->stats.safety_trips),
		   (unsigned long long)atomic_load(&s->stats.states_dropped));
}

/* --security: every file checked before anything starts (one line naming the
 * file and the reason); a mode that needs it, open by [dds] insecure = true,
 * says so loudly */
static int check_security(const struct server *s)
{
	char msg[PAMHIL_SECURITY_MSG_MAX];
	struct pamhil_security sec;
	const struct hil_backend_ops *mode = pamhild_backend_for_mode(s->cfg.mode);
	if (s->cfg.security[0] != '\0') {
		if (s->cfg.domain > PAMHIL_SECURITY_DOMAIN_MAX) {
			server_log(0, "security: [dds] domain = %u: the governance covers domains 0..%u only",
				   s->cfg.domain, PAMHIL_SECURITY_DOMAIN_MAX);
			return -1;
		}
		if (pamhil_security_load(&sec, s->cfg.security, 0, msg, sizeof msg) != 0) {
			server_log(0, "%s", msg);
			return -1;
		}
		server_log(1, "DDS Security: identity %s (CA %s)", sec.cert, sec.ca);
	} else if (mode != NULL && mode->needs_security && s->cfg.insecure) {
		server_log(0, "WARNING: %s mode WITHOUT DDS Security ([dds] insecure = true): any process "
			   "that reaches DDS domain %u can move the %s", config_mode_name(s->cfg.mode),
			   s->cfg.domain, config_mode_name(s->cfg.mode));
	}
	return 0;
}

static int init_core(struct server *s)
{
	struct hil_core_config hc = {
		.period_s = 1.0 / s->cfg.rate_hz,
		.mode = s->cfg.mode,
		.safety_enabled = s->cfg.safety_enabled,
		.safety = s->cfg.safety,
		.shutdown_valve_mode = s->cfg.safety.safe_valve_mode,
		.damper_always_on = s->cfg.damper_always_on,
		.warmup_periods = s->cfg.warmup_periods,
		.noise_seed = s->cfg.seed,
		.initial_x_m = s->cfg.initial_x_m,
		.initial_p_gauge_Pa = s->cfg.initial_pressure_MPa_gauge * 1e6,
		.stimulus = s->stimulus.table.n > 0 ? &s->stimulus.table : NULL,
		.backends = pamhild_backends,
	};
	struct pam_error err;
	if (hil_core_init(&s->core, &hc, &s->cfg.params, &err) != PAM_OK) {
		server_log(0, "plant: %s", err.msg);
		return -1;
	}
	return 0;
}

/* --stimulus: read and checked whole before the loop (the RT thread only
 * looks it up); one line FILE:LINE:COLUMN on a bad file */
static int load_stimulus(struct server *s)
{
	char msg[512];
	const char *path = s->cfg.stimulus_path;
	if (path[0] == '\0')
		return 0;
	struct stimulus_limits lim;
	stimulus_limits_default(&lim, s->cfg.operator_force_max_N);
	if (stimulus_file_load(path, &lim, &s->stimulus, msg, sizeof msg) != 0) {
		server_log(0, "%s", msg);
		return -1;
	}
	const struct hil_stimulus *t = &s->stimulus.table;
	double period_s = 1.0 / s->cfg.rate_hz;
	s->reference_replayed = stimulus_file_replays_reference(&s->stimulus, period_s);
	server_log(1, "stimulus %s: %zu rows, t %g .. %g s:%s%s%s", path, t->n, t->t_s[0], t->t_s[t->n - 1],
		   t->position_m ? " reference" : "", t->velocity_m_s ? " (with velocity)" : "",
		   t->force_N ? " operator force" : "");
	if (t->position_m != NULL && !s->reference_replayed)
		server_log(0, "stimulus %s: the reference starts at t = %g s, after the first period: "
			   "no Reference before it, and ServerStatus.reference_replayed is false (a lockstep "
			   "client does not wait for one)", path, t->t_s[0]);
	return 0;
}

/* the backend's hardware (rig: the CANopen master on its interface, [can]) */
static int open_backend(struct server *s)
{
	char msg[256];
	struct hil_backend *b = &s->core.backend;
	if (b->ops->open(b, &s->cfg.can, msg, sizeof msg) != 0) {
		server_log(0, "%s mode: %s", b->ops->name, msg);
		return -1;
	}
	server_log(1, "%s mode: %s", b->ops->name, msg);
	return 0;
}

/* With the backend's hardware open: the recording, the publisher, the RT
 * thread, then serving until the stop. Returns the exit status. */
static int run_threads(struct server *s)
{
	if (!lifecycle_enter_phase(s, "recording"))
		return 0;
	if (publisher_open_recording(s) != 0)
		return 1;
	int status = -1;
	if (!lifecycle_enter_phase(s, "publisher")) {
		status = 0;
	} else if (publisher_start(s) != 0) {
		server_log(0, "cannot start the publisher thread");
		status = 1;
	}
	if (status >= 0) {
		publisher_close_recording(s);
		return status;
	}
	bool stopped = !lifecycle_enter_phase(s, "RT thread");
	if (stopped || rt_thread_start(s) != 0) {
		/* the publisher closes the recording as it ends */
		atomic_store(&s->rt_done, true);
		sem_post(&s->out_sem);
		publisher_join(s);
		return stopped ? 0 : 1;
	}
	atomic_store(&s->phase, "running");
	atomic_store(&s->serving, true);
	server_log(1, "serving rig %u on DDS domain %u, mode %s, %g Hz%s%s", s->cfg.rig_id, s->cfg.domain,
		   config_mode_name(s->cfg.mode), s->cfg.rate_hz, s->cfg.record_path[0] ? ", recording to " : "",
		   s->cfg.record_path);

	lifecycle_wait_for_stop(s);
	atomic_store(&s->phase, "shutdown");
	atomic_store(&s->stop, true);
	sem_post(&s->step_sem);
	pthread_join(s->rt_thread, NULL);
	publisher_join(s);
	print_summary(s);
	return atomic_load(&s->failed) ? 1 : 0;
}

/* DDS's own threads inherit this thread's affinity: kept off the RT core */
static int run_dds(struct server *s)
{
	if (!lifecycle_enter_phase(s, "DDS set-up"))
		return 0;
	pin_self(s->cfg.comms_cpu);
	if (comms_start(s) != 0)
		return 1; /* comms_start cleans up after itself */
	int status = run_threads(s);
	comms_stop(s);
	return status;
}

static int run_backend(struct server *s)
{
	struct hil_backend *b = &s->core.backend;
	int status;
	if (b->ops->open != NULL && !lifecycle_enter_phase(s, b->ops->open_phase))
		status = 0;
	else if (b->ops->open != NULL && open_backend(s) != 0)
		status = 1;
	else
		status = run_dds(s);
	b->ops->close(b);
	return status;
}

static int run_rings(struct server *s)
{
	if (!lifecycle_enter_phase(s, "rings"))
		return 0;
	int status = 1;
	if (server_rings_init(s) != 0) {
		server_log(0, "out of memory for the rings");
	} else {
		timing_hist_init(&s->stats.wake);
		timing_hist_init(&s->stats.compute);
		timing_hist_init(&s->stats.residual_x);
		timing_hist_init(&s->stats.residual_p);
		s->alloc_probe = (void (*)(void))dlsym(RTLD_DEFAULT, "pamhil_alloc_probe_rt_steady");
		s->alloc_probe_section = (void (*)(int))dlsym(RTLD_DEFAULT, "pamhil_alloc_probe_section");
		status = run_backend(s);
	}
	server_rings_fini(s);
	return status;
}

/* Start-up, one phase after the other, each in a function that releases
 * what it took; every failure is one line naming its cause and ends the
 * process: 2 for a configuration or plant value refused, 1 for what the
 * machine refuses (SCHED_FIFO with --require-rt, the recording file, the
 * CAN interface, DDS), 0 for a stop asked for during start-up. A bad
 * --stimulus file is a configuration refused (2). */
int main(int argc, char **argv)
{
	static struct server s; /* large (histograms): static, zeroed */
	bool print_config = false;
	sigset_t sigs;

	s.record_dirfd = -1;
	lifecycle_stop_signals(&sigs);
	pthread_sigmask(SIG_BLOCK, &sigs, NULL);
	atomic_store(&s.phase, "configuration");
	if (pamhild_parse_args(argc, argv, &s.cfg, &print_config) != 0)
		return 2;
	server_set_verbosity(s.cfg.verbosity);
	if (print_config) {
		config_print(&s.cfg, stdout);
		return 0;
	}
	if (check_security(&s) != 0)
		return 2;
	if (lifecycle_start_signal_thread(&s) != 0) {
		server_log(0, "cannot start the signal thread: %s", strerror(errno));
		return 1;
	}
	s.start_mono_ns = server_now_ns();

	if (!lifecycle_enter_phase(&s, "RT check"))
		return 0;
	if (s.cfg.require_rt && rt_check(&s) != 0)
		return 1;
	if (!lifecycle_enter_phase(&s, "memory lock"))
		return 0;
	if (s.cfg.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
		server_log(0, "mlockall: %s: page faults may add latency", strerror(errno));
	if (!lifecycle_enter_phase(&s, "stimulus"))
		return 0;
	if (load_stimulus(&s) != 0)
		return 2;
	int status = 0;
	if (!lifecycle_enter_phase(&s, "plant")) {
		status = 0;
	} else if (init_core(&s) != 0) {
		status = 2;
	} else {
		status = run_rings(&s);
		hil_core_fini(&s.core);
	}
	stimulus_file_free(&s.stimulus);
	return status;
}
