/* expect.h - the expectations of a case judged on what its run left
 * (docs/testing.md, "expect"). Pure: no I/O. */
#ifndef PAMHIL_TEST_EXPECT_H
#define PAMHIL_TEST_EXPECT_H

#include <stdbool.h>
#include <stdint.h>

#include "case.h"
#include "rec_table.h"

struct run_facts {
	const struct pamhil_rec_table *rec;  /* pamhild's recording of the case */
	bool have_status;             /* a final ServerStatus was seen */
	uint64_t rejected;            /* its rejected[] summed, unknown_rig excepted */
	double controller_stopped_s;  /* plant time the runner killed the controller; NAN: not */
	double watchdog_timeout_s;    /* the case's [safety] watchdog_timeout_s (default 0.1) */
	double period_s;              /* 1 / rate */
};

/* One verdict per expectation into out->verdicts (allocated; free with
 * case_result_free), and out->status (PASS, or FAIL if any failed, ERROR if
 * any could not be judged, e.g. an unknown signal). Only n_verdicts,
 * verdicts and status are written (and error, out of memory): the rest of
 * the result is the runner's. f->rec may be NULL (no recording): every
 * kind but no_rejected is then an ERROR. */
void expect_judge(const struct test_case *c, const struct run_facts *f, struct case_result *out);

/* A fault kind (pamhil_FAULT_*) as the case file writes it: "separate",
 * "load", "sensor-bias", ...; "fault" if unknown. */
const char *expect_fault_kind_name(int32_t kind);

#endif
