/* cli.h - pamsim's command line: the options every command shares, their
 * parsing with a clear error for an option a command does not take, and
 * the output helpers. Bad input exits 2 with one line naming what is wrong
 * (die): the one error convention of the program's front end. */
#ifndef PAMSIM_CLI_H
#define PAMSIM_CLI_H

#include <math.h>
#include <stdbool.h>
#include <stdio.h>

#include "pam_plant.h"

#define EXIT_BAD_INPUT 2
#define MAX_SETS 64
#define DEG (M_PI / 180.0)

extern const char pamsim_usage_text[];

void die(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));
/* a number in [lo, hi], or die naming the option and the bound */
double parse_num(const char *opt, const char *text, double lo, double hi, const char *unit);

/* ---- options shared by the run commands ---- */
struct run_opts {
	const char *sets[MAX_SETS];
	int nsets;
	double rate_hz;
	struct pam_integrator_cfg integ;
	bool verbose;
};
void run_opts_init(struct run_opts *o);
void add_set(struct run_opts *o, const char *kv);
void apply_sets(const struct run_opts *o, struct pam_params *p);

/* ---- every option of every command ---- */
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
void cli_init(struct cli *c, const char *cmd, const int *allowed);
/* Parses argv (argv[0] is the command); returns the index of the first operand. */
int parse_cli(struct cli *c, int argc, char **argv);
/* --muscle and --length (required), --r --q --alpha0 (optional) */
void muscle_from_cli(const struct cli *c, struct pam_muscle *mu);

/* ---- output ---- */
void make_dir(const char *dir);
FILE *open_out(const char *path);
/* a scratch directory for the CSVs behind a --plot without --csv; removed at exit */
const char *scratch_dir(void);

#endif /* PAMSIM_CLI_H */
