/* RT-SAFE */
/* root1d.c - Brent's method (R. P. Brent, Algorithms for Minimization
 * without Derivatives, 1973, ch. 4, "zero"): inverse quadratic
 * interpolation or secant where they make progress, bisection otherwise,
 * so the bracket shrinks at least geometrically and a sign change is never
 * lost. Pure arithmetic, no allocation. */
#include <float.h>
#include <math.h>

#include "root1d.h"

struct root1d_result root1d_brent(root1d_fn f, void *ctx, double a, double b, double fa,
				  double fb, double tol, int max_iter)
{
	struct root1d_result r = {.x = b, .fx = fb, .evals = 0, .ok = 0};
	double c = a, fc = fa, d = b - a, e = d;

	if (fa == 0.0) {
		r.x = a, r.fx = fa, r.ok = 1;
		return r;
	}
	if (fb == 0.0) {
		r.ok = 1;
		return r;
	}
	for (;;) {
		/* invariant: f(b) and f(c) have opposite signs, |f(b)| <= |f(c)| */
		if ((fb > 0.0) == (fc > 0.0)) {
			c = a, fc = fa;
			d = e = b - a;
		}
		if (fabs(fc) < fabs(fb)) {
			a = b, b = c, c = a;
			fa = fb, fb = fc, fc = fa;
		}
		const double tol1 = 2.0 * DBL_EPSILON * fabs(b) + 0.5 * tol;
		const double xm = 0.5 * (c - b);
		if (fabs(xm) <= tol1 || fb == 0.0) {
			r.x = b, r.fx = fb, r.ok = 1;
			return r;
		}
		if (r.evals >= max_iter) {
			r.x = b, r.fx = fb;
			return r;
		}
		if (fabs(e) >= tol1 && fabs(fa) > fabs(fb)) {
			double p, q, s = fb / fa;
			if (a == c) { /* secant */
				p = 2.0 * xm * s;
				q = 1.0 - s;
			} else { /* inverse quadratic interpolation */
				const double qa = fa / fc, rb = fb / fc;
				p = s * (2.0 * xm * qa * (qa - rb) - (b - a) * (rb - 1.0));
				q = (qa - 1.0) * (rb - 1.0) * (s - 1.0);
			}
			if (p > 0.0)
				q = -q;
			else
				p = -p;
			/* accept the interpolation only inside the bracket and if it
			 * shrinks faster than the step before last */
			if (2.0 * p < fmin(3.0 * xm * q - fabs(tol1 * q), fabs(e * q))) {
				e = d;
				d = p / q;
			} else {
				d = xm, e = d;
			}
		} else {
			d = xm, e = d;
		}
		a = b, fa = fb;
		b += fabs(d) > tol1 ? d : (xm > 0.0 ? tol1 : -tol1);
		fb = f(b, ctx);
		r.evals++;
	}
}
