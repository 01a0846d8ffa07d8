/* fuzz_check.h - the invariant check of the fuzz targets: on failure print
 * what broke (and where) and abort(), which libFuzzer reports as a crash and
 * saves the input as crash-<sha1> (docs/fuzzing.md). Unlike assert() it
 * cannot be compiled out with NDEBUG.
 */
#ifndef PAM_FUZZ_CHECK_H
#define PAM_FUZZ_CHECK_H

#include <stdio.h>
#include <stdlib.h>

#define FUZZ_CHECK(cond, ...)                                                          \
	do {                                                                           \
		if (!(cond)) {                                                         \
			fprintf(stderr, "%s:%d: invariant broken: %s\n  ", __FILE__,    \
				__LINE__, #cond);                                      \
			fprintf(stderr, __VA_ARGS__);                                  \
			fprintf(stderr, "\n");                                         \
			abort();                                                       \
		}                                                                      \
	} while (0)

/* A message written by the code under test: NUL-terminated inside its
 * buffer, not empty, exactly one line. */
static inline int fuzz_msg_is_one_line(const char *msg, size_t cap)
{
	size_t n = 0;
	while (n < cap && msg[n] != '\0') {
		if (msg[n] == '\n')
			return 0;
		n++;
	}
	return n > 0 && n < cap;
}

#endif /* PAM_FUZZ_CHECK_H */
