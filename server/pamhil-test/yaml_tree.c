/* yaml_tree.c - a YAML document as a tree with positions, built from
 * libfyaml's parser events (see yaml_tree.h). libfyaml's diagnostics are
 * collected, never printed: the first error becomes the one-line message. */
#include <libfyaml.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pamhil_text.h"
#include "yaml_tree.h"

struct builder {
	struct fy_parser *fyp;
	struct fy_diag *diag;
	const char *name;
	const char *text; /* the input, for single_quoted() */
	size_t len;
	char *err;
	size_t errlen;
	bool failed;
};

void ytree_one_line(char *msg)
{
	for (unsigned char *p = (unsigned char *)msg; *p; p++)
		if (*p < 0x20 || *p == 0x7f)
			*p = '?';
}

bool ytree_is_null(const struct ynode *n)
{
	if (n == NULL)
		return true;
	if (n->kind != YNODE_SCALAR || !n->plain)
		return false;
	return n->len == 0 || strcmp(n->text, "~") == 0 || strcmp(n->text, "null") == 0 ||
	       strcmp(n->text, "Null") == 0 || strcmp(n->text, "NULL") == 0;
}

void ytree_free(struct ynode *n)
{
	if (n == NULL)
		return;
	for (size_t i = 0; i < n->n; i++) {
		if (n->key)
			ytree_free(n->key[i]);
		ytree_free(n->item[i]);
	}
	free(n->key);
	free(n->item);
	free(n->text);
	free(n);
}

/* libfyaml's own text output goes nowhere: its errors are collected */
static void discard_output(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
	(void)diag;
	(void)user;
	(void)buf;
	(void)len;
}

__attribute__((format(printf, 4, 5))) static int fail_at(struct builder *b, int line, int column,
							   const char *fmt, ...)
{
	if (b->failed)
		return -1;
	b->failed = true;
	if (b->errlen == 0)
		return -1;
	int k = snprintf(b->err, b->errlen, "%s:%d:%d: yaml: ", b->name, line, column);
	if (k >= 0 && (size_t)k < b->errlen) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(b->err + k, b->errlen - (size_t)k, fmt, ap);
		va_end(ap);
	}
	ytree_one_line(b->err);
	return -1;
}

/* The parser stopped: its first collected error, or a generic one. */
static int parser_error(struct builder *b)
{
	void *it = NULL;
	struct fy_diag_error *e, *first = NULL;
	while ((e = fy_diag_errors_iterate(b->diag, &it)) != NULL)
		if (first == NULL || (first->type < FYET_ERROR && e->type >= FYET_ERROR))
			first = e;
	if (first == NULL)
		return fail_at(b, 1, 1, "cannot parse the file");
	return fail_at(b, first->line > 0 ? first->line : 1, first->column > 0 ? first->column : 1,
		       "%s", first->msg ? first->msg : "syntax error");
}

static struct fy_event *next_event(struct builder *b)
{
	struct fy_event *ev = fy_parser_parse(b->fyp);
	if (ev == NULL)
		parser_error(b);
	return ev;
}

static int append(struct ynode *n, size_t *cap, struct ynode *key, struct ynode *item)
{
	if (n->n == *cap) {
		size_t c = *cap ? 2 * *cap : 4;
		struct ynode **items = realloc(n->item, c * sizeof *items);
		if (items == NULL)
			return -1;
		n->item = items;
		if (n->kind == YNODE_MAP) {
			struct ynode **keys = realloc(n->key, c * sizeof *keys);
			if (keys == NULL)
				return -1;
			n->key = keys;
		}
		*cap = c;
	}
	if (n->kind == YNODE_MAP)
		n->key[n->n] = key;
	n->item[n->n++] = item;
	return 0;
}

static int build(struct builder *b, struct fy_event *ev, int depth, int line, int column,
		 struct ynode **out);

/* The items (or key/value pairs) up to the collection's end event. */
static int build_children(struct builder *b, struct ynode *n, int depth)
{
	const enum fy_event_type end = n->kind == YNODE_MAP ? FYET_MAPPING_END : FYET_SEQUENCE_END;
	size_t cap = 0;
	for (;;) {
		struct fy_event *ev = next_event(b);
		if (ev == NULL)
			return -1;
		if (ev->type == end) {
			fy_parser_event_free(b->fyp, ev);
			return 0;
		}
		struct ynode *key = NULL, *item = NULL;
		if (n->kind == YNODE_MAP) {
			if (build(b, ev, depth + 1, n->line, n->column, &key) != 0)
				return -1;
			ev = next_event(b);
			if (ev == NULL) {
				ytree_free(key);
				return -1;
			}
		}
		/* an empty value has no mark: it stands where its key does */
		if (build(b, ev, depth + 1, key ? key->line : n->line, key ? key->column : n->column,
			  &item) != 0) {
			ytree_free(key);
			return -1;
		}
		if (append(n, &cap, key, item) != 0) {
			ytree_free(key);
			ytree_free(item);
			return fail_at(b, n->line, n->column, "out of memory");
		}
	}
}

/* A single-quoted scalar with a '' escape, unescaped here: libfyaml 0.7.12's
 * fy_token_get_text() leaks a buffer on it (found by fuzz_case). 1: not
 * such a scalar (libfyaml's text will do), 0: done, -1: refused. */
static int single_quoted(struct builder *b, struct fy_token *tok, struct ynode *n)
{
	const struct fy_mark *s = fy_token_start_mark(tok), *e = fy_token_end_mark(tok);
	if (s == NULL || e == NULL || e->input_pos < s->input_pos || e->input_pos > b->len)
		return 1;
	const char *raw = b->text + s->input_pos;
	const size_t rlen = e->input_pos - s->input_pos;
	if (memmem(raw, rlen, "''", 2) == NULL)
		return 1;
	if (memchr(raw, '\n', rlen) || memchr(raw, '\r', rlen))
		return fail_at(b, n->line, n->column,
			       "a '' inside single quotes over several lines: write the string on one line or in double quotes");
	n->text = malloc(rlen + 1);
	if (n->text == NULL)
		return fail_at(b, n->line, n->column, "out of memory");
	size_t k = 0;
	for (size_t i = 0; i < rlen; i++) {
		n->text[k++] = raw[i];
		if (raw[i] == '\'' && i + 1 < rlen && raw[i + 1] == '\'')
			i++;
	}
	n->text[k] = '\0';
	n->len = k;
	return 0;
}

static int scalar_text(struct builder *b, struct fy_event *ev, struct ynode *n)
{
	const enum fy_scalar_style style = fy_token_scalar_style(ev->scalar.value);
	n->plain = style == FYSS_PLAIN;
	/* libfyaml marks a quoted scalar's first character inside the quotes:
	 * point at the opening quote, where the value is written */
	if ((style == FYSS_SINGLE_QUOTED || style == FYSS_DOUBLE_QUOTED) && n->column > 1)
		n->column--;
	if (style == FYSS_SINGLE_QUOTED) {
		const int rc = single_quoted(b, ev->scalar.value, n);
		if (rc <= 0)
			return rc;
	}
	size_t len = 0;
	const char *t = fy_token_get_text(ev->scalar.value, &len);
	n->text = malloc(len + 1);
	if (n->text == NULL)
		return fail_at(b, n->line, n->column, "out of memory");
	if (len)
		memcpy(n->text, t, len);
	n->text[len] = '\0';
	n->len = len;
	return 0;
}

/* One node from its first event (which it frees), and everything inside. */
static int build(struct builder *b, struct fy_event *ev, int depth, int line, int column,
		 struct ynode **out)
{
	*out = NULL;
	const struct fy_mark *m = fy_event_start_mark(ev);
	if (m != NULL) {
		line = m->line + 1;
		column = m->column + 1;
	}
	int rc = 0;
	enum ynode_kind kind = YNODE_SCALAR;
	switch (ev->type) {
	case FYET_SCALAR:
		break;
	case FYET_SEQUENCE_START:
		kind = YNODE_SEQ;
		break;
	case FYET_MAPPING_START:
		kind = YNODE_MAP;
		break;
	case FYET_ALIAS:
		rc = fail_at(b, line, column, "aliases (*name) are not supported");
		break;
	default:
		rc = fail_at(b, line, column, "unexpected %s", fy_event_type_get_text(ev->type));
		break;
	}
	if (rc == 0 && fy_event_get_anchor_token(ev) != NULL)
		rc = fail_at(b, line, column, "anchors (&name) are not supported");
	if (rc == 0 && fy_event_get_tag_token(ev) != NULL)
		rc = fail_at(b, line, column, "tags (!name) are not supported");
	if (rc == 0 && depth > YTREE_DEPTH_MAX)
		rc = fail_at(b, line, column, "nested deeper than %d levels", YTREE_DEPTH_MAX);
	struct ynode *n = NULL;
	if (rc == 0) {
		n = calloc(1, sizeof *n);
		if (n == NULL)
			rc = fail_at(b, line, column, "out of memory");
	}
	if (rc == 0) {
		n->kind = kind;
		n->line = line;
		n->column = column;
		if (kind == YNODE_SCALAR)
			rc = scalar_text(b, ev, n);
	}
	fy_parser_event_free(b->fyp, ev);
	if (rc == 0 && kind != YNODE_SCALAR)
		rc = build_children(b, n, depth);
	if (rc != 0) {
		ytree_free(n);
		return -1;
	}
	*out = n;
	return 0;
}

/* The length of the UTF-8 sequence at p (of n bytes) of one character YAML
 * allows (no overlong form, surrogate or control character but tab, LF,
 * CR); 0 if there is none. */
static size_t utf8_char(const unsigned char *p, size_t n)
{
	const unsigned c = p[0];
	if (c < 0x80)
		return (c >= 0x20 && c != 0x7f) || c == '\t' || c == '\n' || c == '\r';
	uint32_t cp = 0;
	size_t len = pamhil_utf8_seq_len(p, n, &cp);
	if (len == 0 || (cp >= 0x80 && cp <= 0x9f && cp != 0x85))
		return 0;
	return len;
}

/* The text is UTF-8 without control characters, checked before libfyaml
 * sees it: libfyaml 0.7.12 loops for ever on invalid UTF-8 in a directive
 * line ("%d \xff"), found by fuzz_case. */
static int check_text(struct builder *b, const char *text, size_t len)
{
	const unsigned char *p = (const unsigned char *)text;
	int line = 1, column = 1;
	for (size_t i = 0; i < len;) {
		const size_t k = utf8_char(p + i, len - i);
		if (k == 0)
			return fail_at(b, line, column, p[i] < 0x80 ? "a control character (0x%02x)"
								   : "not UTF-8 text (byte 0x%02x)",
				       p[i]);
		if (p[i] == '\n') {
			line++;
			column = 1;
		} else {
			column++;
		}
		i += k;
	}
	return 0;
}

/* STREAM_START, then at most one DOCUMENT_START root DOCUMENT_END, then STREAM_END. */
static int build_stream(struct builder *b, struct ynode **root)
{
	struct fy_event *ev = next_event(b);
	if (ev == NULL)
		return -1;
	fy_parser_event_free(b->fyp, ev); /* STREAM_START */
	if ((ev = next_event(b)) == NULL)
		return -1;
	if (ev->type == FYET_STREAM_END) {
		fy_parser_event_free(b->fyp, ev);
		return 0;
	}
	fy_parser_event_free(b->fyp, ev); /* DOCUMENT_START */
	if ((ev = next_event(b)) == NULL || build(b, ev, 0, 1, 1, root) != 0)
		return -1;
	if ((ev = next_event(b)) == NULL)
		return -1;
	fy_parser_event_free(b->fyp, ev); /* DOCUMENT_END */
	if ((ev = next_event(b)) == NULL)
		return -1;
	if (ev->type != FYET_STREAM_END) {
		const struct fy_mark *m = fy_event_start_mark(ev);
		fail_at(b, m ? m->line + 1 : 1, m ? m->column + 1 : 1,
			"a second document (one case per file)");
		fy_parser_event_free(b->fyp, ev);
		return -1;
	}
	fy_parser_event_free(b->fyp, ev);
	return 0;
}

int ytree_parse(const char *name, const char *text, size_t len, struct ynode **root, char *err,
		size_t errlen)
{
	struct builder b = {.name = name, .text = text, .len = len, .err = err, .errlen = errlen};
	*root = NULL;
	if (errlen > 0)
		err[0] = '\0';
	if (check_text(&b, text, len) != 0)
		return -1;

	struct fy_diag_cfg dcfg;
	fy_diag_cfg_default(&dcfg);
	dcfg.fp = NULL;
	dcfg.output_fn = discard_output;
	dcfg.colorize = false;
	b.diag = fy_diag_create(&dcfg);
	if (b.diag == NULL)
		return fail_at(&b, 1, 1, "out of memory");
	fy_diag_set_collect_errors(b.diag, true);

	const struct fy_parse_cfg pcfg = {
		.flags = FYPCF_QUIET | FYPCF_DEFAULT_VERSION_1_2 | FYPCF_JSON_NONE,
		.diag = b.diag,
	};
	b.fyp = fy_parser_create(&pcfg);
	int rc = -1;
	if (b.fyp == NULL)
		fail_at(&b, 1, 1, "out of memory");
	else if (fy_parser_set_string(b.fyp, text, len) != 0)
		parser_error(&b);
	else
		rc = build_stream(&b, root);
	if (rc != 0) {
		ytree_free(*root);
		*root = NULL;
	}
	if (b.fyp)
		fy_parser_destroy(b.fyp);
	fy_diag_destroy(b.diag);
	return rc;
}
