/* config_value.c - one value of pamhild's configuration checked and applied
 * (server_config.h): the own sections' parsers here, [plant] [safety] [can]
 * through their libraries' setters, so that a value means the same to
 * pamhild and to every other reader of the schema. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config_internal.h"

enum pam_config_type config_own_type(const struct own_key *k)
{
	switch (k->store) {
	case ST_DOUBLE: return PAM_CONFIG_NUMBER;
	case ST_U32:
	case ST_U64:
	case ST_INT: return PAM_CONFIG_INTEGER;
	case ST_BOOL: return PAM_CONFIG_BOOL;
	case ST_ENUM: return PAM_CONFIG_ENUM;
	case ST_PATH: return PAM_CONFIG_PATH;
	}
	return PAM_CONFIG_STRING;
}

void config_own_bound(const struct own_key *k, char *buf, size_t len)
{
	if (k->bounds != NULL)
		snprintf(buf, len, "%s", k->bounds);
	else if (k->store == ST_DOUBLE || k->store == ST_U32 || k->store == ST_INT)
		snprintf(buf, len, "[%g, %g]%s%s", k->min, k->max, k->unit[0] ? " " : "", k->unit);
	else if (k->store == ST_BOOL)
		snprintf(buf, len, "true|false");
	else if (k->store == ST_ENUM)
		snprintf(buf, len, "%s", k->names);
	else
		snprintf(buf, len, "path");
}

/* the idx-th name of "a|b|c" */
static void enum_name(const char *names, int idx, char *buf, size_t len)
{
	const char *p = names;
	for (int j = 0; j < idx && p; j++) {
		p = strchr(p, '|');
		p = p ? p + 1 : NULL;
	}
	size_t n = p ? strcspn(p, "|") : 0;
	snprintf(buf, len, "%.*s", (int)n, p ? p : "");
}

void config_own_value(const struct server_config *c, const struct own_key *k, char *buf,
		      size_t len)
{
	const char *base = (const char *)c + k->offset;
	switch (k->store) {
	case ST_DOUBLE: snprintf(buf, len, "%g", *(const double *)base / k->scale); break;
	case ST_U32: snprintf(buf, len, "%u", *(const uint32_t *)base); break;
	case ST_U64: snprintf(buf, len, "%llu", (unsigned long long)*(const uint64_t *)base); break;
	case ST_INT: snprintf(buf, len, "%d", *(const int *)base); break;
	case ST_BOOL: snprintf(buf, len, "%s", *(const bool *)base ? "true" : "false"); break;
	case ST_ENUM: enum_name(k->names, *(const int *)base, buf, len); break;
	case ST_PATH: snprintf(buf, len, "'%.40s'", base); break;
	}
}

static int enum_index(const char *list, const char *v)
{
	size_t vl = strlen(v);
	int idx = 0;
	for (const char *p = list; *p;) {
		const char *bar = strchr(p, '|');
		size_t n = bar ? (size_t)(bar - p) : strlen(p);
		if (n == vl && strncmp(p, v, n) == 0)
			return idx;
		idx++;
		if (bar == NULL)
			break;
		p = bar + 1;
	}
	return -1;
}

static int parse_double(const char *s, double *out)
{
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (end == s || *end != '\0' || errno == ERANGE || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

/* a decimal integer in [0, 2^63): a double would round beyond 2^53 */
static int parse_u64(const char *s, uint64_t *out)
{
	char *end;
	errno = 0;
	if (s[0] == '-' || s[0] == '+' || s[0] == '\0')
		return -1;
	unsigned long long v = strtoull(s, &end, 10);
	if (*end != '\0' || errno == ERANGE || v > 9223372036854775807ull)
		return -1;
	*out = v;
	return 0;
}

static int parse_bool(const char *s, bool *out)
{
	if (!strcmp(s, "true") || !strcmp(s, "yes") || !strcmp(s, "on") || !strcmp(s, "1"))
		*out = true;
	else if (!strcmp(s, "false") || !strcmp(s, "no") || !strcmp(s, "off") || !strcmp(s, "0"))
		*out = false;
	else
		return -1;
	return 0;
}

/* ST_DOUBLE, ST_U32, ST_INT: a number within the key's bounds */
static int set_number(char *base, const struct own_key *k, const char *value, char *msg,
		      size_t len)
{
	double v;
	if (parse_double(value, &v) != 0) {
		snprintf(msg, len, "[%s] %s = '%s': not a number", k->section, k->key, value);
		return -1;
	}
	if (v < k->min || v > k->max || (k->store != ST_DOUBLE && v != floor(v))) {
		char bound[96];
		config_own_bound(k, bound, sizeof bound);
		/* a number's bound has its unit already */
		snprintf(msg, len, "[%s] %s = %s: must be %s in %s", k->section, k->key, value,
			 k->store == ST_DOUBLE ? "a number" : "an integer", bound);
		return -1;
	}
	if (base == NULL)
		return 0;
	if (k->store == ST_DOUBLE)
		*(double *)base = v * k->scale;
	else if (k->store == ST_U32)
		*(uint32_t *)base = (uint32_t)v;
	else
		*(int *)base = (int)v;
	return 0;
}

int config_own_set(struct server_config *c, const struct own_key *k, const char *value,
		   char *msg, size_t len)
{
	char *base = c ? (char *)c + k->offset : NULL;
	switch (k->store) {
	case ST_DOUBLE:
	case ST_U32:
	case ST_INT:
		return set_number(base, k, value, msg, len);
	case ST_U64: {
		uint64_t u;
		if (parse_u64(value, &u) != 0) {
			snprintf(msg, len, "[%s] %s = '%s': must be an integer in %s", k->section,
				 k->key, value, k->bounds);
			return -1;
		}
		if (base)
			*(uint64_t *)base = u;
		return 0;
	}
	case ST_BOOL: {
		bool b;
		if (parse_bool(value, &b) != 0) {
			snprintf(msg, len, "[%s] %s = '%s': must be true or false", k->section, k->key,
				 value);
			return -1;
		}
		if (base)
			*(bool *)base = b;
		return 0;
	}
	case ST_ENUM: {
		int idx = enum_index(k->names, value);
		if (idx < 0) {
			snprintf(msg, len, "[%s] %s = '%s': must be one of %s", k->section, k->key,
				 value, k->names);
			return -1;
		}
		if (base)
			*(int *)base = idx; /* every ST_ENUM field is an int-sized enum */
		return 0;
	}
	case ST_PATH:
		if (strlen(value) >= PATH_MAX) {
			snprintf(msg, len, "[%s] %s: path longer than %d", k->section, k->key,
				 PATH_MAX - 1);
			return -1;
		}
		if (base)
			strcpy(base, value);
		return 0;
	}
	return -1;
}

int pam_config_apply(struct server_config *c, const char *section, const char *key,
		     const char *value, char *msg, size_t len)
{
	if (strcmp(section, "plant") == 0) {
		struct pam_error err;
		if (pam_params_set(&c->params, key, value, &err) != PAM_OK) {
			snprintf(msg, len, "[plant] %s", err.msg);
			return -1;
		}
		return 0;
	}
	if (strcmp(section, "safety") == 0 && strcmp(key, "enabled") != 0) {
		char m[200];
		if (pam_safety_config_set(&c->safety, key, value, m, sizeof m) != 0) {
			snprintf(msg, len, "[safety] %s", m);
			return -1;
		}
		return 0;
	}
	if (strcmp(section, "can") == 0)
		return pam_can_config_set(&c->can, key, value, msg, len); /* "[can] ..." */
	const struct own_key *k = config_own_find(section, key);
	if (k == NULL) {
		struct pam_config_key any;
		pam_config_find(section, key, &any, msg, len); /* names the section or the key */
		return -1;
	}
	return config_own_set(c, k, value, msg, len);
}

int pam_config_check(const char *section, const char *key, const char *value, char *msg,
		     size_t len)
{
	static struct server_config scratch; /* big: off the stack */
	pam_config_defaults(&scratch);
	return pam_config_apply(&scratch, section, key, value, msg, len);
}

int pam_config_check_number(const char *section, const char *key, double value, char *msg,
			    size_t len)
{
	char text[40];
	if (value == floor(value) && fabs(value) < 9007199254740992.0) {
		snprintf(text, sizeof text, "%.0f", value); /* integer keys take no exponent */
	} else {
		/* the shortest text that reads back to value */
		for (int digits = 6; digits <= 17; digits++) {
			snprintf(text, sizeof text, "%.*g", digits, value);
			if (strtod(text, NULL) == value)
				break;
		}
	}
	return pam_config_check(section, key, text, msg, len);
}
