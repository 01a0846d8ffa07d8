/* pam_model.h - the model's building blocks below pam_plant_step(): geometry,
 * static force, line flow, and the right-hand side of the ODE. Exposed so that
 * statics, the benchmark's hand-written RK4 floor and tests use exactly the
 * equations the plant integrates. SI units, absolute pressure in Pa.
 * Equation numbers refer to Kotkas et al., Machines 2022 (see docs/model.md). */
#ifndef PAM_MODEL_H
#define PAM_MODEL_H

#include "pam_plant.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Constants of one muscle derived once from struct pam_muscle (the trig of
 * alpha0 would otherwise dominate the right-hand side). */
struct pam_muscle_consts {
	double cos_a0, sin_a0, tan_a0;
	double vol_C_m2; /* pi D0^2 / (4 sin^2 a0): V = C L0 (s - s^3 cos^2 a0) */
};
void pam_muscle_consts_init(const struct pam_muscle *mu, struct pam_muscle_consts *mc);

/* Fill *err (if not NULL) with code and a printf message; returns code. The
 * one way the library's modules report an error (params.c). */
int pam_set_error(struct pam_error *err, int code, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Parameters plus everything derived from them that the RHS needs. */
struct pam_model {
	struct pam_params p;
	struct pam_muscle_consts mc;
	double port_area_m2; /* f = pi d^2 / 4 */
	double flow_scale;   /* 1 / (zeta R T_S) [kg/J] */
	double nRT;          /* n R T_S [J/kg] */
	double exhaust_exp;  /* (n - 1) / (2 n) */
	double inertia_mu;   /* 1, K or K^2 by the reading */
	double x_max_m;      /* max_contraction L0 */
};
void pam_model_init(struct pam_model *m, const struct pam_params *p);

/* Bladder geometry at contraction x, eq. (1) and (4). */
struct pam_geometry {
	double eps;       /* x / L0 */
	double s;         /* 1 - eps */
	double cos_alpha; /* s cos(alpha0) */
	double tan_alpha;
	double D_m;       /* D0 s tan(a)/tan(a0) = D0 sin(a)/sin(a0) */
	double V_m3;      /* pi D^2/4 (L0 - x), eq. (4) */
	double dVdx_m2;   /* analytic derivative of eq. (4) */
};
void pam_geometry_eval(const struct pam_muscle *mu, const struct pam_muscle_consts *mc,
		       double x_m, struct pam_geometry *g);
double pam_geometry_alpha(const struct pam_geometry *g); /* [rad], acos */

/* Static force, eq. (1)/(5) as read in docs/model.md, split into its
 * pressure and rigidity parts:  T = pressure_m2 * (p - p_A) - rigidity_m * c(p),
 * c(p) = r p + q with p absolute. T is linear in p, which statics uses. */
struct pam_force_terms {
	double pressure_m2; /* pi D0 D s/(2 tan a0 tan a) - pi D0^2/4 */
	double rigidity_m;  /* pi D0 [(s tan a - tan a0)/tan a0 + tan a0 tan a eps]/(tan a0 tan a) */
};
void pam_force_terms_eval(const struct pam_muscle *mu, const struct pam_muscle_consts *mc,
			  const struct pam_geometry *g, struct pam_force_terms *out);
double pam_force_from_terms(const struct pam_muscle *mu,
			    const struct pam_force_terms *ft, double p_abs_Pa,
			    double p_atm_Pa);
/* Both terms at x in one call (slow path: derives the constants). */
void pam_force_terms_at(const struct pam_muscle *mu, double x_m,
			struct pam_force_terms *out);
/* Bladder rigidity c(p) = r p + q [N/m], p absolute [Pa] (eq. 1). */
double pam_rigidity(const struct pam_muscle *mu, double p_abs_Pa);

/* Tondu-Lopez (2000) static force, the comparison of the paper's Fig. 2a:
 * F = pi r0^2 dp [a (1 - k eps)^2 - b], a = 3/tan^2 a0, b = 1/sin^2 a0,
 * r0 = D0/2; k = 1 is the ideal (Chou-Hannaford) cone, k > 1 Tondu's
 * end-effect correction. dp gauge [Pa]. */
double pam_force_tondu_lopez(const struct pam_muscle *mu, double x_m,
			     double dp_gauge_Pa, double k);

/* Line mass flow through an orifice of area [m^2], eq. (3) as read:
 * G = area sign(pu^2 - pd^2) sqrt(|pu^2 - pd^2| / (zeta R T_S)) [kg/s]. */
double pam_line_mass_flow(const struct pam_model *m, double area_m2,
			  double p_up_Pa, double p_down_Pa);
/* Net mass flow into the bladder [kg/s] for a valve command at pressure p,
 * including the fault-injection leak (same law, to atmosphere). */
double pam_valve_mass_flow(const struct pam_model *m, enum pam_valve_mode mode,
			   double u, double leak_area_m2, double p_abs_Pa);
/* p' = n R T G / V - n p V' / V, eq. (3) [Pa/s]. */
double pam_pressure_rate(const struct pam_model *m, double G_kg_s,
			 double p_abs_Pa, const struct pam_geometry *g, double v_m_s);

/* Effective inertia factor mu of the reading (1, K or K^2). */
double pam_inertia_factor(const struct pam_manipulator *mp);
/* Hydraulic damper force P_D on the muscle [N], eq. (8)-(9); 0 if disengaged. */
double pam_damper_force(const struct pam_manipulator *mp, bool engaged, double v_m_s);
/* Net force on the muscle coordinate [N], eq. (5)/(9)/(10):
 * T - (m_M + m) K g - h x' - P_D + K Q. */
double pam_net_force(const struct pam_manipulator *mp, const struct pam_inputs *in,
		     double T_N, double v_m_s);

/* Right-hand side of y = (x, x', p) in a contact mode: on a stop x and x'
 * are frozen and only the pressure evolves. */
void pam_rhs(const struct pam_model *m, const struct pam_inputs *in,
	       enum pam_contact contact, const double y[3], double ydot[3]);

/* Net force at rest (x' = 0) at x: the contact criterion of the stops. */
double pam_rest_force(const struct pam_model *m, const struct pam_inputs *in,
		      double x_m, double p_abs_Pa);

/* Make the contact mode consistent with y = (x, x', p) and the inputs (a
 * load drop lifts the arm off, an exhaust releases the upper stop; reaching
 * a stop while moving into it clamps x and x'). true if anything changed. */
bool pam_contact_settle(const struct pam_model *m, const struct pam_inputs *in,
			double y[3], enum pam_contact *contact);

#ifdef __cplusplus
}
#endif
#endif /* PAM_MODEL_H */
