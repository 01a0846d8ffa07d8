/* test_emu_faults.c - pamrig-emu's fault commands: the text forms of the
 * command line and stdin parse to the right kind, channel, value and time,
 * and bad ones are rejected with a message naming the bad part. Suite
 * "canframe". */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "emu_faults.h"

static struct pam_emu_fault ok(const char *text)
{
	struct pam_emu_fault f;
	char msg[200];
	if (pam_emu_fault_parse(text, &f, msg, sizeof msg))
		fail_msg("\"%s\" rejected: %s", text, msg);
	return f;
}

static void bad(const char *text, const char *needle)
{
	struct pam_emu_fault f = { .kind = 99 };
	char msg[200];
	assert_int_equal(pam_emu_fault_parse(text, &f, msg, sizeof msg), -1);
	if (!strstr(msg, needle))
		fail_msg("\"%s\": message \"%s\" lacks \"%s\"", text, msg, needle);
	assert_int_equal(f.kind, 99);
}

static void test_parse(void **state)
{
	(void)state;
	struct pam_emu_fault f = ok("3.0:heartbeat-stop");
	assert_true(f.timed);
	assert_true(f.t_s == 3.0);
	assert_int_equal(f.kind, PAM_EMU_HEARTBEAT_STOP);
	f = ok("  heartbeat-resume \n");
	assert_false(f.timed);
	assert_int_equal(f.kind, PAM_EMU_HEARTBEAT_RESUME);
	f = ok("2.5:sensor-bias:pressure:20000");
	assert_int_equal(f.kind, PAM_EMU_SENSOR_BIAS);
	assert_int_equal(f.channel, PAM_EMU_CH_PRESSURE);
	assert_true(f.value == 20000);
	f = ok("sensor-stuck:position");
	assert_int_equal(f.channel, PAM_EMU_CH_POSITION);
	f = ok("1.5:bus-off:0.3");
	assert_int_equal(f.kind, PAM_EMU_BUS_OFF);
	assert_true(f.value == 0.3);
	f = ok("bus-off");
	assert_true(f.value == 0.5); /* default */
	f = ok("emcy:0x8130");
	assert_true(f.value == 0x8130);
	f = ok("error-burst");
	assert_true(f.value == 20);
	f = ok("0:load:12.5");
	assert_int_equal(f.kind, PAM_EMU_LOAD);
	assert_true(f.value == 12.5);
	f = ok("leak:1e-6");
	assert_true(f.value == 1e-6);
	for (int k = 0; k < PAM_EMU_FAULT_COUNT; k++)
		assert_string_not_equal(pam_emu_fault_name(k), "invalid");
}

static void test_reject(void **state)
{
	(void)state;
	bad("", "empty");
	bad("3.0:", "no kind");
	bad("3.0:explode", "fault kind \"explode\": unknown");
	bad("-1:reset", "time -1 s must be >= 0");
	bad("sensor-bias:temperature:3", "channel \"temperature\" must be pressure or position");
	bad("sensor-bias:pressure", "takes :pressure|position:VALUE");
	bad("sensor-bias:pressure:abc", "\"abc\" is not a number");
	bad("reset:1", "takes no argument");
	bad("bus-off:100", "100 must be 0..60");
	bad("leak:-1", "must be 0..0.001");
	bad("error-burst:2.5", "must be an integer");
	bad("emcy:70000", "must be 0..65535");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_parse),
		cmocka_unit_test(test_reject),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
