/* case_yaml.c - a case file (docs/testing.md, "A case file") read into a
 * struct test_case: every key with its type, bound and default; then the
 * sweep expanded (case_sweep.c). The first error is the message, one line
 * "FILE:LINE:COLUMN: KEY: what was expected". Plant and safety keys are
 * checked by name against libpamplant and libpamsafety themselves; their
 * values stay text, as pamhild's INI takes them, for pamhild to validate. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_file.h"
#include "case_sweep.h"
#include "pam_plant.h"
#include "pam_safety.h"
#include "pamhil_limits.h"
#include "pamhil_recording.h"
#include "yaml_get.h"
#include "yaml_tree.h"

#ifndef pamhil_FAULT_SENSOR_NOISE
#define pamhil_FAULT_SENSOR_NOISE 7 /* idl/pamhil.idl: Gaussian noise of sigma `value` */
#endif
#ifndef PAMHIL_SENSOR_NOISE_MAX_M
#define PAMHIL_SENSOR_NOISE_MAX_M PAMHIL_SENSOR_BIAS_MAX_M
#endif
#ifndef PAMHIL_SENSOR_NOISE_MAX_PA
#define PAMHIL_SENSOR_NOISE_MAX_PA PAMHIL_SENSOR_BIAS_MAX_PA
#endif

_Static_assert(PAM_CAUSE_COUNT == pamhil_CAUSE_COUNT, "libpamsafety's causes are the IDL's");
_Static_assert(PAM_CAUSE_WATCHDOG == pamhil_CAUSE_WATCHDOG, "libpamsafety's causes are the IDL's");

#define CASE_FAULTS_MAX 32        /* pamhild's queue of scheduled faults (HIL_FAULT_QUEUE) */
#define CASE_TABLE_POINTS_MAX 100000
#define CASE_FILE_BYTES_MAX (16u << 20)
#define REF_MAX_M 2.0             /* reference positions X_M in [0, 2] m */
#define MS_MAX 3.6e6              /* an hour, for the ms bounds of expectations */

#define GOT 48
#define WANT 96

struct parse {
	struct ycx x;
	struct test_case *c;
	const struct ynode *sweep; /* its position for expansion errors */
	double force_max_N;        /* [server] operator_force_max_N */
};

static const struct ybound any_number = {-INFINITY, INFINITY, false, false, ""};

/* ---- the names libpamplant and libpamsafety take ---- */

/* What `pamsim params` lists: pam_params_set() knows the name. Its
 * "unknown parameter" and an unknown muscle preset share one code, so a
 * NOTFOUND name is known if it takes a preset. */
static bool plant_name_known(const char *name)
{
	struct pam_params scratch;
	struct pam_error e;
	pam_params_table5(&scratch);
	if (pam_params_set(&scratch, name, "", &e) != PAM_ERR_NOTFOUND)
		return true;
	return pam_params_set(&scratch, name, "DMSP-40", &e) == PAM_OK;
}

/* a numeric [plant] name (what a sweep can vary), with its bound */
static bool plant_numeric(const char *name, struct ybound *b)
{
	struct pam_param_info info;
	for (size_t i = 0; pam_params_numeric(i, &info); i++) {
		if (strcmp(info.name, name) == 0) {
			const char *unit = strcmp(info.unit, "-") == 0 ? "" : info.unit;
			*b = (struct ybound){info.lo, info.hi, info.lo_open, info.hi_open, unit};
			return true;
		}
	}
	return false;
}

/* pamhild's [safety] keys: its own `enabled` and every key libpamsafety's
 * setter takes (the getter knows the same keys, without a value). */
static bool safety_key_known(const char *key)
{
	struct pam_safety_config d;
	char buf[160];
	if (strcmp(key, "enabled") == 0)
		return true;
	pam_safety_config_default(&d, 1e-3);
	return pam_safety_config_get(&d, key, buf, sizeof buf) == 0;
}

/* pamhild's [server] keys (server/pamhild/config.c) but those the case
 * sets itself; the unit test holds this list to `pamhild --describe-config`. */
static const char *const server_keys[] = {"overrun_policy", "status_hz", "state_decimation",
					  "command_max_age_ms", "operator_force_max_N",
					  "damper_always_on", NULL};
static const char *const server_keys_own[] = {"mode", "rate_hz", "rig_id", "duration_s", NULL};

static bool in_list(const char *const *list, const char *s)
{
	for (size_t i = 0; list[i] != NULL; i++)
		if (strcmp(list[i], s) == 0)
			return true;
	return false;
}

static bool server_key_known(const char *key)
{
	return in_list(server_keys, key);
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

/* A section's keys: each known(), none of own (the keys the case sets itself). */
struct kv_rule {
	bool (*known)(const char *key);
	const char *lists;      /* where the known keys are listed, for the message */
	const char *const *own; /* NULL or NULL-terminated */
};

static int parse_kv(struct parse *p, const struct ynode *map, const char *where,
		    const struct kv_rule *rule, struct case_kv **out, size_t *n)
{
	char key[YKEY_MAX];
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
		if (!rule->known(k->text))
			return ycx_fail(&p->x, k, key, "unknown key (%s)", rule->lists);
		struct case_kv *kv = &(*out)[(*n)++];
		kv->line = k->line;
		kv->column = k->column;
		kv->key = strdup(k->text);
		if (kv->key == NULL)
			return ycx_fail(&p->x, k, key, "out of memory");
		if (ini_value(p, map->item[i], key, &kv->value) != 0)
			return -1;
	}
	return 0;
}

/* The bound of operator_force profiles: [server] operator_force_max_N if the case sets it. */
static int force_bound(struct parse *p, const struct ynode *config)
{
	const struct ybound b = {0, PAMHIL_OPERATOR_FORCE_MAX_LIMIT_N, false, false, "N"};
	p->force_max_N = PAMHIL_OPERATOR_FORCE_MAX_N;
	const struct ynode *v = yget(config, "operator_force_max_N");
	return v ? ynum(&p->x, v, "server.config.operator_force_max_N", &b, &p->force_max_N) : 0;
}

static int parse_initial(struct parse *p, const struct ynode *n)
{
	static const char *const keys[] = {"x", "pressure_MPa_gauge", NULL};
	const struct ybound x = {0, 0.4, false, false, "m"};
	const struct ybound pg = {0, 10, false, false, "MPa gauge"};
	if (ymap(&p->x, n, "server.initial", keys) != 0 ||
	    ynum_opt(&p->x, n, "server.initial", "x", &x, &p->c->initial_x_m) != 0)
		return -1;
	return ynum_opt(&p->x, n, "server.initial", "pressure_MPa_gauge", &pg,
			&p->c->initial_pressure_MPa_gauge);
}

static const struct kv_rule plant_rule = {plant_name_known, "`pamsim params` lists the names", NULL};
static const struct kv_rule safety_rule = {
	safety_key_known, "`pamhild --describe-config` lists the [safety] keys", NULL};
static const struct kv_rule server_rule = {
	server_key_known,
	"overrun_policy, status_hz, state_decimation, command_max_age_ms, operator_force_max_N, "
	"damper_always_on",
	server_keys_own};

static int parse_server(struct parse *p, const struct ynode *n)
{
	static const char *const keys[] = {"mode", "rate", "plant", "safety", "config", "initial",
					   NULL};
	static const char *const modes[] = {"lockstep", "sim", NULL};
	const struct ybound rate = {100, 10000, false, false, "Hz"};
	struct test_case *c = p->c;
	if (ymap(&p->x, n, "server", keys) != 0)
		return -1;
	const struct ynode *mode = yget(n, "mode");
	int m = 0;
	if (mode && yword(&p->x, mode, "server.mode", modes, &m) != 0)
		return -1;
	c->mode = m == 0 ? CASE_MODE_LOCKSTEP : CASE_MODE_SIM;
	if (ynum_opt(&p->x, n, "server", "rate", &rate, &c->rate_hz) != 0 ||
	    parse_kv(p, yget(n, "plant"), "server.plant", &plant_rule, &c->plant, &c->n_plant) != 0 ||
	    parse_kv(p, yget(n, "safety"), "server.safety", &safety_rule, &c->safety,
		     &c->n_safety) != 0 ||
	    parse_kv(p, yget(n, "config"), "server.config", &server_rule, &c->server,
		     &c->n_server) != 0 ||
	    force_bound(p, yget(n, "config")) != 0)
		return -1;
	return parse_initial(p, yget(n, "initial"));
}

/* ---- controller ---- */

/* Every {word} (not ${...}, the shell's) is a placeholder the runner fills. */
static int check_placeholders(struct parse *p, const struct ynode *n, const char *s)
{
	static const char *const words[] = {"rig_id", "domain", "rate", "duration", "seed", "out",
					    NULL};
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
					"unknown placeholder {%.*s} (rig_id, domain, rate, duration, seed, out)",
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

/* ---- profiles ---- */

static int parse_ramp(struct parse *p, const struct ynode *n, const char *where,
		      const struct ybound *vb, struct profile_segment *s)
{
	static const char *const keys[] = {"to", "duration", NULL};
	const struct ybound d = {0, 3600, true, false, "s"};
	if (ymap(&p->x, n, where, keys) != 0 || ynum_req(&p->x, n, where, "to", vb, &s->to) != 0)
		return -1;
	return ynum_req(&p->x, n, where, "duration", &d, &s->duration_s);
}

static int parse_sine(struct parse *p, const struct ynode *n, const char *where,
		      const struct ybound *vb, struct profile_segment *s)
{
	static const char *const keys[] = {"offset", "amplitude", "frequency", "phase", NULL};
	/* above half the rate the sampled profile would alias */
	const struct ybound f = {0, p->c->rate_hz / 2, false, false, "Hz (half the rate)"};
	if (ymap(&p->x, n, where, keys) != 0 ||
	    ynum_req(&p->x, n, where, "offset", vb, &s->offset) != 0 ||
	    ynum_req(&p->x, n, where, "amplitude", &any_number, &s->amplitude) != 0 ||
	    ynum_req(&p->x, n, where, "frequency", &f, &s->frequency_hz) != 0 ||
	    ynum_opt(&p->x, n, where, "phase", &any_number, &s->phase_rad) != 0)
		return -1;
	const double lo = s->offset - fabs(s->amplitude), hi = s->offset + fabs(s->amplitude);
	if (!ybound_holds(vb, lo) || !ybound_holds(vb, hi))
		return ycx_fail(&p->x, n, where, "offset +- amplitude within [%g, %g] %s, got [%g, %g]",
				vb->lo, vb->hi, vb->unit, lo, hi);
	return 0;
}

static int parse_point(struct parse *p, const struct ynode *n, const char *where,
		       const struct ybound *vb, double *t, double *v)
{
	const struct ybound tb = {0, INFINITY, false, false, "s"};
	char got[GOT], key[YKEY_MAX];
	if (n->kind != YNODE_SEQ || n->n != 2)
		return ycx_fail(&p->x, n, where, "a pair [t, value], got %s", ycx_got(n, got, sizeof got));
	if (ynum(&p->x, n->item[0], ykey_index(key, where, 0), &tb, t) != 0)
		return -1;
	return ynum(&p->x, n->item[1], ykey_index(key, where, 1), vb, v);
}

static int parse_table(struct parse *p, const struct ynode *n, const char *where,
		       const struct ybound *vb, struct profile_segment *s)
{
	char got[GOT], key[YKEY_MAX];
	if (ytree_is_null(n) || n->kind != YNODE_SEQ || n->n == 0 || n->n > CASE_TABLE_POINTS_MAX)
		return ycx_fail(&p->x, n, where, "a sequence of 1 to %d pairs [t, value], got %s",
				CASE_TABLE_POINTS_MAX, ycx_got(n, got, sizeof got));
	s->t_s = calloc(n->n, sizeof *s->t_s);
	s->v = calloc(n->n, sizeof *s->v);
	if (s->t_s == NULL || s->v == NULL)
		return ycx_fail(&p->x, n, where, "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		ykey_index(key, where, i);
		if (parse_point(p, n->item[i], key, vb, &s->t_s[i], &s->v[i]) != 0)
			return -1;
		if (i > 0 && !(s->t_s[i] > s->t_s[i - 1]))
			return ycx_fail(&p->x, n->item[i], key,
					"t after the previous point's %g s (increasing t), got %g",
					s->t_s[i - 1], s->t_s[i]);
		s->n_points = i + 1;
	}
	return 0;
}

static const char *const forms[] = {"hold", "ramp", "sine", "table", NULL};

/* The form given ("hold", ...) as an index into forms, exactly one. */
static int segment_form(struct parse *p, const struct ynode *n, const char *where, int *form)
{
	char key[YKEY_MAX];
	int first = -1;
	for (int f = 0; forms[f]; f++) {
		if (yget(n, forms[f]) == NULL)
			continue;
		if (first >= 0)
			return ycx_fail(&p->x, yget_key(n, forms[f]), ykey(key, where, forms[f]),
					"one of hold, ramp, sine, table per segment, not both %s and %s",
					forms[first], forms[f]);
		first = f;
	}
	if (first < 0)
		return ycx_fail(&p->x, n, where, "one of hold, ramp, sine, table");
	*form = first;
	return 0;
}

static int parse_segment(struct parse *p, const struct ynode *n, const char *where,
			 const struct ybound *vb, struct profile_segment *s)
{
	static const char *const keys[] = {"at", "hold", "ramp", "sine", "table", NULL};
	const struct ybound at = {0, p->c->duration_s, false, false, "s (the duration)"};
	char key[YKEY_MAX], got[GOT];
	int form = 0;
	if (ytree_is_null(n))
		return ycx_fail(&p->x, n, where, "a mapping of at and one of hold, ramp, sine, table, got %s",
				ycx_got(n, got, sizeof got));
	if (ymap(&p->x, n, where, keys) != 0 || ynum_req(&p->x, n, where, "at", &at, &s->at_s) != 0 ||
	    segment_form(p, n, where, &form) != 0)
		return -1;
	const struct ynode *v = yget(n, forms[form]);
	ykey(key, where, forms[form]);
	switch (form) {
	case 0:
		s->kind = PROFILE_HOLD;
		return ynum(&p->x, v, key, vb, &s->value);
	case 1:
		s->kind = PROFILE_RAMP;
		return parse_ramp(p, v, key, vb, s);
	case 2:
		s->kind = PROFILE_SINE;
		return parse_sine(p, v, key, vb, s);
	default:
		s->kind = PROFILE_TABLE;
		return parse_table(p, v, key, vb, s);
	}
}

static int parse_profile(struct parse *p, const struct ynode *n, const char *where,
			 const struct ybound *vb, struct profile *out)
{
	char key[YKEY_MAX];
	if (yseq(&p->x, n, where, "segments {at: T, hold|ramp|sine|table: ...}") != 0)
		return -1;
	if (ytree_is_null(n) || n->n == 0)
		return 0;
	out->seg = calloc(n->n, sizeof *out->seg);
	if (out->seg == NULL)
		return ycx_fail(&p->x, n, where, "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		ykey_index(key, where, i);
		out->n = i + 1; /* so that case_free frees a half-read segment */
		if (parse_segment(p, n->item[i], key, vb, &out->seg[i]) != 0)
			return -1;
		if (i > 0 && !(out->seg[i].at_s > out->seg[i - 1].at_s)) {
			char k2[YKEY_MAX];
			return ycx_fail(&p->x, yget(n->item[i], "at"), ykey(k2, key, "at"),
					"after the previous segment's %g s (segments in increasing at), got %g",
					out->seg[i - 1].at_s, out->seg[i].at_s);
		}
	}
	return 0;
}

static int parse_profiles(struct parse *p, const struct ynode *root)
{
	const struct ybound ref = {0, REF_MAX_M, false, false, "m"};
	const struct ybound force = {-p->force_max_N, p->force_max_N, false, false,
				     "N (operator_force_max_N)"};
	const struct ynode *rv = yget(root, "reference_velocity");
	if (rv && ybool(&p->x, rv, "reference_velocity", &p->c->reference_velocity) != 0)
		return -1;
	if (parse_profile(p, yget(root, "reference"), "reference", &ref, &p->c->reference) != 0)
		return -1;
	return parse_profile(p, yget(root, "operator_force"), "operator_force", &force,
			     &p->c->operator_force);
}

/* ---- faults ---- */

enum fault_needs { NEEDS_NONE, NEEDS_VALUE, NEEDS_CHANNEL, NEEDS_CHANNEL_VALUE };

static const struct fault_word {
	const char *word; /* pamctl disturb's */
	int32_t kind;
	enum fault_needs needs;
	struct ybound value;     /* NEEDS_VALUE */
	bool sigma;              /* NEEDS_CHANNEL_VALUE: a noise's sigma (>= 0), else a bias (+-) */
} fault_words[] = {
	{"separate", pamhil_FAULT_LOAD_SEPARATION, NEEDS_NONE, {0, 0, false, false, NULL}, false},
	{"load", pamhil_FAULT_LOAD_CHANGE, NEEDS_VALUE, {0, PAMHIL_LOAD_MAX_KG, false, false, "kg"}, false},
	{"sensor-bias", pamhil_FAULT_SENSOR_BIAS, NEEDS_CHANNEL_VALUE, {0, 0, false, false, NULL}, false},
	{"sensor-stuck", pamhil_FAULT_SENSOR_STUCK, NEEDS_CHANNEL, {0, 0, false, false, NULL}, false},
	{"sensor-noise", pamhil_FAULT_SENSOR_NOISE, NEEDS_CHANNEL_VALUE, {0, 0, false, false, NULL}, true},
	{"valve-stuck", pamhil_FAULT_VALVE_STUCK, NEEDS_NONE, {0, 0, false, false, NULL}, false},
	{"leak", pamhil_FAULT_LEAK, NEEDS_VALUE, {0, PAMHIL_LEAK_AREA_MAX_M2, false, false, "m^2"}, false},
	{"clear", pamhil_FAULT_CLEAR, NEEDS_NONE, {0, 0, false, false, NULL}, false},
};
#define FAULT_WORDS (sizeof fault_words / sizeof fault_words[0])

/* channel (pressure in MPa as typed, Pa inside) and value of a sensor fault */
static int fault_channel_value(struct parse *p, const struct ynode *n, const char *where,
			       const struct fault_word *w, struct case_fault *f)
{
	static const char *const channels[] = {"pressure", "position", NULL};
	char key[YKEY_MAX];
	int ch;
	const struct ynode *cn = yget(n, "channel");
	if (cn == NULL)
		return ycx_fail(&p->x, n, ykey(key, where, "channel"), "required: pressure or position");
	if (yword(&p->x, cn, ykey(key, where, "channel"), channels, &ch) != 0)
		return -1;
	f->channel = ch == 0 ? pamhil_SENSOR_PRESSURE : pamhil_SENSOR_POSITION;
	if (w->needs == NEEDS_CHANNEL)
		return 0;
	const double max = ch == 0 ? (w->sigma ? PAMHIL_SENSOR_NOISE_MAX_PA : PAMHIL_SENSOR_BIAS_MAX_PA) * 1e-6
				   : (w->sigma ? PAMHIL_SENSOR_NOISE_MAX_M : PAMHIL_SENSOR_BIAS_MAX_M);
	const struct ybound b = {w->sigma ? 0 : -max, max, false, false, ch == 0 ? "MPa" : "m"};
	if (ynum_req(&p->x, n, where, "value", &b, &f->value) != 0)
		return -1;
	if (ch == 0)
		f->value *= 1e6;
	return 0;
}

static int parse_fault(struct parse *p, const struct ynode *n, const char *where,
		       struct case_fault *f)
{
	static const char *const keys[] = {"at", "kind", "channel", "value", NULL};
	const char *words[FAULT_WORDS + 1] = {0};
	const struct ybound at = {0, p->c->duration_s, false, false, "s (the duration)"};
	char key[YKEY_MAX], got[GOT];
	int k = 0;
	for (size_t i = 0; i < FAULT_WORDS; i++)
		words[i] = fault_words[i].word;
	if (ytree_is_null(n))
		return ycx_fail(&p->x, n, where, "a mapping of at, kind and what the kind needs, got %s",
				ycx_got(n, got, sizeof got));
	if (ymap(&p->x, n, where, keys) != 0 || ynum_req(&p->x, n, where, "at", &at, &f->at_s) != 0)
		return -1;
	const struct ynode *kn = yget(n, "kind");
	if (kn == NULL)
		return ycx_fail(&p->x, n, ykey(key, where, "kind"), "required: a fault kind (pamctl disturb's words)");
	if (yword(&p->x, kn, ykey(key, where, "kind"), words, &k) != 0)
		return -1;
	const struct fault_word *w = &fault_words[k];
	f->kind = w->kind;
	f->line = n->line;
	f->column = n->column;
	const bool channel = w->needs == NEEDS_CHANNEL || w->needs == NEEDS_CHANNEL_VALUE;
	const bool value = w->needs == NEEDS_VALUE || w->needs == NEEDS_CHANNEL_VALUE;
	if (!channel && yget(n, "channel"))
		return ycx_fail(&p->x, yget_key(n, "channel"), ykey(key, where, "channel"),
				"%s takes no channel", w->word);
	if (!value && yget(n, "value"))
		return ycx_fail(&p->x, yget_key(n, "value"), ykey(key, where, "value"),
				"%s takes no value", w->word);
	if (channel)
		return fault_channel_value(p, n, where, w, f);
	return value ? ynum_req(&p->x, n, where, "value", &w->value, &f->value) : 0;
}

static int parse_faults(struct parse *p, const struct ynode *root)
{
	struct test_case *c = p->c;
	const struct ynode *n = yget(root, "faults");
	char key[YKEY_MAX];
	if (yseq(&p->x, n, "faults", "faults {at: T, kind: K, ...}") != 0)
		return -1;
	if (ytree_is_null(n) || n->n == 0)
		return 0;
	if (n->n > CASE_FAULTS_MAX)
		return ycx_fail(&p->x, n->item[CASE_FAULTS_MAX], "faults",
				"at most %d faults (pamhild's queue of scheduled faults), got %zu",
				CASE_FAULTS_MAX, n->n);
	c->faults = calloc(n->n, sizeof *c->faults);
	if (c->faults == NULL)
		return ycx_fail(&p->x, n, "faults", "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		ykey_index(key, "faults", i);
		if (parse_fault(p, n->item[i], key, &c->faults[i]) != 0)
			return -1;
		c->n_faults = i + 1;
		if (i > 0 && c->faults[i].at_s < c->faults[i - 1].at_s) {
			char k2[YKEY_MAX];
			return ycx_fail(&p->x, yget(n->item[i], "at"), ykey(k2, key, "at"),
					"not before the previous fault's %g s (faults in order of at), got %g",
					c->faults[i - 1].at_s, c->faults[i].at_s);
		}
	}
	return 0;
}

/* ---- sweep ---- */

/* A sweep axis's parameter: a numeric [plant] name, with its bound. */
static int sweep_param(struct parse *p, const struct ynode *k, const char *key,
		       struct case_sweep_axis *a, struct ybound *b)
{
	if (!plant_numeric(k->text, b))
		return ycx_fail(&p->x, k, key, "a numeric [plant] name (`pamsim params` lists them)");
	a->param = strdup(k->text);
	return a->param ? 0 : ycx_fail(&p->x, k, key, "out of memory");
}

static int grid_axis(struct parse *p, const struct ynode *k, const struct ynode *v,
		     struct case_sweep_axis *a)
{
	char key[YKEY_MAX], item[YKEY_MAX], got[GOT], t1[32], t2[32];
	struct ybound b;
	ykey(key, "sweep.grid", k->text);
	if (sweep_param(p, k, key, a, &b) != 0)
		return -1;
	if (ytree_is_null(v) || v->kind != YNODE_SEQ || v->n == 0 || v->n > CASE_SWEEP_MAX)
		return ycx_fail(&p->x, v, key, "a sequence of 1 to %d values, got %s", CASE_SWEEP_MAX,
				ycx_got(v, got, sizeof got));
	a->values = calloc(v->n, sizeof *a->values);
	if (a->values == NULL)
		return ycx_fail(&p->x, v, key, "out of memory");
	for (size_t i = 0; i < v->n; i++) {
		if (ynum(&p->x, v->item[i], ykey_index(item, key, i), &b, &a->values[i]) != 0)
			return -1;
		a->n = i + 1;
		snprintf(t1, sizeof t1, "%g", a->values[i]);
		for (size_t j = 0; j < i; j++) {
			snprintf(t2, sizeof t2, "%g", a->values[j]);
			if (strcmp(t1, t2) == 0)
				return ycx_fail(&p->x, v->item[i], item,
						"a value other than the earlier %s (case names print %%g)", t2);
		}
	}
	return 0;
}

static int random_axis(struct parse *p, const struct ynode *k, const struct ynode *v,
		       struct case_sweep_axis *a)
{
	char key[YKEY_MAX], item[YKEY_MAX], got[GOT];
	struct ybound b;
	ykey(key, "sweep.random.params", k->text);
	if (sweep_param(p, k, key, a, &b) != 0)
		return -1;
	if (ytree_is_null(v) || v->kind != YNODE_SEQ || v->n != 2)
		return ycx_fail(&p->x, v, key, "[lo, hi], got %s", ycx_got(v, got, sizeof got));
	if (ynum(&p->x, v->item[0], ykey_index(item, key, 0), &b, &a->lo) != 0 ||
	    ynum(&p->x, v->item[1], ykey_index(item, key, 1), &b, &a->hi) != 0)
		return -1;
	if (!(a->lo < a->hi))
		return ycx_fail(&p->x, v->item[1], item, "hi above lo = %g, got %g", a->lo, a->hi);
	return 0;
}

static int sweep_axes(struct parse *p, const struct ynode *map, const char *where, bool grid)
{
	struct case_sweep *s = &p->c->sweep;
	if (ymap(&p->x, map, where, NULL) != 0)
		return -1;
	if (ytree_is_null(map) || map->n == 0 || map->n > CASE_SWEEP_AXES_MAX)
		return ycx_fail(&p->x, map, where, "a mapping of 1 to %d [plant] names", CASE_SWEEP_AXES_MAX);
	s->axes = calloc(map->n, sizeof *s->axes);
	if (s->axes == NULL)
		return ycx_fail(&p->x, map, where, "out of memory");
	for (size_t i = 0; i < map->n; i++) {
		s->n_axes = i + 1;
		if ((grid ? grid_axis : random_axis)(p, map->key[i], map->item[i], &s->axes[i]) != 0)
			return -1;
	}
	return 0;
}

static int parse_random(struct parse *p, const struct ynode *n)
{
	static const char *const keys[] = {"draws", "params", NULL};
	uint64_t draws;
	if (ymap(&p->x, n, "sweep.random", keys) != 0)
		return -1;
	const struct ynode *d = yget(n, "draws");
	if (d == NULL)
		return ycx_fail(&p->x, n, "sweep.random.draws", "required: an integer in [1, %d]",
				CASE_SWEEP_MAX);
	if (yuint(&p->x, d, "sweep.random.draws", 1, CASE_SWEEP_MAX, &draws) != 0)
		return -1;
	p->c->sweep.draws = (unsigned)draws;
	const struct ynode *params = yget(n, "params");
	if (params == NULL)
		return ycx_fail(&p->x, n, "sweep.random.params", "required: {PARAM: [lo, hi], ...}");
	return sweep_axes(p, params, "sweep.random.params", false);
}

static int parse_sweep(struct parse *p, const struct ynode *root)
{
	static const char *const keys[] = {"grid", "random", NULL};
	const struct ynode *n = yget(root, "sweep");
	if (n == NULL || ymap(&p->x, n, "sweep", keys) != 0)
		return n ? -1 : 0;
	p->sweep = n;
	const struct ynode *grid = yget(n, "grid"), *random = yget(n, "random");
	if ((grid == NULL) == (random == NULL))
		return ycx_fail(&p->x, n, "sweep", "exactly one of grid, random");
	p->c->sweep.kind = grid ? SWEEP_GRID : SWEEP_RANDOM;
	if ((grid ? sweep_axes(p, grid, "sweep.grid", true) : parse_random(p, random)) != 0)
		return -1;
	if (case_sweep_count(&p->c->sweep) > CASE_SWEEP_MAX)
		return ycx_fail(&p->x, n, "sweep", "at most %d cases per file", CASE_SWEEP_MAX);
	return 0;
}

/* ---- expect ---- */

#define SIGNAL 1u
#define WINDOW 2u /* from, to */

static const struct expect_spec {
	unsigned common;         /* SIGNAL, WINDOW */
	const char *keys[6];     /* its own keys */
} expect_specs[EXPECT_KIND_COUNT] = {
	[EXPECT_SETTLE] = {SIGNAL, {"value", "tolerance", "by"}},
	[EXPECT_OVERSHOOT] = {SIGNAL | WINDOW, {"max", "target"}},
	[EXPECT_RMS_ERROR] = {SIGNAL | WINDOW, {"max"}},
	[EXPECT_NEVER] = {SIGNAL | WINDOW, {"above", "below", "abs_above"}},
	[EXPECT_TRIP] = {0, {"cause", "within_ms", "fault"}},
	[EXPECT_NO_TRIP] = {WINDOW, {0}},
	[EXPECT_NO_REJECTED] = {0, {0}},
	[EXPECT_WATCHDOG] = {0, {"slack_ms"}},
	[EXPECT_VALUE] = {SIGNAL, {"at", "min", "max"}},
	[EXPECT_PEAK] = {SIGNAL | WINDOW, {"abs", "min", "max"}},
};

static int check_signal(struct parse *p, const struct ynode *n, const char *key, char **out)
{
	char got[GOT];
	bool known = n && n->kind == YNODE_SCALAR &&
		     (ykey_is(n, "reference_position_m") || ykey_is(n, "tracking_error_m"));
	for (size_t i = 0; !known && n && i < pamhil_recording_column_count; i++)
		known = ykey_is(n, pamhil_recording_columns[i].name);
	if (!known)
		return ycx_fail(&p->x, n, key,
				"a recording column (docs/topics.md), reference_position_m or tracking_error_m, got %s",
				ycx_got(n, got, sizeof got));
	return ystr(&p->x, n, key, false, out);
}

static int parse_window(struct parse *p, const struct ynode *n, const char *where,
			struct expectation *e)
{
	const struct ybound t = {0, p->c->duration_s, false, false, "s (the duration)"};
	char key[YKEY_MAX];
	if (ynum_opt(&p->x, n, where, "from", &t, &e->from_s) != 0 ||
	    ynum_opt(&p->x, n, where, "to", &t, &e->to_s) != 0)
		return -1;
	if (e->from_s > e->to_s)
		return ycx_fail(&p->x, yget(n, "to"), ykey(key, where, "to"),
				"at or after from = %g s, got %g", e->from_s, e->to_s);
	return 0;
}

static int min_max(struct parse *p, const struct ynode *n, const char *where, struct expectation *e,
		   bool need_one)
{
	char key[YKEY_MAX];
	if (ynum_opt(&p->x, n, where, "min", &any_number, &e->min) != 0 ||
	    ynum_opt(&p->x, n, where, "max", &any_number, &e->max) != 0)
		return -1;
	if (need_one && isnan(e->min) && isnan(e->max))
		return ycx_fail(&p->x, n, where, "min, max or both");
	if (e->min > e->max)
		return ycx_fail(&p->x, yget(n, "max"), ykey(key, where, "max"),
				"at least min = %g, got %g", e->min, e->max);
	return 0;
}

static int parse_trip(struct parse *p, const struct ynode *n, const char *where,
		      struct expectation *e)
{
	const struct ybound within = {0, MS_MAX, true, false, "ms"};
	char key[YKEY_MAX], got[GOT];
	const struct ynode *cause = yget(n, "cause");
	ykey(key, where, "cause");
	if (cause == NULL)
		return ycx_fail(&p->x, n, key, "required: a trip cause (overspeed, load_separation, watchdog, ...)");
	const enum pam_trip_cause c =
		cause->kind == YNODE_SCALAR ? pam_trip_cause_from_name(cause->text) : PAM_CAUSE_COUNT;
	if (c == PAM_CAUSE_COUNT || c == PAM_CAUSE_NONE)
		return ycx_fail(&p->x, cause, key, "a trip cause (overspeed, load_separation, watchdog, ...), got %s",
				ycx_got(cause, got, sizeof got));
	e->cause = (int32_t)c;
	if (ynum_req(&p->x, n, where, "within_ms", &within, &e->within_ms) != 0)
		return -1;
	if (p->c->n_faults == 0)
		return ycx_fail(&p->x, n, where, "needs a fault in faults to trip on (there is none)");
	const struct ynode *f = yget(n, "fault");
	uint64_t idx = 0;
	if (f && yuint(&p->x, f, ykey(key, where, "fault"), 0, p->c->n_faults - 1, &idx) != 0)
		return -1;
	e->fault_index = (int)idx;
	return 0;
}

/* The kind's own keys (signal and window are read before). */
static int parse_kind(struct parse *p, const struct ynode *n, const char *where,
		      struct expectation *e)
{
	const struct ybound pos = {0, INFINITY, true, false, ""};
	const struct ybound nonneg = {0, INFINITY, false, false, ""};
	const struct ybound t = {0, p->c->duration_s, false, false, "s (the duration)"};
	const struct ybound slack = {0, MS_MAX, false, false, "ms"};
	switch (e->kind) {
	case EXPECT_SETTLE:
		if (ynum_opt(&p->x, n, where, "value", &any_number, &e->value) != 0 ||
		    ynum_req(&p->x, n, where, "tolerance", &pos, &e->tolerance) != 0)
			return -1;
		return ynum_req(&p->x, n, where, "by", &t, &e->by_s);
	case EXPECT_OVERSHOOT:
		if (ynum_opt(&p->x, n, where, "target", &any_number, &e->target) != 0)
			return -1;
		return ynum_req(&p->x, n, where, "max", &nonneg, &e->max);
	case EXPECT_RMS_ERROR:
		return ynum_req(&p->x, n, where, "max", &nonneg, &e->max);
	case EXPECT_NEVER:
		if (ynum_opt(&p->x, n, where, "above", &any_number, &e->above) != 0 ||
		    ynum_opt(&p->x, n, where, "below", &any_number, &e->below) != 0 ||
		    ynum_opt(&p->x, n, where, "abs_above", &nonneg, &e->abs_above) != 0)
			return -1;
		if (isnan(e->above) && isnan(e->below) && isnan(e->abs_above))
			return ycx_fail(&p->x, n, where, "one or more of above, below, abs_above");
		return 0;
	case EXPECT_TRIP:
		return parse_trip(p, n, where, e);
	case EXPECT_WATCHDOG:
		if (isnan(p->c->controller.stop_at_s))
			return ycx_fail(&p->x, n, where,
					"needs controller.stop_at (the watchdog trips after the controller stops)");
		e->slack_ms = 1000.0 / p->c->rate_hz;
		return ynum_opt(&p->x, n, where, "slack_ms", &slack, &e->slack_ms);
	case EXPECT_VALUE:
		if (ynum_req(&p->x, n, where, "at", &t, &e->at_s) != 0)
			return -1;
		return min_max(p, n, where, e, true);
	case EXPECT_PEAK: {
		const struct ynode *abs = yget(n, "abs");
		char key[YKEY_MAX];
		if (abs && ybool(&p->x, abs, ykey(key, where, "abs"), &e->abs) != 0)
			return -1;
		return min_max(p, n, where, e, true);
	}
	default:
		return 0;
	}
}

static int parse_body(struct parse *p, const struct ynode *n, const char *where,
		      struct expectation *e)
{
	const struct expect_spec *sp = &expect_specs[e->kind];
	const char *keys[10];
	size_t k = 0;
	if (sp->common & SIGNAL)
		keys[k++] = "signal";
	if (sp->common & WINDOW) {
		keys[k++] = "from";
		keys[k++] = "to";
	}
	for (size_t i = 0; i < 6 && sp->keys[i]; i++)
		keys[k++] = sp->keys[i];
	keys[k] = NULL;
	if (ymap(&p->x, n, where, keys) != 0)
		return -1;
	const struct ynode *sig = yget(n, "signal");
	char key[YKEY_MAX];
	if (sig && check_signal(p, sig, ykey(key, where, "signal"), &e->signal) != 0)
		return -1;
	if ((sp->common & WINDOW) && parse_window(p, n, where, e) != 0)
		return -1;
	return parse_kind(p, n, where, e);
}

static const char *const item_keys[] = {"name", "settle", "overshoot", "rms_error", "never",
					"trip", "no_trip", "no_rejected", "watchdog", "value",
					"peak", NULL};

static int expect_kind_of(struct parse *p, const struct ynode *n, const char *where,
			  enum expect_kind *kind)
{
	char key[YKEY_MAX];
	int first = -1;
	for (int k = 0; k < EXPECT_KIND_COUNT; k++) {
		if (yget(n, expect_kind_name((enum expect_kind)k)) == NULL)
			continue;
		if (first >= 0)
			return ycx_fail(&p->x, yget_key(n, expect_kind_name((enum expect_kind)k)),
					ykey(key, where, expect_kind_name((enum expect_kind)k)),
					"one kind per expectation, not both %s and %s",
					expect_kind_name((enum expect_kind)first),
					expect_kind_name((enum expect_kind)k));
		first = k;
	}
	if (first < 0)
		return ycx_fail(&p->x, n, where,
				"one of settle, overshoot, rms_error, never, trip, no_trip, no_rejected, watchdog, value, peak");
	*kind = (enum expect_kind)first;
	return 0;
}

static void expectation_defaults(struct expectation *e)
{
	memset(e, 0, sizeof *e);
	e->value = e->tolerance = e->by_s = e->target = e->max = e->min = NAN;
	e->from_s = e->to_s = e->above = e->below = e->abs_above = NAN;
	e->within_ms = e->slack_ms = e->at_s = NAN;
}

static int parse_expectation(struct parse *p, const struct ynode *n, const char *where,
			     struct expectation *e)
{
	char key[YKEY_MAX], got[GOT];
	if (ytree_is_null(n))
		return ycx_fail(&p->x, n, where, "a mapping of one kind (settle, ...), got %s",
				ycx_got(n, got, sizeof got));
	if (ymap(&p->x, n, where, item_keys) != 0 || expect_kind_of(p, n, where, &e->kind) != 0)
		return -1;
	e->line = n->line;
	e->column = n->column;
	const struct ynode *name = yget(n, "name");
	if (name && yname(&p->x, name, ykey(key, where, "name"), &e->name) != 0)
		return -1;
	if (parse_body(p, yget(n, expect_kind_name(e->kind)), ykey(key, where, expect_kind_name(e->kind)),
		       e) != 0)
		return -1;
	if (e->signal == NULL && (e->signal = strdup("arm_position_m")) == NULL)
		return ycx_fail(&p->x, n, where, "out of memory");
	return 0;
}

/* The default names: the kind, then KIND#2, KIND#3 for the kind's next
 * unnamed ones; every name once. */
static int name_expectations(struct parse *p, const struct ynode *seq)
{
	struct test_case *c = p->c;
	unsigned count[EXPECT_KIND_COUNT] = {0};
	char buf[CASE_NAME_MAX], key[YKEY_MAX];
	for (size_t i = 0; i < c->n_expect; i++) {
		struct expectation *e = &c->expect[i];
		if (e->name)
			continue;
		const unsigned k = ++count[e->kind];
		if (k == 1)
			snprintf(buf, sizeof buf, "%s", expect_kind_name(e->kind));
		else
			snprintf(buf, sizeof buf, "%s#%u", expect_kind_name(e->kind), k);
		if ((e->name = strdup(buf)) == NULL)
			return ycx_fail(&p->x, seq->item[i], "expect", "out of memory");
	}
	for (size_t i = 0; i < c->n_expect; i++)
		for (size_t j = 0; j < i; j++)
			if (strcmp(c->expect[i].name, c->expect[j].name) == 0)
				return ycx_fail(&p->x, seq->item[i], ykey_index(key, "expect", i),
						"a name other than expect[%zu]'s '%s'", j, c->expect[j].name);
	return 0;
}

static int parse_expect(struct parse *p, const struct ynode *root)
{
	struct test_case *c = p->c;
	const struct ynode *n = yget(root, "expect");
	char key[YKEY_MAX];
	if (yseq(&p->x, n, "expect", "expectations {KIND: {...}}") != 0)
		return -1;
	if (ytree_is_null(n) || n->n == 0)
		return 0;
	c->expect = calloc(n->n, sizeof *c->expect);
	if (c->expect == NULL)
		return ycx_fail(&p->x, n, "expect", "out of memory");
	for (size_t i = 0; i < n->n; i++) {
		expectation_defaults(&c->expect[i]);
		c->n_expect = i + 1;
		if (parse_expectation(p, n->item[i], ykey_index(key, "expect", i), &c->expect[i]) != 0)
			return -1;
	}
	return name_expectations(p, n);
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
	if (parse_controller(p, root) != 0 || parse_profiles(p, root) != 0 ||
	    parse_faults(p, root) != 0 || parse_sweep(p, root) != 0)
		return -1;
	return parse_expect(p, root);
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
