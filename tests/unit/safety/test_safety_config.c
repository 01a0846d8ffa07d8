/* test_safety_config.c - libpamsafety's configuration: defaults by rate,
 * the text interface of the server's [safety] section (set / get /
 * describe) with its error messages, cross-field validation, names, and
 * that the valve numbers agree with plant/pam_plant.h.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pam_plant.h"
#include "pam_safety.h"

_Static_assert((int)PAM_SAFETY_VALVE_EXHAUST == (int)PAM_VALVE_EXHAUST, "valve numbers");
_Static_assert((int)PAM_SAFETY_VALVE_HOLD == (int)PAM_VALVE_HOLD, "valve numbers");
_Static_assert((int)PAM_SAFETY_VALVE_FILL == (int)PAM_VALVE_FILL, "valve numbers");
_Static_assert((int)PAM_SAFETY_VALVE_PROPORTIONAL == (int)PAM_VALVE_PROPORTIONAL, "valve numbers");

static void test_defaults_by_rate(void **state)
{
	(void)state;
	static const double rates[] = {100, 250, 500, 1000, 2000, 5000, 10000};
	static const unsigned overspeed_debounce[] = {1, 1, 1, 1, 2, 5, 10};
	static const unsigned residual_debounce[] = {2, 5, 10, 20, 40, 100, 200};
	char msg[200];
	for (size_t i = 0; i < 7; i++) {
		struct pam_safety_config cfg;
		pam_safety_config_default(&cfg, 1.0 / rates[i]);
		if (pam_safety_config_validate(&cfg, msg, sizeof msg) != 0)
			fail_msg("%g Hz: %s", rates[i], msg);
		assert_int_equal(cfg.overspeed_debounce, overspeed_debounce[i]);
		assert_int_equal(cfg.residual_debounce, residual_debounce[i]);
		assert_int_equal(cfg.separation_debounce, 1);
		assert_true(fabs(cfg.watchdog_timeout_s - 0.1) < 1e-12);
		assert_int_equal(cfg.actions[PAM_CAUSE_LOAD_SEPARATION],
				 PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD);
		assert_int_equal(cfg.actions[PAM_CAUSE_OVERSPEED], PAM_ACTION_DAMPER);
		assert_int_equal(cfg.actions[PAM_CAUSE_WATCHDOG],
				 PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS);
		assert_int_equal(cfg.safe_valve_mode, PAM_SAFETY_VALVE_HOLD);
	}
	/* 20 Hz: five periods are longer than 50 ms */
	struct pam_safety_config cfg;
	pam_safety_config_default(&cfg, 0.05);
	assert_true(fabs(cfg.watchdog_timeout_s - 0.25) < 1e-12);
	/* a period out of range is refused by validate */
	pam_safety_config_default(&cfg, 1e-6);
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "period_s"));
}

static void test_set_get_round_trip(void **state)
{
	(void)state;
	static const struct {
		const char *key, *value, *back;
	} cases[] = {
		{"overspeed_enabled", "no", "false"},
		{"v_max_m_s", "2.75", "2.75"},
		{"overspeed_debounce", "3", "3"},
		{"separation_enabled", "on", "true"},
		{"separation_drop_kg", "12.5", "12.5"},
		{"separation_accel_m_s2", "0", "0"},
		{"separation_debounce", "2", "2"},
		{"separation_baseline_tau_s", "5", "5"},
		{"separation_stop_margin_m", "0.004", "0.004"},
		{"separation_rest_speed_m_s", "0.02", "0.02"},
		{"separation_rest_time_s", "1", "1"},
		{"watchdog_enabled", "1", "true"},
		{"watchdog_timeout_s", "0.2", "0.2"},
		{"limits_enabled", "true", "true"},
		{"p_max_MPa_gauge", "auto", "auto"},
		{"p_max_MPa_gauge", "0.7", "0.7"},
		{"stroke_margin_m", "0.03", "0.03"},
		{"stroke_speed_m_s", "0.2", "0.2"},
		{"arm_min_m", "-0.1", "-0.1"},
		{"arm_max_m", "auto", "auto"},
		{"arm_max_m", "1.5", "1.5"},
		{"can_enabled", "off", "false"},
		{"residual_enabled", "yes", "true"},
		{"residual_max_m", "0.01", "0.01"},
		{"residual_debounce", "7", "7"},
		{"actions.load_separation", "damper,hold,block", "damper,hold,block"},
		{"actions.overspeed", "damper + hold", "damper,hold"},
		{"actions.watchdog", "none", "none"},
		{"actions.can_bus_off", "block,safe", "safe,block"},
		{"safe_valve", "exhaust", "exhaust"},
		{"safe_valve", "prop:-0.5", "prop:-0.5"},
		{"safe_valve", "fill", "fill"},
		{"safe_valve", "hold", "hold"},
	};
	struct pam_safety_config cfg;
	char msg[200], buf[64];
	pam_safety_config_default(&cfg, 1e-3);
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		if (pam_safety_config_set(&cfg, cases[i].key, cases[i].value, msg, sizeof msg) != 0)
			fail_msg("%s = %s: %s", cases[i].key, cases[i].value, msg);
		assert_int_equal(pam_safety_config_get(&cfg, cases[i].key, buf, sizeof buf), 0);
		if (strcmp(buf, cases[i].back) != 0)
			fail_msg("%s: set %s, got %s back", cases[i].key, cases[i].value, buf);
	}
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), 0);
	/* the values landed in the fields */
	assert_false(cfg.overspeed_enabled);
	assert_true(fabs(cfg.v_max_m_s - 2.75) < 1e-15);
	assert_int_equal(cfg.overspeed_debounce, 3);
	assert_true(fabs(cfg.p_max_Pa - 8.0e5) < 1e-6); /* 0.7 gauge = 0.8 MPa absolute */
	assert_int_equal(cfg.actions[PAM_CAUSE_LOAD_SEPARATION],
			 PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD | PAM_ACTION_BLOCK_COMMANDS);
	assert_int_equal(cfg.actions[PAM_CAUSE_WATCHDOG], 0);
	assert_int_equal(cfg.safe_valve_mode, PAM_SAFETY_VALVE_HOLD);
	assert_false(cfg.can_enabled);
	assert_int_equal(pam_safety_config_get(&cfg, "no_such_key", buf, sizeof buf), -1);
}

static void test_set_errors(void **state)
{
	(void)state;
	static const struct {
		const char *key, *value, *must_say1, *must_say2;
	} cases[] = {
		{"v_max_m_s", "-1", "v_max_m_s", "(0, 50] m/s"},
		{"v_max_m_s", "0", "v_max_m_s", "(0, 50]"},
		{"v_max_m_s", "fast", "v_max_m_s", "(0, 50]"},
		{"v_max_m_s", "nan", "v_max_m_s", "(0, 50]"},
		{"v_max_m_s", "3 m/s", "v_max_m_s", "(0, 50]"},
		{"v_max_m_s", "", "v_max_m_s", "(0, 50]"},
		{"overspeed_debounce", "0", "overspeed_debounce", "[1, 1000000] periods"},
		{"overspeed_debounce", "2.5", "overspeed_debounce", "an integer"},
		{"overspeed_enabled", "maybe", "overspeed_enabled", "true or false"},
		{"separation_drop_kg", "1e9", "separation_drop_kg", "(0, 1000] kg"},
		{"watchdog_timeout_s", "-0.1", "watchdog_timeout_s", "(0, 60] s"},
		{"p_max_MPa_gauge", "3", "p_max_MPa_gauge", "(gauge)"},
		{"arm_max_m", "11", "arm_max_m", "auto|[-10, 10] m"},
		{"arm_min_m", "auto", "arm_min_m", "[-10, 10] m"},
		{"actions.load_separation", "damper,explode", "actions.load_separation", "damper, hold, safe, block"},
		{"actions.load_separation", "", "actions.load_separation", "none"},
		{"actions.load_separation", "none,damper", "actions.load_separation", "none"},
		{"actions.none", "damper", "actions.none", "unknown key"},
		{"actions.teleport", "damper", "actions.teleport", "unknown key"},
		{"safe_valve", "prop:2", "safe_valve", "[-1, 1]"},
		{"safe_valve", "open", "safe_valve", "hold, exhaust, fill"},
		{"vmax", "3", "vmax", "unknown key"},
	};
	struct pam_safety_config cfg, before;
	char msg[200];
	pam_safety_config_default(&cfg, 1e-3);
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		before = cfg;
		assert_int_equal(pam_safety_config_set(&cfg, cases[i].key, cases[i].value, msg, sizeof msg), -1);
		if (strstr(msg, cases[i].must_say1) == NULL || strstr(msg, cases[i].must_say2) == NULL)
			fail_msg("%s = \"%s\": message \"%s\" lacks \"%s\" / \"%s\"", cases[i].key,
				 cases[i].value, msg, cases[i].must_say1, cases[i].must_say2);
		/* one line */
		assert_null(strchr(msg, '\n'));
		/* nothing changed */
		assert_memory_equal(&before, &cfg, sizeof cfg);
	}
	/* a short message buffer is not overrun */
	char tiny[8];
	memset(tiny, 'x', sizeof tiny);
	assert_int_equal(pam_safety_config_set(&cfg, "v_max_m_s", "-1", tiny, 6), -1);
	assert_int_equal(strlen(tiny), 5);
	assert_int_equal(tiny[7], 'x');
}

static void test_validate_cross_fields(void **state)
{
	(void)state;
	struct pam_safety_config cfg;
	char msg[200];

	pam_safety_config_default(&cfg, 1e-3);
	cfg.arm_min_m = 1.0;
	cfg.arm_max_m = 0.5;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "arm_min_m"));

	pam_safety_config_default(&cfg, 0.01);
	cfg.watchdog_timeout_s = 0.015;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "watchdog_timeout_s"));
	assert_non_null(strstr(msg, "two periods"));

	/* filled by hand out of bound */
	pam_safety_config_default(&cfg, 1e-3);
	cfg.v_max_m_s = -3.0;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "v_max_m_s"));
	pam_safety_config_default(&cfg, 1e-3);
	cfg.overspeed_debounce = 0;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "overspeed_debounce"));
	pam_safety_config_default(&cfg, 1e-3);
	cfg.p_max_Pa = 0.5e5; /* below atmosphere */
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "p_max_MPa_gauge"));

	pam_safety_config_default(&cfg, 1e-3);
	cfg.model.K = 0.0;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "model.K"));
	pam_safety_config_default(&cfg, 1e-3);
	cfg.model.inertia_factor = NAN;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "inertia_factor"));
	pam_safety_config_default(&cfg, 1e-3);
	cfg.stroke_margin_m = 0.5;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "stroke_margin_m"));
	pam_safety_config_default(&cfg, 1e-3);
	cfg.actions[PAM_CAUSE_RESIDUAL] = 16;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "actions.residual"));
	pam_safety_config_default(&cfg, 1e-3);
	cfg.safe_valve_mode = 7;
	assert_int_equal(pam_safety_config_validate(&cfg, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "safe_valve"));
}

static void test_describe(void **state)
{
	(void)state;
	static const char *const must_list[] = {
		"v_max_m_s", "overspeed_debounce", "separation_drop_kg", "watchdog_timeout_s",
		"p_max_MPa_gauge", "stroke_margin_m", "arm_max_m", "residual_max_m",
		"actions.load_separation", "actions.can_stale_pdo", "safe_valve",
	};
	char buf[8192];
	int n = pam_safety_config_describe(1e-3, buf, sizeof buf);
	assert_true(n > 0 && (size_t)n < sizeof buf);
	assert_int_equal(strlen(buf), (size_t)n);
	for (size_t i = 0; i < sizeof must_list / sizeof must_list[0]; i++)
		if (strstr(buf, must_list[i]) == NULL)
			fail_msg("describe lacks %s", must_list[i]);
	/* default and bound on the key's line */
	const char *line = strstr(buf, "\nv_max_m_s");
	assert_non_null(line);
	const char *eol = strchr(line + 1, '\n');
	char one[256];
	snprintf(one, sizeof one, "%.*s", (int)(eol - line - 1), line + 1);
	assert_non_null(strstr(one, " 3 "));
	assert_non_null(strstr(one, "(0, 50] m/s"));
	/* the rate shows in the debounce default */
	pam_safety_config_describe(1e-4, buf, sizeof buf);
	line = strstr(buf, "\noverspeed_debounce");
	assert_non_null(line);
	assert_int_equal(sscanf(line + 1, "overspeed_debounce %63s", one), 1);
	assert_string_equal(one, "10");
	/* a short buffer: truncated, terminated, same length reported */
	char small[100];
	assert_int_equal(pam_safety_config_describe(1e-3, small, sizeof small), n);
	assert_int_equal(strlen(small), sizeof small - 1);
	printf("%s", buf);
}

static void test_names(void **state)
{
	(void)state;
	for (int c = 0; c < PAM_CAUSE_COUNT; c++)
		assert_int_equal(pam_trip_cause_from_name(pam_trip_cause_name((enum pam_trip_cause)c)), c);
	assert_string_equal(pam_trip_cause_name(PAM_CAUSE_LOAD_SEPARATION), "load_separation");
	assert_string_equal(pam_trip_cause_name(PAM_CAUSE_WATCHDOG), "watchdog");
	assert_string_equal(pam_trip_cause_name(PAM_CAUSE_OVERSPEED), "overspeed");
	assert_string_equal(pam_trip_cause_name(PAM_CAUSE_NONE), "none");
	assert_string_equal(pam_trip_cause_name((enum pam_trip_cause)99), "unknown");
	assert_int_equal(pam_trip_cause_from_name("bogus"), PAM_CAUSE_COUNT);
	assert_int_equal(pam_trip_cause_from_name(NULL), PAM_CAUSE_COUNT);
	assert_string_equal(pam_safety_state_name(PAM_SAFETY_NORMAL), "normal");
	assert_string_equal(pam_safety_state_name(PAM_SAFETY_TRIPPED), "tripped");

	char buf[64];
	assert_int_equal(pam_safety_actions_format(0, buf, sizeof buf), 4);
	assert_string_equal(buf, "none");
	pam_safety_actions_format(PAM_ACTION_DAMPER | PAM_ACTION_BLOCK_COMMANDS, buf, sizeof buf);
	assert_string_equal(buf, "damper,block");
	assert_int_equal(pam_safety_actions_format(15, buf, 4), (int)strlen("damper,hold,safe,block"));
	assert_string_equal(buf, "dam");
	uint32_t a = 99;
	assert_int_equal(pam_safety_actions_parse("hold , safe", &a), 0);
	assert_int_equal(a, PAM_ACTION_VALVE_HOLD | PAM_ACTION_VALVE_SAFE);
	assert_int_equal(pam_safety_actions_parse("hold,", &a), -1);
	assert_int_equal(pam_safety_actions_parse("hold safe", &a), -1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_by_rate),
		cmocka_unit_test(test_set_get_round_trip),
		cmocka_unit_test(test_set_errors),
		cmocka_unit_test(test_validate_cross_fields),
		cmocka_unit_test(test_describe),
		cmocka_unit_test(test_names),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
