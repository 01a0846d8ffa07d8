/* cli.c - pamsim's shared options, their parsing and the output helpers
 * (cli.h). */
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

const char pamsim_usage_text[] =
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
	"  identify RECORDING [--params m_M,h,zeta,k1,r,q] [--fixed k=v]... [--validate REC2]\n"
	"           [--json] [--sigma-x M] [--sigma-p MPA] [--lag auto|N] [--max-rel-stderr R]\n"
	"      fit plant parameters to a pamhild recording by replay (docs/identification.md)\n"
	"  params      the --set names, units, defaults and bounds\n"
	"      --plot: lift-lower Figs. 4-5, separation* Fig. 6, table6; operator-force writes\n"
	"      FILE.png (Fig. 8), FILE-fig9.png and FILE-fig10.png\n"
	"  paper [--outdir DIR] [--set k=v]... [--rate HZ]\n"
	"      every scenario, the headline table paper vs pamsim, all plots\n";

void die(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fputs("pamsim: ", stderr);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
	va_end(ap);
	exit(EXIT_BAD_INPUT);
}

double parse_num(const char *opt, const char *text, double lo, double hi,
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

void run_opts_init(struct run_opts *o)
{
	memset(o, 0, sizeof *o);
	o->rate_hz = 1000.0;
	pam_integrator_cfg_default(&o->integ);
}

void add_set(struct run_opts *o, const char *kv)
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

void apply_sets(const struct run_opts *o, struct pam_params *p)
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

void make_dir(const char *dir)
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

FILE *open_out(const char *path)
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

const char *scratch_dir(void)
{
	if (scratch[0] == '\0') {
		snprintf(scratch, sizeof scratch, "/tmp/pamsim-XXXXXX");
		if (mkdtemp(scratch) == NULL)
			die("cannot create a scratch directory in /tmp: %s", strerror(errno));
		atexit(remove_scratch);
	}
	return scratch;
}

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

int parse_cli(struct cli *c, int argc, char **argv)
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
			fputs(pamsim_usage_text, stdout);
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

void cli_init(struct cli *c, const char *cmd, const int *allowed)
{
	memset(c, 0, sizeof *c);
	run_opts_init(&c->run);
	c->cmd = cmd;
	c->allowed = allowed;
}

void muscle_from_cli(const struct cli *c, struct pam_muscle *mu)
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

