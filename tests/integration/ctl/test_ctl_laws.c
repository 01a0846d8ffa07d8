/* test_ctl_laws.c - the example controllers' control laws and run
 * statistics, without DDS: bang-bang hysteresis and lead, PID with
 * derivative on the measurement and anti-windup, and the error summary;
 * following a Reference (which one holds for a state, the laws toward it,
 * the PID's velocity feed-forward, the summary against it).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>

#include <cmocka.h>

#include "control_laws.h"
#include "pamhil.h"
#include "pamhil_reference.h"
#include "pamhil_track.h"

static void test_bangbang_hysteresis(void **state)
{
	(void)state;
	struct bangbang b;
	bangbang_init(&b, 0.6, 0.02, 0.1);
	assert_int_equal(b.mode, pamhil_VALVE_HOLD);
	/* inside the band: nothing to do, either side of the set point */
	assert_int_equal(bangbang_update(&b, 0.59, 0.0), pamhil_VALVE_HOLD);
	assert_int_equal(bangbang_update(&b, 0.615, 0.0), pamhil_VALVE_HOLD);
	/* below the band: fill, and keep filling while the prediction is short */
	assert_int_equal(bangbang_update(&b, 0.3, 0.0), pamhil_VALVE_FILL);
	assert_int_equal(bangbang_update(&b, 0.5, 0.5), pamhil_VALVE_FILL); /* 0.55 < 0.6 */
	/* the predicted position 0.52 + 0.1 * 1.0 crosses the set point: stop early */
	assert_int_equal(bangbang_update(&b, 0.52, 1.0), pamhil_VALVE_HOLD);
	/* coasting inside the band stays in HOLD */
	assert_int_equal(bangbang_update(&b, 0.6, 0.2), pamhil_VALVE_HOLD);
	/* above the band, moving up: exhaust until the prediction is back */
	assert_int_equal(bangbang_update(&b, 0.65, 0.1), pamhil_VALVE_EXHAUST);
	assert_int_equal(bangbang_update(&b, 0.64, -0.3), pamhil_VALVE_EXHAUST); /* 0.61 */
	assert_int_equal(bangbang_update(&b, 0.63, -0.5), pamhil_VALVE_HOLD);    /* 0.58 */
	/* outside the band but already heading back fast enough: wait */
	assert_int_equal(bangbang_update(&b, 0.55, 1.0), pamhil_VALVE_HOLD);
	assert_int_equal(b.switches, 4);
}

static void test_pid_terms(void **state)
{
	(void)state;
	struct pid p;
	pid_init(&p, 1.0, 2.0, 0.0, 0.0);
	assert_true(fabs(pid_update(&p, 0.8, 0.0, 0.001) - 0.4) < 1e-12);
	pid_init(&p, 1.0, 2.0, 0.0, 0.1);
	/* derivative on the measured velocity: moving up at 1 m/s takes 0.1 off */
	assert_true(fabs(pid_update(&p, 0.8, 1.0, 0.001) - 0.3) < 1e-12);
	/* integral: e = 0.04 for 10 x 10 ms */
	pid_init(&p, 1.0, 1.0, 1.0, 0.0);
	double u = 0;
	for (int i = 0; i < 10; i++)
		u = pid_update(&p, 0.96, 0.0, 0.01);
	assert_true(fabs(p.integral_m_s - 0.004) < 1e-12);
	assert_true(fabs(u - 0.044) < 1e-12);
	/* ... but not farther than integral_band_m (0.05 m) from the set point */
	pid_init(&p, 1.0, 1.0, 1.0, 0.0);
	for (int i = 0; i < 10; i++)
		u = pid_update(&p, 0.9, 0.0, 0.01);
	assert_true(p.integral_m_s == 0.0);
	assert_true(fabs(u - 0.1) < 1e-12);
	/* dt 0 (the first call) does not integrate */
	pid_init(&p, 1.0, 1.0, 1.0, 0.0);
	pid_update(&p, 0.0, 0.0, 0.0);
	assert_true(p.integral_m_s == 0.0);
}

static void test_pid_anti_windup(void **state)
{
	(void)state;
	struct pid p;
	pid_init(&p, 1.0, 4.0, 2.0, 0.0);
	/* a long rise at full valve: saturated in the error's direction, so
	 * the integral is frozen */
	for (int i = 0; i < 1000; i++)
		assert_true(pid_update(&p, 0.0, 0.0, 0.001) == 1.0);
	assert_true(p.integral_m_s == 0.0);
	assert_true(p.saturated);
	/* near the set point the output is the proportional part alone */
	assert_true(fabs(pid_update(&p, 0.99, 0.0, 0.001) - (4.0 * 0.01 + 2.0 * 0.01 * 0.001)) <
		    1e-12);
	/* saturated low while the error pushes down: frozen too */
	pid_init(&p, 0.2, 4.0, 2.0, 0.0);
	for (int i = 0; i < 100; i++)
		assert_true(pid_update(&p, 1.0, 0.0, 0.001) == -1.0);
	assert_true(p.integral_m_s == 0.0);
	/* saturated high but the error changed sign: the integral may unwind */
	pid_init(&p, 1.0, 1.0, 1.0, 30.0); /* kd on a fast fall saturates high */
	p.integral_m_s = 0.5;
	double u = pid_update(&p, 1.04, -1.0, 0.01);
	assert_true(u == 1.0);
	assert_true(fabs(p.integral_m_s - (0.5 - 0.0004)) < 1e-12);
}

static void test_track_summary(void **state)
{
	(void)state;
	struct pamhil_track *t = malloc(sizeof *t);
	assert_non_null(t);
	pamhil_track_init(t, 1.0, 0.01);
	/* a rise to 1.05 (overshoot), then 3 s at 0.98 */
	for (int i = 0; i <= 1000; i++)
		pamhil_track_add(t, 10.0 + i * 1e-3, 1.05 * i / 1000.0);
	for (int i = 1; i <= 3000; i++)
		pamhil_track_add(t, 11.0 + i * 1e-3, 0.98);
	struct pamhil_track_summary s;
	pamhil_track_summarize(t, 1.0, &s);
	assert_true(fabs(s.final_position_m - 0.98) < 1e-12);
	assert_true(fabs(s.final_error_m - 0.02) < 1e-12);
	assert_true(fabs(s.rms_error_window_m - 0.02) < 1e-12);
	assert_true(fabs(s.max_abs_error_window_m - 0.02) < 1e-12);
	assert_in_range(s.window_samples, 1000, 1002);
	assert_true(fabs(s.overshoot_m - 0.05) < 1e-9);
	assert_true(fabs(s.reach_time_s - 0.943) < 1.5e-3); /* 1.05 i/1000 >= 0.99 */
	assert_true(fabs(s.run_time_s - 4.0) < 1e-9);
	/* never within tolerance */
	pamhil_track_init(t, 1.0, 0.001);
	pamhil_track_add(t, 0.0, 0.5);
	pamhil_track_summarize(t, 1.0, &s);
	assert_true(isnan(s.reach_time_s));
	free(t);
}

static pamhil_Reference ref(uint64_t seq, double t, double pos)
{
	return (pamhil_Reference){.rig_id = 1, .seq = seq, .t_from_s = t, .position_m = pos};
}

/* the newest with seq <= the state's and t_from_s <= its plant time */
static void test_reference_book(void **state)
{
	(void)state;
	struct pamhil_reference_book b;
	pamhil_reference_book_init(&b);
	pamhil_PlantState st = {.seq = 10, .t_sim_s = 0.010};
	assert_null(pamhil_reference_book_for(&b, &st));
	assert_false(pamhil_reference_book_has(&b, 1));
	for (uint64_t k = 1; k <= 9; k++) {
		pamhil_Reference r = ref(k, (double)k * 1e-3, 0.1 * (double)k);
		pamhil_reference_book_add(&b, &r);
	}
	assert_false(pamhil_reference_book_has(&b, 10));
	assert_int_equal(pamhil_reference_book_for(&b, &st)->seq, 9); /* not here yet: the one before */
	pamhil_Reference r = ref(10, 0.010, 1.0);
	pamhil_reference_book_add(&b, &r);
	assert_true(pamhil_reference_book_has(&b, 10));
	assert_true(pamhil_reference_book_for(&b, &st)->position_m == 1.0);
	r = ref(11, 0.011, 1.1); /* a later one does not hold yet */
	pamhil_reference_book_add(&b, &r);
	assert_int_equal(pamhil_reference_book_for(&b, &st)->seq, 10);
	/* a plant reset at period 12: plant time restarts; the older samples
	 * have later t_from_s and no longer hold */
	pamhil_PlantState after = {.seq = 13, .t_sim_s = 0.001};
	r = ref(12, 0.020, 2.0);
	pamhil_reference_book_add(&b, &r);
	assert_null(pamhil_reference_book_for(&b, &after)); /* none from after the reset yet */
	r = ref(13, 0.001, 0.3);
	pamhil_reference_book_add(&b, &r);
	assert_true(pamhil_reference_book_for(&b, &after)->position_m == 0.3);
	/* more than it keeps: the newest stay */
	for (uint64_t k = 100; k < 100 + 2 * PAMHIL_REFERENCE_KEEP; k++) {
		r = ref(k, (double)k, (double)k);
		pamhil_reference_book_add(&b, &r);
	}
	pamhil_PlantState late = {.seq = 1000, .t_sim_s = 1000.0};
	assert_int_equal(pamhil_reference_book_for(&b, &late)->seq, 99 + 2 * PAMHIL_REFERENCE_KEEP);
}

/* toward a target: the set point's law with the target in its place; the
 * PID's D term damps the velocity error */
static void test_laws_follow_a_target(void **state)
{
	(void)state;
	struct pid a, b;
	pid_init(&a, 0.5, 20.0, 4.0, 1.0);
	pid_init(&b, 0.9, 20.0, 4.0, 1.0);
	/* pid_update_to(target 0.5, no feed-forward) == pid_update(set point 0.5) */
	for (int k = 0; k < 100; k++) {
		double x = 0.45 + 1e-3 * k, v = 0.1;
		assert_true(pid_update(&a, x, v, 1e-3) == pid_update_to(&b, 0.5, 0.0, x, v, 1e-3));
	}
	pid_init(&a, 0.5, 20.0, 0.0, 1.0);
	/* on the reference, moving with it: no D action */
	assert_true(fabs(pid_update_to(&a, 0.5, 0.3, 0.5, 0.3, 0.0)) < 1e-15);
	/* on the reference, standing still while it moves: push along */
	assert_true(fabs(pid_update_to(&a, 0.5, 0.3, 0.5, 0.0, 0.0) - 0.3) < 1e-15);
	struct bangbang bb;
	bangbang_init(&bb, 0.2, 0.01, 0.0);
	assert_int_equal(bangbang_update_to(&bb, 0.8, 0.5, 0.0), pamhil_VALVE_FILL);
	assert_int_equal(bangbang_update_to(&bb, 0.4, 0.5, 0.0), pamhil_VALVE_HOLD);
	assert_int_equal(bangbang_update_to(&bb, 0.4, 0.5, 0.0), pamhil_VALVE_EXHAUST);
}

/* the summary against the reference that held for each sample */
static void test_track_against_reference(void **state)
{
	(void)state;
	struct pamhil_track *t = malloc(sizeof *t);
	assert_non_null(t);
	pamhil_track_init(t, 0.2, 0.01); /* the argument: not what is followed */
	pamhil_Reference r = ref(1, 0.0, 0.3);
	for (int i = 0; i < 1000; i++)
		pamhil_track_add_ref(t, i * 1e-3, 0.3, &r);
	r.position_m = 0.8;
	for (int i = 0; i < 1000; i++)
		pamhil_track_add_ref(t, 1.0 + i * 1e-3, 0.79, &r);
	struct pamhil_track_summary s;
	pamhil_track_summarize(t, 0.5, &s);
	assert_int_equal(t->reference_samples, 2000);
	assert_true(s.final_target_m == 0.8);
	assert_true(fabs(s.final_error_m - 0.01) < 1e-12);
	assert_true(fabs(s.rms_error_window_m - 0.01) < 1e-12);
	assert_true(s.reach_time_s == 0.0); /* on the reference from the start */
	free(t);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bangbang_hysteresis),
		cmocka_unit_test(test_pid_terms),
		cmocka_unit_test(test_pid_anti_windup),
		cmocka_unit_test(test_track_summary),
		cmocka_unit_test(test_reference_book),
		cmocka_unit_test(test_laws_follow_a_target),
		cmocka_unit_test(test_track_against_reference),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
