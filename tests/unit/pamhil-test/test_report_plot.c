/* test_report_plot.c - report_plot draws a PNG with gnuplot: a step
 * response with its reference, a settle band, two faults and a trip; a
 * long recording (reduced to bucket extremes); a path gnuplot cannot be
 * given or a folder that does not exist is an error, not a crash. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cmocka.h>

#include "pamhil.h"
#include "report.h"

enum col { C_T, C_ARM, C_LOAD, C_STATE, C_CAUSE, C_N };
static char *names[C_N] = {"t_s", "arm_position_m", "load_kg", "safety_state", "safety_cause"};

static char dir[64], png[128];

static int setup(void **state)
{
	(void)state;
	snprintf(dir, sizeof dir, "/tmp/test_report_plot.%d", (int)getpid());
	mkdir(dir, 0755);
	snprintf(png, sizeof png, "%s/plot's one.png", dir); /* a quote in the path */
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	char p[200];
	const char *ext[] = {".png", ".gp", ".dat"};
	for (int i = 0; i < 3; i++) {
		snprintf(p, sizeof p, "%s/plot's one%s", dir, ext[i]);
		unlink(p);
	}
	rmdir(dir);
	return 0;
}

static struct pamhil_rec_table recording(size_t n, double dt)
{
	struct pamhil_rec_table t = {.n_rows = n, .n_cols = C_N, .names = names};
	t.data = calloc(n * C_N, sizeof(double));
	assert_non_null(t.data);
	for (size_t r = 0; r < n; r++) {
		double s = (double)(r + 1) * dt;
		double *row = t.data + r * C_N;
		row[C_T] = s;
		row[C_ARM] = 0.8 * (1.0 - exp(-s / 0.3)) + (r % 997 == 0 ? 0.02 : 0.0);
		row[C_LOAD] = s < 3.0 ? 30.0 : 0.0;
		row[C_STATE] = s >= 3.002 ? pamhil_SAFETY_TRIPPED : pamhil_SAFETY_NORMAL;
		row[C_CAUSE] = s >= 3.002 ? pamhil_CAUSE_LOAD_SEPARATION : 0;
	}
	return t;
}

static void assert_png(const char *path)
{
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	unsigned char sig[8];
	assert_int_equal(fread(sig, 1, 8, f), 8);
	fclose(f);
	assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
	struct stat st;
	assert_int_equal(stat(path, &st), 0);
	assert_true(st.st_size > 1000);
}

static struct profile_segment ref[] = {
	{.kind = PROFILE_HOLD, .at_s = 0.0, .value = 0.8},
	{.kind = PROFILE_RAMP, .at_s = 4.0, .to = 0.5, .duration_s = 1.0},
};

static void plot_case(size_t n, double dt)
{
	struct expectation e[3] = {
		{.kind = EXPECT_SETTLE, .value = 0.8, .tolerance = 0.01, .by_s = 2.0},
		{.kind = EXPECT_SETTLE, .value = NAN, .tolerance = 0.02, .by_s = 1.5},
		{.kind = EXPECT_VALUE, .signal = "load_kg", .at_s = 3.5, .min = -0.1, .max = 0.1},
	};
	struct case_fault f[2] = {{.kind = pamhil_FAULT_LOAD_SEPARATION, .at_s = 3.0},
				  {.kind = pamhil_FAULT_SENSOR_BIAS, .at_s = 4.5, .value = 0.004}};
	struct test_case c = {.suite = "pid", .name = "pid-step-0.8", .n_expect = 3, .expect = e,
			      .n_faults = 2, .faults = f, .reference = {2, ref}};
	struct case_result r = {.suite = "pid", .name = "pid-step-0.8", .status = VERDICT_FAIL};
	struct pamhil_rec_table t = recording(n, dt);
	char err[512];
	if (report_plot(&c, &r, &t, png, err, sizeof err) != 0)
		fail_msg("%s", err);
	assert_png(png);
	free(t.data);
}

static void test_plot(void **state)
{
	(void)state;
	plot_case(6000, 1e-3);
	/* the script beside it names the marks */
	char gp[200], text[1 << 15];
	snprintf(gp, sizeof gp, "%s/plot's one.gp", dir);
	FILE *f = fopen(gp, "r");
	assert_non_null(f);
	size_t got = fread(text, 1, sizeof text - 1, f);
	fclose(f);
	text[got] = '\0';
	assert_non_null(strstr(text, "'separate'"));
	assert_non_null(strstr(text, "'sensor-bias'"));
	assert_non_null(strstr(text, "'trip: load_separation'"));
	assert_non_null(strstr(text, "rect from first 2, first 0.79 to first 6"));
	assert_non_null(strstr(text, "'reference_position_m'"));
	assert_non_null(strstr(text, "axes x1y2 title 'load_kg'"));
	assert_non_null(strstr(text, "plot''s one.png'")); /* gnuplot's quoting */
}

static void test_long_recording(void **state)
{
	(void)state;
	plot_case(400000, 1e-4); /* reduced to 5000 buckets */
	char dat[200];
	snprintf(dat, sizeof dat, "%s/plot's one.dat", dir);
	struct stat st;
	assert_int_equal(stat(dat, &st), 0);
	assert_true(st.st_size < 3 * 2 * 5000 * 40); /* 3 signals, <= 2 points a bucket */
}

static void test_errors(void **state)
{
	(void)state;
	struct test_case c = {.suite = "s", .name = "n"};
	struct case_result r = {.suite = "s", .name = "n"};
	struct pamhil_rec_table t = recording(10, 1e-3);
	char err[512];
	assert_int_equal(report_plot(&c, &r, &t, "/tmp/a\nb.png", err, sizeof err), -1);
	assert_non_null(strstr(err, "control character"));
	assert_int_equal(report_plot(&c, &r, &t, "/nonexistent/dir/plot.png", err, sizeof err), -1);
	assert_non_null(strstr(err, "cannot write"));
	assert_int_equal(report_plot(&c, &r, NULL, png, err, sizeof err), -1);
	assert_non_null(strstr(err, "no recording"));
	free(t.data);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_plot, setup, teardown),
		cmocka_unit_test_setup_teardown(test_long_recording, setup, teardown),
		cmocka_unit_test_setup_teardown(test_errors, setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
