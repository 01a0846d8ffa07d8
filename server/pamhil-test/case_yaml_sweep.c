/* case_yaml_sweep.c - a case file's `sweep:` (docs/testing.md, "sweep"):
 * the grid's or the random draws' axes, each a numeric [plant] name of
 * libpamplant with its values in that parameter's bound. case_sweep.c
 * expands them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_sweep.h"
#include "case_yaml.h"
#include "pam_plant.h"

/* ---- sweep ---- */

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

int case_yaml_sweep(struct parse *p, const struct ynode *root)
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

