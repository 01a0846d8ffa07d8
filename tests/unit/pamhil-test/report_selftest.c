/* report_selftest.c - writes the synthetic results (synthetic_results.c)
 * as both reports, for test_junit_consumer.py to read with a real JUnit
 * consumer and hold against the JSON.
 *
 *     report_selftest REPORT.json REPORT.xml
 */
#include <stdio.h>
#include <stdlib.h>

#include "report.h"
#include "synthetic_results.h"

int main(int argc, char **argv)
{
	if (argc != 3) {
		fprintf(stderr, "usage: report_selftest REPORT.json REPORT.xml\n");
		return 2;
	}
	struct case_result *r;
	size_t n;
	synthetic_results(&r, &n);
	char err[512];
	int rc = 0;
	if (report_write_json(argv[1], r, n, 4.1, err, sizeof err) != 0 ||
	    report_write_junit(argv[2], r, n, err, sizeof err) != 0) {
		fprintf(stderr, "report_selftest: %s\n", err);
		rc = 1;
	}
	for (size_t i = 0; i < n; i++)
		case_result_free(&r[i]);
	free(r);
	return rc;
}
