/* config.c - pamhild's configuration (see config.h). libinih reads the file;
 * a table of keys with types and bounds checks each value, so the file
 * format, the command-line flags and `pamhild --describe-config` cannot drift
 * apart.
 */
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config.h"
#include "pamhil_limits.h"

enum key_type { K_DOUBLE, K_U32, K_U64, K_INT, K_BOOL, K_ENUM, K_PATH };

struct key_desc {
	const char *section;
	const char *key;
	enum key_type type;
	size_t offset;
	double min, max;
	const char *enums; /* K_ENUM: "a|b|c", index = value */
	const char *unit;
	const char *help;
	const char *bounds; /* --describe-config's bounds when not [min, max] (NULL: those) */
};

#define OFF(f) offsetof(struct server_config, f)
#define SEED_MAX 9223372036854775807.0 /* 2^63 - 1, checked exactly by parse_u64 */

static const struct key_desc keys[] = {
	{"server", "mode", K_ENUM, OFF(mode), 0, 2, "sim|lockstep|rig", "", "sim: free-running real time; lockstep: one period per StepRequest; rig: CAN I/O", NULL},
	{"server", "rate_hz", K_DOUBLE, OFF(rate_hz), 100, 10000, NULL, "Hz", "plant and safety rate", NULL},
	{"server", "rig_id", K_U32, OFF(rig_id), 0, PAMHIL_RIG_ID_MAX, NULL, "", "key of every sample this server takes and gives", NULL},
	{"server", "duration_s", K_DOUBLE, OFF(duration_s), 0, 1e7, NULL, "s", "run time, 0: until SIGINT/SIGTERM", NULL},
	{"server", "overrun_policy", K_ENUM, OFF(overrun), 0, 1, "skip|catch-up", "", "after a missed period: skip it, or run it late", NULL},
	{"server", "status_hz", K_DOUBLE, OFF(status_hz), 0.5, 100, NULL, "Hz", "ServerStatus rate", NULL},
	{"server", "state_decimation", K_U32, OFF(state_decimation), 1, 10000, NULL, "", "publish every Nth PlantState (the recording has all)", NULL},
	{"server", "command_max_age_ms", K_DOUBLE, OFF(command_max_age_s), 0, 60000, NULL, "ms", "reject commands older than this (source_time_ns, same clock); 0: off", NULL},
	{"server", "operator_force_max_N", K_DOUBLE, OFF(operator_force_max_N), 0, PAMHIL_OPERATOR_FORCE_MAX_LIMIT_N, NULL, "N", "|Q| bound of OperatorInput", NULL},
	{"server", "damper_always_on", K_BOOL, OFF(damper_always_on), 0, 1, NULL, "", "engage the hydraulic damper in every period (comparison runs)", NULL},
	{"server", "stimulus", K_PATH, OFF(stimulus_path), 0, 0, NULL, "", "CSV of a reference / operator-force profile over plant time ('' = none; docs/server.md)", NULL},
	{"server", "seed", K_U64, OFF(seed), 0, SEED_MAX, NULL, "", "seed of the sensor-noise fault's draws", "[0, 2^63)"},
	{"server", "initial_x_m", K_DOUBLE, OFF(initial_x_m), 0, 1, NULL, "m", "muscle contraction x to start from and to return to on a plant reset (at rest)", "[0, max_contraction L0] m"},
	{"server", "initial_pressure_MPa_gauge", K_DOUBLE, OFF(initial_pressure_MPa_gauge), 0, 10, NULL, "MPa", "bladder pressure p - p_A to start from and to return to on a plant reset", "[0, p_S] MPa"},
	{"rt", "priority", K_INT, OFF(priority), 1, 99, NULL, "", "SCHED_FIFO priority of the RT thread", NULL},
	{"rt", "cpu", K_INT, OFF(cpu), -1, 1023, NULL, "", "core of the RT thread, -1: not pinned", NULL},
	{"rt", "comms_cpu", K_INT, OFF(comms_cpu), -1, 1023, NULL, "", "core of the DDS threads, -1: not pinned", NULL},
	{"rt", "comms_priority", K_INT, OFF(comms_priority), 0, 98, NULL, "", "SCHED_FIFO priority of the comms and publisher threads, 0: normal (below the RT thread's)", NULL},
	{"rt", "require_rt", K_BOOL, OFF(require_rt), 0, 1, NULL, "", "fail instead of running without SCHED_FIFO", NULL},
	{"rt", "lock_memory", K_BOOL, OFF(lock_memory), 0, 1, NULL, "", "mlockall(MCL_CURRENT|MCL_FUTURE)", NULL},
	{"rt", "warmup_periods", K_U32, OFF(warmup_periods), 1, 100000, NULL, "", "periods before the loop counts as steady (allocation probe)", NULL},
	{"rt", "lockstep_thread", K_ENUM, OFF(lockstep_thread), 0, 1, "dds|rt", "", "lockstep: dds runs a step on the DDS thread that received it (no hand-off), rt hands it to the RT thread", NULL},
	{"dds", "domain", K_U32, OFF(domain), 0, PAMHIL_DOMAIN_MAX, NULL, "", "DDS domain id", NULL},
	{"dds", "security", K_PATH, OFF(security), 0, 0, NULL, "", "DDS Security identity DIR/NAME made by pamhil-keys ('' = none; docs/security.md)", NULL},
	{"dds", "insecure", K_BOOL, OFF(insecure), 0, 1, NULL, "", "rig mode: run without DDS Security (said at start-up and in every ServerStatus)", NULL},
	{"log", "record", K_PATH, OFF(record_path), 0, 0, NULL, "", "recording of every period: CSV, or MCAP of every channel for a name ending in .mcap ('' = none)", NULL},
	{"log", "blackbox_s", K_DOUBLE, OFF(blackbox_s), 0, 60, NULL, "s", "black box: the last seconds of every channel kept in memory, written with each safety trip to record_dir (0 = off)", NULL},
	{"log", "blackbox_after_s", K_DOUBLE, OFF(blackbox_after_s), 0, 60, NULL, "s", "black box: seconds after a trip in its file", NULL},
	{"log", "record_dir", K_PATH, OFF(record_dir), 0, 0, NULL, "", "directory of the black-box files blackbox-<UTC time>-<cause>.mcap ('' = the working directory) and the only one ServerCommand RECORD_START writes in ('' = RECORD_START refused)", NULL},
	{"log", "verbosity", K_INT, OFF(verbosity), 0, 2, NULL, "", "0 quiet, 1 info, 2 debug", NULL},
	{"safety", "enabled", K_BOOL, OFF(safety_enabled), 0, 1, NULL, "", "run the safety monitors every period", NULL},
};
#define N_KEYS (sizeof keys / sizeof keys[0])

const char *config_mode_name(enum hil_mode m)
{
	switch (m) {
	case HIL_MODE_SIM: return "sim";
	case HIL_MODE_LOCKSTEP: return "lockstep";
	case HIL_MODE_RIG: return "rig";
	}
	return "?";
}

static void set_defaults(struct server_config *c)
{
	memset(c, 0, sizeof *c);
	c->mode = HIL_MODE_SIM;
	c->rate_hz = 1000.0;
	c->rig_id = PAMHIL_RIG_ID_DEFAULT;
	c->duration_s = 0.0;
	c->overrun = OVERRUN_SKIP;
	c->status_hz = 10.0;
	c->state_decimation = 1;
	c->command_max_age_s = 0.0;
	c->operator_force_max_N = PAMHIL_OPERATOR_FORCE_MAX_N;
	c->seed = 1;
	c->priority = 80;
	c->cpu = 1;
	c->comms_cpu = 0;
	c->require_rt = false;
	c->lock_memory = true;
	c->warmup_periods = 100;
	c->lockstep_thread = LOCKSTEP_THREAD_DDS;
	c->domain = 0;
	c->verbosity = 1;
	c->blackbox_s = 0.0;
	c->blackbox_after_s = 2.0;
	c->safety_enabled = true;
	pam_params_table5(&c->params);
}

void config_builder_init(struct config_builder *b)
{
	b->n = 0;
}

static int copy_field(char *dst, size_t cap, const char *src)
{
	size_t n = strlen(src);
	if (n >= cap)
		return -1;
	memcpy(dst, src, n + 1);
	return 0;
}

int config_builder_add(struct config_builder *b, const char *section, const char *key,
		       const char *value, const char *origin, char *msg, size_t len)
{
	if (b->n >= CONFIG_MAX_ENTRIES) {
		snprintf(msg, len, "%s: more than %d configuration values", origin, CONFIG_MAX_ENTRIES);
		return -1;
	}
	struct config_entry *e = &b->e[b->n];
	if (copy_field(e->section, sizeof e->section, section) ||
	    copy_field(e->key, sizeof e->key, key) ||
	    copy_field(e->value, sizeof e->value, value)) {
		snprintf(msg, len, "%s: [%s] %s: section, key or value too long (max %zu / %zu / %zu)",
			 origin, section, key, sizeof e->section - 1, sizeof e->key - 1,
			 sizeof e->value - 1);
		return -1;
	}
	snprintf(e->origin, sizeof e->origin, "%s", origin);
	b->n++;
	return 0;
}

int config_builder_add_set(struct config_builder *b, const char *arg, char *msg, size_t len)
{
	char sec[32], key[64];
	const char *dot = strchr(arg, '.'), *eq = strchr(arg, '=');
	if (dot == NULL || eq == NULL || dot > eq || (size_t)(dot - arg) >= sizeof sec ||
	    (size_t)(eq - dot - 1) >= sizeof key || dot == arg || eq == dot + 1) {
		snprintf(msg, len, "--set '%s': expected SECTION.KEY=VALUE (e.g. plant.m=20)", arg);
		return -1;
	}
	snprintf(sec, sizeof sec, "%.*s", (int)(dot - arg), arg);
	snprintf(key, sizeof key, "%.*s", (int)(eq - dot - 1), dot + 1);
	return config_builder_add(b, sec, key, eq + 1, "--set", msg, len);
}

struct ini_ctx {
	struct config_builder *b;
	const char *path;
	FILE *f;
	int line;
	char *msg;
	size_t len;
	int failed;
};

/* counts lines so that errors can name them (the packaged inih has no lineno) */
static char *ini_reader_counting(char *str, int num, void *stream)
{
	struct ini_ctx *x = stream;
	char *r = fgets(str, num, x->f);
	if (r != NULL)
		x->line++;
	return r;
}

static int on_ini_value(void *user, const char *section, const char *name, const char *value)
{
	struct ini_ctx *x = user;
	char origin[96];
	if (x->failed)
		return 0;
	snprintf(origin, sizeof origin, "%s:%d", x->path, x->line);
	if (section[0] == '\0') {
		snprintf(x->msg, x->len, "%s: '%s' is outside any [section]", origin, name);
		x->failed = 1;
		return 0;
	}
	if (config_builder_add(x->b, section, name, value, origin, x->msg, x->len) != 0) {
		x->failed = 1;
		return 0;
	}
	return 1;
}

int config_builder_read_file(struct config_builder *b, const char *path, char *msg, size_t len)
{
	struct ini_ctx x = {.b = b, .path = path, .msg = msg, .len = len};
	x.f = fopen(path, "r");
	if (x.f == NULL) {
		snprintf(msg, len, "config %s: %s", path, strerror(errno));
		return -1;
	}
	int rc = ini_parse_stream(ini_reader_counting, &x, on_ini_value, &x);
	fclose(x.f);
	if (x.failed)
		return -1;
	if (rc != 0) {
		snprintf(msg, len, "%s:%d: not an INI line (expected [section] or key = value)", path, rc);
		return -1;
	}
	return 0;
}

static const struct key_desc *find_key(const char *section, const char *key)
{
	for (size_t i = 0; i < N_KEYS; i++)
		if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
			return &keys[i];
	return NULL;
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

/* K_DOUBLE, K_U32, K_INT: a number within the key's bounds */
static int apply_number(struct server_config *c, const struct key_desc *k, const struct config_entry *e,
			char *msg, size_t len)
{
	char *base = (char *)c + k->offset;
	double v;
	if (parse_double(e->value, &v) != 0) {
		snprintf(msg, len, "%s: [%s] %s = '%s': not a number", e->origin, e->section,
			 e->key, e->value);
		return -1;
	}
	if (v < k->min || v > k->max || (k->type != K_DOUBLE && v != floor(v))) {
		const char *what = k->type == K_DOUBLE ? "a number" : "an integer";
		if (k->bounds != NULL)
			snprintf(msg, len, "%s: [%s] %s = %s: must be %s in %s", e->origin, e->section,
				 e->key, e->value, what, k->bounds);
		else
			snprintf(msg, len, "%s: [%s] %s = %s: must be %s in [%g, %g]%s%s", e->origin,
				 e->section, e->key, e->value, what, k->min, k->max,
				 k->unit[0] ? " " : "", k->unit);
		return -1;
	}
	if (k->type == K_DOUBLE) {
		/* command_max_age is given in ms and kept in s */
		*(double *)base = strcmp(k->key, "command_max_age_ms") == 0 ? v / 1000.0 : v;
	} else if (k->type == K_U32) {
		*(uint32_t *)base = (uint32_t)v;
	} else {
		*(int *)base = (int)v;
	}
	return 0;
}

static int apply_key(struct server_config *c, const struct key_desc *k, const struct config_entry *e,
		     char *msg, size_t len)
{
	char *base = (char *)c + k->offset;
	switch (k->type) {
	case K_DOUBLE:
	case K_U32:
	case K_INT:
		return apply_number(c, k, e, msg, len);
	case K_U64:
		if (parse_u64(e->value, (uint64_t *)base) != 0) {
			snprintf(msg, len, "%s: [%s] %s = '%s': must be an integer in %s", e->origin,
				 e->section, e->key, e->value, k->bounds);
			return -1;
		}
		return 0;
	case K_BOOL:
		if (parse_bool(e->value, (bool *)base) != 0) {
			snprintf(msg, len, "%s: [%s] %s = '%s': must be true or false", e->origin,
				 e->section, e->key, e->value);
			return -1;
		}
		return 0;
	case K_ENUM: {
		int idx = enum_index(k->enums, e->value);
		if (idx < 0) {
			snprintf(msg, len, "%s: [%s] %s = '%s': must be one of %s", e->origin, e->section,
				 e->key, e->value, k->enums);
			return -1;
		}
		*(int *)base = idx; /* every K_ENUM field is an int-sized enum */
		return 0;
	}
	case K_PATH:
		if (strlen(e->value) >= PATH_MAX) {
			snprintf(msg, len, "%s: [%s] %s: path longer than %d", e->origin, e->section,
				 e->key, PATH_MAX - 1);
			return -1;
		}
		strcpy(base, e->value);
		return 0;
	}
	return -1;
}

static bool can_given; /* a [can] value (or --can) was set */

static int apply_pass(const struct config_builder *b, struct server_config *c, const char *only,
		      char *msg, size_t len)
{
	for (unsigned i = 0; i < b->n; i++) {
		const struct config_entry *e = &b->e[i];
		if (only != NULL && strcmp(e->section, only) != 0)
			continue;
		if (only == NULL) {
			if (!strcmp(e->section, "plant") || !strcmp(e->section, "can") ||
			    (!strcmp(e->section, "safety") && strcmp(e->key, "enabled") != 0))
				continue;
			const struct key_desc *k = find_key(e->section, e->key);
			if (k == NULL) {
				if (strcmp(e->section, "server") && strcmp(e->section, "rt") &&
				    strcmp(e->section, "dds") && strcmp(e->section, "log") &&
				    strcmp(e->section, "safety"))
					snprintf(msg, len,
						 "%s: unknown section [%s] (sections: server rt dds log plant safety can)",
						 e->origin, e->section);
				else
					snprintf(msg, len, "%s: [%s] unknown key '%s' (pamhild --describe-config lists them)",
						 e->origin, e->section, e->key);
				return -1;
			}
			if (apply_key(c, k, e, msg, len) != 0)
				return -1;
		} else if (!strcmp(only, "plant")) {
			struct pam_error err;
			if (pam_params_set(&c->params, e->key, e->value, &err) != PAM_OK) {
				snprintf(msg, len, "%s: [plant] %s", e->origin, err.msg);
				return -1;
			}
		} else if (!strcmp(only, "safety")) {
			if (!strcmp(e->key, "enabled"))
				continue;
			char m[200];
			if (pam_safety_config_set(&c->safety, e->key, e->value, m, sizeof m) != 0) {
				snprintf(msg, len, "%s: [safety] %s", e->origin, m);
				return -1;
			}
		} else if (!strcmp(only, "can")) {
			char m[200];
			if (pam_can_config_set(&c->can, e->key, e->value, m, sizeof m) != 0) {
				snprintf(msg, len, "%s: [can] %s", e->origin, m);
				return -1;
			}
			can_given = true;
		}
	}
	return 0;
}

/* the initial state's bounds are the plant's: after [plant] */
static int check_initial_state(const struct server_config *c, char *msg, size_t len)
{
	const struct pam_params *p = &c->params;
	double x_max = p->muscle.max_contraction * p->muscle.L0_m;
	double p_max = (p->pneu.p_supply_Pa - p->pneu.p_atm_Pa) / 1e6;
	if (c->initial_x_m > x_max) {
		snprintf(msg, len, "[server] initial_x_m = %g: must be in [0, %g] m (max_contraction L0 of [plant])",
			 c->initial_x_m, x_max);
		return -1;
	}
	if (c->initial_pressure_MPa_gauge > p_max) {
		snprintf(msg, len, "[server] initial_pressure_MPa_gauge = %g: must be in [0, %g] MPa (p_S of [plant])",
			 c->initial_pressure_MPa_gauge, p_max);
		return -1;
	}
	return 0;
}

int config_build(const struct config_builder *b, struct server_config *out, char *msg, size_t len)
{
	/* built aside: the caller's config is written only if every check passes */
	struct server_config built, *c = &built;
	set_defaults(c);
	if (apply_pass(b, c, NULL, msg, len) != 0)
		return -1;
	/* before anything of the rig: its CAN bus is not even opened */
	if (c->mode == HIL_MODE_RIG && c->security[0] == '\0' && !c->insecure) {
		snprintf(msg, len, "mode rig refuses to run without DDS Security: give --security DIR/NAME "
			 "([dds] security, made by pamhil-keys) or set [dds] insecure = true");
		return -1;
	}
	if (apply_pass(b, c, "plant", msg, len) != 0)
		return -1;
	if (check_initial_state(c, msg, len) != 0)
		return -1;
	/* safety defaults depend on the rate and the plant */
	hil_core_safety_defaults(&c->safety, &c->params, 1.0 / c->rate_hz);
	if (apply_pass(b, c, "safety", msg, len) != 0)
		return -1;
	if (pam_safety_config_validate(&c->safety, msg, len) != 0)
		return -1;
	/* the CAN scaling needs p_A and K of the plant unless [can] says otherwise */
	pam_can_config_default(&c->can);
	c->can.p_atm_Pa = c->params.pneu.p_atm_Pa;
	c->can.lever_K = c->params.manip.K;
	can_given = false;
	if (apply_pass(b, c, "can", msg, len) != 0)
		return -1;
	if ((c->mode == HIL_MODE_RIG || can_given) && pam_can_config_validate(&c->can, msg, len) != 0)
		return -1;

	long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
	if (c->comms_priority >= c->priority) {
		snprintf(msg, len, "[rt] comms_priority = %d: must be below the RT thread's priority %d",
			 c->comms_priority, c->priority);
		return -1;
	}
	if (c->cpu >= ncpu || c->comms_cpu >= ncpu) {
		snprintf(msg, len, "[rt] cpu = %d, comms_cpu = %d: this machine has cores 0..%ld",
			 c->cpu, c->comms_cpu, ncpu - 1);
		return -1;
	}
	if (c->mode == HIL_MODE_RIG && !can_given) {
		snprintf(msg, len, "mode rig needs a CAN interface: --can IFACE or [can] iface");
		return -1;
	}
	*out = built;
	return 0;
}

void config_describe(FILE *out)
{
	struct server_config d;
	set_defaults(&d);
	fprintf(out, "%-8s %-26s %-26s %-14s %s\n", "section", "key", "bounds", "default", "meaning");
	for (size_t i = 0; i < N_KEYS; i++) {
		const struct key_desc *k = &keys[i];
		const char *base = (const char *)&d + k->offset;
		char bounds[48], def[48];
		switch (k->type) {
		case K_DOUBLE:
			snprintf(def, sizeof def, "%g", strcmp(k->key, "command_max_age_ms") == 0
				 ? *(const double *)base * 1000.0 : *(const double *)base);
			snprintf(bounds, sizeof bounds, "[%g, %g] %s", k->min, k->max, k->unit);
			break;
		case K_U32:
			snprintf(def, sizeof def, "%u", *(const uint32_t *)base);
			snprintf(bounds, sizeof bounds, "[%g, %g]", k->min, k->max);
			break;
		case K_U64:
			snprintf(def, sizeof def, "%llu", (unsigned long long)*(const uint64_t *)base);
			snprintf(bounds, sizeof bounds, "%s", k->bounds);
			break;
		case K_INT:
			snprintf(def, sizeof def, "%d", *(const int *)base);
			snprintf(bounds, sizeof bounds, "[%g, %g]", k->min, k->max);
			break;
		case K_BOOL:
			snprintf(def, sizeof def, "%s", *(const bool *)base ? "true" : "false");
			snprintf(bounds, sizeof bounds, "true|false");
			break;
		case K_ENUM: {
			int idx = *(const int *)base;
			const char *p = k->enums;
			for (int j = 0; j < idx && p; j++) {
				p = strchr(p, '|');
				p = p ? p + 1 : NULL;
			}
			size_t n = p ? strcspn(p, "|") : 0;
			snprintf(def, sizeof def, "%.*s", (int)n, p ? p : "");
			snprintf(bounds, sizeof bounds, "%s", k->enums);
			break;
		}
		case K_PATH:
			snprintf(def, sizeof def, "'%.40s'", base);
			snprintf(bounds, sizeof bounds, "path");
			break;
		}
		if (k->bounds != NULL)
			snprintf(bounds, sizeof bounds, "%s", k->bounds);
		fprintf(out, "%-8s %-26s %-26s %-14s %s\n", k->section, k->key, bounds, def, k->help);
	}
	fprintf(out, "\n[plant] keys (pam_params_set):\n");
	pam_params_describe(out);
	fprintf(out, "\n[safety] keys (pam_safety_config_set), defaults at %g Hz:\n", d.rate_hz);
	static char buf[16384];
	pam_safety_config_describe(1.0 / d.rate_hz, buf, sizeof buf);
	fputs(buf, out);
	fprintf(out, "\n[can] keys (rig mode, docs/can.md):\n");
	pam_can_config_describe(out);
}

void config_print(const struct server_config *c, FILE *out)
{
	fprintf(out, "[server]\nmode = %s\nrate_hz = %g\nrig_id = %u\nduration_s = %g\n"
		"overrun_policy = %s\nstatus_hz = %g\nstate_decimation = %u\ncommand_max_age_ms = %g\n"
		"operator_force_max_N = %g\ndamper_always_on = %s\nstimulus = %s\nseed = %llu\n"
		"initial_x_m = %.17g\ninitial_pressure_MPa_gauge = %.17g\n",
		config_mode_name(c->mode), c->rate_hz, c->rig_id, c->duration_s,
		c->overrun == OVERRUN_SKIP ? "skip" : "catch-up", c->status_hz, c->state_decimation,
		c->command_max_age_s * 1000.0, c->operator_force_max_N,
		c->damper_always_on ? "true" : "false", c->stimulus_path, (unsigned long long)c->seed,
		c->initial_x_m, c->initial_pressure_MPa_gauge);
	fprintf(out, "\n[rt]\npriority = %d\ncpu = %d\ncomms_cpu = %d\nrequire_rt = %s\n"
		"lock_memory = %s\nwarmup_periods = %u\ncomms_priority = %d\n", c->priority, c->cpu, c->comms_cpu,
		c->require_rt ? "true" : "false", c->lock_memory ? "true" : "false", c->warmup_periods,
		c->comms_priority);
	fprintf(out, "lockstep_thread = %s\n", c->lockstep_thread == LOCKSTEP_THREAD_DDS ? "dds" : "rt");
	fprintf(out, "\n[dds]\ndomain = %u\nsecurity = %s\ninsecure = %s\n", c->domain, c->security,
		c->insecure ? "true" : "false");
	fprintf(out, "\n[log]\nrecord = %s\nverbosity = %d\n", c->record_path, c->verbosity);
	fprintf(out, "blackbox_s = %g\nblackbox_after_s = %g\nrecord_dir = %s\n", c->blackbox_s,
		c->blackbox_after_s, c->record_dir);
	fprintf(out, "\n[plant]\n");
	pam_params_write(&c->params, out);
	fprintf(out, "\n[safety]\nenabled = %s\n", c->safety_enabled ? "true" : "false");
	char v[64], key[64];
	for (unsigned i = 0; pam_safety_config_key(i) != NULL; i++)
		if (pam_safety_config_get(&c->safety, pam_safety_config_key(i), v, sizeof v) == 0)
			fprintf(out, "%s = %s\n", pam_safety_config_key(i), v);
	for (int cause = PAM_CAUSE_NONE + 1; cause < PAM_CAUSE_COUNT; cause++) {
		snprintf(key, sizeof key, "actions.%s", pam_trip_cause_name((enum pam_trip_cause)cause));
		if (pam_safety_config_get(&c->safety, key, v, sizeof v) == 0)
			fprintf(out, "%s = %s\n", key, v);
	}
	fprintf(out, "\n");
	pam_can_config_write(&c->can, out);
}
