/* pamcan_testmaster.c - pamcan-testmaster, the guest-side test driver of the
 * "can" suite: a periodic loop built on the rig master exactly as pamhild's
 * RT thread uses it (rx, decide, tx each period), against pamrig-emu over a
 * real SocketCAN interface inside qemu. It runs the paper's lift-lower cycle
 * and compares the measured trace with the plant run offline, injects faults
 * through the emulator's stdin and checks that the status flags follow, and
 * proves that the loop allocates nothing. Times are the guest's own
 * CLOCK_MONOTONIC. Prints "PASS: ..." / "FAIL: ..." lines; exit 0 if all pass.
 */
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <sched.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include "alloc_count.h"
#include "can_config.h"
#include "pam_headline.h"
#include "pam_plant.h"
#include "rig_master.h"

#define NS 1000000000LL
#define MAX_AT 16
#define MAX_EXPECT 32
#define MAX_EVENTS 4096

enum flag_id { F_HB_LOST, F_BUS_OFF, F_PASSIVE, F_WARNING, F_STALE, F_LINK_DOWN, F_EMCY,
	       F_NOT_READY, F_COUNT };
static const char *const flag_names[F_COUNT] = { "heartbeat_lost", "bus_off", "error_passive",
						 "error_warning", "pdo_stale", "link_down",
						 "emcy_active", "not_ready" };

struct at_cmd {
	double t_s;
	char line[96];
	int64_t done_ns; /* when written, 0: not yet */
	int64_t done_period;
};

enum expect_kind { EX_RISE, EX_FALL, EX_CLEAR_AT_END, EX_COUNT_MIN };

struct expect {
	enum expect_kind kind;
	int flag;        /* F_* (EX_RISE / EX_FALL / EX_CLEAR_AT_END) */
	char counter[32];
	double bound;    /* ms (rise, fall): at most; or minimum count */
	double lower;    /* ms (rise, fall): at least (0: no lower bound) */
	bool seen_true;  /* EX_FALL: the flag was up after the --at */
	int at;          /* index of the --at it refers to (-1: the loop start) */
	int64_t hit_ns;  /* first period the condition held after the --at */
	int64_t hb_gap_ns; /* heartbeat_lost: detection time - last heartbeat */
	int64_t hb_prev_gap_ns; /* ... and the rx before the detection - last heartbeat */
};

struct event {
	int64_t mono_ns;
	int64_t period;
	int flag;
	bool value;
};

struct sample {
	double t_s;
	double arm_m, arm_v_m_s, p_Pa;
	bool fresh;
};

static struct {
	const char *iface;
	double rate_hz;
	double ready_timeout_s;
	bool cycle;
	double fill_s, exhaust_s, end_s;
	double hold_s;
	const char *fifo;
	struct at_cmd at[MAX_AT];
	int n_at;
	struct expect ex[MAX_EXPECT];
	int n_ex;
	bool compare;
	double tol;
	const char *trace;
	unsigned trip_mask; /* flags that make the loop command the safe output */
	bool events;
	struct pam_can_config cfg;
	struct pam_params params;
} o;

static int fails;

static void check(bool ok, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void check(bool ok, const char *fmt, ...)
{
	va_list ap;
	printf("%s: ", ok ? "PASS" : "FAIL");
	va_start(ap, fmt);
	vprintf(fmt, ap);
	va_end(ap);
	putchar('\n');
	if (!ok)
		fails++;
}

static int64_t mono_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * NS + ts.tv_nsec;
}

static void sleep_until(int64_t t)
{
	struct timespec ts = { .tv_sec = t / NS, .tv_nsec = t % NS };
	while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
		;
}

static bool flag_value(const struct pam_rig_status *st, int f)
{
	switch (f) {
	case F_HB_LOST: return st->heartbeat_lost;
	case F_BUS_OFF: return st->bus_off;
	case F_PASSIVE: return st->error_passive;
	case F_WARNING: return st->error_warning;
	case F_STALE: return st->pdo_stale;
	case F_LINK_DOWN: return st->link_down;
	case F_EMCY: return st->emcy_active;
	default: return !st->ready;
	}
}

static int flag_from_name(const char *n)
{
	for (int i = 0; i < F_COUNT; i++)
		if (!strcmp(n, flag_names[i]))
			return i;
	return -1;
}

static bool counter_value(const struct pam_rig_status *st, const char *name, double *v)
{
	const struct pam_rig_counters *c = &st->c;
	const struct { const char *n; uint64_t v; } t[] = {
		{ "nmt_starts", c->nmt_starts }, { "bootups", c->bootups },
		{ "rejected", c->rx_rejected_total }, { "error_frames", c->error_frames },
		{ "bus_errors", c->bus_errors }, { "emcys", c->emcys },
		{ "heartbeat_losses", c->heartbeat_losses }, { "bus_offs", c->bus_offs },
		{ "stale_events", c->stale_events }, { "error_passives", c->error_passives },
		{ "tpdo2", c->tpdo2 }, { "heartbeats", c->heartbeats },
		{ "rejected_range", c->rx_rejected[PAM_CO_REJECT_RANGE] },
		{ "rejected_length", c->rx_rejected[PAM_CO_REJECT_LENGTH] },
		{ "rejected_value", c->rx_rejected[PAM_CO_REJECT_VALUE] },
		{ "rejected_format", c->rx_rejected[PAM_CO_REJECT_FORMAT] },
		{ "rejected_unknown_id", c->rx_rejected[PAM_CO_REJECT_UNKNOWN_ID] },
	};
	for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
		if (!strcmp(name, t[i].n)) {
			*v = (double)t[i].v;
			return true;
		}
	return false;
}

static int command_at(double t, struct pam_rig_command *cmd)
{
	cmd->valve_u = 0;
	cmd->damper = false;
	if (!o.cycle || t < o.fill_s)
		cmd->valve_mode = PAM_CO_VALVE_HOLD;
	else if (t < o.exhaust_s)
		cmd->valve_mode = PAM_CO_VALVE_FILL;
	else
		cmd->valve_mode = PAM_CO_VALVE_EXHAUST;
	return cmd->valve_mode;
}

/* The same schedule through the plant alone, sampled like sim mode. */
static int offline(int64_t periods, double T, struct sample *ref, struct pam_headline *hl)
{
	struct pam_plant *pl;
	struct pam_error err;
	if (pam_plant_create(&o.params, NULL, &pl, &err)) {
		printf("FAIL: offline plant: %s\n", err.msg);
		return -1;
	}
	struct pam_inputs in;
	pam_inputs_default(&o.params, &in);
	pam_headline_command(hl, PAM_HL_FILL, o.fill_s);
	pam_headline_command(hl, PAM_HL_EXHAUST, o.exhaust_s);
	for (int64_t j = 0; j < periods; j++) {
		struct pam_rig_command cmd;
		command_at((double)j * T, &cmd);
		in.valve = (enum pam_valve_mode)cmd.valve_mode;
		if (pam_plant_step(pl, &in, T, &err)) {
			printf("FAIL: offline plant step %lld: %s\n", (long long)j, err.msg);
			pam_plant_destroy(pl);
			return -1;
		}
		struct pam_outputs out;
		pam_plant_outputs(pl, &out);
		double t = (double)(j + 1) * T;
		ref[j + 1] = (struct sample){ t, out.arm_position_m, out.arm_velocity_m_s, out.p_Pa, true };
		pam_headline_sample(hl, t, out.arm_position_m, out.arm_velocity_m_s);
	}
	pam_plant_destroy(pl);
	return 0;
}

static double rel(double a, double b)
{
	return fabs(b) > 1e-12 ? fabs(a - b) / fabs(b) : fabs(a - b);
}

static void usage(FILE *out)
{
	fprintf(out,
		"usage: pamcan-testmaster [options]\n"
		"  -i IFACE               CAN interface (vcan0)\n"
		"  --can KEY=VALUE        [can] key (repeatable)\n"
		"  --set NAME=VALUE       plant parameter of the offline reference (as pamrig-emu)\n"
		"  --rate HZ              loop and SYNC rate (1000)\n"
		"  --ready-timeout S      wait this long for the node to be ready (5)\n"
		"  --cycle F:E:END        lift-lower: fill at F, exhaust at E, stop at END s (0:4:8)\n"
		"  --hold S               instead: HOLD for S seconds\n"
		"  --compare              compare with the plant run offline (needs --cycle)\n"
		"  --tol X                relative tolerance of --compare (0.05)\n"
		"  --fifo PATH            pamrig-emu's stdin (a fifo) for --at\n"
		"  --at T:LINE            write LINE to the fifo T s (guest clock) after the loop start\n"
		"  --expect FLAG:MS       FLAG rises within MS after the preceding --at\n"
		"  --expect-fall FLAG:MS  FLAG falls (after being up) within MS after it\n"
		"                         (both take MIN-MAX too: not before MIN ms)\n"
		"  --expect-clear FLAG    FLAG is false at the end\n"
		"  --expect-count NAME:N  counter NAME is at least N at the end\n"
		"  --safe-on-trip F,F..   command HOLD + damper (latched) once one of the flags rises\n"
		"  --events               print every flag transition\n"
		"  --trace FILE           CSV per period\n"
		"flags: heartbeat_lost bus_off error_passive error_warning pdo_stale link_down\n"
		"       emcy_active not_ready\n");
}

static int parse_args(int argc, char **argv)
{
	char msg[300], key[64];
	struct pam_error err;
	o.iface = "vcan0";
	o.rate_hz = 1000;
	o.ready_timeout_s = 5;
	o.tol = 0.05;
	pam_can_config_default(&o.cfg);
	pam_params_table5(&o.params);
	enum { O_CAN = 256, O_SET, O_RATE, O_READY, O_CYCLE, O_HOLD, O_COMPARE, O_TOL, O_FIFO,
	       O_AT, O_EXPECT, O_FALL, O_CLEAR, O_COUNT, O_SAFE, O_EVENTS, O_TRACE };
	static const struct option lo[] = {
		{ "can", 1, NULL, O_CAN }, { "set", 1, NULL, O_SET }, { "rate", 1, NULL, O_RATE },
		{ "ready-timeout", 1, NULL, O_READY }, { "cycle", 1, NULL, O_CYCLE },
		{ "hold", 1, NULL, O_HOLD }, { "compare", 0, NULL, O_COMPARE },
		{ "tol", 1, NULL, O_TOL }, { "fifo", 1, NULL, O_FIFO }, { "at", 1, NULL, O_AT },
		{ "expect", 1, NULL, O_EXPECT }, { "expect-fall", 1, NULL, O_FALL },
		{ "expect-clear", 1, NULL, O_CLEAR }, { "expect-count", 1, NULL, O_COUNT },
		{ "safe-on-trip", 1, NULL, O_SAFE }, { "events", 0, NULL, O_EVENTS },
		{ "trace", 1, NULL, O_TRACE }, { "help", 0, NULL, 'h' }, { NULL, 0, NULL, 0 },
	};
	int c;
	while ((c = getopt_long(argc, argv, "i:h", lo, NULL)) != -1) {
		const char *v;
		char *colon;
		switch (c) {
		case 'i': o.iface = optarg; break;
		case O_CAN:
		case O_SET:
			v = strchr(optarg, '=');
			if (!v || (size_t)(v - optarg) >= sizeof key) {
				fprintf(stderr, "%s: expected KEY=VALUE\n", optarg);
				return -1;
			}
			memcpy(key, optarg, (size_t)(v - optarg));
			key[v - optarg] = '\0';
			if (c == O_CAN && pam_can_config_set(&o.cfg, key, v + 1, msg, sizeof msg)) {
				fprintf(stderr, "--can: %s\n", msg);
				return -1;
			}
			if (c == O_SET && pam_params_set(&o.params, key, v + 1, &err)) {
				fprintf(stderr, "--set: %s\n", err.msg);
				return -1;
			}
			break;
		case O_RATE: o.rate_hz = atof(optarg); break;
		case O_READY: o.ready_timeout_s = atof(optarg); break;
		case O_CYCLE:
			if (sscanf(optarg, "%lf:%lf:%lf", &o.fill_s, &o.exhaust_s, &o.end_s) != 3 ||
			    !(o.fill_s >= 0 && o.exhaust_s > o.fill_s && o.end_s > o.exhaust_s)) {
				fprintf(stderr, "--cycle %s: need F:E:END with 0 <= F < E < END\n", optarg);
				return -1;
			}
			o.cycle = true;
			break;
		case O_HOLD: o.hold_s = atof(optarg); break;
		case O_COMPARE: o.compare = true; break;
		case O_TOL: o.tol = atof(optarg); break;
		case O_FIFO: o.fifo = optarg; break;
		case O_AT:
			colon = strchr(optarg, ':');
			if (!colon || o.n_at >= MAX_AT) {
				fprintf(stderr, "--at %s: need T:LINE (at most %d)\n", optarg, MAX_AT);
				return -1;
			}
			o.at[o.n_at].t_s = atof(optarg);
			snprintf(o.at[o.n_at].line, sizeof o.at[o.n_at].line, "%s\n", colon + 1);
			o.n_at++;
			break;
		case O_EXPECT:
		case O_FALL:
		case O_CLEAR:
		case O_COUNT: {
			if (o.n_ex >= MAX_EXPECT)
				return -1;
			struct expect *x = &o.ex[o.n_ex++];
			char name[32] = "";
			x->at = o.n_at - 1;
			x->bound = 0;
			double a, b;
			if (c == O_CLEAR)
				snprintf(name, sizeof name, "%s", optarg);
			else if (sscanf(optarg, "%31[^:]:%lf-%lf", name, &a, &b) == 3 &&
				 c != O_COUNT) {
				x->lower = a; /* NAME:MIN-MAX */
				x->bound = b;
			} else if (sscanf(optarg, "%31[^:]:%lf", name, &x->bound) != 2) {
				fprintf(stderr, "%s: expected NAME:NUMBER or NAME:MIN-MAX\n", optarg);
				return -1;
			}
			x->kind = c == O_EXPECT ? EX_RISE : c == O_FALL ? EX_FALL
				: c == O_CLEAR ? EX_CLEAR_AT_END : EX_COUNT_MIN;
			if (x->kind == EX_COUNT_MIN) {
				snprintf(x->counter, sizeof x->counter, "%s", name);
			} else if ((x->flag = flag_from_name(name)) < 0) {
				fprintf(stderr, "unknown flag \"%s\"\n", name);
				return -1;
			}
			break;
		}
		case O_SAFE:
			for (char *tok = strtok(optarg, ","); tok; tok = strtok(NULL, ",")) {
				int f = flag_from_name(tok);
				if (f < 0) {
					fprintf(stderr, "--safe-on-trip: unknown flag \"%s\"\n", tok);
					return -1;
				}
				o.trip_mask |= 1u << f;
			}
			break;
		case O_EVENTS: o.events = true; break;
		case O_TRACE: o.trace = optarg; break;
		case 'h': usage(stdout); exit(0);
		default: usage(stderr); return -1;
		}
	}
	if (pam_can_config_set(&o.cfg, "iface", o.iface, msg, sizeof msg)) {
		fprintf(stderr, "%s\n", msg);
		return -1;
	}
	if (!(o.rate_hz >= 100 && o.rate_hz <= 10000) || (!o.cycle && !(o.hold_s > 0))) {
		fprintf(stderr, "need --rate 100..10000 and --cycle or --hold S\n");
		return -1;
	}
	return 0;
}

int main(int argc, char **argv)
{
	char msg[300];
	if (parse_args(argc, argv))
		return 2;
	setvbuf(stdout, NULL, _IOLBF, 0);
	if (alloc_count_selftest())
		printf("INFO: malloc interposition not active: allocation check skipped\n");
	struct sched_param sp = { .sched_priority = 80 };
	bool rt = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
	bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;

	const double T = 1.0 / o.rate_hz;
	const int64_t T_ns = (int64_t)llround(T * 1e9);
	const double run_s = o.cycle ? o.end_s : o.hold_s;
	const int64_t periods = (int64_t)llround(run_s * o.rate_hz);
	struct sample *meas = calloc((size_t)periods + 2, sizeof *meas);
	struct sample *ref = calloc((size_t)periods + 2, sizeof *ref);
	int64_t *sync_ns = calloc((size_t)periods + 2, sizeof *sync_ns);
	struct event *ev = calloc(MAX_EVENTS, sizeof *ev);
	static struct pam_headline hl_meas, hl_ref;
	struct pam_headline_cfg hcfg;
	if (!meas || !ref || !sync_ns || !ev) {
		printf("FAIL: out of memory\n");
		return 1;
	}
	pam_headline_cfg_default(&hcfg);
	pam_headline_init(&hl_meas, &hcfg);
	pam_headline_init(&hl_ref, &hcfg);

	struct pam_rig_master *m;
	if (pam_rig_master_create(&o.cfg, &m, msg, sizeof msg) || pam_rig_master_open(m, msg, sizeof msg)) {
		printf("FAIL: rig master: %s\n", msg);
		return 1;
	}
	int fifo = -1;
	if (o.fifo && (fifo = open(o.fifo, O_WRONLY)) < 0) {
		printf("FAIL: --fifo %s: %s\n", o.fifo, strerror(errno));
		return 1;
	}
	const struct pam_rig_status *st = pam_rig_master_status(m);
	const struct pam_rig_measurement *ms = pam_rig_master_measurement(m);

	/* phase 1: start the node, wait until it is ready (HOLD meanwhile) */
	int64_t t0 = mono_ns(), next = t0;
	pam_rig_master_start(m, t0);
	struct pam_rig_command hold = { .valve_mode = PAM_CO_VALVE_HOLD };
	int64_t wait_periods = 0;
	while (1) {
		int64_t now = mono_ns();
		pam_rig_master_rx(m, now);
		if (st->ready && wait_periods > 10)
			break;
		if (now - t0 > (int64_t)(o.ready_timeout_s * 1e9)) {
			printf("FAIL: node not ready after %.1f s (state %s, heartbeats %llu, tpdo2 %llu)\n",
			       o.ready_timeout_s, pam_co_state_name(st->node_state),
			       (unsigned long long)st->c.heartbeats, (unsigned long long)st->c.tpdo2);
			return 1;
		}
		pam_rig_master_tx(m, &hold, now);
		wait_periods++;
		next += T_ns;
		sleep_until(next);
	}
	int64_t ready_ns = mono_ns();
	printf("INFO: node ready after %.3f s (%lld periods), SCHED_FIFO %s, mlockall %s\n",
	       (double)(ready_ns - t0) * 1e-9, (long long)wait_periods, rt ? "yes" : "no",
	       locked ? "yes" : "no");

	/* phase 2: the measured loop; no allocation, no stdio inside */
	bool prev[F_COUNT];
	for (int f = 0; f < F_COUNT; f++)
		prev[f] = flag_value(st, f);
	int n_ev = 0, next_at = 0;
	bool tripped = false;
	int64_t trip_ns = 0, prev_rx_ns = 0;
	int64_t late = 0, max_late_ns = 0;
	uint64_t cursor = ms->samples;
	int64_t match = 0, unmatched = 0;
	const double K = o.cfg.lever_K;
	const double tau = o.cfg.velocity_filter_ms * 1e-3;
	int64_t prev_i = -1;
	double prev_X = 0, v_f = 0, own_v_max = 0;
	if (o.cycle) {
		pam_headline_command(&hl_meas, PAM_HL_FILL, o.fill_s);
		pam_headline_command(&hl_meas, PAM_HL_EXHAUST, o.exhaust_s);
	}
	unsigned long alloc_before = alloc_count();
	next = mono_ns();
	int64_t loop_start = next;
	for (int64_t j = 0; j <= periods; j++) {
		int64_t now = mono_ns();
		if (now - next > max_late_ns)
			max_late_ns = now - next;
		if (now - next > T_ns)
			late++;
		pam_rig_master_rx(m, now);
		double t = (double)j * T;
		/* every sample since the last period; the one answering SYNC i is
		 * the plant at (i + 1) T. Samples come in order: search forward. */
		struct pam_rig_sample got[PAM_RIG_SAMPLE_RING];
		unsigned n_got = pam_rig_master_samples(m, &cursor, got, PAM_RIG_SAMPLE_RING);
		for (unsigned g = 0; g < n_got; g++) {
			int64_t i = match;
			while (i < j && sync_ns[i] != got[g].sync_ns)
				i++;
			if (i >= j) {
				unmatched++;
				continue;
			}
			match = i;
			/* X_M' is the rig master's; a cross-check differentiates the
			 * positions on the plant's time base (one period per SYNC) here */
			double X = K * got[g].x_m;
			if (prev_i >= 0 && i > prev_i) {
				double dt = (double)(i - prev_i) * T;
				v_f += dt / (tau + dt) * ((X - prev_X) / dt - v_f);
			}
			if (v_f > own_v_max)
				own_v_max = v_f;
			prev_i = i;
			prev_X = X;
			struct sample *s = &meas[i + 1];
			*s = (struct sample){ (double)(i + 1) * T, X, K * got[g].v_m_s, got[g].p_Pa, true };
			if (o.cycle)
				pam_headline_sample(&hl_meas, s->t_s, s->arm_m, s->arm_v_m_s);
		}
		for (int f = 0; f < F_COUNT; f++) {
			bool v = flag_value(st, f);
			if (v != prev[f] && n_ev < MAX_EVENTS)
				ev[n_ev++] = (struct event){ now, j, f, v };
			prev[f] = v;
			for (int x = 0; x < o.n_ex; x++) {
				struct expect *e = &o.ex[x];
				if (e->flag != f || e->hit_ns || (e->kind != EX_RISE && e->kind != EX_FALL))
					continue;
				int64_t since = e->at >= 0 ? o.at[e->at].done_ns : loop_start;
				if (!since || now < since)
					continue;
				if (v)
					e->seen_true = true; /* a fall counts only after the flag was up */
				if (e->kind == EX_RISE ? v : (!v && e->seen_true)) {
					e->hit_ns = now;
					if (f == F_HB_LOST) {
						e->hb_gap_ns = now - st->last_heartbeat_ns;
						e->hb_prev_gap_ns = prev_rx_ns - st->last_heartbeat_ns;
					}
				}
			}
			if (v && (o.trip_mask & (1u << f)) && !tripped) {
				tripped = true;
				trip_ns = now;
			}
		}
		prev_rx_ns = now;
		if (j == periods)
			break;
		/* injections on the guest's wall clock: a stalled, catching-up loop
		 * must not squeeze them together */
		while (next_at < o.n_at && now - loop_start >= (int64_t)(o.at[next_at].t_s * 1e9)) {
			if (fifo >= 0 && write(fifo, o.at[next_at].line, strlen(o.at[next_at].line)) < 0)
				o.at[next_at].done_ns = -1;
			else
				o.at[next_at].done_ns = mono_ns();
			o.at[next_at].done_period = j;
			for (int x = 0; x < o.n_ex; x++) /* up now: falls count from here */
				if (o.ex[x].at == next_at && flag_value(st, o.ex[x].flag))
					o.ex[x].seen_true = true;
			next_at++;
		}
		struct pam_rig_command cmd;
		command_at(t, &cmd);
		if (tripped)
			cmd = (struct pam_rig_command){ .valve_mode = PAM_CO_VALVE_HOLD, .damper = true };
		sync_ns[j] = now;
		pam_rig_master_tx(m, &cmd, now);
		next += T_ns;
		sleep_until(next);
	}
	unsigned long allocs = alloc_count() - alloc_before;
	double loop_s = (double)(mono_ns() - loop_start) * 1e-9;

	/* ---- report ---- */
	printf("INFO: %lld periods in %.3f s (guest clock), %lld late by more than one period, "
	       "max lateness %.3f ms\n", (long long)periods, loop_s, (long long)late,
	       (double)max_late_ns * 1e-6);
	printf("INFO: rx frames %llu, tpdo2 %llu, heartbeats %llu, syncs %llu, nmt starts %llu, "
	       "rejected %llu (unknown %llu format %llu length %llu range %llu value %llu), "
	       "unexpected %llu, error frames %llu, tx drops %llu, tx errors %llu, rx queue drops %llu, "
	       "sample resyncs %llu\n",
	       (unsigned long long)st->c.rx_frames, (unsigned long long)st->c.tpdo2,
	       (unsigned long long)st->c.heartbeats, (unsigned long long)st->c.syncs,
	       (unsigned long long)st->c.nmt_starts, (unsigned long long)st->c.rx_rejected_total,
	       (unsigned long long)st->c.rx_rejected[PAM_CO_REJECT_UNKNOWN_ID],
	       (unsigned long long)st->c.rx_rejected[PAM_CO_REJECT_FORMAT],
	       (unsigned long long)st->c.rx_rejected[PAM_CO_REJECT_LENGTH],
	       (unsigned long long)st->c.rx_rejected[PAM_CO_REJECT_RANGE],
	       (unsigned long long)st->c.rx_rejected[PAM_CO_REJECT_VALUE],
	       (unsigned long long)st->c.rx_unexpected, (unsigned long long)st->c.error_frames,
	       (unsigned long long)st->c.tx_drops, (unsigned long long)st->c.tx_errors,
	       (unsigned long long)st->sock.rx_queue_drops, (unsigned long long)st->c.sample_resyncs);
	if (o.cycle)
		printf("INFO: X_M' peak differentiated here on the plant's time base: %.4f m/s "
		       "(velocity_period_ms = %g)\n", own_v_max, o.cfg.velocity_period_ms);
	if (tripped)
		printf("INFO: safe output (HOLD + damper) commanded from %.3f s of the loop on\n",
		       (double)(trip_ns - loop_start) * 1e-9);
	if (o.events) {
		for (int i = 0; i < n_ev && i < 200; i++)
			printf("EVENT %lld period=%lld t=%.3f %s=%d\n", (long long)ev[i].mono_ns,
			       (long long)ev[i].period, (double)ev[i].period * T,
			       flag_names[ev[i].flag], ev[i].value);
		if (n_ev > 200)
			printf("EVENT ... %d more flag transitions not shown\n", n_ev - 200);
	}
	if (alloc_count_selftest() == 0)
		check(allocs == 0, "the periodic loop (rx, tx, %lld periods) made %lu allocations",
		      (long long)periods, allocs);
	for (int i = 0; i < o.n_at; i++)
		if (o.at[i].done_ns < 0)
			check(false, "write \"%.*s\" to %s", (int)strlen(o.at[i].line) - 1, o.at[i].line,
			      o.fifo);
	for (int x = 0; x < o.n_ex; x++) {
		struct expect *e = &o.ex[x];
		const char *what = e->at >= 0 ? o.at[e->at].line : "start\n";
		int64_t since = e->at >= 0 ? o.at[e->at].done_ns : loop_start;
		double v;
		switch (e->kind) {
		case EX_RISE:
		case EX_FALL: {
			double ms_ = e->hit_ns ? (double)(e->hit_ns - since) * 1e-6 : -1;
			if (e->flag == F_HB_LOST && e->kind == EX_RISE && e->hit_ns)
				printf("INFO: heartbeat_lost %.1f ms after the last heartbeat (timeout %u ms)\n",
				       (double)e->hb_gap_ns * 1e-6, o.cfg.heartbeat_timeout_ms);
			check(e->hit_ns && ms_ <= e->bound && ms_ >= e->lower,
			      "%s %s %.1f ms after '%.*s' (bounds %.0f..%.0f ms)",
			      flag_names[e->flag], e->kind == EX_RISE ? "rose" : "fell", ms_,
			      (int)strlen(what) - 1, what, e->lower, e->bound);
			if (e->flag == F_HB_LOST && e->kind == EX_RISE && e->hit_ns) {
				int64_t to = (int64_t)o.cfg.heartbeat_timeout_ms * 1000000;
				check(e->hb_gap_ns > to, "heartbeat_lost not before the timeout (%.1f > %u ms)",
				      (double)e->hb_gap_ns * 1e-6, o.cfg.heartbeat_timeout_ms);
				/* and at the first rx past it, however late the loop ran */
				check(e->hb_prev_gap_ns <= to, "heartbeat_lost at the first rx after the "
				      "timeout (the rx before was %.1f ms after the last heartbeat)",
				      (double)e->hb_prev_gap_ns * 1e-6);
			}
			break;
		}
		case EX_CLEAR_AT_END:
			check(!flag_value(st, e->flag), "%s is clear at the end", flag_names[e->flag]);
			break;
		case EX_COUNT_MIN:
			if (!counter_value(st, e->counter, &v)) {
				check(false, "unknown counter %s", e->counter);
				break;
			}
			check(v >= e->bound, "%s = %.0f (at least %.0f)", e->counter, v, e->bound);
			break;
		}
	}

	if (o.compare && o.cycle) {
		if (offline(periods, T, ref, &hl_ref) == 0) {
			struct pam_headline_figures fm, fr;
			pam_headline_figures(&hl_meas, &fm);
			pam_headline_figures(&hl_ref, &fr);
			double pmax_m = 0, pmax_r = 0, e2x = 0, e2p = 0, xmax = 0;
			int64_t n = 0, missing = 0;
			for (int64_t j = 1; j <= periods; j++) {
				if (ref[j].p_Pa > pmax_r)
					pmax_r = ref[j].p_Pa;
				if (ref[j].arm_m > xmax)
					xmax = ref[j].arm_m;
				if (!meas[j].fresh) {
					missing++;
					continue;
				}
				if (meas[j].p_Pa > pmax_m)
					pmax_m = meas[j].p_Pa;
				e2x += (meas[j].arm_m - ref[j].arm_m) * (meas[j].arm_m - ref[j].arm_m);
				e2p += (meas[j].p_Pa - ref[j].p_Pa) * (meas[j].p_Pa - ref[j].p_Pa);
				n++;
			}
			double rms_x = n ? sqrt(e2x / (double)n) : INFINITY;
			double rms_p = n ? sqrt(e2p / (double)n) : INFINITY;
			double pa = o.params.pneu.p_atm_Pa;
			printf("FIGURES measured: max_arm_position_m %.4f max_arm_velocity_m_s %.4f "
			       "lift_time_s %.4f lower_time_s %.4f max_pressure_MPa_gauge %.4f\n",
			       fm.max_arm_position_m, fm.max_arm_velocity_m_s, fm.lift_time_s,
			       fm.lower_time_s, (pmax_m - pa) * 1e-6);
			printf("FIGURES offline:  max_arm_position_m %.4f max_arm_velocity_m_s %.4f "
			       "lift_time_s %.4f lower_time_s %.4f max_pressure_MPa_gauge %.4f\n",
			       fr.max_arm_position_m, fr.max_arm_velocity_m_s, fr.lift_time_s,
			       fr.lower_time_s, (pmax_r - pa) * 1e-6);
			printf("INFO: %lld of %lld periods without a sample (%lld samples matched no "
			       "SYNC of the run); trace RMS error: X_M %.3g m (%.3g %% of max), p %.3g Pa\n",
			       (long long)missing, (long long)periods, (long long)unmatched, rms_x,
			       100 * rms_x / xmax, rms_p);
			const struct { const char *n; double a, b; } fig[] = {
				{ "max_arm_position_m", fm.max_arm_position_m, fr.max_arm_position_m },
				{ "max_arm_velocity_m_s", fm.max_arm_velocity_m_s, fr.max_arm_velocity_m_s },
				{ "lift_time_s", fm.lift_time_s, fr.lift_time_s },
				{ "lower_time_s", fm.lower_time_s, fr.lower_time_s },
				{ "max_pressure_MPa_gauge", (pmax_m - pa) * 1e-6, (pmax_r - pa) * 1e-6 },
			};
			for (size_t i = 0; i < sizeof fig / sizeof fig[0]; i++)
				check(isfinite(fig[i].a) && isfinite(fig[i].b) && rel(fig[i].a, fig[i].b) <= o.tol,
				      "%s measured %.4f vs offline %.4f (%.2f %%, tolerance %.0f %%)",
				      fig[i].n, fig[i].a, fig[i].b, 100 * rel(fig[i].a, fig[i].b),
				      100 * o.tol);
			check(rms_x <= o.tol * xmax, "X_M trace within %.0f %% of its max (RMS %.3g m)",
			      100 * o.tol, rms_x);
			check(rms_p <= o.tol * (pmax_r - pa), "pressure trace within %.0f %% (RMS %.3g Pa)",
			      100 * o.tol, rms_p);
			check(missing <= periods / 20, "a sample for %lld of %lld periods",
			      (long long)(periods - missing), (long long)periods);
		} else {
			fails++;
		}
	}
	if (o.trace) {
		FILE *f = fopen(o.trace, "w");
		if (f) {
			fprintf(f, "t_s,fresh,arm_m,arm_v_m_s,p_Pa,ref_arm_m,ref_p_Pa\n");
			for (int64_t j = 1; j <= periods; j++)
				fprintf(f, "%.4f,%d,%.6f,%.5f,%.1f,%.6f,%.1f\n", (double)j * T, meas[j].fresh,
					meas[j].arm_m, meas[j].arm_v_m_s, meas[j].p_Pa, ref[j].arm_m,
					ref[j].p_Pa);
			fclose(f);
		}
	}
	if (fifo >= 0)
		close(fifo);
	pam_rig_master_destroy(m);
	printf("TESTMASTER %s: %d failures\n", fails ? "FAILED" : "OK", fails);
	return fails ? 1 : 0;
}
