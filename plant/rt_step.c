/* RT-SAFE */
/* rt_step.c - the real-time integrator (docs/model.md, "The step").
 *
 * Each period is cut into base steps h = dt / ceil(dt / h_max). Every step
 * starts from a bound B on the spectral radius of the Jacobian of
 * y = (x, x', p) (Fujiwara's bound on the characteristic polynomial):
 *   h B <= 2        one classic RK4 step (stable: RK4 reaches h lambda = -2.78);
 *   h B <= 2 * 8    RK4 in up to 8 shorter steps (a damper engaged at speed);
 *   otherwise       one backward Euler step (L-stable, positivity-preserving),
 *                   solved as two nested bracketed scalar problems, so it
 *                   always has a solution and the solver always finds it.
 * An RK4 result that is not finite, has p <= 0, or whose stages show a
 * stiffness of the motion the bound missed (Hairer's estimate
 * |k3 - k2| / |Y3 - Y2| over x and x') is redone implicitly. The stops are located inside a step on the cubic
 * Hermite interpolant of the step's end points and the step is redone up to
 * the event: landing and hitting the contraction limit are plastic (x' = 0),
 * lift-off and leaving the limit follow the net force at rest.
 *
 * The implicit step uses w = p V^n in place of p: (p V^n)' = n R T G V^(n-1)
 * is eq. (3) without the compression term, so a fast compression cannot
 * make the implicit pressure negative.
 */
#include <math.h>
#include <stdio.h>

#include "root1d.h"
#include "rt_step.h"

#define RK4_STABLE_HB 2.0      /* h B of one RK4 step */
#define RK4_SPLIT_MAX 8        /* beyond: implicit */
#define RK4_STAGE_HRHO_MAX 2.5 /* Hairer's estimate after the step */
#define EVENTS_LOCATED_MAX 16  /* per period; more are applied at the step end */
#define MICRO_STEPS_MAX 4096   /* per base step: a bound on the work */
#define BRACKET_GROWTH_MAX 400
#define THETA_MIN 1e-6         /* an event moves the step at least this far */

enum method { M_RK4 = 0, M_IMPLICIT = 1 };

struct rt_ctx {
	const struct pam_model *m;
	const struct pam_inputs *in;
	double M_kg;          /* mu (m_M + m): the moved inertia on x */
	double const_force_N; /* -(m_M + m) K g + K Q: the state-independent net force */
	double h_visc;        /* h, N s/m */
	double damper_c2;     /* k1 c^2 (c = 1 or K) while engaged, else 0 */
	double x_max_m;
	double p_fd_Pa;       /* finite-difference width for dG/dp (regularises the root) */
	struct pam_rt_counters *cnt;
	int events;           /* this period */
};

/* ---- model pieces ---- */

static void rhs(struct rt_ctx *c, enum pam_contact contact, const double y[3], double f[3])
{
	c->cnt->rhs_evals++;
	pam_rhs(c->m, c->in, contact, y, f);
}

static double flow(const struct rt_ctx *c, double p_Pa)
{
	return pam_valve_mass_flow(c->m, c->in->valve, c->in->valve_u, c->in->leak_area_m2, p_Pa);
}

/* dG/dp as a chord over +-p_fd: the flow law's sqrt has an infinite slope
 * where the pressures meet; the chord is what a step of the solver sees. */
static double flow_slope(const struct rt_ctx *c, double p_Pa)
{
	const double d = fmax(c->p_fd_Pa, 1e-6 * p_Pa);
	const double lo = fmax(p_Pa - d, 0.5 * p_Pa);
	return (flow(c, p_Pa + d) - flow(c, lo)) / (p_Pa + d - lo);
}

static double muscle_force(const struct rt_ctx *c, const struct pam_geometry *g, double p_Pa,
			   double *dT_dp)
{
	struct pam_force_terms ft;
	const struct pam_muscle *mu = &c->m->p.muscle;
	pam_force_terms_eval(mu, &c->m->mc, g, &ft);
	if (dT_dp != NULL)
		*dT_dp = ft.pressure_m2 - ft.rigidity_m * mu->r_m;
	return pam_force_from_terms(mu, &ft, p_Pa, c->m->p.pneu.p_atm_Pa);
}

static double net_force(const struct rt_ctx *c, double T_N, double v_m_s)
{
	/* eq. (5)/(9)/(10), as pam_net_force(), split for the implicit step */
	return T_N + c->const_force_N - c->h_visc * v_m_s - c->damper_c2 * v_m_s * fabs(v_m_s);
}

static double rest_force(const struct rt_ctx *c, double x_m, double p_Pa)
{
	return pam_rest_force(c->m, c->in, x_m, p_Pa);
}

static double clamp(double x, double lo, double hi)
{
	return x < lo ? lo : x > hi ? hi : x;
}

/* ---- choosing the method ---- */

/* v_reach_m_s: the largest |x'| the step may reach (the damper's stiffness
 * grows with |x'|, and right after a separation x' grows fast). */
static double stiffness_bound(struct rt_ctx *c, enum pam_contact contact, const double y[3],
			      double v_reach_m_s)
{
	const struct pam_model *m = c->m;
	const double n = m->p.pneu.gas_index;
	const double x = clamp(y[0], 0.0, c->x_max_m), v = y[1], p = y[2];
	struct pam_geometry g0;
	pam_geometry_eval(&m->p.muscle, &m->mc, x, &g0);
	const double Gp = flow_slope(c, p);
	if (contact != PAM_CONTACT_NONE)
		return fabs(m->nRT * Gp / g0.V_m3);

	const double dx = 1e-7 * m->p.muscle.L0_m;
	const double x1 = x + dx <= c->x_max_m ? x + dx : x - dx;
	struct pam_geometry g1;
	pam_geometry_eval(&m->p.muscle, &m->mc, x1, &g1);
	double dT_dp;
	const double T0 = muscle_force(c, &g0, p, &dT_dp);
	const double T1 = muscle_force(c, &g1, p, NULL);
	const double G = flow(c, p);
	const double pd0 = (m->nRT * G - n * p * g0.dVdx_m2 * v) / g0.V_m3;
	const double pd1 = (m->nRT * G - n * p * g1.dVdx_m2 * v) / g1.V_m3;
	const double M = c->M_kg;
	const double j_vx = (T1 - T0) / (x1 - x) / M;
	const double j_vv = -(c->h_visc + 2.0 * c->damper_c2 * fmax(fabs(v), v_reach_m_s)) / M;
	const double j_vp = dT_dp / M;
	const double j_px = (pd1 - pd0) / (x1 - x);
	const double j_pv = -n * p * g0.dVdx_m2 / g0.V_m3;
	const double j_pp = (m->nRT * Gp - n * g0.dVdx_m2 * v) / g0.V_m3;
	/* characteristic polynomial lambda^3 - tr lambda^2 + m2 lambda - det
	 * (row x of J is (0, 1, 0)); Fujiwara: |lambda| <= 2 max(|a_k|^(1/k)) */
	const double tr = j_vv + j_pp;
	const double m2 = -j_vx + j_vv * j_pp - j_vp * j_pv;
	const double det = -(j_vx * j_pp - j_vp * j_px);
	return 2.0 * fmax(fabs(tr), fmax(sqrt(fabs(m2)), cbrt(0.5 * fabs(det))));
}

double pam_rt_stiffness_bound(const struct pam_model *m, const struct pam_inputs *in,
			      enum pam_contact contact, const double y[3])
{
	struct pam_rt_counters cnt = {0};
	const struct pam_manipulator *mp = &m->p.manip;
	const double cv = mp->damper_velocity == PAM_DAMPER_ON_ARM ? mp->K : 1.0;
	struct rt_ctx c = {
		.m = m, .in = in,
		.M_kg = m->inertia_mu * (mp->moving_kg + in->load_kg),
		.h_visc = mp->h_N_s_per_m,
		.damper_c2 = in->damper_engaged ? mp->k1_N_s2_per_m2 * cv * cv : 0.0,
		.x_max_m = m->x_max_m,
		.p_fd_Pa = 1e-3 * m->p.pneu.p_atm_Pa,
		.cnt = &cnt,
	};
	return stiffness_bound(&c, contact, y, fabs(y[1]));
}

/* ---- the explicit step ---- */

static bool all_finite(const double y[3])
{
	return isfinite(y[0]) && isfinite(y[1]) && isfinite(y[2]);
}

/* Classic RK4 from y0 (f0 = f(y0)) over h. Returns false if the result is
 * not to be trusted: non-finite, p <= 0, or h times Hairer's stiffness
 * estimate from stages 2 and 3 beyond RK4_STAGE_HRHO_MAX. */
static bool rk4(struct rt_ctx *c, enum pam_contact contact, const double y0[3],
		const double f0[3], double h, double y1[3])
{
	const struct pam_model *m = c->m;
	double k2[3], k3[3], k4[3], t2[3], t3[3], t4[3];
	for (int i = 0; i < 3; i++)
		t2[i] = y0[i] + 0.5 * h * f0[i];
	rhs(c, contact, t2, k2);
	for (int i = 0; i < 3; i++)
		t3[i] = y0[i] + 0.5 * h * k2[i];
	rhs(c, contact, t3, k3);
	for (int i = 0; i < 3; i++)
		t4[i] = y0[i] + h * k3[i];
	rhs(c, contact, t4, k4);
	for (int i = 0; i < 3; i++)
		y1[i] = y0[i] + h / 6.0 * (f0[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
	if (!all_finite(y1) || !(y1[2] > 0.0))
		return false;
	/* |k3 - k2| / |t3 - t2| over the motion (x, x'), scaled by (L0, 1 m/s).
	 * Not over p: where the pressures meet, the flow law's sqrt has an
	 * unbounded slope that RK4 crosses harmlessly (the chord bound of
	 * stiffness_bound() judges the pressure). */
	(void)m;
	const double sc[2] = {c->m->p.muscle.L0_m, 1.0};
	double num = 0.0, den = 0.0;
	for (int i = 0; i < 2; i++) {
		num = fmax(num, fabs(k3[i] - k2[i]) / sc[i]);
		den = fmax(den, fabs(t3[i] - t2[i]) / sc[i]);
	}
	if (den > 1e-6 && h * num > RK4_STAGE_HRHO_MAX * den)
		return false;
	return true;
}

/* ---- the implicit step: backward Euler in (x, x', w = p V^n) ---- */

struct be_ctx {
	struct rt_ctx *c;
	double h;
	double x0, v0;
	double w0_term;    /* p0 V0^n, the gas content at the step start */
	/* filled by the residuals */
	double V1_m3;
	double P_Pa;       /* the pressure of the last outer evaluation */
	struct pam_geometry g;
};

/* phi(P) = P V1 - h n R T G(P) - p0 V0 (V0 / V1)^(n - 1) / ... written for
 * w: P V1^n = w0 + h n R T G(P) V1^(n - 1), divided by V1^(n - 1). phi is
 * < 0 at P = 0 (G(0) >= 0 in every valve mode) and > 0 at p_hi. */
static double be_pressure_residual(double P, void *vctx)
{
	struct be_ctx *b = vctx;
	const struct pam_model *m = b->c->m;
	const double n = m->p.pneu.gas_index;
	const double w0 = n == 1.0 ? b->w0_term : b->w0_term / pow(b->V1_m3, n - 1.0);
	return P * b->V1_m3 - b->h * m->nRT * flow(b->c, P) - w0;
}

static double be_solve_pressure(struct be_ctx *b)
{
	const struct pam_model *m = b->c->m;
	const double n = m->p.pneu.gas_index;
	const double w0 = n == 1.0 ? b->w0_term : b->w0_term / pow(b->V1_m3, n - 1.0);
	/* at P >= max(p_S, p_A) the flow is out of the bladder (G <= 0), so
	 * phi(P) >= P V1 - w0 > 0 once P > w0 / V1 */
	double hi = fmax(fmax(m->p.pneu.p_supply_Pa, m->p.pneu.p_atm_Pa), w0 / b->V1_m3);
	hi = hi * (1.0 + 1e-9) + 1e-9;
	const double f_lo = be_pressure_residual(0.0, b);
	const double f_hi = be_pressure_residual(hi, b);
	struct root1d_result r = root1d_brent(be_pressure_residual, b, 0.0, hi, f_lo, f_hi,
					      1e-13 * hi, 200);
	return r.x;
}

/* psi(V) = M (V - v0) - h F(x0 + h V, V): the velocity equation with x and
 * p eliminated; increasing for |V| large (M > 0, h, k1 >= 0). */
static double be_velocity_residual(double V, void *vctx)
{
	struct be_ctx *b = vctx;
	struct rt_ctx *c = b->c;
	const double X = clamp(b->x0 + b->h * V, 0.0, c->x_max_m);
	pam_geometry_eval(&c->m->p.muscle, &c->m->mc, X, &b->g);
	b->V1_m3 = b->g.V_m3;
	b->P_Pa = be_solve_pressure(b);
	const double T = muscle_force(c, &b->g, b->P_Pa, NULL);
	return c->M_kg * (V - b->v0) - b->h * net_force(c, T, V);
}

static bool implicit_step(struct rt_ctx *c, enum pam_contact contact, const double y0[3],
			  double h, double y1[3])
{
	const struct pam_model *m = c->m;
	const double n = m->p.pneu.gas_index;
	struct be_ctx b = {.c = c, .h = h, .x0 = clamp(y0[0], 0.0, c->x_max_m), .v0 = y0[1]};
	struct pam_geometry g0;
	pam_geometry_eval(&m->p.muscle, &m->mc, b.x0, &g0);
	b.w0_term = y0[2] * (n == 1.0 ? g0.V_m3 : pow(g0.V_m3, n));
	c->cnt->implicit_steps++;

	if (contact != PAM_CONTACT_NONE) { /* on a stop: the pressure alone */
		b.V1_m3 = g0.V_m3;
		y1[0] = y0[0];
		y1[1] = 0.0;
		y1[2] = be_solve_pressure(&b);
		return isfinite(y1[2]) && y1[2] > 0.0;
	}

	/* bracket psi around v0: grow the interval by doubling from the scale
	 * of one explicit Euler velocity change */
	const double f0 = be_velocity_residual(y0[1], &b);
	if (f0 == 0.0) {
		y1[0] = y0[0] + h * y0[1];
		y1[1] = y0[1];
		y1[2] = b.P_Pa;
		return true;
	}
	const double dir = f0 < 0.0 ? 1.0 : -1.0;
	double step = fabs(f0) / (c->M_kg + h * c->h_visc) + 1e-9 * m->p.muscle.L0_m / h;
	double lo = y0[1], f_lo = f0, hi = y0[1], f_hi = f0;
	for (int k = 0;; k++) {
		if (k >= BRACKET_GROWTH_MAX || !isfinite(step))
			return false;
		hi = y0[1] + dir * step;
		f_hi = be_velocity_residual(hi, &b);
		if ((f_hi > 0.0) != (f0 > 0.0) || f_hi == 0.0)
			break;
		lo = hi, f_lo = f_hi;
		step *= 2.0;
	}
	const double tol_v = 1e-12 * m->p.muscle.L0_m / h;
	struct root1d_result r = root1d_brent(be_velocity_residual, &b, lo, hi, f_lo, f_hi, tol_v,
					      200);
	const double V = r.x;
	(void)be_velocity_residual(V, &b); /* the pressure at the root */
	y1[0] = y0[0] + h * V;
	y1[1] = V;
	y1[2] = b.P_Pa;
	return all_finite(y1) && y1[2] > 0.0;
}

/* ---- one step of either method ---- */

/* Advance y0 by h with the method; on an RK4 result that fails its checks
 * the step is redone implicitly (*meth says which method produced y1). */
static bool take_step(struct rt_ctx *c, enum pam_contact contact, const double y0[3],
		      const double f0[3], double h, enum method *meth, double y1[3])
{
	if (*meth == M_RK4) {
		c->cnt->rk4_steps++;
		if (rk4(c, contact, y0, f0, h, y1))
			return true;
		c->cnt->rk4_redone++;
		*meth = M_IMPLICIT;
	}
	return implicit_step(c, contact, y0, h, y1);
}

/* ---- the stops ---- */

static double hermite(double a, double da, double b, double db, double th)
{
	const double t2 = th * th, t3 = t2 * th;
	return (2 * t3 - 3 * t2 + 1) * a + (t3 - 2 * t2 + th) * da + (-2 * t3 + 3 * t2) * b +
	       (t3 - t2) * db;
}

struct hermite_root {
	double a, da, b, db, target;
};

static double hermite_residual(double th, void *vctx)
{
	const struct hermite_root *h = vctx;
	return hermite(h->a, h->da, h->b, h->db, th) - h->target;
}

/* The fraction of the step at which the interpolant crosses target (it is on
 * one side at 0 and on the other at 1). */
static double locate(double a, double da, double b, double db, double target)
{
	struct hermite_root hr = {a, da, b, db, target};
	struct root1d_result r = root1d_brent(hermite_residual, &hr, 0.0, 1.0, a - target,
					      b - target, 1e-12, 100);
	return clamp(r.x, THETA_MIN, 1.0);
}

enum event { EV_NONE = 0, EV_LAND, EV_UPPER, EV_LIFT_OFF, EV_LEAVE_UPPER };

static enum event detect(const struct rt_ctx *c, enum pam_contact contact, const double y1[3])
{
	switch (contact) {
	case PAM_CONTACT_NONE:
		if (y1[0] < 0.0)
			return EV_LAND;
		if (y1[0] > c->x_max_m)
			return EV_UPPER;
		return EV_NONE;
	case PAM_CONTACT_LOWER:
		return rest_force(c, 0.0, y1[2]) > 0.0 ? EV_LIFT_OFF : EV_NONE;
	case PAM_CONTACT_UPPER:
		return rest_force(c, c->x_max_m, y1[2]) < 0.0 ? EV_LEAVE_UPPER : EV_NONE;
	}
	return EV_NONE;
}

/* The step fraction of the event on the Hermite interpolant of the step. */
static double event_fraction(struct rt_ctx *c, enum event ev, enum pam_contact contact,
			     const double y0[3], const double f0[3], const double y1[3], double h)
{
	if (ev == EV_LAND || ev == EV_UPPER)
		return locate(y0[0], h * y0[1], y1[0], h * y1[1], ev == EV_LAND ? 0.0 : c->x_max_m);
	/* on a stop the rest force is linear in p: find the crossing pressure */
	const double xs = ev == EV_LIFT_OFF ? 0.0 : c->x_max_m;
	const double r0 = rest_force(c, xs, y0[2]), r1 = rest_force(c, xs, y1[2]);
	if (!(r1 != r0))
		return 1.0;
	const double p_cross = y0[2] + (y1[2] - y0[2]) * (-r0) / (r1 - r0);
	double f1[3];
	rhs(c, contact, y1, f1);
	return locate(y0[2], h * f0[2], y1[2], h * f1[2], p_cross);
}

/* The state right after an event: plastic impact on a stop, or release. */
static enum pam_contact apply_event(struct rt_ctx *c, enum event ev, double y[3])
{
	c->cnt->stop_events++;
	switch (ev) {
	case EV_LAND:
		y[0] = 0.0, y[1] = 0.0;
		return rest_force(c, 0.0, y[2]) > 0.0 ? PAM_CONTACT_NONE : PAM_CONTACT_LOWER;
	case EV_UPPER:
		y[0] = c->x_max_m, y[1] = 0.0;
		return rest_force(c, c->x_max_m, y[2]) < 0.0 ? PAM_CONTACT_NONE : PAM_CONTACT_UPPER;
	case EV_LIFT_OFF:
		y[0] = 0.0, y[1] = 0.0;
		return PAM_CONTACT_NONE;
	case EV_LEAVE_UPPER:
	default:
		y[0] = c->x_max_m, y[1] = 0.0;
		return PAM_CONTACT_NONE;
	}
}

/* Contact consistent with the state and the inputs at a step start (a load
 * drop lifts the arm off, an exhaust releases the upper stop). */
static void settle(struct rt_ctx *c, enum pam_contact *contact, double y[3])
{
	const enum pam_contact before = *contact;
	(void)pam_contact_settle(c->m, c->in, y, contact);
	if (*contact != before)
		c->cnt->stop_events++;
}

/* ---- the period ---- */

static enum method choose(struct rt_ctx *c, enum pam_contact contact, const double y[3],
			  const double f0[3], double h_left, double *h)
{
	const double v_reach = fabs(y[1]) + h_left * fabs(f0[1]);
	const double hb = h_left * stiffness_bound(c, contact, y, v_reach);
	if (!(hb > RK4_STABLE_HB)) { /* NaN cannot happen here: the state is finite */
		*h = h_left;
		return M_RK4;
	}
	const double n = ceil(hb / RK4_STABLE_HB);
	if (n <= RK4_SPLIT_MAX) {
		*h = h_left / n;
		c->cnt->split_steps++;
		return M_RK4;
	}
	*h = h_left;
	return M_IMPLICIT;
}

static int advance_base_step(struct rt_ctx *c, enum pam_contact *contact, double y[3],
			     double h_base, char *msg, size_t msg_len)
{
	double left = h_base;
	for (int micro = 0; left > 1e-12 * h_base; micro++) {
		settle(c, contact, y);
		double h, f0[3], y1[3];
		rhs(c, *contact, y, f0);
		enum method meth = choose(c, *contact, y, f0, left, &h);
		if (micro >= MICRO_STEPS_MAX) { /* a bound on the work: finish implicitly */
			meth = M_IMPLICIT;
			h = left;
		}
		if (!take_step(c, *contact, y, f0, h, &meth, y1)) {
			snprintf(msg, msg_len,
				 "implicit step failed (x %g m, x' %g m/s, p %g Pa, h %g s)", y[0],
				 y[1], y[2], h);
			return -1;
		}
		const enum event ev = detect(c, *contact, y1);
		if (ev == EV_NONE) {
			for (int i = 0; i < 3; i++)
				y[i] = y1[i];
			left -= h;
			continue;
		}
		double th = 1.0;
		if (c->events < EVENTS_LOCATED_MAX) {
			th = event_fraction(c, ev, *contact, y, f0, y1, h);
			if (th < 1.0 && !take_step(c, *contact, y, f0, th * h, &meth, y1)) {
				snprintf(msg, msg_len, "step to a stop event failed (x %g m, p %g Pa)",
					 y[0], y[2]);
				return -1;
			}
		} else {
			c->cnt->events_unlocated++;
		}
		c->events++;
		for (int i = 0; i < 3; i++)
			y[i] = y1[i];
		*contact = apply_event(c, ev, y);
		left -= th * h;
	}
	return 0;
}

int pam_rt_advance(const struct pam_model *m, const struct pam_inputs *in, struct pam_state *s,
		   double dt, double h_max, struct pam_rt_counters *cnt, char *msg, size_t msg_len)
{
	const struct pam_manipulator *mp = &m->p.manip;
	const double cv = mp->damper_velocity == PAM_DAMPER_ON_ARM ? mp->K : 1.0;
	const double mass = mp->moving_kg + in->load_kg;
	struct rt_ctx c = {
		.m = m,
		.in = in,
		.M_kg = m->inertia_mu * mass,
		.const_force_N = -mass * mp->K * mp->g_m_s2 + mp->K * in->operator_force_N,
		.h_visc = mp->h_N_s_per_m,
		.damper_c2 = in->damper_engaged ? mp->k1_N_s2_per_m2 * cv * cv : 0.0,
		.x_max_m = m->x_max_m,
		.p_fd_Pa = 1e-3 * m->p.pneu.p_atm_Pa,
		.cnt = cnt,
	};
	const double n_base = ceil(dt / h_max - 1e-9);
	const double h = dt / n_base;
	double y[3] = {s->x_m, s->v_m_s, s->p_Pa};
	enum pam_contact contact = s->contact;

	for (int i = 0; i < (int)n_base; i++)
		if (advance_base_step(&c, &contact, y, h, msg, msg_len) != 0)
			return -1;
	settle(&c, &contact, y);
	/* the stops bound x whatever the arithmetic did */
	if (y[0] < 0.0 || y[0] > c.x_max_m) {
		y[0] = clamp(y[0], 0.0, c.x_max_m);
		y[1] = 0.0;
	}
	s->x_m = y[0];
	s->v_m_s = y[1];
	s->p_Pa = y[2];
	s->contact = contact;
	return 0;
}
