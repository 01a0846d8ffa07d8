/* rec_table.h - pamhild's CSV recording read back for the expectations and
 * the plot, with idl/'s one reader (pamhil_recording.h: the table, its
 * columns and cells); pamhil-test's own rules on top: a t_s column, plant
 * time given on every row and never decreasing. */
#ifndef PAMHIL_TEST_REC_TABLE_H
#define PAMHIL_TEST_REC_TABLE_H

#include <stddef.h>

#include "pamhil_recording.h"

/* 0, or -1 with "PATH:LINE:COLUMN: what" in err. */
int rec_table_read(const char *path, struct pamhil_rec_table *t, char *err, size_t errlen);

#endif
