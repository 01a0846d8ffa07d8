/* synthetic_results.h - case results with every status, NaNs, awkward
 * numbers and text that XML and JSON must escape, for the report tests. */
#ifndef SYNTHETIC_RESULTS_H
#define SYNTHETIC_RESULTS_H

#include <stddef.h>

#include "case.h"

/* *r gets n results (heap; free each with case_result_free, then r). */
void synthetic_results(struct case_result **r, size_t *n);

#endif
