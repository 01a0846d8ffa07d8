/* test_case_oom.c - every allocation of the case-file parser failing in
 * turn: each gives -1 with "out of memory" in the one-line message, never a
 * crash, and (run under valgrind or ASan) frees everything. malloc, calloc,
 * realloc and strdup of pamhil-test's objects are wrapped (-Wl,--wrap=...);
 * libfyaml's own allocations are not. Plain C: the harness itself must not
 * allocate while the failures are armed. */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_file.h"

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *p, size_t n);
char *__wrap_strdup(const char *s);

static bool armed;
static long count, fail_at;

static bool fail_now(void)
{
	return armed && count++ == fail_at;
}

void *__wrap_malloc(size_t n)
{
	return fail_now() ? NULL : __real_malloc(n);
}

void *__wrap_calloc(size_t n, size_t size)
{
	return fail_now() ? NULL : __real_calloc(n, size);
}

void *__wrap_realloc(void *p, size_t n)
{
	return fail_now() ? NULL : __real_realloc(p, n);
}

char *__wrap_strdup(const char *s)
{
	return fail_now() ? NULL : __real_strdup(s);
}

static const char *const files[] = {
	"name: full\nseed: 3\nduration: 10\n"
	"server:\n  mode: sim\n  plant: {m: 25, inertia: lever}\n  safety: {watchdog_timeout_s: 0.2}\n"
	"  config: {state_decimation: 2}\n  initial: {x: 0.1}\n"
	"controller: {command: \"ctl {rate}\", stop_at: 9}\n"
	"reference:\n  - {at: 0, hold: 0.5}\n  - {at: 1, ramp: {to: 0.7, duration: 0.5}}\n"
	"  - {at: 2, sine: {offset: 0.6, amplitude: 0.1, frequency: 2}}\n"
	"  - {at: 3, table: [[3, 0.6], [4, 0.8], [5, 0.1], [6, 0.2], [7, 0.3]]}\n"
	"operator_force: [{at: 0.5, hold: 20}]\n"
	"faults:\n  - {at: 1, kind: load, value: 5}\n  - {at: 2, kind: sensor-bias, channel: pressure, value: 0.01}\n"
	"sweep: {grid: {m: [20, 30], h: [800, 1200, 1300]}}\n"
	"expect:\n  - settle: {tolerance: 0.01, by: 2}\n  - trip: {cause: overspeed, within_ms: 5}\n"
	"  - watchdog: {}\n  - {name: n2, no_trip: {}}\n  - no_trip: {}\n",
	"duration: 1\ncontroller: {command: c}\nserver: {plant: {m_M: 3}}\n"
	"sweep: {random: {draws: 7, params: {m_M: [7, 13], h: [700, 1300]}}}\n",
	"duration: 1\ncontroller: {command: c}\nexpect: [{no_rejected: {}}, {no_rejected: }]\n",
};

int main(void)
{
	char err[512];
	unsigned runs = 0;
	for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
		for (fail_at = 0;; fail_at++) {
			struct test_case *cases = NULL;
			size_t n = 0;
			count = 0;
			armed = true;
			int rc = case_file_parse("oom.yaml", files[f], strlen(files[f]), &cases, &n, err,
						 sizeof err);
			size_t idx[64];
			long shard = rc == 0 ? case_shard(cases, n, 1, 2, idx, err, sizeof err) : 0;
			armed = false;
			runs++;
			const bool injected = count > fail_at;
			for (size_t i = 0; i < n; i++)
				case_free(&cases[i]);
			free(cases);
			if (!injected) {
				if (rc != 0 || shard < 0) {
					fprintf(stderr, "file %zu: refused without a failure: %s\n", f, err);
					return 1;
				}
				break;
			}
			if ((rc == 0 && shard >= 0) || strstr(err, "out of memory") == NULL ||
			    strchr(err, '\n') != NULL) {
				fprintf(stderr, "file %zu, allocation %ld failing: rc %d shard %ld '%s'\n", f,
					fail_at, rc, shard, err);
				return 1;
			}
		}
		printf("file %zu: %ld allocations, each failing once: all refused as out of memory\n", f,
		       fail_at);
	}
	printf("%u runs\n", runs);
	return 0;
}
