/* safety_config.c - the safety configuration: defaults for a rate (the
 * figures docs/safety.md justifies), range checks, and the text interface
 * the server's INI [safety] section goes through (set / get / describe).
 * Called at start-up, not per period, but kept RT-SAFE anyway: no
 * allocation, no I/O, no locks (strtod / snprintf on short strings;
 * tests/unit/safety counts malloc to show it).
 */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "safety_internal.h"

/* ---- defaults ---- */

/* Table 5 manipulator; the server overwrites cfg->model from its plant. */
#define DEFAULT_K 5.0
#define DEFAULT_MOVING_KG 10.0
#define DEFAULT_LOAD_KG 30.0
#define DEFAULT_H_N_S_PER_M 1000.0
#define DEFAULT_X_MAX_M (0.25 * 1.4) /* FESTO contraction limit 25 % of L0 */
#define DEFAULT_P_ATM_PA 1.0e5
#define DEFAULT_P_SUPPLY_PA 0.7e6 /* absolute (model-notes.md) */

void pam_safety_config_default(struct pam_safety_config *cfg, double period_s)
{
	memset(cfg, 0, sizeof *cfg);
	cfg->period_s = period_s;

	cfg->model.K = DEFAULT_K;
	cfg->model.moving_kg = DEFAULT_MOVING_KG;
	cfg->model.nominal_load_kg = DEFAULT_LOAD_KG;
	cfg->model.h_N_s_per_m = DEFAULT_H_N_S_PER_M;
	cfg->model.inertia_factor = 1.0; /* the "paper" reading, mu = 1 */
	cfg->model.g_m_s2 = 9.8;
	cfg->model.x_max_m = DEFAULT_X_MAX_M;
	cfg->model.p_supply_Pa = DEFAULT_P_SUPPLY_PA;
	cfg->p_atm_Pa = DEFAULT_P_ATM_PA;

	/* 3.0 m/s: 21 % above the fastest normal arm speed (2.475 m/s lifting),
	 * half the undamped separation peak (5.9 m/s). 1 ms of debounce. */
	cfg->overspeed_enabled = true;
	cfg->v_max_m_s = 3.0;
	cfg->overspeed_debounce = safety_periods_for(1.0e-3, period_s);

	/* A separation must be caught in the first period (the arm gains
	 * 0.735 m/s per ms): no debounce; the thresholds carry the margin. */
	cfg->separation_enabled = true;
	cfg->separation_drop_kg = 10.0;
	cfg->separation_accel_m_s2 = 300.0;
	cfg->separation_debounce = 1;
	cfg->separation_baseline_tau_s = 2.0;
	cfg->separation_stop_margin_m = 2.0e-3;
	cfg->separation_rest_speed_m_s = 0.05;
	cfg->separation_rest_time_s = 0.5;

	cfg->watchdog_enabled = true;
	cfg->watchdog_timeout_s = fmax(0.1, 5.0 * period_s);

	cfg->limits_enabled = true;
	cfg->p_max_Pa = NAN; /* auto: p_S + 0.05 MPa (0.65 MPa gauge for Table 5) */
	cfg->stroke_margin_m = 0.02;
	cfg->stroke_speed_m_s = 0.1;
	cfg->arm_min_m = -0.05;
	cfg->arm_max_m = NAN; /* auto: K x_max + 0.05 m (1.8 m for Table 5) */

	cfg->can_enabled = true;
	cfg->residual_enabled = true;
	cfg->residual_max_m = 5.0e-3;
	cfg->residual_debounce = safety_periods_for(0.02, period_s);

	/* Load separation: damper (the peak) + HOLD (no more air in, but the
	 * air that holds the arm stays: EXHAUST would drop it). */
	cfg->actions[PAM_CAUSE_LOAD_SEPARATION] = PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD;
	/* Over-speed alone: brake, leave the controller in charge. */
	cfg->actions[PAM_CAUSE_OVERSPEED] = PAM_ACTION_DAMPER;
	/* Near the upper stop and fast: brake and stop the flow. */
	cfg->actions[PAM_CAUSE_STROKE_LIMIT] = PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD;
	cfg->actions[PAM_CAUSE_PRESSURE_LIMIT] = PAM_ACTION_VALVE_HOLD;
	cfg->actions[PAM_CAUSE_POSITION_LIMIT] = PAM_ACTION_VALVE_HOLD;
	/* Nobody (trustworthy) in charge: safe command, ignore the rest. */
	cfg->actions[PAM_CAUSE_WATCHDOG] = PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS;
	cfg->actions[PAM_CAUSE_CAN_HEARTBEAT] = PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS;
	cfg->actions[PAM_CAUSE_CAN_BUS_OFF] = PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS;
	cfg->actions[PAM_CAUSE_CAN_ERROR_PASSIVE] = PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS;
	cfg->actions[PAM_CAUSE_CAN_STALE_PDO] = PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS;
	cfg->actions[PAM_CAUSE_RESIDUAL] = PAM_ACTION_VALVE_SAFE | PAM_ACTION_BLOCK_COMMANDS;
	cfg->safe_valve_mode = PAM_SAFETY_VALVE_HOLD;
	cfg->safe_valve_u = 0.0;
}

/* ---- the key table ---- */

enum key_type {
	KEY_BOOL,
	KEY_DOUBLE,
	KEY_UINT,
	KEY_GAUGE_MPA, /* stored as absolute Pa: value * 1e6 + p_atm */
};

struct key_def {
	const char *name;
	enum key_type type;
	size_t offset;
	double min, max;
	bool min_open, max_open; /* (min, ... / ..., max) */
	const char *unit;
	const char *help;
	bool auto_ok;            /* "auto" (NaN) derives the value from the model */
};

#define OFF(field) offsetof(struct pam_safety_config, field)

static const struct key_def keys[] = {
	{"overspeed_enabled", KEY_BOOL, OFF(overspeed_enabled), 0, 1, false, false, "",
	 "arm over-speed monitor on", false},
	{"v_max_m_s", KEY_DOUBLE, OFF(v_max_m_s), 0, 50, true, false, "m/s",
	 "bound on |X_M'| = K |x'|", false},
	{"overspeed_debounce", KEY_UINT, OFF(overspeed_debounce), 1, 1e6, false, false, "periods",
	 "consecutive periods over v_max before a trip", false},
	{"separation_enabled", KEY_BOOL, OFF(separation_enabled), 0, 1, false, false, "",
	 "load-separation monitor on", false},
	{"separation_drop_kg", KEY_DOUBLE, OFF(separation_drop_kg), 0, 1000, true, false, "kg",
	 "drop of the load estimate below its baseline that means lost", false},
	{"separation_accel_m_s2", KEY_DOUBLE, OFF(separation_accel_m_s2), 0, 1e5, false, false,
	 "m/s^2", "upward arm acceleration that means lost (0 = off)", false},
	{"separation_debounce", KEY_UINT, OFF(separation_debounce), 1, 1e6, false, false, "periods",
	 "consecutive periods before a trip", false},
	{"separation_baseline_tau_s", KEY_DOUBLE, OFF(separation_baseline_tau_s), 0, 1000, true,
	 false, "s", "time constant of the tracked load baseline", false},
	{"separation_stop_margin_m", KEY_DOUBLE, OFF(separation_stop_margin_m), 0, 0.1, false, false,
	 "m", "no force balance within this of x = 0 and x_max", false},
	{"separation_rest_speed_m_s", KEY_DOUBLE, OFF(separation_rest_speed_m_s), 0, 10, true, false,
	 "m/s", "|X_M'| below this is at rest (separation cause gone)", false},
	{"separation_rest_time_s", KEY_DOUBLE, OFF(separation_rest_time_s), 0, 60, false, false, "s",
	 "... for this long", false},
	{"watchdog_enabled", KEY_BOOL, OFF(watchdog_enabled), 0, 1, false, false, "",
	 "command watchdog on (armed by the first valid command)", false},
	{"watchdog_timeout_s", KEY_DOUBLE, OFF(watchdog_timeout_s), 0, 60, true, false, "s",
	 "age of the last valid ValveCommand that trips", false},
	{"limits_enabled", KEY_BOOL, OFF(limits_enabled), 0, 1, false, false, "",
	 "pressure, stroke and arm-position limits on", false},
	{"p_max_MPa_gauge", KEY_GAUGE_MPA, OFF(p_max_Pa), 0, 2, true, false, "MPa gauge",
	 "bladder pressure bound (auto: supply + 0.05 MPa)", true},
	{"stroke_margin_m", KEY_DOUBLE, OFF(stroke_margin_m), 0, 1, false, false, "m",
	 "trip when x > x_max - margin ...", false},
	{"stroke_speed_m_s", KEY_DOUBLE, OFF(stroke_speed_m_s), 0, 10, false, false, "m/s",
	 "... while x' is above this (muscle)", false},
	{"arm_min_m", KEY_DOUBLE, OFF(arm_min_m), -10, 10, false, false, "m", "lowest X_M", false},
	{"arm_max_m", KEY_DOUBLE, OFF(arm_max_m), -10, 10, false, false, "m",
	 "highest X_M (auto: K x_max + 0.05 m)", true},
	{"can_enabled", KEY_BOOL, OFF(can_enabled), 0, 1, false, false, "",
	 "CAN heartbeat / bus-off / error-passive / stale-PDO trip (rig mode)", false},
	{"residual_enabled", KEY_BOOL, OFF(residual_enabled), 0, 1, false, false, "",
	 "rig residual (measured - twin) monitor on", false},
	{"residual_max_m", KEY_DOUBLE, OFF(residual_max_m), 0, 1, true, false, "m",
	 "bound on |x measured - x twin|", false},
	{"residual_debounce", KEY_UINT, OFF(residual_debounce), 1, 1e6, false, false, "periods",
	 "consecutive periods over residual_max", false},
};
#define KEY_COUNT (sizeof keys / sizeof keys[0])
#define ACTIONS_PREFIX "actions."

static const struct key_def *find_key(const char *name)
{
	for (size_t i = 0; i < KEY_COUNT; i++)
		if (strcmp(keys[i].name, name) == 0)
			return &keys[i];
	return NULL;
}

static int format_bound(const struct key_def *k, char *buf, size_t len)
{
	if (k->type == KEY_BOOL)
		return snprintf(buf, len, "true|false");
	return snprintf(buf, len, "%s%c%.10g, %.10g%c%s%s", k->auto_ok ? "auto|" : "",
			k->min_open ? '(' : '[', k->min, k->max, k->max_open ? ')' : ']',
			k->unit[0] ? " " : "", k->unit);
}

static bool in_bound(const struct key_def *k, double v)
{
	if (!isfinite(v))
		return false;
	if (k->min_open ? !(v > k->min) : !(v >= k->min))
		return false;
	return k->max_open ? v < k->max : v <= k->max;
}

static int parse_double(const char *text, double *out)
{
	char *end;
	errno = 0;
	double v = strtod(text, &end);
	if (end == text || errno == ERANGE)
		return -1;
	while (*end == ' ' || *end == '\t')
		end++;
	if (*end != '\0' || !isfinite(v))
		return -1;
	*out = v;
	return 0;
}

static int parse_bool(const char *text, bool *out)
{
	static const char *const yes[] = {"true", "1", "yes", "on"};
	static const char *const no[] = {"false", "0", "no", "off"};
	for (size_t i = 0; i < 4; i++) {
		if (strcmp(text, yes[i]) == 0) {
			*out = true;
			return 0;
		}
		if (strcmp(text, no[i]) == 0) {
			*out = false;
			return 0;
		}
	}
	return -1;
}

/* "hold" | "exhaust" | "fill" | "prop:U", U in [-1, 1] */
static int parse_safe_valve(const char *text, int *mode, double *u)
{
	if (strcmp(text, "hold") == 0) {
		*mode = PAM_SAFETY_VALVE_HOLD;
		*u = 0.0;
	} else if (strcmp(text, "exhaust") == 0) {
		*mode = PAM_SAFETY_VALVE_EXHAUST;
		*u = 0.0;
	} else if (strcmp(text, "fill") == 0) {
		*mode = PAM_SAFETY_VALVE_FILL;
		*u = 0.0;
	} else if (strncmp(text, "prop:", 5) == 0) {
		double v;
		if (parse_double(text + 5, &v) != 0 || v < -1.0 || v > 1.0)
			return -1;
		*mode = PAM_SAFETY_VALVE_PROPORTIONAL;
		*u = v;
	} else {
		return -1;
	}
	return 0;
}

static int format_safe_valve(int mode, double u, char *buf, size_t len)
{
	switch (mode) {
	case PAM_SAFETY_VALVE_HOLD:
		return snprintf(buf, len, "hold");
	case PAM_SAFETY_VALVE_EXHAUST:
		return snprintf(buf, len, "exhaust");
	case PAM_SAFETY_VALVE_FILL:
		return snprintf(buf, len, "fill");
	case PAM_SAFETY_VALVE_PROPORTIONAL:
		return snprintf(buf, len, "prop:%.6g", u);
	}
	return snprintf(buf, len, "invalid(%d)", mode);
}

static enum pam_trip_cause actions_key_cause(const char *key)
{
	size_t n = strlen(ACTIONS_PREFIX);
	if (strncmp(key, ACTIONS_PREFIX, n) != 0)
		return PAM_CAUSE_COUNT;
	enum pam_trip_cause c = pam_trip_cause_from_name(key + n);
	return c == PAM_CAUSE_NONE ? PAM_CAUSE_COUNT : c;
}

static int set_safe_valve(struct pam_safety_config *cfg, const char *value, char *msg,
			  size_t msglen)
{
	if (parse_safe_valve(value, &cfg->safe_valve_mode, &cfg->safe_valve_u) != 0) {
		snprintf(msg, msglen,
			 "safety.safe_valve = \"%s\": must be hold, exhaust, fill or prop:U with U in [-1, 1]",
			 value);
		return -1;
	}
	return 0;
}

static int set_actions(struct pam_safety_config *cfg, enum pam_trip_cause cause, const char *key,
		       const char *value, char *msg, size_t msglen)
{
	uint32_t actions;
	if (pam_safety_actions_parse(value, &actions) != 0) {
		snprintf(msg, msglen,
			 "safety.%s = \"%s\": must be none or a list of damper, hold, safe, block",
			 key, value);
		return -1;
	}
	cfg->actions[cause] = actions;
	return 0;
}

static int set_keyed(struct pam_safety_config *cfg, const struct key_def *k, const char *value,
		     char *msg, size_t msglen)
{
	char bound[64];
	format_bound(k, bound, sizeof bound);
	char *field = (char *)cfg + k->offset;
	if (k->type == KEY_BOOL) {
		bool b;
		if (parse_bool(value, &b) != 0) {
			snprintf(msg, msglen, "safety.%s = \"%s\": must be true or false", k->name, value);
			return -1;
		}
		memcpy(field, &b, sizeof b);
		return 0;
	}
	double v;
	if (k->auto_ok && strcmp(value, "auto") == 0) {
		v = NAN;
		memcpy(field, &v, sizeof v);
		return 0;
	}
	if (parse_double(value, &v) != 0 || !in_bound(k, v) ||
	    (k->type == KEY_UINT && v != floor(v))) {
		snprintf(msg, msglen, "safety.%s = \"%s\": must be %s%s in %s", k->name, value,
			 k->type == KEY_UINT ? "an integer" : "a number",
			 k->type == KEY_GAUGE_MPA ? " (gauge)" : "", bound);
		return -1;
	}
	if (k->type == KEY_UINT) {
		uint32_t u = (uint32_t)v;
		memcpy(field, &u, sizeof u);
	} else if (k->type == KEY_GAUGE_MPA) {
		double pa = v * 1.0e6 + cfg->p_atm_Pa;
		memcpy(field, &pa, sizeof pa);
	} else {
		memcpy(field, &v, sizeof v);
	}
	return 0;
}

int pam_safety_config_set(struct pam_safety_config *cfg, const char *key, const char *value,
			  char *msg, size_t msglen)
{
	if (msglen > 0)
		msg[0] = '\0';
	if (key == NULL || value == NULL) {
		snprintf(msg, msglen, "safety: key and value are required");
		return -1;
	}
	if (strcmp(key, "safe_valve") == 0)
		return set_safe_valve(cfg, value, msg, msglen);
	enum pam_trip_cause cause = actions_key_cause(key);
	if (cause != PAM_CAUSE_COUNT)
		return set_actions(cfg, cause, key, value, msg, msglen);
	const struct key_def *k = find_key(key);
	if (k == NULL) {
		snprintf(msg, msglen, "safety.%s: unknown key (docs/safety.md lists the keys)",
			 key);
		return -1;
	}
	return set_keyed(cfg, k, value, msg, msglen);
}

int pam_safety_config_get(const struct pam_safety_config *cfg, const char *key, char *buf,
			  size_t buflen)
{
	if (key == NULL)
		return -1;
	if (strcmp(key, "safe_valve") == 0)
		return format_safe_valve(cfg->safe_valve_mode, cfg->safe_valve_u, buf, buflen) < 0 ? -1 : 0;
	enum pam_trip_cause cause = actions_key_cause(key);
	if (cause != PAM_CAUSE_COUNT)
		return pam_safety_actions_format(cfg->actions[cause], buf, buflen) < 0 ? -1 : 0;
	const struct key_def *k = find_key(key);
	if (k == NULL)
		return -1;
	const char *field = (const char *)cfg + k->offset;
	int n = -1;
	switch (k->type) {
	case KEY_BOOL: {
		bool b;
		memcpy(&b, field, sizeof b);
		n = snprintf(buf, buflen, "%s", b ? "true" : "false");
		break;
	}
	case KEY_UINT: {
		uint32_t u;
		memcpy(&u, field, sizeof u);
		n = snprintf(buf, buflen, "%u", u);
		break;
	}
	case KEY_GAUGE_MPA: {
		double pa;
		memcpy(&pa, field, sizeof pa);
		n = isnan(pa) ? snprintf(buf, buflen, "auto")
			      : snprintf(buf, buflen, "%.10g", (pa - cfg->p_atm_Pa) / 1.0e6);
		break;
	}
	case KEY_DOUBLE: {
		double d;
		memcpy(&d, field, sizeof d);
		n = isnan(d) && k->auto_ok ? snprintf(buf, buflen, "auto")
					   : snprintf(buf, buflen, "%.10g", d);
		break;
	}
	}
	return n < 0 ? -1 : 0;
}

const char *pam_safety_config_key(unsigned i)
{
	if (i < KEY_COUNT)
		return keys[i].name;
	if (i == KEY_COUNT)
		return "safe_valve";
	return NULL; /* the actions.<cause> keys: pam_trip_cause_name() */
}

/* Appends like snprintf into buf at *len, counting what it would need. */
static void append_line(char *buf, size_t buflen, size_t *len, const char *key,
			const char *value, const char *bound, const char *help)
{
	int n = snprintf(*len < buflen ? buf + *len : NULL, *len < buflen ? buflen - *len : 0,
			 "%-28s %-18s %-28s %s\n", key, value, bound, help);
	if (n > 0)
		*len += (size_t)n;
}

int pam_safety_config_describe(double period_s, char *buf, size_t buflen)
{
	struct pam_safety_config def;
	size_t len = 0;

	pam_safety_config_default(&def, period_s);
	if (buflen > 0)
		buf[0] = '\0';
	append_line(buf, buflen, &len, "# key", "default", "bound", "meaning");
	struct pam_safety_key_info k;
	for (unsigned i = 0; pam_safety_config_key_info(i, &def, &k); i++)
		append_line(buf, buflen, &len, k.key, k.value, k.bound, k.meaning);
	return len > (size_t)0x7fffffff ? -1 : (int)len;
}

bool pam_safety_config_key_info(unsigned i, const struct pam_safety_config *cfg,
				struct pam_safety_key_info *out)
{
	const unsigned n_actions = PAM_CAUSE_COUNT - 1;
	memset(out, 0, sizeof *out);
	out->unit = "";
	if (i < KEY_COUNT) {
		const struct key_def *k = &keys[i];
		out->key = k->name;
		out->boolean = k->type == KEY_BOOL;
		out->number = !out->boolean;
		out->integer = k->type == KEY_UINT;
		out->auto_ok = k->auto_ok;
		out->min = k->min;
		out->max = k->max;
		out->min_open = k->min_open;
		out->max_open = k->max_open;
		out->unit = k->unit;
		out->meaning = k->help;
		format_bound(k, out->bound, sizeof out->bound);
	} else if (i < KEY_COUNT + n_actions) {
		snprintf(out->key_buf, sizeof out->key_buf, ACTIONS_PREFIX "%s",
			 pam_trip_cause_name((enum pam_trip_cause)(i - KEY_COUNT + 1)));
		out->key = out->key_buf;
		out->meaning = "what a trip of this cause does";
		snprintf(out->bound, sizeof out->bound, "none|damper,hold,safe,block");
	} else if (i == KEY_COUNT + n_actions) {
		out->key = "safe_valve";
		out->meaning = "valve command of the 'safe' action, U in [-1, 1]";
		snprintf(out->bound, sizeof out->bound, "hold|exhaust|fill|prop:U");
	} else {
		return false;
	}
	return pam_safety_config_get(cfg, out->key, out->value, sizeof out->value) == 0;
}

/* ---- cross-field validation ---- */

#define CHECK(cond, ...)                                 \
	do {                                             \
		if (!(cond)) {                           \
			snprintf(msg, msglen, __VA_ARGS__); \
			return -1;                       \
		}                                        \
	} while (0)

/* the fields that are not keys (the model comes from the plant) with their
 * bounds; tail: the message after the value, units and bound as printed */
struct range_def {
	const char *name;
	size_t offset;
	double min, max;
	bool min_open;
	const char *tail;
};

static const struct range_def ranges[] = {
	{"period_s", OFF(period_s), 1.0e-5, 0.1, false,
	 " s: must be in [1e-05, 0.1] s (10 kHz .. 10 Hz)"},
	{"model.K", OFF(model.K), 0.0, 100.0, true, ": must be in (0, 100]"},
	{"model.moving_kg", OFF(model.moving_kg), 0.0, 1e4, true,
	 " kg: must be in (0, 10000] kg"},
	{"model.nominal_load_kg", OFF(model.nominal_load_kg), 0.0, 1e4, false,
	 " kg: must be in [0, 10000] kg"},
	{"model.h_N_s_per_m", OFF(model.h_N_s_per_m), 0.0, 1e6, false,
	 " N s/m: must be in [0, 1e6] N s/m"},
	{"model.inertia_factor", OFF(model.inertia_factor), 0.0, 1e4, true,
	 ": must be in (0, 10000] (1, K or K^2)"},
	{"model.g_m_s2", OFF(model.g_m_s2), 0.0, 100.0, true,
	 " m/s^2: must be in (0, 100] m/s^2"},
	{"model.x_max_m", OFF(model.x_max_m), 0.0, 10.0, true, " m: must be in (0, 10] m"},
	{"p_atm_Pa", OFF(p_atm_Pa), 0.0, 2.0e5, true, " Pa: must be in (0, 2e5] Pa"},
};
#define RANGE_COUNT (sizeof ranges / sizeof ranges[0])

static int check_ranges(const struct pam_safety_config *cfg, char *msg, size_t msglen)
{
	for (size_t i = 0; i < RANGE_COUNT; i++) {
		const struct range_def *r = &ranges[i];
		double v;
		memcpy(&v, (const char *)cfg + r->offset, sizeof v);
		CHECK((r->min_open ? v > r->min : v >= r->min) && v <= r->max, "safety.%s = %g%s",
		      r->name, v, r->tail);
	}
	return 0;
}

/* every keyed value within its own bound (the struct may have been filled by
 * hand rather than through pam_safety_config_set) */
static int check_keys(const struct pam_safety_config *cfg, char *msg, size_t msglen)
{
	for (size_t i = 0; i < KEY_COUNT; i++) {
		const struct key_def *k = &keys[i];
		const char *field = (const char *)cfg + k->offset;
		double v;
		char bound[64];
		if (k->type == KEY_BOOL)
			continue;
		if (k->type == KEY_UINT) {
			uint32_t u;
			memcpy(&u, field, sizeof u);
			v = u;
		} else {
			memcpy(&v, field, sizeof v);
			if (k->auto_ok && isnan(v))
				continue;
			if (k->type == KEY_GAUGE_MPA)
				v = (v - cfg->p_atm_Pa) / 1.0e6;
		}
		format_bound(k, bound, sizeof bound);
		CHECK(in_bound(k, v), "safety.%s = %g: must be in %s", k->name, v, bound);
	}
	return 0;
}

static int check_cross_fields(const struct pam_safety_config *cfg, char *msg, size_t msglen)
{
	const struct pam_safety_model *m = &cfg->model;
	CHECK(m->p_supply_Pa > cfg->p_atm_Pa && m->p_supply_Pa <= 2.1e6,
	      "safety.model.p_supply_Pa = %g Pa: must be in (p_atm, 2.1e6] Pa", m->p_supply_Pa);
	CHECK(cfg->arm_min_m < safety_arm_max_m(cfg),
	      "safety.arm_min_m = %g m: must be below arm_max_m = %g m", cfg->arm_min_m,
	      safety_arm_max_m(cfg));
	CHECK(safety_p_max_Pa(cfg) > cfg->p_atm_Pa,
	      "safety.p_max_MPa_gauge = %g MPa: must be above 0 gauge",
	      (safety_p_max_Pa(cfg) - cfg->p_atm_Pa) / 1e6);
	CHECK(cfg->stroke_margin_m < m->x_max_m,
	      "safety.stroke_margin_m = %g m: must be below the contraction limit x_max = %g m",
	      cfg->stroke_margin_m, m->x_max_m);
	CHECK(2.0 * cfg->separation_stop_margin_m < m->x_max_m,
	      "safety.separation_stop_margin_m = %g m: must be below x_max / 2 = %g m",
	      cfg->separation_stop_margin_m, 0.5 * m->x_max_m);
	CHECK(cfg->watchdog_timeout_s >= 2.0 * cfg->period_s,
	      "safety.watchdog_timeout_s = %g s: must be at least two periods (%g s)",
	      cfg->watchdog_timeout_s, 2.0 * cfg->period_s);
	return 0;
}

static int check_actions(const struct pam_safety_config *cfg, char *msg, size_t msglen)
{
	for (int c = 1; c < PAM_CAUSE_COUNT; c++)
		CHECK((cfg->actions[c] & ~(uint32_t)(PAM_ACTION_DAMPER | PAM_ACTION_VALVE_HOLD |
						      PAM_ACTION_VALVE_SAFE |
						      PAM_ACTION_BLOCK_COMMANDS)) == 0,
		      "safety.actions.%s = 0x%x: unknown action bits (damper 1, hold 2, safe 4, block 8)",
		      pam_trip_cause_name((enum pam_trip_cause)c), cfg->actions[c]);
	CHECK(cfg->safe_valve_mode >= PAM_SAFETY_VALVE_EXHAUST &&
		      cfg->safe_valve_mode <= PAM_SAFETY_VALVE_PROPORTIONAL,
	      "safety.safe_valve: mode %d must be exhaust 0, hold 1, fill 2 or prop 3",
	      cfg->safe_valve_mode);
	CHECK(cfg->safe_valve_u >= -1.0 && cfg->safe_valve_u <= 1.0,
	      "safety.safe_valve = prop:%g: U must be in [-1, 1]", cfg->safe_valve_u);
	return 0;
}

int pam_safety_config_validate(const struct pam_safety_config *cfg, char *msg, size_t msglen)
{
	if (msglen > 0)
		msg[0] = '\0';
	if (check_ranges(cfg, msg, msglen) || check_keys(cfg, msg, msglen) ||
	    check_cross_fields(cfg, msg, msglen) || check_actions(cfg, msg, msglen))
		return -1;
	return 0;
}
