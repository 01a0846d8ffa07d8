/* plot.c - gnuplot PNG plots of pamsim's CSV output (plot.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "plot.h"

static int run_gnuplot(const char *term, const char *png, int w, int h, const char *body)
{
	const char *exe = getenv("PAMSIM_GNUPLOT");
	char cmd[512];

	snprintf(cmd, sizeof cmd, "%s 2>/dev/null", exe && exe[0] ? exe : "gnuplot");
	FILE *gp = popen(cmd, "w");
	if (gp == NULL)
		return -1;
	fprintf(gp, "set terminal %s size %d,%d font ',10'\nset output '%s'\n", term, w, h, png);
	fputs("set datafile separator ','\nset grid\nset key top right\n", gp);
	fputs(body, gp);
	fputs("\nunset output\n", gp);
	const int st = pclose(gp);
	return (st != -1 && WIFEXITED(st) && WEXITSTATUS(st) == 0) ? 0 : -1;
}

int pamsim_gnuplot(const char *png, int width, int height, const char *body)
{
	if (run_gnuplot("pngcairo", png, width, height, body) == 0)
		return 0;
	if (run_gnuplot("png", png, width, height, body) == 0)
		return 0;
	fprintf(stderr, "pamsim: gnuplot failed to write %s (is gnuplot-nox installed?)\n", png);
	return -1;
}

/* which: "both" (Figs. 4 and 5 stacked), "fig4" or "fig5" */
int pamsim_plot_lift_lower(const char *png, const char *csv, const char *which)
{
	char body[2048];
	const char *fig4 =
		"set title 'Fig. 4: loading arm displacement X_M, lift at 0 s, lower at 4 s "
		"(Table 5)'\nset xlabel 't [s]'\nset ylabel 'X_M [m]'\n"
		"plot '%s' using 't_s':'arm_position_m' with lines lw 2 title 'pamsim'\n";
	const char *fig5 =
		"set title 'Fig. 5: loading arm velocity X_M'' (Table 5)'\nset xlabel 't [s]'\n"
		"set ylabel 'X_M'' [m/s]'\n"
		"plot '%s' using 't_s':'arm_velocity_m_s' with lines lw 2 title 'pamsim'\n";
	char a[768], b[768];
	snprintf(a, sizeof a, fig4, csv);
	snprintf(b, sizeof b, fig5, csv);
	if (strcmp(which, "fig4") == 0)
		return pamsim_gnuplot(png, 900, 500, a);
	if (strcmp(which, "fig5") == 0)
		return pamsim_gnuplot(png, 900, 500, b);
	snprintf(body, sizeof body, "set multiplot layout 2,1\n%s%sunset multiplot\n", a, b);
	return pamsim_gnuplot(png, 900, 900, body);
}

int pamsim_plot_separation(const char *png, const char *const *csvs,
			   const char *const *labels, int n)
{
	char *body = NULL;
	size_t len = 0;
	FILE *m = open_memstream(&body, &len);
	if (m == NULL)
		return -1;
	fputs("set title 'Fig. 6: arm velocity X_M'' with a load separation at 3 s (Table 5)'\n"
	      "set xlabel 't [s]'\nset ylabel 'X_M'' [m/s]'\nplot ",
	      m);
	for (int i = 0; i < n; i++)
		fprintf(m, "%s'%s' using 't_s':'arm_velocity_m_s' with lines lw 2 title '%s'",
			i ? ", " : "", csvs[i], labels[i]);
	fputc('\n', m);
	fclose(m);
	const int rc = pamsim_gnuplot(png, 900, 500, body);
	free(body);
	return rc;
}

int pamsim_plot_opforce(const char *png, const char *csv, const char *title,
			const char *xlabel, const char *const *labels, int n)
{
	char *body = NULL;
	size_t len = 0;
	FILE *m = open_memstream(&body, &len);
	if (m == NULL)
		return -1;
	fprintf(m, "set title '%s'\nset xlabel '%s'\nset ylabel 'operator force Q [N]'\n"
		   "set key top left\nplot ",
		title, xlabel);
	for (int i = 0; i < n; i++)
		fprintf(m, "'%s' using 1:%d with lines lw 2 title '%s', ", csv, i + 2, labels[i]);
	fputs("50 with lines dt 2 lc 'black' title '|Q| = 50 N', -50 with lines dt 2 lc "
	      "'black' notitle\n",
	      m);
	fclose(m);
	const int rc = pamsim_gnuplot(png, 900, 550, body);
	free(body);
	return rc;
}

int pamsim_plot_table6(const char *png, const char *csv)
{
	char body[2048];
	snprintf(body, sizeof body,
		 "set title 'Table 6: contraction vs working pressure, DMSP-10-400 (lines: "
		 "pamsim, points: paper theory rows)'\n"
		 "set xlabel 'p [MPa gauge]'\nset ylabel 'x [mm]'\nset key top left\n"
		 "plot '%s' using 1:2 with lines lw 2 lc 1 title 'pamsim 2.5 kg', "
		 "'' using 1:3 with points pt 7 lc 1 title 'paper 2.5 kg', "
		 "'' using 1:4 with lines lw 2 lc 2 title 'pamsim 5.0 kg', "
		 "'' using 1:5 with points pt 7 lc 2 title 'paper 5.0 kg', "
		 "'' using 1:6 with lines lw 2 lc 3 title 'pamsim 7.5 kg', "
		 "'' using 1:7 with points pt 7 lc 3 title 'paper 7.5 kg'\n",
		 csv);
	return pamsim_gnuplot(png, 900, 550, body);
}

int pamsim_plot_fig2a(const char *png, const char *csv, int npressures)
{
	char *body = NULL;
	size_t len = 0;
	FILE *m = open_memstream(&body, &len);
	if (m == NULL)
		return -1;
	fprintf(m, "set title 'Fig. 2a/b: DMSP-10 force, eq. (1) as read (solid) vs "
		   "Tondu-Lopez k = 1 (dashed), 0.1..0.8 MPa'\n"
		   "set xlabel 'relative contraction [%%]'\nset ylabel 'T [N]'\n"
		   "set yrange [0:*]\nset key top right\nplot ");
	for (int i = 0; i < npressures; i++)
		fprintf(m, "%s'%s' using 1:%d with lines lw 2 lc %d title '%.1f MPa', "
			   "'' using 1:%d with lines dt 2 lc %d notitle",
			i ? ", " : "", csv, 2 + 2 * i, i + 1, 0.1 * (i + 1), 3 + 2 * i, i + 1);
	fputc('\n', m);
	fclose(m);
	const int rc = pamsim_gnuplot(png, 900, 550, body);
	free(body);
	return rc;
}
