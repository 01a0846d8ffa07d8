/* plot.h - PNG plots through gnuplot (Debian gnuplot-nox, pngcairo
 * terminal, png as a fallback). Each plot is titled with the paper figure
 * it reproduces. The data come from CSV files pamsim wrote. */
#ifndef PAMSIM_PLOT_H
#define PAMSIM_PLOT_H

/* Runs gnuplot on `body` (commands after the terminal / output lines).
 * 0 on success, -1 with a message on stderr. */
int pamsim_gnuplot(const char *png, int width, int height, const char *body);

/* Time plots from a scenario CSV (columns of scenario.c). */
int pamsim_plot_lift_lower(const char *png, const char *csv, const char *which);
int pamsim_plot_separation(const char *png, const char *const *csvs,
			   const char *const *labels, int n);
/* Static plots from the CSVs pamsim writes for them. */
int pamsim_plot_opforce(const char *png, const char *csv, const char *title,
			const char *xlabel, const char *const *labels, int n);
int pamsim_plot_table6(const char *png, const char *csv);
int pamsim_plot_fig2a(const char *png, const char *csv, int npressures);

#endif /* PAMSIM_PLOT_H */
