/* figures.h - the paper's static figures: the operator-force ranges of
 * Figs. 8-10, Table 6, the Fig. 2a force curves (tables, CSVs, plots),
 * shared by `pamsim scenario` and `pamsim paper`. */
#ifndef PAMSIM_FIGURES_H
#define PAMSIM_FIGURES_H

#include "cli.h"
#include "pam_presets.h"
#include "pam_statics.h"

struct opforce_all {
	struct pam_opforce_result res[16];
	int n;
};
void eval_opforce(const struct run_opts *o, struct opforce_all *all);
/* one figure ("Fig. 8", "Fig. 9", "Fig. 10") as a PNG, its CSV in dir */
int plot_opforce_figure(const char *dir, const char *png, const char *figure,
			const struct run_opts *o, const struct opforce_all *all);
void print_opforce_human(const struct opforce_all *all);

void eval_table6(const struct run_opts *o, struct pam_params *p, struct pam_table6_result *t6);
void write_table6_csv(const char *path, const struct pam_table6_result *t6);
void print_table6_human(const struct pam_table6_result *t6);
void print_table6_json(const struct pam_table6_result *t6);

void write_fig2a_csv(const char *path);

#endif /* PAMSIM_FIGURES_H */
