/* params.c - the user-facing parameter names (pamsim --set, the server's
 * config), their units, bounds and validation. Every bad value gets one
 * message naming the parameter and its bound; SI inside, user units
 * (deg, gauge/absolute MPa) in the messages. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "pam_model.h"
#include "pam_plant.h"

#define DEG (M_PI / 180.0)
#define MPA 1e6

enum param_kind {
	PK_DOUBLE,     /* user value = SI / scale */
	PK_PS_GAUGE,   /* p_S: gauge MPa at the edge, absolute Pa inside */
	PK_INERTIA,
	PK_DAMPER_VEL,
	PK_MUSCLE,
};

struct param_entry {
	const char *name;
	const char *alias; /* NULL or a second accepted name */
	enum param_kind kind;
	size_t offset;     /* of the double in struct pam_params (PK_DOUBLE, PK_PS_GAUGE) */
	double scale;      /* SI per user unit */
	const char *unit;
	double lo, hi;     /* bounds in user units */
	bool lo_open, hi_open;
	bool muscle_shape; /* setting it makes the muscle "custom" */
	const char *what;
};

#define OFF(field) offsetof(struct pam_params, field)

static const struct param_entry table[] = {
	{"m", NULL, PK_DOUBLE, OFF(manip.load_kg), 1, "kg", 0, 1e4, false, false, false,
	 "load mass (Table 5: 30)"},
	{"m_M", NULL, PK_DOUBLE, OFF(manip.moving_kg), 1, "kg", 0, 1e4, false, false, false,
	 "mass of the manipulator's moving parts"},
	{"K", NULL, PK_DOUBLE, OFF(manip.K), 1, "-", 0, 100, true, false, false,
	 "lever (transmission) coefficient, X_M = K x"},
	{"h", NULL, PK_DOUBLE, OFF(manip.h_N_s_per_m), 1, "N s/m", 0, 1e6, false, false, false,
	 "linear viscous damping on x'"},
	{"k1", NULL, PK_DOUBLE, OFF(manip.k1_N_s2_per_m2), 1, "N s^2/m^2", 0, 1e7, false, false,
	 false, "hydraulic damper coefficient, eq. (8)"},
	{"g", NULL, PK_DOUBLE, OFF(manip.g_m_s2), 1, "m/s^2", 0, 100, false, false, false,
	 "gravity"},
	{"L0", NULL, PK_DOUBLE, OFF(muscle.L0_m), 1, "m", 0, 100, true, false, false,
	 "initial bladder length"},
	{"D0", NULL, PK_DOUBLE, OFF(muscle.D0_m), 1, "m", 0, 1, true, false, true,
	 "initial bladder diameter"},
	{"alpha0", NULL, PK_DOUBLE, OFF(muscle.alpha0_rad), DEG, "deg", 0, 54.7, true, true, true,
	 "initial mesh angle (below the 54.7 deg magic angle)"},
	{"r", NULL, PK_DOUBLE, OFF(muscle.r_m), 1, "m", 0, 1, false, false, true,
	 "rigidity factor, c = r p + q, p absolute (Table 3)"},
	{"q", NULL, PK_DOUBLE, OFF(muscle.q_N_per_m), 1, "N/m", 0, 1e6, false, false, true,
	 "rigidity offset, c = r p + q (Table 3)"},
	{"max_contraction", NULL, PK_DOUBLE, OFF(muscle.max_contraction), 1, "-", 0, 0.4, true,
	 false, false, "contraction limit (hard upper stop) as a fraction of L0"},
	{"p_S", NULL, PK_PS_GAUGE, OFF(pneu.p_supply_Pa), MPA, "MPa gauge", 0, 10, true, false,
	 false, "supply pressure above p_A (Table 5: 0.7 absolute = 0.6 gauge)"},
	{"p_A", NULL, PK_DOUBLE, OFF(pneu.p_atm_Pa), MPA, "MPa abs", 0, 1, true, false, false,
	 "atmospheric pressure (changing it keeps p_S absolute)"},
	{"d", NULL, PK_DOUBLE, OFF(pneu.port_diameter_m), 1, "m", 0, 0.1, true, false, false,
	 "inlet port diameter, f = pi d^2/4"},
	{"zeta", NULL, PK_DOUBLE, OFF(pneu.zeta), 1, "-", 0, 1e4, true, false, false,
	 "line resistance factor (under the root of eq. 3)"},
	{"R", NULL, PK_DOUBLE, OFF(pneu.R_J_per_kg_K), 1, "J/(kg K)", 0, 1e4, true, false, false,
	 "gas constant"},
	{"T_S", NULL, PK_DOUBLE, OFF(pneu.T_supply_K), 1, "K", 0, 2000, true, false, false,
	 "supply air temperature (not in the paper)"},
	{"gas_index", "n", PK_DOUBLE, OFF(pneu.gas_index), 1, "-", 1, 1.67, false, false, false,
	 "polytropic index: 1 isothermal (paper), 1.4 adiabatic as printed"},
	{"inertia", NULL, PK_INERTIA, 0, 1, "", 0, 0, false, false, false,
	 "paper (mu = 1) | printed (mu = K) | lever (mu = K^2)"},
	{"damper_velocity", NULL, PK_DAMPER_VEL, 0, 1, "", 0, 0, false, false, false,
	 "muscle (P_D on x', eq. 9) | arm (P_D on X_M')"},
	{"muscle", NULL, PK_MUSCLE, 0, 1, "", 0, 0, false, false, false,
	 "DMSP-10 | DMSP-20 | DMSP-40 (Table 3; keeps L0)"},
};
#define TABLE_LEN (sizeof table / sizeof table[0])

static const char *const inertia_names[] = {"paper", "printed", "lever"};
static const char *const damper_names[] = {"muscle", "arm"};

static double *field(struct pam_params *p, const struct param_entry *e)
{
	return (double *)((char *)p + e->offset);
}

static double user_value(const struct pam_params *p, const struct param_entry *e)
{
	const double si = *field((struct pam_params *)p, e);
	if (e->kind == PK_PS_GAUGE)
		return (si - p->pneu.p_atm_Pa) / MPA;
	return si / e->scale;
}

int pam_set_error(struct pam_error *err, int code, const char *fmt, ...)
{
	if (err) {
		va_list ap;
		va_start(ap, fmt);
		err->code = code;
		vsnprintf(err->msg, sizeof err->msg, fmt, ap);
		va_end(ap);
	}
	return code;
}

static void bound_text(const struct param_entry *e, char *buf, size_t n)
{
	snprintf(buf, n, "%s%g, %g%s %s", e->lo_open ? "(" : "[", e->lo, e->hi,
		 e->hi_open ? ")" : "]", e->unit);
}

static bool in_bounds(const struct param_entry *e, double v)
{
	if (!isfinite(v))
		return false;
	if (e->lo_open ? !(v > e->lo) : !(v >= e->lo))
		return false;
	if (e->hi_open ? !(v < e->hi) : !(v <= e->hi))
		return false;
	return true;
}

int pam_params_validate(const struct pam_params *p, struct pam_error *err)
{
	char bounds[64];

	if (p == NULL)
		return pam_set_error(err, PAM_ERR_PARAM, "params: NULL");
	/* p_A first: the gauge value of p_S is relative to it */
	for (size_t i = 0; i < TABLE_LEN; i++) {
		const struct param_entry *e = &table[i];
		if (e->kind != PK_DOUBLE && e->kind != PK_PS_GAUGE)
			continue;
		if (e->kind == PK_PS_GAUGE && !isfinite(p->pneu.p_atm_Pa))
			continue; /* reported under p_A */
		const double v = user_value(p, e);
		if (!in_bounds(e, v)) {
			bound_text(e, bounds, sizeof bounds);
			if (e->kind == PK_PS_GAUGE)
				return pam_set_error(err, PAM_ERR_PARAM,
					    "p_S = %g MPa gauge (%g MPa abs): must be in %s, "
					    "i.e. above p_A = %g MPa abs",
					    v, p->pneu.p_supply_Pa / MPA, bounds,
					    p->pneu.p_atm_Pa / MPA);
			return pam_set_error(err, PAM_ERR_PARAM, "%s = %g %s: must be in %s", e->name, v,
				    e->unit, bounds);
		}
	}
	if (!(p->manip.load_kg + p->manip.moving_kg > 0.0))
		return pam_set_error(err, PAM_ERR_PARAM,
			    "m + m_M = %g kg: the moving mass must be > 0 kg",
			    p->manip.load_kg + p->manip.moving_kg);
	if ((unsigned)p->manip.inertia > PAM_INERTIA_LEVER)
		return pam_set_error(err, PAM_ERR_PARAM,
			    "inertia = %d: must be paper, printed or lever (0..2)",
			    (int)p->manip.inertia);
	if ((unsigned)p->manip.damper_velocity > PAM_DAMPER_ON_ARM)
		return pam_set_error(err, PAM_ERR_PARAM,
			    "damper_velocity = %d: must be muscle or arm (0..1)",
			    (int)p->manip.damper_velocity);
	return PAM_OK;
}

bool pam_params_numeric(size_t i, struct pam_param_info *out)
{
	size_t k = 0;
	for (size_t j = 0; j < TABLE_LEN; j++) {
		const struct param_entry *e = &table[j];
		if (e->kind != PK_DOUBLE && e->kind != PK_PS_GAUGE)
			continue;
		if (k++ != i)
			continue;
		out->name = e->name;
		out->unit = e->unit;
		out->lo = e->lo;
		out->hi = e->hi;
		out->lo_open = e->lo_open;
		out->hi_open = e->hi_open;
		return true;
	}
	return false;
}

static const struct param_entry *find_entry(const char *name)
{
	for (size_t i = 0; i < TABLE_LEN; i++) {
		if (strcmp(table[i].name, name) == 0 ||
		    (table[i].alias && strcmp(table[i].alias, name) == 0))
			return &table[i];
	}
	return NULL;
}

static int parse_number(const char *name, const char *text, double *out,
			struct pam_error *err)
{
	char *end = NULL;

	errno = 0;
	const double v = strtod(text, &end);
	if (end == text || *end != '\0' || errno == ERANGE)
		return pam_set_error(err, PAM_ERR_PARAM, "%s = '%s': not a number", name, text);
	*out = v;
	return PAM_OK;
}

static int parse_choice(const char *name, const char *text, const char *const *names,
			int count, int *out, struct pam_error *err)
{
	for (int i = 0; i < count; i++) {
		if (strcasecmp(text, names[i]) == 0) {
			*out = i;
			return PAM_OK;
		}
	}
	if (count == 3)
		return pam_set_error(err, PAM_ERR_PARAM, "%s = '%s': must be one of %s, %s, %s", name,
			    text, names[0], names[1], names[2]);
	return pam_set_error(err, PAM_ERR_PARAM, "%s = '%s': must be one of %s, %s", name, text,
		    names[0], names[1]);
}

int pam_params_get(const struct pam_params *p, const char *name, double *out,
		   struct pam_error *err)
{
	if (p == NULL || name == NULL || out == NULL)
		return pam_set_error(err, PAM_ERR_PARAM, "parameter: NULL");
	const struct param_entry *e = find_entry(name);
	if (e == NULL)
		return pam_set_error(err, PAM_ERR_NOTFOUND,
			    "unknown parameter '%s' (pamsim params lists them)", name);
	if (e->kind != PK_DOUBLE && e->kind != PK_PS_GAUGE)
		return pam_set_error(err, PAM_ERR_NOTFOUND, "parameter '%s' is not numeric", name);
	*out = user_value(p, e);
	return PAM_OK;
}

int pam_params_set(struct pam_params *p, const char *name, const char *value,
		   struct pam_error *err)
{
	if (p == NULL || name == NULL || value == NULL)
		return pam_set_error(err, PAM_ERR_PARAM, "parameter: NULL name or value");
	const struct param_entry *e = find_entry(name);
	if (e == NULL)
		return pam_set_error(err, PAM_ERR_NOTFOUND,
			    "unknown parameter '%s' (pamsim params lists them)", name);

	struct pam_params tmp = *p;
	double v = 0.0;
	int choice = 0;
	int rc = PAM_OK;

	switch (e->kind) {
	case PK_DOUBLE:
	case PK_PS_GAUGE:
		rc = parse_number(e->name, value, &v, err);
		if (rc != PAM_OK)
			return rc;
		if (!in_bounds(e, v)) {
			char bounds[64];
			bound_text(e, bounds, sizeof bounds);
			return pam_set_error(err, PAM_ERR_PARAM, "%s = %g %s: must be in %s", e->name, v,
				    e->unit, bounds);
		}
		if (e->kind == PK_PS_GAUGE)
			*field(&tmp, e) = v * MPA + tmp.pneu.p_atm_Pa;
		else
			*field(&tmp, e) = v * e->scale;
		if (e->muscle_shape)
			snprintf(tmp.muscle.name, sizeof tmp.muscle.name, "custom");
		break;
	case PK_INERTIA:
		rc = parse_choice(e->name, value, inertia_names, 3, &choice, err);
		if (rc != PAM_OK)
			return rc;
		tmp.manip.inertia = (enum pam_inertia_reading)choice;
		break;
	case PK_DAMPER_VEL:
		rc = parse_choice(e->name, value, damper_names, 2, &choice, err);
		if (rc != PAM_OK)
			return rc;
		tmp.manip.damper_velocity = (enum pam_damper_velocity)choice;
		break;
	case PK_MUSCLE: {
		struct pam_muscle mu;
		rc = pam_muscle_preset(value, tmp.muscle.L0_m, &mu, err);
		if (rc != PAM_OK)
			return rc;
		tmp.muscle = mu;
		break;
	}
	}
	rc = pam_params_validate(&tmp, err);
	if (rc != PAM_OK)
		return rc;
	*p = tmp;
	return PAM_OK;
}

/* The shortest %g text that reads back to exactly v. */
static void exact_text(double v, char *buf, size_t len)
{
	for (int digits = 6; digits <= 17; digits++) {
		snprintf(buf, len, "%.*g", digits, v);
		if (strtod(buf, NULL) == v)
			return;
	}
}

/* One entry as "name = value" in user units, exact so that the text reads
 * back to the same double. */
static void write_entry(const struct pam_params *p, const struct param_entry *e, FILE *out)
{
	char v[40];
	switch (e->kind) {
	case PK_DOUBLE:
	case PK_PS_GAUGE:
		exact_text(user_value(p, e), v, sizeof v);
		fprintf(out, "%s = %s\n", e->name, v);
		break;
	case PK_INERTIA:
		fprintf(out, "%s = %s\n", e->name, inertia_names[p->manip.inertia]);
		break;
	case PK_DAMPER_VEL:
		fprintf(out, "%s = %s\n", e->name, damper_names[p->manip.damper_velocity]);
		break;
	case PK_MUSCLE:
		break; /* written first, by pam_params_write */
	}
}

void pam_params_write(const struct pam_params *p, FILE *out)
{
	const bool preset = strcmp(p->muscle.name, "custom") != 0;
	/* the preset first (it sets the shape), p_A before p_S (p_S is gauge
	 * relative to p_A), the shape keys only for a custom muscle */
	if (preset)
		fprintf(out, "muscle = %s\n", p->muscle.name);
	for (size_t i = 0; i < TABLE_LEN; i++)
		if (strcmp(table[i].name, "p_A") == 0)
			write_entry(p, &table[i], out);
	for (size_t i = 0; i < TABLE_LEN; i++) {
		const struct param_entry *e = &table[i];
		if (strcmp(e->name, "p_A") == 0 || (preset && e->muscle_shape))
			continue;
		write_entry(p, e, out);
	}
}

/* the bound and the value of p as `pamsim params` shows them */
static void entry_texts(const struct pam_params *p, const struct param_entry *e, char *bounds,
			size_t blen, char *value, size_t vlen)
{
	switch (e->kind) {
	case PK_DOUBLE:
	case PK_PS_GAUGE:
		snprintf(value, vlen, "%g", user_value(p, e));
		bound_text(e, bounds, blen);
		break;
	case PK_INERTIA:
		snprintf(value, vlen, "%s", inertia_names[p->manip.inertia]);
		snprintf(bounds, blen, "paper|printed|lever");
		break;
	case PK_DAMPER_VEL:
		snprintf(value, vlen, "%s", damper_names[p->manip.damper_velocity]);
		snprintf(bounds, blen, "muscle|arm");
		break;
	case PK_MUSCLE:
		snprintf(value, vlen, "%s", p->muscle.name);
		snprintf(bounds, blen, "DMSP-10|20|40");
		break;
	}
}

bool pam_params_key(size_t i, const struct pam_params *p, struct pam_param_key *out)
{
	static const char *const choices[] = {
		[PK_INERTIA] = "paper|printed|lever",
		[PK_DAMPER_VEL] = "muscle|arm",
		[PK_MUSCLE] = "DMSP-10|DMSP-20|DMSP-40",
	};
	if (i >= TABLE_LEN)
		return false;
	const struct param_entry *e = &table[i];
	const bool numeric = e->kind == PK_DOUBLE || e->kind == PK_PS_GAUGE;
	*out = (struct pam_param_key){.name = e->name, .alias = e->alias, .numeric = numeric,
				      .choices = numeric ? NULL : choices[e->kind], .unit = e->unit,
				      .lo = e->lo, .hi = e->hi, .lo_open = e->lo_open,
				      .hi_open = e->hi_open, .meaning = e->what};
	entry_texts(p, e, out->bound, sizeof out->bound, out->value, sizeof out->value);
	return true;
}

void pam_params_describe(FILE *out)
{
	struct pam_params def;
	char bounds[64];

	pam_params_table5(&def);
	fprintf(out, "%-16s %-12s %-12s %-22s %s\n", "name", "unit", "default",
		"bound", "meaning");
	for (size_t i = 0; i < TABLE_LEN; i++) {
		const struct param_entry *e = &table[i];
		char name[40];
		char defv[32];

		if (e->alias)
			snprintf(name, sizeof name, "%s (%s)", e->name, e->alias);
		else
			snprintf(name, sizeof name, "%s", e->name);
		entry_texts(&def, e, bounds, sizeof bounds, defv, sizeof defv);
		fprintf(out, "%-16s %-12s %-12s %-22s %s\n", name,
			e->unit[0] ? e->unit : "-", defv, bounds, e->what);
	}
	fprintf(out, "Defaults are Table 5 of the paper (DMSP-40, L0 1.4 m) in the 'paper' "
		     "reading; see docs/model.md.\n");
}
