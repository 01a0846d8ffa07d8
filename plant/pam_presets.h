/* pam_presets.h - the paper's parameter sets and published numbers: Table 3
 * muscle presets (in pam_plant.h), Table 4 (operator force), Table 5
 * (dynamics), Table 6 (statics, theory and experiment rows), the setups of
 * Figs. 8-10 and the headline figures the paper reports, so that tests and
 * pamsim print the paper's own number beside ours. */
#ifndef PAM_PRESETS_H
#define PAM_PRESETS_H

#include "pam_plant.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Table 4: DMSP-40 of length L0, load m hanging directly on the muscle
 * (m_M = 0, K = 1), as Section 3.3 / eq. (10) model it. */
void pam_params_table4(double L0_m, double load_kg, struct pam_params *out);

/* Table 6 (Section 4.1): DMSP-10-400, load hanging on the muscle. */
#define PAM_TABLE6_MASSES 3
#define PAM_TABLE6_PRESSURES 8
struct pam_table6 {
	double L0_m;
	double load_kg[PAM_TABLE6_MASSES];
	double p_gauge_MPa[PAM_TABLE6_PRESSURES];
	double x_theory_mm[PAM_TABLE6_MASSES][PAM_TABLE6_PRESSURES];
	double x_inflate_mm[PAM_TABLE6_MASSES][PAM_TABLE6_PRESSURES];
	double x_deflate_mm[PAM_TABLE6_MASSES][PAM_TABLE6_PRESSURES];
};
extern const struct pam_table6 pam_table6_paper;

/* The operator-force figures of Section 3.3 and the setup that reproduces
 * each (docs/model.md): DMSP-40 of Table 4 with x0 = 0.2 m. Either the load
 * is given and the bladder pressure is the one that holds it at x0
 * (T(x0, p) = m g), or the pressure is given and the load is the one it
 * holds at x0 (m = T(x0, p) / g). */
struct pam_opforce_case {
	const char *figure; /* "Fig. 8" */
	const char *label;  /* "L0 = 3.0 m" */
	const char *key;    /* JSON member, e.g. "L0_3.0_m" */
	double L0_m;
	double load_kg;     /* NAN when p_gauge_MPa is given */
	double p_gauge_MPa; /* NAN when load_kg is given */
	double x0_m;
	double Q_max_N;     /* the range is where |Q| <= Q_max (50 N, GOST EN 1005-3) */
	bool relative;      /* range in % of L0 (Figs. 9, 10) or mm (Fig. 8) */
	double paper_lo, paper_hi; /* the paper's range, NAN when it gives none */
};
extern const struct pam_opforce_case pam_opforce_cases[];
extern const int pam_opforce_case_count;

/* Headline figures the paper reports (Sections 3.1, 3.2). */
struct pam_paper_headline {
	double max_arm_position_m;       /* 1.25 m */
	double max_arm_velocity_m_s;     /* 2.5 m/s */
	double lift_time_s;              /* 1.4 s */
	double lower_time_s;             /* 1.26 s */
	double peak_after_separation_m_s;        /* 5.7 m/s, no damper */
	double peak_after_separation_damped_m_s; /* 1.5 m/s, damper k1 = 1300 */
};
extern const struct pam_paper_headline pam_paper_headline;

#ifdef __cplusplus
}
#endif
#endif /* PAM_PRESETS_H */
