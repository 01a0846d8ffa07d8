/* csvin.c - strict numeric CSV reader with line numbers (csvin.h). */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "csvin.h"

void csvin_open(struct csvin *c, FILE *f, const char *source, int ncols, const char *layout)
{
	memset(c, 0, sizeof *c);
	c->f = f;
	c->source = source;
	c->ncols = ncols;
	c->layout = layout;
}

static void strip(char *s)
{
	size_t n = strlen(s);
	while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r' || isspace((unsigned char)s[n - 1])))
		s[--n] = '\0';
}

int csvin_next(struct csvin *c, double *v, char *msg, size_t msglen)
{
	for (;;) {
		ssize_t got = getline(&c->buf, &c->cap, c->f);
		if (got < 0)
			return 0;
		c->line++;
		strip(c->buf);
		char *s = c->buf;
		while (isspace((unsigned char)*s))
			s++;
		if (*s == '\0' || *s == '#')
			continue;
		if (c->line == 1 && isalpha((unsigned char)*s))
			continue; /* header */
		int k = 0;
		char *p = s;
		for (;;) {
			char *end = NULL;
			errno = 0;
			const double x = strtod(p, &end);
			while (end && isspace((unsigned char)*end))
				end++;
			if (end == p || errno == ERANGE || !isfinite(x) ||
			    (*end != ',' && *end != '\0') || k >= c->ncols) {
				snprintf(msg, msglen, "%s line %ld: expected %s (%d numbers), got '%.60s'",
					 c->source, c->line, c->layout, c->ncols, s);
				return -1;
			}
			v[k++] = x;
			if (*end == '\0')
				break;
			p = end + 1;
		}
		if (k != c->ncols) {
			snprintf(msg, msglen, "%s line %ld: expected %s (%d numbers), got '%.60s'",
				 c->source, c->line, c->layout, c->ncols, s);
			return -1;
		}
		return 1;
	}
}

void csvin_close(struct csvin *c)
{
	free(c->buf);
	c->buf = NULL;
}
