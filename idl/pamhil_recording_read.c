/* pamhil_recording_read.c - the reader of what pamhil_recording.c writes
 * (pamhil_recording.h): one pass over the lines, columns by the header's
 * names, every cell a double parsed strictly, errors at FILE:LINE:COLUMN.
 * A recording of an hour at 10 kHz is 36e6 rows, so the data grows
 * geometrically and a cell is converted without strtod wherever the result
 * is provably strtod's (parse_decimal): bit for bit the same doubles, about
 * four times faster on pamhild's %.17g cells. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pamhil_recording.h"

static void fail(struct pamhil_rec_error *e, size_t line, size_t col, int cell, const char *fmt, ...)
	__attribute__((format(printf, 5, 6)));
static void fail(struct pamhil_rec_error *e, size_t line, size_t col, int cell, const char *fmt, ...)
{
	e->line = line;
	e->byte_col = col;
	e->cell = cell;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(e->what, sizeof e->what, fmt, ap);
	va_end(ap);
}

#if LDBL_MANT_DIG == 64 && (defined(__x86_64__) || defined(__i386__))
/* 10^k, exact in a 64-bit mantissa up to k = 27 (5^27 < 2^64) */
static const long double pow10_ld[28] = {
	1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
	1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
	1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L,
};

/* Eight ASCII digits at p as their value (little-endian SWAR, as
 * simdjson and fast_float do), or false if they are not all digits. */
static bool eight_digits(const char *p, uint64_t *out)
{
	uint64_t x;
	memcpy(&x, p, sizeof x);
	if ((((x & 0xF0F0F0F0F0F0F0F0u) | (((x + 0x0606060606060606u) & 0xF0F0F0F0F0F0F0F0u) >> 4)) !=
	     0x3333333333333333u))
		return false;
	x -= 0x3030303030303030u;
	x = x * 10 + (x >> 8);
	x = (((x & 0x000000FF000000FFu) * (100 + (1000000ull << 32))) +
	     (((x >> 16) & 0x000000FF000000FFu) * (1 + (10000ull << 32)))) >> 32;
	*out = x;
	return true;
}

/* Digits from s[*i] into m (nd of them so far, at most 19); returns how
 * many were read, -1 beyond 19. */
static int digits(const char *s, size_t len, size_t *i, uint64_t *m, int *nd)
{
	size_t start = *i;
	uint64_t v;
	while (*nd <= 11 && *i + 8 <= len && eight_digits(s + *i, &v)) {
		*m = *m * 100000000u + v;
		*nd += 8;
		*i += 8;
	}
	for (; *i < len; ++*i) {
		unsigned d = (unsigned char)s[*i] - '0';
		if (d > 9)
			break;
		if (++*nd > 19)
			return -1;
		*m = *m * 10 + d;
	}
	return (int)(*i - start);
}

/* "e-12" from s[*i] (at the 'e'), added to *e10; false if malformed. */
static bool parse_exponent(const char *s, size_t len, size_t *i, int *e10)
{
	bool neg = false;
	if (++*i < len && (s[*i] == '-' || s[*i] == '+'))
		neg = s[(*i)++] == '-';
	size_t start = *i;
	int ex = 0;
	for (; *i < len && ex < 1000; ++*i) {
		unsigned d = (unsigned char)s[*i] - '0';
		if (d > 9)
			return false;
		ex = ex * 10 + (int)d;
	}
	if (*i == start)
		return false;
	*e10 += neg ? -ex : ex;
	return true;
}

/* A decimal of at most 19 significant digits, as strtod would read it,
 * without strtod's multi-precision work. Two exact cases:
 * - Clinger's: m <= 2^53 and |e| <= 22, both m and 10^|e| exact doubles,
 *   so m * 10^e (or m / 10^-e) is one IEEE rounding of the exact value;
 * - otherwise, |e| <= 27: the same in x87 extended precision is one
 *   rounding, off by at most half a unit in the 64th bit. Rounding that to
 *   a double's 53 bits gives the correctly rounded double unless the
 *   extended value lies exactly on a midpoint between two doubles (its 11
 *   low bits 10000000000): only then could the exact value be on the other
 *   side.
 * That midpoint, and anything else, is left to strtod (false). */
static bool parse_decimal(const char *s, size_t len, double *out)
{
	size_t i = 0;
	bool neg = false;
	if (s[0] == '-' || s[0] == '+') {
		neg = s[0] == '-';
		i = 1;
	}
	uint64_t m = 0;
	int nd = 0, e10 = 0;
	size_t lead = i;
	while (i < len && s[i] == '0') /* leading zeros: no significant digit */
		i++;
	bool any = i > lead;
	int n = digits(s, len, &i, &m, &nd);
	if (n < 0)
		return false;
	any |= n > 0;
	if (i < len && s[i] == '.') {
		i++;
		if (nd == 0)
			for (; i < len && s[i] == '0'; i++, e10--)
				any = true;
		n = digits(s, len, &i, &m, &nd);
		if (n < 0)
			return false;
		any |= n > 0;
		e10 -= n;
	}
	if (!any)
		return false;
	if (i < len && (s[i] == 'e' || s[i] == 'E') && !parse_exponent(s, len, &i, &e10))
		return false;
	if (i != len)
		return false;
	if (m == 0) {
		*out = neg ? -0.0 : 0.0;
		return true;
	}
	/* Clinger's fast path: both exact in a double, one IEEE rounding */
	if (m <= (UINT64_C(1) << 53) && e10 >= -22 && e10 <= 22) {
		double v = (double)m;
		v = e10 >= 0 ? v * (double)pow10_ld[e10] : v / (double)pow10_ld[-e10];
		*out = neg ? -v : v;
		return true;
	}
	if (e10 < -27 || e10 > 27)
		return false;
	long double r = e10 >= 0 ? (long double)m * pow10_ld[e10] : (long double)m / pow10_ld[-e10];
	uint64_t mant;
	memcpy(&mant, &r, sizeof mant); /* x87: the explicit 64-bit mantissa first */
	if ((mant & 0x7FF) == 0x400)
		return false;
	double v = (double)r;
	if (!(fabs(v) >= DBL_MIN) || isinf(v))
		return false;
	*out = neg ? -v : v;
	return true;
}
#else
/* Without x87 extended precision: a cell of at most 15 decimal digits
 * with an optional sign is an exact integer in a double, converted here;
 * anything else is left to strtod (false). */
static bool parse_decimal(const char *s, size_t len, double *out)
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
#endif

/* One cell [s, s+len): true with the value (empty: NAN). */
static bool parse_cell(const char *s, size_t len, double *out)
{
	if (len == 0) {
		*out = NAN;
		return true;
	}
	if (parse_decimal(s, len, out))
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

bool pamhil_rec_parse_cell(const char *s, size_t len, double *out)
{
	return parse_cell(s, len, out);
}

static void chomp(char *line, size_t *len)
{
	while (*len > 0 && (line[*len - 1] == '\n' || line[*len - 1] == '\r'))
		line[--*len] = '\0';
}

static int read_header(char *line, size_t len, struct pamhil_rec_table *t, struct pamhil_rec_error *e)
{
	size_t n = 1;
	for (size_t i = 0; i < len; i++)
		n += line[i] == ',';
	t->names = calloc(n, sizeof *t->names);
	if (t->names == NULL) {
		fail(e, 1, 1, -1, "out of memory");
		return -1;
	}
	size_t start = 0;
	for (size_t c = 0; c < n; c++) {
		size_t end = start;
		while (end < len && line[end] != ',')
			end++;
		if (end == start) {
			fail(e, 1, start + 1, (int)c, "column %zu has no name", c + 1);
			return -1;
		}
		t->names[c] = strndup(line + start, end - start);
		if (t->names[c] == NULL) {
			fail(e, 1, start + 1, (int)c, "out of memory");
			return -1;
		}
		t->n_cols = c + 1;
		for (size_t k = 0; k < c; k++)
			if (strcmp(t->names[k], t->names[c]) == 0) {
				fail(e, 1, start + 1, (int)c, "%s: a second column of that name", t->names[c]);
				return -1;
			}
		start = end + 1;
	}
	return 0;
}

static int grow(struct pamhil_rec_table *t, size_t *cap_rows)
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
	for (size_t c = 0; c < t->n_cols; c++) {
		if (t->exact[c] == NULL)
			continue;
		uint64_t *x = realloc(t->exact[c], cap * sizeof *x);
		if (x == NULL)
			return -1;
		t->exact[c] = x;
	}
	*cap_rows = cap;
	return 0;
}

/* A cell of only decimal digits beyond 2^53, exactly (at most 2^64 - 1). */
static bool big_uint(const char *s, size_t len, uint64_t *out)
{
	if (len == 0 || len > 20)
		return false;
	uint64_t v = 0;
	for (size_t i = 0; i < len; i++) {
		unsigned d = (unsigned char)s[i] - '0';
		if (d > 9 || v > (UINT64_MAX - d) / 10)
			return false;
		v = v * 10 + d;
	}
	*out = v;
	return true;
}

/* The exact copy of column c from its first big integer on; the rows
 * before held smaller non-negative integers (exact in their doubles) or
 * something else (0: pamhil_rec_u64 falls back on the double). */
static int start_exact(struct pamhil_rec_table *t, size_t c, size_t cap_rows)
{
	uint64_t *x = malloc(cap_rows * sizeof *x);
	if (x == NULL)
		return -1;
	for (size_t r = 0; r < t->n_rows; r++) {
		double v = t->data[r * t->n_cols + c];
		x[r] = v >= 0.0 && v == floor(v) ? (uint64_t)v : 0;
	}
	t->exact[c] = x;
	return 0;
}

/* Cell [s, s+len) of column c in row r, whose double is v, into the
 * column's exact copy (started at its first big integer). */
static int keep_exact(struct pamhil_rec_table *t, size_t r, size_t c, const char *s, size_t len, double v,
		      size_t cap_rows)
{
	uint64_t big;
	bool is_big = !(fabs(v) <= 9007199254740992.0) && isfinite(v) && big_uint(s, len, &big);
	if (t->exact[c] == NULL) {
		if (!is_big)
			return 0;
		if (start_exact(t, c, cap_rows) != 0)
			return -1;
	}
	t->exact[c][r] = is_big ? big : v >= 0.0 && v == floor(v) ? (uint64_t)v : 0;
	return 0;
}

/* One data line into row t->n_rows; col[c]: where its cell c starts. */
static int read_row(size_t lineno, const char *line, size_t len, size_t cap_rows,
		    struct pamhil_rec_table *t, size_t *col, struct pamhil_rec_error *e)
{
	double *row = t->data + t->n_rows * t->n_cols;
	size_t start = 0, c = 0;
	for (;;) {
		const char *comma = memchr(line + start, ',', len - start);
		size_t end = comma ? (size_t)(comma - line) : len;
		if (c == t->n_cols) {
			size_t cells = c + 1;
			for (size_t i = end; i < len; i++)
				cells += line[i] == ',';
			fail(e, lineno, start + 1, -1, "%zu cells, the header has %zu", cells, t->n_cols);
			return -1;
		}
		col[c] = start + 1;
		if (!parse_cell(line + start, end - start, &row[c])) {
			fail(e, lineno, start + 1, (int)c, "%s: \"%.*s\" is not a number", t->names[c],
			     (int)(end - start > 40 ? 40 : end - start), line + start);
			return -1;
		}
		if (keep_exact(t, t->n_rows, c, line + start, end - start, row[c], cap_rows) != 0) {
			fail(e, lineno, start + 1, (int)c, "out of memory");
			return -1;
		}
		c++;
		if (comma == NULL)
			break;
		start = end + 1;
	}
	if (c != t->n_cols) {
		fail(e, lineno, len + 1, -1, "%zu cells, the header has %zu", c, t->n_cols);
		return -1;
	}
	return 0;
}

/* the caller's check of the row just read: its error at the cell it names */
static int check_row(const struct pamhil_rec_read_options *o, size_t lineno, const size_t *col,
		     struct pamhil_rec_table *t, struct pamhil_rec_error *e)
{
	if (o == NULL || o->check_row == NULL)
		return 0;
	e->cell = -1;
	if (o->check_row(o->ctx, t, t->n_rows, e) == 0)
		return 0;
	e->line = lineno;
	e->byte_col = e->cell >= 0 && (size_t)e->cell < t->n_cols ? col[e->cell] : 1;
	return -1;
}

int pamhil_rec_read(const char *path, const struct pamhil_rec_read_options *o,
		    struct pamhil_rec_table *t, struct pamhil_rec_error *e)
{
	memset(t, 0, sizeof *t);
	memset(e, 0, sizeof *e);
	e->cell = -1;
	FILE *f = fopen(path, "r");
	if (f == NULL) {
		snprintf(e->what, sizeof e->what, "%s", strerror(errno));
		return -1;
	}
	char *line = NULL;
	size_t *col = NULL;
	size_t cap = 0, cap_rows = 0, lineno = 1;
	int rc = -1;
	ssize_t got = getline(&line, &cap, f);
	if (got <= 0) {
		fail(e, 1, 1, -1, "no header line");
		goto out;
	}
	size_t len = (size_t)got;
	chomp(line, &len);
	if (read_header(line, len, t, e) != 0)
		goto out;
	t->exact = calloc(t->n_cols, sizeof *t->exact);
	col = calloc(t->n_cols, sizeof *col);
	if (t->exact == NULL || col == NULL) {
		fail(e, 1, 1, -1, "out of memory");
		goto out;
	}
	if (o != NULL && o->check_header != NULL && o->check_header(o->ctx, t, e) != 0) {
		e->line = 1;
		e->byte_col = 1;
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
			fail(e, blank_line, 1, -1, "an empty line");
			goto out;
		}
		if (grow(t, &cap_rows) != 0) {
			fail(e, lineno, 1, -1, "out of memory at %zu rows", t->n_rows);
			goto out;
		}
		if (read_row(lineno, line, len, cap_rows, t, col, e) != 0 ||
		    check_row(o, lineno, col, t, e) != 0)
			goto out;
		t->n_rows++;
	}
	if (ferror(f)) {
		fail(e, lineno, 1, -1, "read error: %s", strerror(errno));
		goto out;
	}
	rc = 0;
out:
	free(line);
	free(col);
	fclose(f);
	if (rc != 0 && e->cell >= 0 && (size_t)e->cell < t->n_cols && t->names != NULL &&
	    t->names[e->cell] != NULL)
		snprintf(e->column, sizeof e->column, "%s", t->names[e->cell]);
	if (rc != 0)
		pamhil_rec_free(t);
	return rc;
}

void pamhil_rec_error_format(const char *path, const struct pamhil_rec_error *e, char *buf,
			     size_t len)
{
	if (e->line == 0)
		snprintf(buf, len, "%s: %s", path, e->what);
	else
		snprintf(buf, len, "%s:%zu:%zu: %s", path, e->line, e->byte_col, e->what);
}

int pamhil_rec_column(const struct pamhil_rec_table *t, const char *name)
{
	if (name == NULL)
		return -1;
	for (size_t i = 0; i < t->n_cols; i++)
		if (strcmp(t->names[i], name) == 0)
			return (int)i;
	return -1;
}

bool pamhil_rec_u64(const struct pamhil_rec_table *t, size_t row, int col, uint64_t *out)
{
	if (t->exact != NULL && t->exact[col] != NULL) {
		*out = t->exact[col][row];
		return true;
	}
	double v = pamhil_rec_at(t, row, col);
	if (!(v >= 0.0 && v <= 9007199254740992.0 && v == floor(v)))
		return false;
	*out = (uint64_t)v;
	return true;
}

void pamhil_rec_free(struct pamhil_rec_table *t)
{
	if (t->names != NULL)
		for (size_t i = 0; i < t->n_cols; i++)
			free(t->names[i]);
	if (t->exact != NULL)
		for (size_t i = 0; i < t->n_cols; i++)
			free(t->exact[i]);
	free(t->exact);
	free(t->names);
	free(t->data);
	memset(t, 0, sizeof *t);
}
