/* client_pid.c - a lockstep PID controller written only against the
 * installed <pamhil/client.h>, as a user outside this repository writes
 * one, and built as that user does (tests/client/installed.py):
 *     cc client_pid.c $(pkg-config --cflags --libs pamhil-client) -lm
 * One command a period at the server's rate: the ValveCommand and a one-
 * period step (pamhil_client_step_with), or with --loop listener the same
 * law run on the DDS receive thread (pamhil_client_run_lockstep). One JSON
 * line: the real-time factor, the step round trip p50 / p99, where the arm
 * ended. Exit 0 when the arm settled at the set point without a trip.
 *
 *   client_pid [--domain N] [--rig-id N] [--periods N] [--setpoint M] [--loop step|listener]
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <pamhil/client.h>

#define KP 20.0
#define KI 4.0
#define KD 1.0
#define SETTLED_M 0.02
#define MAX_PERIODS 1000000

struct pid_run {
	double setpoint_m, integral, dt_s;
	unsigned long periods, done;
	double *step_us;     /* one round trip per step */
	struct timespec last;
	bool tripped;
	struct pamhil_state final;
};

static double now_s(const struct timespec *t)
{
	return (double)t->tv_sec + (double)t->tv_nsec * 1e-9;
}

static double pid(struct pid_run *r, const struct pamhil_state *s)
{
	double e = r->setpoint_m - s->arm_position_m;
	double u = KP * e + KI * r->integral - KD * s->arm_velocity_m_s;
	if (u > 1.0)
		u = 1.0;
	else if (u < -1.0)
		u = -1.0;
	else
		r->integral += e * r->dt_s; /* no windup while saturated */
	return u;
}

/* a state in: the round trip of step `done` (1, 2, ...; 0: the HOLD step before them) */
static void note(struct pid_run *r, const struct pamhil_state *s)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	if (r->done > 0)
		r->step_us[r->done - 1] = (now_s(&t) - now_s(&r->last)) * 1e6;
	r->last = t;
	r->tripped |= s->safety_state != PAMHIL_SAFETY_NORMAL;
	r->final = *s;
}

/* --loop listener: called on the receive thread with every step's state
 * (the first: after run_lockstep's HOLD step, as the step loop's) */
static int control(void *ctx, const struct pamhil_state *s, const struct pamhil_reference *ref, int32_t *mode,
		   double *u, uint32_t *periods)
{
	(void)ref;
	struct pid_run *r = ctx;
	note(r, s);
	if (r->done == r->periods)
		return 1;
	r->done++;
	*mode = PAMHIL_VALVE_PROPORTIONAL;
	*u = pid(r, s);
	*periods = 1;
	return 0;
}

static int cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static int fail(struct pamhil_client *c, const char *what)
{
	fprintf(stderr, "client_pid: %s: %s\n", what, pamhil_client_error(c));
	pamhil_client_close(c);
	return 1;
}

int main(int argc, char **argv)
{
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	struct pid_run r = {.setpoint_m = 0.8, .periods = 3000};
	bool listener = false;
	for (int i = 1; i + 1 < argc; i += 2) {
		const char *a = argv[i], *v = argv[i + 1];
		if (!strcmp(a, "--domain"))
			o.domain = (uint32_t)strtoul(v, NULL, 0);
		else if (!strcmp(a, "--rig-id"))
			o.rig_id = (uint32_t)strtoul(v, NULL, 0);
		else if (!strcmp(a, "--periods"))
			r.periods = strtoul(v, NULL, 0);
		else if (!strcmp(a, "--setpoint"))
			r.setpoint_m = strtod(v, NULL);
		else if (!strcmp(a, "--loop"))
			listener = !strcmp(v, "listener");
		else {
			fprintf(stderr, "client_pid: unknown option %s\n", a);
			return 2;
		}
	}
	if (r.periods < 1 || r.periods > MAX_PERIODS) {
		fprintf(stderr, "client_pid: --periods must be in [1, %d]\n", MAX_PERIODS);
		return 2;
	}
	r.step_us = calloc(r.periods, sizeof *r.step_us);
	char err[256];
	struct pamhil_client *c = pamhil_client_open(&o, err, sizeof err);
	if (c == NULL) {
		fprintf(stderr, "client_pid: %s\n", err);
		return 1;
	}
	struct pamhil_status st;
	if (pamhil_client_wait_server(c, 10.0, &st) != 0)
		return fail(c, "no server");
	if (st.mode != PAMHIL_MODE_LOCKSTEP) {
		fprintf(stderr, "client_pid: the server is in mode %d, not lockstep\n", (int)st.mode);
		pamhil_client_close(c);
		return 2;
	}
	r.dt_s = 1.0 / st.rate_hz;
	if (pamhil_client_reset_plant(c) != 0)
		return fail(c, "plant reset");

	struct pamhil_state s;
	if (listener) {
		if (pamhil_client_run_lockstep(c, 1, control, &r) != 0)
			return fail(c, "run_lockstep");
	} else {
		if (pamhil_client_step_with(c, PAMHIL_VALVE_HOLD, 0.0, 1, &s, NULL) != 0)
			return fail(c, "first step");
		note(&r, &s);
		while (r.done < r.periods) {
			double u = pid(&r, &s);
			r.done++;
			if (pamhil_client_step_with(c, PAMHIL_VALVE_PROPORTIONAL, u, 1, &s, NULL) != 0)
				return fail(c, "step");
			note(&r, &s);
		}
	}
	/* the loop's time: its steps' round trips, the control law's time within them */
	double wall_s = 0.0;
	for (unsigned long i = 0; i < r.periods; i++)
		wall_s += r.step_us[i] * 1e-6;
	unsigned long n = r.periods - 1; /* the first PID step also confirms the valve writer: not timed */
	qsort(r.step_us + 1, n, sizeof *r.step_us, cmp);
	double plant_s = (double)r.periods * r.dt_s;
	bool settled = fabs(r.final.arm_position_m - r.setpoint_m) <= SETTLED_M;
	printf("{\"version\": \"%s\", \"loop\": \"%s\", \"periods\": %lu, \"rate_hz\": %g, \"wall_s\": %.6f, "
	       "\"plant_s\": %.6f, \"rtf\": %.3f, \"step_p50_us\": %.2f, \"step_p99_us\": %.2f, "
	       "\"final_arm_position_m\": %.9f, \"setpoint_m\": %g, \"settled\": %s, \"tripped\": %s}\n",
	       pamhil_client_version(), listener ? "listener" : "step", r.periods, st.rate_hz, wall_s, plant_s,
	       plant_s / wall_s, r.step_us[1 + n / 2], r.step_us[1 + (size_t)(n * 0.99)],
	       r.final.arm_position_m, r.setpoint_m, settled ? "true" : "false", r.tripped ? "true" : "false");
	pamhil_client_close(c);
	free(r.step_us);
	return settled && !r.tripped ? 0 : 1;
}
