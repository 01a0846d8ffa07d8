/* case_sweep.c - a case's sweep as one case per grid combination or random
 * draw (case_sweep.h), and the cases of one --shard K/N (case_file.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_file.h"
#include "case_sweep.h"
#include "yaml_tree.h"

/* ---- the generator: xoshiro256** (Blackman, Vigna), seeded by splitmix64 ---- */

static uint64_t splitmix64(uint64_t *x)
{
	uint64_t z = (*x += 0x9e3779b97f4a7c15u);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
	return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
	return (x << k) | (x >> (64 - k));
}

void case_rng_seed(struct case_rng *r, uint64_t seed)
{
	for (int i = 0; i < 4; i++)
		r->s[i] = splitmix64(&seed);
}

static uint64_t rng_next(struct case_rng *r)
{
	uint64_t *s = r->s;
	const uint64_t out = rotl(s[1] * 5, 7) * 9;
	const uint64_t t = s[1] << 17;
	s[2] ^= s[0];
	s[3] ^= s[1];
	s[1] ^= s[2];
	s[0] ^= s[3];
	s[2] ^= t;
	s[3] = rotl(s[3], 45);
	return out;
}

double case_rng_uniform(struct case_rng *r)
{
	return (double)(rng_next(r) >> 11) * 0x1.0p-53;
}

/* lo + (hi - lo) u in one rounding (fma is exact-then-rounded on every IEEE
 * machine, where a compiler may or may not fuse a * b + c) */
static double draw(struct case_rng *r, double lo, double hi)
{
	const double v = fma(hi - lo, case_rng_uniform(r), lo);
	return v > hi ? hi : v;
}

/* ---- counting ---- */

size_t case_sweep_count(const struct case_sweep *s)
{
	switch (s->kind) {
	case SWEEP_NONE:
		return 1;
	case SWEEP_RANDOM:
		return s->draws > CASE_SWEEP_MAX ? CASE_SWEEP_MAX + 1 : s->draws;
	case SWEEP_GRID:
		break;
	}
	size_t n = s->n_axes ? 1 : 0;
	for (size_t i = 0; i < s->n_axes; i++) {
		n *= s->axes[i].n;
		if (n > CASE_SWEEP_MAX)
			return CASE_SWEEP_MAX + 1;
	}
	return n;
}

/* ---- deep copies (a failed allocation leaves a NULL and clears ok; every
 * count stays true to what is allocated, so case_free frees any of it) ---- */

static char *dup_str(const char *s, bool *ok)
{
	if (s == NULL)
		return NULL;
	char *d = strdup(s);
	if (d == NULL)
		*ok = false;
	return d;
}

static void *dup_mem(const void *p, size_t n, size_t size, bool *ok)
{
	if (p == NULL || n == 0)
		return NULL;
	void *d = malloc(n * size);
	if (d == NULL)
		*ok = false;
	else
		memcpy(d, p, n * size);
	return d;
}

static struct case_kv *dup_kv(const struct case_kv *kv, size_t *n, bool *ok)
{
	struct case_kv *d = dup_mem(kv, *n, sizeof *kv, ok);
	if (d == NULL) {
		*n = 0;
		return NULL;
	}
	for (size_t i = 0; i < *n; i++) {
		d[i].key = dup_str(kv[i].key, ok);
		d[i].value = dup_str(kv[i].value, ok);
	}
	return d;
}

static void dup_profile(const struct profile *src, struct profile *dst, bool *ok)
{
	dst->seg = dup_mem(src->seg, src->n, sizeof *src->seg, ok);
	if (dst->seg == NULL) {
		dst->n = 0;
		return;
	}
	for (size_t i = 0; i < src->n; i++) {
		struct profile_segment *s = &dst->seg[i];
		s->t_s = dup_mem(src->seg[i].t_s, s->n_points, sizeof *s->t_s, ok);
		s->v = dup_mem(src->seg[i].v, s->n_points, sizeof *s->v, ok);
		if (s->t_s == NULL || s->v == NULL)
			s->n_points = 0;
	}
}

/* Everything but the sweep. */
static void dup_case(const struct test_case *src, struct test_case *dst, bool *ok)
{
	*dst = *src;
	memset(&dst->sweep, 0, sizeof dst->sweep);
	dst->file = dup_str(src->file, ok);
	dst->suite = dup_str(src->suite, ok);
	dst->name = dup_str(src->name, ok);
	dst->plant = dup_kv(src->plant, &dst->n_plant, ok);
	dst->safety = dup_kv(src->safety, &dst->n_safety, ok);
	dst->server = dup_kv(src->server, &dst->n_server, ok);
	dst->controller.command = dup_str(src->controller.command, ok);
	dup_profile(&src->reference, &dst->reference, ok);
	dup_profile(&src->operator_force, &dst->operator_force, ok);
	dst->faults = dup_mem(src->faults, src->n_faults, sizeof *src->faults, ok);
	if (dst->faults == NULL)
		dst->n_faults = 0;
	dst->expect = dup_mem(src->expect, src->n_expect, sizeof *src->expect, ok);
	if (dst->expect == NULL)
		dst->n_expect = 0;
	for (size_t i = 0; i < dst->n_expect; i++) {
		dst->expect[i].name = dup_str(src->expect[i].name, ok);
		dst->expect[i].signal = dup_str(src->expect[i].signal, ok);
	}
}

/* ---- one expanded case ---- */

/* The shortest %g text that reads back to exactly v (as the INI gives it to pamhild). */
static void exact_text(double v, char *buf, size_t len)
{
	for (int digits = 6; digits <= 17; digits++) {
		snprintf(buf, len, "%.*g", digits, v);
		if (strtod(buf, NULL) == v)
			return;
	}
}

static void set_plant(struct test_case *c, const char *param, double v, bool *ok)
{
	char text[40];
	exact_text(v, text, sizeof text);
	for (size_t i = 0; i < c->n_plant; i++) {
		if (c->plant[i].key && strcmp(c->plant[i].key, param) == 0) {
			free(c->plant[i].value);
			c->plant[i].value = dup_str(text, ok);
			return;
		}
	}
	struct case_kv *g = realloc(c->plant, (c->n_plant + 1) * sizeof *g);
	if (g == NULL) {
		*ok = false;
		return;
	}
	c->plant = g;
	g[c->n_plant++] = (struct case_kv){dup_str(param, ok), dup_str(text, ok), 0, 0};
}

/* base with vals[] set, named NAME[P=V,...]; -1: out of memory, -2: the name is too long */
static int make_case(const struct test_case *base, const double *vals, struct test_case *out)
{
	const struct case_sweep *s = &base->sweep;
	bool ok = true;
	char name[2 * CASE_NAME_MAX];
	size_t len = (size_t)snprintf(name, sizeof name, "%s[", base->name);
	dup_case(base, out, &ok);
	out->sweep.axes = calloc(s->n_axes, sizeof *out->sweep.axes);
	ok = ok && out->sweep.axes != NULL;
	for (size_t j = 0; ok && j < s->n_axes; j++) {
		struct case_sweep_axis *a = &out->sweep.axes[j];
		out->sweep.n_axes = j + 1;
		a->param = dup_str(s->axes[j].param, &ok);
		a->values = malloc(sizeof *a->values);
		ok = ok && a->values != NULL;
		if (!ok)
			break;
		a->n = 1;
		a->values[0] = a->lo = a->hi = vals[j];
		set_plant(out, s->axes[j].param, vals[j], &ok);
		if (len < sizeof name)
			len += (size_t)snprintf(name + len, sizeof name - len, "%s%s=%g", j ? "," : "",
						s->axes[j].param, vals[j]);
	}
	if (len < sizeof name)
		len += (size_t)snprintf(name + len, sizeof name - len, "]");
	if (!ok)
		return -1;
	free(out->name);
	out->name = dup_str(name, &ok);
	if (!ok)
		return -1;
	return len >= CASE_NAME_MAX ? -2 : 0;
}

static int cmp_name_ptr(const void *a, const void *b)
{
	return strcmp(**(char *const *const *)a, **(char *const *const *)b);
}

/* Two draws whose %g values print alike make one name twice. */
static const char *duplicate_name(const struct test_case *cs, size_t n, bool *oom)
{
	char *const **names = malloc(n * sizeof *names);
	const char *dup = NULL;
	if (names == NULL) {
		*oom = true;
		return NULL;
	}
	for (size_t i = 0; i < n; i++)
		names[i] = &cs[i].name;
	qsort(names, n, sizeof *names, cmp_name_ptr);
	for (size_t i = 1; i < n && dup == NULL; i++)
		if (strcmp(*names[i], *names[i - 1]) == 0)
			dup = *names[i];
	free(names);
	return dup;
}

static int fail(const struct test_case *base, int line, int column, char *err, size_t errlen,
		const char *what, const char *name)
{
	snprintf(err, errlen, "%s:%d:%d: sweep: %s%s", base->file, line, column, what, name ? name : "");
	ytree_one_line(err);
	return -1;
}

static void axis_values(const struct case_sweep *s, size_t i, struct case_rng *rng, double *vals)
{
	if (s->kind == SWEEP_GRID) {
		/* the last axis fastest */
		for (size_t j = s->n_axes; j-- > 0;) {
			vals[j] = s->axes[j].values[i % s->axes[j].n];
			i /= s->axes[j].n;
		}
	} else {
		for (size_t j = 0; j < s->n_axes; j++)
			vals[j] = draw(rng, s->axes[j].lo, s->axes[j].hi);
	}
}

int case_sweep_expand(const struct test_case *base, int line, int column, struct test_case **out,
		      size_t *n_out, char *err, size_t errlen)
{
	const struct case_sweep *s = &base->sweep;
	const size_t n = case_sweep_count(s);
	*out = NULL;
	*n_out = 0;
	if (s->kind == SWEEP_NONE || n == 0 || n > CASE_SWEEP_MAX || s->n_axes > CASE_SWEEP_AXES_MAX)
		return fail(base, line, column, err, errlen, "1 to 10000 cases of 1 to 16 parameters", NULL);
	struct test_case *cs = calloc(n, sizeof *cs);
	if (cs == NULL)
		return fail(base, line, column, err, errlen, "out of memory", NULL);
	struct case_rng rng;
	double vals[CASE_SWEEP_AXES_MAX];
	case_rng_seed(&rng, base->seed);
	int rc = 0;
	size_t made = 0;
	for (; made < n && rc == 0; made++) {
		axis_values(s, made, &rng, vals);
		rc = make_case(base, vals, &cs[made]);
	}
	const char *dup = NULL;
	bool oom = rc == -1;
	if (rc == 0)
		dup = duplicate_name(cs, n, &oom);
	if (rc == -2)
		fail(base, line, column, err, errlen, "a case name longer than 127 characters: ",
		     cs[made - 1].name);
	else if (oom)
		fail(base, line, column, err, errlen, "out of memory", NULL);
	else if (dup)
		fail(base, line, column, err, errlen,
		     "two cases print the same name (values equal to 6 digits): ", dup);
	if (rc != 0 || oom || dup) {
		for (size_t i = 0; i < made; i++)
			case_free(&cs[i]);
		free(cs);
		return -1;
	}
	*out = cs;
	*n_out = n;
	return 0;
}

/* ---- sharding ---- */

/* "SUITE/NAME" read one character at a time, without building it */
struct joined {
	const char *part[3];
	int i;
	const char *p;
};

static void joined_start(struct joined *j, const struct test_case *c)
{
	j->part[0] = c->suite ? c->suite : "";
	j->part[1] = "/";
	j->part[2] = c->name ? c->name : "";
	j->i = 0;
	j->p = j->part[0];
}

static int joined_next(struct joined *j)
{
	while (j->i < 3) {
		if (*j->p)
			return (unsigned char)*j->p++;
		if (++j->i < 3)
			j->p = j->part[j->i];
	}
	return -1;
}

/* strcmp of the two "SUITE/NAME" */
static int cmp_cases(const void *a, const void *b, void *arg)
{
	const struct test_case *cases = arg;
	struct joined ja, jb;
	joined_start(&ja, &cases[*(const size_t *)a]);
	joined_start(&jb, &cases[*(const size_t *)b]);
	for (;;) {
		const int ca = joined_next(&ja), cb = joined_next(&jb);
		if (ca != cb)
			return ca < cb ? -1 : 1;
		if (ca < 0)
			return 0;
	}
}

long case_shard(const struct test_case *cases, size_t n, unsigned k, unsigned of, size_t *idx,
		char *err, size_t errlen)
{
	if (of == 0 || k == 0 || k > of) {
		snprintf(err, errlen, "--shard %u/%u: K/N with 1 <= K <= N", k, of);
		return -1;
	}
	if (n == 0)
		return 0;
	size_t *order = malloc(n * sizeof *order);
	if (order == NULL) {
		snprintf(err, errlen, "--shard: out of memory");
		return -1;
	}
	for (size_t i = 0; i < n; i++)
		order[i] = i;
	qsort_r(order, n, sizeof *order, cmp_cases, (void *)cases);
	long count = 0;
	for (size_t r = 0; r < n; r++) {
		if (r > 0 && cmp_cases(&order[r - 1], &order[r], (void *)cases) == 0) {
			const struct test_case *a = &cases[order[r - 1]], *b = &cases[order[r]];
			snprintf(err, errlen, "case %s/%s twice (in %s and %s): names must be unique",
				 a->suite, a->name, a->file ? a->file : "?", b->file ? b->file : "?");
			ytree_one_line(err);
			free(order);
			return -1;
		}
		if (r % of == k - 1)
			idx[count++] = order[r];
	}
	free(order);
	return count;
}
