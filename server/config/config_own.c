/* config_own.c - the keys of pamhild's own sections ([server] [rt] [dds]
 * [log], [safety] enabled): the table, pamhild's defaults, and each value's
 * parser and bound (config_internal.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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

