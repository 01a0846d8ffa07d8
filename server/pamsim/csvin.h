/* csvin.h - strict numeric CSV input for pamsim (force, fit): every line
 * must hold exactly the expected number of finite numbers; a first line
 * that is a header (starts with a letter) is skipped; blank lines and lines
 * starting with '#' are ignored. Errors name the source and line number. */
#ifndef PAMSIM_CSVIN_H
#define PAMSIM_CSVIN_H

#include <stddef.h>
#include <stdio.h>

#define CSVIN_MAX_COLS 4

struct csvin {
	FILE *f;
	const char *source; /* "stdin" or the file name, for messages */
	long line;
	int ncols;
	const char *layout; /* e.g. "contraction_m,pressure_MPa" */
	char *buf;
	size_t cap;
};

void csvin_open(struct csvin *c, FILE *f, const char *source, int ncols,
		const char *layout);
/* 1: a row in v[], 0: end of input, -1: malformed (message in msg). */
int csvin_next(struct csvin *c, double *v, char *msg, size_t msglen);
void csvin_close(struct csvin *c);

#endif /* PAMSIM_CSVIN_H */
