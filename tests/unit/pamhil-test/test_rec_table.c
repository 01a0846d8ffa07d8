/* test_rec_table.c - pamhild's recording read back: rows written by the
 * recording's own writer (idl/pamhil_recording.c) read back bit for bit,
 * pamctl's empty server-only cells as NaN, and every malformed file one
 * "PATH:LINE:COLUMN: ..." error. */
#include <math.h>
#include <stdbool.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "pamhil_recording.h"
#include "rec_table.h"

static char path[64];

static int setup(void **state)
{
	(void)state;
	snprintf(path, sizeof path, "/tmp/test_rec_table.%d.csv", (int)getpid());
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	unlink(path);
	return 0;
}

static void write_file(const char *text)
{
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fputs(text, f);
	fclose(f);
}

static void row_of(size_t i, struct pamhil_recording_row *r)
{
	memset(r, 0, sizeof *r);
	r->state.seq = i + 1;
	r->state.t_sim_s = (double)(i + 1) * 1e-3;
	r->state.t_mono_ns = 1700000000123456789LL + (int64_t)i * 1000000;
	r->state.x_m = 0.1 + 1e-3 * sin((double)i);
	r->state.v_m_s = -1.0 / 3.0 * (double)i;
	r->state.a_m_s2 = i == 7 ? 4.9406564584124654e-324 : 1e300 / (double)(i + 1);
	r->state.pressure_MPa_gauge = 0.3;
	r->state.arm_position_m = 0.8 * (1.0 - exp(-(double)i / 300.0));
	r->state.load_kg = 30.0;
	r->state.valve_mode = 3;
	r->state.valve_u = -0.25;
	r->state.safety_state = i > 500 ? 1 : 0;
	r->state.safety_cause = i > 500 ? 2 : 0;
	/* a controller's seq from a random 64-bit base: beyond 2^53 from row 10 */
	r->state.last_valve_seq = i < 10 ? UINT64_C(9007199254740992) - 10 + i
					 : UINT64_C(18446744073709551000) + (i % 600);
	r->state.faults = i > 500 ? 1u : 0u;
	r->have_server_columns = i % 2 == 0; /* odd rows as pamctl writes them */
	r->true_x_m = r->state.x_m;
	r->contact = 1;
}

static void test_writer_round_trip(void **state)
{
	(void)state;
	enum { N = 1000 };
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	pamhil_recording_write_header(f);
	struct pamhil_recording_row r;
	for (size_t i = 0; i < N; i++) {
		row_of(i, &r);
		pamhil_recording_write_row(f, &r);
	}
	fclose(f);
	struct pamhil_rec_table t;
	char err[256];
	assert_int_equal(rec_table_read(path, &t, err, sizeof err), 0);
	assert_int_equal(t.n_rows, N);
	assert_int_equal(t.n_cols, pamhil_recording_column_count);
	for (size_t c = 0; c < t.n_cols; c++)
		assert_string_equal(t.names[c], pamhil_recording_columns[c].name);
	int ts = pamhil_rec_column(&t, "t_s"), x = pamhil_rec_column(&t, "x_m");
	int a = pamhil_rec_column(&t, "a_m_s2"), mono = pamhil_rec_column(&t, "t_mono_ns");
	int tx = pamhil_rec_column(&t, "true_x_m"), seq = pamhil_rec_column(&t, "last_valve_seq");
	int v = pamhil_rec_column(&t, "v_m_s"), st = pamhil_rec_column(&t, "safety_state");
	/* integers beyond 2^53 are kept exactly too; the others are not */
	assert_non_null(t.exact[seq]);
	assert_non_null(t.exact[mono]);
	assert_null(t.exact[x]);
	assert_null(t.exact[pamhil_rec_column(&t, "period")]);
	assert_true(ts >= 0 && x >= 0 && a >= 0 && mono >= 0 && tx >= 0 && seq >= 0);
	assert_int_equal(pamhil_rec_column(&t, "no_such_column"), -1);
	for (size_t i = 0; i < N; i++) {
		row_of(i, &r);
		assert_true(pamhil_rec_at(&t, i, ts) == r.state.t_sim_s);
		assert_true(pamhil_rec_at(&t, i, x) == r.state.x_m);
		assert_true(pamhil_rec_at(&t, i, v) == r.state.v_m_s);
		assert_true(pamhil_rec_at(&t, i, a) == r.state.a_m_s2);
		assert_true(pamhil_rec_at(&t, i, mono) == (double)r.state.t_mono_ns);
		assert_true(pamhil_rec_at(&t, i, seq) == (double)r.state.last_valve_seq);
		uint64_t exact;
		assert_true(pamhil_rec_u64(&t, i, seq, &exact));
		assert_true(exact == r.state.last_valve_seq);
		assert_true(pamhil_rec_u64(&t, i, pamhil_rec_column(&t, "period"), &exact));
		assert_true(exact == i + 1);
		assert_true(pamhil_rec_u64(&t, i, mono, &exact));
		assert_true(exact == (uint64_t)r.state.t_mono_ns);
		assert_false(pamhil_rec_u64(&t, i, v, &exact) && i > 0); /* negative fractions */
		assert_true(pamhil_rec_at(&t, i, st) == r.state.safety_state);
		if (i % 2 == 0)
			assert_true(pamhil_rec_at(&t, i, tx) == r.true_x_m);
		else
			assert_true(isnan(pamhil_rec_at(&t, i, tx)));
	}
	pamhil_rec_free(&t);
	assert_int_equal(t.n_rows, 0);
	assert_null(t.data);
}

static void expect_error(const char *text, const char *want)
{
	write_file(text);
	struct pamhil_rec_table t;
	char err[256] = "", full[300];
	assert_int_equal(rec_table_read(path, &t, err, sizeof err), -1);
	snprintf(full, sizeof full, "%s:%s", path, want);
	if (strncmp(err, full, strlen(full)) != 0)
		fail_msg("got \"%s\", want it to start with \"%s\"", err, full);
	assert_null(t.data);
	assert_null(t.names);
}

static void test_errors(void **state)
{
	(void)state;
	expect_error("", "1:1: no header line");
	expect_error("period,x_m\n1,2\n", "1:1: no t_s column");
	expect_error("period,,x_m\n", "1:8: column 2 has no name");
	expect_error("t_s,x_m,t_s\n", "1:9: t_s: a second column");
	expect_error("period,t_s,x_m\n1,0.001,0.5\n2,0.002,abc\n", "3:9: x_m: \"abc\" is not a number");
	expect_error("period,t_s,x_m\n1,0.001,0.5\n2,0.002,0.5x\n", "3:9: x_m: \"0.5x\"");
	expect_error("period,t_s,x_m\n1,0.001, 0.5\n", "2:9: x_m: \" 0.5\"");
	expect_error("period,t_s,x_m\n1,0.001,1e999\n", "2:9: x_m: \"1e999\"");
	expect_error("period,t_s,x_m\n1,0.001\n", "2:8: 2 cells, the header has 3");
	expect_error("period,t_s,x_m\n1,0.001,0.5,7,8\n", "2:13: 5 cells, the header has 3");
	expect_error("period,t_s,x_m\n1,0.002,0.5\n2,0.001,0.5\n",
		     "3:3: t_s: 0.001 after 0.002: plant time must not decrease");
	expect_error("period,t_s,x_m\n1,,0.5\n", "2:3: t_s: a plant time is needed");
	expect_error("period,t_s,x_m\n1,0.001,0.5\n\n2,0.002,0.5\n", "3:1: an empty line");
	struct pamhil_rec_table t;
	char err[256];
	assert_int_equal(rec_table_read("/nonexistent/rec.csv", &t, err, sizeof err), -1);
	assert_non_null(strstr(err, "/nonexistent/rec.csv: "));
}

static void test_lenient_forms(void **state)
{
	(void)state;
	/* CRLF, no final newline, trailing blank lines, a header only,
	 * equal times, exponents, nan from a plant gone wrong */
	write_file("period,t_s,x_m\r\n1,0.001,-1.5e-3\r\n2,0.001,nan\r\n3,0.002,+7");
	struct pamhil_rec_table t;
	char err[256];
	assert_int_equal(rec_table_read(path, &t, err, sizeof err), 0);
	assert_int_equal(t.n_rows, 3);
	assert_true(pamhil_rec_at(&t, 0, 2) == -1.5e-3);
	assert_true(isnan(pamhil_rec_at(&t, 1, 2)));
	assert_true(pamhil_rec_at(&t, 2, 2) == 7.0);
	pamhil_rec_free(&t);
	write_file("period,t_s,x_m\n1,0.001,2\n\n\n");
	assert_int_equal(rec_table_read(path, &t, err, sizeof err), 0);
	assert_int_equal(t.n_rows, 1);
	pamhil_rec_free(&t);
	write_file("period,t_s,x_m\n");
	assert_int_equal(rec_table_read(path, &t, err, sizeof err), 0);
	assert_int_equal(t.n_rows, 0);
	assert_int_equal(t.n_cols, 3);
	pamhil_rec_free(&t);
	/* integers past 15 digits go through strtod and stay exact up to 2^53 */
	write_file("t_s,seq\n0,9007199254740993\n1,-123456789012345\n");
	assert_int_equal(rec_table_read(path, &t, err, sizeof err), 0);
	assert_true(pamhil_rec_at(&t, 0, 1) == 9007199254740992.0);
	assert_true(pamhil_rec_at(&t, 1, 1) == -123456789012345.0);
	pamhil_rec_free(&t);
}

/* The cell parser's fast paths give strtod's double, bit for bit, on
 * every form a recording or a hand-made file may hold; what strtod refuses
 * it refuses. */
static uint64_t rng = 88172645463325252u;
static uint64_t next(void)
{
	rng ^= rng << 13;
	rng ^= rng >> 7;
	rng ^= rng << 17;
	return rng;
}

static void same_as_strtod(const char *cell)
{
	double got = 0.0;
	char *end;
	double want = strtod(cell, &end);
	bool ok = pamhil_rec_parse_cell(cell, strlen(cell), &got);
	if (!ok)
		fail_msg("\"%s\" refused, strtod reads %.17g", cell, want);
	if (memcmp(&got, &want, sizeof got) != 0 && !(isnan(got) && isnan(want)))
		fail_msg("\"%s\": %.17g, strtod %.17g", cell, got, want);
}

static void test_cells_as_strtod(void **state)
{
	(void)state;
	const char *fmts[] = {"%.17g", "%.15g", "%.16g", "%.6f", "%.3e", "%.19e", "%.1f", "%.20f"};
	char cell[64];
	for (int i = 0; i < 1000000; i++) {
		uint64_t bits = next();
		double x;
		switch (i % 4) {
		case 0: /* any finite double */
			memcpy(&x, &bits, sizeof x);
			if (!isfinite(x))
				continue;
			break;
		case 1: /* plant-like magnitudes */
			x = ((double)(bits >> 11) / 9007199254740992.0 - 0.5) * pow(10.0, (int)(bits % 13) - 6);
			break;
		case 2: /* near decimal ties: short mantissas */
			x = (double)(int64_t)(bits % 2000001 - 1000000) / pow(10.0, (int)(bits >> 60));
			break;
		default: /* integers, some past 2^53 */
			x = (double)(int64_t)(bits >> (bits % 40));
			break;
		}
		snprintf(cell, sizeof cell, fmts[(bits >> 3) % 8], x);
		same_as_strtod(cell);
	}
	const char *forms[] = {"0", "-0", "+0", "0.0", "-0.0", "00012", "0.000123", ".5", "5.",
			       "-.5e-3", "1e22", "1e23", "9007199254740993", "18446744073709551615",
			       "18446744073709551616", "1.7976931348623157e308", "4.9e-324",
			       "2.2250738585072014e-308", "1E5", "1e+05", "123456789012345678e-27",
			       "9.999999999999999e22", "0.1", "0.3", "2.675", "1.0000000000000002",
			       "1.00000000000000011102230246251565404", "nan", "inf", "-inf",
			       "0x1p-3", "1e-400", "8.98846567431158e307"};
	for (size_t i = 0; i < sizeof forms / sizeof forms[0]; i++)
		same_as_strtod(forms[i]);
	const char *bad[] = {"", ".", "-", "+", "e5", "1e", "1e+", "1.2.3", "--1", "1-", "0x",
			     "1 ", " 1", "1,2", "12a", "1e5.5", "1e308e1"};
	for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
		double v = 0.0;
		bool ok = pamhil_rec_parse_cell(bad[i], strlen(bad[i]), &v);
		if (bad[i][0] == '\0')
			assert_true(ok && isnan(v)); /* empty: NAN */
		else if (ok)
			fail_msg("\"%s\" read as %.17g", bad[i], v);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_writer_round_trip, setup, teardown),
		cmocka_unit_test_setup_teardown(test_errors, setup, teardown),
		cmocka_unit_test_setup_teardown(test_lenient_forms, setup, teardown),
		cmocka_unit_test(test_cells_as_strtod),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
