/* test_record_name.c - the file name of a RECORD_START (record_name.h):
 * plain names of the set with .csv or .mcap accepted; a path ('/'
 * anywhere), '.', '..', a leading '.', '..' anywhere, an empty name, one longer than the
 * bound, a byte outside the set (space, control, non-ASCII), a black-box
 * name and a name without the extension refused, each with one line naming
 * ServerCommand.arg and the rule; the message shows only printable ASCII.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "record_name.h"

static char msg[200];

static void refused(const char *name, const char *fragment)
{
	msg[0] = '\0';
	if (record_name_check(name, msg, sizeof msg))
		fail_msg("'%s' accepted", name);
	if (strncmp(msg, "ServerCommand.arg = \"", 21) != 0 || strchr(msg, '\n') != NULL)
		fail_msg("'%s': message '%s' does not name ServerCommand.arg on one line", name, msg);
	if (strstr(msg, fragment) == NULL)
		fail_msg("'%s': message '%s' lacks '%s'", name, msg, fragment);
	for (const char *p = msg; *p != '\0'; p++)
		assert_true(*p >= 0x20 && *p < 0x7f);
}

static void test_accepted(void **state)
{
	(void)state;
	static const char *const good[] = {"x.csv", "run-1.csv", "lift_lower+2.MCAP", "a.b.mcap",
					   "Run.CSV", "x.y.csv", "blackbox.mcap", "2026-12-17T03.csv"};
	for (size_t i = 0; i < sizeof good / sizeof good[0]; i++)
		if (!record_name_check(good[i], msg, sizeof msg))
			fail_msg("'%s' refused: %s", good[i], msg);
	char longest[RECORD_NAME_MAX + 1];
	memset(longest, 'a', RECORD_NAME_MAX);
	memcpy(longest + RECORD_NAME_MAX - 4, ".csv", 5);
	assert_true(record_name_check(longest, msg, sizeof msg));
}

static void test_paths(void **state)
{
	(void)state;
	refused("/etc/x.csv", "not a path: no '/'");
	refused("../x.csv", "not a path: no '/'");
	refused("sub/x.csv", "not a path: no '/'");
	refused("x.csv/", "not a path: no '/'");
	refused("..", "must not start with '.'");
	refused(".", "must not start with '.'");
	refused(".x.csv", "must not start with '.'");
	refused("..csv", "must not start with '.'");
	refused("x..csv", "must not hold '..'");
	refused("a..b.mcap", "must not hold '..'");
}

static void test_shape(void **state)
{
	(void)state;
	refused("", "needs a file name (1..128 bytes)");
	char toolong[RECORD_NAME_MAX + 2];
	memset(toolong, 'a', RECORD_NAME_MAX + 1);
	memcpy(toolong + RECORD_NAME_MAX - 3, ".csv", 5);
	refused(toolong, "longer than 128 bytes");
	refused("x.txt", "must end in .csv or .mcap");
	refused("x", "must end in .csv or .mcap");
	refused("csv", "must end in .csv or .mcap");
	refused("x.csv.bak", "must end in .csv or .mcap");
	refused("blackbox-20261217T000000Z-watchdog.mcap", "the black box's");
	refused("a b.csv", "byte 2 (0x20)");
	refused("a\\b.csv", "byte 2 (0x5c)");
	refused("a\nb.csv", "byte 2 (0x0a)");
	refused("\xc3\xa9.csv", "byte 1 (0xc3)");
	refused("a*.csv", "byte 2 (0x2a)");
	/* shown with '?' for what is not printable */
	refused("a\x1b[2J.csv", "\"a?[2J.csv\"");
}

static void test_printable(void **state)
{
	(void)state;
	char out[8];
	record_name_printable("ab\x01\xffzzzzzzzz", out, sizeof out);
	assert_string_equal(out, "ab??zzz");
	record_name_printable("", out, sizeof out);
	assert_string_equal(out, "");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_accepted),
		cmocka_unit_test(test_paths),
		cmocka_unit_test(test_shape),
		cmocka_unit_test(test_printable),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
