/* cmd_scenario.c - `pamsim scenario NAME`: the paper's time-stepped
 * scenarios (with or without the safety layer) and its static ones. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "dynamic.h"
#include "figures.h"
#include "pamhil_types.h"
#include "plot.h"
#include "safety_run.h"

/* a plot without --csv writes its CSV to the scratch directory */
static const char *csv_for_plot(const struct cli *c, const char *name, char *buf, size_t n)
{
	if (c->csv != NULL || c->plot == NULL)
		return c->csv;
	snprintf(buf, n, "%s/%s.csv", scratch_dir(), name);
	return buf;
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
	const char *csv_path = csv_for_plot(c, sc->name, tmp_csv, sizeof tmp_csv);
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
		       pamhil_cause_name((int32_t)r.trip_cause), r.t_trip_s, r.latency_periods,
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

static int scenario_dynamic(const struct pam_scenario *sc, const struct cli *c)
{
	struct pam_run_result r;
	char tmp_csv[4096];
	const char *csv = csv_for_plot(c, sc->name, tmp_csv, sizeof tmp_csv);
	run_dynamic(sc, &c->run, NULL, csv, &r);
	if (c->json)
		pam_headline_write_json(stdout, &r.fig);
	else
		print_dynamic_human(sc, &r);
	if (c->plot == NULL)
		return 0;
	if (strcmp(sc->name, "lift-lower") == 0)
		return pamsim_plot_lift_lower(c->plot, csv, "both") != 0;
	const char *labels[1] = {sc->figure};
	const char *csvs[1] = {csv};
	return pamsim_plot_separation(c->plot, csvs, labels, 1) != 0;
}

static void write_opforce_ranges_csv(const char *path, const struct opforce_all *all)
{
	FILE *f = open_out(path);
	fputs("figure,case,L0_m,load_kg,p_gauge_MPa,x0_m,dx_lo_m,dx_hi_m,lo,hi,unit\n", f);
	for (int i = 0; i < all->n; i++) {
		const struct pam_opforce_case *k = &pam_opforce_cases[i];
		const struct pam_opforce_result *r = &all->res[i];
		fprintf(f, "%s,%s,%g,%.6g,%.6g,%g,%.6g,%.6g,%.6g,%.6g,%s\n", k->figure, k->label,
			r->L0_m, r->load_kg, (r->p_abs_Pa - 1e5) / 1e6, r->x0_m, r->range.dx_lo_m,
			r->range.dx_hi_m, r->lo, r->hi, k->relative ? "pct" : "mm");
	}
	fclose(f);
}

/* static: no time stepping, --rate and the solver do not apply */
static int scenario_operator_force(const struct cli *c)
{
	struct opforce_all all;
	eval_opforce(&c->run, &all);
	if (c->json)
		pam_headline_write_opforce_json(stdout, pam_opforce_cases, all.res, all.n);
	else
		print_opforce_human(&all);
	if (c->csv)
		write_opforce_ranges_csv(c->csv, &all);
	if (c->plot == NULL)
		return 0;
	/* one PNG per figure: FILE.png is Fig. 8, FILE-fig9.png, FILE-fig10.png */
	char p9[4096], p10[4096];
	const size_t n = strlen(c->plot);
	const int stem = (n > 4 && strcmp(c->plot + n - 4, ".png") == 0) ? (int)n - 4 : (int)n;
	snprintf(p9, sizeof p9, "%.*s-fig9.png", stem, c->plot);
	snprintf(p10, sizeof p10, "%.*s-fig10.png", stem, c->plot);
	return plot_opforce_figure(scratch_dir(), c->plot, "Fig. 8", &c->run, &all) ||
	       plot_opforce_figure(scratch_dir(), p9, "Fig. 9", &c->run, &all) ||
	       plot_opforce_figure(scratch_dir(), p10, "Fig. 10", &c->run, &all);
}

static int scenario_table6(const struct cli *c)
{
	struct pam_params p;
	struct pam_table6_result t6;
	eval_table6(&c->run, &p, &t6);
	if (c->json)
		print_table6_json(&t6);
	else
		print_table6_human(&t6);
	if (c->csv == NULL && c->plot == NULL)
		return 0;
	char tmp_csv[4096];
	const char *csv = c->csv;
	if (csv == NULL) {
		snprintf(tmp_csv, sizeof tmp_csv, "%s/table6.csv", scratch_dir());
		csv = tmp_csv;
	}
	write_table6_csv(csv, &t6);
	return c->plot && pamsim_plot_table6(c->plot, csv) != 0;
}

#define SCENARIO_NAMES                                                                       \
	"lift-lower, separation, separation-damped, separation-triggered, operator-force, table6"

int cmd_scenario(int argc, char **argv)
{
	static const int allowed[] = {OPT_CSV, OPT_PLOT, OPT_JSON, OPT_SET, OPT_RATE,
				      OPT_INTEGRATOR, OPT_RTOL, OPT_VERBOSE, 0};
	struct cli c;
	cli_init(&c, "scenario", allowed);
	const int first = parse_cli(&c, argc, argv);
	if (first >= argc)
		die("scenario: NAME is missing (" SCENARIO_NAMES ")");
	if (argc - first > 1)
		die("scenario: one NAME expected, got '%s' too", argv[first + 1]);
	const struct pam_scenario *sc = pam_scenario_find(argv[first]);
	if (sc == NULL)
		die("unknown scenario '%s' (" SCENARIO_NAMES ")", argv[first]);
	if (sc->kind == PAM_SCN_DYNAMIC)
		return sc->safety_layer ? run_with_safety(sc, &c) : scenario_dynamic(sc, &c);
	if (sc->kind == PAM_SCN_OPERATOR_FORCE)
		return scenario_operator_force(&c);
	return scenario_table6(&c);
}
