/* config.c - pamhild's configuration (see config.h). libinih reads the file;
 * libpamconfig's schema checks and applies each value, so the file format,
 * the command-line flags, `pamhild --describe-config` and pamhil-test's case
 * check cannot drift apart. What a mode needs (DDS Security, a CAN bus) is
 * its backend's table's to say (check_mode_needs).
 */
#include <errno.h>
#include <ini.h>
#include <stddef.h>
#include <string.h>
#include <unistd.h>

#include "backends.h"
#include "config.h"

const char *config_mode_name(enum hil_mode m)
{
	const struct hil_backend_ops *b = pamhild_backend_for_mode(m);
	return b ? b->name : "?";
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

/* The entries of one pass: NULL the own sections ([server] [rt] [dds] [log],
 * [safety] enabled, and any unknown section, refused here), or "plant",
 * "safety", "can". */
static bool in_pass(const struct config_entry *e, const char *only)
{
	const bool safety_key = !strcmp(e->section, "safety") && strcmp(e->key, "enabled") != 0;
	if (only == NULL)
		return strcmp(e->section, "plant") && strcmp(e->section, "can") && !safety_key;
	if (!strcmp(only, "safety"))
		return safety_key;
	return !strcmp(e->section, only);
}

/* 0, or -1 with msg; *given says whether the pass had an entry */
static int apply_pass(const struct config_builder *b, struct server_config *c, const char *only,
		      bool *given, char *msg, size_t len)
{
	char m[400];
	for (unsigned i = 0; i < b->n; i++) {
		const struct config_entry *e = &b->e[i];
		if (!in_pass(e, only))
			continue;
		if (pam_config_apply(c, e->section, e->key, e->value, m, sizeof m) != 0) {
			snprintf(msg, len, "%s: %s", e->origin, m);
			return -1;
		}
		if (given)
			*given = true;
	}
	return 0;
}

/* What a mode needs of the rest of the configuration: rig mode DDS Security
 * (or insecure said) and a CAN interface; [can] checked whole when rig mode
 * or a [can] value uses it. */
static int check_mode_needs(const struct server_config *c, bool can_given, char *msg, size_t len)
{
	const struct hil_backend_ops *b = pamhild_backend_for_mode(c->mode);
	if (!b) {
		snprintf(msg, len, "mode %d: no backend runs it", (int)c->mode);
		return -1;
	}
	if (b->needs_security && c->security[0] == '\0' && !c->insecure) {
		snprintf(msg, len, "mode %s refuses to run without DDS Security: give --security DIR/NAME "
			 "([dds] security, made by pamhil-keys) or set [dds] insecure = true", b->name);
		return -1;
	}
	if ((b->has_can_bus || can_given) && pam_can_config_validate(&c->can, msg, len) != 0)
		return -1;
	if (b->has_can_bus && !can_given) {
		snprintf(msg, len, "mode %s needs a CAN interface: --can IFACE or [can] iface", b->name);
		return -1;
	}
	return 0;
}

int config_build(const struct config_builder *b, struct server_config *out, char *msg, size_t len)
{
	/* built aside: the caller's config is written only if every check passes */
	struct server_config built, *c = &built;
	bool can_given = false;
	pam_config_defaults(c);
	if (apply_pass(b, c, NULL, NULL, msg, len) != 0 ||
	    apply_pass(b, c, "plant", NULL, msg, len) != 0 ||
	    pam_config_check_initial_state(c, msg, len) != 0)
		return -1;
	/* safety defaults depend on the rate and the plant */
	hil_core_safety_defaults(&c->safety, &c->params, 1.0 / c->rate_hz);
	if (apply_pass(b, c, "safety", NULL, msg, len) != 0 ||
	    pam_safety_config_validate(&c->safety, msg, len) != 0)
		return -1;
	/* the CAN scaling needs p_A and K of the plant unless [can] says otherwise */
	pam_can_config_default(&c->can);
	c->can.p_atm_Pa = c->params.pneu.p_atm_Pa;
	c->can.lever_K = c->params.manip.K;
	if (apply_pass(b, c, "can", &can_given, msg, len) != 0 ||
	    pam_config_check_threads(c, sysconf(_SC_NPROCESSORS_ONLN), msg, len) != 0 ||
	    check_mode_needs(c, can_given, msg, len) != 0)
		return -1;
	*out = built;
	return 0;
}

/* [server] [rt] [dds] [log] and [safety] enabled: the keys whose own
 * library has no describer */
static bool described_here(const struct pam_config_key *k)
{
	return strcmp(k->section, "plant") && strcmp(k->section, "can") &&
	       (strcmp(k->section, "safety") || !strcmp(k->key, "enabled"));
}

void config_describe(FILE *out)
{
	struct pam_config_key k;
	fprintf(out, "%-8s %-26s %-26s %-14s %s\n", "section", "key", "bounds", "default", "meaning");
	for (size_t i = 0; pam_config_key_at(i, &k) == 0; i++)
		if (described_here(&k))
			fprintf(out, "%-8s %-26s %-26s %-14s %s\n", k.section, k.key, k.bound,
				k.default_text, k.meaning);
	struct server_config d;
	pam_config_defaults(&d);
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
