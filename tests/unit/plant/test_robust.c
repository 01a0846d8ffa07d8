/* test_robust.c - the plant stays finite everywhere: seeded random runs of
 * the real-time integrator over random valid parameters (every numeric
 * `pamsim params` bound, its ends included), rates of 100 Hz to 10 kHz,
 * random valve modes and proportional u, the damper on and off in either
 * reading (engaged at full speed), load changes and separations at any
 * instant, operator force and leaks. Every step must succeed with a finite
 * state, p > 0 and the contraction within its stops.
 *
 *   test_robust [--runs N] [--seed S] [--run K] [--verbose]
 * prints its seed; a failure names the run, and `--seed S --run K --verbose`
 * replays exactly that run with its parameters and every step. Environment:
 * PAM_ROBUST_RUNS, PAM_ROBUST_SEED (for meson). */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pam_plant.h"

#define DEFAULT_RUNS 10000

/* ---- a seeded generator (splitmix64: small, and the same everywhere) ---- */
static uint64_t g_rng;

static uint64_t next_u64(void)
{
	uint64_t z = (g_rng += 0x9e3779b97f4a7c15ULL);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

static double uniform(void) /* [0, 1) */
{
	return (double)(next_u64() >> 11) * 0x1.0p-53;
}

static double log_uniform(double lo, double hi)
{
	return exp(log(lo) + uniform() * (log(hi) - log(lo)));
}

static bool chance(double p)
{
	return uniform() < p;
}

/* ---- random valid parameters ---- */

/* A value of one bound: an end (or just inside an open end) one time in
 * five, else log-uniform over six decades below the top (uniform where the
 * range does not start near 0). */
static double draw_value(const struct pam_param_info *pi)
{
	const double span = pi->hi - pi->lo;
	const double r = uniform();
	if (r < 0.1)
		return pi->lo_open ? pi->lo + 1e-6 * span : pi->lo;
	if (r < 0.2)
		return pi->hi_open ? pi->hi - 1e-6 * span : pi->hi;
	if (pi->lo > 0.0 && pi->lo > 1e-3 * pi->hi)
		return pi->lo + uniform() * span;
	const double floor = fmax(pi->lo, 1e-6 * pi->hi);
	return chance(0.5) ? log_uniform(floor, pi->hi) : pi->lo + uniform() * span;
}

static void draw_params(struct pam_params *p)
{
	static const char *const inertia[] = {"paper", "printed", "lever"};
	static const char *const damper[] = {"muscle", "arm"};
	static const char *const muscle[] = {"DMSP-10", "DMSP-20", "DMSP-40"};
	struct pam_error err;
	char text[64];

	for (;;) {
		pam_params_table5(p);
		(void)pam_params_set(p, "muscle", muscle[next_u64() % 3], &err);
		(void)pam_params_set(p, "inertia", inertia[next_u64() % 3], &err);
		(void)pam_params_set(p, "damper_velocity", damper[next_u64() % 2], &err);
		struct pam_param_info pi;
		for (size_t i = 0; pam_params_numeric(i, &pi); i++) {
			if (chance(0.5))
				continue; /* half of them keep their Table 5 value */
			snprintf(text, sizeof text, "%.17g", draw_value(&pi));
			(void)pam_params_set(p, pi.name, text, &err); /* an invalid mix is refused */
		}
		if (pam_params_validate(p, &err) == PAM_OK)
			return;
	}
}

/* ---- random inputs ---- */

struct run_setup {
	double rate_hz;
	int periods;
	double load_max_kg; /* loads drawn in [0, this] */
};

static void draw_inputs(const struct pam_params *p, const struct run_setup *rs,
			struct pam_inputs *in, bool first)
{
	if (first || chance(0.05)) {
		const int mode = (int)(next_u64() % PAM_VALVE_MODE_COUNT);
		in->valve = (enum pam_valve_mode)mode;
		in->valve_u = 2.0 * uniform() - 1.0;
		if (chance(0.2))
			in->valve_u = chance(0.5) ? 1.0 : -1.0;
	}
	if (first || chance(0.03))
		in->damper_engaged = chance(0.5);
	if (chance(0.01)) /* a load change or a separation, at any instant */
		in->load_kg = chance(0.5) ? 0.0 : uniform() * rs->load_max_kg;
	if (!(in->load_kg + p->manip.moving_kg > 0.0))
		in->load_kg = fmax(rs->load_max_kg, 1e-3);
	if (chance(0.02)) {
		const double w = (p->manip.moving_kg + in->load_kg) * p->manip.g_m_s2;
		in->operator_force_N = fmin(1e5, w * 2.0) * (2.0 * uniform() - 1.0);
	}
	if (chance(0.01))
		in->leak_area_m2 = chance(0.5) ? 0.0 : log_uniform(1e-9, 1e-2);
}

/* ---- one run ---- */

static bool check_state(const struct pam_plant *pl, const struct pam_params *p, char *why,
			size_t n)
{
	const struct pam_state *s = pam_plant_state(pl);
	const double xmax = p->muscle.max_contraction * p->muscle.L0_m;
	if (!(isfinite(s->x_m) && isfinite(s->v_m_s) && isfinite(s->p_Pa))) {
		snprintf(why, n, "non-finite state (x %g, v %g, p %g)", s->x_m, s->v_m_s, s->p_Pa);
		return false;
	}
	if (!(s->p_Pa > 0.0)) {
		snprintf(why, n, "p = %g Pa <= 0", s->p_Pa);
		return false;
	}
	if (!(s->x_m >= 0.0 && s->x_m <= xmax)) {
		snprintf(why, n, "x = %.17g m outside its stops [0, %g] m", s->x_m, xmax);
		return false;
	}
	return true;
}

struct totals {
	uint64_t periods, internal_steps, implicit_steps, split_steps, runs_stiff;
	double worst_period_s;
};

/* Returns true if every step of run k of seed passed. */
static bool one_run(uint64_t seed, int k, bool verbose, struct totals *tot)
{
	g_rng = seed ^ (0xa0761d6478bd642fULL * (uint64_t)(k + 1));
	struct pam_params p;
	draw_params(&p);
	struct run_setup rs = {.rate_hz = log_uniform(100.0, 10000.0)};
	rs.periods = (int)(log_uniform(0.2, 2.0) * rs.rate_hz);
	if (rs.periods > 2000)
		rs.periods = 2000;
	rs.load_max_kg = chance(0.2) ? 1e4 : fmin(1e4, 4.0 * fmax(p.manip.load_kg, 1.0));
	if (verbose) {
		printf("run %d of seed %" PRIu64 ": %.1f Hz, %d periods, params:\n", k, seed,
		       rs.rate_hz, rs.periods);
		pam_params_write(&p, stdout);
	}
	struct pam_plant *pl = NULL;
	struct pam_error err = {0};
	if (pam_plant_create(&p, NULL, &pl, &err) != PAM_OK) {
		printf("FAIL run %d (seed %" PRIu64 "): create: %s\n", k, seed, err.msg);
		return false;
	}
	struct pam_inputs in;
	pam_inputs_default(&p, &in);
	const double dt = 1.0 / rs.rate_hz;
	bool ok = true;
	for (int i = 0; i < rs.periods && ok; i++) {
		draw_inputs(&p, &rs, &in, i == 0);
		struct timespec a, b;
		clock_gettime(CLOCK_MONOTONIC, &a);
		const int rc = pam_plant_step(pl, &in, dt, &err);
		clock_gettime(CLOCK_MONOTONIC, &b);
		const double cost = (double)(b.tv_sec - a.tv_sec) + 1e-9 * (double)(b.tv_nsec - a.tv_nsec);
		if (cost > tot->worst_period_s)
			tot->worst_period_s = cost;
		char why[320];
		if (rc != PAM_OK) {
			snprintf(why, sizeof why, "step failed: %s", err.msg);
			ok = false;
		} else if (!check_state(pl, &p, why, sizeof why)) {
			ok = false;
		}
		if (verbose) {
			const struct pam_state *s = pam_plant_state(pl);
			printf("  %5d t %.6f valve %d u %+.3f load %g Q %g damper %d leak %g -> x %.9g v "
			       "%.6g p %.6g contact %d\n",
			       i, s->t_s, (int)in.valve, in.valve_u, in.load_kg, in.operator_force_N,
			       in.damper_engaged, in.leak_area_m2, s->x_m, s->v_m_s, s->p_Pa,
			       (int)s->contact);
		}
		if (!ok)
			printf("FAIL run %d (seed %" PRIu64 "), period %d at %.1f Hz: %s\n"
			       "  replay: test_robust --seed %" PRIu64 " --run %d --verbose\n",
			       k, seed, i, rs.rate_hz, why, seed, k);
	}
	struct pam_plant_stats st;
	pam_plant_get_stats(pl, &st);
	tot->periods += st.periods;
	tot->internal_steps += st.internal_steps;
	tot->implicit_steps += st.implicit_steps;
	tot->split_steps += st.split_steps;
	tot->runs_stiff += st.implicit_steps > 0;
	if (verbose)
		pam_plant_print_solver_stats(pl, stdout);
	pam_plant_destroy(pl);
	return ok;
}

int main(int argc, char **argv)
{
	long runs = getenv("PAM_ROBUST_RUNS") ? atol(getenv("PAM_ROBUST_RUNS")) : DEFAULT_RUNS;
	uint64_t seed = getenv("PAM_ROBUST_SEED") ? strtoull(getenv("PAM_ROBUST_SEED"), NULL, 0)
						  : (uint64_t)time(NULL);
	int only = -1;
	bool verbose = false;
	for (int i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
			runs = atol(argv[++i]);
		else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc)
			seed = strtoull(argv[++i], NULL, 0);
		else if (strcmp(argv[i], "--run") == 0 && i + 1 < argc)
			only = atoi(argv[++i]);
		else if (strcmp(argv[i], "--verbose") == 0)
			verbose = true;
		else {
			fprintf(stderr, "usage: test_robust [--runs N] [--seed S] [--run K] [--verbose]\n");
			return 2;
		}
	}
	printf("test_robust: seed %" PRIu64 ", %ld runs (replay with --seed %" PRIu64 ")\n", seed,
	       only >= 0 ? 1L : runs, seed);
	fflush(stdout);
	struct totals tot = {0};
	long failed = 0;
	const clock_t c0 = clock();
	if (only >= 0) {
		failed = !one_run(seed, only, verbose, &tot);
	} else {
		for (long k = 0; k < runs; k++)
			if (!one_run(seed, (int)k, verbose, &tot) && ++failed >= 20)
				break;
	}
	printf("test_robust: %ld failed; %" PRIu64 " periods, %" PRIu64 " internal steps (%" PRIu64
	       " implicit, %" PRIu64 " shortened RK4), %" PRIu64 " runs with implicit steps, "
	       "%.1f s CPU, worst period %.3f ms\n",
	       failed, tot.periods, tot.internal_steps, tot.implicit_steps, tot.split_steps,
	       tot.runs_stiff, (double)(clock() - c0) / CLOCKS_PER_SEC, tot.worst_period_s * 1e3);
	return failed ? 1 : 0;
}
