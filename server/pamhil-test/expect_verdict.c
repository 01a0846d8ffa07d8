/* expect_verdict.c - filling a verdict and the checks every kind starts
 * with (expect_judge.h): shared by expect.c and expect_safety.c, so that
 * neither needs the other. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>

#include "expect_judge.h"

static const char *kind_name(const struct verdict *v)
{
	return expect_kind_name(v->kind);
}

void judge_say(struct verdict *v, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(v->message, sizeof v->message, fmt, ap);
	va_end(ap);
}

void judge_set(struct verdict *v, enum verdict_status st, double measured, double bound,
	       double first_fail_s)
{
	v->status = st;
	v->measured = measured;
	v->bound = bound;
	v->first_fail_s = st == VERDICT_FAIL ? first_fail_s : NAN;
}

const char *judge_window_text(char *buf, size_t len, double from, double to)
{
	if (isnan(from) && isnan(to))
		return "over the run";
	char a[32], b[32];
	if (isnan(from))
		snprintf(a, sizeof a, "start");
	else
		snprintf(a, sizeof a, "%g", from);
	if (isnan(to))
		snprintf(b, sizeof b, "end");
	else
		snprintf(b, sizeof b, "%g", to);
	snprintf(buf, len, "in [%s, %s] s", a, b);
	return buf;
}

bool judge_need_rows(const struct judge *j, struct verdict *v)
{
	if (j->t == NULL) {
		judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
		judge_say(v, "%s: no recording to judge", kind_name(v));
		return false;
	}
	if (j->t->n_rows == 0 || j->tcol < 0) {
		judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
		judge_say(v, "%s: the recording has no rows", kind_name(v));
		return false;
	}
	return true;
}

bool judge_need_column(const struct judge *j, const char *name, int *col, struct verdict *v)
{
	*col = pamhil_rec_column(j->t, name);
	if (*col >= 0)
		return true;
	judge_set(v, VERDICT_ERROR, NAN, NAN, NAN);
	judge_say(v, "%s: the recording has no %s column", kind_name(v), name);
	return false;
}
