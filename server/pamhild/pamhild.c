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
#include <getopt.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include "comms.h"
#include "server.h"

static void usage(FILE *out)
{
	fprintf(out,
		"usage: pamhild [--config FILE] [--mode sim|lockstep|rig] [--rate HZ] [--rig-id N]\n"
		"               [--domain N] [--cpu N] [--priority N] [--duration SECONDS]\n"
		"               [--record FILE] [--can IFACE] [--require-rt] [--set SECTION.KEY=VALUE]...\n"
		"               [--quiet | --verbose] [--describe-config] [--print-config]\n"
		"Runs the PAM manipulator plant of Kotkas et al. (2022) in real time and serves it\n"
		"over DDS (see docs/topics.md). Flags override the config file; --set reaches any key,\n"
		"e.g. --set plant.m=20 --set safety.v_max_m_s=3. --describe-config lists every key.\n"
		"Cyclone DDS reads CYCLONEDDS_URI: pin it to an interface (tests/cyclonedds-loopback.xml).\n");
}

/* A named flag is a config value with the flag as its origin. */
static int add_flag(struct config_builder *b, const char *section, const char *key,
		    const char *value, const char *flag)
{
	char msg[256];
	if (config_builder_add(b, section, key, value, flag, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamhild: %s\n", msg);
		return -1;
	}
	return 0;
}

static int parse_args(int argc, char **argv, struct server_config *cfg, bool *print_config)
{
	static struct config_builder b; /* big: off the stack */
	static const struct option opts[] = {
		{"config", required_argument, NULL, 'c'},
		{"mode", required_argument, NULL, 'm'},
		{"rate", required_argument, NULL, 'r'},
		{"rig-id", required_argument, NULL, 'i'},
		{"domain", required_argument, NULL, 'd'},
		{"cpu", required_argument, NULL, 'C'},
		{"priority", required_argument, NULL, 'p'},
		{"duration", required_argument, NULL, 't'},
		{"record", required_argument, NULL, 'R'},
		{"can", required_argument, NULL, 'n'},
		{"require-rt", no_argument, NULL, 'T'},
		{"set", required_argument, NULL, 's'},
		{"quiet", no_argument, NULL, 'q'},
		{"verbose", no_argument, NULL, 'v'},
		{"describe-config", no_argument, NULL, 'D'},
		{"print-config", no_argument, NULL, 'P'},
		{"help", no_argument, NULL, 'h'},
		{NULL, 0, NULL, 0},
	};
	const char *config_path = NULL;
	char msg[512];
	int o;

	config_builder_init(&b);
	/* the config file first, whatever the order of the flags */
	for (int i = 1; i < argc - 1; i++)
		if (strcmp(argv[i], "--config") == 0)
			config_path = argv[i + 1];
	for (int i = 1; i < argc; i++)
		if (strncmp(argv[i], "--config=", 9) == 0)
			config_path = argv[i] + 9;
	if (config_path != NULL && config_builder_read_file(&b, config_path, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamhild: %s\n", msg);
		return -1;
	}
	opterr = 0;
	while ((o = getopt_long(argc, argv, "", opts, NULL)) != -1) {
		int rc = 0;
		switch (o) {
		case 'c': break;
		case 'm': rc = add_flag(&b, "server", "mode", optarg, "--mode"); break;
		case 'r': rc = add_flag(&b, "server", "rate_hz", optarg, "--rate"); break;
		case 'i': rc = add_flag(&b, "server", "rig_id", optarg, "--rig-id"); break;
		case 'd': rc = add_flag(&b, "dds", "domain", optarg, "--domain"); break;
		case 'C': rc = add_flag(&b, "rt", "cpu", optarg, "--cpu"); break;
		case 'p': rc = add_flag(&b, "rt", "priority", optarg, "--priority"); break;
		case 't': rc = add_flag(&b, "server", "duration_s", optarg, "--duration"); break;
		case 'R': rc = add_flag(&b, "log", "record", optarg, "--record"); break;
		case 'n': rc = add_flag(&b, "can", "iface", optarg, "--can"); break;
		case 'T': rc = add_flag(&b, "rt", "require_rt", "true", "--require-rt"); break;
		case 's':
			rc = config_builder_add_set(&b, optarg, msg, sizeof msg);
			if (rc != 0)
				fprintf(stderr, "pamhild: %s\n", msg);
			break;
		case 'q': rc = add_flag(&b, "log", "verbosity", "0", "--quiet"); break;
		case 'v': rc = add_flag(&b, "log", "verbosity", "2", "--verbose"); break;
		case 'D': config_describe(stdout); exit(0);
		case 'P': *print_config = true; break;
		case 'h': usage(stdout); exit(0);
		default:
			fprintf(stderr, "pamhild: unknown or incomplete option '%s' (pamhild --help)\n",
				argv[optind - 1]);
			return -1;
		}
		if (rc != 0)
			return -1;
	}
	if (optind < argc) {
		fprintf(stderr, "pamhild: unexpected argument '%s' (pamhild --help)\n", argv[optind]);
		return -1;
	}
	if (config_build(&b, cfg, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamhild: %s\n", msg);
		return -1;
	}
	return 0;
}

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

static void stop_signals(sigset_t *set)
{
	sigemptyset(set);
	sigaddset(set, SIGINT);
	sigaddset(set, SIGTERM);
}

static const char *signal_name(int sig)
{
	return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "signal";
}

static void *signal_main(void *arg)
{
	struct server *s = arg;
	sigset_t set;
	int sig;
	stop_signals(&set);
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
				   signal_name(again), atomic_load(&s->phase));
			_exit(1);
		}
		int64_t grace = atomic_load(&s->serving) ? STOP_GRACE_RUNNING_NS : STOP_GRACE_STARTUP_NS;
		if (server_now_ns() - t0 > grace) {
			server_log(0, "%s %.0f s ago and still in %s: exiting without a clean stop",
				   signal_name(sig), (double)grace * 1e-9, atomic_load(&s->phase));
			_exit(1);
		}
	}
	return NULL;
}

/* A start-up phase begins, unless a stop was asked for. Tests may hold a
 * phase (pamhil_startup_phase_hook, found with dlsym only when preloaded). */
static bool enter_phase(struct server *s, const char *name)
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
	server_log(0, "%s during start-up (%s): stopping", signal_name(atomic_load(&s->stop_signal)), name);
	return false;
}

static int start_signal_thread(struct server *s)
{
	pthread_t t;
	if (sem_init(&s->main_sem, 0, 0) != 0 || pthread_create(&t, NULL, signal_main, s) != 0)
		return -1;
	pthread_detach(t);
	return 0;
}

/* Sim and rig: until a signal, the end of the RT thread (--duration) or a
 * failed thread; lockstep: also the end of --duration in wall time. */
static void wait_for_stop(struct server *s)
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
		server_log(1, "%s: stopping", signal_name(sig));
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
	};
	struct pam_error err;
	if (hil_core_init(&s->core, &hc, &s->cfg.params, &err) != PAM_OK) {
		server_log(0, "plant: %s", err.msg);
		return -1;
	}
	return 0;
}

/* the backend's hardware (rig: the CANopen master on its interface) */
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

/* Start-up, one phase after the other; every failure is one line naming
 * its cause and ends the process: 2 for a configuration or plant value
 * refused, 1 for what the machine refuses (SCHED_FIFO with --require-rt,
 * the recording file, the CAN interface, DDS). */
int main(int argc, char **argv)
{
	static struct server s; /* large (histograms): static, zeroed */
	bool print_config = false;
	int status = 1;
	sigset_t sigs;

	stop_signals(&sigs);
	pthread_sigmask(SIG_BLOCK, &sigs, NULL);
	atomic_store(&s.phase, "configuration");
	if (parse_args(argc, argv, &s.cfg, &print_config) != 0)
		return 2;
	server_set_verbosity(s.cfg.verbosity);
	if (print_config) {
		config_print(&s.cfg, stdout);
		return 0;
	}
	if (start_signal_thread(&s) != 0) {
		server_log(0, "cannot start the signal thread: %s", strerror(errno));
		return 1;
	}
	s.start_mono_ns = server_now_ns();

	if (!enter_phase(&s, "RT check"))
		return 0;
	if (s.cfg.require_rt && rt_check(&s) != 0)
		return 1;
	if (!enter_phase(&s, "memory lock"))
		return 0;
	if (s.cfg.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
		server_log(0, "mlockall: %s: page faults may add latency", strerror(errno));
	if (!enter_phase(&s, "plant"))
		return 0;
	if (init_core(&s) != 0)
		return 2;
	if (!enter_phase(&s, "rings")) {
		status = 0;
		goto out_core;
	}
	if (server_rings_init(&s) != 0) {
		server_log(0, "out of memory for the rings");
		goto out_rings;
	}
	timing_hist_init(&s.stats.wake);
	timing_hist_init(&s.stats.compute);
	s.alloc_probe = (void (*)(void))dlsym(RTLD_DEFAULT, "pamhil_alloc_probe_rt_steady");

	if (s.core.backend.ops->open != NULL) {
		if (!enter_phase(&s, s.core.backend.ops->open_phase)) {
			status = 0;
			goto out_rig;
		}
		if (open_backend(&s) != 0)
			goto out_rig;
	}

	/* DDS's own threads inherit this affinity: keep them off the RT core */
	if (!enter_phase(&s, "DDS set-up")) {
		status = 0;
		goto out_rig;
	}
	pin_self(s.cfg.comms_cpu);
	if (comms_start(&s) != 0)
		goto out_rig;
	if (!enter_phase(&s, "recording")) {
		status = 0;
		goto out_comms;
	}
	if (publisher_open_recording(&s) != 0)
		goto out_comms;
	if (!enter_phase(&s, "publisher")) {
		status = 0;
		goto out_recording;
	}
	if (publisher_start(&s) != 0) {
		server_log(0, "cannot start the publisher thread");
		goto out_recording;
	}
	bool stopped = !enter_phase(&s, "RT thread");
	if (stopped || rt_thread_start(&s) != 0) {
		status = stopped ? 0 : 1;
		atomic_store(&s.rt_done, true);
		sem_post(&s.out_sem);
		publisher_join(&s);
		goto out_comms;
	}
	atomic_store(&s.phase, "running");
	atomic_store(&s.serving, true);
	server_log(1, "serving rig %u on DDS domain %u, mode %s, %g Hz%s%s", s.cfg.rig_id, s.cfg.domain,
		   config_mode_name(s.cfg.mode), s.cfg.rate_hz, s.cfg.record_path[0] ? ", recording to " : "",
		   s.cfg.record_path);

	wait_for_stop(&s);
	atomic_store(&s.phase, "shutdown");
	atomic_store(&s.stop, true);
	sem_post(&s.step_sem);
	pthread_join(s.rt_thread, NULL);
	publisher_join(&s);
	print_summary(&s);
	status = atomic_load(&s.failed) ? 1 : 0;
	goto out_comms;

out_recording:
	publisher_close_recording(&s);
out_comms:
	comms_stop(&s);
out_rig:
	s.core.backend.ops->close(&s.core.backend);
out_rings:
	server_rings_fini(&s);
out_core:
	hil_core_fini(&s.core);
	return status;
}
