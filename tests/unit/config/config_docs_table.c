/* config_docs_table.c - docs/server.md's table of pamhild's own keys, made
 * from libpamconfig's listing: `--print` writes it, `FILE` checks that the
 * block between the markers in FILE is exactly it (exit 1 and the block it
 * should be otherwise). The [plant], [safety] and [can] keys have their own
 * documents; their rows point there. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "server_config.h"

#define BEGIN "<!-- BEGIN config-table"
#define END "<!-- END config-table -->"

static bool own_section(const struct pam_config_key *k)
{
	return strcmp(k->section, "plant") && strcmp(k->section, "can") &&
	       (strcmp(k->section, "safety") || !strcmp(k->key, "enabled"));
}

/* s with '|' escaped for a table cell and '<' for HTML */
static void cell(FILE *out, const char *s)
{
	for (; *s; s++) {
		if (*s == '<') {
			fputs("&lt;", out);
			continue;
		}
		if (*s == '|')
			fputc('\\', out);
		fputc(*s, out);
	}
}

static void table(FILE *out)
{
	struct pam_config_key k;
	fputs("| section | key | bound | default | meaning |\n|---|---|---|---|---|\n", out);
	for (size_t i = 0; pam_config_key_at(i, &k) == 0; i++) {
		if (!own_section(&k))
			continue;
		fprintf(out, "| `[%s]` | `%s` | ", k.section, k.key);
		cell(out, k.bound);
		fputs(" | ", out);
		cell(out, k.default_text);
		fputs(" | ", out);
		cell(out, k.meaning);
		fputs(" |\n", out);
	}
}

static char *slurp(const char *path)
{
	FILE *f = fopen(path, "rb");
	if (f == NULL)
		return NULL;
	size_t cap = 1 << 16, len = 0;
	char *buf = malloc(cap + 1);
	size_t got;
	while (buf && (got = fread(buf + len, 1, cap - len, f)) > 0) {
		len += got;
		if (len == cap) {
			char *g = realloc(buf, 2 * cap + 1);
			if (g == NULL) {
				free(buf);
				buf = NULL;
				break;
			}
			buf = g;
			cap *= 2;
		}
	}
	fclose(f);
	if (buf)
		buf[len] = '\0';
	return buf;
}

int main(int argc, char **argv)
{
	if (argc == 2 && strcmp(argv[1], "--print") == 0) {
		table(stdout);
		return 0;
	}
	if (argc != 2) {
		fprintf(stderr, "usage: config_docs_table --print | FILE.md\n");
		return 2;
	}
	char *doc = slurp(argv[1]);
	if (doc == NULL) {
		fprintf(stderr, "config_docs_table: cannot read %s\n", argv[1]);
		return 2;
	}
	char *b = strstr(doc, BEGIN), *e = b ? strstr(b, END) : NULL;
	char *nl = b ? strchr(b, '\n') : NULL;
	if (b == NULL || e == NULL || nl == NULL || nl > e) {
		fprintf(stderr, "config_docs_table: %s has no '%s ... -->' ... '%s' block\n", argv[1],
			BEGIN, END);
		free(doc);
		return 1;
	}
	char *want = NULL;
	size_t want_len = 0;
	FILE *m = open_memstream(&want, &want_len);
	if (m == NULL)
		return 2;
	table(m);
	fclose(m);
	const size_t have_len = (size_t)(e - (nl + 1));
	const bool same = have_len == want_len && memcmp(nl + 1, want, want_len) == 0;
	if (!same)
		fprintf(stderr, "config_docs_table: %s's configuration table is not libpamconfig's; "
			"it should be (config_docs_table --print):\n%s", argv[1], want);
	else
		printf("config_docs_table: %s holds the listing's %s\n", argv[1], "table");
	free(want);
	free(doc);
	return same ? 0 : 1;
}
