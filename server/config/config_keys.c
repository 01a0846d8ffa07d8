/* config_keys.c - the keys of pamhild's own sections and the one listing of
 * every section's keys (server_config.h): [plant], [safety] and [can] come
 * from the tables beside their libraries. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "config_internal.h"
#include "pamhil_limits.h"

#define OFF(f) offsetof(struct server_config, f)
#define SEED_MAX 9223372036854775807.0 /* 2^63 - 1, checked exactly by the u64 parser */

static const struct own_key keys[] = {
	{"server", "mode", ST_ENUM, OFF(mode), 0, 2, 1, "sim|lockstep|rig", "", "sim: free-running real time; lockstep: one period per StepRequest; rig: CAN I/O", NULL},
	{"server", "rate_hz", ST_DOUBLE, OFF(rate_hz), 100, 10000, 1, NULL, "Hz", "plant and safety rate", NULL},
	{"server", "rig_id", ST_U32, OFF(rig_id), 0, PAMHIL_RIG_ID_MAX, 1, NULL, "", "key of every sample this server takes and gives", NULL},
	{"server", "duration_s", ST_DOUBLE, OFF(duration_s), 0, 1e7, 1, NULL, "s", "run time, 0: until SIGINT/SIGTERM", NULL},
	{"server", "overrun_policy", ST_ENUM, OFF(overrun), 0, 1, 1, "skip|catch-up", "", "after a missed period: skip it, or run it late", NULL},
	{"server", "status_hz", ST_DOUBLE, OFF(status_hz), 0.5, 100, 1, NULL, "Hz", "ServerStatus rate", NULL},
	{"server", "state_decimation", ST_U32, OFF(state_decimation), 1, 10000, 1, NULL, "", "publish every Nth PlantState (the recording has all)", NULL},
	{"server", "command_max_age_ms", ST_DOUBLE, OFF(command_max_age_s), 0, 60000, 1e-3, NULL, "ms", "reject commands older than this (source_time_ns, same clock); 0: off", NULL},
	{"server", "operator_force_max_N", ST_DOUBLE, OFF(operator_force_max_N), 0, PAMHIL_OPERATOR_FORCE_MAX_LIMIT_N, 1, NULL, "N", "|Q| bound of OperatorInput", NULL},
	{"server", "damper_always_on", ST_BOOL, OFF(damper_always_on), 0, 1, 1, NULL, "", "engage the hydraulic damper in every period (comparison runs)", NULL},
	{"server", "stimulus", ST_PATH, OFF(stimulus_path), 0, 0, 1, NULL, "", "CSV of a reference / operator-force profile over plant time ('' = none; docs/server.md)", NULL},
	{"server", "seed", ST_U64, OFF(seed), 0, SEED_MAX, 1, NULL, "", "seed of the sensor-noise fault's draws", "[0, 2^63)"},
	/* the upper bounds are the plant's (pam_config_check_initial_state) */
	{"server", "initial_x_m", ST_DOUBLE, OFF(initial_x_m), 0, INFINITY, 1, NULL, "m", "muscle contraction x to start from and to return to on a plant reset (at rest)", "[0, max_contraction L0] m"},
	{"server", "initial_pressure_MPa_gauge", ST_DOUBLE, OFF(initial_pressure_MPa_gauge), 0, INFINITY, 1, NULL, "MPa", "bladder pressure p - p_A to start from and to return to on a plant reset", "[0, p_S] MPa"},
	{"rt", "priority", ST_INT, OFF(priority), 1, 99, 1, NULL, "", "SCHED_FIFO priority of the RT thread", NULL},
	{"rt", "cpu", ST_INT, OFF(cpu), -1, 1023, 1, NULL, "", "core of the RT thread, -1: not pinned", NULL},
	{"rt", "comms_cpu", ST_INT, OFF(comms_cpu), -1, 1023, 1, NULL, "", "core of the DDS threads, -1: not pinned", NULL},
	{"rt", "comms_priority", ST_INT, OFF(comms_priority), 0, 98, 1, NULL, "", "SCHED_FIFO priority of the comms and publisher threads, 0: normal (below the RT thread's)", NULL},
	{"rt", "require_rt", ST_BOOL, OFF(require_rt), 0, 1, 1, NULL, "", "fail instead of running without SCHED_FIFO", NULL},
	{"rt", "lock_memory", ST_BOOL, OFF(lock_memory), 0, 1, 1, NULL, "", "mlockall(MCL_CURRENT|MCL_FUTURE)", NULL},
	{"rt", "warmup_periods", ST_U32, OFF(warmup_periods), 1, 100000, 1, NULL, "", "periods before the loop counts as steady (allocation probe)", NULL},
	{"rt", "lockstep_thread", ST_ENUM, OFF(lockstep_thread), 0, 1, 1, "dds|rt", "", "lockstep: dds runs a step on the DDS thread that received it (no hand-off), rt hands it to the RT thread", NULL},
	{"dds", "domain", ST_U32, OFF(domain), 0, PAMHIL_DOMAIN_MAX, 1, NULL, "", "DDS domain id", NULL},
	{"dds", "security", ST_PATH, OFF(security), 0, 0, 1, NULL, "", "DDS Security identity DIR/NAME made by pamhil-keys ('' = none; docs/security.md)", NULL},
	{"dds", "insecure", ST_BOOL, OFF(insecure), 0, 1, 1, NULL, "", "rig mode: run without DDS Security (said at start-up and in every ServerStatus)", NULL},
	{"log", "record", ST_PATH, OFF(record_path), 0, 0, 1, NULL, "", "recording of every period: CSV, or MCAP of every channel for a name ending in .mcap ('' = none)", NULL},
	{"log", "blackbox_s", ST_DOUBLE, OFF(blackbox_s), 0, 60, 1, NULL, "s", "black box: the last seconds of every channel kept in memory, written with each safety trip to record_dir (0 = off)", NULL},
	{"log", "blackbox_after_s", ST_DOUBLE, OFF(blackbox_after_s), 0, 60, 1, NULL, "s", "black box: seconds after a trip in its file", NULL},
	{"log", "record_dir", ST_PATH, OFF(record_dir), 0, 0, 1, NULL, "", "directory of the black-box files blackbox-<UTC time>-<cause>.mcap ('' = the working directory) and the only one ServerCommand RECORD_START writes in ('' = RECORD_START refused)", NULL},
	{"log", "verbosity", ST_INT, OFF(verbosity), 0, 2, 1, NULL, "", "0 quiet, 1 info, 2 debug", NULL},
	{"safety", "enabled", ST_BOOL, OFF(safety_enabled), 0, 1, 1, NULL, "", "run the safety monitors every period", NULL},
};
#define N_KEYS (sizeof keys / sizeof keys[0])

const struct own_key *config_own_key(size_t i)
{
	return i < N_KEYS ? &keys[i] : NULL;
}

const struct own_key *config_own_find(const char *section, const char *key)
{
	for (size_t i = 0; i < N_KEYS; i++)
		if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].key, key) == 0)
			return &keys[i];
	return NULL;
}

void pam_config_defaults(struct server_config *c)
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
	pam_safety_config_default(&c->safety, 1.0 / c->rate_hz);
	pam_can_config_default(&c->can);
}

const char *pam_config_sections(void)
{
	return "server rt dds log plant safety can";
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
	out->key = k->key;
	out->type = config_own_type(k);
	out->min = k->min;
	out->max = k->max;
	out->names = k->names;
	out->unit = k->unit;
	out->meaning = k->meaning;
	config_own_bound(k, out->bound, sizeof out->bound);
	config_own_value(defaults(), k, out->default_text, sizeof out->default_text);
}

static void from_plant(const struct pam_param_key *p, struct pam_config_key *out)
{
	out->section = "plant";
	out->key = p->name;
	out->alias = p->alias;
	out->type = p->numeric ? PAM_CONFIG_NUMBER : PAM_CONFIG_ENUM;
	out->min = p->lo;
	out->max = p->hi;
	out->min_open = p->lo_open;
	out->max_open = p->hi_open;
	out->names = p->choices;
	out->unit = p->unit;
	out->meaning = p->meaning;
	snprintf(out->bound, sizeof out->bound, "%s", p->bound);
	snprintf(out->default_text, sizeof out->default_text, "%s", p->value);
}

static void from_safety(const struct pam_safety_key_info *s, struct pam_config_key *out)
{
	out->section = "safety";
	snprintf(out->key_buf, sizeof out->key_buf, "%s", s->key);
	out->key = out->key_buf;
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
	out->key = k->key;
	out->type = types[k->type];
	out->min = k->lo;
	out->max = k->hi;
	if (k->type == PAM_CAN_KEY_ENUM) {
		snprintf(out->names_buf, sizeof out->names_buf, "%s", k->names);
		out->names = out->names_buf;
	}
	out->unit = k->unit;
	out->meaning = k->meaning;
	snprintf(out->bound, sizeof out->bound, "%s", k->bound);
	snprintf(out->default_text, sizeof out->default_text, "%s", k->value);
}

int pam_config_key_at(size_t i, struct pam_config_key *out)
{
	const struct server_config *d = defaults();
	memset(out, 0, sizeof *out);
	if (i < N_KEYS) {
		from_own(&keys[i], out);
		return 0;
	}
	i -= N_KEYS;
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
