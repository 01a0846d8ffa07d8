/* pamctl_args.c - bounded number and duration parsing (pamctl_args.h). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pamctl_args.h"

int pamctl_err_set(struct pamctl_err *err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err->msg, sizeof err->msg, fmt, ap);
	va_end(ap);
	return -1;
}

int pamctl_parse_double(const char *text, const char *name, double lo, double hi,
			double *out, struct pamctl_err *err)
{
	char *end = NULL;
	if (text == NULL)
		return pamctl_err_set(err, "%s: missing value (a number in [%g, %g])", name, lo, hi);
	errno = 0;
	double v = strtod(text, &end);
	if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v))
		return pamctl_err_set(err, "%s = '%s': not a number (must be in [%g, %g])", name,
				      text, lo, hi);
	if (v < lo || v > hi)
		return pamctl_err_set(err, "%s = %s: out of range, must be in [%g, %g]", name, text,
				      lo, hi);
	*out = v;
	return 0;
}

int pamctl_parse_u64(const char *text, const char *name, uint64_t lo, uint64_t hi,
		     uint64_t *out, struct pamctl_err *err)
{
	char *end = NULL;
	if (text == NULL)
		return pamctl_err_set(err, "%s: missing value (an integer in [%llu, %llu])", name,
				      (unsigned long long)lo, (unsigned long long)hi);
	/* strtoull accepts a sign and wraps "-1" around: refuse it first */
	const char *p = text;
	while (*p == ' ' || *p == '\t')
		p++;
	errno = 0;
	unsigned long long v = (*p >= '0' && *p <= '9') ? strtoull(p, &end, 10) : 0;
	if (end == NULL || end == p || *end != '\0' || errno == ERANGE)
		return pamctl_err_set(err, "%s = '%s': not an integer (must be in [%llu, %llu])",
				      name, text, (unsigned long long)lo, (unsigned long long)hi);
	if (v < lo || v > hi)
		return pamctl_err_set(err, "%s = %s: out of range, must be in [%llu, %llu]", name,
				      text, (unsigned long long)lo, (unsigned long long)hi);
	*out = v;
	return 0;
}

int pamctl_parse_duration(const char *text, const char *name, double lo_s, double hi_s,
			  double *out_s, struct pamctl_err *err)
{
	static const struct {
		const char *suffix;
		double scale_s;
	} units[] = {{"", 1.0}, {"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"min", 60.0}};
	char *end = NULL;
	if (text == NULL)
		return pamctl_err_set(err, "%s: missing duration (e.g. 10s, 500ms; in [%gs, %gs])",
				      name, lo_s, hi_s);
	errno = 0;
	double v = strtod(text, &end);
	if (end == text || errno == ERANGE || !isfinite(v))
		goto out_bad;
	for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
		if (strcmp(end, units[i].suffix) != 0)
			continue;
		double s = v * units[i].scale_s;
		if (s < lo_s || s > hi_s)
			return pamctl_err_set(err, "%s = %s: out of range, must be in [%gs, %gs]",
					      name, text, lo_s, hi_s);
		*out_s = s;
		return 0;
	}
out_bad:
	return pamctl_err_set(err,
			      "%s = '%s': not a duration (a number with unit us, ms, s or min; "
			      "in [%gs, %gs])",
			      name, text, lo_s, hi_s);
}

struct pamctl_flag *pamctl_flag_get(struct pamctl_flag *flags, size_t n_flags, const char *name)
{
	for (size_t i = 0; i < n_flags; i++)
		if (strcmp(flags[i].name, name) == 0)
			return &flags[i];
	return NULL;
}

int pamctl_scan_args(const char *verb, int argc, char **argv, struct pamctl_flag *flags,
		     size_t n_flags, const char **pos, size_t max_pos, size_t *n_pos,
		     struct pamctl_err *err)
{
	*n_pos = 0;
	for (size_t i = 0; i < n_flags; i++) {
		flags[i].present = false;
		flags[i].value = NULL;
	}
	for (int i = 0; i < argc; i++) {
		const char *a = argv[i];
		/* "--x": a flag; "-0.5" or "-3" stay positional (negative numbers) */
		if (a[0] == '-' && a[1] == '-' && a[2] != '\0') {
			struct pamctl_flag *f = pamctl_flag_get(flags, n_flags, a);
			if (f == NULL)
				return pamctl_err_set(err, "%s: unknown option %s", verb, a);
			if (f->present)
				return pamctl_err_set(err, "%s: option %s given twice", verb, a);
			f->present = true;
			if (f->takes_value) {
				if (i + 1 >= argc)
					return pamctl_err_set(err, "%s: option %s needs a value", verb, a);
				f->value = argv[++i];
			}
			continue;
		}
		if (*n_pos >= max_pos)
			return pamctl_err_set(err, "%s: unexpected argument '%s'", verb, a);
		pos[(*n_pos)++] = a;
	}
	return 0;
}
