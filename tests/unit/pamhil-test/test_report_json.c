/* test_report_json.c - the JSON report and verdicts.json written and read
 * back: every field the same (doubles bit for bit, NaN as null), appended
 * to what is already there; a malformed report is one message naming where. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "report.h"
#include "synthetic_results.h"

static char path[64];

static int setup(void **state)
{
	(void)state;
	snprintf(path, sizeof path, "/tmp/test_report_json.%d.json", (int)getpid());
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	unlink(path);
	return 0;
}

static void same_num(double a, double b)
{
	if (!((isnan(a) && isnan(b)) || a == b))
		fail_msg("%.17g != %.17g", a, b);
}

/* the error text as the JSON keeps it: a stray byte is U+FFFD */
static void fixed_utf8(char *s, size_t len)
{
	char *bad = strchr(s, '\xFF');
	if (bad == NULL)
		return;
	memmove(bad + 3, bad + 1, strlen(bad + 1) + 1);
	memcpy(bad, "\xEF\xBF\xBD", 3);
	assert_true(strlen(s) < len);
}

static void same_case(const struct case_result *a, const struct case_result *b)
{
	assert_string_equal(a->suite, b->suite);
	assert_string_equal(a->name, b->name);
	assert_string_equal(a->file, b->file);
	assert_int_equal(a->status, b->status);
	char err[sizeof a->error];
	memcpy(err, a->error, sizeof err);
	fixed_utf8(err, sizeof err);
	assert_string_equal(err, b->error);
	same_num(a->wall_s, b->wall_s);
	same_num(a->plant_s, b->plant_s);
	assert_true(a->seed == b->seed);
	assert_int_equal(a->n_params, b->n_params);
	for (size_t i = 0; i < a->n_params; i++) {
		assert_string_equal(a->param_name[i], b->param_name[i]);
		same_num(a->param_value[i], b->param_value[i]);
	}
	assert_string_equal(a->recording, b->recording);
	assert_string_equal(a->server_log, b->server_log);
	assert_string_equal(a->controller_log, b->controller_log);
	assert_string_equal(a->plot, b->plot);
	assert_int_equal(a->n_verdicts, b->n_verdicts);
	for (size_t i = 0; i < a->n_verdicts; i++) {
		const struct verdict *x = &a->verdicts[i], *y = &b->verdicts[i];
		assert_string_equal(x->name, y->name);
		assert_int_equal(x->kind, y->kind);
		assert_int_equal(x->status, y->status);
		same_num(x->measured, y->measured);
		same_num(x->bound, y->bound);
		same_num(x->first_fail_s, y->first_fail_s);
		assert_string_equal(x->message, y->message);
	}
}

static void free_all(struct case_result *r, size_t n)
{
	for (size_t i = 0; i < n; i++)
		case_result_free(&r[i]);
	free(r);
}

static void test_report_round_trip(void **state)
{
	(void)state;
	struct case_result *r;
	size_t n;
	synthetic_results(&r, &n);
	char err[512];
	assert_int_equal(report_write_json(path, r, n, 4.1, err, sizeof err), 0);

	/* appended after what is there, wall times added */
	struct case_result *back = NULL;
	size_t nb = 0;
	double wall = 0.0;
	assert_int_equal(report_read_json(path, &back, &nb, &wall, err, sizeof err), 0);
	assert_int_equal(report_read_json(path, &back, &nb, &wall, err, sizeof err), 0);
	assert_int_equal(nb, 2 * n);
	same_num(wall, 4.1 + 4.1);
	for (size_t i = 0; i < n; i++) {
		same_case(&r[i], &back[i]);
		same_case(&r[i], &back[n + i]);
	}
	free_all(back, nb);

	/* the summary counts, NaN as null, the format's fixed fields */
	FILE *f = fopen(path, "r");
	char text[1 << 16];
	size_t got = fread(text, 1, sizeof text - 1, f);
	fclose(f);
	text[got] = '\0';
	assert_non_null(strstr(text, "\"tool\": \"pamhil-test\""));
	assert_non_null(strstr(text, "\"format\": 1"));
	assert_non_null(strstr(text, "\"cases\": 5"));
	assert_non_null(strstr(text, "\"passed\": 1"));
	assert_non_null(strstr(text, "\"failed\": 2"));
	assert_non_null(strstr(text, "\"errors\": 2"));
	assert_non_null(strstr(text, "\"first_fail_s\": null"));
	assert_non_null(strstr(text, "\"plot\": null"));
	assert_non_null(strstr(text, "\"error\": null"));
	free_all(r, n);
}

static void test_case_file_round_trip(void **state)
{
	(void)state;
	struct case_result *r;
	size_t n;
	synthetic_results(&r, &n);
	char err[512];
	for (size_t i = 0; i < n; i++) {
		struct case_result b;
		assert_int_equal(report_write_case(path, &r[i], err, sizeof err), 0);
		assert_int_equal(report_read_case(path, &b, err, sizeof err), 0);
		same_case(&r[i], &b);
		case_result_free(&b);
	}
	free_all(r, n);
}

static void bad_report(const char *text, const char *want)
{
	FILE *f = fopen(path, "w");
	fputs(text, f);
	fclose(f);
	struct case_result *r = NULL;
	size_t n = 0;
	double wall = 0.0;
	char err[512] = "";
	assert_int_equal(report_read_json(path, &r, &n, &wall, err, sizeof err), -1);
	assert_int_equal(n, 0);
	assert_null(r);
	if (strstr(err, want) == NULL || strncmp(err, path, strlen(path)) != 0)
		fail_msg("got \"%s\", want \"%s\"", err, want);
}

#define CASE_OK "{\"suite\": \"s\", \"name\": \"n\", \"file\": \"f\", \"status\": \"pass\", " \
		"\"seed\": 1, \"wall_s\": 0.5, \"plant_s\": 1, \"params\": {}, " \
		"\"artifacts\": {\"recording\": null, \"server_log\": null, " \
		"\"controller_log\": null, \"plot\": null}, \"error\": null, \"expectations\": [%s]}"
#define HEAD "{\"tool\": \"pamhil-test\", \"format\": 1, \"summary\": {\"wall_s\": 1}, \"cases\": "

static void test_malformed(void **state)
{
	(void)state;
	char buf[2048];
	bad_report("{\"tool\": ", ":1:9: ");
	bad_report("{\"tool\": \"other\", \"format\": 1}", ": tool: expected \"pamhil-test\"");
	bad_report("{\"tool\": \"pamhil-test\", \"format\": 2}", ": format: expected 1");
	bad_report(HEAD "{}}", ": cases: expected an array");
	snprintf(buf, sizeof buf, HEAD "[" CASE_OK ", 3]}", "");
	bad_report(buf, ": cases[1]: expected an object");
	snprintf(buf, sizeof buf, HEAD "[" CASE_OK "]}",
		 "{\"name\": \"x\", \"kind\": \"settle\", \"status\": \"passed\", \"measured\": 1, "
		 "\"bound\": 1, \"first_fail_s\": null, \"message\": \"\"}");
	bad_report(buf, ": cases[0].expectations[0].status: \"passed\": expected \"pass\", \"fail\" or \"error\"");
	snprintf(buf, sizeof buf, HEAD "[" CASE_OK "]}",
		 "{\"name\": \"x\", \"kind\": \"settled\", \"status\": \"pass\", \"measured\": 1, "
		 "\"bound\": 1, \"first_fail_s\": null, \"message\": \"\"}");
	bad_report(buf, ": cases[0].expectations[0].kind: \"settled\": not an expectation kind");
	snprintf(buf, sizeof buf, HEAD "[" CASE_OK "]}",
		 "{\"name\": \"x\", \"kind\": \"settle\", \"status\": \"pass\", \"measured\": \"1\", "
		 "\"bound\": 1, \"first_fail_s\": null, \"message\": \"\"}");
	bad_report(buf, ": cases[0].expectations[0].measured: expected a number or null");
	snprintf(buf, sizeof buf, HEAD "[" CASE_OK "]}",
		 "{\"kind\": \"settle\", \"status\": \"pass\", \"measured\": 1, "
		 "\"bound\": 1, \"first_fail_s\": null, \"message\": \"\"}");
	bad_report(buf, ": cases[0].expectations[0].name: missing");
	/* a good one reads */
	snprintf(buf, sizeof buf, HEAD "[" CASE_OK "]}", "");
	FILE *f = fopen(path, "w");
	fputs(buf, f);
	fclose(f);
	struct case_result *r = NULL;
	size_t n = 0;
	double wall = 0.0;
	char err[512];
	assert_int_equal(report_read_json(path, &r, &n, &wall, err, sizeof err), 0);
	assert_int_equal(n, 1);
	assert_true(r[0].plant_s == 1.0 && wall == 1.0);
	free_all(r, n);
	assert_int_equal(report_read_json("/nonexistent/r.json", &r, &n, &wall, err, sizeof err), -1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_report_round_trip, setup, teardown),
		cmocka_unit_test_setup_teardown(test_case_file_round_trip, setup, teardown),
		cmocka_unit_test_setup_teardown(test_malformed, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
