/* pam_plant.h - public API of libpamplant, the PAM manipulator model of
 * Kotkas et al., Machines 2022 (eqs. 1-10), read as docs/model.md says.
 *
 * SI units inside: m, s, kg, N, Pa (absolute pressure). Gauge MPa appear
 * only at the edges (CLI, topics) and never in this API unless a name says so.
 * The library has no I/O on its hot path, no threads, no DDS, no CAN.
 * After pam_plant_create() returns, pam_plant_step() allocates nothing.
 */
#ifndef PAM_PLANT_H
#define PAM_PLANT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- errors: negative return codes, a message that names the culprit ---- */
enum pam_status {
	PAM_OK = 0,
	PAM_ERR_PARAM = -1,  /* a parameter is out of its bound */
	PAM_ERR_INPUT = -2,  /* a step input is out of its bound (state untouched) */
	PAM_ERR_SOLVER = -3, /* SUNDIALS failed (state restored to the period start) */
	PAM_ERR_NOMEM = -4,
	PAM_ERR_NOTFOUND = -5, /* unknown name (parameter, preset, scenario) */
};

struct pam_error {
	int code;
	char msg[240]; /* e.g. "L0 = -1 m: must be > 0" */
};

/* ---- parameters ---- */
enum pam_inertia_reading {
	PAM_INERTIA_PAPER = 0,   /* mu = 1: reproduces the paper's figures */
	PAM_INERTIA_PRINTED = 1, /* mu = K: eq. (5) as printed */
	PAM_INERTIA_LEVER = 2,   /* mu = K^2: reflected inertia of X_M = K x */
};

enum pam_damper_velocity {
	PAM_DAMPER_ON_MUSCLE = 0, /* P_D = k1 x'|x'|, eq. (9) literally */
	PAM_DAMPER_ON_ARM = 1,    /* P_D = k1 X_M'|X_M'| */
};

struct pam_muscle {
	char name[16];          /* "DMSP-40", or "custom" once overridden */
	double D0_m;            /* initial bladder diameter */
	double L0_m;            /* initial bladder length */
	double alpha0_rad;      /* initial mesh angle, (0, 54.7 deg) */
	double r_m;             /* c(p) = r p + q, p absolute [Pa], c [N/m] */
	double q_N_per_m;
	double max_contraction; /* hard upper stop as a fraction of L0 (FESTO 0.25) */
};

struct pam_pneumatics {
	double p_supply_Pa;     /* p_S, absolute */
	double p_atm_Pa;        /* p_A, absolute */
	double port_diameter_m; /* d, f = pi d^2 / 4 */
	double zeta;            /* line resistance factor (under the root) */
	double R_J_per_kg_K;    /* gas constant of air */
	double T_supply_K;      /* T_S, not given in the paper: 293 K */
	double gas_index;       /* n: 1 isothermal (paper's assumption 4), 1.4 as printed */
};

struct pam_manipulator {
	double load_kg;          /* m at start; pam_inputs carries the live value */
	double moving_kg;        /* m_M */
	double K;                /* lever: X_M = K x, load force on the muscle K (m_M+m) g */
	double h_N_s_per_m;      /* linear viscous damping on x' */
	double k1_N_s2_per_m2;   /* hydraulic damper coefficient, eq. (8) */
	double g_m_s2;
	enum pam_inertia_reading inertia;
	enum pam_damper_velocity damper_velocity;
};

struct pam_params {
	struct pam_muscle muscle;
	struct pam_pneumatics pneu;
	struct pam_manipulator manip;
};

/* Table 5 scenario: DMSP-40 muscle, L0 1.4 m, m 30 kg, m_M 10 kg, K 5, ... */
void pam_params_table5(struct pam_params *out);
/* Table 3 presets: "DMSP-10", "DMSP-20", "DMSP-40" with any L0 > 0. */
int pam_muscle_preset(const char *name, double L0_m, struct pam_muscle *out,
		      struct pam_error *err);
/* Range-check every field; PAM_OK or PAM_ERR_PARAM with the name and bound. */
int pam_params_validate(const struct pam_params *p, struct pam_error *err);
/* Set one parameter by its user-facing name from text (pamsim --set, config
 * [plant] section): e.g. "m" "20", "K" "4", "p_S" "0.6" (gauge MPa),
 * "inertia" "lever", "muscle" "DMSP-20". Validates the value and the whole
 * set; on error leaves *p unchanged. */
int pam_params_set(struct pam_params *p, const char *name, const char *value,
		   struct pam_error *err);
/* A numeric parameter's value in the user unit pam_params_set() takes (p_S
 * gauge MPa, alpha0 deg, ...); PAM_ERR_NOTFOUND for an unknown or a
 * non-numeric name. */
int pam_params_get(const struct pam_params *p, const char *name, double *out,
		   struct pam_error *err);
/* The i-th numeric parameter's name, user unit and bound (what
 * pam_params_set() accepts); false past the last. */
struct pam_param_info {
	const char *name;
	const char *unit;
	double lo, hi;        /* in user units */
	bool lo_open, hi_open;
};
bool pam_params_numeric(size_t i, struct pam_param_info *out);
/* The i-th settable name of any kind (what `pamsim params` lists, in its
 * order) with its value in p; false past the last. */
struct pam_param_key {
	const char *name;
	const char *alias;    /* NULL or a second accepted name */
	bool numeric;         /* else one of `choices` */
	const char *choices;  /* "paper|printed|lever"; NULL for a number */
	const char *unit;     /* "" for none */
	double lo, hi;        /* numeric: in user units */
	bool lo_open, hi_open;
	const char *meaning;
	char bound[64];       /* "[0, 10000] kg", "paper|printed|lever" */
	char value[40];       /* p's, in the user unit */
};
bool pam_params_key(size_t i, const struct pam_params *p, struct pam_param_key *out);
/* Print the settable names, units, defaults and bounds. */
void pam_params_describe(FILE *out);
/* Every parameter as "name = value" lines (user units, exact) in an order
 * that pam_params_set() reads back to the same params: a config [plant]
 * section or pamsim --set arguments. */
void pam_params_write(const struct pam_params *p, FILE *out);

/* ---- static force (eq. 1 / 5 as read in docs/model.md) ---- */
double pam_force(const struct pam_muscle *mu, double x_m, double p_abs_Pa,
		 double p_atm_Pa);

/* ---- the time-stepped plant ---- */
enum pam_valve_mode {
	PAM_VALVE_EXHAUST = 0,
	PAM_VALVE_HOLD = 1, /* both ports closed */
	PAM_VALVE_FILL = 2,
	PAM_VALVE_PROPORTIONAL = 3, /* u*f to supply (u > 0), |u|*f to atmosphere (u < 0) */
};
#define PAM_VALVE_MODE_COUNT 4

enum pam_contact {
	PAM_CONTACT_NONE = 0,
	PAM_CONTACT_LOWER = 1, /* resting on the rigid lower stop, x = 0 */
	PAM_CONTACT_UPPER = 2, /* at the contraction limit, x = x_max */
};

struct pam_inputs {
	enum pam_valve_mode valve;
	double valve_u;          /* [-1, 1], used by PAM_VALVE_PROPORTIONAL */
	double load_kg;          /* m, may change at any period (load separation) */
	double operator_force_N; /* Q at the load point, up positive; the muscle sees K Q */
	bool damper_engaged;     /* hydraulic damper, eq. (8)-(9) */
	double leak_area_m2;     /* fault: extra orifice to atmosphere, 0 = none */
};

/* Continuous state y = (x, x', p) plus the stop contact mode. */
struct pam_state {
	double t_s;
	double x_m;   /* muscle contraction, 0 .. max_contraction L0 */
	double v_m_s; /* x' */
	double p_Pa;  /* absolute bladder pressure */
	enum pam_contact contact;
};

struct pam_outputs {
	double t_s;
	double x_m, v_m_s, a_m_s2; /* muscle contraction, rate, acceleration */
	double p_Pa;               /* absolute */
	double force_N;            /* T(x, p) */
	double diameter_m, alpha_rad, volume_m3;
	double arm_position_m, arm_velocity_m_s, arm_accel_m_s2; /* X_M = K x ... */
	double damper_force_N;     /* P_D (0 when disengaged) */
	double mass_flow_kg_s;     /* into the bladder (+) */
	enum pam_contact contact;
};

enum pam_integrator_kind {
	/* the real-time default: a fixed base step, classic RK4 where an
	 * explicit step is stable, backward Euler where the plant is stiff;
	 * finite for every valid configuration (docs/model.md, "The step") */
	PAM_INTEG_RT = 0,
	/* offline, SUNDIALS 6.4.1: explicit fixed steps are not stable for every
	 * configuration (a divergence is reported as PAM_ERR_SOLVER) */
	PAM_INTEG_ERK_RK4 = 1,      /* ARKODE ERKStep, fixed step, classic RK4 table */
	PAM_INTEG_ERK_DP = 2,       /* ARKODE ERKStep, fixed step, Dormand-Prince 5(4) */
	PAM_INTEG_ERK_ADAPTIVE = 3, /* Dormand-Prince adaptive: the tight reference */
	PAM_INTEG_CVODE_BDF = 4,    /* allocates per Jacobian */
	PAM_INTEG_CVODE_ADAMS = 5,
	PAM_INTEG_KIND_COUNT = 6,
};

struct pam_integrator_cfg {
	enum pam_integrator_kind kind;
	double h_max_s; /* fixed kinds: base step = dt / ceil(dt / h_max_s); default 1e-3 */
	double rtol;    /* adaptive kinds */
	double atol_scale; /* multiplies the per-component absolute tolerances */
};

void pam_integrator_cfg_default(struct pam_integrator_cfg *out);

struct pam_plant_stats {
	uint64_t periods;
	uint64_t internal_steps;
	uint64_t rhs_evals;
	uint64_t stop_events; /* lift-off, landing, hitting / leaving the upper stop */
	uint64_t rejected_inputs;
	uint64_t implicit_steps; /* real-time kind: backward Euler steps (stiff) */
	uint64_t split_steps;    /* real-time kind: RK4 steps shortened for stability */
};

struct pam_plant; /* opaque */

/* Validates params (and cfg), allocates all solver memory and starts at rest
 * on the lower stop: x = 0, x' = 0, p = p_A. */
int pam_plant_create(const struct pam_params *params,
		     const struct pam_integrator_cfg *cfg, /* NULL = default */
		     struct pam_plant **out, struct pam_error *err);
void pam_plant_destroy(struct pam_plant *plant);
/* Back to rest (NULL) or to a given state; validates it. No allocation. */
int pam_plant_reset(struct pam_plant *plant, const struct pam_state *s,
		    struct pam_error *err);
/* Advance exactly dt_s (1e-5 .. 0.1 s). Inputs are held over the period;
 * a change against the previous period is a discontinuity (solver restart
 * at the boundary); stops inside the period are found by root-finding.
 * Bad inputs: PAM_ERR_INPUT, state untouched. Allocation-free. */
int pam_plant_step(struct pam_plant *plant, const struct pam_inputs *in,
		   double dt_s, struct pam_error *err);
const struct pam_state *pam_plant_state(const struct pam_plant *plant);
const struct pam_params *pam_plant_params(const struct pam_plant *plant);
/* Outputs at the current state, evaluated with the inputs of the last step. */
void pam_plant_outputs(const struct pam_plant *plant, struct pam_outputs *out);
void pam_plant_get_stats(const struct pam_plant *plant, struct pam_plant_stats *out);
/* Inputs at rest: HOLD, u 0, the params' load, no Q, damper off, no leak. */
void pam_inputs_default(const struct pam_params *params, struct pam_inputs *out);
const char *pam_valve_mode_name(enum pam_valve_mode m);

/* The integrator's own statistics (SUNDIALS' for its kinds; offline tools,
 * --verbose). */
void pam_plant_print_solver_stats(const struct pam_plant *plant, FILE *out);
/* The integrator configuration the plant was created with. */
const struct pam_integrator_cfg *pam_plant_integrator(const struct pam_plant *plant);

#ifdef __cplusplus
}
#endif
#endif /* PAM_PLANT_H */
