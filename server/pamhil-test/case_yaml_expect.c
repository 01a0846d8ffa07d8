/* case_yaml_expect.c - a case file's `expect:` (docs/testing.md,
 * "expect"): each item one kind with its keys, bounds and defaults, the
 * signals pamhild's recording has, trip causes by the IDL's names,
 * and every verdict's name once. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_yaml.h"
#include "pam_safety.h"
#include "pamhil_recording.h"
#include "pamhil_types.h"

_Static_assert(PAM_CAUSE_COUNT == pamhil_CAUSE_COUNT, "libpamsafety's causes are the IDL's");
_Static_assert(PAM_CAUSE_WATCHDOG == pamhil_CAUSE_WATCHDOG, "libpamsafety's causes are the IDL's");

#define MS_MAX 3.6e6 /* an hour, for the ms bounds of expectations */

/* ---- expect ---- */

#define SIGNAL 1u
#define WINDOW 2u /* from, to */

static const struct expect_spec {
	unsigned common;         /* SIGNAL, WINDOW */
	const char *keys[6];     /* its own keys */
} expect_specs[EXPECT_KIND_COUNT] = {
	[EXPECT_SETTLE] = {SIGNAL, {"value", "tolerance", "by"}},
	[EXPECT_OVERSHOOT] = {SIGNAL | WINDOW, {"max", "target"}},
	[EXPECT_RMS_ERROR] = {SIGNAL | WINDOW, {"max"}},
	[EXPECT_NEVER] = {SIGNAL | WINDOW, {"above", "below", "abs_above"}},
	[EXPECT_TRIP] = {0, {"cause", "within_ms", "fault"}},
	[EXPECT_NO_TRIP] = {WINDOW, {0}},
	[EXPECT_NO_REJECTED] = {0, {0}},
	[EXPECT_WATCHDOG] = {0, {"slack_ms"}},
	[EXPECT_VALUE] = {SIGNAL, {"at", "min", "max"}},
	[EXPECT_PEAK] = {SIGNAL | WINDOW, {"abs", "min", "max"}},
};

static int check_signal(struct parse *p, const struct ynode *n, const char *key, char **out)
{
	char got[GOT];
	bool known = n && n->kind == YNODE_SCALAR &&
		     (ykey_is(n, "reference_position_m") || ykey_is(n, "tracking_error_m"));
	for (size_t i = 0; !known && n && i < pamhil_recording_column_count; i++)
		known = ykey_is(n, pamhil_recording_columns[i].name);
	if (!known)
		return ycx_fail(&p->x, n, key,
				"a recording column (docs/topics.md), reference_position_m or tracking_error_m, got %s",
				ycx_got(n, got, sizeof got));
	return ystr(&p->x, n, key, false, out);
}

static int parse_window(struct parse *p, const struct ynode *n, const char *where,
			struct expectation *e)
{
	const struct ybound t = {0, p->c->duration_s, false, false, "s (the duration)"};
	char key[YKEY_MAX];
	if (ynum_opt(&p->x, n, where, "from", &t, &e->from_s) != 0 ||
	    ynum_opt(&p->x, n, where, "to", &t, &e->to_s) != 0)
		return -1;
	if (e->from_s > e->to_s)
		return ycx_fail(&p->x, yget(n, "to"), ykey(key, where, "to"),
				"at or after from = %g s, got %g", e->from_s, e->to_s);
	return 0;
}

static int min_max(struct parse *p, const struct ynode *n, const char *where, struct expectation *e,
		   bool need_one)
{
	char key[YKEY_MAX];
	if (ynum_opt(&p->x, n, where, "min", &any_number, &e->min) != 0 ||
	    ynum_opt(&p->x, n, where, "max", &any_number, &e->max) != 0)
		return -1;
	if (need_one && isnan(e->min) && isnan(e->max))
		return ycx_fail(&p->x, n, where, "min, max or both");
	if (e->min > e->max)
		return ycx_fail(&p->x, yget(n, "max"), ykey(key, where, "max"),
				"at least min = %g, got %g", e->min, e->max);
	return 0;
}

static int parse_trip(struct parse *p, const struct ynode *n, const char *where,
		      struct expectation *e)
{
	const struct ybound within = {0, MS_MAX, true, false, "ms"};
	char key[YKEY_MAX], got[GOT];
	const struct ynode *cause = yget(n, "cause");
	ykey(key, where, "cause");
	if (cause == NULL)
		return ycx_fail(&p->x, n, key, "required: a trip cause (overspeed, load_separation, watchdog, ...)");
	int32_t c = pamhil_CAUSE_NONE;
	if (cause->kind != YNODE_SCALAR || pamhil_enum_value(&pamhil_enum_CAUSE, cause->text, &c) != 0 ||
	    c == pamhil_CAUSE_NONE)
		return ycx_fail(&p->x, cause, key, "a trip cause (overspeed, load_separation, watchdog, ...), got %s",
				ycx_got(cause, got, sizeof got));
	e->cause = c;
	if (ynum_req(&p->x, n, where, "within_ms", &within, &e->within_ms) != 0)
		return -1;
	if (p->c->n_faults == 0)
		return ycx_fail(&p->x, n, where, "needs a fault in faults to trip on (there is none)");
	const struct ynode *f = yget(n, "fault");
	uint64_t idx = 0;
	if (f && yuint(&p->x, f, ykey(key, where, "fault"), 0, p->c->n_faults - 1, &idx) != 0)
		return -1;
	e->fault_index = (int)idx;
	return 0;
}

/* The kind's own keys (signal and window are read before). */
static int parse_kind(struct parse *p, const struct ynode *n, const char *where,
		      struct expectation *e)
{
	const struct ybound pos = {0, INFINITY, true, false, ""};
	const struct ybound nonneg = {0, INFINITY, false, false, ""};
	const struct ybound t = {0, p->c->duration_s, false, false, "s (the duration)"};
	const struct ybound slack = {0, MS_MAX, false, false, "ms"};
	switch (e->kind) {
	case EXPECT_SETTLE:
		if (ynum_opt(&p->x, n, where, "value", &any_number, &e->value) != 0 ||
		    ynum_req(&p->x, n, where, "tolerance", &pos, &e->tolerance) != 0)
			return -1;
		return ynum_req(&p->x, n, where, "by", &t, &e->by_s);
	case EXPECT_OVERSHOOT:
		if (ynum_opt(&p->x, n, where, "target", &any_number, &e->target) != 0)
			return -1;
		return ynum_req(&p->x, n, where, "max", &nonneg, &e->max);
	case EXPECT_RMS_ERROR:
		return ynum_req(&p->x, n, where, "max", &nonneg, &e->max);
	case EXPECT_NEVER:
		if (ynum_opt(&p->x, n, where, "above", &any_number, &e->above) != 0 ||
		    ynum_opt(&p->x, n, where, "below", &any_number, &e->below) != 0 ||
		    ynum_opt(&p->x, n, where, "abs_above", &nonneg, &e->abs_above) != 0)
			return -1;
		if (isnan(e->above) && isnan(e->below) && isnan(e->abs_above))
			return ycx_fail(&p->x, n, where, "one or more of above, below, abs_above");
		return 0;
	case EXPECT_TRIP:
		return parse_trip(p, n, where, e);
	case EXPECT_WATCHDOG:
		if (isnan(p->c->controller.stop_at_s))
			return ycx_fail(&p->x, n, where,
					"needs controller.stop_at (the watchdog trips after the controller stops)");
		e->slack_ms = 1000.0 / p->c->rate_hz;
		return ynum_opt(&p->x, n, where, "slack_ms", &slack, &e->slack_ms);
	case EXPECT_VALUE:
		if (ynum_req(&p->x, n, where, "at", &t, &e->at_s) != 0)
			return -1;
		return min_max(p, n, where, e, true);
	case EXPECT_PEAK: {
		const struct ynode *abs = yget(n, "abs");
		char key[YKEY_MAX];
		if (abs && ybool(&p->x, abs, ykey(key, where, "abs"), &e->abs) != 0)
			return -1;
		return min_max(p, n, where, e, true);
	}
	default:
		return 0;
	}
}

static int parse_body(struct parse *p, const struct ynode *n, const char *where,
		      struct expectation *e)
{
	const struct expect_spec *sp = &expect_specs[e->kind];
	const char *keys[10];
	size_t k = 0;
	if (sp->common & SIGNAL)
		keys[k++] = "signal";
	if (sp->common & WINDOW) {
		keys[k++] = "from";
		keys[k++] = "to";
	}
	for (size_t i = 0; i < 6 && sp->keys[i]; i++)
		keys[k++] = sp->keys[i];
	keys[k] = NULL;
	if (ymap(&p->x, n, where, keys) != 0)
		return -1;
	const struct ynode *sig = yget(n, "signal");
	char key[YKEY_MAX];
	if (sig && check_signal(p, sig, ykey(key, where, "signal"), &e->signal) != 0)
		return -1;
	if ((sp->common & WINDOW) && parse_window(p, n, where, e) != 0)
		return -1;
	return parse_kind(p, n, where, e);
}

static const char *const item_keys[] = {"name", "settle", "overshoot", "rms_error", "never",
					"trip", "no_trip", "no_rejected", "watchdog", "value",
					"peak", NULL};

static int expect_kind_of(struct parse *p, const struct ynode *n, const char *where,
			  enum expect_kind *kind)
{
	char key[YKEY_MAX];
	int first = -1;
	for (int k = 0; k < EXPECT_KIND_COUNT; k++) {
		if (yget(n, expect_kind_name((enum expect_kind)k)) == NULL)
			continue;
		if (first >= 0)
			return ycx_fail(&p->x, yget_key(n, expect_kind_name((enum expect_kind)k)),
					ykey(key, where, expect_kind_name((enum expect_kind)k)),
					"one kind per expectation, not both %s and %s",
					expect_kind_name((enum expect_kind)first),
					expect_kind_name((enum expect_kind)k));
		first = k;
	}
	if (first < 0)
		return ycx_fail(&p->x, n, where,
				"one of settle, overshoot, rms_error, never, trip, no_trip, no_rejected, watchdog, value, peak");
	*kind = (enum expect_kind)first;
	return 0;
}

static void expectation_defaults(struct expectation *e)
{
	memset(e, 0, sizeof *e);
	e->value = e->tolerance = e->by_s = e->target = e->max = e->min = NAN;
	e->from_s = e->to_s = e->above = e->below = e->abs_above = NAN;
	e->within_ms = e->slack_ms = e->at_s = NAN;
}

static int parse_expectation(struct parse *p, const struct ynode *n, const char *where,
			     struct expectation *e)
{
	char key[YKEY_MAX], got[GOT];
	if (ytree_is_null(n))
		return ycx_fail(&p->x, n, where, "a mapping of one kind (settle, ...), got %s",
				ycx_got(n, got, sizeof got));
	if (ymap(&p->x, n, where, item_keys) != 0 || expect_kind_of(p, n, where, &e->kind) != 0)
		return -1;
	e->line = n->line;
	e->column = n->column;
	const struct ynode *name = yget(n, "name");
	if (name && yname(&p->x, name, ykey(key, where, "name"), &e->name) != 0)
		return -1;
	if (parse_body(p, yget(n, expect_kind_name(e->kind)), ykey(key, where, expect_kind_name(e->kind)),
		       e) != 0)
		return -1;
	if (e->signal == NULL && (e->signal = strdup("arm_position_m")) == NULL)
		return ycx_fail(&p->x, n, where, "out of memory");
	return 0;
}

/* The default names: the kind, then KIND#2, KIND#3 for the kind's next
 * unnamed ones; every name once. */
static int name_expectations(struct parse *p, const struct ynode *seq)
{
	struct test_case *c = p->c;
	unsigned count[EXPECT_KIND_COUNT] = {0};
	char buf[CASE_NAME_MAX], key[YKEY_MAX];
	for (size_t i = 0; i < c->n_expect; i++) {
		struct expectation *e = &c->expect[i];
		if (e->name)
			continue;
		const unsigned k = ++count[e->kind];
		if (k == 1)
			snprintf(buf, sizeof buf, "%s", expect_kind_name(e->kind));
		else
			snprintf(buf, sizeof buf, "%s#%u", expect_kind_name(e->kind), k);
		if ((e->name = strdup(buf)) == NULL)
			return ycx_fail(&p->x, seq->item[i], "expect", "out of memory");
	}
	for (size_t i = 0; i < c->n_expect; i++)
		for (size_t j = 0; j < i; j++)
			if (strcmp(c->expect[i].name, c->expect[j].name) == 0)
				return ycx_fail(&p->x, seq->item[i], ykey_index(key, "expect", i),
						"a name other than expect[%zu]'s '%s'", j, c->expect[j].name);
	return 0;
}

int case_yaml_expect(struct parse *p, const struct ynode *root)
{
	struct test_case *c = p->c;
	const struct ynode *n = yget(root, "expect");
	char key[YKEY_MAX];
	if (yseq(&p->x, n, "expect", "expectations {KIND: {...}}") != 0)
		return -1;
	if (ytree_is_null(n) || n->n == 0)
		return 0;
	c->expect = calloc(n->n, sizeof *c->expect);
	if (c->expect == NULL)
		return ycx_fail(&p->x, n, "expect", "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		expectation_defaults(&c->expect[i]);
		c->n_expect = i + 1;
		if (parse_expectation(p, n->item[i], ykey_index(key, "expect", i), &c->expect[i]) != 0)
			return -1;
	}
	return name_expectations(p, n);
}

