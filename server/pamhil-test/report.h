/* report.h - pamhil-test's reports: JSON (the whole truth; merge reads it
 * back), JUnit XML (for CI), and a case's plot (gnuplot). Formats:
 * docs/testing.md, "Reports". Functions return 0, or -1 with one line in err. */
#ifndef PAMHIL_TEST_REPORT_H
#define PAMHIL_TEST_REPORT_H

#include <stddef.h>

#include "case.h"
#include "rec_table.h"

/* The whole run's report; cases as given (callers sort by SUITE/NAME). */
int report_write_json(const char *path, const struct case_result *r, size_t n, double wall_s,
		      char *err, size_t errlen);
int report_write_junit(const char *path, const struct case_result *r, size_t n, char *err,
		       size_t errlen);
/* A report written by report_write_json (a shard's); appends its cases to
 * *r (realloc'd, *n updated) and adds its wall time to *wall_s. */
int report_read_json(const char *path, struct case_result **r, size_t *n, double *wall_s,
		     char *err, size_t errlen);
/* One case as a JSON object in its own file (verdicts.json: a worker
 * process hands its result to the runner this way), and read back. */
int report_write_case(const char *path, const struct case_result *r, char *err, size_t errlen);
int report_read_case(const char *path, struct case_result *r, char *err, size_t errlen);
/* The case's PNG: signal and reference, settle bands, fault and trip times. */
int report_plot(const struct test_case *c, const struct case_result *r, const struct pamhil_rec_table *t,
		const char *png_path, char *err, size_t errlen);

#endif
