/* recin.c - the reader of a pamhild recording for replay (recin.h). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "recin.h"

/* the plant's step bounds (pam_plant_step: 1e-5 .. 0.1 s) */
#define DT_MIN_S 1e-5
#define DT_MAX_S 0.1
#define MAX_COLUMNS 256

enum col {
	C_T, C_X, C_P, C_LOAD, C_Q, C_MODE, C_U, C_DAMPER, /* required */
	C_V, C_FAULTS, C_MEASURED,                        /* optional */
	C_COUNT,
};
#define C_REQUIRED (C_DAMPER + 1)

static const char *const col_names[C_COUNT] = {
	"t_s", "x_m", "pressure_MPa_gauge", "load_kg", "operator_force_N",
	"valve_mode", "valve_u", "damper", "v_m_s", "faults", "measured",
};

struct reader {
	const char *path;
	long line;
	int index[C_COUNT];         /* column (0-based) of each, -1 if absent */
	int ncols;
	char *msg;
	size_t len;
};

static int fail(struct reader *rd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(struct reader *rd, const char *fmt, ...)
{
	char what[320];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(what, sizeof what, fmt, ap);
	va_end(ap);
	snprintf(rd->msg, rd->len, "%s line %ld: %s", rd->path, rd->line, what);
	return -1;
}

static void chomp(char *s)
{
	size_t n = strlen(s);
	while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r'))
		s[--n] = '\0';
}

/* split s at commas in place: at most max cells */
static int split(char *s, char **cells, int max)
{
	int n = 0;
	for (;;) {
		if (n == max)
			return max + 1;
		cells[n++] = s;
		char *c = strchr(s, ',');
		if (c == NULL)
			return n;
		*c = '\0';
		s = c + 1;
	}
}

static int parse_header(struct reader *rd, char *line)
{
	char *cells[MAX_COLUMNS + 1];
	int n = split(line, cells, MAX_COLUMNS);
	if (n > MAX_COLUMNS)
		return fail(rd, "more than %d columns in the header", MAX_COLUMNS);
	rd->ncols = n;
	for (int k = 0; k < C_COUNT; k++)
		rd->index[k] = -1;
	for (int i = 0; i < n; i++)
		for (int k = 0; k < C_COUNT; k++)
			if (strcmp(cells[i], col_names[k]) == 0 && rd->index[k] < 0)
				rd->index[k] = i;
	for (int k = 0; k < C_REQUIRED; k++)
		if (rd->index[k] < 0)
			return fail(rd, "column '%s' is missing from the header (a pamhild recording "
				    "has t_s, x_m, pressure_MPa_gauge, load_kg, operator_force_N, "
				    "valve_mode, valve_u, damper)",
				    col_names[k]);
	return 0;
}

/* the cell of column k as a finite number within [lo, hi] */
static int cell_num(struct reader *rd, char **cells, int k, double lo, double hi, double *out)
{
	const char *s = cells[rd->index[k]];
	const int col = rd->index[k] + 1;
	char *end = NULL;
	errno = 0;
	double v = strtod(s, &end);
	if (*s == '\0')
		return fail(rd, "column %d (%s): empty cell", col, col_names[k]);
	if (end == s || *end != '\0')
		return fail(rd, "column %d (%s): '%.40s' is not a number", col, col_names[k], s);
	/* an underflow (a denormal, as %.17g writes it) is the number; an overflow is not */
	if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
		return fail(rd, "column %d (%s): '%.40s' is not a finite number", col, col_names[k], s);
	if (!(v >= lo && v <= hi))
		return fail(rd, "column %d (%s): %g is outside [%g, %g]", col, col_names[k], v, lo, hi);
	*out = v;
	return 0;
}

static int cell_int(struct reader *rd, char **cells, int k, double lo, double hi, long *out)
{
	double v;
	if (cell_num(rd, cells, k, lo, hi, &v) != 0)
		return -1;
	if (v != floor(v))
		return fail(rd, "column %d (%s): %g is not an integer", rd->index[k] + 1,
			    col_names[k], v);
	*out = (long)v;
	return 0;
}

static int grow(struct recin *r, size_t cap)
{
#define GROW(field)                                                              \
	do {                                                                     \
		void *np = realloc(r->field, cap * sizeof *r->field);            \
		if (np == NULL)                                                  \
			return -1;                                               \
		r->field = np;                                                   \
	} while (0)
	GROW(t_s);
	GROW(x_m);
	GROW(p_gauge_Pa);
	GROW(v_m_s);
	GROW(load_kg);
	GROW(operator_force_N);
	GROW(valve_mode);
	GROW(valve_u);
	GROW(damper);
	GROW(faults);
#undef GROW
	return 0;
}

static int parse_row(struct reader *rd, char *line, struct recin *r)
{
	char *cells[MAX_COLUMNS + 1];
	int n = split(line, cells, rd->ncols);
	if (n != rd->ncols)
		return fail(rd, "%s%d cells, the header has %d columns", n > rd->ncols ? "more than " : "",
			    n > rd->ncols ? rd->ncols : n, rd->ncols);
	const size_t i = r->n;
	double v;
	long iv;
	if (cell_num(rd, cells, C_T, -1e12, 1e12, &r->t_s[i]) != 0)
		return -1;
	if (i > 0) {
		const double dt = r->t_s[i] - r->t_s[i - 1];
		if (!(dt > 0.0))
			return fail(rd, "column %d (t_s): %.17g s is not after the previous row's %.17g s "
				    "(time must increase)",
				    rd->index[C_T] + 1, r->t_s[i], r->t_s[i - 1]);
		if (dt < DT_MIN_S * (1.0 - 1e-9) || dt > DT_MAX_S * (1.0 + 1e-9))
			return fail(rd, "column %d (t_s): a step of %g s from the previous row: the plant "
				    "steps [%g, %g] s",
				    rd->index[C_T] + 1, dt, DT_MIN_S, DT_MAX_S);
	}
	if (cell_num(rd, cells, C_X, -1.0, 100.0, &r->x_m[i]) != 0 ||
	    cell_num(rd, cells, C_P, -1.0, 100.0, &v) != 0)
		return -1;
	r->p_gauge_Pa[i] = v * 1e6;
	if (cell_num(rd, cells, C_LOAD, 0.0, 1e4, &r->load_kg[i]) != 0 ||
	    cell_num(rd, cells, C_Q, -1e6, 1e6, &r->operator_force_N[i]) != 0)
		return -1;
	if (cell_int(rd, cells, C_MODE, 0, 3, &iv) != 0)
		return -1;
	r->valve_mode[i] = (int)iv;
	if (cell_num(rd, cells, C_U, -1.0, 1.0, &r->valve_u[i]) != 0)
		return -1;
	if (cell_int(rd, cells, C_DAMPER, 0, 1, &iv) != 0)
		return -1;
	r->damper[i] = iv != 0;
	r->v_m_s[i] = 0.0;
	if (rd->index[C_V] >= 0 && cell_num(rd, cells, C_V, -1000.0, 1000.0, &r->v_m_s[i]) != 0)
		return -1;
	r->faults[i] = 0;
	if (rd->index[C_FAULTS] >= 0) {
		if (cell_int(rd, cells, C_FAULTS, 0, 4294967295.0, &iv) != 0)
			return -1;
		r->faults[i] = (uint32_t)iv;
		if (r->faults[i] & (1u << 5))
			return fail(rd, "column %d (faults): a leak (FAULT_LEAK) is active: its orifice "
				    "area is not in the recording, a replay cannot reproduce it",
				    rd->index[C_FAULTS] + 1);
	}
	if (rd->index[C_MEASURED] >= 0) {
		if (cell_int(rd, cells, C_MEASURED, 0, 1, &iv) != 0)
			return -1;
		r->rows_measured += iv != 0;
	}
	r->rows_with_damper += r->damper[i];
	r->rows_with_proportional += r->valve_mode[i] == 3 && r->valve_u[i] != 0.0;
	r->n++;
	return 0;
}

int recin_read(const char *path, struct recin *out, char *msg, size_t len)
{
	memset(out, 0, sizeof *out);
	struct reader rd = {.path = path, .msg = msg, .len = len};
	FILE *f = fopen(path, "r");
	if (f == NULL) {
		snprintf(msg, len, "%s: %s", path, strerror(errno));
		return -1;
	}
	char *line = NULL;
	size_t cap = 0, rows_cap = 0;
	bool have_header = false;
	int rc = 0;
	while (rc == 0 && getline(&line, &cap, f) >= 0) {
		rd.line++;
		chomp(line);
		if (line[0] == '\0' || line[0] == '#')
			continue;
		if (!have_header) {
			rc = parse_header(&rd, line);
			have_header = true;
			continue;
		}
		if (out->n == rows_cap) {
			rows_cap = rows_cap ? 2 * rows_cap : 4096;
			if (grow(out, rows_cap) != 0) {
				rc = fail(&rd, "out of memory");
				break;
			}
		}
		rc = parse_row(&rd, line, out);
	}
	free(line);
	if (rc == 0 && ferror(f)) {
		snprintf(msg, len, "%s: read error", path);
		rc = -1;
	}
	fclose(f);
	if (rc == 0 && !have_header) {
		snprintf(msg, len, "%s line 1: no header (an empty file?)", path);
		rc = -1;
	}
	if (rc == 0 && out->n < 3) {
		snprintf(msg, len, "%s line %ld: %zu rows: a replay needs at least 3", path, rd.line,
			 out->n);
		rc = -1;
	}
	if (rc != 0)
		recin_free(out);
	return rc;
}

void recin_free(struct recin *r)
{
	free(r->t_s);
	free(r->x_m);
	free(r->p_gauge_Pa);
	free(r->v_m_s);
	free(r->load_kg);
	free(r->operator_force_N);
	free(r->valve_mode);
	free(r->valve_u);
	free(r->damper);
	free(r->faults);
	memset(r, 0, sizeof *r);
}
