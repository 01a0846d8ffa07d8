/* config_schema.c - the one listing of every section's keys, their lookup,
 * and a value checked or applied for any key (server_config.h): the own
 * sections through config_own.c, [plant] [safety] [can] through the tables
 * and setters beside their libraries, so that a value means the same to
 * pamhild and to every other reader of the schema. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config_internal.h"

const char *pam_config_sections(void)
{
	return "server rt dds log plant safety can";
}

static size_t n_own(void)
{
	size_t n = 0;
	while (config_own_key(n) != NULL)
		n++;
	return n;
}

static const struct server_config *defaults(void)
{
	static struct server_config d;
	static bool made;
	if (!made) {
		pam_config_defaults(&d);
		made = true;
	}
	return &d;
}

static void from_own(const struct own_key *k, struct pam_config_key *out)
{
	out->section = k->section;
	snprintf(out->key, sizeof out->key, "%s", k->key);
	out->type = config_own_type(k);
	out->min = k->min;
	out->max = k->max;
	snprintf(out->names, sizeof out->names, "%s", k->names ? k->names : "");
	out->unit = k->unit;
	out->meaning = k->meaning;
	config_own_bound(k, out->bound, sizeof out->bound);
	config_own_value(defaults(), k, out->default_text, sizeof out->default_text);
}

static void from_plant(const struct pam_param_key *p, struct pam_config_key *out)
{
	out->section = "plant";
	snprintf(out->key, sizeof out->key, "%s", p->name);
	out->alias = p->alias;
	out->type = p->numeric ? PAM_CONFIG_NUMBER : PAM_CONFIG_ENUM;
	out->min = p->lo;
	out->max = p->hi;
	out->min_open = p->lo_open;
	out->max_open = p->hi_open;
	snprintf(out->names, sizeof out->names, "%s", p->choices ? p->choices : "");
	out->unit = p->unit;
	out->meaning = p->meaning;
	snprintf(out->bound, sizeof out->bound, "%s", p->bound);
	snprintf(out->default_text, sizeof out->default_text, "%s", p->value);
}

static void from_safety(const struct pam_safety_key_info *s, struct pam_config_key *out)
{
	out->section = "safety";
	snprintf(out->key, sizeof out->key, "%s", s->key);
	out->type = s->boolean ? PAM_CONFIG_BOOL
		  : s->number ? (s->integer ? PAM_CONFIG_INTEGER : PAM_CONFIG_NUMBER)
			      : PAM_CONFIG_STRING;
	out->min = s->number ? s->min : 0;
	out->max = s->number ? s->max : 0;
	out->min_open = s->min_open;
	out->max_open = s->max_open;
	out->unit = s->unit;
	out->meaning = s->meaning;
	snprintf(out->bound, sizeof out->bound, "%s", s->bound);
	snprintf(out->default_text, sizeof out->default_text, "%s", s->value);
}

static void from_can(const struct pam_can_key_info *k, struct pam_config_key *out)
{
	static const enum pam_config_type types[] = {
		[PAM_CAN_KEY_STRING] = PAM_CONFIG_STRING, [PAM_CAN_KEY_UINT] = PAM_CONFIG_INTEGER,
		[PAM_CAN_KEY_INT] = PAM_CONFIG_INTEGER, [PAM_CAN_KEY_DOUBLE] = PAM_CONFIG_NUMBER,
		[PAM_CAN_KEY_BOOL] = PAM_CONFIG_BOOL, [PAM_CAN_KEY_ENUM] = PAM_CONFIG_ENUM,
	};
	out->section = "can";
	snprintf(out->key, sizeof out->key, "%s", k->key);
	out->type = types[k->type];
	out->min = k->lo;
	out->max = k->hi;
	if (k->type == PAM_CAN_KEY_ENUM)
		snprintf(out->names, sizeof out->names, "%s", k->names);
	out->unit = k->unit;
	out->meaning = k->meaning;
	snprintf(out->bound, sizeof out->bound, "%s", k->bound);
	snprintf(out->default_text, sizeof out->default_text, "%s", k->value);
}

int pam_config_key_at(size_t i, struct pam_config_key *out)
{
	const struct server_config *d = defaults();
	memset(out, 0, sizeof *out);
	if (i < n_own()) {
		from_own(config_own_key(i), out);
		return 0;
	}
	i -= n_own();
	struct pam_param_key p;
	size_t n = 0;
	while (pam_params_key(n, &d->params, &p)) {
		if (n == i) {
			from_plant(&p, out);
			return 0;
		}
		n++;
	}
	i -= n;
	struct pam_safety_key_info s;
	for (n = 0; pam_safety_config_key_info((unsigned)n, &d->safety, &s); n++)
		if (n == i) {
			from_safety(&s, out);
			return 0;
		}
	i -= n;
	struct pam_can_key_info c;
	if (pam_can_config_key_info(i, &d->can, &c)) {
		from_can(&c, out);
		return 0;
	}
	return -1;
}

static bool section_known(const char *section)
{
	const char *all = pam_config_sections();
	size_t n = strlen(section);
	for (const char *p = all; *p;) {
		size_t w = strcspn(p, " ");
		if (w == n && strncmp(p, section, n) == 0)
			return true;
		p += w;
		p += *p == ' ';
	}
	return false;
}

int pam_config_find(const char *section, const char *key, struct pam_config_key *out,
		    char *msg, size_t len)
{
	if (!section_known(section)) {
		snprintf(msg, len, "unknown section [%s] (sections: %s)", section, pam_config_sections());
		return -1;
	}
	for (size_t i = 0; pam_config_key_at(i, out) == 0; i++)
		if (strcmp(out->section, section) == 0 &&
		    (strcmp(out->key, key) == 0 || (out->alias && strcmp(out->alias, key) == 0)))
			return 0;
	snprintf(msg, len, "[%s] unknown key '%s' (pamhild --describe-config lists them)", section, key);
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
