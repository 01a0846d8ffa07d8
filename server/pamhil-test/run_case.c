/* run_case.c - one case end to end (run_case.h). The order matters:
 * pamhild starts and announces itself (ServerStatus) before the faults are
 * published (each confirmed by the server, so they are scheduled before the
 * first step), and both happen before the controller starts, so in
 * lockstep nothing depends on wall-clock timing.
 *
 * The supervision is a libpamhil-client session that reads ServerStatus
 * only (a second PlantState reader beside the controller's halves a
 * lockstep case's speed), and PlantState only for stop_at, by
 * subscription: the controller is stopped from the session's listener at
 * the first state at or past stop_at. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdatomic.h>
#include <spawn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <pamhil/client.h>

#include "case_ini.h"
#include "expect.h"
#include "rec_table.h"
#include "report.h"
#include "run_case.h"
#include "stimulus.h"

extern char **environ;

#define RIG_ID 1u
#define SERVER_START_TIMEOUT_S 30.0
#define STOP_GRACE_S 2.0
#define SERVER_STOP_TIMEOUT_S 10.0
#define POLL_MS 20
#define FAULT_CONFIRM_TIMEOUT_S 10.0

struct run {
	const struct test_case *c;
	const struct runner_opts *o;
	struct case_result *r;
	unsigned domain;
	char dir[900];
	pid_t server, controller;
	int server_status, controller_status; /* waitpid status once exited */
	bool server_exited, controller_exited;
	bool final_seen;     /* a ServerStatus sent after the controller's end is in */
	struct pamhil_client *session;
	struct pamhil_status status;
	bool have_status;
	double t_plant_s;
	double stopped_s;    /* plant time the controller was killed, NAN */
	double wall0_s;
	/* stop_at, from the session's listener (on_state) */
	_Atomic pid_t stop_pid;        /* the controller to stop, 0: none (yet) */
	_Atomic double state_t_s;      /* the newest PlantState's plant time */
	_Atomic double state_stopped_s; /* its plant time when on_state stopped it, NAN */
};

static double wall_now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The case could not run; the first error is the cause. */
__attribute__((format(printf, 2, 3))) static void fail(struct run *x, const char *fmt, ...)
{
	if (x->r->status == VERDICT_ERROR)
		return;
	x->r->status = VERDICT_ERROR;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(x->r->error, sizeof x->r->error, fmt, ap);
	va_end(ap);
}

/* --verbose: where the wall time of a case goes. */
static void phase(const struct run *x, const char *what)
{
	if (x->o->verbose)
		fprintf(stderr, "pamhil-test: %s/%s: +%.3f s %s (plant %.3f s)\n", x->c->suite, x->c->name,
			wall_now_s() - x->wall0_s, what, x->t_plant_s);
}

static int mkdir_p(const char *path)
{
	char buf[1024];
	snprintf(buf, sizeof buf, "%s", path);
	for (char *p = buf + 1; *p; p++) {
		if (*p != '/')
			continue;
		*p = '\0';
		if (mkdir(buf, 0755) != 0 && errno != EEXIST)
			return -1;
		*p = '/';
	}
	return mkdir(buf, 0755) != 0 && errno != EEXIST ? -1 : 0;
}

void run_case_dir(const struct test_case *c, const struct runner_opts *o, char *buf, size_t len)
{
	snprintf(buf, len, "%s/%s/%s", o->out_dir, c->suite, c->name);
}

static void path_in(const struct run *x, char *buf, size_t len, const char *file)
{
	snprintf(buf, len, "%.900s/%.100s", x->dir, file);
}

/* argv run with stdout and stderr to log, in a process group of its own
 * (the controller's shell and what it starts are stopped together).
 * posix_spawn: this process has DDS threads, so no plain fork. */
static pid_t spawn(char *const argv[], const char *log)
{
	posix_spawn_file_actions_t fa;
	posix_spawnattr_t at;
	pid_t pid = -1;
	if (posix_spawn_file_actions_init(&fa) != 0)
		return -1;
	if (posix_spawnattr_init(&at) != 0) {
		posix_spawn_file_actions_destroy(&fa);
		return -1;
	}
	posix_spawn_file_actions_addopen(&fa, 1, log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
	posix_spawn_file_actions_adddup2(&fa, 1, 2);
	posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
	posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK);
	posix_spawnattr_setpgroup(&at, 0);
	sigset_t none;
	sigemptyset(&none);
	posix_spawnattr_setsigmask(&at, &none);
	if (posix_spawn(&pid, argv[0], &fa, &at, argv, environ) != 0)
		pid = -1;
	posix_spawnattr_destroy(&at);
	posix_spawn_file_actions_destroy(&fa);
	return pid;
}

static void reap(struct run *x)
{
	int st;
	if (!x->server_exited && x->server > 0 && waitpid(x->server, &st, WNOHANG) == x->server) {
		x->server_exited = true;
		x->server_status = st;
	}
	if (!x->controller_exited && x->controller > 0 &&
	    waitpid(x->controller, &st, WNOHANG) == x->controller) {
		x->controller_exited = true;
		x->controller_status = st;
	}
}

/* Signal a process group, wait for its leader up to grace_s, then SIGKILL. */
static void stop_group(pid_t pid, bool *exited, int *status, int sig, double grace_s)
{
	if (pid <= 0 || *exited)
		return;
	killpg(pid, sig);
	double until = wall_now_s() + grace_s;
	while (!*exited) {
		int st;
		if (waitpid(pid, &st, WNOHANG) == pid) {
			*exited = true;
			*status = st;
			break;
		}
		if (wall_now_s() > until) {
			killpg(pid, SIGKILL);
			if (waitpid(pid, &st, 0) == pid) {
				*exited = true;
				*status = st;
			}
			break;
		}
		struct timespec ts = {0, 5 * 1000 * 1000};
		nanosleep(&ts, NULL);
	}
	killpg(pid, SIGKILL); /* what the leader left behind */
}

/* The controller's command with its placeholders replaced. */
static int expand_command(const struct run *x, char *out, size_t len)
{
	const struct test_case *c = x->c;
	size_t o = 0;
	for (const char *p = c->controller.command; *p; p++) {
		char val[1000] = "";
		size_t n = 0;
		while (*p == '{' && ((p[1 + n] >= 'a' && p[1 + n] <= 'z') || p[1 + n] == '_'))
			n++;
		/* {word} is a placeholder; ${...} and any other brace are the shell's */
		bool placeholder = *p == '{' && n > 0 && p[1 + n] == '}' && !(p > c->controller.command && p[-1] == '$');
		if (!placeholder) {
			if (o + 1 >= len)
				return -1;
			out[o++] = *p;
			continue;
		}
		const char *e = p + 1 + n;
		double rate = c->controller.rate_hz > 0 ? c->controller.rate_hz : c->rate_hz;
		if (n == 6 && strncmp(p + 1, "rig_id", 6) == 0)
			snprintf(val, sizeof val, "%u", RIG_ID);
		else if (n == 6 && strncmp(p + 1, "domain", 6) == 0)
			snprintf(val, sizeof val, "%u", x->domain);
		else if (n == 4 && strncmp(p + 1, "rate", 4) == 0)
			snprintf(val, sizeof val, "%.17g", rate);
		else if (n == 8 && strncmp(p + 1, "duration", 8) == 0)
			snprintf(val, sizeof val, "%.17g", c->duration_s);
		else if (n == 4 && strncmp(p + 1, "seed", 4) == 0)
			snprintf(val, sizeof val, "%llu", (unsigned long long)c->seed);
		else if (n == 3 && strncmp(p + 1, "out", 3) == 0)
			snprintf(val, sizeof val, "%s", x->dir);
		else if (n == 8 && strncmp(p + 1, "examples", 8) == 0 && x->o->examples_dir != NULL)
			snprintf(val, sizeof val, "%s", x->o->examples_dir);
		else if (n == 8 && strncmp(p + 1, "security", 8) == 0)
			snprintf(val, sizeof val, "%s%s", x->o->controller_security ? "--security " : "",
				 x->o->controller_security ? x->o->controller_security : "");
		else
			return -1;
		size_t vl = strlen(val);
		if (o + vl + 1 >= len)
			return -1;
		memcpy(out + o, val, vl);
		o += vl;
		p = e;
	}
	out[o] = '\0';
	return 0;
}

/* stop_at: every PlantState, on the session's listener thread. The
 * controller is stopped at the first state at or past stop_at (killpg is
 * async-signal-safe; the main thread reaps it). */
static void on_state(void *ctx, enum pamhil_client_topic topic, const void *sample)
{
	struct run *x = ctx;
	const struct pamhil_state *st = sample;
	(void)topic;
	if (st->t_sim_s > atomic_load(&x->state_t_s))
		atomic_store(&x->state_t_s, st->t_sim_s);
	pid_t pid = atomic_load(&x->stop_pid);
	if (pid > 0 && st->t_sim_s >= x->c->controller.stop_at_s &&
	    atomic_compare_exchange_strong(&x->stop_pid, &pid, (pid_t)-1)) {
		killpg(pid, SIGKILL);
		atomic_store(&x->state_stopped_s, st->t_sim_s);
	}
}

/* The session, opened at once: its discovery overlaps the server's start. */
static int session_open(struct run *x)
{
	char msg[512];
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.domain = x->domain;
	o.rig_id = RIG_ID;
	o.security = x->o->security;
	o.timeout_s = FAULT_CONFIRM_TIMEOUT_S;
	o.readers = PAMHIL_CLIENT_READ(PAMHIL_CLIENT_TOPIC_SERVER_STATUS);
	atomic_init(&x->stop_pid, 0);
	atomic_init(&x->state_t_s, 0.0);
	atomic_init(&x->state_stopped_s, NAN);
	x->session = pamhil_client_open(&o, msg, sizeof msg);
	if (x->session == NULL) {
		fail(x, "%s", msg);
		return -1;
	}
	/* every PlantState only where the plant time must be known within a
	 * period (stop_at); otherwise ServerStatus's, and the server publishes
	 * its states to the controller alone */
	if (!isnan(x->c->controller.stop_at_s) &&
	    pamhil_client_subscribe(x->session, PAMHIL_CLIENT_TOPIC_PLANT_STATE, on_state, x) != 0) {
		fail(x, "%s", pamhil_client_error(x->session));
		return -1;
	}
	return 0;
}

/* Wait up to POLL_MS for a ServerStatus newer than the last; the newest
 * plant time. */
static void poll_server(struct run *x)
{
	if (x->session == NULL) { /* it could not open: nothing to wait for */
		reap(x);
		return;
	}
	struct pamhil_status st;
	int rc = x->have_status ? pamhil_client_status_after(x->session, x->status.seq, POLL_MS * 1e-3, &st)
				: pamhil_client_status(x->session, POLL_MS * 1e-3, &st);
	if (rc == 0) {
		x->status = st;
		x->have_status = true;
		if (st.t_sim_s > x->t_plant_s)
			x->t_plant_s = st.t_sim_s;
	}
	double t = atomic_load(&x->state_t_s);
	if (t > x->t_plant_s)
		x->t_plant_s = t;
	double stopped = atomic_load(&x->state_stopped_s);
	if (!isnan(stopped) && isnan(x->stopped_s))
		x->stopped_s = stopped;
	reap(x);
}

static void last_log_line(const char *path, char *buf, size_t len)
{
	buf[0] = '\0';
	FILE *f = fopen(path, "r");
	if (f == NULL)
		return;
	char line[512];
	while (fgets(line, sizeof line, f) != NULL)
		if (line[0] != '\n')
			snprintf(buf, len, "%s", line);
	fclose(f);
	buf[strcspn(buf, "\n")] = '\0';
}

static int start_server(struct run *x)
{
	char ini[1024], rec[1024], stim[1024], log[1024], err[600];
	path_in(x, ini, sizeof ini, "case.ini");
	path_in(x, rec, sizeof rec, "recording.csv");
	path_in(x, stim, sizeof stim, "stimulus.csv");
	path_in(x, log, sizeof log, "server.log");
	unlink(rec);
	bool need = stimulus_needed(x->c);
	if (need && stimulus_write(x->c, stim, err, sizeof err) < 0) {
		fail(x, "%s", err);
		return -1;
	}
	struct case_ini_paths p = {.recording = rec, .stimulus = need ? stim : NULL, .domain = x->domain,
				  .security = x->o->server_security};
	if (case_ini_write(x->c, &p, ini, err, sizeof err) < 0) {
		fail(x, "%s", err);
		return -1;
	}
	snprintf(x->r->recording, sizeof x->r->recording, "%s", rec);
	snprintf(x->r->server_log, sizeof x->r->server_log, "%s", log);
	char *argv[] = {(char *)x->o->pamhild, "--config", ini, NULL};
	x->server = spawn(argv, log);
	if (x->server < 0) {
		fail(x, "cannot start %s: %s", x->o->pamhild, strerror(errno));
		return -1;
	}
	double until = wall_now_s() + SERVER_START_TIMEOUT_S;
	while (!x->have_status) {
		poll_server(x);
		if (x->server_exited) {
			char line[512];
			last_log_line(log, line, sizeof line);
			fail(x, "pamhild exited at start-up: %s", line);
			return -1;
		}
		if (wall_now_s() > until) {
			fail(x, "pamhild sent no ServerStatus within %g s (see %s)", SERVER_START_TIMEOUT_S, log);
			return -1;
		}
	}
	return 0;
}

/* Every fault as a Disturbance at its plant time, each confirmed by the
 * server (ServerStatus.last_disturbance_seq) before the controller starts. */
static int publish_faults(struct run *x)
{
	int rc = 0;
	for (size_t i = 0; i < x->c->n_faults && rc == 0; i++) {
		const struct case_fault *f = &x->c->faults[i];
		if (pamhil_client_disturb(x->session, f->kind, f->at_s, f->value, f->channel) != 0) {
			fail(x, "Disturbance %zu of the fault schedule: %s", i + 1, pamhil_client_error(x->session));
			rc = -1;
		}
	}
	return rc;
}

static int start_controller(struct run *x)
{
	char log[1024], cmd[4096];
	path_in(x, log, sizeof log, "controller.log");
	if (x->c->controller.attach)
		return 0;
	if (expand_command(x, cmd, sizeof cmd) < 0) {
		fail(x, "controller.command: a placeholder is not one of {rig_id} {domain} {rate} "
			"{duration} {seed} {out} {examples} {security} (known here), or the command is too long");
		return -1;
	}
	snprintf(x->r->controller_log, sizeof x->r->controller_log, "%s", log);
	char *argv[] = {"/bin/sh", "-c", cmd, NULL};
	x->controller = spawn(argv, log);
	if (x->controller < 0) {
		fail(x, "cannot start the controller: %s", strerror(errno));
		return -1;
	}
	if (!isnan(x->c->controller.stop_at_s))
		atomic_store(&x->stop_pid, x->controller);
	return 0;
}

/* A ServerStatus sent after everything the case did: two newer than now
 * (once after the controller has ended: a later call returns at once). */
static void final_status(struct run *x)
{
	if (x->final_seen)
		return;
	bool after_controller = x->controller <= 0 || x->controller_exited;
	uint64_t seq = x->have_status ? x->status.seq : 0;
	double until = wall_now_s() + 3.0;
	while (x->session != NULL && wall_now_s() < until && !x->server_exited &&
	       (!x->have_status || x->status.seq < seq + 2))
		poll_server(x);
	x->final_seen = after_controller && x->have_status && x->status.seq >= seq + 2;
}

/* Until the plant time reaches the duration (lockstep also: the controller
 * exited, nothing steps the plant any more), the controller's stop_at
 * applied on the way. */
static void supervise(struct run *x)
{
	const struct test_case *c = x->c;
	double end_s = c->duration_s - 0.5 / c->rate_hz;
	double deadline = x->wall0_s + c->timeout_s;
	for (;;) {
		poll_server(x);
		pid_t armed = x->controller;
		if (!isnan(c->controller.stop_at_s) && isnan(x->stopped_s) && x->t_plant_s >= c->controller.stop_at_s &&
		    x->controller > 0 && atomic_compare_exchange_strong(&x->stop_pid, &armed, (pid_t)-1)) {
			killpg(x->controller, SIGKILL); /* by a status: on_state did not yet */
			x->stopped_s = x->t_plant_s;
		}
		if (x->t_plant_s >= end_s)
			return;
		if (x->server_exited) {
			fail(x, "pamhild exited during the case (see %s)", x->r->server_log);
			return;
		}
		if (x->controller_exited && c->mode == CASE_MODE_LOCKSTEP) {
			/* nothing steps the plant any more: the plant time of a status
			 * sent after the controller's last step tells whether it ran
			 * the whole duration */
			final_status(x);
			if (x->t_plant_s >= end_s)
				return;
			int st = x->controller_status;
			fail(x, "the controller %s %d at plant time %.3f s of %g s (see %s)",
			     WIFSIGNALED(st) ? "died of signal" : "exited with status",
			     WIFSIGNALED(st) ? WTERMSIG(st) : WEXITSTATUS(st), x->t_plant_s, c->duration_s,
			     x->r->controller_log);
			return;
		}
		if (wall_now_s() > deadline) {
			fail(x, "timeout: %g s of wall time passed at plant time %.3f s of %g s", c->timeout_s,
			     x->t_plant_s, c->duration_s);
			return;
		}
	}
}


static void stop_all(struct run *x)
{
	/* a lockstep controller ends by itself at its --duration: let it finish its output */
	double until = wall_now_s() + STOP_GRACE_S;
	while (x->c->mode == CASE_MODE_LOCKSTEP && x->controller > 0 && !x->controller_exited &&
	       x->r->status != VERDICT_ERROR && wall_now_s() < until)
		poll_server(x);
	stop_group(x->controller, &x->controller_exited, &x->controller_status, SIGTERM, STOP_GRACE_S);
	final_status(x);
	stop_group(x->server, &x->server_exited, &x->server_status, SIGTERM, SERVER_STOP_TIMEOUT_S);
	if (x->r->status != VERDICT_ERROR && x->server_exited &&
	    !(WIFEXITED(x->server_status) && WEXITSTATUS(x->server_status) == 0))
		fail(x, "pamhild did not exit cleanly (see %s)", x->r->server_log);
}

static void judge(struct run *x)
{
	struct pamhil_rec_table t = {0};
	char err[600];
	if (rec_table_read(x->r->recording, &t, err, sizeof err) < 0) {
		fail(x, "the recording: %s", err);
		return;
	}
	uint64_t rejected = 0;
	for (int i = 0; i < PAMHIL_REJECT_COUNT; i++)
		if (i != PAMHIL_REJECT_UNKNOWN_RIG)
			rejected += x->status.rejected[i];
	struct run_facts f = {.rec = &t, .have_status = x->have_status, .rejected = rejected,
			      .controller_stopped_s = x->stopped_s,
			      .watchdog_timeout_s = case_watchdog_timeout_s(x->c),
			      .period_s = 1.0 / x->c->rate_hz};
	int tcol = pamhil_rec_column(&t, "t_s");
	if (t.n_rows > 0 && tcol >= 0)
		x->r->plant_s = pamhil_rec_at(&t, t.n_rows - 1, tcol);
	expect_judge(x->c, &f, x->r);
	if (x->o->plot) {
		char png[1024];
		path_in(x, png, sizeof png, "plot.png");
		if (report_plot(x->c, x->r, &t, png, err, sizeof err) == 0)
			snprintf(x->r->plot, sizeof x->r->plot, "%s", png);
		else
			fprintf(stderr, "pamhil-test: %s/%s: plot: %s\n", x->c->suite, x->c->name, err);
	}
	pamhil_rec_free(&t);
}

void run_case_result_init(const struct test_case *c, struct case_result *r)
{
	memset(r, 0, sizeof *r);
	snprintf(r->suite, sizeof r->suite, "%s", c->suite);
	snprintf(r->name, sizeof r->name, "%s", c->name);
	snprintf(r->file, sizeof r->file, "%s", c->file);
	r->seed = c->seed;
	r->status = VERDICT_PASS;
	/* a sweep's case keeps its draw as one-value axes */
	size_t cap = sizeof r->param_value / sizeof r->param_value[0];
	for (size_t i = 0; i < c->sweep.n_axes && r->n_params < cap; i++) {
		if (c->sweep.axes[i].n != 1)
			continue;
		snprintf(r->param_name[r->n_params], sizeof r->param_name[0], "%s", c->sweep.axes[i].param);
		r->param_value[r->n_params++] = c->sweep.axes[i].values[0];
	}
}

void run_case(const struct test_case *c, const struct runner_opts *o, unsigned slot, struct case_result *r)
{
	struct run x = {.c = c, .o = o, .r = r, .domain = o->domain_base + slot, .stopped_s = NAN,
			.wall0_s = wall_now_s()};
	run_case_result_init(c, r);
	run_case_dir(c, o, x.dir, sizeof x.dir);
	if (mkdir_p(x.dir) < 0) {
		fail(&x, "cannot create %s: %s", x.dir, strerror(errno));
	} else if (session_open(&x) < 0) {
		fail(&x, "DDS: cannot join domain %u", x.domain);
	} else if (start_server(&x) == 0 && (phase(&x, "server ready"), publish_faults(&x) == 0) &&
		   (phase(&x, "faults scheduled"), start_controller(&x) == 0)) {
		phase(&x, "controller started");
		supervise(&x);
		phase(&x, "case over");
	}
	stop_all(&x);
	phase(&x, "stopped");
	pamhil_client_close(x.session); /* on_state has run its last */
	if (isnan(x.stopped_s) && x.session != NULL)
		x.stopped_s = atomic_load(&x.state_stopped_s);
	if (r->status != VERDICT_ERROR)
		judge(&x);
	r->wall_s = wall_now_s() - x.wall0_s;
}
