/* test_config.c - pamhild's configuration: defaults, an INI file, flags
 * that override it, and every kind of bad value rejected with the file and
 * line (or flag), the key and its bound. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "config.h"

static struct config_builder b;
static struct server_config cfg;
static char msg[512];
static char path[64];

static void write_ini(const char *text)
{
	strcpy(path, "/tmp/pamhil-test-config-XXXXXX");
	int fd = mkstemp(path);
	assert_true(fd >= 0);
	assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
	close(fd);
}

static int build_from(const char *text)
{
	config_builder_init(&b);
	write_ini(text);
	int rc = config_builder_read_file(&b, path, msg, sizeof msg);
	if (rc == 0)
		rc = config_build(&b, &cfg, msg, sizeof msg);
	unlink(path);
	return rc;
}

#define EXPECT_ERROR(text, fragment)                                                   \
	do {                                                                           \
		assert_int_equal(build_from(text), -1);                                \
		if (strstr(msg, (fragment)) == NULL)                                   \
			fail_msg("message '%s' lacks '%s'", msg, (fragment));           \
	} while (0)

static void test_defaults(void **state)
{
	(void)state;
	config_builder_init(&b);
	assert_int_equal(config_build(&b, &cfg, msg, sizeof msg), 0);
	assert_int_equal(cfg.mode, HIL_MODE_SIM);
	assert_true(cfg.rate_hz == 1000.0);
	assert_int_equal(cfg.priority, 80);
	assert_true(cfg.safety_enabled);
	assert_true(cfg.params.manip.load_kg == 30.0); /* Table 5 */
	assert_true(cfg.safety.period_s == 1e-3);
	assert_true(cfg.safety.model.nominal_load_kg == 30.0);
}

static void test_file_and_override(void **state)
{
	(void)state;
	config_builder_init(&b);
	write_ini("; a comment\n[server]\nmode = lockstep\nrate_hz = 2000\n\n[plant]\nm = 20\nK = 4\n"
		  "[safety]\nv_max_m_s = 4.5\n[rt]\ncpu = -1\n");
	assert_int_equal(config_builder_read_file(&b, path, msg, sizeof msg), 0);
	unlink(path);
	/* a flag after the file wins */
	assert_int_equal(config_builder_add(&b, "server", "rate_hz", "500", "--rate", msg, sizeof msg), 0);
	assert_int_equal(config_build(&b, &cfg, msg, sizeof msg), 0);
	assert_int_equal(cfg.mode, HIL_MODE_LOCKSTEP);
	assert_true(cfg.rate_hz == 500.0);
	assert_true(cfg.params.manip.load_kg == 20.0);
	assert_true(cfg.params.manip.K == 4.0);
	assert_true(cfg.safety.v_max_m_s == 4.5);
	assert_true(cfg.safety.period_s == 1.0 / 500.0); /* safety defaults follow the rate */
	assert_true(cfg.safety.model.K == 4.0);           /* and the plant */
	assert_int_equal(cfg.cpu, -1);
}

static void test_bad_values(void **state)
{
	(void)state;
	EXPECT_ERROR("[server]\nrate_hz = 20000\n", "rate_hz = 20000: must be a number in [100, 10000] Hz");
	EXPECT_ERROR("[server]\nrate_hz = fast\n", "not a number");
	EXPECT_ERROR("[server]\nmode = turbo\n", "must be one of sim|lockstep|rig");
	EXPECT_ERROR("[rt]\npriority = 0\n", "priority = 0: must be an integer in [1, 99]");
	EXPECT_ERROR("[rt]\npriority = 50.5\n", "must be an integer");
	EXPECT_ERROR("[rt]\nrequire_rt = maybe\n", "must be true or false");
	EXPECT_ERROR("[dds]\ndomain = 300\n", "domain = 300");
	EXPECT_ERROR("[server]\nrate_hz = 1000\nbogus = 1\n", ":3: [server] unknown key 'bogus'");
	EXPECT_ERROR("[warp]\nspeed = 9\n", "unknown section [warp]");
	EXPECT_ERROR("[plant]\nL0 = -1\n", "[plant] ");
	EXPECT_ERROR("[plant]\nm = nan\n", "[plant] ");
	EXPECT_ERROR("[safety]\nno_such_key = 1\n", "[safety] ");
	EXPECT_ERROR("[rt]\ncpu = 512\n", "cores 0..");
	EXPECT_ERROR("[rt]\npriority = 50\ncomms_priority = 60\n", "must be below the RT thread's priority 50");
	EXPECT_ERROR("[rt]\ncomms_priority = 99\n", "comms_priority = 99: must be an integer in [0, 98]");
	EXPECT_ERROR("[server]\nmode = rig\n", "mode rig refuses to run without DDS Security");
	EXPECT_ERROR("[server]\nmode = rig\n[can]\niface = vcan0\n", "mode rig refuses to run without DDS Security");
	EXPECT_ERROR("[server]\nmode = rig\n[dds]\ninsecure = true\n", "needs a CAN interface");
	EXPECT_ERROR("[server]\nmode = rig\n[dds]\nsecurity = k/rig1\n", "needs a CAN interface");
	EXPECT_ERROR("[dds]\ninsecure = maybe\n", "must be true or false");
	EXPECT_ERROR("this is not ini\n", "not an INI line");
	EXPECT_ERROR("rate_hz = 100\n", "outside any [section]");
}

static void test_missing_file(void **state)
{
	(void)state;
	config_builder_init(&b);
	assert_int_equal(config_builder_read_file(&b, "/nonexistent/pamhild.ini", msg, sizeof msg), -1);
	assert_non_null(strstr(msg, "/nonexistent/pamhild.ini"));
}

/* [server] stimulus, seed, initial_x_m, initial_pressure_MPa_gauge: the
 * default start is the plant's rest; the initial state is bounded by the
 * plant's own x_max and p_S, the seed by [0, 2^63) exactly */
static void test_bench_keys(void **state)
{
	(void)state;
	config_builder_init(&b);
	assert_int_equal(config_build(&b, &cfg, msg, sizeof msg), 0);
	assert_true(cfg.seed == 1 && cfg.initial_x_m == 0.0 && cfg.initial_pressure_MPa_gauge == 0.0);
	assert_string_equal(cfg.stimulus_path, "");
	assert_int_equal(build_from("[server]\nstimulus = /tmp/s.csv\nseed = 9223372036854775807\n"
				    "initial_x_m = 0.1\ninitial_pressure_MPa_gauge = 0.3\n"), 0);
	assert_string_equal(cfg.stimulus_path, "/tmp/s.csv");
	assert_true(cfg.seed == UINT64_C(9223372036854775807));
	assert_true(cfg.initial_x_m == 0.1 && cfg.initial_pressure_MPa_gauge == 0.3);
	EXPECT_ERROR("[server]\nseed = 9223372036854775808\n", "seed = '9223372036854775808': must be an integer in [0, 2^63)");
	EXPECT_ERROR("[server]\nseed = -1\n", "must be an integer in [0, 2^63)");
	EXPECT_ERROR("[server]\nseed = 1.5\n", "must be an integer in [0, 2^63)");
	EXPECT_ERROR("[server]\ninitial_x_m = 0.5\n", "[server] initial_x_m = 0.5: must be in [0, 0.35] m");
	EXPECT_ERROR("[server]\ninitial_x_m = -0.1\n", "must be a number in [0, max_contraction L0] m");
	EXPECT_ERROR("[plant]\np_S = 0.4\n[server]\ninitial_pressure_MPa_gauge = 0.5\n",
		     "[server] initial_pressure_MPa_gauge = 0.5: must be in [0, 0.4] MPa");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults),
		cmocka_unit_test(test_file_and_override),
		cmocka_unit_test(test_bad_values),
		cmocka_unit_test(test_missing_file),
		cmocka_unit_test(test_bench_keys),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
