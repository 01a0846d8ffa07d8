/* bench_plant.c - what one plant period costs (not a test: it asserts
 * nothing, it measures). For each integrator kind, over two scenarios at
 * 1 kHz (Table 5): the lift-lower (damper off) and the damped separation
 * (the damper engaged in every period, the load lost at 3 s): the cost of
 * one 1 ms pam_plant_step() (median, p99, worst, ns), its max error on X_M
 * against a tight-tolerance run (ERKStep adaptive, rtol 1e-10, cross-checked
 * with CVODE BDF at rtol 1e-10), the offline speed as a multiple of real
 * time, and the allocations per 1000 steps; beside a hand-written RK4 (one
 * step per period on the same right-hand side, stops by clamping) measured
 * in the same run as the floor, and the right-hand side alone. Pinned to one
 * core (--cpu N, default the last); --fifo adds SCHED_FIFO 50.
 * Run: meson compile -C build-plant bench-plant  (or build-plant/tests/bench/bench_plant) */
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pam_model.h"
#include "pam_plant.h"

/* ---- allocation counter (interposes libc's malloc family) ---- */
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_realloc(void *p, size_t n);
static volatile int counting;
static volatile long allocations;
void *malloc(size_t n)
{
	if (counting)
		allocations++;
	return __libc_malloc(n);
}
void *calloc(size_t n, size_t s)
{
	if (counting)
		allocations++;
	return __libc_calloc(n, s);
}
void *realloc(void *p, size_t n)
{
	if (counting)
		allocations++;
	return __libc_realloc(p, n);
}

#define PERIODS 6000     /* lift-lower: 6 s at 1 kHz */
#define LIFT_PERIODS 4000 /* the lift: 0-4 s */
#define SEP_PERIODS 4000  /* damped separation: 4 s, the load lost at 3 s */
#define DT 1e-3
#define MAX_REPS 20

static inline long long now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

static int cmp_ll(const void *a, const void *b)
{
	const long long x = *(const long long *)a, y = *(const long long *)b;
	return (x > y) - (x < y);
}

struct stats {
	double median, p99, worst, mean;
};

static struct stats summarize(long long *v, size_t n)
{
	struct stats s;
	double sum = 0;
	qsort(v, n, sizeof *v, cmp_ll);
	for (size_t i = 0; i < n; i++)
		sum += (double)v[i];
	s.median = (double)v[n / 2];
	s.p99 = (double)v[(size_t)(0.99 * (double)(n - 1))];
	s.worst = (double)v[n - 1];
	s.mean = sum / (double)n;
	return s;
}

/* the scenario's inputs at period k */
struct scenario {
	const char *name;
	long periods;
	long err_periods; /* the error is taken over periods [0, err_periods) */
	bool damper;      /* engaged in every period */
	long separation;  /* period of the load loss, or -1 */
	bool damper_on_arm; /* P_D on X_M' (stiff after the separation) */
};

static const struct scenario *g_sc;

static void inputs_at(const struct pam_params *p, long k, struct pam_inputs *in)
{
	pam_inputs_default(p, in);
	if (g_sc->separation < 0) {
		in->valve = k < 4000 ? PAM_VALVE_FILL : PAM_VALVE_EXHAUST;
	} else {
		in->valve = PAM_VALVE_FILL;
		if (k >= g_sc->separation)
			in->load_kg = 0.0;
	}
	in->damper_engaged = g_sc->damper;
}

/* X_M trace of one lift-lower run with a SUNDIALS setup; timings optional. */
static int run_plant(const struct pam_params *p, int kind, double rtol,
		     double *X, long long *ns, long *allocs, double *wall_s)
{
	struct pam_integrator_cfg cfg;
	struct pam_plant *pl = NULL;
	struct pam_error err = {0};
	struct pam_inputs in;

	pam_integrator_cfg_default(&cfg);
	cfg.kind = (enum pam_integrator_kind)kind;
	cfg.rtol = rtol;
	if (pam_plant_create(p, &cfg, &pl, &err) != PAM_OK) {
		fprintf(stderr, "bench: %s\n", err.msg);
		return -1;
	}
	allocations = 0;
	const long long t0 = now_ns();
	counting = 1;
	for (long k = 0; k < g_sc->periods; k++) {
		X[k] = p->manip.K * pam_plant_state(pl)->x_m;
		inputs_at(p, k, &in);
		const long long a = ns ? now_ns() : 0;
		const int rc = pam_plant_step(pl, &in, DT, &err);
		if (ns)
			ns[k] = now_ns() - a;
		if (rc != PAM_OK) {
			counting = 0;
			fprintf(stderr, "bench: step %ld: %s\n", k, err.msg);
			pam_plant_destroy(pl);
			return -1;
		}
	}
	counting = 0;
	if (wall_s)
		*wall_s = (double)(now_ns() - t0) * 1e-9;
	if (allocs)
		*allocs = allocations;
	pam_plant_destroy(pl);
	return 0;
}

/* The floor: classic RK4, one 1 ms step per period on pam_rhs. The stops are
 * handled the simple way: the contact mode is checked at the period end
 * (lift-off, landing, clamping), not located inside the period. */
static void rk4_step(const struct pam_model *m, const struct pam_inputs *in,
		     enum pam_contact *c, double y[3], double h)
{
	double k1[3], k2[3], k3[3], k4[3], t[3];
	pam_rhs(m, in, *c, y, k1);
	for (int i = 0; i < 3; i++)
		t[i] = y[i] + 0.5 * h * k1[i];
	pam_rhs(m, in, *c, t, k2);
	for (int i = 0; i < 3; i++)
		t[i] = y[i] + 0.5 * h * k2[i];
	pam_rhs(m, in, *c, t, k3);
	for (int i = 0; i < 3; i++)
		t[i] = y[i] + h * k3[i];
	pam_rhs(m, in, *c, t, k4);
	for (int i = 0; i < 3; i++)
		y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
	if (*c == PAM_CONTACT_LOWER) {
		if (pam_rest_force(m, in, 0.0, y[2]) > 0.0)
			*c = PAM_CONTACT_NONE;
	} else if (*c == PAM_CONTACT_UPPER) {
		if (pam_rest_force(m, in, m->x_max_m, y[2]) < 0.0)
			*c = PAM_CONTACT_NONE;
	} else if (y[0] <= 0.0 && y[1] <= 0.0) {
		y[0] = y[1] = 0.0;
		*c = PAM_CONTACT_LOWER;
	} else if (y[0] >= m->x_max_m && y[1] >= 0.0) {
		y[0] = m->x_max_m, y[1] = 0.0;
		*c = PAM_CONTACT_UPPER;
	}
}

static void run_rk4(const struct pam_params *p, double *X, long long *ns, double *wall_s)
{
	static struct pam_model m; /* static: the optimizer cannot drop the work */
	struct pam_inputs in;
	double y[3] = {0.0, 0.0, p->pneu.p_atm_Pa};
	enum pam_contact c = PAM_CONTACT_LOWER;

	pam_model_init(&m, p);
	const long long t0 = now_ns();
	for (long k = 0; k < g_sc->periods; k++) {
		X[k] = p->manip.K * y[0];
		inputs_at(p, k, &in);
		const long long a = ns ? now_ns() : 0;
		rk4_step(&m, &in, &c, y, DT);
		if (ns)
			ns[k] = now_ns() - a;
	}
	if (wall_s)
		*wall_s = (double)(now_ns() - t0) * 1e-9;
}

static double max_err(const double *a, const double *b, long n)
{
	double e = 0.0;
	for (long k = 0; k < n; k++)
		e = fmax(e, fabs(a[k] - b[k]));
	return e;
}

static void pin(int cpu, bool fifo)
{
	cpu_set_t set;
	CPU_ZERO(&set);
	CPU_SET(cpu, &set);
	if (sched_setaffinity(0, sizeof set, &set) != 0)
		fprintf(stderr, "bench: sched_setaffinity(%d): %s (unpinned)\n", cpu, strerror(errno));
	if (fifo) {
		struct sched_param sp = {.sched_priority = 50};
		if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
			fprintf(stderr, "bench: SCHED_FIFO: %s\n", strerror(errno));
	}
}

int main(int argc, char **argv)
{
	int cpu = (int)sysconf(_SC_NPROCESSORS_ONLN) - 1;
	bool fifo = false;
	int reps = 10;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--fifo") == 0)
			fifo = true;
		else if (strcmp(argv[i], "--cpu") == 0 && i + 1 < argc)
			cpu = atoi(argv[++i]);
		else if (strcmp(argv[i], "--reps") == 0 && i + 1 < argc)
			reps = atoi(argv[++i]);
		else {
			fprintf(stderr, "usage: bench_plant [--cpu N] [--fifo] [--reps N]\n");
			return 2;
		}
	}
	if (reps < 1)
		reps = 1;
	if (reps > MAX_REPS)
		reps = MAX_REPS;
	pin(cpu, fifo);

	struct pam_params p;
	pam_params_table5(&p);
	static double ref[PERIODS], bdf[PERIODS], X[PERIODS];
	static long long one[PERIODS];

	/* clock overhead, subtracted from nothing, printed for scale */
	long long ov[1000];
	for (int i = 0; i < 1000; i++) {
		const long long a = now_ns();
		ov[i] = now_ns() - a;
	}
	const struct stats clk = summarize(ov, 1000);

	/* right-hand side alone */
	struct pam_model m;
	struct pam_inputs in;
	pam_model_init(&m, &p);
	pam_inputs_default(&p, &in);
	in.valve = PAM_VALVE_FILL;
	volatile double sink = 0;
	double y[3] = {0.1, 0.5, 5e5}, yd[3];
	const long nrhs = 2000000;
	long long a = now_ns();
	for (long i = 0; i < nrhs; i++) {
		y[0] = 0.1 + 1e-9 * (double)(i & 1023);
		pam_rhs(&m, &in, PAM_CONTACT_NONE, y, yd);
		sink += yd[1];
	}
	const double rhs_ns = (double)(now_ns() - a) / (double)nrhs;
	(void)sink;

	printf("bench_plant: one 1 ms plant period at 1 kHz (Table 5), %d x the scenario's "
	       "periods per setup, CPU %d%s\n",
	       reps, cpu, fifo ? ", SCHED_FIFO 50" : "");
	printf("right-hand side: %.0f ns per evaluation; clock_gettime overhead %.0f ns "
	       "(included below)\n",
	       rhs_ns, clk.median);

	static const struct scenario scenarios[] = {
		{"lift-lower (fill 0-4 s, exhaust 4-6 s), damper off", PERIODS, LIFT_PERIODS, false, -1,
		 false},
		{"damped separation (damper engaged in every period, load lost at 3 s)", SEP_PERIODS,
		 SEP_PERIODS, true, 3000, false},
		{"the same with the damper on X_M' (stiff: 2 k1 K^2 |x'| / m_M ~ 8000 1/s after 3 s)",
		 SEP_PERIODS, SEP_PERIODS, true, 3000, true},
	};
	struct setup {
		const char *name;
		int kind; /* -1: hand RK4 */
		double rtol;
	} setups[] = {
		{"hand RK4, 1 step/period (floor)", -1, 0},
		{"real-time kind (default)", PAM_INTEG_RT, 1e-6},
		{"ERKStep classic RK4 table, fixed 1 ms", PAM_INTEG_ERK_RK4, 1e-6},
		{"ERKStep DP 5(4), fixed 1 ms", PAM_INTEG_ERK_DP, 1e-6},
		{"ERKStep DP 5(4), adaptive rtol 1e-6", PAM_INTEG_ERK_ADAPTIVE, 1e-6},
		{"CVODE BDF, rtol 1e-6", PAM_INTEG_CVODE_BDF, 1e-6},
		{"CVODE Adams, rtol 1e-6", PAM_INTEG_CVODE_ADAMS, 1e-6},
	};
	const int nsetups = (int)(sizeof setups / sizeof setups[0]);
	enum { MAX_SETUPS = 8 };
	static long long samples[MAX_SETUPS][PERIODS * MAX_REPS];

	for (unsigned sc = 0; sc < sizeof scenarios / sizeof scenarios[0]; sc++) {
		g_sc = &scenarios[sc];
		const long n = g_sc->periods;
		pam_params_table5(&p);
		p.manip.damper_velocity =
			g_sc->damper_on_arm ? PAM_DAMPER_ON_ARM : PAM_DAMPER_ON_MUSCLE;
		double err[MAX_SETUPS] = {0}, wall_best[MAX_SETUPS];
		long allocs[MAX_SETUPS] = {0};

		/* the reference and its cross-check */
		if (run_plant(&p, PAM_INTEG_ERK_ADAPTIVE, 1e-10, ref, NULL, NULL, NULL) ||
		    run_plant(&p, PAM_INTEG_CVODE_BDF, 1e-10, bdf, NULL, NULL, NULL))
			return 1;
		printf("\n== %s\nreference: ERKStep DP adaptive rtol 1e-10; CVODE BDF rtol 1e-10 "
		       "differs from it by %.2g m on X_M\n\n",
		       g_sc->name, max_err(bdf, ref, g_sc->err_periods));

		/* round robin over the setups, so that a disturbance of the machine
		 * hits them all alike and the ratios to the floor stay meaningful */
		for (int s = 0; s < nsetups; s++)
			wall_best[s] = INFINITY;
		for (int r = 0; r < reps; r++) {
			for (int s = 0; s < nsetups; s++) {
				double wall = 0;
				long al = 0;
				if (setups[s].kind < 0) {
					run_rk4(&p, X, one, NULL);
				} else if (run_plant(&p, setups[s].kind, setups[s].rtol, X, one, &al,
						     NULL) != 0) {
					if (setups[s].kind == PAM_INTEG_RT)
						return 1;
					continue; /* an explicit fixed step may diverge here */
				}
				memcpy(samples[s] + (size_t)r * (size_t)n, one, (size_t)n * sizeof one[0]);
				err[s] = max_err(X, ref, g_sc->err_periods);
				allocs[s] = al;
				/* untimed run for the offline speed (no clock reads per step) */
				if (setups[s].kind < 0)
					run_rk4(&p, X, NULL, &wall);
				else
					run_plant(&p, setups[s].kind, setups[s].rtol, X, NULL, NULL, &wall);
				wall_best[s] = fmin(wall_best[s], wall);
			}
		}
		struct stats floor_st = summarize(samples[0], (size_t)reps * (size_t)n);
		printf("%-38s %9s %9s %10s %9s %9s %12s %10s %11s\n", "setup", "median", "p99",
		       "worst", "x floor", "p99 x fl", "max err [m]", "x realtime", "allocs/1k");
		for (int s = 0; s < nsetups; s++) {
			const struct stats st = summarize(samples[s], (size_t)reps * (size_t)n);
			printf("%-38s %6.0f ns %6.0f ns %7.0f ns %8.2fx %8.2fx %12.2e %9.0fx %11.1f\n",
			       setups[s].name, st.median, st.p99, st.worst, st.median / floor_st.median,
			       st.p99 / floor_st.p99, err[s], ((double)n * DT) / wall_best[s],
			       setups[s].kind < 0 ? 0.0 : 1000.0 * (double)allocs[s] / (double)n);
		}
	}
	printf("\nmax err: max |X_M - X_M,ref| (lift-lower: over the lift, 0-4 s; separation: "
	       "0-4 s), 1 kHz samples. "
	       "x floor: median / median of the hand RK4.\n"
	       "x realtime: simulated 6 s / wall time of an untimed run. allocs/1k: malloc "
	       "calls per 1000 steps after create.\n");
	return 0;
}
