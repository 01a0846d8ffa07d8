/* recin.c - a pamhild recording for replay (recin.h): idl/'s one reader
 * (pamhil_recording.h) with the replay's rules as its callbacks. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pamhil_recording.h"
#include "recin.h"

/* the plant's step bounds (pam_plant_step: 1e-5 .. 0.1 s) */
#define DT_MIN_S 1e-5
#define DT_MAX_S 0.1

enum col {
	C_T, C_X, C_P, C_LOAD, C_Q, C_MODE, C_U, C_DAMPER, /* required */
	C_V, C_FAULTS, C_MEASURED,                        /* optional */
	C_COUNT,
};
#define C_REQUIRED (C_DAMPER + 1)

/* name, bounds, whether the value must be an integer */
static const struct {
	const char *name;
	double lo, hi;
	bool integer;
} cols[C_COUNT] = {
	[C_T] = {"t_s", -1e12, 1e12, false},
	[C_X] = {"x_m", -1.0, 100.0, false},
	[C_P] = {"pressure_MPa_gauge", -1.0, 100.0, false},
	[C_LOAD] = {"load_kg", 0.0, 1e4, false},
	[C_Q] = {"operator_force_N", -1e6, 1e6, false},
	[C_MODE] = {"valve_mode", 0, 3, true},
	[C_U] = {"valve_u", -1.0, 1.0, false},
	[C_DAMPER] = {"damper", 0, 1, true},
	[C_V] = {"v_m_s", -1000.0, 1000.0, false},
	[C_FAULTS] = {"faults", 0, 4294967295.0, true},
	[C_MEASURED] = {"measured", 0, 1, true},
};

struct replay_cols {
	int index[C_COUNT]; /* column of each, -1 if absent */
};

static int need_columns(void *ctx, const struct pamhil_rec_table *t, struct pamhil_rec_error *e)
{
	struct replay_cols *rc = ctx;
	for (int k = 0; k < C_COUNT; k++)
		rc->index[k] = pamhil_rec_column(t, cols[k].name);
	for (int k = 0; k < C_REQUIRED; k++)
		if (rc->index[k] < 0) {
			snprintf(e->what, sizeof e->what,
				 "column '%s' is missing from the header (a pamhild recording has t_s, "
				 "x_m, pressure_MPa_gauge, load_kg, operator_force_N, valve_mode, "
				 "valve_u, damper)",
				 cols[k].name);
			return -1;
		}
	return 0;
}

static int bad(struct pamhil_rec_error *e, int cell, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static int bad(struct pamhil_rec_error *e, int cell, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(e->what, sizeof e->what, fmt, ap);
	va_end(ap);
	e->cell = cell;
	return -1;
}

static int check_cell(const struct replay_cols *rc, const struct pamhil_rec_table *t, size_t row,
		      int k, struct pamhil_rec_error *e)
{
	if (rc->index[k] < 0)
		return 0;
	double v = pamhil_rec_at(t, row, rc->index[k]);
	if (!isfinite(v))
		return bad(e, rc->index[k], "%g is not a finite number", v);
	if (!(v >= cols[k].lo && v <= cols[k].hi))
		return bad(e, rc->index[k], "%g is outside [%g, %g]", v, cols[k].lo, cols[k].hi);
	if (cols[k].integer && v != floor(v))
		return bad(e, rc->index[k], "%g is not an integer", v);
	return 0;
}

static int replay_row(void *ctx, const struct pamhil_rec_table *t, size_t row,
		      struct pamhil_rec_error *e)
{
	const struct replay_cols *rc = ctx;
	for (int k = 0; k < C_COUNT; k++) {
		if (check_cell(rc, t, row, k, e) != 0)
			return -1;
		if (k != C_T || row == 0)
			continue;
		const double now = pamhil_rec_at(t, row, rc->index[C_T]);
		const double before = pamhil_rec_at(t, row - 1, rc->index[C_T]);
		const double dt = now - before;
		if (!(dt > 0.0))
			return bad(e, rc->index[C_T],
				   "%.17g s is not after the previous row's %.17g s (time must increase)", now,
				   before);
		if (dt < DT_MIN_S * (1.0 - 1e-9) || dt > DT_MAX_S * (1.0 + 1e-9))
			return bad(e, rc->index[C_T],
				   "a step of %g s from the previous row: the plant steps [%g, %g] s", dt,
				   DT_MIN_S, DT_MAX_S);
	}
	if (rc->index[C_FAULTS] >= 0 && ((uint32_t)pamhil_rec_at(t, row, rc->index[C_FAULTS]) & (1u << 5)))
		return bad(e, rc->index[C_FAULTS],
			   "a leak (FAULT_LEAK) is active: its orifice area is not in the recording, a "
			   "replay cannot reproduce it");
	return 0;
}

/* "FILE line L: column C (NAME): what" as pamsim has always said it */
static void message(const char *path, const struct pamhil_rec_error *e, char *msg, size_t len)
{
	if (e->line == 0) {
		snprintf(msg, len, "%s: %s", path, e->what);
		return;
	}
	if (e->cell < 0) {
		snprintf(msg, len, "%s line %zu: %s", path, e->line, e->what);
		return;
	}
	const char *name = e->column;
	const char *what = e->what;
	size_t n = strlen(name);
	if (strncmp(what, name, n) == 0 && strncmp(what + n, ": ", 2) == 0)
		what += n + 2; /* the reader's "NAME: ..." */
	snprintf(msg, len, "%s line %zu: column %d (%s): %s", path, e->line, e->cell + 1, name, what);
}

static int take(struct recin *r, const struct pamhil_rec_table *t, const struct replay_cols *rc)
{
	size_t n = t->n_rows;
	r->t_s = malloc(n * sizeof *r->t_s);
	r->x_m = malloc(n * sizeof *r->x_m);
	r->p_gauge_Pa = malloc(n * sizeof *r->p_gauge_Pa);
	r->v_m_s = malloc(n * sizeof *r->v_m_s);
	r->load_kg = malloc(n * sizeof *r->load_kg);
	r->operator_force_N = malloc(n * sizeof *r->operator_force_N);
	r->valve_mode = malloc(n * sizeof *r->valve_mode);
	r->valve_u = malloc(n * sizeof *r->valve_u);
	r->damper = malloc(n * sizeof *r->damper);
	r->faults = malloc(n * sizeof *r->faults);
	if (!r->t_s || !r->x_m || !r->p_gauge_Pa || !r->v_m_s || !r->load_kg || !r->operator_force_N ||
	    !r->valve_mode || !r->valve_u || !r->damper || !r->faults)
		return -1;
#define AT(k) pamhil_rec_at(t, i, rc->index[k])
	for (size_t i = 0; i < n; i++) {
		r->t_s[i] = AT(C_T);
		r->x_m[i] = AT(C_X);
		r->p_gauge_Pa[i] = AT(C_P) * 1e6;
		r->load_kg[i] = AT(C_LOAD);
		r->operator_force_N[i] = AT(C_Q);
		r->valve_mode[i] = (int)AT(C_MODE);
		r->valve_u[i] = AT(C_U);
		r->damper[i] = AT(C_DAMPER) != 0.0;
		r->v_m_s[i] = rc->index[C_V] >= 0 ? AT(C_V) : 0.0;
		r->faults[i] = rc->index[C_FAULTS] >= 0 ? (uint32_t)AT(C_FAULTS) : 0;
		r->rows_measured += rc->index[C_MEASURED] >= 0 && AT(C_MEASURED) != 0.0;
		r->rows_with_damper += r->damper[i];
		r->rows_with_proportional += r->valve_mode[i] == 3 && r->valve_u[i] != 0.0;
	}
#undef AT
	r->n = n;
	return 0;
}

int recin_read(const char *path, struct recin *out, char *msg, size_t len)
{
	memset(out, 0, sizeof *out);
	struct replay_cols rc;
	const struct pamhil_rec_read_options o = {need_columns, replay_row, &rc};
	struct pamhil_rec_table t;
	struct pamhil_rec_error e;
	if (pamhil_rec_read(path, &o, &t, &e) != 0) {
		message(path, &e, msg, len);
		return -1;
	}
	int rc_ = 0;
	if (t.n_rows < 3) {
		snprintf(msg, len, "%s line %zu: %zu rows: a replay needs at least 3", path, t.n_rows + 1,
			 t.n_rows);
		rc_ = -1;
	} else if (take(out, &t, &rc) != 0) {
		snprintf(msg, len, "%s: out of memory", path);
		rc_ = -1;
	}
	pamhil_rec_free(&t);
	if (rc_ != 0)
		recin_free(out);
	return rc_;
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
