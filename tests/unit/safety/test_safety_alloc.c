/* test_safety_alloc.c - proves libpamsafety allocates nothing: malloc,
 * calloc, realloc and free are interposed with counters, and every entry
 * point (configuration included) runs over a whole lift-lower cycle, a
 * separation, a trip and a reset while counting. A positive control shows
 * the counter does see an allocation. cmocka is not used here because it
 * allocates itself.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pam_safety.h"
#include "synthetic.h"

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);

static volatile int counting;
static volatile unsigned long allocations;

void *malloc(size_t n)
{
	if (counting)
		allocations++;
	return __libc_malloc(n);
}

void *calloc(size_t n, size_t m)
{
	if (counting)
		allocations++;
	return __libc_calloc(n, m);
}

void *realloc(void *p, size_t n)
{
	if (counting)
		allocations++;
	return __libc_realloc(p, n);
}

void free(void *p)
{
	if (counting && p != NULL)
		allocations++;
	__libc_free(p);
}

#define CHECK(cond)                                                            \
	do {                                                                   \
		if (!(cond)) {                                                 \
			counting = 0;                                          \
			fprintf(stderr, "%s:%d: %s failed\n", __FILE__, __LINE__, #cond); \
			return 1;                                              \
		}                                                              \
	} while (0)

static int exercise(double rate_hz, unsigned long *steps)
{
	struct pam_safety_config cfg;
	struct pam_safety s;
	struct pam_safety_inputs in;
	struct pam_safety_output out;
	char msg[200], buf[4096];
	double dt = 1.0 / rate_hz;

	pam_safety_config_default(&cfg, dt);
	CHECK(pam_safety_config_set(&cfg, "v_max_m_s", "3.1", msg, sizeof msg) == 0);
	CHECK(pam_safety_config_set(&cfg, "p_max_MPa_gauge", "0.66", msg, sizeof msg) == 0);
	CHECK(pam_safety_config_set(&cfg, "actions.load_separation", "damper,hold", msg, sizeof msg) == 0);
	CHECK(pam_safety_config_set(&cfg, "safe_valve", "prop:-0.2", msg, sizeof msg) == 0);
	CHECK(pam_safety_config_set(&cfg, "separation_debounce", "1", msg, sizeof msg) == 0);
	CHECK(pam_safety_config_set(&cfg, "bogus", "1", msg, sizeof msg) == -1);
	CHECK(pam_safety_config_set(&cfg, "v_max_m_s", "-1", msg, sizeof msg) == -1);
	CHECK(pam_safety_config_get(&cfg, "v_max_m_s", buf, sizeof buf) == 0);
	CHECK(pam_safety_config_describe(dt, buf, sizeof buf) > 0);
	CHECK(pam_safety_config_validate(&cfg, msg, sizeof msg) == 0);
	CHECK(pam_safety_actions_format(15, buf, sizeof buf) > 0);

	pam_safety_init(&s, &cfg);
	uint64_t k = 0;
	for (; k <= (uint64_t)llround(7.0 * rate_hz); k++) {
		synthetic_lift_lower(&cfg.model, 30.0, k * dt, &in);
		in.accel_valid = (k & 1) != 0; /* both ways of getting x'' */
		in.period = k;
		CHECK(pam_safety_step(&s, &cfg, &in, &out) == 0);
	}
	double t0 = k * dt + 1.0;
	int tripped = 0;
	for (uint64_t j = 0; j < (uint64_t)llround(1.2 * rate_hz); j++) {
		synthetic_separation(&cfg.model, 30.0, 0.24, t0 + 0.1, t0 + j * dt, &in);
		if (in.x_m > 0.3) /* comes to rest below the stop */
			in.x_m = 0.3, in.v_m_s = 0.0, in.a_m_s2 = 0.0, in.muscle_force_N = 490.0;
		in.period = k + j;
		tripped += pam_safety_step(&s, &cfg, &in, &out);
		if (j == (uint64_t)llround(0.2 * rate_hz)) /* 0.1 s after the loss */
			CHECK(pam_safety_reset(&s, &cfg, &in, &out) == 0);
	}
	CHECK(tripped == 1);
	CHECK(pam_safety_reset(&s, &cfg, &in, &out) == 1 && out.transition);
	pam_safety_declare_load(&s, 12.0);
	*steps = (unsigned long)k + (unsigned long)llround(1.2 * rate_hz);
	return 0;
}

int main(void)
{
	static const double rates[] = {100, 1000, 10000};
	unsigned long steps;

	/* positive control: the counter sees an allocation the test makes */
	counting = 1;
	char *volatile p = malloc(16);
	free(p);
	counting = 0;
	if (allocations != 2) {
		fprintf(stderr, "malloc interposition does not work (%lu)\n", allocations);
		return 1;
	}

	for (size_t i = 0; i < sizeof rates / sizeof rates[0]; i++) {
		allocations = 0;
		counting = 1;
		int rc = exercise(rates[i], &steps);
		counting = 0;
		if (rc != 0)
			return 1;
		printf("# %6.0f Hz: %lu steps, config, trip and reset: %lu allocations\n", rates[i],
		       steps, allocations);
		if (allocations != 0) {
			fprintf(stderr, "libpamsafety allocated %lu times\n", allocations);
			return 1;
		}
	}
	printf("ok: libpamsafety allocates nothing\n");
	return 0;
}
