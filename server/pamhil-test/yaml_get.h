/* yaml_get.h - typed values off a yaml_tree, each check failing with one
 * line "FILE:LINE:COLUMN: KEY: what was expected, got what" (the first
 * failure is kept). KEY is the dotted path of the value ("server.rate",
 * "reference[2].ramp.to"). Every function returns 0, or -1 after the
 * message. */
#ifndef PAMHIL_TEST_YAML_GET_H
#define PAMHIL_TEST_YAML_GET_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "yaml_tree.h"

#define YKEY_MAX 160
#define YNAME_MAX 64 /* a case's, a suite's or an expectation's name */

struct ycx {
	const char *file; /* as the messages name it */
	char *err;
	size_t errlen;
	bool failed;
};

__attribute__((format(printf, 4, 5))) int ycx_fail(struct ycx *x, const struct ynode *at,
						   const char *key, const char *fmt, ...);
/* "nothing", "a mapping", "a sequence", the scalar (cut at 40 characters;
 * quoted if it was). */
const char *ycx_got(const struct ynode *n, char *buf, size_t len);

/* where.name, or name at the top ("" where) */
const char *ykey(char *buf, const char *where, const char *name);
/* where[i] */
const char *ykey_index(char *buf, const char *where, size_t i);

/* n is a mapping (or null: empty) whose keys are scalars, each given once,
 * and, if names (NULL-terminated) is given, each one of them. key "" is the
 * file's top level (its own messages say "case"). */
int ymap(struct ycx *x, const struct ynode *n, const char *key, const char *const *names);
/* n is a sequence (or null: empty). */
int yseq(struct ycx *x, const struct ynode *n, const char *key, const char *what);
/* The value of map's key name; NULL if absent (or map is null). */
const struct ynode *yget(const struct ynode *map, const char *name);
/* The key node of map's key name (for positions); NULL if absent. */
const struct ynode *yget_key(const struct ynode *map, const char *name);
/* The key's text is exactly name. */
bool ykey_is(const struct ynode *key, const char *name);

/* A bound of a number: [lo, hi] or open ends; +-INFINITY: none. */
struct ybound {
	double lo, hi;
	bool lo_open, hi_open;
	const char *unit; /* "" or NULL: none */
};
/* "a number in (0, 3600] s", "a number >= 0 ms", "a number" */
void ybound_text(const struct ybound *b, char *buf, size_t len);
bool ybound_holds(const struct ybound *b, double v);

/* A plain scalar that is a whole finite decimal number (no hex, inf, nan). */
bool yparse_double(const struct ynode *n, double *out);
int ynum(struct ycx *x, const struct ynode *n, const char *key, const struct ybound *b, double *out);
/* map's key name if present (else *out untouched) / required. */
int ynum_opt(struct ycx *x, const struct ynode *map, const char *where, const char *name,
	     const struct ybound *b, double *out);
int ynum_req(struct ycx *x, const struct ynode *map, const char *where, const char *name,
	     const struct ybound *b, double *out);
/* A plain scalar of decimal digits in [lo, hi]. */
int yuint(struct ycx *x, const struct ynode *n, const char *key, uint64_t lo, uint64_t hi,
	  uint64_t *out);
/* true / false (also True, TRUE, False, FALSE). */
int ybool(struct ycx *x, const struct ynode *n, const char *key, bool *out);
/* A scalar (any style) without NUL or control characters (newlines and
 * tabs allowed if multiline); *out malloc'd. */
int ystr(struct ycx *x, const struct ynode *n, const char *key, bool multiline, char **out);
/* A name: [A-Za-z0-9._-]+, at most YNAME_MAX characters; *out malloc'd. */
int yname(struct ycx *x, const struct ynode *n, const char *key, char **out);
bool yname_valid(const char *s, size_t len);
/* One of words (NULL-terminated): its index in *out. */
int yword(struct ycx *x, const struct ynode *n, const char *key, const char *const *words,
	  int *out);

#endif
