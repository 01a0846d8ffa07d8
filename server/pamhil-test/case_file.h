/* case_file.h - a YAML case file (docs/testing.md) parsed with libfyaml,
 * checked key by key, and expanded: every sweep combination or draw one
 * case. Errors are one line "FILE:LINE:COLUMN: KEY: what was expected". */
#ifndef PAMHIL_TEST_CASE_FILE_H
#define PAMHIL_TEST_CASE_FILE_H

#include <stddef.h>

#include "case.h"

/* Appends the file's cases to *cases (realloc'd; *n updated). 0, or -1
 * with the message in err (nothing appended). A case of a sweep has its
 * parameters set in `plant` (as text that reads back exactly) and keeps them,
 * for the report, as sweep axes with n = 1 (values[0] its value), kind
 * SWEEP_NONE. */
int case_file_load(const char *path, struct test_case **cases, size_t *n, char *err, size_t errlen);
/* The same from a buffer (the fuzz target); `name` stands for the file. */
int case_file_parse(const char *name, const char *text, size_t len, struct test_case **cases,
		    size_t *n, char *err, size_t errlen);

/* --shard K/N: the indices (into cases[]) this shard runs, in SUITE/NAME
 * order: those whose rank in that order is K-1 modulo N. Returns their
 * count; idx must hold n. Duplicate SUITE/NAME: -1 with err. */
long case_shard(const struct test_case *cases, size_t n, unsigned k, unsigned of, size_t *idx,
		char *err, size_t errlen);

#endif
