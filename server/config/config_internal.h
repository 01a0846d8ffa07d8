/* config_internal.h - libpamconfig's own table of [server] [rt] [dds] [log]
 * and [safety] enabled (config_own.c), which the listing of every section
 * (config_schema.c) reads. */
#ifndef CONFIG_INTERNAL_H
#define CONFIG_INTERNAL_H

#include <stddef.h>

#include "server_config.h"

/* how the value is kept in struct server_config */
enum own_store { ST_DOUBLE, ST_U32, ST_U64, ST_INT, ST_BOOL, ST_ENUM, ST_PATH };

struct own_key {
	const char *section;
	const char *key;
	enum own_store store;
	size_t offset;
	double min, max;    /* in the key's unit */
	double scale;       /* stored = value * scale (command_max_age: ms given, s kept) */
	const char *names;  /* ST_ENUM: "a|b|c", index = value */
	const char *unit;
	const char *meaning;
	const char *bounds; /* the bound's text when not [min, max] (NULL: that) */
};

const struct own_key *config_own_key(size_t i); /* NULL past the last */
const struct own_key *config_own_find(const char *section, const char *key);
enum pam_config_type config_own_type(const struct own_key *k);
/* "[100, 10000] Hz", "true|false", "sim|lockstep|rig", "path" */
void config_own_bound(const struct own_key *k, char *buf, size_t len);
/* the value of c as the file takes it */
void config_own_value(const struct server_config *c, const struct own_key *k, char *buf,
		      size_t len);
/* parse and check value; store it into c unless c is NULL */
int config_own_set(struct server_config *c, const struct own_key *k, const char *value,
		   char *msg, size_t len);

#endif
