/* case_sweep.h - a parsed case's sweep expanded into one case per grid
 * combination or random draw (docs/testing.md, "sweep"). Used by
 * case_yaml.c; case_file.h is the API of both. */
#ifndef PAMHIL_TEST_CASE_SWEEP_H
#define PAMHIL_TEST_CASE_SWEEP_H

#include <stddef.h>
#include <stdint.h>

#include "case.h"

#define CASE_SWEEP_MAX 10000 /* cases per file */
#define CASE_SWEEP_AXES_MAX 16 /* a case_result's param slots */

/* How many cases the sweep makes; CASE_SWEEP_MAX + 1 for any number beyond. */
size_t case_sweep_count(const struct case_sweep *s);

/* base's sweep (kind GRID or RANDOM) as deep copies of base, each with its
 * parameters set in `plant` (appended, or replacing the key's value) and its
 * name NAME[P=V,...] (V %g); each keeps its parameters as sweep axes with
 * n = 1 and kind SWEEP_NONE. 0 and *out (n_out cases), or -1 with
 * "FILE:LINE:COLUMN: sweep: what" in err (line, column: the sweep's). */
int case_sweep_expand(const struct test_case *base, int line, int column, struct test_case **out,
		      size_t *n_out, char *err, size_t errlen);

/* The random draws' generator (xoshiro256** seeded by splitmix64): the same
 * numbers on every machine. */
struct case_rng {
	uint64_t s[4];
};
void case_rng_seed(struct case_rng *r, uint64_t seed);
/* Uniform in [0, 1), 53 bits. */
double case_rng_uniform(struct case_rng *r);

#endif
