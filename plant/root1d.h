/* root1d.h - a bracketed scalar root finder for the implicit step of the
 * real-time integrator (rt_step.c). Private to libpamplant.
 * RT-SAFE: pure arithmetic, no allocation. */
#ifndef PAM_ROOT1D_H
#define PAM_ROOT1D_H

/* f(x, ctx): a continuous function; only its sign and size are used. */
typedef double (*root1d_fn)(double x, void *ctx);

struct root1d_result {
	double x;    /* the root, within tol of a sign change of f */
	double fx;   /* f(x) */
	int evals;   /* calls of f */
	int ok;      /* 1 converged, 0 out of iterations (x is the best bracket end) */
};

/* Brent's method on [a, b] with f(a) = fa and f(b) = fb of opposite signs
 * (or one of them 0). Stops when the bracket is narrower than
 * 2 (4 eps |x| + tol) or f(x) == 0, after at most max_iter evaluations.
 * Never leaves the bracket: with a non-monotone f it finds a sign change. */
struct root1d_result root1d_brent(root1d_fn f, void *ctx, double a, double b, double fa,
				  double fb, double tol, int max_iter);

#endif /* PAM_ROOT1D_H */
