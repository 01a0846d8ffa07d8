/* test_safety_plant_loop.c - libpamsafety closed around libpamplant the
 * way pamhild runs them (plant_loop.c), on the paper's scenario (Table 5):
 * no false trip over the lift-lower cycle at any rate from 100 Hz to
 * 10 kHz; a load separation at 3 s caught in one period with the damper
 * engaged, and a peak arm velocity within 10 % of the always-on damper's,
 * for both damper readings; the normal lift keeps its undamped time; the
 * watchdog and the reset in the loop. Prints every figure docs/safety.md
 * quotes (lines starting with '#').
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plant_loop.h"

static const double rates_hz[] = {100, 250, 500, 1000, 2000, 5000, 10000};
#define RATE_COUNT (sizeof rates_hz / sizeof rates_hz[0])

/* model-notes.md, this reading */
#define LIFT_TIME_S 1.329
#define PEAK_NO_DAMPER_M_S 5.905
#define PEAK_ALWAYS_ON_MUSCLE_M_S 3.52
#define PEAK_ALWAYS_ON_ARM_M_S 0.98

static const char *reading_name(enum pam_damper_velocity dv)
{
	return dv == PAM_DAMPER_ON_ARM ? "arm   " : "muscle";
}

/* how the monitors get x' and x'': the plant's (sim), the plant's x' and
 * dv/dt, or x' = dx/dt and dv/dt (the rig path) */
static const char *const meas_name[] = {"plant", "dv/dt", "dx/dt"};
#define MEAS_COUNT 3

static void set_measurement(struct loop_case *c, int m)
{
	c->accel_valid = m == 0;
	c->rig_velocity = m == 2;
}

static void run(const struct loop_case *c, struct loop_result *r)
{
	loop_run(c, r);
	if (r->error != 0)
		fail_msg("%g Hz, damper on %s: %s", c->rate_hz, reading_name(c->damper_velocity), r->msg);
}

static void test_no_false_trip_lift_lower(void **state)
{
	(void)state;
	printf("# normal lift-lower (fill 0 s, exhaust 4 s), safety layer on, default config:\n");
	printf("#  rate_Hz x'/x''  trips lift_s  max|X_M'|  max_up_accel  max_p_MPa_g  max_x_m  max_load_err_kg\n");
	for (size_t i = 0; i < RATE_COUNT; i++) {
		for (int av = 0; av < MEAS_COUNT; av++) {
			for (int dv = 0; dv < 2; dv++) {
				struct loop_case c = {
					.rate_hz = rates_hz[i],
					.damper_velocity = (enum pam_damper_velocity)dv,
					.damper = LOOP_DAMPER_TRIGGERED,
					.t_end_s = 6.0,
				};
				set_measurement(&c, av);
				struct loop_result r, u;
				run(&c, &r);
				if (r.trips != 0)
					fail_msg("%g Hz %s: false trip %s at %.4f s (value %g, bound %g)",
						 rates_hz[i], meas_name[av], pam_trip_cause_name(r.cause), r.trip_t_s,
						 r.event.value, r.event.bound);
				/* the undamped plant without a safety layer: the same lift */
				c.damper = LOOP_DAMPER_NEVER;
				run(&c, &u);
				assert_true(r.lift_time_s == u.lift_time_s);
				assert_true(fabs(r.lift_time_s - LIFT_TIME_S) < 0.01 * LIFT_TIME_S);
				/* margins to the default bounds */
				assert_true(r.max_abs_arm_velocity_m_s < 3.0);
				assert_true(r.max_arm_accel_up_m_s2 < 300.0);
				assert_true(r.max_p_Pa < 7.5e5);
				assert_true(r.max_x_m < 0.33);
				assert_true(r.max_load_error_kg < 1.0);
				if (dv == 0)
					printf("#  %6.0f  %-6s  %5u %6.4f  %8.3f  %11.1f  %11.3f  %7.4f  %14.4f\n",
					       rates_hz[i], meas_name[av], r.trips, r.lift_time_s,
					       r.max_abs_arm_velocity_m_s, r.max_arm_accel_up_m_s2,
					       (r.max_p_Pa - 1e5) / 1e6, r.max_x_m, r.max_load_error_kg);
			}
		}
	}
}

static void test_separation_triggered(void **state)
{
	(void)state;
	printf("# separation at 3 s (m 30 -> 0 in the step starting at 3 s), default actions damper+hold:\n");
	printf("#  damper  rate_Hz x'/x'' latency      peak_m_s  always_on  ratio  no_damper  drop_kg\n");
	for (int dv = 0; dv < 2; dv++) {
		for (size_t i = 0; i < RATE_COUNT; i++) {
			for (int av = 0; av < MEAS_COUNT; av++) {
				bool required = rates_hz[i] == 1000 || rates_hz[i] == 10000;
				struct loop_case c = {
					.rate_hz = rates_hz[i],
					.damper_velocity = (enum pam_damper_velocity)dv,
					.damper = LOOP_DAMPER_TRIGGERED,
					.separation = true,
					.t_end_s = 3.5,
				};
				set_measurement(&c, av);
				struct loop_result r, always, never;
				loop_run(&c, &r);
				if (r.error != 0 && !required) {
					/* the plant's solver, not the safety layer: see docs/safety.md */
					printf("#  %s %6.0f  %-6s plant failed: %s\n", reading_name(c.damper_velocity),
					       rates_hz[i], meas_name[av], r.msg);
					c.h_max_s = 1e-4;
					loop_run(&c, &r);
					if (r.error != 0)
						fail_msg("h_max 0.1 ms: %s", r.msg);
					printf("#  %s %6.0f  %-6s with the plant's h_max = 0.1 ms: latency %llu, peak %.3f m/s\n",
					       reading_name(c.damper_velocity), rates_hz[i], meas_name[av],
					       (unsigned long long)r.latency_periods, r.peak_after_separation_m_s);
					continue;
				}
				if (r.error != 0)
					fail_msg("%s", r.msg);
				c.damper = LOOP_DAMPER_ALWAYS;
				run(&c, &always);
				c.damper = LOOP_DAMPER_NEVER;
				run(&c, &never);
				double ratio = r.peak_after_separation_m_s / always.peak_after_separation_m_s;
				printf("#  %s %6.0f  %-6s %llu (%.2f ms)  %8.3f  %9.3f  %5.3f  %9.3f  %7.2f\n",
				       reading_name(c.damper_velocity), rates_hz[i], meas_name[av],
				       (unsigned long long)r.latency_periods,
				       r.latency_periods * 1e3 / rates_hz[i], r.peak_after_separation_m_s,
				       always.peak_after_separation_m_s, ratio, never.peak_after_separation_m_s,
				       r.event.value);
				/* every rate: the trip is the separation, in the first period */
				assert_int_equal(r.trips, 1);
				assert_int_equal(r.cause, PAM_CAUSE_LOAD_SEPARATION);
				assert_int_equal(r.latency_periods, 1);
				assert_true(r.damper_engaged_after);
				assert_int_equal(r.valve_after, PAM_VALVE_HOLD);
				if (!required)
					continue;
				/* (sampled every period: at 100 Hz the samples miss the peak) */
				assert_true(fabs(never.peak_after_separation_m_s - PEAK_NO_DAMPER_M_S) < 0.02);
				assert_true(ratio <= 1.10);
				assert_true(fabs(always.peak_after_separation_m_s -
						 (dv ? PEAK_ALWAYS_ON_ARM_M_S : PEAK_ALWAYS_ON_MUSCLE_M_S)) < 0.01);
				assert_true(r.peak_after_separation_m_s <=
					    1.10 * (dv ? PEAK_ALWAYS_ON_ARM_M_S : PEAK_ALWAYS_ON_MUSCLE_M_S));
			}
		}
	}
}

static void test_always_on_slows_lift(void **state)
{
	(void)state;
	for (int dv = 0; dv < 2; dv++) {
		struct loop_case c = {
			.rate_hz = 1000,
			.damper_velocity = (enum pam_damper_velocity)dv,
			.damper = LOOP_DAMPER_TRIGGERED,
			.accel_valid = true,
			.t_end_s = 6.0,
		};
		struct loop_result trig, always;
		run(&c, &trig);
		c.damper = LOOP_DAMPER_ALWAYS;
		run(&c, &always);
		printf("# lift time, damper on %s: triggered %.4f s (max X_M' %.3f m/s), always-on %.4f s "
		       "(max X_M' %.3f m/s): %+.1f %%\n",
		       reading_name(c.damper_velocity), trig.lift_time_s, trig.max_arm_velocity_m_s,
		       always.lift_time_s, always.max_arm_velocity_m_s,
		       100.0 * (always.lift_time_s / trig.lift_time_s - 1.0));
		assert_int_equal(trig.trips, 0);
		assert_true(always.lift_time_s > trig.lift_time_s);
		assert_true(always.max_arm_velocity_m_s < trig.max_arm_velocity_m_s);
	}
}

/* why one period: the damper engaged late, with no safety layer (10 kHz) */
static void test_late_damper_reference(void **state)
{
	(void)state;
	static const double expect_arm[] = {0.98, 1.33, 0, 0, 2.87};
	for (int dv = 0; dv < 2; dv++) {
		printf("# damper on %s engaged late after the separation:", reading_name(dv));
		for (int ms = 1; ms <= 5; ms++) {
			struct loop_case c = {
				.rate_hz = 10000,
				.damper_velocity = (enum pam_damper_velocity)dv,
				.damper = LOOP_DAMPER_LATE,
				.late_s = ms * 1e-3,
				.separation = true,
				.accel_valid = true,
				.t_end_s = 3.5,
			};
			struct loop_result r;
			run(&c, &r);
			printf(" %d ms %.3f m/s%s", ms, r.peak_after_separation_m_s, ms < 5 ? "," : "\n");
			if (dv == PAM_DAMPER_ON_ARM && expect_arm[ms - 1] > 0)
				assert_true(fabs(r.peak_after_separation_m_s - expect_arm[ms - 1]) < 0.02);
		}
	}
}

/* the default load-separation actions against the alternatives */
static void test_separation_actions_compared(void **state)
{
	(void)state;
	static const char *const actions[][2] = {
		{"damper,hold", "hold"}, {"damper", "hold"}, {"damper,safe", "exhaust"}, {"hold", "hold"},
	};
	for (int dv = 0; dv < 2; dv++) {
		for (size_t a = 0; a < 4; a++) {
			struct loop_case c = {
				.rate_hz = 1000,
				.damper_velocity = (enum pam_damper_velocity)dv,
				.damper = LOOP_DAMPER_TRIGGERED,
				.separation = true,
				.accel_valid = true,
				.t_end_s = 6.0,
				.safety_keys = {{"actions.load_separation", actions[a][0]},
						{"safe_valve", actions[a][1]}},
			};
			struct loop_result r;
			run(&c, &r);
			printf("# actions %-12s (safe %-7s), damper on %s: peak %.3f m/s, arm at 6 s X_M = %.3f m, trips %u, first %s\n",
			       actions[a][0], actions[a][1], reading_name(dv), r.peak_after_separation_m_s,
			       5.0 * r.x_end_m, r.trips, pam_trip_cause_name(r.cause));
			assert_int_equal(r.cause, PAM_CAUSE_LOAD_SEPARATION);
			if (a == 0) /* the default keeps the (empty) arm up at the stop */
				assert_true(r.x_end_m > 0.3);
			if (a == 2) /* exhaust lowers it on its own */
				assert_true(r.x_end_m < 0.05);
		}
	}
}

/* The separation and its over-speed backup (the separation monitor off) at
 * 100, 250 and 1000 Hz in both damper readings: the damper engages at full
 * speed, late at the low rates, and every run ends with finite figures. */
static void test_separation_and_overspeed_rates(void **state)
{
	(void)state;
	static const double rates[] = {100, 250, 1000};
	printf("# separation at 3 s and its over-speed backup, 100-1000 Hz, both readings, to 6 s:\n");
	printf("#  damper  rate_Hz  monitor      trip            latency  peak_m_s  X_M_end_m  max_x_m\n");
	for (int dv = 0; dv < 2; dv++) {
		for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++) {
			for (int backup = 0; backup < 2; backup++) {
				struct loop_case c = {
					.rate_hz = rates[i],
					.damper_velocity = (enum pam_damper_velocity)dv,
					.damper = LOOP_DAMPER_TRIGGERED,
					.separation = true,
					.accel_valid = true,
					.t_end_s = 6.0,
					.safety_keys = {{"separation_enabled", backup ? "false" : "true"}},
				};
				struct loop_result r;
				run(&c, &r);
				printf("#  %s  %5.0f  %-11s  %-15s %3llu  %8.3f  %9.3f  %7.4f\n",
				       reading_name(dv), rates[i], backup ? "overspeed" : "separation",
				       pam_trip_cause_name(r.cause), (unsigned long long)r.latency_periods,
				       r.peak_after_separation_m_s, 5.0 * r.x_end_m, r.max_x_m);
				assert_int_equal(r.cause, backup ? PAM_CAUSE_OVERSPEED
								 : PAM_CAUSE_LOAD_SEPARATION);
				assert_true(isfinite(r.peak_after_separation_m_s) && isfinite(r.x_end_m));
				assert_true(r.x_end_m >= 0.0 && r.x_end_m <= 0.35);
				assert_true(r.peak_after_separation_m_s < 6.0);
			}
		}
	}
}

/* a separation while moving: mid-lift and mid-lowering, still one period */
static void test_separation_while_moving(void **state)
{
	(void)state;
	static const double at_s[] = {0.6, 4.5};
	for (int dv = 0; dv < 2; dv++) {
		for (size_t i = 0; i < 2; i++) {
			struct loop_case c = {
				.rate_hz = 1000,
				.damper_velocity = (enum pam_damper_velocity)dv,
				.damper = LOOP_DAMPER_TRIGGERED,
				.separation = true,
				.separation_at_s = at_s[i],
				.accel_valid = true,
				.t_end_s = 6.0,
			};
			struct loop_result r, always, never;
			run(&c, &r);
			c.damper = LOOP_DAMPER_ALWAYS;
			run(&c, &always);
			c.damper = LOOP_DAMPER_NEVER;
			run(&c, &never);
			printf("# separation at %.1f s (%s), damper on %s, 1 kHz: %s after %llu period, peak %.3f m/s "
			       "(always-on %.3f, none %.3f)\n",
			       at_s[i], i == 0 ? "lifting" : "lowering", reading_name(dv),
			       pam_trip_cause_name(r.cause), (unsigned long long)r.latency_periods,
			       r.peak_after_separation_m_s, always.peak_after_separation_m_s,
			       never.peak_after_separation_m_s);
			assert_int_equal(r.cause, PAM_CAUSE_LOAD_SEPARATION);
			assert_int_equal(r.latency_periods, 1);
			assert_true(r.peak_after_separation_m_s < 0.7 * never.peak_after_separation_m_s);
		}
	}
}

/* reset once the arm rests; the baseline re-learns the empty arm, and the
 * lowering that follows does not trip */
static void test_reset_relearns_in_loop(void **state)
{
	(void)state;
	for (int dv = 0; dv < 2; dv++) {
		struct loop_case c = {
			.rate_hz = 1000,
			.damper_velocity = (enum pam_damper_velocity)dv,
			.damper = LOOP_DAMPER_TRIGGERED,
			.separation = true,
			.accel_valid = true,
			.t_end_s = 7.0,
			.reset_at_s = 3.2,
		};
		struct loop_result r;
		run(&c, &r);
		printf("# reset requested from 3.2 s, damper on %s: accepted at %.3f s (arm at rest at X_M = %.3f m),"
		       " baseline re-learnt %.3f kg, trips %u, arm at 7 s X_M = %.3f m\n",
		       reading_name(dv), r.reset_t_s, 5.0 * r.x_at_reset_m, r.baseline_after_reset_kg, r.trips,
		       5.0 * r.x_end_m);
		assert_true(r.reset_t_s > 3.5); /* 0.5 s at rest first */
		assert_true(fabs(r.baseline_after_reset_kg) < 1.0);
		assert_int_equal(r.trips, 1);
		assert_true(r.x_end_m < 1e-3); /* lowered after the reset */
	}
}

static void test_watchdog_in_loop(void **state)
{
	(void)state;
	static const double rates[] = {100, 1000, 10000};
	for (size_t i = 0; i < 3; i++) {
		struct loop_case c = {
			.rate_hz = rates[i],
			.damper_velocity = PAM_DAMPER_ON_MUSCLE,
			.damper = LOOP_DAMPER_TRIGGERED,
			.accel_valid = true,
			.controller_stops_s = 2.0,
			.t_end_s = 6.0,
		};
		struct loop_result r;
		run(&c, &r);
		double dt = 1.0 / rates[i];
		double after_s = r.trip_t_s - (2.0 - dt); /* since the last command */
		printf("# controller gone after 2 s at %5.0f Hz: watchdog trip %.4f s after the last command "
		       "(timeout 0.1 s + %.1f periods), valve %s, commands blocked %s, X_M %.4f -> %.4f m\n",
		       rates[i], after_s, (after_s - 0.1) / dt,
		       r.valve_after == PAM_VALVE_HOLD ? "HOLD" : "?", r.blocked_after ? "yes" : "no",
		       5.0 * r.x_at_trip_m, 5.0 * r.x_end_m);
		assert_int_equal(r.cause, PAM_CAUSE_WATCHDOG);
		assert_int_equal(r.trips, 1);
		assert_true(after_s <= 0.1 + 2.0 * dt + 1e-9);
		assert_true(after_s > 0.1);
		assert_int_equal(r.valve_after, PAM_VALVE_HOLD);
		assert_true(r.blocked_after);
		assert_false(r.damper_engaged_after);
		assert_true(fabs(r.x_end_m - r.x_at_trip_m) < 1e-3); /* held up */
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_false_trip_lift_lower),
		cmocka_unit_test(test_separation_triggered),
		cmocka_unit_test(test_always_on_slows_lift),
		cmocka_unit_test(test_late_damper_reference),
		cmocka_unit_test(test_separation_actions_compared),
		cmocka_unit_test(test_separation_and_overspeed_rates),
		cmocka_unit_test(test_separation_while_moving),
		cmocka_unit_test(test_reset_relearns_in_loop),
		cmocka_unit_test(test_watchdog_in_loop),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
