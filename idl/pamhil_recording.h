/* pamhil_recording.h - the CSV schema of a recording of PlantStates, as the
 * wire contract: pamhild's own recording (--record, ServerCommand
 * RECORD_START) and `pamctl record` write the same columns, in this order,
 * with one writer, so that one reader (scripts, tests, a spreadsheet) reads
 * either. Every number is printed %.17g: a double reads back to the same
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

#endif /* PAMHIL_RECORDING_H */
