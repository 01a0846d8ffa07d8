/* test_soak_loop.c - the soak without DDS and without a wall clock: the soak
 * controller's program (soak_program.c) closed around one period of pamhild
 * (hil_core.c, sim mode, 1 kHz, the safety layer as pamhild configures it),
 * one period of latency each way, and controller stalls longer than the
 * watchdog at seeded random instants, the way a loaded machine starves the
 * controller in `pamhil-soak --stress 2`. Every trip must be one the soak
 * expects (its fault scripts open a window for their cause) or the
 * watchdog's during a stall: a trip of any other cause is a false trip.
 *
 * What this reproduces (docs/realtime.md, "the false separation trip"): a
 * stall during the position-bias script trips the watchdog, the script is
 * abandoned before its FAULT_CLEAR, and the bias (4 mm of x) stays on. The
 * next time the arm rests on the lower stop, the biased sensor reads
 * x = 4 mm, outside the separation monitor's 2 mm stop margin, and the
 * balance without the stop's reaction force reads a load of -10 kg.
 *
 * SOAK_LOOP_SEED=N replays a seed (it is printed); SOAK_LOOP_SECONDS the
 * plant time (default 600 s, about 1.5 s of CPU).
 */
#include <inttypes.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "hil_core.h"
#include "soak_program.h"

#define RATE_HZ 1000.0
#define PERIOD_NS 1000000LL
#define WATCHDOG_S 0.1
#define STALL_MIN_S 0.12   /* longer than the watchdog: it trips */
#define STALL_MAX_S 0.30
#define STALL_EVERY_MIN_S 2.0
#define STALL_EVERY_MAX_S 12.0
#define MAX_WINDOWS 64
#define MAX_LISTED 8

struct window {
	int32_t cause;
	int64_t from_ns, until_ns;
};

struct false_trip {
	int64_t t_ns;
	int32_t cause;
	double t_sim_s, arm_x_m, arm_v_m_s;
	uint32_t faults;
	const char *step;
};

struct loop {
	struct hil_core core;
	struct soak_program prog;
	pamhil_PlantState st;       /* the newest state the controller has seen */
	bool have_state;
	uint64_t rng;
	/* what the controller sent in the last period: the server takes it in the next */
	bool valve_new, fault_new, safety_reset, plant_reset;
	struct hil_valve_cmd valve;
	struct hil_fault fault;
	uint64_t seq;
	/* controller stalls */
	int64_t stall_from_ns, stall_until_ns, next_stall_ns;
	uint64_t stalls;
	/* trips and their classes */
	struct window win[MAX_WINDOWS];
	unsigned n_win;
	int prev_state;
	uint64_t trips, expected, during_stall, unexpected;
	struct false_trip listed[MAX_LISTED];
	const char *step;
};

static uint64_t next_random(uint64_t *s)
{
	uint64_t x = *s;
	x ^= x >> 12;
	x ^= x << 25;
	x ^= x >> 27;
	*s = x;
	return x * 0x2545F4914F6CDD1DULL;
}

static double uniform(uint64_t *s, double lo, double hi)
{
	return lo + (hi - lo) * (double)(next_random(s) >> 11) * 0x1.0p-53;
}

static int64_t seconds_ns(double s)
{
	return (int64_t)llround(s * 1e9);
}

static void loop_init(struct loop *l, uint64_t seed)
{
	struct pam_params p;
	struct pam_error err;
	memset(l, 0, sizeof *l);
	pam_params_table5(&p);
	struct hil_core_config cc = {.period_s = 1.0 / RATE_HZ, .mode = HIL_MODE_SIM,
				     .safety_enabled = true, .shutdown_valve_mode = PAM_VALVE_HOLD};
	hil_core_safety_defaults(&cc.safety, &p, cc.period_s);
	cc.safety.watchdog_timeout_s = WATCHDOG_S;
	assert_int_equal(hil_core_init(&l->core, &cc, &p, &err), PAM_OK);

	struct soak_program_config pc;
	soak_program_config_default(&pc);
	pc.watchdog_timeout_s = WATCHDOG_S;
	pc.fault_every_s = 0.0; /* a fault script in every cycle */
	pc.seed = seed;
	soak_program_init(&l->prog, &pc, 0.0);
	l->rng = seed != 0 ? seed : 1;
	l->next_stall_ns = seconds_ns(uniform(&l->rng, STALL_EVERY_MIN_S, STALL_EVERY_MAX_S));
	l->stall_from_ns = l->stall_until_ns = -1;
	l->step = "start";
}

static void publish(struct loop *l, const struct hil_sample *s, int64_t now_ns)
{
	pamhil_PlantState *st = &l->st;
	st->rig_id = 1;
	st->seq = s->period;
	st->t_sim_s = s->t_s;
	st->t_mono_ns = now_ns;
	st->x_m = s->x_m;
	st->v_m_s = s->v_m_s;
	st->arm_position_m = s->arm_position_m;
	st->arm_velocity_m_s = s->arm_velocity_m_s;
	st->arm_accel_m_s2 = s->arm_accel_m_s2;
	st->load_kg = s->load_kg;
	st->valve_mode = s->valve_mode;
	st->damper_engaged = s->damper_engaged;
	st->safety_state = s->safety_state;
	st->safety_cause = s->safety_cause;
	st->last_valve_seq = s->last_valve_seq;
	st->faults = s->faults;
	l->have_state = true;
}

static bool stalled(const struct loop *l, int64_t now_ns)
{
	return now_ns >= l->stall_from_ns && now_ns < l->stall_until_ns;
}

/* A trip is expected when a window of its cause is open, or when it is the
 * watchdog's during a stall (or within the watchdog time after one). */
static void classify_trip(struct loop *l, const struct hil_sample *s, int64_t now_ns)
{
	l->trips++;
	for (unsigned i = 0; i < l->n_win; i++) {
		struct window *w = &l->win[i];
		if (w->cause == s->safety_cause && now_ns >= w->from_ns && now_ns <= w->until_ns) {
			w->cause = -1; /* used */
			l->expected++;
			return;
		}
	}
	if (s->safety_cause == PAM_CAUSE_WATCHDOG && l->stall_from_ns >= 0 &&
	    now_ns >= l->stall_from_ns && now_ns <= l->stall_until_ns + seconds_ns(WATCHDOG_S)) {
		l->during_stall++;
		return;
	}
	if (l->unexpected < MAX_LISTED)
		l->listed[l->unexpected] = (struct false_trip){
			.t_ns = now_ns, .cause = s->safety_cause, .t_sim_s = s->t_s,
			.arm_x_m = s->arm_position_m, .arm_v_m_s = s->arm_velocity_m_s,
			.faults = s->faults, .step = l->step};
	l->unexpected++;
}

static void controller_tick(struct loop *l, int64_t now_ns)
{
	struct soak_request rq;
	soak_program_tick(&l->prog, (double)now_ns * 1e-9, l->have_state ? &l->st : NULL, &rq);
	if (rq.note != NULL)
		l->step = rq.note;
	if (rq.expect_cause >= 0 && l->n_win < MAX_WINDOWS)
		l->win[l->n_win++] = (struct window){.cause = rq.expect_cause, .from_ns = now_ns,
						     .until_ns = now_ns + seconds_ns(rq.expect_window_s)};
	if (rq.fault >= 0) {
		l->fault = (struct hil_fault){.seq = ++l->seq, .kind = rq.fault, .at_time_s = -1.0,
					      .value = rq.fault_value, .channel = rq.fault_channel};
		l->fault_new = true;
	}
	if (rq.server_cmd == pamhil_SERVER_SAFETY_RESET)
		l->safety_reset = true;
	else if (rq.server_cmd == pamhil_SERVER_PLANT_RESET)
		l->plant_reset = true;
	if (rq.send) {
		l->valve = (struct hil_valve_cmd){.seq = ++l->seq, .source_time_ns = now_ns,
						  .mode = rq.mode, .u = rq.u};
		l->valve_new = true;
	}
}

static void loop_period(struct loop *l, int64_t now_ns)
{
	struct hil_period_in in = {.now_ns = now_ns};
	struct hil_period_out out;
	if (l->valve_new)
		in.valve = &l->valve;
	if (l->fault_new) {
		in.faults = &l->fault;
		in.n_faults = 1;
	}
	in.safety_reset = l->safety_reset;
	in.plant_reset = l->plant_reset;
	l->valve_new = l->fault_new = l->safety_reset = l->plant_reset = false;
	assert_int_equal(hil_core_period(&l->core, &in, &out), PAM_OK);

	if (out.sample.safety_state == PAM_SAFETY_TRIPPED && l->prev_state != PAM_SAFETY_TRIPPED)
		classify_trip(l, &out.sample, now_ns);
	l->prev_state = out.sample.safety_state;
	publish(l, &out.sample, now_ns);

	if (now_ns >= l->next_stall_ns) {
		l->stall_from_ns = now_ns;
		l->stall_until_ns = now_ns + seconds_ns(uniform(&l->rng, STALL_MIN_S, STALL_MAX_S));
		l->next_stall_ns = l->stall_until_ns +
				   seconds_ns(uniform(&l->rng, STALL_EVERY_MIN_S, STALL_EVERY_MAX_S));
		l->stalls++;
	}
	if (!stalled(l, now_ns))
		controller_tick(l, now_ns);
}

static uint64_t env_u64(const char *name, uint64_t dflt)
{
	const char *v = getenv(name);
	return v != NULL && *v != '\0' ? strtoull(v, NULL, 0) : dflt;
}

static void test_no_false_trip_with_stalls(void **state)
{
	(void)state;
	static struct loop l;
	uint64_t seed = env_u64("SOAK_LOOP_SEED", 20261214);
	uint64_t seconds = env_u64("SOAK_LOOP_SECONDS", 600);
	loop_init(&l, seed);
	uint64_t periods = (uint64_t)(seconds * RATE_HZ);
	for (uint64_t k = 0; k < periods; k++)
		loop_period(&l, (int64_t)k * PERIOD_NS);
	printf("soak loop: seed %" PRIu64 ", %" PRIu64 " s, %" PRIu64 " stalls, %u cycles, %" PRIu64
	       " faults injected; trips %" PRIu64 ": %" PRIu64 " expected, %" PRIu64
	       " watchdog in a stall, %" PRIu64 " false\n",
	       seed, seconds, l.stalls, l.prog.cycles, l.prog.faults_injected, l.trips, l.expected,
	       l.during_stall, l.unexpected);
	for (unsigned i = 0; i < l.unexpected && i < MAX_LISTED; i++) {
		const struct false_trip *f = &l.listed[i];
		printf("  false trip at %.3f s (plant %.3f s): %s, arm x %.4f m v %.4f m/s, faults 0x%x,"
		       " step '%s'\n",
		       (double)f->t_ns * 1e-9, f->t_sim_s, pam_trip_cause_name((enum pam_trip_cause)f->cause),
		       f->arm_x_m, f->arm_v_m_s, f->faults, f->step);
	}
	/* the run must have exercised what it is about */
	assert_true(l.stalls >= seconds / 10);
	assert_true(l.prog.faults_injected >= seconds / 30);
	assert_true(l.expected >= 2);
	assert_int_equal(l.unexpected, 0);
	hil_core_fini(&l.core);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_false_trip_with_stalls),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
