/* pam_statics.h - static characteristics of the muscle: equilibrium
 * contraction under a hanging load (Table 6) and the operator-force
 * characteristic at constant bladder pressure (Section 3.3, Figs. 8-10).
 * Offline code: uses GSL root solvers, may allocate. */
#ifndef PAM_STATICS_H
#define PAM_STATICS_H

#include "pam_plant.h"
#include "pam_presets.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Equilibrium T(x, p) = load_N for a load hanging on the muscle, x clamped
 * to the stops [0, x_max]; *contact says whether a stop holds it. */
int pam_equilibrium_contraction(const struct pam_muscle *mu, double p_atm_Pa,
				double p_abs_Pa, double load_N, double *x_m,
				enum pam_contact *contact, struct pam_error *err);

/* Absolute pressure at which the muscle exerts force_N at contraction x:
 * T is linear in p, so this is closed-form. */
double pam_holding_pressure(const struct pam_muscle *mu, double p_atm_Pa, double x_m,
			    double force_N);

/* Section 3.3, eq. (10) at rest: the hand force that holds the load at
 * x0 + dx with the bladder pressure constant, Q(dx) = F_load - T(x0 + dx, p)
 * (up positive; dx > 0 is a lift). */
double pam_operator_force(const struct pam_muscle *mu, double p_atm_Pa, double p_abs_Pa,
			  double load_N, double x0_m, double dx_m);

/* Correctable range: the dx at which Q = -Q_max and Q = +Q_max. If a stop
 * comes first, the range ends there and *limited says so. */
struct pam_opforce_range {
	double dx_lo_m, dx_hi_m;
	bool lo_at_stop, hi_at_stop;
};
int pam_operator_range(const struct pam_muscle *mu, double p_atm_Pa, double p_abs_Pa,
		       double load_N, double x0_m, double Q_max_N,
		       struct pam_opforce_range *out, struct pam_error *err);

/* One figure case of pam_opforce_cases, evaluated on base parameters (its
 * muscle shape and pneumatics; the case sets L0 and the load / pressure). */
struct pam_opforce_result {
	double L0_m, load_kg, p_abs_Pa, x0_m;
	struct pam_opforce_range range;
	double lo, hi; /* in the figure's unit: mm (Fig. 8) or % of L0 (Figs. 9-10) */
};
int pam_opforce_case_eval(const struct pam_opforce_case *c, const struct pam_params *base,
			  struct pam_opforce_result *out, struct pam_error *err);

/* Table 6 theory rows with a muscle (DMSP-10, L0 0.4 m in the paper): the
 * equilibrium contraction for each load and gauge pressure, and the RMS /
 * worst difference to the paper's theory rows over the 21 points p > 0. */
struct pam_table6_result {
	double x_mm[PAM_TABLE6_MASSES][PAM_TABLE6_PRESSURES];
	double rms_mm, max_abs_mm;
	int worst_mass, worst_pressure; /* indices of the worst point */
	int points;
};
int pam_table6_eval(const struct pam_muscle *mu, double p_atm_Pa, double g_m_s2,
		    struct pam_table6_result *out, struct pam_error *err);

#ifdef __cplusplus
}
#endif
#endif /* PAM_STATICS_H */
