/* run_case.h - one case run end to end in the calling process (a worker
 * of `pamhil-test run`): its own pamhild on its own DDS domain, the
 * controller under test, the fault schedule, the recording judged. */
#ifndef PAMHIL_TEST_RUN_CASE_H
#define PAMHIL_TEST_RUN_CASE_H

#include <stdbool.h>

#include "case.h"

struct runner_opts {
	const char *pamhild;   /* the server's binary */
	const char *out_dir;   /* cases go to OUT/SUITE/NAME/ */
	unsigned domain_base;  /* a case of worker slot s runs on domain_base + s */
	const char *examples_dir; /* {examples}; NULL: not known */
	/* DDS Security identities DIR/NAME (docs/security.md), NULL: none: the
	 * runner's own participant, the pamhild it starts, {security} */
	const char *security;
	const char *server_security;
	const char *controller_security;
	bool plot;
	bool verbose;
};

/* The case's output directory (OUT/SUITE/NAME). */
void run_case_dir(const struct test_case *c, const struct runner_opts *o, char *buf, size_t len);
/* A result named after the case (its sweep draw as params), status PASS. */
void run_case_result_init(const struct test_case *c, struct case_result *r);
/* Runs the case; fills r (its verdicts, or status ERROR and r->error). */
void run_case(const struct test_case *c, const struct runner_opts *o, unsigned slot,
	      struct case_result *r);

#endif
