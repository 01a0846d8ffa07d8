/* case.c - freeing a test case and a result, and the names of the
 * expectation kinds and verdicts (case.h). */
#include <stdlib.h>
#include <string.h>

#include "case.h"

static const char *const expect_names[EXPECT_KIND_COUNT] = {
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
	return (unsigned)k < EXPECT_KIND_COUNT ? expect_names[k] : "unknown";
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

static void kv_free(struct case_kv *kv, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		free(kv[i].key);
		free(kv[i].value);
	}
	free(kv);
}

static void profile_free(struct profile *p)
{
	for (size_t i = 0; i < p->n; i++) {
		free(p->seg[i].t_s);
		free(p->seg[i].v);
	}
	free(p->seg);
}

void case_free(struct test_case *c)
{
	if (c == NULL)
		return;
	free(c->file);
	free(c->suite);
	free(c->name);
	kv_free(c->plant, c->n_plant);
	kv_free(c->safety, c->n_safety);
	kv_free(c->server, c->n_server);
	free(c->controller.command);
	profile_free(&c->reference);
	profile_free(&c->operator_force);
	free(c->faults);
	for (size_t i = 0; i < c->sweep.n_axes; i++) {
		free(c->sweep.axes[i].param);
		free(c->sweep.axes[i].values);
	}
	free(c->sweep.axes);
	for (size_t i = 0; i < c->n_expect; i++) {
		free(c->expect[i].name);
		free(c->expect[i].signal);
	}
	free(c->expect);
	memset(c, 0, sizeof *c);
}

void case_result_free(struct case_result *r)
{
	if (r == NULL)
		return;
	free(r->verdicts);
	r->verdicts = NULL;
	r->n_verdicts = 0;
}
