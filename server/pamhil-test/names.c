/* names.c - the names of expectation kinds and verdicts (case.h) and the
 * result's destructor, for the judge's library and its tests. The case
 * parser's case.c defines the same three functions; one of the two copies
 * goes when both are built together. */
#include <stdlib.h>
#include <string.h>

#include "case.h"

static const char *const kind_names[EXPECT_KIND_COUNT] = {
	[EXPECT_SETTLE] = "settle",
	[EXPECT_OVERSHOOT] = "overshoot",
	[EXPECT_RMS_ERROR] = "rms_error",
	[EXPECT_NEVER] = "never",
	[EXPECT_TRIP] = "trip",
	[EXPECT_NO_TRIP] = "no_trip",
	[EXPECT_NO_REJECTED] = "no_rejected",
	[EXPECT_WATCHDOG] = "watchdog",
	[EXPECT_VALUE] = "value",
	[EXPECT_PEAK] = "peak",
};

const char *expect_kind_name(enum expect_kind k)
{
	return (unsigned)k < EXPECT_KIND_COUNT ? kind_names[k] : "unknown";
}

const char *verdict_status_name(enum verdict_status s)
{
	switch (s) {
	case VERDICT_PASS:
		return "pass";
	case VERDICT_FAIL:
		return "fail";
	case VERDICT_ERROR:
		return "error";
	}
	return "unknown";
}

void case_result_free(struct case_result *r)
{
	if (r == NULL)
		return;
	free(r->verdicts);
	r->verdicts = NULL;
	r->n_verdicts = 0;
}
