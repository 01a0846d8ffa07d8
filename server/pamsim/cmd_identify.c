/* cmd_identify.c - `pamsim identify RECORDING [--params a,b,...]
 * [--fixed k=v]... [--validate RECORDING2] [--json] [--sigma-x M]
 * [--sigma-p MPA] [--lag auto|N] [--max-rel-stderr R]`: fits plant parameters to a pamhild
 * recording by replay (ident.h) and prints the estimates, their standard
 * errors and correlations, the residuals before and after, a validation on
 * a second recording and a [plant] section for pamhild's config. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "commands.h"
#include "ident.h"
#include "recin.h"

#define DEFAULT_PARAMS "m_M,h,zeta,k1,r,q"
#define MAX_FIXED 32

struct identify_opts {
	const char *recording;
	const char *validate;
	char params_text[512];
	const char *names[IDENT_MAX_PARAMS];
	size_t n_names;
	const char *fixed[MAX_FIXED];
	size_t n_fixed;
	bool json;
	bool lag_given;
	struct ident_cfg cfg;
};

static const char *need_value(int argc, char **argv, int *i)
{
	if (*i + 1 >= argc)
		die("identify: %s needs a value", argv[*i]);
	return argv[++*i];
}

static void split_names(struct identify_opts *o, const char *text)
{
	if (strlen(text) >= sizeof o->params_text)
		die("identify: --params '%.40s...': too long", text);
	strcpy(o->params_text, text);
	o->n_names = 0;
	for (char *s = o->params_text;;) {
		char *c = strchr(s, ',');
		if (c)
			*c = '\0';
		if (*s == '\0')
			die("identify: --params '%s': an empty name", text);
		if (o->n_names == IDENT_MAX_PARAMS)
			die("identify: --params: more than %d names", IDENT_MAX_PARAMS);
		o->names[o->n_names++] = s;
		if (c == NULL)
			break;
		s = c + 1;
	}
}

static void parse_args(struct identify_opts *o, int argc, char **argv)
{
	memset(o, 0, sizeof *o);
	ident_cfg_default(&o->cfg);
	split_names(o, DEFAULT_PARAMS);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		if (strcmp(a, "--params") == 0) {
			split_names(o, need_value(argc, argv, &i));
		} else if (strcmp(a, "--fixed") == 0) {
			if (o->n_fixed == MAX_FIXED)
				die("identify: more than %d --fixed", MAX_FIXED);
			o->fixed[o->n_fixed++] = need_value(argc, argv, &i);
		} else if (strcmp(a, "--validate") == 0) {
			o->validate = need_value(argc, argv, &i);
		} else if (strcmp(a, "--json") == 0) {
			o->json = true;
		} else if (strcmp(a, "--sigma-x") == 0) {
			o->cfg.sigma_x_m = parse_num("--sigma-x", need_value(argc, argv, &i), 1e-9, 1.0, "m");
		} else if (strcmp(a, "--sigma-p") == 0) {
			o->cfg.sigma_p_Pa =
				1e6 * parse_num("--sigma-p", need_value(argc, argv, &i), 1e-9, 1.0, "MPa");
		} else if (strcmp(a, "--lag") == 0) {
			const char *v = need_value(argc, argv, &i);
			o->lag_given = true;
			o->cfg.lag = strcmp(v, "auto") == 0
					     ? -1
					     : (int)parse_num("--lag", v, 0, IDENT_MAX_LAG, "periods");
			if (o->cfg.lag >= 0 && o->cfg.lag != atof(v))
				die("identify: --lag %s: must be auto or a whole number of periods", v);
		} else if (strcmp(a, "--max-rel-stderr") == 0) {
			o->cfg.max_rel_stderr =
				parse_num("--max-rel-stderr", need_value(argc, argv, &i), 1e-6, 10.0, "");
		} else if (a[0] == '-' && a[1] != '\0') {
			die("identify: unknown option '%s' (--params, --fixed, --validate, --json, "
			    "--sigma-x, --sigma-p, --lag, --max-rel-stderr)", a);
		} else if (o->recording == NULL) {
			o->recording = a;
		} else {
			die("identify: one recording expected, got '%s' too (--validate RECORDING2)", a);
		}
	}
	if (o->recording == NULL)
		die("identify: RECORDING is missing (a pamhild CSV recording)");
}

static void start_params(const struct identify_opts *o, struct pam_params *p)
{
	pam_params_table5(p);
	for (size_t i = 0; i < o->n_fixed; i++) {
		char kv[128];
		if (strlen(o->fixed[i]) >= sizeof kv)
			die("identify: --fixed '%.40s...': too long", o->fixed[i]);
		strcpy(kv, o->fixed[i]);
		char *eq = strchr(kv, '=');
		if (eq == NULL || eq == kv)
			die("identify: --fixed '%s': expected NAME=VALUE", o->fixed[i]);
		*eq = '\0';
		for (size_t j = 0; j < o->n_names; j++)
			if (strcmp(o->names[j], kv) == 0)
				die("identify: --fixed %s: it is also in --params", kv);
		struct pam_error err = {0};
		if (pam_params_set(p, kv, eq + 1, &err) != PAM_OK)
			die("identify: --fixed %s: %s", o->fixed[i], err.msg);
	}
}

static void read_or_die(const char *path, struct recin *r)
{
	char msg[512];
	if (recin_read(path, r, msg, sizeof msg) != 0)
		die("identify: %s", msg);
}

static void residuals_or_fail(const struct recin *r, const struct pam_params *p, int lag,
			      struct ident_residuals *out, const char *what)
{
	char msg[300];
	if (ident_residuals(r, p, lag, out, msg, sizeof msg) != 0) {
		fprintf(stderr, "pamsim: identify: %s: %s\n", what, msg);
		exit(1);
	}
}

static void json_num(const char *key, double v, bool comma)
{
	if (isfinite(v))
		printf("\"%s\": %.9g%s", key, v, comma ? ", " : "");
	else
		printf("\"%s\": null%s", key, comma ? ", " : "");
}

static void json_residuals(const char *prefix_comma, const struct ident_residuals *b,
			   const struct ident_residuals *a)
{
	fputs(prefix_comma, stdout);
	json_num("rms_x_m_before", b->rms_x_m, true);
	json_num("rms_x_m_after", a->rms_x_m, true);
	json_num("rms_p_MPa_before", b->rms_p_Pa * 1e-6, true);
	json_num("rms_p_MPa_after", a->rms_p_Pa * 1e-6, true);
	json_num("p99_x_m_before", b->p99_x_m, true);
	json_num("p99_x_m_after", a->p99_x_m, true);
	json_num("p99_p_MPa_before", b->p99_p_Pa * 1e-6, true);
	json_num("p99_p_MPa_after", a->p99_p_Pa * 1e-6, false);
}

static void print_json(const struct ident_result *res, const struct ident_residuals *b,
		       const struct ident_residuals *a, const struct ident_residuals *vb,
		       const struct ident_residuals *va)
{
	const size_t n = res->n_params;
	printf("{\"params\": {");
	for (size_t j = 0; j < n; j++) {
		const struct ident_param *ip = &res->param[j];
		printf("%s\"%s\": {", j ? ", " : "", ip->name);
		json_num("value", ip->value, true);
		json_num("stderr", ip->stderr_value, true);
		printf("\"identifiable\": %s, ", ip->identifiable ? "true" : "false");
		json_num("start", ip->start, true);
		printf("\"at_bound\": %s, \"fixed\": %s", ip->at_bound ? "true" : "false",
		       ip->fixed ? "true" : "false");
		if (!ip->identifiable)
			printf(", \"reason\": \"%s\"", ip->why);
		printf("}");
	}
	printf("}");
	json_residuals(", ", b, a);
	printf(", \"sigma_x_m\": %.6g, \"sigma_p_MPa\": %.6g", res->sigma_x_m, res->sigma_p_Pa * 1e-6);
	printf(", \"rows\": %zu, \"lag_periods\": %d, \"iterations\": %zu, \"evaluations\": %zu",
	       b->n + 1 + (size_t)res->lag, res->lag, res->iterations, res->evaluations);
	printf(", \"correlation\": {");
	bool first = true;
	for (size_t j = 0; j < n; j++) {
		if (res->param[j].fixed)
			continue;
		printf("%s\"%s\": {", first ? "" : ", ", res->param[j].name);
		first = false;
		bool f2 = true;
		for (size_t k = 0; k < n; k++) {
			if (res->param[k].fixed)
				continue;
			printf("%s\"%s\": %.6f", f2 ? "" : ", ", res->param[k].name, res->corr[j * n + k]);
			f2 = false;
		}
		printf("}");
	}
	printf("}");
	if (vb != NULL) {
		printf(", \"validate\": {");
		json_residuals("", vb, va);
		printf("}");
	}
	printf("}\n");
}

static void print_residuals(const char *what, const struct ident_residuals *b,
			    const struct ident_residuals *a)
{
	printf("%s (%zu rows)        before        after\n", what, b->n);
	printf("  RMS x       %10.4f mm  %10.4f mm\n", b->rms_x_m * 1e3, a->rms_x_m * 1e3);
	printf("  RMS p       %10.3f kPa %10.3f kPa\n", b->rms_p_Pa * 1e-3, a->rms_p_Pa * 1e-3);
	printf("  p99 |x|     %10.4f mm  %10.4f mm\n", b->p99_x_m * 1e3, a->p99_x_m * 1e3);
	printf("  p99 |p|     %10.3f kPa %10.3f kPa\n", b->p99_p_Pa * 1e-3, a->p99_p_Pa * 1e-3);
	if (b->replay_failed || a->replay_failed)
		printf("  (a plant step failed in the replay; the state was held from there)\n");
}

static void print_human(const struct identify_opts *o, const struct recin *rec,
			const struct ident_result *res, const struct ident_residuals *b,
			const struct ident_residuals *a, const struct ident_residuals *vb,
			const struct ident_residuals *va)
{
	const size_t n = res->n_params;
	printf("identify %s: %zu rows over %.3f s, sigma x %.4g mm, p %.4g kPa (weights 1/sigma)\n",
	       o->recording, rec->n, rec->t_s[rec->n - 1] - rec->t_s[0], res->sigma_x_m * 1e3,
	       res->sigma_p_Pa * 1e-3);
	printf("measurement lag %d period(s); %zu iterations, %zu replays, %zu fit(s)%s\n", res->lag,
	       res->iterations, res->evaluations, res->refits,
	       res->status == GSL_SUCCESS ? "" : res->status == GSL_ENOPROG
				? " (stopped: no further progress)" : " (stopped: iteration limit)");
	printf("  %-10s %14s %14s %12s %9s\n", "parameter", "start", "estimate", "stderr", "stderr %");
	for (size_t j = 0; j < n; j++) {
		const struct ident_param *ip = &res->param[j];
		if (ip->fixed)
			printf("  %-10s %14.6g %14s %12s %9s  not identifiable: %s; kept at its start\n",
			       ip->name, ip->start, "-", "-", "-", ip->why);
		else
			printf("  %-10s %14.6g %14.6g %12.3g %8.3f%%%s%s%s\n", ip->name, ip->start,
			       ip->value, ip->stderr_value, 100.0 * ip->stderr_value / fabs(ip->value),
			       ip->at_bound ? "  (on its bound)" : "",
			       ip->identifiable ? "" : "  not identifiable: ",
			       ip->identifiable ? "" : ip->why);
	}
	printf("correlation of the estimates:\n  %-10s", "");
	for (size_t k = 0; k < n; k++)
		if (!res->param[k].fixed)
			printf(" %8s", res->param[k].name);
	putchar('\n');
	for (size_t j = 0; j < n; j++) {
		if (res->param[j].fixed)
			continue;
		printf("  %-10s", res->param[j].name);
		for (size_t k = 0; k < n; k++)
			if (!res->param[k].fixed)
				printf(" %8.4f", res->corr[j * n + k]);
		putchar('\n');
	}
	print_residuals("residuals of the fit", b, a);
	if (vb != NULL)
		print_residuals(o->validate, vb, va);
	printf("\n# pamhild config, from pamsim identify %s\n", o->recording);
	for (size_t j = 0; j < n; j++)
		if (!res->param[j].identifiable)
			printf("# %s: not identifiable from this recording (%s)%s\n", res->param[j].name,
			       res->param[j].why, res->param[j].fixed ? ", the start value" : ", the fit's value");
	printf("[plant]\n");
	pam_params_write(&res->fitted, stdout);
}

int cmd_identify(int argc, char **argv)
{
	struct identify_opts o;
	parse_args(&o, argc, argv);
	struct pam_params start;
	start_params(&o, &start);

	struct recin rec, val;
	read_or_die(o.recording, &rec);
	if (o.validate != NULL)
		read_or_die(o.validate, &val);

	/* a rig's measurement may lag its inputs: chosen by the fit unless given */
	if (!o.lag_given)
		o.cfg.lag = rec.rows_measured > 0 ? -1 : 0;
	struct ident_result *res = malloc(sizeof *res);
	if (res == NULL)
		die("out of memory");
	char msg[400];
	int rc = ident_fit(&rec, &start, o.names, o.n_names, &o.cfg, res, msg, sizeof msg);
	if (rc == -2)
		die("identify: %s", msg);
	if (rc != 0) {
		fprintf(stderr, "pamsim: identify: %s\n", msg);
		return 1;
	}
	struct ident_residuals before, after, vbefore, vafter;
	residuals_or_fail(&rec, &start, res->lag, &before, o.recording);
	residuals_or_fail(&rec, &res->fitted, res->lag, &after, o.recording);
	if (o.validate != NULL) {
		residuals_or_fail(&val, &start, res->lag, &vbefore, o.validate);
		residuals_or_fail(&val, &res->fitted, res->lag, &vafter, o.validate);
	}
	const struct ident_residuals *vb = o.validate ? &vbefore : NULL;
	const struct ident_residuals *va = o.validate ? &vafter : NULL;
	if (o.json)
		print_json(res, &before, &after, vb, va);
	else
		print_human(&o, &rec, res, &before, &after, vb, va);
	free(res);
	recin_free(&rec);
	if (o.validate != NULL)
		recin_free(&val);
	return 0;
}
