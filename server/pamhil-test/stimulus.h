/* stimulus.h - a case's reference and operator-force profiles written as
 * the stimulus table pamhild replays (`pamhild --stimulus FILE`,
 * docs/topics.md): piecewise linear rows, a repeated t_s a step. Rows are
 * only where a profile needs them (segment boundaries, ramp ends, table
 * points, every period inside a sine), so an hour at 10 kHz of steps stays
 * a few rows. */
#ifndef PAMHIL_TEST_STIMULUS_H
#define PAMHIL_TEST_STIMULUS_H

#include <stdbool.h>

#include "case.h"

/* true if the case has a profile to replay. */
bool stimulus_needed(const struct test_case *c);
/* 0, or -1 with one line in err. */
int stimulus_write(const struct test_case *c, const char *path, char *err, size_t errlen);

#endif
