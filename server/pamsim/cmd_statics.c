/* cmd_statics.c - the static commands: `pamsim force` (eq. (1) over a
 * table on stdin), `pamsim equilibrium` (contraction under a hanging load)
 * and `pamsim fit` (eq. (1) fitted to a measured force map). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "csvin.h"
#include "pam_fit.h"
#include "pam_statics.h"

int cmd_force(int argc, char **argv)
{
	static const int allowed[] = {OPT_MUSCLE, OPT_LENGTH, OPT_R, OPT_Q, OPT_ALPHA0, 0};
	struct cli c;
	struct pam_muscle mu;
	struct csvin in;
	char msg[256];
	double v[2];
	int rc;

	cli_init(&c, "force", allowed);
	const int first = parse_cli(&c, argc, argv);
	if (first < argc)
		die("force: unexpected argument '%s' (the data come on stdin)", argv[first]);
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

int cmd_equilibrium(int argc, char **argv)
{
	static const int allowed[] = {OPT_MUSCLE, OPT_LENGTH, OPT_LOAD, OPT_PRESSURES, OPT_R,
				      OPT_Q, OPT_ALPHA0, 0};
	struct cli c;
	struct pam_muscle mu;
	struct pam_error err = {0};

	cli_init(&c, "equilibrium", allowed);
	const int first = parse_cli(&c, argc, argv);
	if (first < argc)
		die("equilibrium: unexpected argument '%s'", argv[first]);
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

/* the force map of `pamsim fit`: contraction_m,pressure_MPa (gauge),force_N;
 * malloc'ed, *n points */
static struct pam_fit_point *read_force_map(const char *path, const struct pam_muscle *mu,
					    double pA, size_t *n_out)
{
	struct csvin in;
	char msg[256];
	double v[3];
	int rc;
	FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "r");
	if (f == NULL)
		die("fit: cannot read %s: %s", path, strerror(errno));
	const double xmax = mu->max_contraction * mu->L0_m;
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
	*n_out = n;
	return pts;
}

static const struct {
	unsigned bit;
	const char *text;
} fit_bounds[] = {
	{PAM_FIT_R_AT_LOWER, "r_m >= 0"}, {PAM_FIT_R_AT_UPPER, "r_m <= 1"},
	{PAM_FIT_Q_AT_LOWER, "q_N_per_m >= 0"}, {PAM_FIT_Q_AT_UPPER, "q_N_per_m <= 1e6"},
};
#define FIT_BOUNDS (sizeof fit_bounds / sizeof fit_bounds[0])

static void print_fit_json(const struct pam_fit_result *res)
{
	printf("{\"r_m\": %.8g, \"q_N_per_m\": %.8g, \"alpha0_deg\": %.8g, \"rms_N\": %.6g, "
	       "\"max_residual_N\": %.6g, \"active_bounds\": [",
	       res->r_m, res->q_N_per_m, res->alpha0_rad / DEG, res->rms_N, res->max_residual_N);
	const char *sep = "";
	for (size_t i = 0; i < FIT_BOUNDS; i++) {
		if (res->active_bounds & fit_bounds[i].bit) {
			printf("%s\"%s\"", sep, fit_bounds[i].text);
			sep = ", ";
		}
	}
	printf("]}\n");
}

static void print_fit_human(const struct pam_fit_result *res, const struct cli *c,
			    const struct pam_muscle *mu)
{
	printf("fit of eq. (1) to %zu points (%s, L0 = %g m), %zu iterations\n", res->points,
	       c->muscle, mu->L0_m, res->iterations);
	printf("  r      = %.6g m\n", res->r_m);
	printf("  q      = %.6g N/m\n", res->q_N_per_m);
	printf("  alpha0 = %.6g deg%s\n", res->alpha0_rad / DEG, c->fit_alpha0 ? "" : " (fixed)");
	printf("  RMS residual %.4g N, max residual %.4g N\n", res->rms_N, res->max_residual_N);
	for (size_t i = 0; i < FIT_BOUNDS; i++)
		if (res->active_bounds & fit_bounds[i].bit)
			printf("  bound active: %s (the unconstrained optimum lies beyond it)\n",
			       fit_bounds[i].text);
}

int cmd_fit(int argc, char **argv)
{
	static const int allowed[] = {OPT_MUSCLE, OPT_LENGTH, OPT_FIT_ALPHA0, OPT_JSON, OPT_R,
				      OPT_Q, OPT_ALPHA0, 0};
	struct cli c;
	struct pam_muscle mu;
	struct pam_error err = {0};

	cli_init(&c, "fit", allowed);
	const int first = parse_cli(&c, argc, argv);
	if (first >= argc)
		die("fit: data.csv is missing (contraction_m,pressure_MPa,force_N)");
	if (argc - first > 1)
		die("fit: one data file expected, got '%s' too", argv[first + 1]);
	muscle_from_cli(&c, &mu);
	const double pA = 1e5;
	size_t n = 0;
	struct pam_fit_point *pts = read_force_map(argv[first], &mu, pA, &n);
	struct pam_fit_result res;
	const int rc = pam_fit_force_map(&mu, pA, pts, n, c.fit_alpha0, &res, &err);
	free(pts);
	if (rc == PAM_ERR_INPUT)
		die("fit: %s", err.msg);
	if (rc != PAM_OK) {
		fprintf(stderr, "pamsim: fit: %s\n", err.msg);
		return 1;
	}
	if (c.json)
		print_fit_json(&res);
	else
		print_fit_human(&res, &c, &mu);
	return 0;
}
