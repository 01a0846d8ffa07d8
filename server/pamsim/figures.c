/* figures.c - the paper's static figures (figures.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "figures.h"
#include "pam_model.h"
#include "plot.h"

/* ---- operator force (Section 3.3) ---- */

void eval_opforce(const struct run_opts *o, struct opforce_all *all)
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

int plot_opforce_figure(const char *dir, const char *png, const char *figure,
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

void print_opforce_human(const struct opforce_all *all)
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

void eval_table6(const struct run_opts *o, struct pam_params *p,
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

void write_table6_csv(const char *path, const struct pam_table6_result *t6)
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

void print_table6_human(const struct pam_table6_result *t6)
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

void print_table6_json(const struct pam_table6_result *t6)
{
	printf("{\"table6_rms_mm\": %.6g, \"table6_max_abs_mm\": %.6g, \"table6_points\": %d}\n",
	       t6->rms_mm, t6->max_abs_mm, t6->points);
}

/* ---- Fig. 2a ---- */

void write_fig2a_csv(const char *path)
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

