/* pamsim - offline runs of the PAM manipulator plant: the paper's scenarios
 * with their headline figures, CSV traces and gnuplot PNGs, the static force
 * and equilibrium tables, a least-squares fit of eq. (1) to a measured force
 * map, and `pamsim paper`, which reproduces every figure at once.
 * Bad input exits 2 with one line naming what is wrong. */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>

#include "csvin.h"
#include "pam_fit.h"
#include "pam_headline.h"
#include "pam_model.h"
#include "pam_plant.h"
#include "pam_presets.h"
#include "pam_statics.h"
#include "plot.h"
#include "safety_run.h"
#include "safety_run.h"
#include "scenario.h"

#define EXIT_BAD_INPUT 2
#define MAX_SETS 64
#define DEG (M_PI / 180.0)

static const char usage_text[] =
	"usage: pamsim COMMAND ...\n"
	"  scenario NAME [--csv FILE] [--plot FILE.png] [--json] [--set k=v]... [--rate HZ]\n"
	"                [--integrator rt|erk-rk4|erk-dp|erk-adaptive|cvode-bdf|cvode-adams]\n"
	"                [--rtol R]"
	"                [--verbose]\n"
	"      NAME: lift-lower, separation, separation-damped, separation-triggered,\n"
	"            operator-force, table6\n"
	"  force --muscle DMSP-10|20|40 --length L0_m [--r R_m --q Q_N_per_m --alpha0 DEG]\n"
	"      stdin: contraction_m,pressure_MPa (gauge) -> contraction_m,pressure_MPa,force_N\n"
	"  equilibrium --muscle M --length L0_m --load KG --pressures P1,P2,... (gauge MPa)\n"
	"      -> pressure_MPa,contraction_mm\n"
	"  fit --muscle M --length L0_m [--fit-alpha0] [--json] data.csv\n"
	"      data: contraction_m,pressure_MPa,force_N\n"
	"  params      the --set names, units, defaults and bounds\n"
	"      --plot: lift-lower Figs. 4-5, separation* Fig. 6, table6; operator-force writes\n"
	"      FILE.png (Fig. 8), FILE-fig9.png and FILE-fig10.png\n"
	"  paper [--outdir DIR] [--set k=v]... [--rate HZ]\n"
	"      every scenario, the headline table paper vs pamsim, all plots\n";

static void die(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));
static void die(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fputs("pamsim: ", stderr);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
	va_end(ap);
	exit(EXIT_BAD_INPUT);
}

static double parse_num(const char *opt, const char *text, double lo, double hi,
			const char *unit)
{
	char *end = NULL;
	errno = 0;
	const double v = strtod(text, &end);
	if (end == text || *end != '\0' || errno == ERANGE || !isfinite(v))
		die("%s '%s': not a number", opt, text);
	if (!(v >= lo && v <= hi))
		die("%s %g: must be in [%g, %g]%s%s", opt, v, lo, hi, unit[0] ? " " : "", unit);
	return v;
}

/* ---- options shared by the run commands ---- */

struct run_opts {
	const char *sets[MAX_SETS];
	int nsets;
	double rate_hz;
	struct pam_integrator_cfg integ;
	bool verbose;
};

static void run_opts_init(struct run_opts *o)
{
	memset(o, 0, sizeof *o);
	o->rate_hz = 1000.0;
	pam_integrator_cfg_default(&o->integ);
}

static void add_set(struct run_opts *o, const char *kv)
{
	if (o->nsets == MAX_SETS)
		die("--set: at most %d overrides", MAX_SETS);
	if (strchr(kv, '=') == NULL || kv[0] == '=')
		die("--set '%s': expected NAME=VALUE", kv);
	o->sets[o->nsets++] = kv;
}

static void parse_integrator(struct run_opts *o, const char *name)
{
	static const struct {
		const char *name;
		enum pam_integrator_kind kind;
	} kinds[] = {
		{"rt", PAM_INTEG_RT}, /* the default */
		{"erk-rk4", PAM_INTEG_ERK_RK4},
		{"erk-dp", PAM_INTEG_ERK_DP},
		{"erk-adaptive", PAM_INTEG_ERK_ADAPTIVE},
		{"cvode-bdf", PAM_INTEG_CVODE_BDF},
		{"cvode-adams", PAM_INTEG_CVODE_ADAMS},
	};
	for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++) {
		if (strcmp(name, kinds[i].name) == 0) {
			o->integ.kind = kinds[i].kind;
			return;
		}
	}
	die("--integrator '%s': must be rt, erk-rk4, erk-dp, erk-adaptive, cvode-bdf or "
	    "cvode-adams",
	    name);
}

static void apply_sets(const struct run_opts *o, struct pam_params *p)
{
	struct pam_error err = {0};
	for (int i = 0; i < o->nsets; i++) {
		char name[64];
		const char *eq = strchr(o->sets[i], '=');
		const size_t n = (size_t)(eq - o->sets[i]);
		if (n >= sizeof name)
			die("--set '%s': name too long", o->sets[i]);
		memcpy(name, o->sets[i], n);
		name[n] = '\0';
		if (pam_params_set(p, name, eq + 1, &err) != PAM_OK)
			die("--set %s: %s", o->sets[i], err.msg);
	}
}

static void make_dir(const char *dir)
{
	char path[4096];
	snprintf(path, sizeof path, "%s", dir);
	for (char *p = path + 1; *p; p++) {
		if (*p == '/') {
			*p = '\0';
			(void)mkdir(path, 0755);
			*p = '/';
		}
	}
	if (mkdir(path, 0755) != 0 && errno != EEXIST)
		die("--outdir %s: %s", dir, strerror(errno));
}

static FILE *open_out(const char *path)
{
	FILE *f = fopen(path, "w");
	if (f == NULL)
		die("cannot write %s: %s", path, strerror(errno));
	return f;
}

/* A scratch directory for the CSVs behind a --plot without --csv; removed at exit. */
static char scratch[64];

static void remove_scratch(void)
{
	DIR *d = opendir(scratch);
	if (d == NULL)
		return;
	for (struct dirent *e; (e = readdir(d)) != NULL;) {
		char path[512];
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		snprintf(path, sizeof path, "%s/%s", scratch, e->d_name);
		(void)unlink(path);
	}
	closedir(d);
	(void)rmdir(scratch);
}

static const char *scratch_dir(void)
{
	if (scratch[0] == '\0') {
		snprintf(scratch, sizeof scratch, "/tmp/pamsim-XXXXXX");
		if (mkdtemp(scratch) == NULL)
			die("cannot create a scratch directory in /tmp: %s", strerror(errno));
		atexit(remove_scratch);
	}
	return scratch;
}

/* ---- dynamic scenarios ---- */

static struct pam_headline g_headline; /* large: static storage */

/* Table 5, then the scenario's own sets, then the user's, then extra_set. */
static void scenario_params(const struct pam_scenario *sc, const struct run_opts *o,
			    const char *extra_set, struct pam_params *params)
{
	struct pam_error err = {0};
	pam_params_table5(params);
	if (pam_scenario_apply_sets(sc, params, &err) != PAM_OK)
		die("scenario %s: %s", sc->name, err.msg);
	apply_sets(o, params);
	if (extra_set) {
		struct run_opts one;
		run_opts_init(&one);
		add_set(&one, extra_set);
		apply_sets(&one, params);
	}
}

static int run_dynamic(const struct pam_scenario *sc, const struct run_opts *o,
		       const char *extra_set, const char *csv_path, struct pam_run_result *res)
{
	struct pam_params params;
	struct pam_run_cfg cfg;
	struct pam_error err = {0};

	scenario_params(sc, o, extra_set, &params);
	pam_run_cfg_default(&cfg);
	cfg.rate_hz = o->rate_hz;
	cfg.integ = o->integ;
	cfg.verbose = o->verbose ? stderr : NULL;
	FILE *csv = csv_path ? open_out(csv_path) : NULL;
	cfg.csv = csv;
	const int rc = pam_scenario_run(sc, &params, &cfg, &g_headline, res, &err);
	if (csv)
		fclose(csv);
	if (rc == PAM_ERR_INPUT || rc == PAM_ERR_PARAM)
		die("scenario %s: %s", sc->name, err.msg);
	if (rc != PAM_OK) {
		fprintf(stderr, "pamsim: scenario %s: %s\n", sc->name, err.msg);
		exit(1);
	}
	return 0;
}

static void human_row(const char *key, double ours, double paper)
{
	char a[32], b[32];
	if (isfinite(ours))
		snprintf(a, sizeof a, "%.4f", ours);
	else
		snprintf(a, sizeof a, "-");
	if (isfinite(paper))
		snprintf(b, sizeof b, "%.2f", paper);
	else
		snprintf(b, sizeof b, "-");
	printf("  %-42s %10s %10s\n", key, a, b);
}

static void print_dynamic_human(const struct pam_scenario *sc, const struct pam_run_result *r)
{
	const struct pam_paper_headline *ph = &pam_paper_headline;
	const double sep = isfinite(r->fig.peak_arm_velocity_after_separation_m_s)
				   ? (sc->damper_always ? ph->peak_after_separation_damped_m_s
							: ph->peak_after_separation_m_s)
				   : NAN;

	printf("%s - %s\n", sc->name, sc->figure);
	printf("  %-42s %10s %10s\n", "figure", "pamsim", "paper");
	human_row("max_arm_position_m", r->fig.max_arm_position_m, ph->max_arm_position_m);
	human_row("max_arm_velocity_m_s", r->fig.max_arm_velocity_m_s, ph->max_arm_velocity_m_s);
	human_row("lift_time_s", r->fig.lift_time_s, ph->lift_time_s);
	human_row("lower_time_s", r->fig.lower_time_s,
		  isfinite(r->fig.lower_time_s) ? ph->lower_time_s : NAN);
	human_row("peak_arm_velocity_after_separation_m_s",
		  r->fig.peak_arm_velocity_after_separation_m_s, sep);
}

/* ---- operator force (Section 3.3) ---- */

struct opforce_all {
	struct pam_opforce_result res[16];
	int n;
};

static void eval_opforce(const struct run_opts *o, struct opforce_all *all)
{
	struct pam_params base;
	struct pam_error err = {0};

	pam_params_table4(1.5, 100.0, &base);
	apply_sets(o, &base);
	all->n = pam_opforce_case_count;
	for (int i = 0; i < all->n; i++)
		if (pam_opforce_case_eval(&pam_opforce_cases[i], &base, &all->res[i], &err) !=
		    PAM_OK)
			die("operator-force: %s", err.msg);
}

/* Wide CSV of Q(dx) for the cases of one figure; returns the case count. */
static int write_opforce_csv(const char *path, const char *figure, const struct run_opts *o,
			     const struct opforce_all *all, const char **labels)
{
	struct pam_params base;
	int idx[16] = {0}, n = 0;

	pam_params_table4(1.5, 100.0, &base);
	apply_sets(o, &base);
	for (int i = 0; i < all->n; i++)
		if (strcmp(pam_opforce_cases[i].figure, figure) == 0) {
			labels[n] = pam_opforce_cases[i].label;
			idx[n++] = i;
		}
	if (n == 0)
		die("operator-force: no case for %s", figure);
	FILE *f = open_out(path);
	const bool rel = pam_opforce_cases[idx[0]].relative;
	fprintf(f, "%s", rel ? "dx_pct" : "dx_mm");
	for (int k = 0; k < n; k++)
		fprintf(f, ",Q_%s_N", pam_opforce_cases[idx[k]].key);
	fputc('\n', f);
	const int steps = 100;
	const double span = rel ? 1.0 : 25.0; /* +-1 % of L0, +-25 mm */
	for (int s = -steps; s <= steps; s++) {
		const double u = span * s / steps;
		fprintf(f, "%.4f", u);
		for (int k = 0; k < n; k++) {
			const struct pam_opforce_case *c = &pam_opforce_cases[idx[k]];
			const struct pam_opforce_result *r = &all->res[idx[k]];
			struct pam_muscle mu = base.muscle;
			mu.L0_m = c->L0_m;
			const double dx = rel ? u / 100.0 * c->L0_m : u / 1e3;
			const double Q = pam_operator_force(&mu, base.pneu.p_atm_Pa, r->p_abs_Pa,
							    r->load_kg * base.manip.g_m_s2,
							    c->x0_m, dx);
			fprintf(f, ",%.6g", Q);
		}
		fputc('\n', f);
	}
	fclose(f);
	return n;
}

static int plot_opforce_figure(const char *dir, const char *png, const char *figure,
			       const struct run_opts *o, const struct opforce_all *all)
{
	char csv[4096], title[256];
	const char *labels[16];
	const char *num = strchr(figure, ' ') + 1;

	snprintf(csv, sizeof csv, "%s/fig%s.csv", dir, num);
	const int n = write_opforce_csv(csv, figure, o, all, labels);
	const bool rel = strcmp(figure, "Fig. 8") != 0;
	if (strcmp(figure, "Fig. 8") == 0)
		snprintf(title, sizeof title,
			 "Fig. 8: operator force vs position error, DMSP-40, m = 100 kg, x0 = 0.2 m");
	else if (strcmp(figure, "Fig. 9") == 0)
		snprintf(title, sizeof title,
			 "Fig. 9: operator force vs relative error, L0 = 1.5 m, x0 = 0.2 m, "
			 "m = T(x0, p)/g");
	else
		snprintf(title, sizeof title,
			 "Fig. 10: operator force vs relative error, L0 = 1.5 m, x0 = 0.2 m");
	return pamsim_plot_opforce(png, csv, title,
				   rel ? "relative position error dx/L0 [%]"
				       : "position error dx [mm]",
				   labels, n);
}

static void print_opforce_human(const struct opforce_all *all)
{
	printf("operator-force - Figs. 8-10: correctable range at |Q| <= 50 N\n");
	printf("  %-8s %-12s %8s %9s %9s %9s  %s\n", "figure", "case", "m [kg]", "p [MPa]",
	       "lo", "hi", "paper");
	for (int i = 0; i < all->n; i++) {
		const struct pam_opforce_case *c = &pam_opforce_cases[i];
		const struct pam_opforce_result *r = &all->res[i];
		printf("  %-8s %-12s %8.2f %9.4f %9.3f %9.3f  ", c->figure, c->label, r->load_kg,
		       (r->p_abs_Pa - 1e5) / 1e6, r->lo, r->hi);
		if (isfinite(c->paper_lo))
			printf("%g..%g", c->paper_lo, c->paper_hi);
		else
			printf("-");
		printf(" %s\n", c->relative ? "% of L0" : "mm");
	}
}

/* ---- Table 6 ---- */

static void eval_table6(const struct run_opts *o, struct pam_params *p,
			struct pam_table6_result *t6)
{
	struct pam_error err = {0};

	pam_params_table5(p);
	(void)pam_muscle_preset("DMSP-10", pam_table6_paper.L0_m, &p->muscle, NULL);
	p->manip.moving_kg = 0.0;
	p->manip.K = 1.0;
	p->manip.load_kg = 2.5;
	apply_sets(o, p);
	if (pam_table6_eval(&p->muscle, p->pneu.p_atm_Pa, p->manip.g_m_s2, t6, &err) != PAM_OK)
		die("table6: %s", err.msg);
}

static void write_table6_csv(const char *path, const struct pam_table6_result *t6)
{
	const struct pam_table6 *pt = &pam_table6_paper;
	FILE *f = open_out(path);
	fputs("p_gauge_MPa", f);
	for (int i = 0; i < PAM_TABLE6_MASSES; i++)
		fprintf(f, ",x_pamsim_%gkg_mm,x_paper_%gkg_mm", pt->load_kg[i], pt->load_kg[i]);
	fputc('\n', f);
	for (int j = 0; j < PAM_TABLE6_PRESSURES; j++) {
		fprintf(f, "%.2f", pt->p_gauge_MPa[j]);
		for (int i = 0; i < PAM_TABLE6_MASSES; i++)
			fprintf(f, ",%.3f,%.1f", t6->x_mm[i][j], pt->x_theory_mm[i][j]);
		fputc('\n', f);
	}
	fclose(f);
}

static void print_table6_human(const struct pam_table6_result *t6)
{
	const struct pam_table6 *pt = &pam_table6_paper;
	printf("table6 - Table 6 theory rows, DMSP-10, L0 = 0.4 m: contraction x [mm]\n");
	printf("  %-8s", "p [MPa]");
	for (int i = 0; i < PAM_TABLE6_MASSES; i++)
		printf("  %5.1f kg: pamsim paper", pt->load_kg[i]);
	printf("\n");
	for (int j = 0; j < PAM_TABLE6_PRESSURES; j++) {
		printf("  %-8.1f", pt->p_gauge_MPa[j]);
		for (int i = 0; i < PAM_TABLE6_MASSES; i++)
			printf("  %16.2f %5.1f", t6->x_mm[i][j], pt->x_theory_mm[i][j]);
		printf("\n");
	}
	printf("  RMS over %d points: %.3f mm; worst %.2f mm (%.1f kg at %.1f MPa)\n", t6->points,
	       t6->rms_mm, t6->max_abs_mm, pt->load_kg[t6->worst_mass],
	       pt->p_gauge_MPa[t6->worst_pressure]);
}

static void print_table6_json(const struct pam_table6_result *t6)
{
	printf("{\"table6_rms_mm\": %.6g, \"table6_max_abs_mm\": %.6g, \"table6_points\": %d}\n",
	       t6->rms_mm, t6->max_abs_mm, t6->points);
}

/* ---- Fig. 2a ---- */

static void write_fig2a_csv(const char *path)
{
	struct pam_muscle mu;
	(void)pam_muscle_preset("DMSP-10", 0.4, &mu, NULL);
	FILE *f = open_out(path);
	fputs("eps_pct", f);
	for (int k = 1; k <= 8; k++)
		fprintf(f, ",T_eq1_%.1fMPa_N,T_tondu_%.1fMPa_N", 0.1 * k, 0.1 * k);
	fputc('\n', f);
	for (int s = 0; s <= 100; s++) {
		const double eps = 0.25 * s / 100.0;
		fprintf(f, "%.3f", eps * 100.0);
		for (int k = 1; k <= 8; k++) {
			const double dp = 0.1e6 * k;
			fprintf(f, ",%.6g,%.6g", pam_force(&mu, eps * mu.L0_m, dp + 1e5, 1e5),
				pam_force_tondu_lopez(&mu, eps * mu.L0_m, dp, 1.0));
		}
		fputc('\n', f);
	}
	fclose(f);
}

/* ---- commands ---- */

enum {
	OPT_CSV = 1000,
	OPT_PLOT,
	OPT_JSON,
	OPT_SET,
	OPT_RATE,
	OPT_INTEGRATOR,
	OPT_RTOL,
	OPT_VERBOSE,
	OPT_MUSCLE,
	OPT_LENGTH,
	OPT_R,
	OPT_Q,
	OPT_ALPHA0,
	OPT_LOAD,
	OPT_PRESSURES,
	OPT_FIT_ALPHA0,
	OPT_OUTDIR,
	OPT_HELP,
};

static const struct option long_opts[] = {
	{"csv", required_argument, NULL, OPT_CSV},
	{"plot", required_argument, NULL, OPT_PLOT},
	{"json", no_argument, NULL, OPT_JSON},
	{"set", required_argument, NULL, OPT_SET},
	{"rate", required_argument, NULL, OPT_RATE},
	{"integrator", required_argument, NULL, OPT_INTEGRATOR},
	{"rtol", required_argument, NULL, OPT_RTOL},
	{"verbose", no_argument, NULL, OPT_VERBOSE},
	{"muscle", required_argument, NULL, OPT_MUSCLE},
	{"length", required_argument, NULL, OPT_LENGTH},
	{"r", required_argument, NULL, OPT_R},
	{"q", required_argument, NULL, OPT_Q},
	{"alpha0", required_argument, NULL, OPT_ALPHA0},
	{"load", required_argument, NULL, OPT_LOAD},
	{"pressures", required_argument, NULL, OPT_PRESSURES},
	{"fit-alpha0", no_argument, NULL, OPT_FIT_ALPHA0},
	{"outdir", required_argument, NULL, OPT_OUTDIR},
	{"help", no_argument, NULL, OPT_HELP},
	{NULL, 0, NULL, 0},
};

struct cli {
	struct run_opts run;
	const char *csv, *plot, *muscle, *pressures, *outdir;
	bool json, fit_alpha0;
	double length, r, q, alpha0_deg, load;
	bool have_length, have_r, have_q, have_alpha0, have_load;
	/* which options a command accepts, for a clear error on the others */
	const char *cmd;
	const int *allowed;
};

static bool opt_allowed(const int *allowed, int opt)
{
	for (; *allowed; allowed++)
		if (*allowed == opt)
			return true;
	return false;
}

static const char *opt_name(int opt)
{
	for (const struct option *o = long_opts; o->name; o++)
		if (o->val == opt)
			return o->name;
	return "?";
}

/* Parses argv (argv[0] is the command); returns the index of the first operand. */
static int parse_cli(struct cli *c, int argc, char **argv)
{
	int opt;
	optind = 1;
	opterr = 0;
	while ((opt = getopt_long(argc, argv, ":", long_opts, NULL)) != -1) {
		if (opt == '?')
			die("%s: unknown option '%s'", c->cmd, argv[optind - 1]);
		if (opt == ':')
			die("%s: option '%s' needs a value", c->cmd, argv[optind - 1]);
		if (opt == OPT_HELP) {
			fputs(usage_text, stdout);
			exit(0);
		}
		if (!opt_allowed(c->allowed, opt))
			die("%s: option --%s does not apply here", c->cmd, opt_name(opt));
		switch (opt) {
		case OPT_CSV: c->csv = optarg; break;
		case OPT_PLOT: c->plot = optarg; break;
		case OPT_JSON: c->json = true; break;
		case OPT_SET: add_set(&c->run, optarg); break;
		case OPT_RATE: c->run.rate_hz = parse_num("--rate", optarg, 10, 1e5, "Hz"); break;
		case OPT_INTEGRATOR: parse_integrator(&c->run, optarg); break;
		case OPT_RTOL: c->run.integ.rtol = parse_num("--rtol", optarg, 1e-14, 1e-2, ""); break;
		case OPT_VERBOSE: c->run.verbose = true; break;
		case OPT_MUSCLE: c->muscle = optarg; break;
		case OPT_LENGTH:
			c->length = parse_num("--length", optarg, 1e-3, 100, "m");
			c->have_length = true;
			break;
		case OPT_R: c->r = parse_num("--r", optarg, 0, 1, "m"); c->have_r = true; break;
		case OPT_Q: c->q = parse_num("--q", optarg, 0, 1e6, "N/m"); c->have_q = true; break;
		case OPT_ALPHA0:
			c->alpha0_deg = parse_num("--alpha0", optarg, 0, 54.7, "deg");
			if (c->alpha0_deg <= 0.0 || c->alpha0_deg >= 54.7)
				die("--alpha0 %g: must be in (0, 54.7) deg", c->alpha0_deg);
			c->have_alpha0 = true;
			break;
		case OPT_LOAD:
			c->load = parse_num("--load", optarg, 0, 1e4, "kg");
			c->have_load = true;
			break;
		case OPT_PRESSURES: c->pressures = optarg; break;
		case OPT_FIT_ALPHA0: c->fit_alpha0 = true; break;
		case OPT_OUTDIR: c->outdir = optarg; break;
		}
	}
	return optind;
}

static void cli_init(struct cli *c, const char *cmd, const int *allowed)
{
	memset(c, 0, sizeof *c);
	run_opts_init(&c->run);
	c->cmd = cmd;
	c->allowed = allowed;
}

static void muscle_from_cli(const struct cli *c, struct pam_muscle *mu)
{
	struct pam_error err = {0};
	if (c->muscle == NULL)
		die("%s: --muscle DMSP-10|DMSP-20|DMSP-40 is required", c->cmd);
	if (!c->have_length)
		die("%s: --length L0 (m) is required", c->cmd);
	if (pam_muscle_preset(c->muscle, c->length, mu, &err) != PAM_OK)
		die("%s: %s", c->cmd, err.msg);
	if (c->have_r)
		mu->r_m = c->r;
	if (c->have_q)
		mu->q_N_per_m = c->q;
	if (c->have_alpha0)
		mu->alpha0_rad = c->alpha0_deg * DEG;
}

/* separation-triggered: the server's period logic with the safety layer */
static int run_with_safety(const struct pam_scenario *sc, const struct cli *c)
{
	static struct pam_safety_run_result r;
	struct pam_params params;
	struct pam_error err = {0};
	scenario_params(sc, &c->run, NULL, &params);
	if (c->run.integ.kind != PAM_INTEG_RT)
		die("scenario %s: runs the real-time integrator only (no --integrator)", sc->name);
	char tmp_csv[4096];
	const char *csv_path = c->csv;
	if (c->plot && csv_path == NULL) {
		snprintf(tmp_csv, sizeof tmp_csv, "%s/%s.csv", scratch_dir(), sc->name);
		csv_path = tmp_csv;
	}
	FILE *csv = csv_path ? open_out(csv_path) : NULL;
	const int rc = pam_safety_run(sc, &params, c->run.rate_hz, NULL, csv, &g_headline, &r, &err);
	if (csv)
		fclose(csv);
	if (rc != PAM_OK) {
		fprintf(stderr, "pamsim: scenario %s: %s\n", sc->name, err.msg);
		return 1;
	}
	if (c->json) {
		pam_safety_run_write_json(stdout, &r);
	} else {
		char actions[64];
		pam_safety_actions_format(r.actions, actions, sizeof actions);
		printf("%s - %s\n", sc->name, sc->figure);
		printf("  damper reading %s, k1 = %g, %g Hz\n",
		       params.manip.damper_velocity == PAM_DAMPER_ON_ARM ? "X_M' (arm)" : "x' (muscle)",
		       params.manip.k1_N_s2_per_m2, c->run.rate_hz);
		printf("  trip: %s at t = %.4f s, %lu period(s) = %.3g ms after the separation; actions %s\n",
		       pam_trip_cause_name(r.trip_cause), r.t_trip_s, r.latency_periods,
		       r.detection_latency_ms, actions);
		printf("  peak X_M' after the separation: %.3f m/s (no damper 5.905, always-on damper "
		       "3.52 on x' / 0.98 on X_M')\n",
		       r.fig.peak_arm_velocity_after_separation_m_s);
		printf("  lift before it: max X_M %.4f m, lift time %.4f s (undamped 1.3288 s)\n",
		       r.fig.max_arm_position_m, r.fig.lift_time_s);
	}
	if (c->plot) {
		const char *labels[1] = {sc->figure};
		const char *csvs[1] = {csv_path};
		return pamsim_plot_separation(c->plot, csvs, labels, 1) != 0;
	}
	return 0;
}

static int cmd_scenario(int argc, char **argv)
{
	static const int allowed[] = {OPT_CSV, OPT_PLOT, OPT_JSON, OPT_SET, OPT_RATE,
				      OPT_INTEGRATOR, OPT_RTOL, OPT_VERBOSE, 0};
	struct cli c;
	cli_init(&c, "scenario", allowed);
	const int first = parse_cli(&c, argc, argv);
	if (first >= argc)
		die("scenario: NAME is missing (lift-lower, separation, separation-damped, "
		    "separation-triggered, "
		    "operator-force, table6)");
	if (argc - first > 1)
		die("scenario: one NAME expected, got '%s' too", argv[first + 1]);
	const char *name = argv[first];
	const struct pam_scenario *sc = pam_scenario_find(name);
	if (sc == NULL)
		die("unknown scenario '%s' (lift-lower, separation, separation-damped, "
		    "separation-triggered, "
		    "operator-force, table6)",
		    name);

	if (sc->kind == PAM_SCN_DYNAMIC && sc->safety_layer)
		return run_with_safety(sc, &c);
	if (sc->kind == PAM_SCN_DYNAMIC) {
		struct pam_run_result r;
		char tmp_csv[4096];
		const char *csv = c.csv;
		if (c.plot && csv == NULL) {
			snprintf(tmp_csv, sizeof tmp_csv, "%s/%s.csv", scratch_dir(), sc->name);
			csv = tmp_csv;
		}
		run_dynamic(sc, &c.run, NULL, csv, &r);
		if (c.json)
			pam_headline_write_json(stdout, &r.fig);
		else
			print_dynamic_human(sc, &r);
		if (c.plot) {
			int rc;
			if (strcmp(sc->name, "lift-lower") == 0) {
				rc = pamsim_plot_lift_lower(c.plot, csv, "both");
			} else {
				const char *labels[1] = {sc->figure};
				const char *csvs[1] = {csv};
				rc = pamsim_plot_separation(c.plot, csvs, labels, 1);
			}
			if (rc != 0)
				return 1;
		}
		return 0;
	}
	/* static scenarios: no time stepping, --rate and the solver do not apply */
	if (sc->kind == PAM_SCN_OPERATOR_FORCE) {
		struct opforce_all all;
		eval_opforce(&c.run, &all);
		if (c.json)
			pam_headline_write_opforce_json(stdout, pam_opforce_cases, all.res, all.n);
		else
			print_opforce_human(&all);
		if (c.csv) {
			FILE *f = open_out(c.csv);
			fputs("figure,case,L0_m,load_kg,p_gauge_MPa,x0_m,dx_lo_m,dx_hi_m,lo,hi,unit\n",
			      f);
			for (int i = 0; i < all.n; i++) {
				const struct pam_opforce_case *k = &pam_opforce_cases[i];
				const struct pam_opforce_result *r = &all.res[i];
				fprintf(f, "%s,%s,%g,%.6g,%.6g,%g,%.6g,%.6g,%.6g,%.6g,%s\n", k->figure,
					k->label, r->L0_m, r->load_kg, (r->p_abs_Pa - 1e5) / 1e6,
					r->x0_m, r->range.dx_lo_m, r->range.dx_hi_m, r->lo, r->hi,
					k->relative ? "pct" : "mm");
			}
			fclose(f);
		}
		if (c.plot) {
			/* one PNG per figure: FILE.png is Fig. 8, FILE-fig9.png, FILE-fig10.png */
			char p9[4096], p10[4096];
			const size_t n = strlen(c.plot);
			const int stem = (n > 4 && strcmp(c.plot + n - 4, ".png") == 0) ? (int)n - 4
											   : (int)n;
			snprintf(p9, sizeof p9, "%.*s-fig9.png", stem, c.plot);
			snprintf(p10, sizeof p10, "%.*s-fig10.png", stem, c.plot);
			if (plot_opforce_figure(scratch_dir(), c.plot, "Fig. 8", &c.run, &all) ||
			    plot_opforce_figure(scratch_dir(), p9, "Fig. 9", &c.run, &all) ||
			    plot_opforce_figure(scratch_dir(), p10, "Fig. 10", &c.run, &all))
				return 1;
		}
		return 0;
	}
	/* table6 */
	struct pam_params p;
	struct pam_table6_result t6;
	eval_table6(&c.run, &p, &t6);
	if (c.json)
		print_table6_json(&t6);
	else
		print_table6_human(&t6);
	if (c.csv || c.plot) {
		char tmp_csv[4096];
		const char *csv = c.csv;
		if (csv == NULL) {
			snprintf(tmp_csv, sizeof tmp_csv, "%s/table6.csv", scratch_dir());
			csv = tmp_csv;
		}
		write_table6_csv(csv, &t6);
		if (c.plot && pamsim_plot_table6(c.plot, csv) != 0)
			return 1;
	}
	return 0;
}

static int cmd_force(int argc, char **argv)
{
	static const int allowed[] = {OPT_MUSCLE, OPT_LENGTH, OPT_R, OPT_Q, OPT_ALPHA0, 0};
	struct cli c;
	struct pam_muscle mu;
	struct csvin in;
	char msg[256];
	double v[2];
	int rc;

	cli_init(&c, "force", allowed);
	if (parse_cli(&c, argc, argv) < argc)
		die("force: unexpected argument '%s' (the data come on stdin)", argv[optind]);
	muscle_from_cli(&c, &mu);
	const double pA = 1e5;
	const double xmax = mu.max_contraction * mu.L0_m;
	csvin_open(&in, stdin, "stdin", 2, "contraction_m,pressure_MPa");
	printf("contraction_m,pressure_MPa,force_N\n");
	while ((rc = csvin_next(&in, v, msg, sizeof msg)) == 1) {
		if (!(v[0] >= 0.0 && v[0] <= xmax))
			die("stdin line %ld: contraction %g m: must be in [0, %g] m (25 %% of L0)",
			    in.line, v[0], xmax);
		if (!(v[1] >= 0.0 && v[1] <= 10.0))
			die("stdin line %ld: pressure %g MPa: must be in [0, 10] MPa gauge", in.line,
			    v[1]);
		printf("%.9g,%.9g,%.9g\n", v[0], v[1], pam_force(&mu, v[0], v[1] * 1e6 + pA, pA));
	}
	csvin_close(&in);
	if (rc < 0)
		die("%s", msg);
	return 0;
}

static int cmd_equilibrium(int argc, char **argv)
{
	static const int allowed[] = {OPT_MUSCLE, OPT_LENGTH, OPT_LOAD, OPT_PRESSURES, OPT_R,
				      OPT_Q, OPT_ALPHA0, 0};
	struct cli c;
	struct pam_muscle mu;
	struct pam_error err = {0};

	cli_init(&c, "equilibrium", allowed);
	if (parse_cli(&c, argc, argv) < argc)
		die("equilibrium: unexpected argument '%s'", argv[optind]);
	muscle_from_cli(&c, &mu);
	if (!c.have_load)
		die("equilibrium: --load KG is required");
	if (c.pressures == NULL)
		die("equilibrium: --pressures P1,P2,... (gauge MPa) is required");
	const double pA = 1e5, g = 9.8;
	printf("pressure_MPa,contraction_mm\n");
	char *list = strdup(c.pressures);
	if (list == NULL)
		die("out of memory");
	char *save = NULL;
	for (char *tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		const double pg = parse_num("--pressures", tok, 0, 10, "MPa gauge");
		double x = 0.0;
		if (pam_equilibrium_contraction(&mu, pA, pg * 1e6 + pA, c.load * g, &x, NULL,
						&err) != PAM_OK) {
			free(list);
			die("equilibrium: %s", err.msg);
		}
		printf("%g,%.6g\n", pg, x * 1e3);
	}
	free(list);
	return 0;
}

static int cmd_fit(int argc, char **argv)
{
	static const int allowed[] = {OPT_MUSCLE, OPT_LENGTH, OPT_FIT_ALPHA0, OPT_JSON, OPT_R,
				      OPT_Q, OPT_ALPHA0, 0};
	struct cli c;
	struct pam_muscle mu;
	struct pam_error err = {0};
	struct csvin in;
	char msg[256];
	double v[3];
	int rc;

	cli_init(&c, "fit", allowed);
	const int first = parse_cli(&c, argc, argv);
	if (first >= argc)
		die("fit: data.csv is missing (contraction_m,pressure_MPa,force_N)");
	if (argc - first > 1)
		die("fit: one data file expected, got '%s' too", argv[first + 1]);
	muscle_from_cli(&c, &mu);
	const char *path = argv[first];
	FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "r");
	if (f == NULL)
		die("fit: cannot read %s: %s", path, strerror(errno));
	const double pA = 1e5;
	const double xmax = mu.max_contraction * mu.L0_m;
	size_t n = 0, cap = 256;
	struct pam_fit_point *pts = malloc(cap * sizeof *pts);
	if (pts == NULL)
		die("out of memory");
	csvin_open(&in, f, path, 3, "contraction_m,pressure_MPa,force_N");
	while ((rc = csvin_next(&in, v, msg, sizeof msg)) == 1) {
		if (!(v[0] >= 0.0 && v[0] <= xmax))
			die("%s line %ld: contraction %g m: must be in [0, %g] m (25 %% of L0)", path,
			    in.line, v[0], xmax);
		if (!(v[1] >= 0.0 && v[1] <= 10.0))
			die("%s line %ld: pressure %g MPa: must be in [0, 10] MPa gauge", path,
			    in.line, v[1]);
		if (n == cap) {
			cap *= 2;
			struct pam_fit_point *np = realloc(pts, cap * sizeof *pts);
			if (np == NULL)
				die("out of memory");
			pts = np;
		}
		pts[n++] = (struct pam_fit_point){v[0], v[1] * 1e6 + pA, v[2]};
	}
	csvin_close(&in);
	if (f != stdin)
		fclose(f);
	if (rc < 0)
		die("%s", msg);

	struct pam_fit_result res;
	rc = pam_fit_force_map(&mu, pA, pts, n, c.fit_alpha0, &res, &err);
	free(pts);
	if (rc == PAM_ERR_INPUT)
		die("fit: %s", err.msg);
	if (rc != PAM_OK) {
		fprintf(stderr, "pamsim: fit: %s\n", err.msg);
		return 1;
	}
	static const struct {
		unsigned bit;
		const char *text;
	} bounds[] = {
		{PAM_FIT_R_AT_LOWER, "r_m >= 0"}, {PAM_FIT_R_AT_UPPER, "r_m <= 1"},
		{PAM_FIT_Q_AT_LOWER, "q_N_per_m >= 0"}, {PAM_FIT_Q_AT_UPPER, "q_N_per_m <= 1e6"},
	};
	if (c.json) {
		printf("{\"r_m\": %.8g, \"q_N_per_m\": %.8g, \"alpha0_deg\": %.8g, \"rms_N\": %.6g, "
		       "\"max_residual_N\": %.6g, \"active_bounds\": [",
		       res.r_m, res.q_N_per_m, res.alpha0_rad / DEG, res.rms_N, res.max_residual_N);
		const char *sep = "";
		for (size_t i = 0; i < sizeof bounds / sizeof bounds[0]; i++) {
			if (res.active_bounds & bounds[i].bit) {
				printf("%s\"%s\"", sep, bounds[i].text);
				sep = ", ";
			}
		}
		printf("]}\n");
	} else {
		printf("fit of eq. (1) to %zu points (%s, L0 = %g m), %zu iterations\n", res.points,
		       c.muscle, mu.L0_m, res.iterations);
		printf("  r      = %.6g m\n", res.r_m);
		printf("  q      = %.6g N/m\n", res.q_N_per_m);
		printf("  alpha0 = %.6g deg%s\n", res.alpha0_rad / DEG,
		       c.fit_alpha0 ? "" : " (fixed)");
		printf("  RMS residual %.4g N, max residual %.4g N\n", res.rms_N, res.max_residual_N);
		for (size_t i = 0; i < sizeof bounds / sizeof bounds[0]; i++)
			if (res.active_bounds & bounds[i].bit)
				printf("  bound active: %s (the unconstrained optimum lies beyond it)\n",
				       bounds[i].text);
	}
	return 0;
}

/* ---- pamsim paper ---- */

static void row(const char *what, const char *paper, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void row(const char *what, const char *paper, const char *fmt, ...)
{
	char ours[160];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(ours, sizeof ours, fmt, ap);
	va_end(ap);
	printf("| %-46s | %-16s | %-34s |\n", what, paper, ours);
}

static int cmd_paper(int argc, char **argv)
{
	static const int allowed[] = {OPT_OUTDIR, OPT_SET, OPT_RATE, OPT_INTEGRATOR, OPT_RTOL,
				      OPT_VERBOSE, 0};
	struct cli c;
	char path[4096], png[4096];
	int fails = 0;

	cli_init(&c, "paper", allowed);
	if (parse_cli(&c, argc, argv) < argc)
		die("paper: unexpected argument '%s'", argv[optind]);
	const char *dir = c.outdir ? c.outdir : "out";
	make_dir(dir);

#define OUT(buf, name) snprintf(buf, sizeof buf, "%s/%s", dir, name)
	struct pam_run_result ll, sep, sepd, sepa;
	char ll_csv[4096], sep_csv[4096], sepd_csv[4096], sepa_csv[4096];
	OUT(ll_csv, "lift-lower.csv");
	OUT(sep_csv, "separation.csv");
	OUT(sepd_csv, "separation-damped.csv");
	OUT(sepa_csv, "separation-damped-arm.csv");
	run_dynamic(pam_scenario_find("lift-lower"), &c.run, NULL, ll_csv, &ll);
	run_dynamic(pam_scenario_find("separation"), &c.run, NULL, sep_csv, &sep);
	run_dynamic(pam_scenario_find("separation-damped"), &c.run, NULL, sepd_csv, &sepd);
	run_dynamic(pam_scenario_find("separation-damped"), &c.run, "damper_velocity=arm",
		    sepa_csv, &sepa);

	struct opforce_all all;
	eval_opforce(&c.run, &all);
	struct pam_params t6p;
	struct pam_table6_result t6;
	eval_table6(&c.run, &t6p, &t6);

	const struct pam_paper_headline *ph = &pam_paper_headline;
	char paper[64];
	printf("pamsim paper: Kotkas et al. 2022 reproduced in the 'paper' reading "
	       "(docs/model.md), %g Hz fixed-step ERK\n\n",
	       c.run.rate_hz);
	printf("| %-46s | %-16s | %-34s |\n", "figure", "paper", "pamsim");
	printf("|%.48s|%.18s|%.36s|\n", "------------------------------------------------",
	       "------------------", "------------------------------------");
	snprintf(paper, sizeof paper, "%g m", ph->max_arm_position_m);
	row("max X_M (Fig. 4)", paper, "%.3f m", ll.fig.max_arm_position_m);
	snprintf(paper, sizeof paper, "%g m/s", ph->max_arm_velocity_m_s);
	row("max X_M' lift (Fig. 5)", paper, "%.3f m/s", ll.fig.max_arm_velocity_m_s);
	snprintf(paper, sizeof paper, "%g s", ph->lift_time_s);
	row("lift time, 2 % settling (Fig. 4)", paper, "%.3f s", ll.fig.lift_time_s);
	snprintf(paper, sizeof paper, "%g s", ph->lower_time_s);
	row("lowering time (Fig. 4)", paper, "%.3f s", ll.fig.lower_time_s);
	snprintf(paper, sizeof paper, "%g m/s", ph->peak_after_separation_m_s);
	row("peak X_M' after separation, no damper (Fig. 6)", paper, "%.3f m/s",
	    sep.fig.peak_arm_velocity_after_separation_m_s);
	snprintf(paper, sizeof paper, "%g m/s", ph->peak_after_separation_damped_m_s);
	row("same, damper k1 = 1300 on x' (eq. 9)", paper, "%.3f m/s",
	    sepd.fig.peak_arm_velocity_after_separation_m_s);
	row("same, damper k1 = 1300 on X_M'", paper, "%.3f m/s",
	    sepa.fig.peak_arm_velocity_after_separation_m_s);
	row("Table 6 theory rows (21 points)", "-", "RMS %.2f mm; worst %.1f mm (%.1f kg, %.1f MPa)",
	    t6.rms_mm, t6.max_abs_mm, pam_table6_paper.load_kg[t6.worst_mass],
	    pam_table6_paper.p_gauge_MPa[t6.worst_pressure]);
	for (int i = 0; i < all.n; i++) {
		const struct pam_opforce_case *k = &pam_opforce_cases[i];
		char what[96];
		if (!isfinite(k->paper_lo) && strcmp(k->figure, "Fig. 9") != 0)
			continue;
		snprintf(what, sizeof what, "%s range at 50 N, %s", k->figure, k->label);
		if (isfinite(k->paper_lo))
			snprintf(paper, sizeof paper, "%g..%+g %s", k->paper_lo, k->paper_hi,
				 k->relative ? "%" : "mm");
		else
			snprintf(paper, sizeof paper, "-");
		row(what, paper, "%.2f..%+.2f %s", all.res[i].lo, all.res[i].hi,
		    k->relative ? "%" : "mm");
	}

	/* CSVs and plots */
	OUT(path, "operator-force.csv");
	FILE *f = open_out(path);
	fputs("figure,case,lo,hi,unit\n", f);
	for (int i = 0; i < all.n; i++)
		fprintf(f, "%s,%s,%.6g,%.6g,%s\n", pam_opforce_cases[i].figure,
			pam_opforce_cases[i].label, all.res[i].lo, all.res[i].hi,
			pam_opforce_cases[i].relative ? "pct" : "mm");
	fclose(f);
	OUT(png, "fig4.png");
	fails += pamsim_plot_lift_lower(png, ll_csv, "fig4") != 0;
	OUT(png, "fig5.png");
	fails += pamsim_plot_lift_lower(png, ll_csv, "fig5") != 0;
	{
		const char *csvs[3] = {sep_csv, sepd_csv, sepa_csv};
		const char *labels[3] = {"no damper", "damper k1 = 1300 on x'' (eq. 9)",
					 "damper k1 = 1300 on X_M''"};
		OUT(png, "fig6.png");
		fails += pamsim_plot_separation(png, csvs, labels, 3) != 0;
	}
	OUT(png, "fig8.png");
	fails += plot_opforce_figure(dir, png, "Fig. 8", &c.run, &all) != 0;
	OUT(png, "fig9.png");
	fails += plot_opforce_figure(dir, png, "Fig. 9", &c.run, &all) != 0;
	OUT(png, "fig10.png");
	fails += plot_opforce_figure(dir, png, "Fig. 10", &c.run, &all) != 0;
	OUT(path, "table6.csv");
	write_table6_csv(path, &t6);
	OUT(png, "table6.png");
	fails += pamsim_plot_table6(png, path) != 0;
	OUT(path, "fig2a.csv");
	write_fig2a_csv(path);
	OUT(png, "fig2a.png");
	fails += pamsim_plot_fig2a(png, path, 8) != 0;
#undef OUT
	printf("\nwrote %s/: fig2a.png fig4.png fig5.png fig6.png fig8.png fig9.png fig10.png "
	       "table6.png and the CSVs behind them%s\n",
	       dir, fails ? " (some plots FAILED)" : "");
	return fails ? 1 : 0;
}

int main(int argc, char **argv)
{
	gsl_set_error_handler_off(); /* every GSL status is checked */
	if (argc < 2)
		die("a command is missing (scenario, force, equilibrium, fit, params, paper; "
		    "--help)");
	const char *cmd = argv[1];
	if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
		fputs(usage_text, stdout);
		return 0;
	}
	if (strcmp(cmd, "scenario") == 0)
		return cmd_scenario(argc - 1, argv + 1);
	if (strcmp(cmd, "force") == 0)
		return cmd_force(argc - 1, argv + 1);
	if (strcmp(cmd, "equilibrium") == 0)
		return cmd_equilibrium(argc - 1, argv + 1);
	if (strcmp(cmd, "fit") == 0)
		return cmd_fit(argc - 1, argv + 1);
	if (strcmp(cmd, "params") == 0) {
		if (argc > 2)
			die("params: unexpected argument '%s'", argv[2]);
		pam_params_describe(stdout);
		return 0;
	}
	if (strcmp(cmd, "paper") == 0)
		return cmd_paper(argc - 1, argv + 1);
	die("unknown command '%s' (scenario, force, equilibrium, fit, params, paper)", cmd);
}
