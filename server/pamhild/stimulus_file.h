/* stimulus_file.h - pamhild --stimulus FILE: a CSV profile over plant time,
 * read and validated once at start-up into the table hil_core looks up in
 * every period (server/core/hil_stimulus.h).
 *
 * The file: a header line `t_s` plus any of `reference_position_m`,
 * `reference_velocity_m_s` (needs the position), `operator_force_N`, in any
 * order; then one row per line, a finite number in every column; t_s in
 * [0, 1e7] s and never decreasing (a repeated t_s is a step). Blank lines
 * and lines that start with '#' are skipped. Bounds: the reference position
 * in [0, 2] m, |velocity| <= 10 m/s (idl/pamhil_limits.h), |force| <=
 * [server] operator_force_max_N; at most STIMULUS_ROWS_MAX rows.
 */
#ifndef STIMULUS_FILE_H
#define STIMULUS_FILE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "hil_stimulus.h"

#define STIMULUS_ROWS_MAX 10000000u
#define STIMULUS_TIME_MAX_S 1e7

enum stimulus_column {
	STIM_COL_T = 0,
	STIM_COL_POSITION,
	STIM_COL_VELOCITY,
	STIM_COL_FORCE,
	STIM_COL_COUNT
};

struct stimulus_file {
	struct hil_stimulus table;   /* points into col[] */
	double *col[STIM_COL_COUNT]; /* NULL: not in the file */
	size_t cap;                  /* rows allocated */
};

struct stimulus_limits {
	double force_max_N;  /* [server] operator_force_max_N */
	size_t rows_max;     /* STIMULUS_ROWS_MAX */
};

void stimulus_limits_default(struct stimulus_limits *l, double force_max_N);
/* Read and validate a stimulus from f (name: the file's name in messages).
 * 0, or -1 with one line "NAME:LINE:COLUMN: what" in msg (the column is the
 * 1-based character of the offending field) and *out empty. */
int stimulus_file_read(FILE *f, const char *name, const struct stimulus_limits *l,
		       struct stimulus_file *out, char *msg, size_t len);
/* The same from a path; a file that cannot be opened: "stimulus PATH: why". */
int stimulus_file_load(const char *path, const struct stimulus_limits *l, struct stimulus_file *out,
		       char *msg, size_t len);
void stimulus_file_free(struct stimulus_file *f);

/* A Reference with every PlantState: a reference column whose first row
 * counts from the first state on (plant time one period; see hil_stimulus.h
 * for the half period of slack). */
bool stimulus_file_replays_reference(const struct stimulus_file *f, double period_s);

#endif /* STIMULUS_FILE_H */
