/* fuzz_case.c - libFuzzer target: pamhil-test's case files
 * (server/pamhil-test: libfyaml's parser events, the tree, every key's
 * check, the sweep's expansion, --shard).
 *
 * Input: the bytes of a case file, to case_file_parse() as "fuzz.yaml".
 *
 * Checked (abort = crash):
 *  - a refused file gives -1, appends nothing, and one line
 *    "fuzz.yaml:LINE:COLUMN: KEY: what" (LINE, COLUMN >= 1, a KEY);
 *  - an accepted file gives 1 to 10000 cases, each within every bound of
 *    docs/testing.md: names, duration, timeout, rates, stop_at, the initial
 *    state, [plant] / [safety] / [server] text an INI line can carry,
 *    profiles in increasing at with their values in range, at most 32
 *    faults in order with a kind and channel the IDL knows, expectations
 *    with a kind, a unique name, a signal, a trip's fault and a watchdog's
 *    stop_at; sweeps expanded (SWEEP_NONE, one value per axis);
 *  - parsing is a function of the input: twice gives the same cases or the
 *    same message;
 *  - --shard 1/1 is every case, 1/2 and 2/2 split them, each once.
 */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_file.h"
#include "case_sweep.h"
#include "fuzz_check.h"
#include "pamhil.h"

#define MSG_CAP 512

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static bool name_ok(const char *s, size_t max)
{
	size_t n = strlen(s);
	if (n == 0 || n > max)
		return false;
	return strspn(s, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-") == n;
}

/* "fuzz.yaml:L:C: KEY: ..." or "fuzz.yaml:L:C: yaml: ..." */
static void check_refusal(const char *msg)
{
	FUZZ_CHECK(fuzz_msg_is_one_line(msg, MSG_CAP), "not one line: '%.*s'", MSG_CAP, msg);
	int line = 0, column = 0, at = 0;
	FUZZ_CHECK(sscanf(msg, "fuzz.yaml:%d:%d: %n", &line, &column, &at) == 2 && at > 0,
		   "no FILE:LINE:COLUMN: '%s'", msg);
	FUZZ_CHECK(line >= 1 && column >= 1, "position %d:%d: '%s'", line, column, msg);
	const char *key = msg + at, *colon = strstr(key, ": ");
	FUZZ_CHECK(colon != NULL && colon > key, "no KEY: '%s'", msg);
}

static bool in(double v, double lo, double hi)
{
	return v >= lo && v <= hi;
}

static void check_kv(const struct case_kv *kv, size_t n, const char *what)
{
	for (size_t i = 0; i < n; i++) {
		FUZZ_CHECK(kv[i].key && kv[i].value && kv[i].key[0] && kv[i].value[0],
			   "%s[%zu] empty", what, i);
		for (const char *p = kv[i].value; *p; p++)
			FUZZ_CHECK((unsigned char)*p >= 0x20 && *p != 0x7f && *p != ';',
				   "%s.%s = '%s' is no INI value", what, kv[i].key, kv[i].value);
		FUZZ_CHECK(kv[i].value[0] != ' ' && kv[i].value[strlen(kv[i].value) - 1] != ' ',
			   "%s.%s = '%s': blanks at an end", what, kv[i].key, kv[i].value);
	}
}

static void check_profile(const struct test_case *c, const struct profile *p, double lo, double hi,
			  const char *what)
{
	for (size_t i = 0; i < p->n; i++) {
		const struct profile_segment *s = &p->seg[i];
		FUZZ_CHECK(in(s->at_s, 0, c->duration_s), "%s[%zu].at = %g", what, i, s->at_s);
		FUZZ_CHECK(i == 0 || s->at_s > p->seg[i - 1].at_s, "%s[%zu] not after", what, i);
		switch (s->kind) {
		case PROFILE_HOLD:
			FUZZ_CHECK(in(s->value, lo, hi), "%s[%zu] hold %g", what, i, s->value);
			break;
		case PROFILE_RAMP:
			FUZZ_CHECK(in(s->to, lo, hi) && s->duration_s > 0 && s->duration_s <= 3600,
				   "%s[%zu] ramp %g over %g", what, i, s->to, s->duration_s);
			break;
		case PROFILE_SINE:
			FUZZ_CHECK(in(s->offset - fabs(s->amplitude), lo, hi) &&
					   in(s->offset + fabs(s->amplitude), lo, hi) &&
					   in(s->frequency_hz, 0, c->rate_hz / 2) && isfinite(s->phase_rad),
				   "%s[%zu] sine", what, i);
			break;
		case PROFILE_TABLE:
			FUZZ_CHECK(s->n_points >= 1 && s->t_s && s->v, "%s[%zu] empty table", what, i);
			for (size_t j = 0; j < s->n_points; j++)
				FUZZ_CHECK(s->t_s[j] >= 0 && isfinite(s->t_s[j]) && in(s->v[j], lo, hi) &&
						   (j == 0 || s->t_s[j] > s->t_s[j - 1]),
					   "%s[%zu] table point %zu", what, i, j);
			break;
		default:
			FUZZ_CHECK(0, "%s[%zu] kind %d", what, i, (int)s->kind);
		}
	}
}

static void check_expect(const struct test_case *c)
{
	for (size_t i = 0; i < c->n_expect; i++) {
		const struct expectation *e = &c->expect[i];
		FUZZ_CHECK((unsigned)e->kind < EXPECT_KIND_COUNT, "expect[%zu] kind %d", i, (int)e->kind);
		FUZZ_CHECK(e->name && e->name[0] && strlen(e->name) < CASE_NAME_MAX && e->signal,
			   "expect[%zu] name/signal", i);
		for (size_t j = 0; j < i; j++)
			FUZZ_CHECK(strcmp(e->name, c->expect[j].name) != 0, "expect name '%s' twice",
				   e->name);
		FUZZ_CHECK(!(e->from_s > e->to_s), "expect[%zu] from %g > to %g", i, e->from_s, e->to_s);
		FUZZ_CHECK(!(e->min > e->max), "expect[%zu] min > max", i);
		if (e->kind == EXPECT_TRIP)
			FUZZ_CHECK(e->fault_index >= 0 && (size_t)e->fault_index < c->n_faults &&
					   e->cause > pamhil_CAUSE_NONE && e->cause < pamhil_CAUSE_COUNT &&
					   e->within_ms > 0,
				   "expect[%zu] trip fault %d cause %d", i, e->fault_index, (int)e->cause);
		if (e->kind == EXPECT_WATCHDOG)
			FUZZ_CHECK(!isnan(c->controller.stop_at_s) && e->slack_ms >= 0,
				   "expect[%zu] watchdog without stop_at", i);
		if (e->kind == EXPECT_SETTLE)
			FUZZ_CHECK(e->tolerance > 0 && in(e->by_s, 0, c->duration_s), "expect[%zu] settle", i);
	}
}

static void check_case(const struct test_case *c)
{
	FUZZ_CHECK(c->file && strcmp(c->file, "fuzz.yaml") == 0, "file");
	FUZZ_CHECK(c->suite && name_ok(c->suite, 64), "suite '%s'", c->suite ? c->suite : "(null)");
	FUZZ_CHECK(c->name && strlen(c->name) < CASE_NAME_MAX, "name");
	const char *bracket = strchr(c->name, '[');
	char base[CASE_NAME_MAX];
	snprintf(base, sizeof base, "%.*s", bracket ? (int)(bracket - c->name) : (int)strlen(c->name),
		 c->name);
	FUZZ_CHECK(name_ok(base, 64), "name '%s'", c->name);
	FUZZ_CHECK(c->seed <= INT64_MAX, "seed");
	FUZZ_CHECK(c->duration_s > 0 && c->duration_s <= 3600, "duration %g", c->duration_s);
	FUZZ_CHECK(c->timeout_s > 0 && c->timeout_s <= 86400, "timeout %g", c->timeout_s);
	FUZZ_CHECK(c->mode == CASE_MODE_LOCKSTEP || c->mode == CASE_MODE_SIM, "mode");
	FUZZ_CHECK(in(c->rate_hz, 100, 10000) && in(c->controller.rate_hz, 100, 10000), "rates");
	FUZZ_CHECK(c->controller.attach != (c->controller.command != NULL), "attach xor command");
	FUZZ_CHECK(isnan(c->controller.stop_at_s) || in(c->controller.stop_at_s, 0, c->duration_s),
		   "stop_at %g", c->controller.stop_at_s);
	FUZZ_CHECK(isnan(c->initial_x_m) || in(c->initial_x_m, 0, 0.4), "initial x");
	FUZZ_CHECK(isnan(c->initial_pressure_MPa_gauge) || in(c->initial_pressure_MPa_gauge, 0, 10),
		   "initial p");
	check_kv(c->plant, c->n_plant, "plant");
	check_kv(c->safety, c->n_safety, "safety");
	check_kv(c->server, c->n_server, "config");
	check_profile(c, &c->reference, 0, 2, "reference");
	check_profile(c, &c->operator_force, -10000, 10000, "operator_force");
	FUZZ_CHECK(c->n_faults <= 32, "%zu faults", c->n_faults);
	for (size_t i = 0; i < c->n_faults; i++) {
		const struct case_fault *f = &c->faults[i];
		FUZZ_CHECK(f->kind >= 0 && f->kind < 8, "fault[%zu] kind %d", i, (int)f->kind);
		FUZZ_CHECK(f->channel == pamhil_SENSOR_PRESSURE || f->channel == pamhil_SENSOR_POSITION,
			   "fault[%zu] channel %d", i, (int)f->channel);
		FUZZ_CHECK(in(f->at_s, 0, c->duration_s) && isfinite(f->value), "fault[%zu]", i);
		FUZZ_CHECK(i == 0 || f->at_s >= c->faults[i - 1].at_s, "fault[%zu] before", i);
	}
	FUZZ_CHECK(c->sweep.kind == SWEEP_NONE && c->sweep.n_axes <= CASE_SWEEP_AXES_MAX, "sweep");
	for (size_t i = 0; i < c->sweep.n_axes; i++)
		FUZZ_CHECK(c->sweep.axes[i].n == 1 && c->sweep.axes[i].param, "sweep axis %zu", i);
	check_expect(c);
}

static bool same_double(double a, double b)
{
	return memcmp(&a, &b, sizeof a) == 0;
}

static void check_same(const struct test_case *a, const struct test_case *b)
{
	FUZZ_CHECK(strcmp(a->name, b->name) == 0 && strcmp(a->suite, b->suite) == 0, "names differ");
	FUZZ_CHECK(a->n_plant == b->n_plant && a->n_faults == b->n_faults &&
			   a->n_expect == b->n_expect && a->reference.n == b->reference.n,
		   "counts differ for %s", a->name);
	for (size_t i = 0; i < a->n_plant; i++)
		FUZZ_CHECK(strcmp(a->plant[i].value, b->plant[i].value) == 0, "plant differs");
	for (size_t i = 0; i < a->n_faults; i++)
		FUZZ_CHECK(same_double(a->faults[i].value, b->faults[i].value), "fault differs");
	for (size_t i = 0; i < a->n_expect; i++)
		FUZZ_CHECK(strcmp(a->expect[i].name, b->expect[i].name) == 0, "expect differs");
	FUZZ_CHECK(same_double(a->duration_s, b->duration_s) && same_double(a->timeout_s, b->timeout_s),
		   "times differ");
}

static void check_shards(const struct test_case *c, size_t n)
{
	char err[MSG_CAP];
	size_t *idx = malloc(n * sizeof *idx);
	unsigned char *seen = calloc(n, 1);
	FUZZ_CHECK(idx && seen, "out of memory");
	FUZZ_CHECK(case_shard(c, n, 1, 1, idx, err, sizeof err) == (long)n, "1/1: %s", err);
	for (unsigned k = 1; k <= 2; k++) {
		long m = case_shard(c, n, k, 2, idx, err, sizeof err);
		FUZZ_CHECK(m >= 0, "%u/2: %s", k, err);
		for (long j = 0; j < m; j++)
			seen[idx[j]]++;
	}
	for (size_t i = 0; i < n; i++)
		FUZZ_CHECK(seen[i] == 1, "case %zu in %u shards", i, seen[i]);
	free(idx);
	free(seen);
}

static void free_all(struct test_case *c, size_t n)
{
	for (size_t i = 0; i < n; i++)
		case_free(&c[i]);
	free(c);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char err[MSG_CAP], err2[MSG_CAP];
	struct test_case *c = NULL, *c2 = NULL;
	size_t n = 0, n2 = 0;
	memset(err, 0x55, sizeof err);
	int rc = case_file_parse("fuzz.yaml", (const char *)data, size, &c, &n, err, sizeof err);
	int rc2 = case_file_parse("fuzz.yaml", (const char *)data, size, &c2, &n2, err2, sizeof err2);
	FUZZ_CHECK(rc == rc2, "twice: %d then %d", rc, rc2);
	if (rc != 0) {
		FUZZ_CHECK(rc == -1 && c == NULL && n == 0, "a refusal appended %zu cases", n);
		check_refusal(err);
		FUZZ_CHECK(strcmp(err, err2) == 0, "twice: '%s' then '%s'", err, err2);
		return 0;
	}
	FUZZ_CHECK(n >= 1 && n <= CASE_SWEEP_MAX && n == n2, "%zu cases (then %zu)", n, n2);
	for (size_t i = 0; i < n; i++) {
		check_case(&c[i]);
		check_same(&c[i], &c2[i]);
	}
	check_shards(c, n);
	free_all(c, n);
	free_all(c2, n2);
	return 0;
}
