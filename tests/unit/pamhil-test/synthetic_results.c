/* synthetic_results.c - see synthetic_results.h. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synthetic_results.h"

static void verdict(struct verdict *v, const char *name, enum expect_kind k,
		    enum verdict_status st, double measured, double bound, double first_fail,
		    const char *msg)
{
	snprintf(v->name, sizeof v->name, "%s", name);
	v->kind = k;
	v->status = st;
	v->measured = measured;
	v->bound = bound;
	v->first_fail_s = first_fail;
	snprintf(v->message, sizeof v->message, "%s", msg);
}

static struct case_result *base(struct case_result *r, const char *suite, const char *name,
				enum verdict_status st, size_t n_verdicts)
{
	memset(r, 0, sizeof *r);
	snprintf(r->suite, sizeof r->suite, "%s", suite);
	snprintf(r->name, sizeof r->name, "%s", name);
	snprintf(r->file, sizeof r->file, "examples/cases/%s.yaml", suite);
	r->status = st;
	r->wall_s = 0.1 + 0.7;          /* not exactly 0.8 */
	r->plant_s = 6.0;
	r->seed = UINT64_C(9223372036854775807);
	r->n_verdicts = n_verdicts;
	r->verdicts = n_verdicts ? calloc(n_verdicts, sizeof *r->verdicts) : NULL;
	return r;
}

void synthetic_results(struct case_result **out, size_t *n)
{
	*n = 5;
	struct case_result *r = calloc(*n, sizeof *r);
	*out = r;

	base(&r[0], "pid", "pid-step-0.8", VERDICT_PASS, 2);
	snprintf(r[0].recording, sizeof r[0].recording, "out/pid/pid-step-0.8/recording.csv");
	snprintf(r[0].server_log, sizeof r[0].server_log, "out/pid/pid-step-0.8/server.log");
	snprintf(r[0].controller_log, sizeof r[0].controller_log, "out/pid/pid-step-0.8/controller.log");
	verdict(&r[0].verdicts[0], "settle", EXPECT_SETTLE, VERDICT_PASS, 1.315, 2.0, NAN,
		"settle: |arm_position_m - 0.8| <= 0.01 from t=2 s: within from t=1.315 s");
	verdict(&r[0].verdicts[1], "no_trip", EXPECT_NO_TRIP, VERDICT_PASS, NAN, NAN, NAN,
		"no_trip over the run: normal at every row (6000)");

	base(&r[1], "pid", "pid-sweep[m=20,h=800]", VERDICT_FAIL, 3);
	r[1].n_params = 2;
	snprintf(r[1].param_name[0], sizeof r[1].param_name[0], "m");
	r[1].param_value[0] = 20.0;
	snprintf(r[1].param_name[1], sizeof r[1].param_name[1], "h");
	r[1].param_value[1] = 1.0 / 3.0;
	snprintf(r[1].plot, sizeof r[1].plot, "out/pid/pid-sweep[m=20,h=800]/plot.png");
	verdict(&r[1].verdicts[0], "settle", EXPECT_SETTLE, VERDICT_FAIL, 2.351, 2.0, 2.35,
		"settle: |arm_position_m - 0.8| <= 0.01 from t=2 s: exceeded 0.0123 at t=2.35 s");
	verdict(&r[1].verdicts[1], "holds-high", EXPECT_SETTLE, VERDICT_PASS, 0.5, 1.5, NAN, "ok");
	verdict(&r[1].verdicts[2], "overshoot", EXPECT_OVERSHOOT, VERDICT_FAIL, 0.06, 0.05,
		0.989, "overshoot: <tag> & \"quotes\" 'apostrophes' > 0.05");

	base(&r[2], "safety", "separation", VERDICT_ERROR, 1);
	snprintf(r[2].error, sizeof r[2].error,
		 "pamhild exited: status 2\n\tbad \x01\x1f control, \xCE\xA9\xCE\xBC UTF-8, "
		 "bad byte \xFF, ]]> end");
	r[2].wall_s = NAN;
	r[2].plant_s = NAN;
	r[2].seed = 0;
	verdict(&r[2].verdicts[0], "trip", EXPECT_TRIP, VERDICT_ERROR, NAN, 1.0, NAN,
		"trip: no recording to judge");

	base(&r[3], "pid", "pid-ramp", VERDICT_ERROR, 2);
	verdict(&r[3].verdicts[0], "value", EXPECT_VALUE, VERDICT_ERROR, NAN, NAN, NAN,
		"value: unknown signal \"lod_kg\" (a recording column, reference_position_m or tracking_error_m)");
	verdict(&r[3].verdicts[1], "peak", EXPECT_PEAK, VERDICT_FAIL, 3.5e-310, -1e300, 1e-5,
		"peak: tiny & huge");

	base(&r[4], "watchdog", "kill-at-3", VERDICT_FAIL, 1);
	verdict(&r[4].verdicts[0], "dies-quietly", EXPECT_WATCHDOG, VERDICT_FAIL, 103.0, 101.0, 3.103,
		"watchdog: trip within 100 + 1 ms of the last command after the stop at t=3 s: "
		"last command at t=3.002 s, tripped at t=3.105 s, after 103 ms");
}
