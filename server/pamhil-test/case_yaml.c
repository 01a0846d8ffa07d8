/* case_yaml.c - a case file (docs/testing.md, "A case file") read into a
 * struct test_case: every key with its type, bound and default (the
 * profiles, faults, sweep and expectations in the case_yaml_*.c beside it);
 * then the sweep expanded (case_sweep.c). The first error is the message,
 * one line "FILE:LINE:COLUMN: KEY: what was expected". The server: keys and
 * values are pamhild's and are checked by libpamconfig (server/config, the
 * schema pamhild itself reads) at the YAML's position; they stay text, as
 * pamhild's INI takes them. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_file.h"
#include "case_sweep.h"
#include "case_yaml.h"
#include "pamhil_limits.h"
#include "server_config.h"

#define CASE_FILE_BYTES_MAX (16u << 20)

/* the [server] keys the case sets itself (server.mode, server.rate, seed,
 * duration, server.initial, the profiles; the runner sets rig_id) */
static const char *const server_keys_own[] = {"mode", "rate_hz", "rig_id", "duration_s", "stimulus", "seed",
					      "initial_x_m", "initial_pressure_MPa_gauge", NULL};

static bool in_list(const char *const *list, const char *s)
{
	for (size_t i = 0; list[i] != NULL; i++)
		if (strcmp(list[i], s) == 0)
			return true;
	return false;
}

/* "a, b, c": the [server] keys a case may set under server.config */
static void server_keys_text(char *buf, size_t len)
{
	struct pam_config_key k;
	size_t used = 0;
	buf[0] = '\0';
	for (size_t i = 0; pam_config_key_at(i, &k) == 0; i++) {
		if (strcmp(k.section, "server") || in_list(server_keys_own, k.key))
			continue;
		int n = snprintf(buf + used, len - used, "%s%s", used ? ", " : "", k.key);
		if (n < 0 || (size_t)n >= len - used)
			break;
		used += (size_t)n;
	}
}

/* One [section] key's bound as a ybound (a number's). */
static struct ybound key_bound(const char *section, const char *key)
{
	struct pam_config_key k;
	char msg[160];
	if (pam_config_find(section, key, &k, msg, sizeof msg) != 0)
		return any_number;
	return (struct ybound){k.min, k.max, k.min_open, k.max_open, k.unit};
}

/* ---- top level ---- */

static void file_stem(const char *file, char *buf, size_t len)
{
	const char *base = strrchr(file, '/');
	base = base ? base + 1 : file;
	const char *dot = strrchr(base, '.');
	size_t n = dot && dot != base ? (size_t)(dot - base) : strlen(base);
	if (n >= len)
		n = len - 1;
	memcpy(buf, base, n);
	buf[n] = '\0';
}

static int parse_name(struct parse *p, const struct ynode *root, const char *key, char **out)
{
	const struct ynode *v = yget(root, key);
	if (v)
		return yname(&p->x, v, key, out);
	char stem[256];
	file_stem(p->c->file, stem, sizeof stem);
	if (!yname_valid(stem, strlen(stem)))
		return ycx_fail(&p->x, root, key,
				"required: the file's stem '%.40s' is not a name of [A-Za-z0-9._-], 1 to %d characters",
				stem, YNAME_MAX);
	*out = strdup(stem);
	return *out ? 0 : ycx_fail(&p->x, root, key, "out of memory");
}

static int parse_times(struct parse *p, const struct ynode *root)
{
	struct test_case *c = p->c;
	const struct ybound duration = {0, 3600, true, false, "s"};
	const struct ybound timeout = {0, 86400, true, false, "s"};
	const struct ynode *seed = yget(root, "seed");
	if (seed && yuint(&p->x, seed, "seed", 0, INT64_MAX, &c->seed) != 0)
		return -1;
	if (ynum_req(&p->x, root, "", "duration", &duration, &c->duration_s) != 0)
		return -1;
	c->timeout_s = fmax(60.0, 20.0 * c->duration_s);
	return ynum_opt(&p->x, root, "", "timeout", &timeout, &c->timeout_s);
}

/* ---- server ---- */

/* A value of pamhild's INI: a scalar on one line that the INI reads back
 * the same (no ';' comment, no blank at either end). */
static int ini_value(struct parse *p, const struct ynode *v, const char *key, char **out)
{
	char got[GOT];
	bool ok = !ytree_is_null(v) && v->kind == YNODE_SCALAR && v->len > 0 &&
		  strlen(v->text) == v->len && v->text[0] != ' ' && v->text[v->len - 1] != ' ';
	for (size_t i = 0; ok && i < v->len; i++) {
		const unsigned char ch = (unsigned char)v->text[i];
		ok = ch >= 0x20 && ch != 0x7f && ch != ';';
	}
	if (!ok)
		return ycx_fail(&p->x, v, key,
				"a number or a word on one line, without ';' or blanks at the ends, got %s",
				ycx_got(v, got, sizeof got));
	*out = strdup(v->text);
	return *out ? 0 : ycx_fail(&p->x, v, key, "out of memory");
}

/* A section's keys: each a key of the schema's section, none of own (the keys
 * the case sets itself), each value checked and applied to cfg in order, as
 * pamhild applies its INI. */
struct kv_rule {
	const char *section;    /* pamhild's: "plant", "safety", "server" */
	const char *const *own; /* NULL or NULL-terminated */
};

static int unknown_key(struct parse *p, const struct ynode *k, const char *key,
		       const struct kv_rule *rule)
{
	char list[400];
	if (!strcmp(rule->section, "plant"))
		return ycx_fail(&p->x, k, key, "unknown key (`pamsim params` lists the names)");
	if (!strcmp(rule->section, "safety"))
		return ycx_fail(&p->x, k, key,
				"unknown key (`pamhild --describe-config` lists the [safety] keys)");
	server_keys_text(list, sizeof list);
	return ycx_fail(&p->x, k, key, "unknown key (%s)", list);
}

static int parse_kv(struct parse *p, const struct ynode *map, const char *where,
		    const struct kv_rule *rule, struct server_config *cfg, struct case_kv **out,
		    size_t *n)
{
	char key[YKEY_MAX], msg[400];
	struct pam_config_key info;
	if (ymap(&p->x, map, where, NULL) != 0)
		return -1;
	if (ytree_is_null(map) || map->n == 0)
		return 0;
	*out = calloc(map->n, sizeof **out);
	if (*out == NULL)
		return ycx_fail(&p->x, map, where, "out of memory");
	for (size_t i = 0; i < map->n; i++) {
		const struct ynode *k = map->key[i];
		ykey(key, where, k->text);
		if (rule->own && in_list(rule->own, k->text))
			return ycx_fail(&p->x, k, key,
					"set by the case itself (server.mode, server.rate, duration; the runner sets rig_id)");
		if (pam_config_find(rule->section, k->text, &info, msg, sizeof msg) != 0)
			return unknown_key(p, k, key, rule);
		struct case_kv *kv = &(*out)[(*n)++];
		kv->line = k->line;
		kv->column = k->column;
		kv->key = strdup(k->text);
		if (kv->key == NULL)
			return ycx_fail(&p->x, k, key, "out of memory");
		if (ini_value(p, map->item[i], key, &kv->value) != 0)
			return -1;
		if (pam_config_apply(cfg, rule->section, kv->key, kv->value, msg, sizeof msg) != 0)
			return ycx_fail(&p->x, map->item[i], key, "%s", msg);
	}
	return 0;
}

/* The start state: the schema's bound of [server] initial_x_m and
 * initial_pressure_MPa_gauge, their upper ends the case's plant's. */
static int parse_initial(struct parse *p, const struct ynode *n, const struct server_config *cfg)
{
	static const char *const keys[] = {"x", "pressure_MPa_gauge", NULL};
	struct ybound x = key_bound("server", "initial_x_m");
	struct ybound pg = key_bound("server", "initial_pressure_MPa_gauge");
	x.hi = pam_config_initial_x_max_m(&cfg->params);
	pg.hi = pam_config_initial_pressure_max_MPa_gauge(&cfg->params);
	pg.unit = "MPa gauge";
	if (ymap(&p->x, n, "server.initial", keys) != 0 ||
	    ynum_opt(&p->x, n, "server.initial", "x", &x, &p->c->initial_x_m) != 0)
		return -1;
	return ynum_opt(&p->x, n, "server.initial", "pressure_MPa_gauge", &pg,
			&p->c->initial_pressure_MPa_gauge);
}

static const struct kv_rule plant_rule = {"plant", NULL};
static const struct kv_rule safety_rule = {"safety", NULL};
static const struct kv_rule server_rule = {"server", server_keys_own};

/* the kvs of server: checked as pamhild takes them, on cfg (its defaults) */
static int parse_server_kvs(struct parse *p, const struct ynode *n, struct server_config *cfg)
{
	struct test_case *c = p->c;
	if (parse_kv(p, yget(n, "plant"), "server.plant", &plant_rule, cfg, &c->plant, &c->n_plant) != 0 ||
	    parse_kv(p, yget(n, "safety"), "server.safety", &safety_rule, cfg, &c->safety,
		     &c->n_safety) != 0 ||
	    parse_kv(p, yget(n, "config"), "server.config", &server_rule, cfg, &c->server,
		     &c->n_server) != 0)
		return -1;
	/* the bound of operator_force profiles */
	p->force_max_N = cfg->operator_force_max_N;
	return parse_initial(p, yget(n, "initial"), cfg);
}

static int parse_server(struct parse *p, const struct ynode *n)
{
	static const char *const keys[] = {"mode", "rate", "plant", "safety", "config", "initial",
					   NULL};
	static const char *const modes[] = {"lockstep", "sim", NULL};
	const struct ybound rate = key_bound("server", "rate_hz");
	struct test_case *c = p->c;
	if (ymap(&p->x, n, "server", keys) != 0)
		return -1;
	const struct ynode *mode = yget(n, "mode");
	int m = 0;
	if (mode && yword(&p->x, mode, "server.mode", modes, &m) != 0)
		return -1;
	c->mode = m == 0 ? CASE_MODE_LOCKSTEP : CASE_MODE_SIM;
	if (ynum_opt(&p->x, n, "server", "rate", &rate, &c->rate_hz) != 0)
		return -1;
	struct server_config *cfg = malloc(sizeof *cfg); /* big: off the stack */
	if (cfg == NULL)
		return ycx_fail(&p->x, n, "server", "out of memory");
	pam_config_defaults(cfg);
	int rc = parse_server_kvs(p, n, cfg);
	free(cfg);
	return rc;
}

/* ---- controller ---- */

/* Every {word} (not ${...}, the shell's) is a placeholder the runner fills. */
static int check_placeholders(struct parse *p, const struct ynode *n, const char *s)
{
	static const char *const words[] = {"rig_id", "domain", "rate", "duration", "seed", "out",
					    "examples", "security", NULL};
	for (size_t i = 0; s[i]; i++) {
		if (s[i] != '{' || (i > 0 && s[i - 1] == '$'))
			continue;
		size_t j = i + 1;
		while ((s[j] >= 'a' && s[j] <= 'z') || s[j] == '_')
			j++;
		if (j == i + 1 || s[j] != '}')
			continue;
		bool known = false;
		for (size_t k = 0; words[k] && !known; k++)
			known = strlen(words[k]) == j - i - 1 && !strncmp(words[k], s + i + 1, j - i - 1);
		if (!known)
			return ycx_fail(&p->x, n, "controller.command",
					"unknown placeholder {%.*s} (rig_id, domain, rate, duration, seed, out, examples, security)",
					(int)(j - i - 1 > 32 ? 32 : j - i - 1), s + i + 1);
	}
	return 0;
}

static int parse_controller(struct parse *p, const struct ynode *root)
{
	static const char *const keys[] = {"command", "attach", "rate", "stop_at", NULL};
	const struct ybound rate = {100, 10000, false, false, "Hz"};
	const struct ybound stop = {0, p->c->duration_s, false, false, "s (the duration)"};
	struct case_controller *ctl = &p->c->controller;
	const struct ynode *n = yget(root, "controller");
	if (n == NULL)
		return ycx_fail(&p->x, root, "controller", "required: a mapping with command (or attach: true)");
	if (ymap(&p->x, n, "controller", keys) != 0)
		return -1;
	const struct ynode *attach = yget(n, "attach"), *cmd = yget(n, "command");
	if (attach && ybool(&p->x, attach, "controller.attach", &ctl->attach) != 0)
		return -1;
	if (ctl->attach && cmd)
		return ycx_fail(&p->x, cmd, "controller.command",
				"not with attach: true (the runner starts nothing)");
	if (!ctl->attach && cmd == NULL)
		return ycx_fail(&p->x, n, "controller.command", "required: a string (or attach: true)");
	if (cmd && (ystr(&p->x, cmd, "controller.command", true, &ctl->command) != 0 ||
		    check_placeholders(p, cmd, ctl->command) != 0))
		return -1;
	if (cmd && strspn(ctl->command, " \t\n") == strlen(ctl->command))
		return ycx_fail(&p->x, cmd, "controller.command", "a command, got an empty string");
	ctl->rate_hz = p->c->rate_hz;
	if (ynum_opt(&p->x, n, "controller", "rate", &rate, &ctl->rate_hz) != 0)
		return -1;
	return ynum_opt(&p->x, n, "controller", "stop_at", &stop, &ctl->stop_at_s);
}

/* ---- the file ---- */

static void case_defaults(struct test_case *c)
{
	memset(c, 0, sizeof *c);
	c->seed = 1;
	c->mode = CASE_MODE_LOCKSTEP;
	c->rate_hz = 1000.0;
	c->initial_x_m = NAN;
	c->initial_pressure_MPa_gauge = NAN;
	c->controller.stop_at_s = NAN;
}

static int parse_case(struct parse *p, const struct ynode *root)
{
	static const char *const keys[] = {"name", "suite", "seed", "duration", "timeout", "server",
					   "controller", "reference", "reference_velocity",
					   "operator_force", "faults", "sweep", "expect", NULL};
	struct ynode empty = {.kind = YNODE_MAP, .line = 1, .column = 1};
	if (root == NULL)
		root = &empty; /* an empty file: "duration: required" */
	if (ymap(&p->x, root, "", keys) != 0)
		return -1;
	if (ytree_is_null(root))
		root = &empty;
	if (parse_name(p, root, "name", &p->c->name) != 0 ||
	    parse_name(p, root, "suite", &p->c->suite) != 0 || parse_times(p, root) != 0)
		return -1;
	const struct ynode *server = yget(root, "server");
	if (server && parse_server(p, server) != 0)
		return -1;
	if (server == NULL)
		p->force_max_N = PAMHIL_OPERATOR_FORCE_MAX_N;
	if (parse_controller(p, root) != 0 || case_yaml_profiles(p, root) != 0 ||
	    case_yaml_faults(p, root) != 0 || case_yaml_sweep(p, root) != 0)
		return -1;
	return case_yaml_expect(p, root);
}

static int append_cases(struct test_case **cases, size_t *n, struct test_case *add, size_t k)
{
	struct test_case *grown = realloc(*cases, (*n + k) * sizeof *grown);
	if (grown == NULL)
		return -1;
	memcpy(grown + *n, add, k * sizeof *add);
	*cases = grown;
	*n += k;
	return 0;
}

int case_file_parse(const char *name, const char *text, size_t len, struct test_case **cases,
		    size_t *n, char *err, size_t errlen)
{
	struct ynode *root = NULL;
	if (errlen > 0)
		err[0] = '\0';
	if (ytree_parse(name, text ? text : "", text ? len : 0, &root, err, errlen) != 0)
		return -1;
	struct test_case c;
	case_defaults(&c);
	struct parse p = {.x = {.file = name, .err = err, .errlen = errlen}, .c = &c};
	int rc = (c.file = strdup(name)) ? parse_case(&p, root)
					 : ycx_fail(&p.x, root, "case", "out of memory");
	const int line = p.sweep ? p.sweep->line : 1, column = p.sweep ? p.sweep->column : 1;
	ytree_free(root);
	if (rc != 0) {
		case_free(&c);
		return -1;
	}
	if (c.sweep.kind == SWEEP_NONE) {
		if (append_cases(cases, n, &c, 1) == 0)
			return 0;
		case_free(&c);
		snprintf(err, errlen, "%s: out of memory", name);
		ytree_one_line(err);
		return -1;
	}
	struct test_case *out = NULL;
	size_t k = 0;
	rc = case_sweep_expand(&c, line, column, &out, &k, err, errlen);
	case_free(&c);
	if (rc != 0)
		return -1;
	if (append_cases(cases, n, out, k) != 0) {
		for (size_t i = 0; i < k; i++)
			case_free(&out[i]);
		snprintf(err, errlen, "%s: out of memory", name);
		ytree_one_line(err);
		rc = -1;
	}
	free(out);
	return rc;
}

int case_file_load(const char *path, struct test_case **cases, size_t *n, char *err, size_t errlen)
{
	FILE *f = fopen(path, "rb");
	if (f == NULL) {
		snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
		ytree_one_line(err);
		return -1;
	}
	size_t cap = 4096, len = 0;
	char *buf = malloc(cap);
	int rc = buf ? 0 : -1;
	while (rc == 0) {
		if (len == cap) {
			char *g = cap < CASE_FILE_BYTES_MAX ? realloc(buf, 2 * cap) : NULL;
			if (g == NULL) {
				rc = -1;
				break;
			}
			buf = g;
			cap *= 2;
		}
		const size_t got = fread(buf + len, 1, cap - len, f);
		len += got;
		if (got == 0)
			break;
	}
	const bool read_error = ferror(f) != 0;
	fclose(f);
	if (rc != 0 || read_error) {
		snprintf(err, errlen, "%s: cannot read: %s", path,
			 read_error ? "read error" : "larger than 16 MiB (or out of memory)");
		ytree_one_line(err);
		free(buf);
		return -1;
	}
	rc = case_file_parse(path, buf, len, cases, n, err, errlen);
	free(buf);
	return rc;
}
