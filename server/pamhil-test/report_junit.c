/* report_junit.c - the JUnit XML report for CI (report.h; docs/testing.md,
 * "Reports"): <testsuites> with the totals, one <testsuite> per suite in
 * the order the suites first appear, one <testcase> per case; a failed case
 * has one <failure>, a case that could not run or be judged one <error>.
 *
 * Every string is escaped for XML 1.0: the five markup characters become
 * entities; valid UTF-8 passes through; what XML 1.0 cannot carry at all
 * (control characters other than tab, newline and carriage return,
 * U+FFFE / U+FFFF, bytes that are not UTF-8) becomes U+FFFD. In attributes
 * tab, newline and CR are character references, so that a parser's
 * attribute normalisation does not turn them into spaces. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report.h"
#include "report_file.h"
#include "pamhil_text.h"

#define REPLACEMENT "\xEF\xBF\xBD"

/* The length of the UTF-8 sequence at s (n bytes left) if it is
 * well-formed and a character XML 1.0 allows, else 0. */
static size_t xml_char(const unsigned char *s, size_t n)
{
	uint32_t cp = 0;
	size_t len = pamhil_utf8_seq_len(s, n, &cp);
	return len == 0 || cp == 0xFFFE || cp == 0xFFFF ? 0 : len;
}

static void xml_put(FILE *f, const char *str, bool attr)
{
	const unsigned char *s = (const unsigned char *)str;
	size_t n = strlen(str);
	for (size_t i = 0; i < n;) {
		unsigned char c = s[i];
		if (c >= 0x80) {
			size_t len = xml_char(s + i, n - i);
			if (len == 0) {
				fputs(REPLACEMENT, f);
				i++;
			} else {
				fwrite(s + i, 1, len, f);
				i += len;
			}
			continue;
		}
		i++;
		switch (c) {
		case '&':
			fputs("&amp;", f);
			break;
		case '<':
			fputs("&lt;", f);
			break;
		case '>':
			fputs("&gt;", f);
			break;
		case '"':
			fputs("&quot;", f);
			break;
		case '\'':
			fputs("&apos;", f);
			break;
		case '\t':
			fputs(attr ? "&#9;" : "\t", f);
			break;
		case '\n':
			fputs(attr ? "&#10;" : "\n", f);
			break;
		case '\r':
			fputs("&#13;", f);
			break;
		default:
			if (c < 0x20)
				fputs(REPLACEMENT, f);
			else
				fputc(c, f);
		}
	}
}

static void attr(FILE *f, const char *name, const char *value)
{
	fprintf(f, " %s=\"", name);
	xml_put(f, value, true);
	fputc('"', f);
}

static double secs(double x)
{
	return isfinite(x) && x > 0.0 ? x : 0.0;
}

/* "NAME: measured M, bound B, first failing at t=T s: MESSAGE" */
static void verdict_line(char *buf, size_t len, const struct verdict *v)
{
	char m[40] = "none", b[40] = "none", t[64] = "";
	if (!isnan(v->measured))
		snprintf(m, sizeof m, "%g", v->measured);
	if (!isnan(v->bound))
		snprintf(b, sizeof b, "%g", v->bound);
	if (!isnan(v->first_fail_s))
		snprintf(t, sizeof t, ", first failing at t=%g s", v->first_fail_s);
	snprintf(buf, len, "%s (%s): measured %s, bound %s%s: %s", v->name,
		 verdict_status_name(v->status), m, b, t, v->message);
}

static size_t count_status(const struct case_result *r, enum verdict_status st, size_t *first)
{
	size_t k = 0;
	for (size_t i = 0; i < r->n_verdicts; i++)
		if (r->verdicts[i].status == st && k++ == 0 && first != NULL)
			*first = i;
	return k;
}

static bool name_differs(const struct verdict *v)
{
	return strcmp(v->name, expect_kind_name(v->kind)) != 0;
}

/* <failure> or <error>: the message names the first verdict at fault (or
 * the case's error); the text lists every verdict at fault, one a line. */
static void problem(FILE *f, const struct case_result *r)
{
	bool error = r->status == VERDICT_ERROR;
	enum verdict_status st = error ? VERDICT_ERROR : VERDICT_FAIL;
	size_t first = 0, k = count_status(r, st, &first);
	char msg[512];
	if (error && r->error[0] != '\0')
		snprintf(msg, sizeof msg, "%s", r->error);
	else if (k > 0) /* the message starts with the kind: the name only if it differs */
		snprintf(msg, sizeof msg, "%s%s%s%s", name_differs(&r->verdicts[first]) ?
			 r->verdicts[first].name : "", name_differs(&r->verdicts[first]) ? ": " : "",
			 r->verdicts[first].message, k > 1 ? " (and more)" : "");
	else
		snprintf(msg, sizeof msg, "%s", error ? "error" : "failed");
	fprintf(f, "      <%s", error ? "error" : "failure");
	attr(f, "message", msg);
	attr(f, "type", error ? "error" : "expectation");
	fputs(">", f);
	if (error && r->error[0] != '\0') {
		xml_put(f, r->error, false);
		fputc('\n', f);
	}
	for (size_t i = 0; i < r->n_verdicts; i++) {
		const struct verdict *v = &r->verdicts[i];
		if (v->status == VERDICT_PASS)
			continue;
		char line[512];
		verdict_line(line, sizeof line, v);
		xml_put(f, line, false);
		fputc('\n', f);
	}
	fprintf(f, "</%s>\n", error ? "error" : "failure");
}

/* Everything else a reader wants beside the verdict: seed, parameters,
 * artifacts and every expectation's line. */
static void system_out(FILE *f, const struct case_result *r)
{
	char line[600];
	fputs("      <system-out>", f);
	fprintf(f, "file: ");
	xml_put(f, r->file, false);
	fprintf(f, "\nseed: %llu\n", (unsigned long long)r->seed);
	if (r->n_params > 0) {
		fputs("params:", f);
		for (size_t i = 0; i < r->n_params && i < 16; i++) {
			snprintf(line, sizeof line, " %s=%g", r->param_name[i], r->param_value[i]);
			xml_put(f, line, false);
		}
		fputc('\n', f);
	}
	const char *names[] = {"recording", "server_log", "controller_log", "plot"};
	const char *paths[] = {r->recording, r->server_log, r->controller_log, r->plot};
	for (int i = 0; i < 4; i++)
		if (paths[i][0] != '\0') {
			snprintf(line, sizeof line, "%s: %s\n", names[i], paths[i]);
			xml_put(f, line, false);
		}
	for (size_t i = 0; i < r->n_verdicts; i++) {
		verdict_line(line, sizeof line, &r->verdicts[i]);
		xml_put(f, line, false);
		fputc('\n', f);
	}
	fputs("</system-out>\n", f);
}

static void testcase(FILE *f, const struct case_result *r)
{
	char t[32];
	snprintf(t, sizeof t, "%.3f", secs(r->wall_s));
	fputs("    <testcase", f);
	attr(f, "classname", r->suite);
	attr(f, "name", r->name);
	attr(f, "time", t);
	fputs(">\n", f);
	if (r->status != VERDICT_PASS)
		problem(f, r);
	system_out(f, r);
	fputs("    </testcase>\n", f);
}

static void totals(FILE *f, const struct case_result *r, size_t n, const char *suite)
{
	size_t tests = 0, fail = 0, err = 0;
	double wall = 0.0;
	for (size_t i = 0; i < n; i++) {
		if (suite != NULL && strcmp(r[i].suite, suite) != 0)
			continue;
		tests++;
		fail += r[i].status == VERDICT_FAIL;
		err += r[i].status == VERDICT_ERROR;
		wall += secs(r[i].wall_s);
	}
	fprintf(f, " tests=\"%zu\" failures=\"%zu\" errors=\"%zu\"", tests, fail, err);
	if (suite != NULL)
		fputs(" skipped=\"0\"", f);
	fprintf(f, " time=\"%.3f\"", wall);
}

static bool seen_before(const struct case_result *r, size_t i)
{
	for (size_t k = 0; k < i; k++)
		if (strcmp(r[k].suite, r[i].suite) == 0)
			return true;
	return false;
}

int report_write_junit(const char *path, const struct case_result *r, size_t n, char *err,
		       size_t errlen)
{
	char tmp[4096];
	if ((size_t)snprintf(tmp, sizeof tmp, "%s.tmp", path) >= sizeof tmp) {
		snprintf(err, errlen, "%s: path too long", path);
		return -1;
	}
	FILE *f = fopen(tmp, "w");
	if (f == NULL) {
		snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
		return -1;
	}
	fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"pamhil-test\"", f);
	totals(f, r, n, NULL);
	fputs(">\n", f);
	for (size_t i = 0; i < n; i++) {
		if (seen_before(r, i))
			continue;
		fputs("  <testsuite", f);
		attr(f, "name", r[i].suite);
		totals(f, r, n, r[i].suite);
		fputs(">\n", f);
		for (size_t k = i; k < n; k++)
			if (strcmp(r[k].suite, r[i].suite) == 0)
				testcase(f, &r[k]);
		fputs("  </testsuite>\n", f);
	}
	fputs("</testsuites>\n", f);
	bool bad = ferror(f) != 0;
	bad |= fclose(f) != 0;
	return report_file_commit(tmp, path, bad, err, errlen);
}
