/* report_json.c - the JSON report and a case's verdicts.json (report.h;
 * the format: docs/testing.md, "Reports"). Doubles are printed with 17
 * significant digits so that merge reads back the very numbers; a NaN (or
 * an infinity, which JSON cannot say) is null. Files are written beside
 * their name and renamed into place: a reader never sees half a report. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "report.h"
#include "report_file.h"
#include "pamhil_text.h"

#define REPORT_TOOL "pamhil-test"
#define REPORT_FORMAT 1
#define DUMP_FLAGS (JSON_INDENT(1) | JSON_REAL_PRECISION(17))

/* ---- writing ---- */

static json_t *num(double x)
{
	return isfinite(x) ? json_real(x) : json_null();
}

static json_t *str_or_null(const char *s)
{
	return s[0] != '\0' ? json_string(s) : json_null();
}

/* json_string refuses text that is not well-formed UTF-8: such bytes
 * (from a controller's message, say) become U+FFFD rather than losing the
 * field */
static json_t *text(const char *s)
{
	json_t *j = json_string(s);
	if (j != NULL)
		return j;
	const unsigned char *u = (const unsigned char *)s;
	size_t n = strlen(s), o = 0;
	char *buf = malloc(3 * n + 1);
	if (buf == NULL)
		return json_string("");
	for (size_t i = 0; i < n;) {
		size_t len = pamhil_utf8_seq_len(u + i, n - i, NULL);
		if (len == 0) {
			memcpy(buf + o, "\xEF\xBF\xBD", 3);
			o += 3;
			i++;
		} else {
			memcpy(buf + o, s + i, len);
			o += len;
			i += len;
		}
	}
	buf[o] = '\0';
	j = json_string(buf);
	free(buf);
	return j;
}

static json_t *text_or_null(const char *s)
{
	return s[0] != '\0' ? text(s) : json_null();
}

static json_t *verdict_json(const struct verdict *v)
{
	return json_pack("{s:o, s:s, s:s, s:o, s:o, s:o, s:o}",
			 "name", text(v->name),
			 "kind", expect_kind_name(v->kind),
			 "status", verdict_status_name(v->status),
			 "measured", num(v->measured),
			 "bound", num(v->bound),
			 "first_fail_s", num(v->first_fail_s),
			 "message", text(v->message));
}

static json_t *case_json(const struct case_result *r)
{
	json_t *params = json_object(), *exps = json_array();
	for (size_t i = 0; i < r->n_params && i < 16; i++)
		json_object_set_new(params, r->param_name[i], num(r->param_value[i]));
	for (size_t i = 0; i < r->n_verdicts; i++)
		json_array_append_new(exps, verdict_json(&r->verdicts[i]));
	json_t *arts = json_pack("{s:o, s:o, s:o, s:o}",
				 "recording", str_or_null(r->recording),
				 "server_log", str_or_null(r->server_log),
				 "controller_log", str_or_null(r->controller_log),
				 "plot", str_or_null(r->plot));
	return json_pack("{s:o, s:o, s:o, s:s, s:I, s:o, s:o, s:o, s:o, s:o, s:o}",
			 "suite", text(r->suite),
			 "name", text(r->name),
			 "file", text(r->file),
			 "status", verdict_status_name(r->status),
			 "seed", (json_int_t)r->seed,
			 "wall_s", num(r->wall_s),
			 "plant_s", num(r->plant_s),
			 "params", params,
			 "artifacts", arts,
			 "error", text_or_null(r->error),
			 "expectations", exps);
}

static int dump(json_t *root, const char *path, char *err, size_t errlen)
{
	if (root == NULL) {
		snprintf(err, errlen, "%s: out of memory (or a string not UTF-8)", path);
		return -1;
	}
	char tmp[4096];
	if ((size_t)snprintf(tmp, sizeof tmp, "%s.tmp", path) >= sizeof tmp) {
		snprintf(err, errlen, "%s: path too long", path);
		json_decref(root);
		return -1;
	}
	int rc = json_dump_file(root, tmp, DUMP_FLAGS);
	json_decref(root);
	return report_file_commit(tmp, path, rc != 0, err, errlen);
}

int report_write_json(const char *path, const struct case_result *r, size_t n, double wall_s,
		      char *err, size_t errlen)
{
	size_t counts[3] = {0, 0, 0};
	json_t *cases = json_array();
	for (size_t i = 0; i < n; i++) {
		if ((unsigned)r[i].status < 3)
			counts[r[i].status]++;
		json_array_append_new(cases, case_json(&r[i]));
	}
	json_t *root = json_pack("{s:s, s:i, s:{s:I, s:I, s:I, s:I, s:o}, s:o}",
				 "tool", REPORT_TOOL,
				 "format", REPORT_FORMAT,
				 "summary",
				 "cases", (json_int_t)n,
				 "passed", (json_int_t)counts[VERDICT_PASS],
				 "failed", (json_int_t)counts[VERDICT_FAIL],
				 "errors", (json_int_t)counts[VERDICT_ERROR],
				 "wall_s", num(wall_s),
				 "cases", cases);
	return dump(root, path, err, errlen);
}

int report_write_case(const char *path, const struct case_result *r, char *err, size_t errlen)
{
	return dump(case_json(r), path, err, errlen);
}

/* ---- reading ---- */

struct rd {
	const char *path;
	char *err;
	size_t errlen;
};

static int bad(const struct rd *d, const char *where, const char *fmt, ...)
{
	int n = snprintf(d->err, d->errlen, "%s: %s: ", d->path, where);
	if (n >= 0 && (size_t)n < d->errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(d->err + n, d->errlen - (size_t)n, fmt, ap);
		va_end(ap);
	}
	return -1;
}

/* Where in the report a value is, for the messages ("cases[3].seed"). */
static void where_at(char *buf, size_t len, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(buf, len, fmt, ap);
	va_end(ap);
}

/* A number or null (NAN). */
static int get_num(const struct rd *d, const json_t *o, const char *key, const char *where,
		   double *out)
{
	const json_t *v = json_object_get(o, key);
	char w[160];
	where_at(w, sizeof w, "%s.%s", where, key);
	if (v == NULL)
		return bad(d, w, "missing");
	if (json_is_null(v)) {
		*out = NAN;
		return 0;
	}
	if (!json_is_number(v))
		return bad(d, w, "expected a number or null");
	*out = json_number_value(v);
	return 0;
}

/* A string into buf; null is "" when nullable. */
static int get_str(const struct rd *d, const json_t *o, const char *key, const char *where,
		   bool nullable, char *buf, size_t len)
{
	const json_t *v = json_object_get(o, key);
	char w[160];
	where_at(w, sizeof w, "%s.%s", where, key);
	if (v == NULL)
		return bad(d, w, "missing");
	if (nullable && json_is_null(v)) {
		buf[0] = '\0';
		return 0;
	}
	if (!json_is_string(v))
		return bad(d, w, nullable ? "expected a string or null" : "expected a string");
	if (json_string_length(v) >= len)
		return bad(d, w, "longer than %zu bytes", len - 1);
	if (memchr(json_string_value(v), '\0', json_string_length(v)) != NULL)
		return bad(d, w, "a NUL inside the string");
	memcpy(buf, json_string_value(v), json_string_length(v) + 1);
	return 0;
}

static int get_status(const struct rd *d, const json_t *o, const char *where,
		      enum verdict_status *out)
{
	char s[16];
	if (get_str(d, o, "status", where, false, s, sizeof s) != 0)
		return -1;
	for (int k = VERDICT_PASS; k <= VERDICT_ERROR; k++)
		if (strcmp(s, verdict_status_name((enum verdict_status)k)) == 0) {
			*out = (enum verdict_status)k;
			return 0;
		}
	char w[160];
	where_at(w, sizeof w, "%s.status", where);
	return bad(d, w, "\"%s\": expected \"pass\", \"fail\" or \"error\"", s);
}

static int read_verdict(const struct rd *d, const json_t *o, const char *where, struct verdict *v)
{
	if (!json_is_object(o))
		return bad(d, where, "expected an object");
	char kind[32];
	if (get_str(d, o, "name", where, false, v->name, sizeof v->name) != 0 ||
	    get_str(d, o, "kind", where, false, kind, sizeof kind) != 0 ||
	    get_status(d, o, where, &v->status) != 0 ||
	    get_num(d, o, "measured", where, &v->measured) != 0 ||
	    get_num(d, o, "bound", where, &v->bound) != 0 ||
	    get_num(d, o, "first_fail_s", where, &v->first_fail_s) != 0 ||
	    get_str(d, o, "message", where, false, v->message, sizeof v->message) != 0)
		return -1;
	for (int k = 0; k < EXPECT_KIND_COUNT; k++)
		if (strcmp(kind, expect_kind_name((enum expect_kind)k)) == 0) {
			v->kind = (enum expect_kind)k;
			return 0;
		}
	char w[160];
	where_at(w, sizeof w, "%s.kind", where);
	return bad(d, w, "\"%s\": not an expectation kind", kind);
}

static int read_params(const struct rd *d, const json_t *o, const char *where,
		       struct case_result *r)
{
	const json_t *p = json_object_get(o, "params");
	char w[160];
	where_at(w, sizeof w, "%s.params", where);
	if (p == NULL)
		return bad(d, w, "missing");
	if (!json_is_object(p))
		return bad(d, w, "expected an object");
	if (json_object_size(p) > 16)
		return bad(d, w, "%zu parameters: at most 16", json_object_size(p));
	const char *key;
	json_t *val;
	json_object_foreach((json_t *)p, key, val) {
		size_t i = r->n_params;
		if (strlen(key) >= sizeof r->param_name[i])
			return bad(d, w, "\"%s\": a name longer than %zu bytes", key,
				   sizeof r->param_name[i] - 1);
		if (!json_is_number(val) && !json_is_null(val))
			return bad(d, w, "\"%s\": expected a number", key);
		snprintf(r->param_name[i], sizeof r->param_name[i], "%s", key);
		r->param_value[i] = json_is_null(val) ? NAN : json_number_value(val);
		r->n_params++;
	}
	return 0;
}

static int read_case(const struct rd *d, const json_t *o, const char *where, struct case_result *r)
{
	memset(r, 0, sizeof *r);
	if (!json_is_object(o))
		return bad(d, where, "expected an object");
	const json_t *seed = json_object_get(o, "seed");
	const json_t *arts = json_object_get(o, "artifacts");
	const json_t *exps = json_object_get(o, "expectations");
	char w[160];
	if (get_str(d, o, "suite", where, false, r->suite, sizeof r->suite) != 0 ||
	    get_str(d, o, "name", where, false, r->name, sizeof r->name) != 0 ||
	    get_str(d, o, "file", where, false, r->file, sizeof r->file) != 0 ||
	    get_status(d, o, where, &r->status) != 0 ||
	    get_num(d, o, "wall_s", where, &r->wall_s) != 0 ||
	    get_num(d, o, "plant_s", where, &r->plant_s) != 0 ||
	    get_str(d, o, "error", where, true, r->error, sizeof r->error) != 0 ||
	    read_params(d, o, where, r) != 0)
		return -1;
	where_at(w, sizeof w, "%s.seed", where);
	if (!json_is_integer(seed) || json_integer_value(seed) < 0)
		return bad(d, w, "expected an integer >= 0");
	r->seed = (uint64_t)json_integer_value(seed);
	where_at(w, sizeof w, "%s.artifacts", where);
	if (!json_is_object(arts))
		return bad(d, w, "expected an object");
	if (get_str(d, arts, "recording", w, true, r->recording, sizeof r->recording) != 0 ||
	    get_str(d, arts, "server_log", w, true, r->server_log, sizeof r->server_log) != 0 ||
	    get_str(d, arts, "controller_log", w, true, r->controller_log,
		    sizeof r->controller_log) != 0 ||
	    get_str(d, arts, "plot", w, true, r->plot, sizeof r->plot) != 0)
		return -1;
	where_at(w, sizeof w, "%s.expectations", where);
	if (!json_is_array(exps))
		return bad(d, w, "expected an array");
	size_t n = json_array_size(exps);
	r->verdicts = n ? calloc(n, sizeof *r->verdicts) : NULL;
	if (n && r->verdicts == NULL)
		return bad(d, w, "out of memory");
	for (size_t i = 0; i < n; i++) {
		char wi[160];
		where_at(wi, sizeof wi, "%s[%zu]", w, i);
		if (read_verdict(d, json_array_get(exps, i), wi, &r->verdicts[i]) != 0) {
			case_result_free(r);
			return -1;
		}
		r->n_verdicts = i + 1;
	}
	return 0;
}

static json_t *load(const struct rd *d)
{
	json_error_t je;
	json_t *root = json_load_file(d->path, JSON_REJECT_DUPLICATES, &je);
	if (root == NULL)
		snprintf(d->err, d->errlen, "%s:%d:%d: %s", d->path, je.line, je.column, je.text);
	return root;
}

/* The report's fixed fields and its wall time; its cases, or NULL. */
static const json_t *report_head(const struct rd *d, const json_t *root, double *wall)
{
	const json_t *tool = json_object_get(root, "tool"), *fmt = json_object_get(root, "format");
	const json_t *sum = json_object_get(root, "summary"), *cases = json_object_get(root, "cases");
	if (!json_is_object(root)) {
		bad(d, "report", "expected an object");
		return NULL;
	}
	if (!json_is_string(tool) || strcmp(json_string_value(tool), REPORT_TOOL) != 0) {
		bad(d, "tool", "expected \"%s\"", REPORT_TOOL);
		return NULL;
	}
	if (!json_is_integer(fmt) || json_integer_value(fmt) != REPORT_FORMAT) {
		bad(d, "format", "expected %d", REPORT_FORMAT);
		return NULL;
	}
	if (!json_is_object(sum)) {
		bad(d, "summary", "expected an object");
		return NULL;
	}
	if (get_num(d, sum, "wall_s", "summary", wall) != 0)
		return NULL;
	if (!json_is_array(cases)) {
		bad(d, "cases", "expected an array");
		return NULL;
	}
	return cases;
}

int report_read_json(const char *path, struct case_result **r, size_t *n, double *wall_s,
		     char *err, size_t errlen)
{
	struct rd d = {path, err, errlen};
	json_t *root = load(&d);
	if (root == NULL)
		return -1;
	int rc = -1;
	struct case_result *got = NULL;
	size_t ng = 0;
	double wall = NAN;
	const json_t *cases = report_head(&d, root, &wall);
	if (cases == NULL)
		goto out;
	size_t m = json_array_size(cases);
	got = m ? calloc(m, sizeof *got) : NULL;
	if (m && got == NULL) {
		bad(&d, "cases", "out of memory");
		goto out;
	}
	for (; ng < m; ng++) {
		char w[64];
		where_at(w, sizeof w, "cases[%zu]", ng);
		if (read_case(&d, json_array_get(cases, ng), w, &got[ng]) != 0)
			goto out;
	}
	struct case_result *all = realloc(*r, (*n + m + 1) * sizeof **r);
	if (all == NULL) {
		bad(&d, "cases", "out of memory");
		goto out;
	}
	if (m)
		memcpy(all + *n, got, m * sizeof *got);
	*r = all;
	*n += m;
	if (isfinite(wall))
		*wall_s += wall;
	ng = 0; /* handed over */
	rc = 0;
out:
	for (size_t i = 0; i < ng; i++)
		case_result_free(&got[i]);
	free(got);
	json_decref(root);
	return rc;
}

int report_read_case(const char *path, struct case_result *r, char *err, size_t errlen)
{
	struct rd d = {path, err, errlen};
	json_t *root = load(&d);
	if (root == NULL)
		return -1;
	int rc = read_case(&d, root, "case", r);
	json_decref(root);
	return rc;
}
