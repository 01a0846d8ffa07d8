/* cmd_paper.c - `pamsim paper`: every scenario and figure of the paper at
 * once, the headline table paper vs pamsim, and all plots. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "dynamic.h"
#include "figures.h"
#include "plot.h"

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

/* everything `pamsim paper` computes */
struct paper_runs {
	struct pam_run_result ll, sep, sepd, sepa;
	char ll_csv[4096], sep_csv[4096], sepd_csv[4096], sepa_csv[4096];
	struct opforce_all all;
	struct pam_table6_result t6;
};

static void out_path(char *buf, size_t n, const char *dir, const char *name)
{
	snprintf(buf, n, "%s/%s", dir, name);
}

static void paper_run(const struct run_opts *o, const char *dir, struct paper_runs *r)
{
	out_path(r->ll_csv, sizeof r->ll_csv, dir, "lift-lower.csv");
	out_path(r->sep_csv, sizeof r->sep_csv, dir, "separation.csv");
	out_path(r->sepd_csv, sizeof r->sepd_csv, dir, "separation-damped.csv");
	out_path(r->sepa_csv, sizeof r->sepa_csv, dir, "separation-damped-arm.csv");
	run_dynamic(pam_scenario_find("lift-lower"), o, NULL, r->ll_csv, &r->ll);
	run_dynamic(pam_scenario_find("separation"), o, NULL, r->sep_csv, &r->sep);
	run_dynamic(pam_scenario_find("separation-damped"), o, NULL, r->sepd_csv, &r->sepd);
	run_dynamic(pam_scenario_find("separation-damped"), o, "damper_velocity=arm", r->sepa_csv,
		    &r->sepa);
	eval_opforce(o, &r->all);
	struct pam_params t6p;
	eval_table6(o, &t6p, &r->t6);
}

static void paper_table(const struct run_opts *o, const struct paper_runs *r)
{
	const struct pam_paper_headline *ph = &pam_paper_headline;
	char paper[64];
	printf("pamsim paper: Kotkas et al. 2022 reproduced in the 'paper' reading "
	       "(docs/model.md), %g Hz, the real-time integrator\n\n",
	       o->rate_hz);
	printf("| %-46s | %-16s | %-34s |\n", "figure", "paper", "pamsim");
	printf("|%.48s|%.18s|%.36s|\n", "------------------------------------------------",
	       "------------------", "------------------------------------");
	snprintf(paper, sizeof paper, "%g m", ph->max_arm_position_m);
	row("max X_M (Fig. 4)", paper, "%.3f m", r->ll.fig.max_arm_position_m);
	snprintf(paper, sizeof paper, "%g m/s", ph->max_arm_velocity_m_s);
	row("max X_M' lift (Fig. 5)", paper, "%.3f m/s", r->ll.fig.max_arm_velocity_m_s);
	snprintf(paper, sizeof paper, "%g s", ph->lift_time_s);
	row("lift time, 2 % settling (Fig. 4)", paper, "%.3f s", r->ll.fig.lift_time_s);
	snprintf(paper, sizeof paper, "%g s", ph->lower_time_s);
	row("lowering time (Fig. 4)", paper, "%.3f s", r->ll.fig.lower_time_s);
	snprintf(paper, sizeof paper, "%g m/s", ph->peak_after_separation_m_s);
	row("peak X_M' after separation, no damper (Fig. 6)", paper, "%.3f m/s",
	    r->sep.fig.peak_arm_velocity_after_separation_m_s);
	snprintf(paper, sizeof paper, "%g m/s", ph->peak_after_separation_damped_m_s);
	row("same, damper k1 = 1300 on x' (eq. 9)", paper, "%.3f m/s",
	    r->sepd.fig.peak_arm_velocity_after_separation_m_s);
	row("same, damper k1 = 1300 on X_M'", paper, "%.3f m/s",
	    r->sepa.fig.peak_arm_velocity_after_separation_m_s);
	row("Table 6 theory rows (21 points)", "-", "RMS %.2f mm; worst %.1f mm (%.1f kg, %.1f MPa)",
	    r->t6.rms_mm, r->t6.max_abs_mm, pam_table6_paper.load_kg[r->t6.worst_mass],
	    pam_table6_paper.p_gauge_MPa[r->t6.worst_pressure]);
	for (int i = 0; i < r->all.n; i++) {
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
		row(what, paper, "%.2f..%+.2f %s", r->all.res[i].lo, r->all.res[i].hi,
		    k->relative ? "%" : "mm");
	}
}

/* the CSVs and plots; returns the number of plots that failed */
static int paper_files(const struct run_opts *o, const char *dir, const struct paper_runs *r)
{
	char path[4096], png[4096];
	int fails = 0;
	out_path(path, sizeof path, dir, "operator-force.csv");
	FILE *f = open_out(path);
	fputs("figure,case,lo,hi,unit\n", f);
	for (int i = 0; i < r->all.n; i++)
		fprintf(f, "%s,%s,%.6g,%.6g,%s\n", pam_opforce_cases[i].figure,
			pam_opforce_cases[i].label, r->all.res[i].lo, r->all.res[i].hi,
			pam_opforce_cases[i].relative ? "pct" : "mm");
	fclose(f);
	out_path(png, sizeof png, dir, "fig4.png");
	fails += pamsim_plot_lift_lower(png, r->ll_csv, "fig4") != 0;
	out_path(png, sizeof png, dir, "fig5.png");
	fails += pamsim_plot_lift_lower(png, r->ll_csv, "fig5") != 0;
	const char *csvs[3] = {r->sep_csv, r->sepd_csv, r->sepa_csv};
	const char *labels[3] = {"no damper", "damper k1 = 1300 on x'' (eq. 9)",
				 "damper k1 = 1300 on X_M''"};
	out_path(png, sizeof png, dir, "fig6.png");
	fails += pamsim_plot_separation(png, csvs, labels, 3) != 0;
	static const char *const opforce[3][2] = {
		{"fig8.png", "Fig. 8"}, {"fig9.png", "Fig. 9"}, {"fig10.png", "Fig. 10"}};
	for (int i = 0; i < 3; i++) {
		out_path(png, sizeof png, dir, opforce[i][0]);
		fails += plot_opforce_figure(dir, png, opforce[i][1], o, &r->all) != 0;
	}
	out_path(path, sizeof path, dir, "table6.csv");
	write_table6_csv(path, &r->t6);
	out_path(png, sizeof png, dir, "table6.png");
	fails += pamsim_plot_table6(png, path) != 0;
	out_path(path, sizeof path, dir, "fig2a.csv");
	write_fig2a_csv(path);
	out_path(png, sizeof png, dir, "fig2a.png");
	fails += pamsim_plot_fig2a(png, path, 8) != 0;
	return fails;
}

int cmd_paper(int argc, char **argv)
{
	static const int allowed[] = {OPT_OUTDIR, OPT_SET, OPT_RATE, OPT_INTEGRATOR, OPT_RTOL,
				      OPT_VERBOSE, 0};
	static struct paper_runs r; /* large */
	struct cli c;

	cli_init(&c, "paper", allowed);
	const int first = parse_cli(&c, argc, argv);
	if (first < argc)
		die("paper: unexpected argument '%s'", argv[first]);
	const char *dir = c.outdir ? c.outdir : "out";
	make_dir(dir);
	paper_run(&c.run, dir, &r);
	paper_table(&c.run, &r);
	const int fails = paper_files(&c.run, dir, &r);
	printf("\nwrote %s/: fig2a.png fig4.png fig5.png fig6.png fig8.png fig9.png fig10.png "
	       "table6.png and the CSVs behind them%s\n",
	       dir, fails ? " (some plots FAILED)" : "");
	return fails ? 1 : 0;
}
