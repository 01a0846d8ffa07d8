/* config.h - pamhild's configuration: one INI file (parsed by libinih) and
 * command-line flags that override it, built into a struct server_config.
 * Every value is checked by libpamconfig (server/config: the schema of every
 * section); an error names the file and line (or the flag), the key and its
 * bound.
 */
#ifndef CONFIG_H
#define CONFIG_H

#include <stdio.h>

#include "server_config.h"

#define CONFIG_MAX_ENTRIES 256

struct config_entry {
	char section[32];
	char key[64];
	char value[160];
	char origin[96];      /* "pamhild.ini:12" or "--rate" */
};

struct config_builder {
	struct config_entry e[CONFIG_MAX_ENTRIES];
	unsigned n;
};

void config_builder_init(struct config_builder *b);
/* Read an INI file into the builder. 0, or -1 with msg. */
int config_builder_read_file(struct config_builder *b, const char *path, char *msg, size_t len);
/* Add one value from the command line (section.key=value or a named flag). */
int config_builder_add(struct config_builder *b, const char *section, const char *key,
		       const char *value, const char *origin, char *msg, size_t len);
/* Add one --set argument, SECTION.KEY=VALUE. 0, or -1 with msg. */
int config_builder_add_set(struct config_builder *b, const char *arg, char *msg, size_t len);
/* Defaults, then every entry in order, then cross-checks. 0, or -1 with msg
 * and *cfg untouched. */
int config_build(const struct config_builder *b, struct server_config *cfg, char *msg, size_t len);
/* Every key of every section with its bound, default and meaning (libpamconfig's listing). */
void config_describe(FILE *out);
/* The effective configuration as an INI file. */
void config_print(const struct server_config *cfg, FILE *out);
const char *config_mode_name(enum hil_mode m);

#endif /* CONFIG_H */
