/* yaml_tree.h - one YAML document as a small tree of scalars, sequences and
 * mappings, each node with the 1-based line and column it starts at (for
 * the case file's messages). libfyaml 0.7 gives marks only on its parser's
 * events, not on document nodes, so the tree is built from the events.
 *
 * Refused, with a message: text that is not UTF-8 or holds a control
 * character but tab, LF and CR, a syntax error (libfyaml's, on one line), more
 * than one document, anchors, aliases and tags (a case file needs none, and
 * aliases are how a small file grows into a huge tree), nesting deeper than
 * YTREE_DEPTH_MAX. Duplicate keys are left to the caller (it knows which
 * map means what). */
#ifndef PAMHIL_TEST_YAML_TREE_H
#define PAMHIL_TEST_YAML_TREE_H

#include <stdbool.h>
#include <stddef.h>

#define YTREE_DEPTH_MAX 24

enum ynode_kind { YNODE_SCALAR, YNODE_SEQ, YNODE_MAP };

struct ynode {
	enum ynode_kind kind;
	int line, column;     /* 1-based; an empty value has its key's */
	/* YNODE_SCALAR: the text after escapes, NUL-terminated (it may hold
	 * NULs of its own: len counts them) */
	char *text;
	size_t len;
	bool plain;           /* unquoted (only a plain scalar is a number, a boolean or null) */
	/* YNODE_SEQ: item[i]; YNODE_MAP: key[i] -> item[i] */
	size_t n;
	struct ynode **key;
	struct ynode **item;
};

/* The document in text[0, len) ("name" stands for the file in messages).
 * 0 and *root (NULL for a stream with no document), or -1 with
 * "NAME:LINE:COLUMN: yaml: what" in err. */
int ytree_parse(const char *name, const char *text, size_t len, struct ynode **root, char *err,
		size_t errlen);
void ytree_free(struct ynode *n);

/* A plain empty, "~" or "null" scalar (or no node at all). */
bool ytree_is_null(const struct ynode *n);

/* Every control character of msg (a newline of a file name or a scalar)
 * replaced by '?', so that a message stays one line. */
void ytree_one_line(char *msg);

#endif
