/* test_blackbox.c - the black box (server/pamhild/blackbox.h) with a clock
 * of the test's own: a trip's file holds exactly the messages of its window
 * [trip - before, trip + after] of every channel (counted in the file's
 * Statistics record, its time range in the same), is named after the cause,
 * and is written only once the window is over; at shutdown a window still
 * open is written with what the rings hold; two trips make two files.
 */
#include <dirent.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#include "blackbox.h"

static _Atomic int64_t clock_ns;

static int64_t test_clock(void)
{
	return atomic_load(&clock_ns);
}

static uint64_t le(const unsigned char *p, int n)
{
	uint64_t v = 0;
	for (int i = n - 1; i >= 0; i--)
		v = v << 8 | p[i];
	return v;
}

struct stats {
	uint64_t count[8]; /* by channel id 1..6 */
	uint64_t start, end;
};

/* the Statistics record of an MCAP file, found through its footer */
static struct stats read_stats(const char *path)
{
	struct stats s = {0};
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	unsigned char *b = malloc((size_t)n);
	fseek(f, 0, SEEK_SET);
	assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
	fclose(f);
	size_t footer = (size_t)n - 8 - 29;
	assert_int_equal(b[footer], 0x02);
	size_t at = le(b + footer + 9, 8), end = le(b + footer + 17, 8);
	bool found = false;
	while (at < end) {
		uint64_t len = le(b + at + 1, 8);
		if (b[at] == 0x0B) {
			const unsigned char *r = b + at + 9;
			s.start = le(r + 26, 8);
			s.end = le(r + 34, 8);
			uint32_t map = (uint32_t)le(r + 42, 4);
			for (uint32_t i = 0; i < map / 10; i++) {
				uint16_t ch = (uint16_t)le(r + 46 + 10 * i, 2);
				assert_true(ch < 8);
				s.count[ch] = le(r + 46 + 10 * i + 2, 8);
			}
			found = true;
		}
		at += 9 + len;
	}
	assert_true(found);
	free(b);
	return s;
}

/* the files in dir: their number, the first's path */
static int files_in(const char *dir, char *first, size_t len)
{
	DIR *d = opendir(dir);
	int n = 0;
	struct dirent *e;
	while ((e = readdir(d)) != NULL) {
		if (strncmp(e->d_name, "blackbox-", 9) != 0)
			continue;
		if (n++ == 0)
			snprintf(first, len, "%s/%s", dir, e->d_name);
	}
	closedir(d);
	return n;
}

static void wait_files(struct blackbox *b, unsigned n)
{
	for (int i = 0; i < 2000 && blackbox_files(b) < n; i++) {
		struct timespec t = {0, 5000000};
		nanosleep(&t, NULL);
	}
	assert_int_equal(blackbox_files(b), n);
}

/* periods first..last at 1 kHz: a PlantState each (log = period ms), a
 * ServerStatus every 100th, an applied ValveCommand every 10th; a trip at
 * trip_period (0: none); the clock follows the log time */
static void feed(struct blackbox *b, uint64_t first, uint64_t last, uint64_t trip_period)
{
	for (uint64_t i = first; i <= last; i++) {
		int64_t t = (int64_t)i * 1000000;
		pamhil_PlantState ps = {.rig_id = 1, .seq = i, .t_sim_s = (double)i * 1e-3, .t_mono_ns = t};
		blackbox_put(b, PAMHIL_MCAP_PLANT_STATE, &ps, t, t);
		if (i % 10 == 0) {
			pamhil_ValveCommand v = {.rig_id = 1, .seq = i / 10, .mode = 2};
			blackbox_put(b, PAMHIL_MCAP_VALVE_COMMAND, &v, t - 500000, t - 500000);
		}
		if (i % 100 == 0) {
			pamhil_ServerStatus st = {.rig_id = 1, .seq = i / 100, .periods = i};
			blackbox_put(b, PAMHIL_MCAP_SERVER_STATUS, &st, t, t);
		}
		if (i == trip_period) {
			pamhil_SafetyEvent ev = {.rig_id = 1, .seq = 1, .period = i, .t_mono_ns = t,
						 .from_state = 0, .to_state = 1, .cause = 2};
			blackbox_put(b, PAMHIL_MCAP_SAFETY_EVENT, &ev, t, t);
			assert_true(blackbox_trip(b, &ev, t));
		}
		atomic_store(&clock_ns, t);
	}
}

static struct blackbox *make(char *dir)
{
	assert_non_null(mkdtemp(dir));
	struct blackbox_config c = {.before_s = 1.0, .after_s = 0.5, .rate_hz = 1000, .status_hz = 10,
				    .now_ns = test_clock};
	snprintf(c.dir, sizeof c.dir, "%s", dir);
	char msg[256];
	struct blackbox *b = blackbox_create(&c, msg, sizeof msg);
	assert_non_null(b);
	/* 1 + 0.5 + 3 s at 1 kHz, and the rest */
	assert_true(blackbox_memory_bytes(b) > 4564 * sizeof(pamhil_PlantState));
	return b;
}

static void clean(const char *dir)
{
	char path[512];
	while (files_in(dir, path, sizeof path) > 0)
		unlink(path);
	rmdir(dir);
}

static void test_window(void **state)
{
	(void)state;
	char dir[] = "/tmp/pamhil-test-blackbox-XXXXXX", path[512];
	struct blackbox *b = make(dir);
	feed(b, 1, 3400, 3000);
	/* the window ends at 3.5 s: no file before the clock is past it */
	struct timespec t = {0, 100000000};
	nanosleep(&t, NULL);
	assert_int_equal(blackbox_files(b), 0);
	feed(b, 3401, 5000, 0);
	wait_files(b, 1);
	blackbox_destroy(b);
	assert_int_equal(files_in(dir, path, sizeof path), 1);
	assert_non_null(strstr(path, "-load_separation.mcap"));
	struct stats s = read_stats(path);
	assert_int_equal(s.count[1 + PAMHIL_MCAP_PLANT_STATE], 1501);   /* periods 2000..3500 */
	assert_int_equal(s.count[1 + PAMHIL_MCAP_VALVE_COMMAND], 150);  /* 2010..3500, every 10th */
	assert_int_equal(s.count[1 + PAMHIL_MCAP_SERVER_STATUS], 16);   /* 2000..3500, every 100th */
	assert_int_equal(s.count[1 + PAMHIL_MCAP_SAFETY_EVENT], 1);
	assert_int_equal(s.count[1 + PAMHIL_MCAP_OPERATOR_INPUT], 0);
	assert_int_equal(s.start, 2000000000u);
	assert_int_equal(s.end, 3500000000u);
	clean(dir);
}

static void test_shutdown_and_two_trips(void **state)
{
	(void)state;
	char dir[] = "/tmp/pamhil-test-blackbox-XXXXXX", path[512];
	struct blackbox *b = make(dir);
	feed(b, 1, 2500, 2000);
	feed(b, 2501, 4700, 4600); /* the first window is over; the second still open */
	wait_files(b, 1);
	blackbox_destroy(b); /* writes the second with what the rings hold */
	assert_int_equal(files_in(dir, path, sizeof path), 2);
	DIR *d = opendir(dir);
	struct dirent *e;
	uint64_t states[2];
	int k = 0;
	while ((e = readdir(d)) != NULL) {
		if (strncmp(e->d_name, "blackbox-", 9) != 0)
			continue;
		snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
		struct stats s = read_stats(path);
		states[k++] = s.count[1 + PAMHIL_MCAP_PLANT_STATE];
	}
	closedir(d);
	/* 1000..2500 and 3600..4700, in whichever order the directory lists them */
	assert_true((states[0] == 1501 && states[1] == 1101) || (states[0] == 1101 && states[1] == 1501));
	clean(dir);
}

static void test_refusal(void **state)
{
	(void)state;
	struct blackbox_config c = {.before_s = 1.0, .after_s = 0.5, .rate_hz = 1000, .status_hz = 10};
	snprintf(c.dir, sizeof c.dir, "/nonexistent-dir");
	char msg[256];
	assert_null(blackbox_create(&c, msg, sizeof msg));
	assert_string_equal(msg, "black box: [log] record_dir = /nonexistent-dir: No such file or directory");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_window),
		cmocka_unit_test(test_shutdown_and_two_trips),
		cmocka_unit_test(test_refusal),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
