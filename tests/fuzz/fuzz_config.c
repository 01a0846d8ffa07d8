/* fuzz_config.c - libFuzzer target: pamhild's configuration (server/pamhild/config.c
 * through libinih, and the [plant] [safety] [can] setters behind it).
 *
 * Input: an INI file, then optionally a NUL byte and command-line arguments
 * separated by NUL bytes, each as pamhild takes it: "--rate=500",
 * "--require-rt", or SECTION.KEY=VALUE for --set (docs/fuzzing.md). The INI
 * part goes through a memfd to config_builder_read_file(), the arguments to
 * config_builder_add() like pamhild.c does, then config_build().
 *
 * Checked (abort = crash):
 *  - every error message is one NUL-terminated line that names where the
 *    value came from (file:line or the flag) and the key (or the unknown
 *    section), or is one of the cross-checks that name their keys;
 *  - a failed config_build() leaves the caller's struct untouched;
 *  - a failed config_builder_add() / pam_params_set() / pam_safety_config_set()
 *    / pam_can_config_set() changes nothing (their documented contracts);
 *  - a build is a function of its input: twice gives the same bytes / message;
 *  - an accepted config is within every documented bound, and what
 *    `pamhild --print-config` prints is accepted again with the same values
 *    (unless a command-line value holds what no INI line can: a newline,
 *    leading or trailing blanks, an inline comment).
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "backends.h"
#include "config.h"
#include "fuzz_check.h"

#define MSG_CAP 512
#define ARGS_MAX 32

static int ini_fd = -1;
static char ini_path[64];
static long n_cpus;

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	ini_fd = memfd_create("fuzz_config.ini", 0);
	if (ini_fd < 0) {
		perror("fuzz_config: memfd_create");
		exit(1);
	}
	snprintf(ini_path, sizeof ini_path, "/proc/self/fd/%d", ini_fd);
	n_cpus = sysconf(_SC_NPROCESSORS_ONLN);
	return 0;
}

static void write_ini(const char *text, size_t len)
{
	FUZZ_CHECK(ftruncate(ini_fd, 0) == 0, "ftruncate: %s", strerror(errno));
	size_t done = 0;
	while (done < len) {
		ssize_t w = pwrite(ini_fd, text + done, len - done, (off_t)done);
		FUZZ_CHECK(w > 0, "pwrite: %s", strerror(errno));
		done += (size_t)w;
	}
}

static bool builder_has_newline(const struct config_builder *b)
{
	for (unsigned i = 0; i < b->n; i++)
		if (strchr(b->e[i].section, '\n') || strchr(b->e[i].key, '\n') ||
		    strchr(b->e[i].value, '\n'))
			return true;
	return false;
}

/* One line, unless a value it quotes brought a newline from the command line
 * (arg: the argument being added, or NULL). */
static void check_message_arg(const char *msg, const struct config_builder *b, const char *arg,
			      const char *what)
{
	if (builder_has_newline(b) || (arg && strchr(arg, '\n')))
		FUZZ_CHECK(memchr(msg, '\0', MSG_CAP) != NULL, "%s: message not terminated", what);
	else
		FUZZ_CHECK(fuzz_msg_is_one_line(msg, MSG_CAP), "%s: not one line: '%.*s'", what,
			   MSG_CAP, msg);
}

static void check_message(const char *msg, const struct config_builder *b, const char *what)
{
	check_message_arg(msg, b, NULL, what);
}

static void check_builder(const struct config_builder *b)
{
	FUZZ_CHECK(b->n <= CONFIG_MAX_ENTRIES, "builder holds %u entries", b->n);
	for (unsigned i = 0; i < b->n; i++) {
		const struct config_entry *e = &b->e[i];
		FUZZ_CHECK(memchr(e->section, '\0', sizeof e->section) &&
				   memchr(e->key, '\0', sizeof e->key) &&
				   memchr(e->value, '\0', sizeof e->value) &&
				   memchr(e->origin, '\0', sizeof e->origin),
			   "entry %u not NUL-terminated", i);
	}
}

/* An error of config_build() names an entry (its origin and key) or is a
 * cross-check that names its own keys. */
static void check_build_error(const char *msg, const struct config_builder *b)
{
	check_message(msg, b, "config_build");
	for (unsigned i = 0; i < b->n; i++) {
		char section[40];
		snprintf(section, sizeof section, "[%s]", b->e[i].section);
		/* the key, or for an unknown section the section */
		if (strstr(msg, b->e[i].origin) &&
		    (strstr(msg, b->e[i].key) || strstr(msg, section)))
			return;
	}
	static const char *const cross[] = {
		"safety.",        /* pam_safety_config_validate: safety.<key> = ... */
		"[can] ",         /* pam_can_config_validate: [can] <key> ... */
		"[rt] cpu = ",    /* cores of this machine */
		"mode rig needs", /* rig mode without [can] iface */
		"mode rig refuses", /* rig mode without [dds] security or insecure */
	};
	for (size_t i = 0; i < sizeof cross / sizeof cross[0]; i++)
		if (strncmp(msg, cross[i], strlen(cross[i])) == 0)
			return;
	FUZZ_CHECK(0, "config_build error names no key: '%s'", msg);
}

/* pamhild's --set split: 1 if the argument is not SECTION.KEY=VALUE
 * (pamhild prints usage, nothing added), else what adding it gives. */
static int add_set(struct config_builder *b, const char *arg, char *msg)
{
	const char *dot = strchr(arg, '.'), *eq = strchr(arg, '=');
	if (dot == NULL || eq == NULL || dot > eq || dot == arg || eq == dot + 1)
		return 1;
	unsigned before = b->n;
	int rc = config_builder_add_set(b, arg, msg, MSG_CAP);
	FUZZ_CHECK(rc == 0 || b->n == before, "a refused --set added an entry");
	return rc;
}

/* pamhild.c's named flags: flag, section, key, fixed value (no-argument flags). */
static const struct {
	const char *flag, *section, *key, *fixed;
} flags[] = {
	{"--mode", "server", "mode", NULL},
	{"--rate", "server", "rate_hz", NULL},
	{"--rig-id", "server", "rig_id", NULL},
	{"--domain", "dds", "domain", NULL},
	{"--cpu", "rt", "cpu", NULL},
	{"--priority", "rt", "priority", NULL},
	{"--duration", "server", "duration_s", NULL},
	{"--record", "log", "record", NULL},
	{"--can", "can", "iface", NULL},
	{"--require-rt", "rt", "require_rt", "true"},
	{"--quiet", "log", "verbosity", "0"},
	{"--verbose", "log", "verbosity", "2"},
};

/* 0 added, 1 not a valid argument (pamhild prints usage), -1 add failed. */
static int add_arg(struct config_builder *b, const char *arg, char *msg)
{
	if (strncmp(arg, "--", 2) != 0)
		return add_set(b, arg, msg);
	for (size_t i = 0; i < sizeof flags / sizeof flags[0]; i++) {
		size_t n = strlen(flags[i].flag);
		if (strncmp(arg, flags[i].flag, n) != 0)
			continue;
		if (flags[i].fixed && arg[n] == '\0')
			return config_builder_add(b, flags[i].section, flags[i].key, flags[i].fixed,
						  flags[i].flag, msg, MSG_CAP);
		if (!flags[i].fixed && arg[n] == '=')
			return config_builder_add(b, flags[i].section, flags[i].key, arg + n + 1,
						  flags[i].flag, msg, MSG_CAP);
	}
	if (strncmp(arg, "--set=", 6) == 0)
		return add_set(b, arg + 6, msg);
	return 1;
}

/* The setters' own contract: a rejected value changes nothing. */
static void check_setters(const struct config_builder *b)
{
	for (unsigned i = 0; i < b->n; i++) {
		const struct config_entry *e = &b->e[i];
		char msg[MSG_CAP];
		memset(msg, 0x5a, sizeof msg);
		if (!strcmp(e->section, "plant")) {
			struct pam_params p, before;
			struct pam_error err;
			pam_params_table5(&p);
			before = p;
			memset(err.msg, 0x5a, sizeof err.msg);
			if (pam_params_set(&p, e->key, e->value, &err) != PAM_OK) {
				FUZZ_CHECK(memcmp(&p, &before, sizeof p) == 0,
					   "pam_params_set(%s) failed but changed the params", e->key);
				FUZZ_CHECK(memchr(err.msg, '\0', sizeof err.msg), "pam_params_set msg");
			} else {
				FUZZ_CHECK(pam_params_validate(&p, &err) == PAM_OK,
					   "pam_params_set(%s = %s) accepted an invalid set: %s", e->key,
					   e->value, err.msg);
			}
		} else if (!strcmp(e->section, "safety") && strcmp(e->key, "enabled")) {
			struct pam_safety_config s, before;
			pam_safety_config_default(&s, 1e-3);
			before = s;
			if (pam_safety_config_set(&s, e->key, e->value, msg, sizeof msg) != 0) {
				FUZZ_CHECK(memcmp(&s, &before, sizeof s) == 0,
					   "pam_safety_config_set(%s) failed but changed the config", e->key);
				check_message(msg, b, "pam_safety_config_set");
			}
		} else if (!strcmp(e->section, "can")) {
			struct pam_can_config c, before;
			pam_can_config_default(&c);
			before = c;
			if (pam_can_config_set(&c, e->key, e->value, msg, sizeof msg) != 0) {
				FUZZ_CHECK(memcmp(&c, &before, sizeof c) == 0,
					   "pam_can_config_set(%s) failed but changed the config", e->key);
				check_message(msg, b, "pam_can_config_set");
			}
		}
	}
}

static void check_bounds(const struct server_config *c)
{
	const struct hil_backend_ops *mode = pamhild_backend_for_mode(c->mode);
	FUZZ_CHECK(mode != NULL, "mode %d", (int)c->mode);
	FUZZ_CHECK(c->rate_hz >= 100 && c->rate_hz <= 10000, "rate_hz %g", c->rate_hz);
	FUZZ_CHECK(c->rig_id <= 65535, "rig_id %u", c->rig_id);
	FUZZ_CHECK(c->duration_s >= 0 && c->duration_s <= 1e7, "duration_s %g", c->duration_s);
	FUZZ_CHECK(c->overrun == OVERRUN_SKIP || c->overrun == OVERRUN_CATCH_UP, "overrun %d",
		   (int)c->overrun);
	FUZZ_CHECK(c->status_hz >= 0.5 && c->status_hz <= 100, "status_hz %g", c->status_hz);
	FUZZ_CHECK(c->state_decimation >= 1 && c->state_decimation <= 10000, "state_decimation %u",
		   c->state_decimation);
	FUZZ_CHECK(c->command_max_age_s >= 0 && c->command_max_age_s <= 60, "command_max_age_s %g",
		   c->command_max_age_s);
	FUZZ_CHECK(c->operator_force_max_N >= 0 && c->operator_force_max_N <= 10000,
		   "operator_force_max_N %g", c->operator_force_max_N);
	FUZZ_CHECK(c->priority >= 1 && c->priority <= 99, "priority %d", c->priority);
	FUZZ_CHECK(c->cpu >= -1 && c->cpu < n_cpus, "cpu %d", c->cpu);
	FUZZ_CHECK(c->comms_cpu >= -1 && c->comms_cpu < n_cpus, "comms_cpu %d", c->comms_cpu);
	FUZZ_CHECK(c->warmup_periods >= 1 && c->warmup_periods <= 100000, "warmup_periods %u",
		   c->warmup_periods);
	FUZZ_CHECK(c->domain <= 232, "domain %u", c->domain);
	FUZZ_CHECK(memchr(c->record_path, '\0', sizeof c->record_path), "record path unterminated");
	FUZZ_CHECK(c->verbosity >= 0 && c->verbosity <= 2, "verbosity %d", c->verbosity);

	struct pam_error err;
	FUZZ_CHECK(pam_params_validate(&c->params, &err) == PAM_OK, "params: %s", err.msg);
	char msg[MSG_CAP];
	FUZZ_CHECK(pam_safety_config_validate(&c->safety, msg, sizeof msg) == 0, "safety: %s", msg);
	/* the safety layer runs at the server's rate, on the plant's model */
	FUZZ_CHECK(c->safety.period_s == 1.0 / c->rate_hz, "safety period %g vs rate %g",
		   c->safety.period_s, c->rate_hz);
	FUZZ_CHECK(c->safety.model.K == c->params.manip.K, "safety K %g vs plant K %g",
		   c->safety.model.K, c->params.manip.K);
	if (mode != NULL && mode->has_can_bus)
		FUZZ_CHECK(pam_can_config_validate(&c->can, msg, sizeof msg) == 0, "can: %s", msg);
}

static bool close_to(double a, double b)
{
	/* config_print writes %g: 6 significant digits */
	return a == b || fabs(a - b) <= 1e-5 * fmax(fabs(a), fabs(b));
}

/* A command-line value that no INI line can hold: control characters,
 * leading or trailing blanks (inih strips them), an inline comment. */
static bool ini_cannot_hold(const char *v)
{
	size_t n = strlen(v);
	if (n && (v[0] == ' ' || v[0] == '\t' || v[n - 1] == ' ' || v[n - 1] == '\t'))
		return true;
	for (size_t i = 0; i < n; i++) {
		unsigned char ch = (unsigned char)v[i];
		if ((ch < 0x20 && ch != '\t') || ch == 0x7f)
			return true;
		if (ch == ';' && (i == 0 || v[i - 1] == ' ' || v[i - 1] == '\t'))
			return true;
	}
	return false;
}

/* `pamhild --print-config` output must load again, to the same values. */
static void check_print_round_trip(const struct server_config *c)
{
	static char text[1 << 16];
	FILE *f = fmemopen(text, sizeof text, "w");
	FUZZ_CHECK(f != NULL, "fmemopen");
	config_print(c, f);
	long len = ftell(f);
	fclose(f);
	FUZZ_CHECK(len > 0 && (size_t)len < sizeof text, "config_print wrote %ld bytes", len);
	write_ini(text, (size_t)len);

	static struct config_builder b2;
	static struct server_config c2;
	char msg[MSG_CAP];
	config_builder_init(&b2);
	FUZZ_CHECK(config_builder_read_file(&b2, ini_path, msg, sizeof msg) == 0,
		   "printed config does not read back: %s\n---\n%s---", msg, text);
	FUZZ_CHECK(config_build(&b2, &c2, msg, sizeof msg) == 0,
		   "printed config is rejected: %s\n---\n%s---", msg, text);
	FUZZ_CHECK(c2.mode == c->mode && c2.rig_id == c->rig_id && c2.overrun == c->overrun &&
			   c2.state_decimation == c->state_decimation &&
			   c2.damper_always_on == c->damper_always_on && c2.priority == c->priority &&
			   c2.cpu == c->cpu && c2.comms_cpu == c->comms_cpu &&
			   c2.require_rt == c->require_rt && c2.lock_memory == c->lock_memory &&
			   c2.warmup_periods == c->warmup_periods && c2.domain == c->domain &&
			   c2.verbosity == c->verbosity && c2.safety_enabled == c->safety_enabled,
		   "printed config reads back with other exact values\n---\n%s---", text);
	FUZZ_CHECK(close_to(c2.rate_hz, c->rate_hz) && close_to(c2.duration_s, c->duration_s) &&
			   close_to(c2.status_hz, c->status_hz) &&
			   close_to(c2.command_max_age_s, c->command_max_age_s) &&
			   close_to(c2.operator_force_max_N, c->operator_force_max_N) &&
			   close_to(c2.params.manip.load_kg, c->params.manip.load_kg) &&
			   close_to(c2.params.manip.K, c->params.manip.K) &&
			   close_to(c2.params.muscle.L0_m, c->params.muscle.L0_m),
		   "printed config reads back with other values\n---\n%s---", text);
	const struct pam_muscle *m = &c->params.muscle, *m2 = &c2.params.muscle;
	FUZZ_CHECK(strcmp(m->name, m2->name) == 0 && close_to(m->D0_m, m2->D0_m) &&
			   close_to(m->alpha0_rad, m2->alpha0_rad) && close_to(m->r_m, m2->r_m) &&
			   close_to(m->q_N_per_m, m2->q_N_per_m) &&
			   close_to(m->max_contraction, m2->max_contraction),
		   "printed config reads back with another muscle\n---\n%s---", text);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct config_builder b;
	static struct server_config cfg, cfg2, pattern;
	char msg[MSG_CAP];

	/* INI text up to the first NUL, then NUL-separated arguments */
	const uint8_t *nul = memchr(data, '\0', size);
	size_t ini_len = nul ? (size_t)(nul - data) : size;
	write_ini((const char *)data, ini_len);

	config_builder_init(&b);
	memset(msg, 0x5a, sizeof msg);
	if (config_builder_read_file(&b, ini_path, msg, sizeof msg) != 0) {
		check_builder(&b);
		check_message(msg, &b, "config_builder_read_file");
		FUZZ_CHECK(strncmp(msg, ini_path, strlen(ini_path)) == 0,
			   "file error does not name the file: '%s'", msg);
		return 0; /* pamhild exits here */
	}
	check_builder(&b);

	static char args[1 << 16];
	size_t args_len = nul ? size - ini_len - 1 : 0;
	if (args_len >= sizeof args)
		args_len = sizeof args - 1;
	if (args_len)
		memcpy(args, nul + 1, args_len);
	args[args_len] = '\0';
	unsigned nargs = 0;
	for (char *a = args; nul && a <= args + args_len && nargs < ARGS_MAX; a += strlen(a) + 1) {
		if (*a == '\0')
			continue;
		unsigned before = b.n;
		memset(msg, 0x5a, sizeof msg);
		int rc = add_arg(&b, a, msg);
		if (rc < 0) {
			FUZZ_CHECK(b.n == before, "a failed add left an entry (%u -> %u)", before, b.n);
			check_message_arg(msg, &b, a, "config_builder_add");
			return 0; /* pamhild exits here */
		}
		if (rc > 0)
			continue; /* pamhild would print its usage; go on with the rest */
		FUZZ_CHECK(b.n == before + 1, "an add made %u entries", b.n - before);
		nargs++;
	}
	check_builder(&b);
	check_setters(&b);

	/* a failed build must not leave a half-built config behind */
	memset(&pattern, 0xa5, sizeof pattern);
	cfg = pattern;
	memset(msg, 0x5a, sizeof msg);
	int rc = config_build(&b, &cfg, msg, sizeof msg);
	char msg2[MSG_CAP];
	memset(msg2, 0x5a, sizeof msg2);
	cfg2 = pattern;
	int rc2 = config_build(&b, &cfg2, msg2, sizeof msg2);
	FUZZ_CHECK(rc == rc2, "config_build gave %d, then %d", rc, rc2);
	if (rc != 0) {
		FUZZ_CHECK(rc == -1, "config_build returned %d", rc);
		FUZZ_CHECK(memcmp(&cfg, &pattern, sizeof cfg) == 0,
			   "config_build failed (%s) but wrote into the config", msg);
		check_build_error(msg, &b);
		FUZZ_CHECK(strcmp(msg, msg2) == 0, "two messages: '%s' / '%s'", msg, msg2);
		return 0;
	}
	FUZZ_CHECK(memcmp(&cfg, &cfg2, sizeof cfg) == 0, "config_build is not repeatable");
	check_bounds(&cfg);
	for (unsigned i = 0; i < b.n; i++)
		if (ini_cannot_hold(b.e[i].value))
			return 0; /* config_print cannot write it back (docs/fuzzing.md) */
	check_print_round_trip(&cfg);
	return 0;
}
