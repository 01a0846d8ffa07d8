/* rec_table.h - pamhild's CSV recording (idl/pamhil_recording.h) read back
 * as a table of doubles, for the expectations and the plot. An empty cell
 * (a server-only column of a pamctl recording) reads as NAN. */
#ifndef PAMHIL_TEST_REC_TABLE_H
#define PAMHIL_TEST_REC_TABLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct rec_table {
	size_t n_rows, n_cols;
	char **names;  /* n_cols header words */
	double *data;  /* row-major, n_rows * n_cols */
	/* per column NULL, or every row's exact value: a column with integers
	 * beyond 2^53, which a double cannot tell apart (a controller's
	 * sequence numbers start at a random 64-bit base); may be NULL as a
	 * whole in a table made by hand */
	uint64_t **exact;
};

/* 0, or -1 with "PATH:LINE:COLUMN: what" in err. */
int rec_table_read(const char *path, struct rec_table *t, char *err, size_t errlen);
/* The column's index, -1 if absent. */
int rec_table_column(const struct rec_table *t, const char *name);
static inline double rec_table_at(const struct rec_table *t, size_t row, int col)
{
	return t->data[row * t->n_cols + (size_t)col];
}
/* A non-negative integer cell exactly: from the column's exact copy, or
 * from its double up to 2^53; false if the cell is none of those. */
bool rec_table_u64(const struct rec_table *t, size_t row, int col, uint64_t *out);
void rec_table_free(struct rec_table *t);
/* One cell as rec_table_read reads it (len bytes, no NUL needed): true
 * with its value (NAN for an empty cell), false if it is not a number.
 * Exposed for the tests of its fast path against strtod. */
bool rec_table_parse_cell(const char *s, size_t len, double *out);

#endif
