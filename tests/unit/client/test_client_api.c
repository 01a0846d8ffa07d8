/* test_client_api.c - libpamhil-client without a server: every refusal is
 * -1 (or NULL) with one line naming the field and its bound, or what did
 * not come within which timeout; nothing is sent for a bad argument. The
 * session runs on a DDS domain no server uses (CYCLONEDDS_URI: loopback). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>

#include <pamhil/client.h>

#define DOMAIN 89

static struct pamhil_client *c;

static int open_session(void **state)
{
	(void)state;
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.domain = DOMAIN;
	o.timeout_s = 0.2;
	char err[256] = "";
	c = pamhil_client_open(&o, err, sizeof err);
	assert_non_null(c);
	assert_string_equal(pamhil_client_error(c), "");
	return 0;
}

static int close_session(void **state)
{
	(void)state;
	pamhil_client_close(c);
	c = NULL;
	return 0;
}

static void test_defaults_and_version(void **state)
{
	(void)state;
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	assert_int_equal(o.domain, 0);
	assert_int_equal(o.rig_id, 1);
	assert_null(o.security);
	assert_true(o.timeout_s == 5.0);
	assert_string_equal(pamhil_client_version(), "0.1.0");
}

static void test_bad_options(void **state)
{
	(void)state;
	char err[256];
	struct pamhil_client_options o = PAMHIL_CLIENT_OPTIONS_INIT;
	o.timeout_s = 0.0;
	assert_null(pamhil_client_open(&o, err, sizeof err));
	assert_string_equal(err, "pamhil_client_options.timeout_s = 0: must be in (0, 3600] s");
	o.timeout_s = NAN;
	assert_null(pamhil_client_open(&o, err, sizeof err));
	assert_non_null(strstr(err, "timeout_s = nan"));
	o = (struct pamhil_client_options)PAMHIL_CLIENT_OPTIONS_INIT;
	o.domain = 300;
	assert_null(pamhil_client_open(&o, err, sizeof err));
	assert_string_equal(err, "pamhil_client_options.domain = 300: must be in [0, 232]");
	o.domain = DOMAIN;
	o.security = "/nonexistent-pamhil-keys/controller";
	assert_null(pamhil_client_open(&o, err, sizeof err));
	assert_true(strlen(err) > 0 && strchr(err, '\n') == NULL);
	assert_null(pamhil_client_open(&o, NULL, 0)); /* no buffer: no write */
}

static void test_bad_arguments(void **state)
{
	(void)state;
	assert_int_equal(pamhil_client_valve(c, 4, 0.0), -1);
	assert_string_equal(pamhil_client_error(c), "valve mode = 4: must be 0..3 (EXHAUST, HOLD, FILL, PROPORTIONAL)");
	assert_int_equal(pamhil_client_valve(c, PAMHIL_VALVE_PROPORTIONAL, 1.5), -1);
	assert_string_equal(pamhil_client_error(c), "valve u = 1.5: must be in [-1, 1]");
	assert_int_equal(pamhil_client_valve(c, PAMHIL_VALVE_PROPORTIONAL, NAN), -1);
	assert_int_equal(pamhil_client_operator_force(c, INFINITY), -1);
	assert_non_null(strstr(pamhil_client_error(c), "operator force_N = inf"));
	assert_int_equal(pamhil_client_disturb(c, PAMHIL_FAULT_KIND_COUNT, -1, 0, 0), -1);
	assert_string_equal(pamhil_client_error(c), "disturbance kind = 8: must be 0..7 (PAMHIL_FAULT_*)");
	assert_int_equal(pamhil_client_disturb(c, PAMHIL_FAULT_SENSOR_BIAS, -1, 0, 5), -1);
	assert_string_equal(pamhil_client_error(c), "disturbance channel = 5: must be 0 (pressure) or 1 (position)");
	assert_int_equal(pamhil_client_server_command(c, 9, NULL, 1.0, NULL), -1);
	assert_string_equal(pamhil_client_error(c), "server command kind = 9: must be 0..3 (PAMHIL_SERVER_*)");
	char big[300];
	memset(big, 'a', sizeof big - 1);
	big[sizeof big - 1] = '\0';
	assert_int_equal(pamhil_client_server_command(c, PAMHIL_SERVER_RECORD_START, big, 1.0, NULL), -1);
	assert_string_equal(pamhil_client_error(c), "server command arg: 299 bytes, must be <= 256");
	struct pamhil_state s;
	assert_int_equal(pamhil_client_step(c, 0, &s), -1);
	assert_string_equal(pamhil_client_error(c), "step periods = 0: must be in [1, 100000]");
	assert_int_equal(pamhil_client_run_lockstep(c, 1, NULL, NULL), -1);
}

/* no server on the domain: each wait ends at its timeout and says so */
static void test_no_server(void **state)
{
	(void)state;
	struct pamhil_status st;
	struct pamhil_state s;
	struct pamhil_safety_event ev;
	struct pamhil_reference r;
	assert_int_equal(pamhil_client_mode(c), -1);
	assert_int_equal(pamhil_client_wait_server(c, 0.1, &st), -1);
	assert_string_equal(pamhil_client_error(c),
			    "no ServerStatus of rig 1 on DDS domain 89 within 0.1 s (is pamhild running?)");
	assert_int_equal(pamhil_client_latest(c, 0.05, &s), -1);
	assert_string_equal(pamhil_client_error(c), "no PlantState of rig 1 within 0.050 s");
	assert_int_equal(pamhil_client_last_event(c, &ev), -1);
	assert_string_equal(pamhil_client_error(c), "no SafetyEvent received from rig 1");
	assert_int_equal(pamhil_client_reference(c, &r), -1);
	assert_int_equal(pamhil_client_valve(c, PAMHIL_VALVE_HOLD, 0.0), -1); /* the mode is not known */
	assert_non_null(strstr(pamhil_client_error(c), "no ServerStatus"));
	assert_int_equal(pamhil_client_step(c, 1, &s), -1);
	assert_non_null(strstr(pamhil_client_error(c), "no ServerStatus"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_defaults_and_version),
		cmocka_unit_test(test_bad_options),
		cmocka_unit_test_setup_teardown(test_bad_arguments, open_session, close_session),
		cmocka_unit_test_setup_teardown(test_no_server, open_session, close_session),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
