/* test_soak_program.c - the soak controller's schedule and trip recovery
 * (soak_program.c) driven with synthetic plant states at 1 kHz: the cycle's
 * steps and set points, each fault script, expected vs unexpected trips,
 * missed expectations and the reset / plant-reset sequence.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "soak_program.h"

#define DT 0.001

struct sim {
	struct soak_program p;
	pamhil_PlantState st;
	double now;
	/* what the program asked for, counted over a run */
	unsigned sends, pauses, safety_resets, plant_resets, faults[pamhil_FAULT_KIND_COUNT];
	unsigned expects[pamhil_CAUSE_COUNT], trips, trips_expected, recovered;
	int32_t last_mode;
	double u_min, u_max;
	double first_pause_s, last_pause_s;
};

/* a program that goes straight to its fault slots: no lift-lower, the given
 * faults (0: the default rotation) every cycle, set points held hold_s */
static void fault_slot_config(struct soak_program_config *cfg, unsigned faults, double hold_s)
{
	soak_program_config_default(cfg);
	if (faults != 0)
		cfg->faults = faults;
	cfg->fault_every_s = 0.0;
	cfg->lift_lower = false;
	cfg->setpoint_hold_s = hold_s;
}

static void sim_init(struct sim *s, const struct soak_program_config *cfg)
{
	memset(s, 0, sizeof *s);
	s->now = 100.0;
	s->first_pause_s = -1.0;
	s->u_min = 1e9;
	s->u_max = -1e9;
	s->st.rig_id = 1;
	soak_program_init(&s->p, cfg, s->now);
}

/* one period: the plant state advances, the program ticks */
static void sim_tick(struct sim *s, struct soak_request *out)
{
	struct soak_request rq;
	s->now += DT;
	s->st.seq++;
	s->st.t_sim_s += DT;
	soak_program_tick(&s->p, s->now, &s->st, &rq);
	if (rq.send) {
		s->sends++;
		s->last_mode = rq.mode;
		if (rq.mode == pamhil_VALVE_PROPORTIONAL) {
			s->u_min = fmin(s->u_min, rq.u);
			s->u_max = fmax(s->u_max, rq.u);
		}
	} else {
		s->pauses++;
		if (s->first_pause_s < 0.0)
			s->first_pause_s = s->now;
		s->last_pause_s = s->now;
	}
	if (rq.server_cmd == pamhil_SERVER_SAFETY_RESET)
		s->safety_resets++;
	if (rq.server_cmd == pamhil_SERVER_PLANT_RESET) {
		s->plant_resets++;
		s->st.t_sim_s = 0.0; /* the server resets the plant (and safety) */
		s->st.safety_state = pamhil_SAFETY_NORMAL;
		s->st.safety_cause = pamhil_CAUSE_NONE;
		s->st.faults = 0; /* and clears every fault */
	}
	if (rq.fault >= 0)
		s->faults[rq.fault]++;
	if (rq.expect_cause >= 0)
		s->expects[rq.expect_cause]++;
	if (rq.trip_cause >= 0) {
		s->trips++;
		s->trips_expected += rq.trip_expected;
	}
	s->recovered += rq.recovered;
	if (out != NULL)
		*out = rq;
}

static void sim_run(struct sim *s, double seconds)
{
	for (double t = 0.0; t < seconds; t += DT)
		sim_tick(s, NULL);
}

static void trip(struct sim *s, int32_t cause)
{
	s->st.safety_state = pamhil_SAFETY_TRIPPED;
	s->st.safety_cause = cause;
}

static void test_setpoints_in_range_and_seeded(void **state)
{
	(void)state;
	uint64_t a = 42, b = 42, c = 43;
	bool differ = false;
	for (int i = 0; i < 10000; i++) {
		double x = soak_random_setpoint(&a), y = soak_random_setpoint(&b), z = soak_random_setpoint(&c);
		assert_true(x >= SOAK_SETPOINT_MIN_M && x <= SOAK_SETPOINT_MAX_M);
		assert_true(x == y);
		differ |= x != z;
	}
	assert_true(differ);
}

static void test_cycle_without_faults(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	soak_program_config_default(&cfg);
	cfg.faults = 0;
	static struct sim s;
	sim_init(&s, &cfg);
	/* the cycle: FILL 4 s, EXHAUST 3 s, 5 set points of 2 s */
	assert_int_equal(s.p.n_steps, 2 + SOAK_SETPOINTS_PER_CYCLE);
	assert_int_equal(s.p.steps[0].kind, SOAK_STEP_VALVE);
	assert_int_equal(s.p.steps[0].mode, pamhil_VALVE_FILL);
	assert_int_equal(s.p.steps[1].mode, pamhil_VALVE_EXHAUST);
	for (unsigned i = 2; i < s.p.n_steps; i++) {
		assert_int_equal(s.p.steps[i].kind, SOAK_STEP_SETPOINT);
		assert_true(s.p.steps[i].x_m >= SOAK_SETPOINT_MIN_M && s.p.steps[i].x_m <= SOAK_SETPOINT_MAX_M);
	}
	struct soak_request rq;
	sim_tick(&s, &rq);
	assert_int_equal(rq.mode, pamhil_VALVE_FILL);
	sim_run(&s, 3.99);
	assert_int_equal(s.last_mode, pamhil_VALVE_FILL);
	sim_run(&s, 0.02);
	assert_int_equal(s.last_mode, pamhil_VALVE_EXHAUST);
	sim_run(&s, 3.5); /* into the set points: PID on the proportional valve */
	assert_int_equal(s.last_mode, pamhil_VALVE_PROPORTIONAL);
	s.st.arm_position_m = 0.0; /* below every set point: the PID fills */
	sim_tick(&s, &rq);
	assert_true(rq.u > 0.0 && rq.u <= 1.0);
	sim_run(&s, 30.0);
	assert_int_equal(s.p.cycles, 2);        /* 17 s a cycle */
	assert_int_equal(s.pauses, 0);          /* a command every tick */
	assert_int_equal(s.trips, 0);
	assert_int_equal(s.p.faults_injected, 0);
	assert_true(s.u_min >= -1.0 && s.u_max <= 1.0);
}

static void test_separation_expected_reset_then_plant_reset(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	fault_slot_config(&cfg, SOAK_FAULT_SEPARATION, 0.5);
	static struct sim s;
	sim_init(&s, &cfg);
	/* 5 x 0.5 s set points, then the approach (1.5 s): the fault by 4.1 s */
	struct soak_request rq = {.fault = -1};
	for (int i = 0; i < 4100 && rq.fault < 0; i++)
		sim_tick(&s, &rq);
	assert_int_equal(rq.fault, pamhil_FAULT_LOAD_SEPARATION);
	assert_int_equal(s.expects[pamhil_CAUSE_LOAD_SEPARATION], 1); /* opened before the fault goes out */
	/* the server trips one period later; the arm shoots up, then rests */
	trip(&s, pamhil_CAUSE_LOAD_SEPARATION);
	s.st.arm_velocity_m_s = 3.5;
	sim_tick(&s, &rq);
	assert_int_equal(rq.trip_cause, pamhil_CAUSE_LOAD_SEPARATION);
	assert_true(rq.trip_expected);
	assert_int_equal(rq.mode, pamhil_VALVE_HOLD);
	sim_run(&s, 1.0);
	assert_int_equal(s.safety_resets, 0); /* not at rest yet */
	s.st.arm_velocity_m_s = 0.0;
	sim_run(&s, SOAK_REST_TIME_S - 0.01);
	assert_int_equal(s.safety_resets, 0);
	sim_run(&s, 0.02);
	assert_int_equal(s.safety_resets, 1);
	/* refused while the cause is present: retried every SOAK_RESET_RETRY_S */
	sim_run(&s, 2 * SOAK_RESET_RETRY_S + 0.01);
	assert_int_equal(s.safety_resets, 3);
	s.st.safety_state = pamhil_SAFETY_NORMAL; /* accepted */
	s.st.safety_cause = pamhil_CAUSE_NONE;
	assert_int_equal(s.plant_resets, 0);
	sim_tick(&s, &rq);
	assert_true(rq.recovered);
	assert_int_equal(s.plant_resets, 1); /* separation: the load back, the arm at rest */
	sim_run(&s, 0.5);
	assert_int_equal(s.p.recovery, SOAK_RUNNING);
	assert_int_equal(s.p.trips_expected, 1);
	assert_int_equal(s.p.trips_unexpected, 0);
	assert_int_equal(s.p.expectations_missed, 0);
	assert_int_equal(s.last_mode, pamhil_VALVE_PROPORTIONAL); /* the program goes on */
}

static void test_pause_trips_watchdog_no_plant_reset(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	fault_slot_config(&cfg, SOAK_FAULT_PAUSE, 0.5);
	cfg.pause_s = 0.3;
	static struct sim s;
	sim_init(&s, &cfg);
	sim_run(&s, 4.5); /* 2.5 s of set points, 1.5 s approach, into the pause */
	assert_int_equal(s.expects[pamhil_CAUSE_WATCHDOG], 1);
	assert_true(s.first_pause_s > 0.0);
	/* the pause lasts pause_s: no command in it */
	assert_true(fabs((s.last_pause_s - s.first_pause_s) - cfg.pause_s) < 0.002);
	trip(&s, pamhil_CAUSE_WATCHDOG);
	struct soak_request rq;
	sim_tick(&s, &rq);
	assert_int_equal(rq.trip_cause, pamhil_CAUSE_WATCHDOG);
	assert_true(rq.trip_expected);
	assert_true(rq.send); /* commands flow again (blocked, but they feed the watchdog) */
	sim_run(&s, SOAK_REST_TIME_S + 0.01);
	assert_int_equal(s.safety_resets, 1);
	s.st.safety_state = pamhil_SAFETY_NORMAL;
	s.st.safety_cause = pamhil_CAUSE_NONE;
	sim_run(&s, 0.1);
	assert_int_equal(s.plant_resets, 0); /* the arm was held: no plant reset after a watchdog trip */
	assert_int_equal(s.p.recovery, SOAK_RUNNING);
	assert_int_equal(s.p.trips_expected, 1);
}

static void test_unexpected_and_missed(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	fault_slot_config(&cfg, SOAK_FAULT_PAUSE, 0.5);
	static struct sim s;
	sim_init(&s, &cfg);
	sim_run(&s, 1.0);
	trip(&s, pamhil_CAUSE_OVERSPEED); /* nobody expected this one */
	struct soak_request rq;
	sim_tick(&s, &rq);
	assert_int_equal(rq.trip_cause, pamhil_CAUSE_OVERSPEED);
	assert_false(rq.trip_expected);
	assert_int_equal(s.p.trips_unexpected, 1);
	/* it is recovered too, so the soak goes on */
	sim_run(&s, SOAK_REST_TIME_S + 0.01);
	s.st.safety_state = pamhil_SAFETY_NORMAL;
	s.st.safety_cause = pamhil_CAUSE_NONE;
	sim_run(&s, 0.5);
	assert_int_equal(s.plant_resets, 1);
	assert_int_equal(s.p.recovery, SOAK_RUNNING);
	/* then the pause comes, but the server never trips: a missed expectation */
	sim_run(&s, 6.0);
	assert_true(s.pauses > 0);
	assert_int_equal(s.p.expectations_missed, 1);
	assert_int_equal(s.p.trips_expected, 0);
}

static void test_bias_then_clear_and_rotation(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	fault_slot_config(&cfg, 0, 0.2);
	cfg.bias_m = 0.004;
	static struct sim s;
	sim_init(&s, &cfg);
	/* rotation separation -> bias -> pause; each trip recovered at once */
	for (int i = 0; i < 40000; i++) {
		sim_tick(&s, NULL);
		if (s.p.recovery == SOAK_RECOVER_RESET && s.st.safety_state == pamhil_SAFETY_TRIPPED) {
			s.st.safety_state = pamhil_SAFETY_NORMAL;
			s.st.safety_cause = pamhil_CAUSE_NONE;
		}
		if (s.p.expect_cause >= 0 && s.st.safety_state == pamhil_SAFETY_NORMAL &&
		    (s.faults[pamhil_FAULT_LOAD_SEPARATION] > s.p.trips_expected || s.pauses > 250))
			trip(&s, s.p.expect_cause);
	}
	assert_true(s.faults[pamhil_FAULT_LOAD_SEPARATION] >= 2);
	assert_true(s.faults[pamhil_FAULT_SENSOR_BIAS] >= 2);
	assert_int_equal(s.faults[pamhil_FAULT_SENSOR_BIAS], s.faults[pamhil_FAULT_CLEAR]);
	assert_true(s.expects[pamhil_CAUSE_WATCHDOG] >= 2);
	assert_int_equal(s.p.trips_unexpected, 0);
	assert_int_equal(s.p.trips_expected, s.trips);
}

static void test_trip_in_fault_approach_abandons_the_script(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	fault_slot_config(&cfg, SOAK_FAULT_SEPARATION, 0.5);
	static struct sim s;
	sim_init(&s, &cfg);
	sim_run(&s, 3.0); /* 2.5 s of set points, then 0.5 s into the 1.5 s approach */
	assert_true(s.p.cur >= s.p.fault_first && s.p.cur < s.p.n_steps);
	trip(&s, pamhil_CAUSE_WATCHDOG); /* a stall trips the watchdog there */
	sim_run(&s, SOAK_REST_TIME_S + 0.01);
	s.st.safety_state = pamhil_SAFETY_NORMAL;
	s.st.safety_cause = pamhil_CAUSE_NONE;
	sim_run(&s, 0.01);
	assert_int_equal(s.p.recovery, SOAK_RUNNING);
	/* the separation is not injected without its approach: the next cycle's set points come first */
	assert_int_equal(s.faults[pamhil_FAULT_LOAD_SEPARATION], 0);
	assert_int_equal(s.p.steps[s.p.cur].kind, SOAK_STEP_SETPOINT);
	assert_true(s.p.cur < s.p.fault_first);
	sim_run(&s, 2.0);
	assert_int_equal(s.faults[pamhil_FAULT_LOAD_SEPARATION], 0);
	sim_run(&s, 3.0); /* then the slot comes again, approach and all */
	assert_int_equal(s.faults[pamhil_FAULT_LOAD_SEPARATION], 1);
	assert_int_equal(s.expects[pamhil_CAUSE_LOAD_SEPARATION], 1);
}

/* A watchdog trip inside the bias script's hold: the script ends there and
 * its FAULT_CLEAR never goes out, so the bias is still in force when the
 * reset is accepted (the PlantState's faults say so): the recovery ends
 * with a plant reset, as after any other cause. Left on, the 4 mm bias read
 * as a 40 kg load drop once the arm rested on the lower stop (the false
 * load_separation trip of docs/realtime.md). */
static void test_trip_in_the_bias_script_plant_resets(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	fault_slot_config(&cfg, SOAK_FAULT_BIAS, 0.5);
	static struct sim s;
	sim_init(&s, &cfg);
	struct soak_request rq = {.fault = -1};
	for (int i = 0; i < 4100 && rq.fault < 0; i++)
		sim_tick(&s, &rq);
	assert_int_equal(rq.fault, pamhil_FAULT_SENSOR_BIAS);
	s.st.faults = 1u << pamhil_FAULT_SENSOR_BIAS; /* the server applied it */
	sim_run(&s, 0.5);
	trip(&s, pamhil_CAUSE_WATCHDOG); /* a controller stall, 0.5 s into the 2 s hold */
	sim_run(&s, SOAK_REST_TIME_S + 0.01);
	assert_int_equal(s.safety_resets, 1);
	s.st.safety_state = pamhil_SAFETY_NORMAL; /* accepted */
	s.st.safety_cause = pamhil_CAUSE_NONE;
	sim_run(&s, 0.01);
	assert_int_equal(s.faults[pamhil_FAULT_CLEAR], 0); /* the script was cut short ... */
	assert_int_equal(s.plant_resets, 1);               /* ... so the plant reset clears the bias */
	assert_int_equal(s.st.faults, 0);
	sim_run(&s, 0.5);
	assert_int_equal(s.p.recovery, SOAK_RUNNING);
	assert_int_equal(s.p.trips_unexpected, 1);
}

static void test_server_restart_drops_recovery(void **state)
{
	(void)state;
	struct soak_program_config cfg;
	soak_program_config_default(&cfg);
	cfg.faults = 0;
	static struct sim s;
	sim_init(&s, &cfg);
	sim_run(&s, 1.0);
	trip(&s, pamhil_CAUSE_WATCHDOG);
	sim_run(&s, 0.1);
	assert_int_equal(s.p.recovery, SOAK_RECOVER_REST);
	/* a new pamhild: NORMAL, plant time from 0 */
	s.st.safety_state = pamhil_SAFETY_NORMAL;
	s.st.t_sim_s = 0.0;
	soak_program_server_restarted(&s.p, s.now);
	sim_run(&s, 0.1);
	assert_int_equal(s.p.recovery, SOAK_RUNNING);
	assert_int_equal(s.safety_resets, 0);
	assert_int_equal(s.plant_resets, 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_setpoints_in_range_and_seeded),
		cmocka_unit_test(test_cycle_without_faults),
		cmocka_unit_test(test_separation_expected_reset_then_plant_reset),
		cmocka_unit_test(test_pause_trips_watchdog_no_plant_reset),
		cmocka_unit_test(test_unexpected_and_missed),
		cmocka_unit_test(test_bias_then_clear_and_rotation),
		cmocka_unit_test(test_trip_in_fault_approach_abandons_the_script),
		cmocka_unit_test(test_trip_in_the_bias_script_plant_resets),
		cmocka_unit_test(test_server_restart_drops_recovery),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
