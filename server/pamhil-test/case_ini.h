/* case_ini.h - the pamhild configuration of a case (INI, the sections of
 * `pamhild --describe-config`). */
#ifndef PAMHIL_TEST_CASE_INI_H
#define PAMHIL_TEST_CASE_INI_H

#include <stdbool.h>

#include "case.h"

struct case_ini_paths {
	const char *recording;
	const char *stimulus; /* NULL: none */
	unsigned domain;
	const char *security; /* [dds] security, NULL: none */
};

/* 0, or -1 with one line in err. */
int case_ini_write(const struct test_case *c, const struct case_ini_paths *p, const char *path,
		   char *err, size_t errlen);
/* The case's [safety] watchdog_timeout_s, or pamhild's default. */
double case_watchdog_timeout_s(const struct test_case *c);

#endif
