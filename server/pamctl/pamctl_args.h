/* pamctl_args.h - validation of command-line values for pamctl: numbers
 * within bounds and durations ("10s", "500ms", "2min"). Each parser writes
 * one line naming the argument and its bound into err on failure, so that
 * every bad value gives the same kind of message and exit code 2.
 */
#ifndef PAMCTL_ARGS_H
#define PAMCTL_ARGS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

struct pamctl_err {
	char msg[256];
};

/* A finite number in [lo, hi]. 0, or -1 with err set. */
int pamctl_parse_double(const char *text, const char *name, double lo, double hi,
			double *out, struct pamctl_err *err);
/* An integer in [lo, hi] (decimal). 0, or -1 with err set. */
int pamctl_parse_u64(const char *text, const char *name, uint64_t lo, uint64_t hi,
		     uint64_t *out, struct pamctl_err *err);
/* A duration in seconds: a number with an optional unit us, ms, s, min
 * (none: seconds), within [lo_s, hi_s]. 0, or -1 with err set. */
int pamctl_parse_duration(const char *text, const char *name, double lo_s, double hi_s,
			  double *out_s, struct pamctl_err *err);

/* A verb's flags: "--json" (no value) or "--for" (with a value). */
struct pamctl_flag {
	const char *name;  /* "--for" */
	bool takes_value;
	bool present;      /* out */
	const char *value; /* out: the text after it */
};

/* Split argv (the words after the verb) into flags and positional words.
 * At most max_pos positional words go into pos. 0, or -1 with err naming
 * the unknown flag, the missing value or the extra word. */
int pamctl_scan_args(const char *verb, int argc, char **argv, struct pamctl_flag *flags,
		     size_t n_flags, const char **pos, size_t max_pos, size_t *n_pos,
		     struct pamctl_err *err);
/* The flag of that name in the table (NULL if not there). */
struct pamctl_flag *pamctl_flag_get(struct pamctl_flag *flags, size_t n_flags, const char *name);

/* Set err to a formatted line (printf style). Returns -1 for convenience. */
int pamctl_err_set(struct pamctl_err *err, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

#endif /* PAMCTL_ARGS_H */
