/* yaml_get.c - typed values off a yaml_tree with one-line messages
 * (yaml_get.h). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "yaml_get.h"

#define GOT_MAX 48

int ycx_fail(struct ycx *x, const struct ynode *at, const char *key, const char *fmt, ...)
{
	if (x->failed)
		return -1;
	x->failed = true;
	if (x->errlen == 0)
		return -1;
	int k = snprintf(x->err, x->errlen, "%s:%d:%d: %s: ", x->file, at ? at->line : 1,
			 at ? at->column : 1, key);
	if (k >= 0 && (size_t)k < x->errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(x->err + k, x->errlen - (size_t)k, fmt, ap);
		va_end(ap);
	}
	ytree_one_line(x->err);
	return -1;
}

const char *ycx_got(const struct ynode *n, char *buf, size_t len)
{
	if (ytree_is_null(n))
		snprintf(buf, len, "nothing");
	else if (n->kind == YNODE_MAP)
		snprintf(buf, len, "a mapping");
	else if (n->kind == YNODE_SEQ)
		snprintf(buf, len, "a sequence");
	else {
		const int cut = n->len > 40;
		snprintf(buf, len, "%s%.40s%s%s", n->plain ? "" : "'", n->text, cut ? "..." : "",
			 n->plain ? "" : "' (quoted)");
	}
	return buf;
}

const char *ykey(char *buf, const char *where, const char *name)
{
	snprintf(buf, YKEY_MAX, "%s%s%.48s", where, where[0] ? "." : "", name);
	return buf;
}

const char *ykey_index(char *buf, const char *where, size_t i)
{
	snprintf(buf, YKEY_MAX, "%s[%zu]", where, i);
	return buf;
}

bool ykey_is(const struct ynode *key, const char *name)
{
	return key->kind == YNODE_SCALAR && key->len == strlen(name) &&
	       memcmp(key->text, name, key->len) == 0;
}

static void join_names(const char *const *names, char *buf, size_t len)
{
	size_t k = 0;
	buf[0] = '\0';
	for (size_t i = 0; names[i] != NULL && k < len; i++) {
		int w = snprintf(buf + k, len - k, "%s%s", i ? ", " : "", names[i]);
		if (w < 0)
			break;
		k += (size_t)w;
	}
}

int ymap(struct ycx *x, const struct ynode *n, const char *key, const char *const *names)
{
	char got[GOT_MAX], list[400], sub[YKEY_MAX];
	const char *self = key[0] ? key : "case"; /* "" is the top */
	if (ytree_is_null(n))
		return 0;
	if (n->kind != YNODE_MAP) {
		if (names) {
			join_names(names, list, sizeof list);
			return ycx_fail(x, n, self, "a mapping of %s, got %s", list,
					ycx_got(n, got, sizeof got));
		}
		return ycx_fail(x, n, self, "a mapping, got %s", ycx_got(n, got, sizeof got));
	}
	for (size_t i = 0; i < n->n; i++) {
		const struct ynode *k = n->key[i];
		/* keys are words, so that KEY in a message is one */
		if (k->kind != YNODE_SCALAR || !yname_valid(k->text, k->len))
			return ycx_fail(x, k, self, "a key of [A-Za-z0-9._-], 1 to %d characters, got %s",
					YNAME_MAX, ycx_got(k, got, sizeof got));
		bool known = names == NULL;
		for (size_t j = 0; !known && names[j] != NULL; j++)
			known = ykey_is(k, names[j]);
		if (!known) {
			join_names(names, list, sizeof list);
			return ycx_fail(x, k, ykey(sub, key, k->text), "unknown key (%s)", list);
		}
		for (size_t j = 0; j < i; j++)
			if (n->key[j]->len == k->len && memcmp(n->key[j]->text, k->text, k->len) == 0)
				return ycx_fail(x, k, ykey(sub, key, k->text),
						"given twice (first at line %d)", n->key[j]->line);
	}
	return 0;
}

int yseq(struct ycx *x, const struct ynode *n, const char *key, const char *what)
{
	char got[GOT_MAX];
	if (ytree_is_null(n) || n->kind == YNODE_SEQ)
		return 0;
	return ycx_fail(x, n, key, "a sequence of %s, got %s", what, ycx_got(n, got, sizeof got));
}

static const struct ynode *find(const struct ynode *map, const char *name, bool want_key)
{
	if (map == NULL || map->kind != YNODE_MAP)
		return NULL;
	for (size_t i = 0; i < map->n; i++)
		if (ykey_is(map->key[i], name))
			return want_key ? map->key[i] : map->item[i];
	return NULL;
}

const struct ynode *yget(const struct ynode *map, const char *name)
{
	return find(map, name, false);
}

const struct ynode *yget_key(const struct ynode *map, const char *name)
{
	return find(map, name, true);
}

void ybound_text(const struct ybound *b, char *buf, size_t len)
{
	const char *u = b->unit && b->unit[0] ? b->unit : "";
	const char *sp = u[0] ? " " : "";
	if (isinf(b->lo) && isinf(b->hi))
		snprintf(buf, len, "a number");
	else if (isinf(b->hi))
		snprintf(buf, len, "a number %s %g%s%s", b->lo_open ? ">" : ">=", b->lo, sp, u);
	else if (isinf(b->lo))
		snprintf(buf, len, "a number %s %g%s%s", b->hi_open ? "<" : "<=", b->hi, sp, u);
	else
		snprintf(buf, len, "a number in %s%g, %g%s%s%s", b->lo_open ? "(" : "[", b->lo, b->hi,
			 b->hi_open ? ")" : "]", sp, u);
}

bool ybound_holds(const struct ybound *b, double v)
{
	if (!isfinite(v))
		return false;
	if (b->lo_open ? !(v > b->lo) : !(v >= b->lo))
		return false;
	return b->hi_open ? v < b->hi : v <= b->hi;
}

bool yparse_double(const struct ynode *n, double *out)
{
	if (n == NULL || n->kind != YNODE_SCALAR || !n->plain || n->len == 0 ||
	    strlen(n->text) != n->len)
		return false;
	/* decimal only: strtod would also take hex, inf and nan */
	if (strspn(n->text, "0123456789+-.eE") != n->len)
		return false;
	char *end;
	errno = 0;
	double v = strtod(n->text, &end);
	if (*end != '\0' || errno == ERANGE || !isfinite(v))
		return false;
	*out = v;
	return true;
}

int ynum(struct ycx *x, const struct ynode *n, const char *key, const struct ybound *b, double *out)
{
	char got[GOT_MAX], want[96];
	double v;
	if (!yparse_double(n, &v) || !ybound_holds(b, v)) {
		ybound_text(b, want, sizeof want);
		return ycx_fail(x, n, key, "%s, got %s", want, ycx_got(n, got, sizeof got));
	}
	*out = v;
	return 0;
}

int ynum_opt(struct ycx *x, const struct ynode *map, const char *where, const char *name,
	     const struct ybound *b, double *out)
{
	char key[YKEY_MAX];
	const struct ynode *v = yget(map, name);
	return v ? ynum(x, v, ykey(key, where, name), b, out) : 0;
}

int ynum_req(struct ycx *x, const struct ynode *map, const char *where, const char *name,
	     const struct ybound *b, double *out)
{
	char key[YKEY_MAX], want[96];
	if (yget(map, name) == NULL) {
		ybound_text(b, want, sizeof want);
		return ycx_fail(x, map, ykey(key, where, name), "required: %s", want);
	}
	return ynum_opt(x, map, where, name, b, out);
}

int yuint(struct ycx *x, const struct ynode *n, const char *key, uint64_t lo, uint64_t hi,
	  uint64_t *out)
{
	char got[GOT_MAX];
	bool ok = n && n->kind == YNODE_SCALAR && n->plain && n->len > 0 && n->len <= 20 &&
		  strspn(n->text, "0123456789") == n->len;
	uint64_t v = 0;
	for (size_t i = 0; ok && i < n->len; i++) {
		const uint64_t d = (uint64_t)(n->text[i] - '0');
		if (v > (UINT64_MAX - d) / 10)
			ok = false;
		else
			v = 10 * v + d;
	}
	if (!ok || v < lo || v > hi)
		return ycx_fail(x, n, key, "an integer in [%llu, %llu], got %s", (unsigned long long)lo,
				(unsigned long long)hi, ycx_got(n, got, sizeof got));
	*out = v;
	return 0;
}

int ybool(struct ycx *x, const struct ynode *n, const char *key, bool *out)
{
	static const char *const yes[] = {"true", "True", "TRUE"};
	static const char *const no[] = {"false", "False", "FALSE"};
	char got[GOT_MAX];
	if (n && n->kind == YNODE_SCALAR && n->plain) {
		for (size_t i = 0; i < 3; i++) {
			if (strcmp(n->text, yes[i]) == 0) {
				*out = true;
				return 0;
			}
			if (strcmp(n->text, no[i]) == 0) {
				*out = false;
				return 0;
			}
		}
	}
	return ycx_fail(x, n, key, "true or false, got %s", ycx_got(n, got, sizeof got));
}

int ystr(struct ycx *x, const struct ynode *n, const char *key, bool multiline, char **out)
{
	char got[GOT_MAX];
	if (ytree_is_null(n) || n->kind != YNODE_SCALAR)
		return ycx_fail(x, n, key, "a string, got %s", ycx_got(n, got, sizeof got));
	for (size_t i = 0; i < n->len; i++) {
		const unsigned char ch = (unsigned char)n->text[i];
		if ((ch < 0x20 || ch == 0x7f) && !(multiline && (ch == '\n' || ch == '\t')))
			return ycx_fail(x, n, key, "a string without control characters%s",
					multiline ? "" : " (on one line)");
	}
	char *s = strdup(n->text);
	if (s == NULL)
		return ycx_fail(x, n, key, "out of memory");
	*out = s;
	return 0;
}

bool yname_valid(const char *s, size_t len)
{
	if (len == 0 || len > YNAME_MAX)
		return false;
	for (size_t i = 0; i < len; i++) {
		const char ch = s[i];
		if (!((ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
		      ch == '.' || ch == '_' || ch == '-'))
			return false;
	}
	return true;
}

int yname(struct ycx *x, const struct ynode *n, const char *key, char **out)
{
	char got[GOT_MAX];
	if (ytree_is_null(n) || n->kind != YNODE_SCALAR || !yname_valid(n->text, n->len))
		return ycx_fail(x, n, key, "a name of [A-Za-z0-9._-], 1 to %d characters, got %s",
				YNAME_MAX, ycx_got(n, got, sizeof got));
	return ystr(x, n, key, false, out);
}

int yword(struct ycx *x, const struct ynode *n, const char *key, const char *const *words,
	  int *out)
{
	char got[GOT_MAX], list[400];
	if (n && n->kind == YNODE_SCALAR && strlen(n->text) == n->len) {
		for (int i = 0; words[i] != NULL; i++) {
			if (strcmp(n->text, words[i]) == 0) {
				*out = i;
				return 0;
			}
		}
	}
	join_names(words, list, sizeof list);
	return ycx_fail(x, n, key, "one of %s, got %s", list, ycx_got(n, got, sizeof got));
}
