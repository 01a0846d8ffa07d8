/* presets.c - Table 3 muscle presets, the Table 4 and Table 5 parameter sets,
 * Table 6 data, the Fig. 8-10 setups and the paper's headline figures. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "pam_presets.h"

#define DEG (M_PI / 180.0)
#define MPA 1e6

struct muscle_row {
	const char *name;
	double D0_m, alpha0_deg, r_m, q_N_per_m;
};

/* Table 3 (alpha0, r, q); D0 is the nominal size of the FESTO type. */
static const struct muscle_row table3[] = {
	{"DMSP-10", 0.010, 22.5, 2.5e-3, 2.3e3},
	{"DMSP-20", 0.020, 25.0, 6.1e-3, 1.8e3},
	{"DMSP-40", 0.040, 25.0, 15e-3, 49.4},
};

int pam_muscle_preset(const char *name, double L0_m, struct pam_muscle *out,
		      struct pam_error *err)
{
	for (size_t i = 0; i < sizeof table3 / sizeof table3[0]; i++) {
		if (name == NULL || strcasecmp(name, table3[i].name) != 0)
			continue;
		if (!(isfinite(L0_m) && L0_m > 0.0 && L0_m <= 100.0)) {
			if (err) {
				err->code = PAM_ERR_PARAM;
				snprintf(err->msg, sizeof err->msg,
					 "L0 = %g m: must be in (0, 100] m", L0_m);
			}
			return PAM_ERR_PARAM;
		}
		memset(out, 0, sizeof *out);
		snprintf(out->name, sizeof out->name, "%s", table3[i].name);
		out->D0_m = table3[i].D0_m;
		out->L0_m = L0_m;
		out->alpha0_rad = table3[i].alpha0_deg * DEG;
		out->r_m = table3[i].r_m;
		out->q_N_per_m = table3[i].q_N_per_m;
		out->max_contraction = 0.25; /* FESTO: 25 % of the nominal length */
		return PAM_OK;
	}
	if (err) {
		err->code = PAM_ERR_NOTFOUND;
		snprintf(err->msg, sizeof err->msg,
			 "muscle '%s': unknown (DMSP-10, DMSP-20 or DMSP-40)",
			 name ? name : "(null)");
	}
	return PAM_ERR_NOTFOUND;
}

static void pneumatics_paper(struct pam_pneumatics *pn)
{
	pn->p_supply_Pa = 0.7 * MPA; /* Table 5: 0.7 MPa, read as absolute */
	pn->p_atm_Pa = 0.1 * MPA;
	pn->port_diameter_m = 10e-3;
	pn->zeta = 30.0;
	pn->R_J_per_kg_K = 287.0;
	pn->T_supply_K = 293.0; /* not given in the paper */
	pn->gas_index = 1.0;    /* isothermal, the paper's assumption 4 */
}

void pam_params_table5(struct pam_params *out)
{
	memset(out, 0, sizeof *out);
	(void)pam_muscle_preset("DMSP-40", 1.4, &out->muscle, NULL);
	pneumatics_paper(&out->pneu);
	out->manip.load_kg = 30.0;
	out->manip.moving_kg = 10.0;
	out->manip.K = 5.0;
	out->manip.h_N_s_per_m = 1000.0; /* read as linear, N s/m */
	out->manip.k1_N_s2_per_m2 = 1300.0;
	out->manip.g_m_s2 = 9.8;
	out->manip.inertia = PAM_INERTIA_PAPER;
	out->manip.damper_velocity = PAM_DAMPER_ON_MUSCLE;
}

void pam_params_table4(double L0_m, double load_kg, struct pam_params *out)
{
	pam_params_table5(out);
	(void)pam_muscle_preset("DMSP-40", L0_m, &out->muscle, NULL);
	out->manip.load_kg = load_kg;
	out->manip.moving_kg = 0.0;
	out->manip.K = 1.0;
}

const struct pam_table6 pam_table6_paper = {
	.L0_m = 0.4,
	.load_kg = {2.5, 5.0, 7.5},
	.p_gauge_MPa = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7},
	.x_theory_mm = {
		{0, 8.1, 22.3, 38.1, 52.4, 66.5, 77.3, 85.2},
		{0, 7.2, 18.2, 32.3, 46.2, 60.3, 71.8, 82.2},
		{0, 3.9, 12.3, 25.1, 38.3, 52.5, 64.5, 75.6},
	},
	.x_inflate_mm = {
		{0, 4.1, 12.2, 26.5, 45.3, 59.8, 71.2, 73.9},
		{0, 3.9, 10.1, 24.2, 41.1, 56.1, 64.3, 70.1},
		{0, 3.3, 8.3, 18.7, 33.7, 48.7, 61.1, 66.4},
	},
	.x_deflate_mm = {
		{0, 7.2, 20.7, 39.2, 56.2, 68.1, 74.1, 73.9},
		{0, 6.7, 17.6, 36.3, 52.2, 64.3, 68.3, 70.1},
		{0, 5.3, 12.1, 26.3, 41.3, 54.6, 63.6, 66.4},
	},
};

/* Section 3.3. Fig. 8: m not given, 100 kg fits; Figs. 9-10: L0 not given,
 * 1.5 m fits; Fig. 9 fixes the pressure, so the load is what it holds at x0. */
const struct pam_opforce_case pam_opforce_cases[] = {
	{"Fig. 8", "L0 = 1.5 m", "L0_1.5_m", 1.5, 100.0, NAN, 0.2, 50.0, false, NAN, NAN},
	{"Fig. 8", "L0 = 2.0 m", "L0_2.0_m", 2.0, 100.0, NAN, 0.2, 50.0, false, -12.0, 12.0},
	{"Fig. 8", "L0 = 3.0 m", "L0_3.0_m", 3.0, 100.0, NAN, 0.2, 50.0, false, -20.0, 20.0},
	{"Fig. 9", "p = 0.2 MPa", "p_0.2_MPa", 1.5, NAN, 0.2, 0.2, 50.0, true, -0.7, 0.8},
	{"Fig. 9", "p = 0.4 MPa", "p_0.4_MPa", 1.5, NAN, 0.4, 0.2, 50.0, true, NAN, NAN},
	{"Fig. 9", "p = 0.6 MPa", "p_0.6_MPa", 1.5, NAN, 0.6, 0.2, 50.0, true, NAN, NAN},
	{"Fig. 10", "m = 100 kg", "m_100_kg", 1.5, 100.0, NAN, 0.2, 50.0, true, -0.5, 0.5},
	{"Fig. 10", "m = 150 kg", "m_150_kg", 1.5, 150.0, NAN, 0.2, 50.0, true, -0.45, 0.45},
	{"Fig. 10", "m = 200 kg", "m_200_kg", 1.5, 200.0, NAN, 0.2, 50.0, true, -0.3, 0.3},
};
const int pam_opforce_case_count =
	(int)(sizeof pam_opforce_cases / sizeof pam_opforce_cases[0]);

const struct pam_paper_headline pam_paper_headline = {
	.max_arm_position_m = 1.25,
	.max_arm_velocity_m_s = 2.5,
	.lift_time_s = 1.4,
	.lower_time_s = 1.26,
	.peak_after_separation_m_s = 5.7,
	.peak_after_separation_damped_m_s = 1.5,
};
