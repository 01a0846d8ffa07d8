/* pamhil_recording.h - the CSV schema of a recording of PlantStates, as the
 * wire contract: pamhild's own recording (--record, ServerCommand
 * RECORD_START) and `pamctl record` write the same columns, in this order,
 * with one writer, and one reader (below: `pamsim identify` and
 * pamhil-test) reads either back. Every number is printed %.17g: a double reads back to the same
 * double, so a recording is the exact state sequence.
 *
 * Three columns are the server's own and not in a PlantState: the plant's
 * (sim) or the twin's (rig) true x and p, and the contact with a stop. A
 * recording made from PlantStates (pamctl record) leaves their cells empty.
 */
#ifndef PAMHIL_RECORDING_H
#define PAMHIL_RECORDING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "pamhil.h"

/* One row: a PlantState (rig_id is not a column: a recording is of one rig)
 * and the server's own columns. */
struct pamhil_recording_row {
	pamhil_PlantState state;
	bool have_server_columns;       /* false: the three below are written empty */
	double true_x_m;                /* the plant's (sim) or the twin's (rig) x */
	double true_pressure_MPa_gauge; /* ... and p - p_A */
	int32_t contact;                /* enum pam_contact of libpamplant: 0 free, 1 lower, 2 upper stop */
};

enum pamhil_recording_type {
	PAMHIL_REC_U64,
	PAMHIL_REC_I64,
	PAMHIL_REC_I32,
	PAMHIL_REC_U32,
	PAMHIL_REC_BOOL, /* 0 or 1 */
	PAMHIL_REC_F64,  /* %.17g */
};

struct pamhil_recording_column {
	const char *name;   /* the header's word */
	const char *unit;   /* SI or as the name says; "" for a count, an enum, bits or a flag */
	enum pamhil_recording_type type;
	size_t offset;      /* in struct pamhil_recording_row */
	bool server_only;   /* not carried by a PlantState */
	const char *what;
};

extern const struct pamhil_recording_column pamhil_recording_columns[];
extern const size_t pamhil_recording_column_count;

/* The header line, with its newline. */
void pamhil_recording_write_header(FILE *f);
/* One row with its newline: one fputs of a line formatted on the stack (no
 * allocation). */
void pamhil_recording_write_row(FILE *f, const struct pamhil_recording_row *r);

/* ---- the reader ----
 * A recording read back as a table of doubles: the header names the columns
 * (any order; no empty or repeated name), every data line has a cell per
 * column, every cell is a number strtod reads whole (no blanks, no
 * overflow; "nan" and "inf", from a plant gone wrong, read as such) or
 * empty (NAN: a server-only column of a pamctl recording), blank lines only
 * at the end. What a program needs beyond that
 * (columns, bounds, time) it checks in its own callbacks, so that its error
 * has the reader's line and column. */

struct pamhil_rec_table {
	size_t n_rows, n_cols;
	char **names; /* n_cols header words */
	double *data; /* row-major, n_rows * n_cols */
	/* per column NULL, or every row's exact value: a column with integers
	 * beyond 2^53, which a double cannot tell apart (a controller's
	 * sequence numbers start at a random 64-bit base); may be NULL as a
	 * whole in a table made by hand */
	uint64_t **exact;
};

/* Where and why a read failed. line 0: the file could not be opened (what
 * is the system's reason). cell: the 0-based column of the cell, -1 when
 * the error is the line's, and column its header name. byte_col: the
 * 1-based byte of the line. */
struct pamhil_rec_error {
	size_t line, byte_col;
	int cell;
	char column[64];
	char what[320];
};

/* A caller's check of the header (after it is read) and of each row (just
 * read, index row; the rows before it are in t): 0, or -1 with e->what set
 * (and e->cell, for a row, naming the cell at fault). */
typedef int pamhil_rec_header_check(void *ctx, const struct pamhil_rec_table *t,
				    struct pamhil_rec_error *e);
typedef int pamhil_rec_row_check(void *ctx, const struct pamhil_rec_table *t, size_t row,
				 struct pamhil_rec_error *e);

struct pamhil_rec_read_options {
	pamhil_rec_header_check *check_header; /* may be NULL */
	pamhil_rec_row_check *check_row;       /* may be NULL */
	void *ctx;
};

/* 0, or -1 with e (t freed). o may be NULL. */
int pamhil_rec_read(const char *path, const struct pamhil_rec_read_options *o,
		    struct pamhil_rec_table *t, struct pamhil_rec_error *e);
/* e as "PATH:LINE:COLUMN: what" ("PATH: what" when it could not be opened) */
void pamhil_rec_error_format(const char *path, const struct pamhil_rec_error *e, char *buf,
			     size_t len);
/* The column's index, -1 if absent. */
int pamhil_rec_column(const struct pamhil_rec_table *t, const char *name);
static inline double pamhil_rec_at(const struct pamhil_rec_table *t, size_t row, int col)
{
	return t->data[row * t->n_cols + (size_t)col];
}
/* A non-negative integer cell exactly: from the column's exact copy, or
 * from its double up to 2^53; false if the cell is none of those. */
bool pamhil_rec_u64(const struct pamhil_rec_table *t, size_t row, int col, uint64_t *out);
void pamhil_rec_free(struct pamhil_rec_table *t);
/* One cell as the reader reads it (len bytes, no NUL needed): true with its
 * value (NAN for an empty cell), false if it is not a number. */
bool pamhil_rec_parse_cell(const char *s, size_t len, double *out);

#endif /* PAMHIL_RECORDING_H */
