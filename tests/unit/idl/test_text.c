/* test_text.c - the one UTF-8 check and JSON string writer
 * (idl/pamhil_text.h) on the edge cases: every boundary of every sequence
 * length, overlongs, surrogates, beyond U+10FFFF, stray and cut-short
 * bytes; escaping of quotes, backslashes and control characters; a buffer
 * too small.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "pamhil_text.h"

static size_t seq(const char *s, size_t n, uint32_t *cp)
{
	return pamhil_utf8_seq_len((const unsigned char *)s, n, cp);
}

static void test_well_formed(void **state)
{
	(void)state;
	static const struct {
		const char *s;
		size_t len;
		uint32_t cp;
	} ok[] = {
		{"\x00", 1, 0x0},	       {"\x7f", 1, 0x7f},		{"\xc2\x80", 2, 0x80},
		{"\xdf\xbf", 2, 0x7ff},	       {"\xe0\xa0\x80", 3, 0x800},	{"\xed\x9f\xbf", 3, 0xd7ff},
		{"\xee\x80\x80", 3, 0xe000},   {"\xef\xbf\xbd", 3, 0xfffd},	{"\xef\xbf\xbf", 3, 0xffff},
		{"\xf0\x90\x80\x80", 4, 0x10000}, {"\xf4\x8f\xbf\xbf", 4, 0x10ffff}, {"\xc3\xa9", 2, 0xe9},
	};
	for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
		uint32_t cp = 0xdeadbeef;
		assert_int_equal(seq(ok[i].s, ok[i].len, &cp), ok[i].len);
		assert_int_equal(cp, ok[i].cp);
	}
}

static void test_ill_formed(void **state)
{
	(void)state;
	static const struct {
		const char *s;
		size_t n;
	} bad[] = {
		{"\x80", 1},		 /* a continuation byte alone */
		{"\xbf", 1},		 {"\xc0\x80", 2}, /* overlong NUL */
		{"\xc1\xbf", 2},	 /* overlong 0x7f */
		{"\xe0\x80\x80", 3},	 /* overlong, 3 bytes */
		{"\xe0\x9f\xbf", 3},	 /* overlong 0x7ff */
		{"\xf0\x8f\xbf\xbf", 4}, /* overlong 0xffff */
		{"\xed\xa0\x80", 3},	 /* U+D800, a surrogate (bridge_codec.c let it through) */
		{"\xed\xbf\xbf", 3},	 /* U+DFFF */
		{"\xf4\x90\x80\x80", 4}, /* U+110000 */
		{"\xf5\x80\x80\x80", 4}, {"\xff", 1}, {"\xfe", 1},
		{"\xc3", 1},		 /* cut short */
		{"\xe2\x82", 2},	 {"\xf0\x9f\x98", 3}, {"\xc3\x28", 2}, /* a bad continuation */
		{"\xe2\x28\xa1", 3},
	};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
		assert_int_equal(seq(bad[i].s, bad[i].n, NULL), 0);
	assert_int_equal(seq("a", 0, NULL), 0);
	size_t at = 99;
	assert_true(pamhil_utf8_valid("ab\xc3\xa9", 4, &at));
	assert_false(pamhil_utf8_valid("ab\xed\xa0\x80z", 6, &at));
	assert_int_equal(at, 2);
	assert_false(pamhil_utf8_valid("\xc3", 1, &at));
	assert_int_equal(at, 0);
}

static void test_json_string(void **state)
{
	(void)state;
	char buf[128];
	const char in[] = "a\"b\\c\n\x01\x1f\x7f/\xc3\xa9\xed\xa0\x80z\xff";
	size_t n = pamhil_json_quote(buf, sizeof buf, in, sizeof in - 1);
	const char want[] = "\"a\\\"b\\\\c\\u000a\\u0001\\u001f\x7f/\xc3\xa9\\ufffd\\ufffd\\ufffdz\\ufffd\"";
	assert_string_equal(buf, want);
	assert_int_equal(n, strlen(want));
	/* up to a NUL inside n */
	assert_int_equal(pamhil_json_quote(buf, sizeof buf, "ab\0cd", 5), 4);
	assert_string_equal(buf, "\"ab\"");
	/* too small: cut short, NUL-terminated, the length it needs */
	assert_int_equal(pamhil_json_quote(buf, 4, "abcdef", 6), 8);
	assert_string_equal(buf, "\"ab");
	assert_int_equal(pamhil_json_quote(buf, 0, "abcdef", 6), 8);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_well_formed),
		cmocka_unit_test(test_ill_formed),
		cmocka_unit_test(test_json_string),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
