/* expect_judge.h - what the expectation judges (expect.c: the signal
 * kinds and the case; expect_safety.c: the safety kinds) share. Internal
 * to the judge; conventions: expect.c's head comment. */
#ifndef PAMHIL_TEST_EXPECT_JUDGE_H
#define PAMHIL_TEST_EXPECT_JUDGE_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>

#include "expect.h"
#include "profile.h"

#define EPS_T 1e-9   /* s: plant-time comparisons */
#define EPS_MS 1e-6  /* ms: delay comparisons */

struct judge {
	const struct test_case *c;
	const struct run_facts *f;
	const struct pamhil_rec_table *t;
	int tcol;          /* t_s */
	double period_s;   /* the facts', or the recording's first step */
};

static inline double row_t(const struct judge *j, size_t r)
{
	return pamhil_rec_at(j->t, r, j->tcol);
}

static inline double t_end(const struct judge *j)
{
	return row_t(j, j->t->n_rows - 1);
}

/* the reference at t_s, NAN before its first segment */
static inline double ref_at(const struct judge *j, double t_s)
{
	double v;
	/* as replayed (stimulus.h) */
	return profile_eval_held(&j->c->reference, t_s, &v, NULL) ? v : NAN;
}

/* [from, to] inclusive, NAN ends open */
static inline bool in_window(double t, double from, double to)
{
	return (isnan(from) || t >= from - EPS_T) && (isnan(to) || t <= to + EPS_T);
}

/* the verdict's status, measured, bound; first_fail_s only for a FAIL */
void judge_set(struct verdict *v, enum verdict_status st, double measured, double bound,
	       double first_fail_s);
void judge_say(struct verdict *v, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* "over the run", "in [1, 3] s", "in [start, 3] s", "in [1, end] s" */
const char *judge_window_text(char *buf, size_t len, double from, double to);
/* false (the verdict an ERROR) without a recording with rows / the column */
bool judge_need_rows(const struct judge *j, struct verdict *v);
bool judge_need_column(const struct judge *j, const char *name, int *col, struct verdict *v);

/* expect_safety.c */
void judge_trip(const struct judge *j, const struct expectation *e, struct verdict *v);
void judge_no_trip(const struct judge *j, const struct expectation *e, struct verdict *v);
void judge_no_rejected(const struct judge *j, struct verdict *v);
void judge_watchdog(const struct judge *j, const struct expectation *e, struct verdict *v);

#endif
