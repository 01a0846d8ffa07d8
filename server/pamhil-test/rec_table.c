/* rec_table.c - pamhild's CSV recording read back (rec_table.h): one pass
 * over the lines, columns by the header's names, every cell a double.
 * A recording of an hour at 10 kHz is 36e6 rows, so the data grows
 * geometrically and a plain integer cell (most of them) skips strtod. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rec_table.h"

#define TIME_COLUMN "t_s"

static void fail(char *err, size_t errlen, const char *path, size_t line, size_t col,
		 const char *fmt, ...)
{
	int n = snprintf(err, errlen, "%s:%zu:%zu: ", path, line, col);
	if (n < 0 || (size_t)n >= errlen)
		return;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err + n, errlen - (size_t)n, fmt, ap);
	va_end(ap);
}

/* A cell of at most 15 decimal digits with an optional sign is an exact
 * integer in a double: converted here, which is several times faster than
 * strtod. Anything else (a fraction, an exponent, 16+ digits): false. */
static bool parse_small_int(const char *s, size_t len, double *out)
{
	size_t i = 0;
	bool neg = false;
	if (len > 0 && (s[0] == '-' || s[0] == '+')) {
		neg = s[0] == '-';
		i = 1;
	}
	if (i == len || len - i > 15)
		return false;
	int64_t v = 0;
	for (; i < len; i++) {
		unsigned dgt = (unsigned char)s[i] - '0';
		if (dgt > 9)
			return false;
		v = v * 10 + dgt;
	}
	*out = neg ? -(double)v : (double)v;
	return true;
}

/* 16 to 20 digits: a u64 beyond a double's 2^53 (a writer's seq numbers,
 * which may start anywhere). Kept modulo 2^52 so that every change of it
 * stays a change of the double (the judge compares consecutive seqs). */
static bool parse_big_uint(const char *s, size_t len, double *out)
{
	if (len < 16 || len > 20)
		return false;
	uint64_t v = 0;
	for (size_t i = 0; i < len; i++) {
		unsigned dgt = (unsigned char)s[i] - '0';
		if (dgt > 9 || v > (UINT64_MAX - dgt) / 10)
			return false;
		v = v * 10 + dgt;
	}
	*out = (double)(v & ((UINT64_C(1) << 52) - 1));
	return true;
}

/* One cell [s, s+len): true with the value (empty: NAN). */
static bool parse_cell(const char *s, size_t len, double *out)
{
	if (len == 0) {
		*out = NAN;
		return true;
	}
	if (parse_small_int(s, len, out))
		return true;
	if (parse_big_uint(s, len, out))
		return true;
	/* strtod would skip leading blanks; a recording has none */
	if (s[0] == ' ' || s[0] == '\t')
		return false;
	char buf[64];
	if (len >= sizeof buf)
		return false;
	memcpy(buf, s, len);
	buf[len] = '\0';
	char *end;
	errno = 0;
	double v = strtod(buf, &end);
	/* ERANGE on underflow still gives the nearest double: keep it */
	if (end != buf + len || (errno == ERANGE && isinf(v)))
		return false;
	*out = v;
	return true;
}

static void chomp(char *line, size_t *len)
{
	while (*len > 0 && (line[*len - 1] == '\n' || line[*len - 1] == '\r'))
		line[--*len] = '\0';
}

static int read_header(const char *path, char *line, size_t len, struct rec_table *t, char *err,
		       size_t errlen)
{
	size_t n = 1;
	for (size_t i = 0; i < len; i++)
		n += line[i] == ',';
	t->names = calloc(n, sizeof *t->names);
	if (t->names == NULL) {
		fail(err, errlen, path, 1, 1, "out of memory");
		return -1;
	}
	size_t start = 0;
	for (size_t c = 0; c < n; c++) {
		size_t end = start;
		while (end < len && line[end] != ',')
			end++;
		if (end == start) {
			fail(err, errlen, path, 1, start + 1, "column %zu has no name", c + 1);
			return -1;
		}
		t->names[c] = strndup(line + start, end - start);
		if (t->names[c] == NULL) {
			fail(err, errlen, path, 1, start + 1, "out of memory");
			return -1;
		}
		t->n_cols = c + 1;
		for (size_t k = 0; k < c; k++)
			if (strcmp(t->names[k], t->names[c]) == 0) {
				fail(err, errlen, path, 1, start + 1, "%s: a second column of that name",
				     t->names[c]);
				return -1;
			}
		start = end + 1;
	}
	return 0;
}

static int grow(struct rec_table *t, size_t *cap_rows)
{
	if (t->n_rows < *cap_rows)
		return 0;
	size_t cap = *cap_rows ? *cap_rows * 2 : 4096;
	if (cap > SIZE_MAX / sizeof(double) / t->n_cols)
		return -1;
	double *d = realloc(t->data, cap * t->n_cols * sizeof(double));
	if (d == NULL)
		return -1;
	t->data = d;
	*cap_rows = cap;
	return 0;
}

/* One data line into row t->n_rows. */
static int read_row(const char *path, size_t lineno, const char *line, size_t len, int tcol,
		    struct rec_table *t, char *err, size_t errlen)
{
	double *row = t->data + t->n_rows * t->n_cols;
	size_t start = 0, c = 0, tpos = 1; /* tpos: the time cell's column, for the messages */
	for (;;) {
		const char *comma = memchr(line + start, ',', len - start);
		size_t end = comma ? (size_t)(comma - line) : len;
		if (c == t->n_cols) {
			size_t cells = c + 1;
			for (size_t i = end; i < len; i++)
				cells += line[i] == ',';
			fail(err, errlen, path, lineno, start + 1, "%zu cells, the header has %zu",
			     cells, t->n_cols);
			return -1;
		}
		if (!parse_cell(line + start, end - start, &row[c])) {
			fail(err, errlen, path, lineno, start + 1, "%s: \"%.*s\" is not a number",
			     t->names[c], (int)(end - start > 40 ? 40 : end - start), line + start);
			return -1;
		}
		if (c == (size_t)tcol)
			tpos = start + 1;
		c++;
		if (comma == NULL)
			break;
		start = end + 1;
	}
	if (c != t->n_cols) {
		fail(err, errlen, path, lineno, len + 1, "%zu cells, the header has %zu", c, t->n_cols);
		return -1;
	}
	double ts = row[tcol];
	if (!isfinite(ts)) {
		fail(err, errlen, path, lineno, tpos, "%s: a plant time is needed", TIME_COLUMN);
		return -1;
	}
	if (t->n_rows > 0) {
		double prev = t->data[(t->n_rows - 1) * t->n_cols + (size_t)tcol];
		if (ts < prev) {
			fail(err, errlen, path, lineno, tpos,
			     "%s: %.17g after %.17g: plant time must not decrease", TIME_COLUMN, ts, prev);
			return -1;
		}
	}
	t->n_rows++;
	return 0;
}

int rec_table_read(const char *path, struct rec_table *t, char *err, size_t errlen)
{
	memset(t, 0, sizeof *t);
	FILE *f = fopen(path, "r");
	if (f == NULL) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return -1;
	}
	char *line = NULL;
	size_t cap = 0, cap_rows = 0, lineno = 1;
	int rc = -1;
	ssize_t got = getline(&line, &cap, f);
	if (got <= 0) {
		fail(err, errlen, path, 1, 1, "no header line");
		goto out;
	}
	size_t len = (size_t)got;
	chomp(line, &len);
	if (read_header(path, line, len, t, err, errlen) != 0)
		goto out;
	int tcol = rec_table_column(t, TIME_COLUMN);
	if (tcol < 0) {
		fail(err, errlen, path, 1, 1, "no %s column (the plant time of pamhild's recording)",
		     TIME_COLUMN);
		goto out;
	}
	bool blank = false; /* a blank line: only at the end */
	size_t blank_line = 0;
	while ((got = getline(&line, &cap, f)) > 0) {
		lineno++;
		len = (size_t)got;
		chomp(line, &len);
		if (len == 0) {
			if (!blank)
				blank_line = lineno;
			blank = true;
			continue;
		}
		if (blank) {
			fail(err, errlen, path, blank_line, 1, "an empty line");
			goto out;
		}
		if (grow(t, &cap_rows) != 0) {
			fail(err, errlen, path, lineno, 1, "out of memory at %zu rows", t->n_rows);
			goto out;
		}
		if (read_row(path, lineno, line, len, tcol, t, err, errlen) != 0)
			goto out;
	}
	if (ferror(f)) {
		fail(err, errlen, path, lineno, 1, "read error: %s", strerror(errno));
		goto out;
	}
	rc = 0;
out:
	free(line);
	fclose(f);
	if (rc != 0)
		rec_table_free(t);
	return rc;
}

int rec_table_column(const struct rec_table *t, const char *name)
{
	if (name == NULL)
		return -1;
	for (size_t i = 0; i < t->n_cols; i++)
		if (strcmp(t->names[i], name) == 0)
			return (int)i;
	return -1;
}

void rec_table_free(struct rec_table *t)
{
	if (t->names != NULL)
		for (size_t i = 0; i < t->n_cols; i++)
			free(t->names[i]);
	free(t->names);
	free(t->data);
	memset(t, 0, sizeof *t);
}
