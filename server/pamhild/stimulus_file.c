/* stimulus_file.c - pamhild's stimulus CSV (see stimulus_file.h). Start-up
 * only: it allocates and reads a file; the RT thread sees the finished table.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "pamhil_limits.h"
#include "stimulus_file.h"

static const char *const column_names[STIM_COL_COUNT] = {
	[STIM_COL_T] = "t_s",
	[STIM_COL_POSITION] = "reference_position_m",
	[STIM_COL_VELOCITY] = "reference_velocity_m_s",
	[STIM_COL_FORCE] = "operator_force_N",
};

struct parse {
	const char *name;
	char *msg;
	size_t len;
	unsigned long line;
	const struct stimulus_limits *lim;
	int fields;                       /* columns in the header */
	enum stimulus_column of[STIM_COL_COUNT]; /* the header's i-th field */
	bool present[STIM_COL_COUNT];
};

static int fail(const struct parse *p, size_t column, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

static int fail(const struct parse *p, size_t column, const char *fmt, ...)
{
	int n = snprintf(p->msg, p->len, "%s:%lu:%zu: ", p->name, p->line, column);
	if (n >= 0 && (size_t)n < p->len) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(p->msg + n, p->len - (size_t)n, fmt, ap);
		va_end(ap);
	}
	return -1;
}

static bool is_space(char c)
{
	return c == ' ' || c == '\t' || c == '\r';
}

/* The next comma-separated field of line from *pos on, trimmed: its start
 * and length; *pos moves past the comma (true) or to the end (false). */
static bool next_field(const char *line, size_t *pos, size_t *start, size_t *flen)
{
	size_t i = *pos;
	while (is_space(line[i]))
		i++;
	*start = i;
	while (line[i] != ',' && line[i] != '\0')
		i++;
	size_t end = i;
	while (end > *start && is_space(line[end - 1]))
		end--;
	*flen = end - *start;
	*pos = line[i] == ',' ? i + 1 : i;
	return line[i] == ',';
}

static bool skipped(const char *line)
{
	size_t i = 0;
	while (is_space(line[i]))
		i++;
	return line[i] == '\0' || line[i] == '#';
}

static int read_header(struct parse *p, const char *line, struct stimulus_file *out)
{
	bool seen[STIM_COL_COUNT] = {false};
	size_t pos = 0, start, flen;
	p->fields = 0;
	bool more;
	do {
		more = next_field(line, &pos, &start, &flen);
		int c = -1;
		for (int k = 0; k < STIM_COL_COUNT; k++)
			if (strlen(column_names[k]) == flen && strncmp(line + start, column_names[k], flen) == 0)
				c = k;
		if (c < 0)
			return fail(p, start + 1, "column '%.*s' is unknown: the columns are t_s, "
				    "reference_position_m, reference_velocity_m_s, operator_force_N",
				    (int)flen, line + start);
		if (seen[c])
			return fail(p, start + 1, "column %s given twice", column_names[c]);
		seen[c] = true;
		p->of[p->fields++] = (enum stimulus_column)c;
	} while (more && p->fields < STIM_COL_COUNT);
	if (more) {
		next_field(line, &pos, &start, &flen);
		return fail(p, start + 1, "more than %d columns", STIM_COL_COUNT);
	}
	if (!seen[STIM_COL_T])
		return fail(p, 1, "no t_s column (the header names t_s and the profile's columns)");
	if (seen[STIM_COL_VELOCITY] && !seen[STIM_COL_POSITION])
		return fail(p, 1, "reference_velocity_m_s without reference_position_m");
	if (p->fields < 2)
		return fail(p, 1, "no column besides t_s: expected reference_position_m, "
			    "reference_velocity_m_s or operator_force_N");
	(void)out;
	memcpy(p->present, seen, sizeof seen);
	return 0;
}

static int grow(struct parse *p, struct stimulus_file *out)
{
	size_t cap = out->cap == 0 ? 1024 : out->cap * 2;
	if (cap > p->lim->rows_max)
		cap = p->lim->rows_max;
	for (int k = 0; k < STIM_COL_COUNT; k++) {
		if (!p->present[k])
			continue;
		double *n = realloc(out->col[k], cap * sizeof *n);
		if (n == NULL)
			return fail(p, 1, "out of memory for %zu rows", cap);
		out->col[k] = n;
	}
	out->cap = cap;
	return 0;
}

/* one field's value, checked against its column's bounds */
static int check_value(const struct parse *p, enum stimulus_column c, double v, double prev_t,
		       size_t n, size_t column)
{
	const char *name = column_names[c];
	switch (c) {
	case STIM_COL_T:
		if (v < 0.0 || v > STIMULUS_TIME_MAX_S)
			return fail(p, column, "t_s = %g: must be in [0, %g] s (plant time)", v,
				    STIMULUS_TIME_MAX_S);
		if (n > 0 && v < prev_t)
			return fail(p, column, "t_s = %.17g: before the previous row's %.17g (t_s must "
				    "not decrease; a repeated t_s is a step)", v, prev_t);
		return 0;
	case STIM_COL_POSITION:
		if (v < PAMHIL_REFERENCE_POSITION_MIN_M || v > PAMHIL_REFERENCE_POSITION_MAX_M)
			return fail(p, column, "%s = %g: must be in [%g, %g] m", name, v,
				    PAMHIL_REFERENCE_POSITION_MIN_M, PAMHIL_REFERENCE_POSITION_MAX_M);
		return 0;
	case STIM_COL_VELOCITY:
		if (fabs(v) > PAMHIL_REFERENCE_VELOCITY_MAX_M_S)
			return fail(p, column, "%s = %g: |v| must be <= %g m/s", name, v,
				    PAMHIL_REFERENCE_VELOCITY_MAX_M_S);
		return 0;
	case STIM_COL_FORCE:
		if (fabs(v) > p->lim->force_max_N)
			return fail(p, column, "%s = %g: |Q| must be <= %g N ([server] operator_force_max_N)",
				    name, v, p->lim->force_max_N);
		return 0;
	case STIM_COL_COUNT:
		break;
	}
	return -1;
}

/* the line's fields (at most max + 1 are noted); their count */
static int split(const char *line, size_t start[], size_t flen[], int max)
{
	size_t pos = 0, st, fl;
	int n = 0;
	bool more;
	do {
		more = next_field(line, &pos, &st, &fl);
		if (n <= max) {
			start[n] = st;
			flen[n] = fl;
		}
		n++;
	} while (more);
	return n;
}

static int read_row(struct parse *p, const char *line, struct stimulus_file *out)
{
	size_t n = out->table.n;
	if (n >= p->lim->rows_max)
		return fail(p, 1, "more than %zu rows", p->lim->rows_max);
	size_t start[STIM_COL_COUNT + 1], flen[STIM_COL_COUNT + 1];
	int got = split(line, start, flen, STIM_COL_COUNT);
	if (got > p->fields)
		return fail(p, start[p->fields] + 1, "%d fields: the header has %d", got, p->fields);
	if (got < p->fields)
		return fail(p, strlen(line) + 1, "%d field%s: the header has %d (%s missing)", got,
			    got == 1 ? "" : "s", p->fields, column_names[p->of[got]]);
	if (n == out->cap && grow(p, out) != 0)
		return -1;
	double prev_t = n > 0 ? out->col[STIM_COL_T][n - 1] : 0.0;
	for (int i = 0; i < p->fields; i++) {
		enum stimulus_column c = p->of[i];
		const char *field = line + start[i];
		char buf[64], *end;
		if (flen[i] == 0 || flen[i] >= sizeof buf)
			return fail(p, start[i] + 1, "%s = '%.*s': not a number", column_names[c],
				    (int)(flen[i] < 40 ? flen[i] : 40), field);
		memcpy(buf, field, flen[i]);
		buf[flen[i]] = '\0';
		errno = 0;
		double v = strtod(buf, &end);
		if (*end != '\0' || errno == ERANGE || !isfinite(v))
			return fail(p, start[i] + 1, "%s = '%s': not a finite number", column_names[c], buf);
		if (check_value(p, c, v, prev_t, n, start[i] + 1) != 0)
			return -1;
		out->col[c][n] = v;
	}
	out->table.n = n + 1;
	return 0;
}

static void finish_table(struct stimulus_file *out)
{
	out->table.t_s = out->col[STIM_COL_T];
	out->table.position_m = out->col[STIM_COL_POSITION];
	out->table.velocity_m_s = out->col[STIM_COL_VELOCITY];
	out->table.force_N = out->col[STIM_COL_FORCE];
}

void stimulus_limits_default(struct stimulus_limits *l, double force_max_N)
{
	l->force_max_N = force_max_N;
	l->rows_max = STIMULUS_ROWS_MAX;
}

int stimulus_file_read(FILE *f, const char *name, const struct stimulus_limits *l,
		       struct stimulus_file *out, char *msg, size_t len)
{
	struct parse p = {.name = name, .msg = msg, .len = len, .lim = l};
	memset(out, 0, sizeof *out);
	char *line = NULL;
	size_t cap = 0;
	ssize_t got;
	bool header = false;
	int rc = 0;
	while (rc == 0 && (got = getline(&line, &cap, f)) >= 0) {
		p.line++;
		if (got > 0 && line[got - 1] == '\n')
			line[--got] = '\0';
		if ((size_t)got != strlen(line)) {
			rc = fail(&p, strlen(line) + 1, "a NUL byte: not a text line");
			break;
		}
		if (skipped(line))
			continue;
		rc = header ? read_row(&p, line, out) : read_header(&p, line, out);
		header = true;
	}
	free(line);
	if (rc == 0 && ferror(f))
		rc = fail(&p, 1, "read error: %s", strerror(errno));
	if (rc == 0 && !header) {
		p.line = p.line > 0 ? p.line : 1;
		rc = fail(&p, 1, "no header: expected t_s and reference_position_m, "
			  "reference_velocity_m_s or operator_force_N");
	}
	if (rc == 0 && out->table.n == 0)
		rc = fail(&p, 1, "no rows after the header");
	if (rc != 0) {
		stimulus_file_free(out);
		return -1;
	}
	finish_table(out);
	return 0;
}

int stimulus_file_load(const char *path, const struct stimulus_limits *l, struct stimulus_file *out,
		       char *msg, size_t len)
{
	FILE *f = fopen(path, "r");
	if (f == NULL) {
		memset(out, 0, sizeof *out);
		snprintf(msg, len, "stimulus %s: %s", path, strerror(errno));
		return -1;
	}
	int rc = stimulus_file_read(f, path, l, out, msg, len);
	fclose(f);
	return rc;
}

void stimulus_file_free(struct stimulus_file *f)
{
	for (int k = 0; k < STIM_COL_COUNT; k++)
		free(f->col[k]);
	memset(f, 0, sizeof *f);
}

bool stimulus_file_replays_reference(const struct stimulus_file *f, double period_s)
{
	return f->table.position_m != NULL && f->table.n > 0 &&
	       f->table.t_s[0] <= period_s + 0.5 * period_s;
}
