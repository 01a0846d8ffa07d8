/* test_stimulus.c - the stimulus lookup (server/core/hil_stimulus.c) and its
 * CSV loader (server/pamhild/stimulus_file.c): before the first row nothing,
 * linear between rows, a repeated time is a step, the last row holds, the
 * cursor rescans when time goes back and costs O(1) per query otherwise;
 * every bad file is one line FILE:LINE:COLUMN naming the field and bound. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "hil_stimulus.h"
#include "stimulus_file.h"

static const double T[] = {1.0, 2.0, 2.0, 4.0};
static const double P[] = {0.2, 0.4, 1.0, 0.0};
static const double V[] = {0.0, 0.2, 0.0, -0.5};
static const double F[] = {10.0, 20.0, -5.0, 5.0};
static const struct hil_stimulus STIM = {.n = 4, .t_s = T, .position_m = P, .velocity_m_s = V,
					 .force_N = F};

static struct hil_stimulus_value at(struct hil_stimulus_cursor *c, double t)
{
	struct hil_stimulus_value v;
	hil_stimulus_at(&STIM, c, t, 0.0, &v);
	return v;
}

static void test_pieces(void **state)
{
	(void)state;
	struct hil_stimulus_cursor c;
	hil_stimulus_cursor_init(&c);
	struct hil_stimulus_value v = at(&c, 0.5);
	assert_false(v.has_reference);
	assert_false(v.has_velocity);
	assert_true(v.force_N == 0.0); /* before the first row: no force */
	v = at(&c, 1.0);
	assert_true(v.has_reference && v.has_velocity);
	assert_true(v.position_m == 0.2 && v.force_N == 10.0);
	v = at(&c, 1.5); /* half way */
	assert_true(fabs(v.position_m - 0.3) < 1e-15 && fabs(v.velocity_m_s - 0.1) < 1e-15 &&
		    fabs(v.force_N - 15.0) < 1e-12);
	v = at(&c, nextafter(2.0, 0.0)); /* just before the step: the first row at 2 s */
	assert_true(fabs(v.position_m - 0.4) < 1e-12);
	v = at(&c, 2.0); /* the step: the later row holds from 2 s on */
	assert_true(v.position_m == 1.0 && v.velocity_m_s == 0.0 && v.force_N == -5.0);
	v = at(&c, 3.0);
	assert_true(fabs(v.position_m - 0.5) < 1e-15 && fabs(v.force_N - 0.0) < 1e-12);
	v = at(&c, 4.0);
	assert_true(v.position_m == 0.0 && v.velocity_m_s == -0.5 && v.force_N == 5.0);
	v = at(&c, 1e6); /* after the last row: it holds */
	assert_true(v.has_reference && v.position_m == 0.0 && v.force_N == 5.0);
	/* time goes back (a plant reset): the same values as the first time */
	v = at(&c, 0.0);
	assert_false(v.has_reference);
	v = at(&c, 1.5);
	assert_true(fabs(v.position_m - 0.3) < 1e-15);
}

static void test_slack_and_columns(void **state)
{
	(void)state;
	struct hil_stimulus_cursor c;
	struct hil_stimulus_value v;
	/* plant time as a sum of periods lands just short of a row: the slack
	 * lets the row count, the fraction clamps (no extrapolation back) */
	hil_stimulus_cursor_init(&c);
	hil_stimulus_at(&STIM, &c, 2.0 - 1e-13, 5e-4, &v);
	assert_true(v.position_m == 1.0);
	hil_stimulus_at(&STIM, &c, 1.0 - 1e-4, 5e-4, &v);
	assert_true(v.has_reference && v.position_m == 0.2); /* rescanned, clamped at row 0 */
	/* force only: no reference */
	const struct hil_stimulus force_only = {.n = 4, .t_s = T, .force_N = F};
	hil_stimulus_cursor_init(&c);
	hil_stimulus_at(&force_only, &c, 3.0, 0.0, &v);
	assert_false(v.has_reference);
	assert_true(fabs(v.force_N) < 1e-12);
	/* position without velocity */
	const struct hil_stimulus pos_only = {.n = 4, .t_s = T, .position_m = P};
	hil_stimulus_cursor_init(&c);
	hil_stimulus_at(&pos_only, &c, 3.0, 0.0, &v);
	assert_true(v.has_reference && !v.has_velocity && v.force_N == 0.0);
	/* one row */
	const struct hil_stimulus one = {.n = 1, .t_s = T, .position_m = P};
	hil_stimulus_cursor_init(&c);
	hil_stimulus_at(&one, &c, 0.99, 0.0, &v);
	assert_false(v.has_reference);
	hil_stimulus_at(&one, &c, 5.0, 0.0, &v);
	assert_true(v.has_reference && v.position_m == 0.2);
}

/* a million rows, a million periods: the cursor moves once per row */
static void test_cursor_is_amortised(void **state)
{
	(void)state;
	enum { N = 1000000 };
	static double t[N], p[N];
	for (size_t i = 0; i < N; i++) {
		t[i] = (double)i * 1e-3;
		p[i] = (double)(i % 1000) * 1e-3;
	}
	const struct hil_stimulus s = {.n = N, .t_s = t, .position_m = p};
	struct hil_stimulus_cursor c;
	hil_stimulus_cursor_init(&c);
	struct hil_stimulus_value v;
	size_t moved = 0, before = 0;
	for (size_t k = 0; k < N; k++) {
		hil_stimulus_at(&s, &c, (double)k * 1e-3, 0.5e-3, &v);
		moved += c.begun - before;
		before = c.begun;
		assert_true(v.position_m == p[k]);
	}
	assert_int_equal(moved, N);
}

/* ---- the CSV loader ---- */

static struct stimulus_limits lim = {.force_max_N = 200.0, .rows_max = STIMULUS_ROWS_MAX};

static int load(const char *text, struct stimulus_file *f, char *msg, size_t len)
{
	FILE *in = fmemopen((void *)text, strlen(text), "r");
	assert_non_null(in);
	int rc = stimulus_file_read(in, "s.csv", &lim, f, msg, len);
	fclose(in);
	return rc;
}

static void refuses(const char *text, const char *want)
{
	struct stimulus_file f;
	char msg[512];
	assert_int_equal(load(text, &f, msg, sizeof msg), -1);
	if (strcmp(msg, want) != 0)
		fail_msg("for %s\ngot  %s\nwant %s", text, msg, want);
	assert_null(f.table.t_s);
}

static void test_file_reads(void **state)
{
	(void)state;
	struct stimulus_file f;
	char msg[256];
	assert_int_equal(load("# a profile\n"
			      " operator_force_N , t_s,reference_position_m\r\n"
			      "\n"
			      "5, 0, 0.5\n"
			      "-5,1.5,0.5\n"
			      "# a step\n"
			      "0,1.5,1e0\n", &f, msg, sizeof msg), 0);
	assert_int_equal(f.table.n, 3);
	assert_non_null(f.table.position_m);
	assert_null(f.table.velocity_m_s);
	assert_true(f.table.t_s[1] == 1.5 && f.table.t_s[2] == 1.5);
	assert_true(f.table.position_m[2] == 1.0 && f.table.force_N[0] == 5.0 && f.table.force_N[1] == -5.0);
	assert_true(stimulus_file_replays_reference(&f, 1e-3));
	stimulus_file_free(&f);
	assert_int_equal(load("t_s,reference_position_m\n0.0016,1\n", &f, msg, sizeof msg), 0);
	assert_false(stimulus_file_replays_reference(&f, 1e-3)); /* starts after the first state */
	stimulus_file_free(&f);
	assert_int_equal(load("t_s,operator_force_N\n0,1\n", &f, msg, sizeof msg), 0);
	assert_false(stimulus_file_replays_reference(&f, 1e-3)); /* no reference column */
	stimulus_file_free(&f);
	/* more rows than one allocation step */
	static char big[64 * 5000];
	size_t n = (size_t)snprintf(big, sizeof big, "t_s,reference_position_m\n");
	for (int i = 0; i < 5000; i++)
		n += (size_t)snprintf(big + n, sizeof big - n, "%d,0.5\n", i);
	assert_int_equal(load(big, &f, msg, sizeof msg), 0);
	assert_int_equal(f.table.n, 5000);
	assert_true(f.table.t_s[4999] == 4999.0);
	stimulus_file_free(&f);
}

static void test_file_refusals(void **state)
{
	(void)state;
	refuses("", "s.csv:1:1: no header: expected t_s and reference_position_m, "
		    "reference_velocity_m_s or operator_force_N");
	refuses("t_s,reference_position_m\n", "s.csv:1:1: no rows after the header");
	refuses("t_s,foo\n", "s.csv:1:5: column 'foo' is unknown: the columns are t_s, reference_position_m, "
			     "reference_velocity_m_s, operator_force_N");
	refuses("t_s,operator_force_N,t_s\n", "s.csv:1:22: column t_s given twice");
	refuses("reference_position_m\n0.5\n", "s.csv:1:1: no t_s column (the header names t_s and the "
					       "profile's columns)");
	refuses("t_s\n0\n", "s.csv:1:1: no column besides t_s: expected reference_position_m, "
			    "reference_velocity_m_s or operator_force_N");
	refuses("t_s,reference_velocity_m_s\n0,0\n",
		"s.csv:1:1: reference_velocity_m_s without reference_position_m");
	refuses("t_s,reference_position_m,reference_velocity_m_s,operator_force_N,t_s\n",
		"s.csv:1:66: more than 4 columns");
	refuses("t_s,reference_position_m\n0,0.5\n1,abc\n",
		"s.csv:3:3: reference_position_m = 'abc': not a finite number");
	refuses("t_s,reference_position_m\n0,0.5\n1,nan\n",
		"s.csv:3:3: reference_position_m = 'nan': not a finite number");
	refuses("t_s,reference_position_m\n0,0.5\n1,\n", "s.csv:3:3: reference_position_m = '': not a number");
	refuses("t_s,reference_position_m\n0,0.5\n1\n",
		"s.csv:3:2: 1 field: the header has 2 (reference_position_m missing)");
	refuses("t_s,reference_position_m\n0,0.5\n1,0.6,7\n", "s.csv:3:7: 3 fields: the header has 2");
	refuses("t_s,reference_position_m\n0,0.5\n-1,0.6\n",
		"s.csv:3:1: t_s = -1: must be in [0, 1e+07] s (plant time)");
	refuses("t_s,reference_position_m\n2,0.5\n1,0.6\n",
		"s.csv:3:1: t_s = 1: before the previous row's 2 (t_s must not decrease; a repeated t_s is a step)");
	refuses("t_s,reference_position_m\n0,2.5\n", "s.csv:2:3: reference_position_m = 2.5: must be in [0, 2] m");
	refuses("t_s,reference_position_m,reference_velocity_m_s\n0,1,-11\n",
		"s.csv:2:5: reference_velocity_m_s = -11: |v| must be <= 10 m/s");
	refuses("t_s,operator_force_N\n0,1\n0.5, 201\n",
		"s.csv:3:6: operator_force_N = 201: |Q| must be <= 200 N ([server] operator_force_max_N)");
	refuses("t_s,operator_force_N\n0,1e999\n", "s.csv:2:3: operator_force_N = '1e999': not a finite number");
	static const char nul[] = "t_s,operator_force_N\n0,1\0\n";
	struct stimulus_file f;
	char msg[256];
	FILE *in = fmemopen((void *)nul, sizeof nul - 1, "r");
	assert_int_equal(stimulus_file_read(in, "s.csv", &lim, &f, msg, sizeof msg), -1);
	fclose(in);
	assert_string_equal(msg, "s.csv:2:4: a NUL byte: not a text line");
	assert_int_equal(stimulus_file_load("/nonexistent/s.csv", &lim, &f, msg, sizeof msg), -1);
	assert_string_equal(msg, "stimulus /nonexistent/s.csv: No such file or directory");
	/* the row bound (STIMULUS_ROWS_MAX in pamhild), here at 3 */
	lim.rows_max = 3;
	assert_int_equal(load("t_s,operator_force_N\n0,1\n1,1\n2,1\n", &f, msg, sizeof msg), 0);
	stimulus_file_free(&f);
	refuses("t_s,operator_force_N\n0,1\n1,1\n2,1\n3,1\n", "s.csv:5:1: more than 3 rows");
	lim.rows_max = STIMULUS_ROWS_MAX;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_pieces),
		cmocka_unit_test(test_slack_and_columns),
		cmocka_unit_test(test_cursor_is_amortised),
		cmocka_unit_test(test_file_reads),
		cmocka_unit_test(test_file_refusals),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
