/* test_config_schema.c - libpamconfig (server/config): every key of every
 * section listed once with a bound and a default; each numeric key accepted
 * at its bound and refused beyond it on both sides with a message naming the
 * key and the bound; every default and every enum name accepted; unknown
 * sections and keys named; values applied in their units; the cross-field
 * rules it owns. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "server_config.h"

static char msg[512];

/* the shortest text that reads back to v */
static void text_of(double v, char *buf, size_t len)
{
	for (int digits = 6; digits <= 17; digits++) {
		snprintf(buf, len, "%.*g", digits, v);
		if (strtod(buf, NULL) == v)
			return;
	}
}

/* a key whose bound holds only with other keys' defaults moved too */
static bool bound_depends_on_others(const struct pam_config_key *k, bool upper)
{
	/* p_A at its top lies above the default supply (p_S is kept absolute) */
	return upper && !strcmp(k->section, "plant") && !strcmp(k->key, "p_A");
}

static void test_listing(void **state)
{
	(void)state;
	struct pam_config_key k, again;
	size_t n = 0, per[7] = {0};
	const char *const sections[] = {"server", "rt", "dds", "log", "plant", "safety", "can"};
	for (size_t i = 0; pam_config_key_at(i, &k) == 0; i++, n++) {
		size_t s = 0;
		while (s < 7 && strcmp(sections[s], k.section))
			s++;
		assert_true(s < 7);
		per[s]++;
		assert_true(k.key[0] != '\0');
		assert_true(k.meaning != NULL && k.meaning[0] != '\0');
		assert_true(k.bound[0] != '\0');
		assert_true(k.default_text[0] != '\0');
		assert_true((k.type == PAM_CONFIG_ENUM) == (strchr(k.names, '|') != NULL));
		/* found again under its own name, once */
		assert_int_equal(pam_config_find(k.section, k.key, &again, msg, sizeof msg), 0);
		assert_string_equal(again.key, k.key);
		assert_string_equal(again.bound, k.bound);
	}
	assert_int_equal(pam_config_key_at(n, &k), -1);
	assert_int_equal(per[0], 14);
	assert_int_equal(per[1], 8);
	assert_int_equal(per[2], 3);
	assert_int_equal(per[3], 5);
	assert_true(per[4] > 20 && per[5] > 30 && per[6] > 40);
	assert_string_equal(pam_config_sections(), "server rt dds log plant safety can");
}

/* every key's default (a path's is '') and every enum name taken */
static void test_defaults_and_names(void **state)
{
	(void)state;
	struct pam_config_key k;
	for (size_t i = 0; pam_config_key_at(i, &k) == 0; i++) {
		const char *v = k.type == PAM_CONFIG_PATH ? "" : k.default_text;
		if (pam_config_check(k.section, k.key, v, msg, sizeof msg) != 0)
			fail_msg("[%s] %s: default '%s' refused: %s", k.section, k.key, v, msg);
		if (k.type != PAM_CONFIG_ENUM)
			continue;
		char names[128], *save = NULL;
		snprintf(names, sizeof names, "%s", k.names);
		for (char *w = strtok_r(names, "|", &save); w; w = strtok_r(NULL, "|", &save))
			if (pam_config_check(k.section, k.key, w, msg, sizeof msg) != 0)
				fail_msg("[%s] %s = %s refused: %s", k.section, k.key, w, msg);
		assert_int_equal(pam_config_check(k.section, k.key, "no-such-name", msg, sizeof msg), -1);
		assert_non_null(strstr(msg, k.key));
	}
	struct server_config c;
	pam_config_defaults(&c);
	assert_int_equal(c.mode, HIL_MODE_SIM);
	assert_true(c.rate_hz == 1000.0 && c.status_hz == 10.0 && c.seed == 1);
	assert_int_equal(c.priority, 80);
	assert_true(c.lock_memory && c.safety_enabled && !c.insecure);
	assert_true(c.params.manip.load_kg == 30.0);
	assert_int_equal(pam_config_find("server", "rate_hz", &k, msg, sizeof msg), 0);
	assert_string_equal(k.default_text, "1000");
	assert_string_equal(k.bound, "[100, 10000] Hz");
	assert_int_equal(pam_config_find("server", "command_max_age_ms", &k, msg, sizeof msg), 0);
	assert_string_equal(k.unit, "ms");
	assert_int_equal(pam_config_find("plant", "n", &k, msg, sizeof msg), 0); /* alias */
	assert_string_equal(k.key, "gas_index");
}

static void expect_refused(const struct pam_config_key *k, double v)
{
	if (pam_config_check_number(k->section, k->key, v, msg, sizeof msg) == 0)
		fail_msg("[%s] %s = %.17g taken, bound %s", k->section, k->key, v, k->bound);
	if (strstr(msg, k->key) == NULL || strstr(msg, k->bound) == NULL)
		fail_msg("[%s] %s = %.17g: message '%s' lacks the key or the bound '%s'", k->section,
			 k->key, v, msg, k->bound);
}

static void expect_taken(const struct pam_config_key *k, double v)
{
	if (pam_config_check_number(k->section, k->key, v, msg, sizeof msg) != 0)
		fail_msg("[%s] %s = %.17g refused: %s", k->section, k->key, v, msg);
}

/* a step beyond a bound: the next integer, or a relative 1e-6 */
static double beyond(const struct pam_config_key *k, double b, double dir)
{
	if (k->type == PAM_CONFIG_INTEGER)
		return b + dir;
	return b + dir * (b != 0.0 ? fabs(b) * 1e-6 : 1e-6);
}

static void test_bounds(void **state)
{
	(void)state;
	struct pam_config_key k;
	unsigned sides = 0;
	for (size_t i = 0; pam_config_key_at(i, &k) == 0; i++) {
		if (k.type != PAM_CONFIG_NUMBER && k.type != PAM_CONFIG_INTEGER)
			continue;
		if (!strcmp(k.key, "seed"))
			continue; /* [0, 2^63): beyond a double's integers, test_seed */
		if (isfinite(k.min)) {
			if (k.min_open) {
				expect_refused(&k, k.min);
			} else {
				expect_taken(&k, k.min);
				expect_refused(&k, beyond(&k, k.min, -1));
			}
			sides++;
		}
		if (isfinite(k.max)) {
			if (k.max_open)
				expect_refused(&k, k.max);
			else if (!bound_depends_on_others(&k, true))
				expect_taken(&k, k.max);
			expect_refused(&k, beyond(&k, k.max, +1));
			sides++;
		}
		if (k.type == PAM_CONFIG_INTEGER && isfinite(k.min) && isfinite(k.max) && k.max > k.min) {
			char t[48];
			text_of(k.min + 0.5, t, sizeof t);
			assert_int_equal(pam_config_check(k.section, k.key, t, msg, sizeof msg), -1);
		}
	}
	assert_true(sides > 150);
}

static void test_seed(void **state)
{
	(void)state;
	assert_int_equal(pam_config_check("server", "seed", "9223372036854775807", msg, sizeof msg), 0);
	assert_int_equal(pam_config_check("server", "seed", "0", msg, sizeof msg), 0);
	assert_int_equal(pam_config_check("server", "seed", "9223372036854775808", msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "seed = '9223372036854775808': must be an integer in [0, 2^63)"));
	assert_int_equal(pam_config_check("server", "seed", "-1", msg, sizeof msg), -1);
}

static void test_unknown(void **state)
{
	(void)state;
	struct pam_config_key k;
	assert_int_equal(pam_config_find("warp", "speed", &k, msg, sizeof msg), -1);
	assert_string_equal(msg, "unknown section [warp] (sections: server rt dds log plant safety can)");
	assert_int_equal(pam_config_find("server", "bogus", &k, msg, sizeof msg), -1);
	assert_string_equal(msg, "[server] unknown key 'bogus' (pamhild --describe-config lists them)");
	assert_int_equal(pam_config_find("can", "bogus", &k, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "[can] unknown key 'bogus'"));
	const char *const sections[] = {"server", "rt", "dds", "log", "plant", "safety", "can", "warp"};
	for (size_t i = 0; i < sizeof sections / sizeof sections[0]; i++) {
		assert_int_equal(pam_config_check(sections[i], "no_such_key", "1", msg, sizeof msg), -1);
		if (strstr(msg, "no_such_key") == NULL && strstr(msg, "[warp]") == NULL)
			fail_msg("[%s] no_such_key: '%s' names neither", sections[i], msg);
	}
}

static void test_apply(void **state)
{
	(void)state;
	static struct server_config c, before;
	pam_config_defaults(&c);
	assert_int_equal(pam_config_apply(&c, "server", "rate_hz", "500", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "server", "command_max_age_ms", "20", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "server", "mode", "lockstep", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "rt", "lockstep_thread", "rt", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "plant", "m", "20", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "safety", "v_max_m_s", "4.5", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "safety", "enabled", "off", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "can", "node_id", "5", msg, sizeof msg), 0);
	assert_int_equal(pam_config_apply(&c, "log", "record", "/tmp/r.mcap", msg, sizeof msg), 0);
	assert_true(c.rate_hz == 500.0 && c.command_max_age_s == 0.02);
	assert_int_equal(c.mode, HIL_MODE_LOCKSTEP);
	assert_int_equal(c.lockstep_thread, LOCKSTEP_THREAD_RT);
	assert_true(c.params.manip.load_kg == 20.0 && c.safety.v_max_m_s == 4.5);
	assert_false(c.safety_enabled);
	assert_int_equal(c.can.node_id, 5);
	assert_string_equal(c.record_path, "/tmp/r.mcap");
	/* a refused value leaves the struct as it was */
	before = c;
	assert_int_equal(pam_config_apply(&c, "server", "rate_hz", "20000", msg, sizeof msg), -1);
	assert_string_equal(msg, "[server] rate_hz = 20000: must be a number in [100, 10000] Hz");
	assert_int_equal(pam_config_apply(&c, "plant", "m", "-5", msg, sizeof msg), -1);
	assert_string_equal(msg, "[plant] m = -5 kg: must be in [0, 10000] kg");
	assert_int_equal(pam_config_apply(&c, "safety", "watchdog_timeout_s", "100", msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "watchdog_timeout_s"));
	assert_int_equal(memcmp(&c, &before, sizeof c), 0);
}

static void test_rules(void **state)
{
	(void)state;
	static struct server_config c;
	pam_config_defaults(&c);
	assert_true(pam_config_initial_x_max_m(&c.params) == 0.25 * 1.4);
	assert_true(fabs(pam_config_initial_pressure_max_MPa_gauge(&c.params) - 0.6) < 1e-12);
	c.initial_x_m = 0.35;
	assert_int_equal(pam_config_check_initial_state(&c, msg, sizeof msg), 0);
	c.initial_x_m = 0.36;
	assert_int_equal(pam_config_check_initial_state(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "[server] initial_x_m = 0.36: must be in [0, 0.35] m"));
	c.initial_x_m = 0.0;
	c.initial_pressure_MPa_gauge = 0.7;
	assert_int_equal(pam_config_check_initial_state(&c, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "initial_pressure_MPa_gauge = 0.7: must be in [0, 0.6] MPa"));
	c.initial_pressure_MPa_gauge = 0.0;
	assert_int_equal(pam_config_check_threads(&c, 2, msg, sizeof msg), 0);
	c.comms_priority = 80;
	assert_int_equal(pam_config_check_threads(&c, 2, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "comms_priority = 80: must be below the RT thread's priority 80"));
	c.comms_priority = 0;
	c.cpu = 2;
	assert_int_equal(pam_config_check_threads(&c, 2, msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "this machine has cores 0..1"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_listing),
		cmocka_unit_test(test_defaults_and_names),
		cmocka_unit_test(test_bounds),
		cmocka_unit_test(test_seed),
		cmocka_unit_test(test_unknown),
		cmocka_unit_test(test_apply),
		cmocka_unit_test(test_rules),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
