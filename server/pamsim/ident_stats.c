/* ident_stats.c - the statistics of a replay against its recording
 * (ident_stats.h, ident.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ident.h"
#include "ident_replay.h"
#include "ident_stats.h"

#define SIGMA_X_FLOOR_M 1e-7
#define SIGMA_P_FLOOR_PA 1.0

static int cmp_double(const void *a, const void *b)
{
	const double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

double ident_noise_sigma(const double *v, size_t n)
{
	if (n < 3)
		return 0.0;
	double *d = malloc((n - 2) * sizeof *d);
	if (d == NULL)
		return 0.0;
	for (size_t i = 1; i + 1 < n; i++)
		d[i - 1] = fabs(v[i + 1] - 2.0 * v[i] + v[i - 1]);
	qsort(d, n - 2, sizeof *d, cmp_double);
	const double mad = d[(n - 2) / 2];
	free(d);
	return 1.4826 * mad / sqrt(6.0);
}

double ident_sigma_x_m(const struct recin *r)
{
	return fmax(ident_noise_sigma(r->x_m, r->n), SIGMA_X_FLOOR_M);
}

double ident_sigma_p_Pa(const struct recin *r)
{
	return fmax(ident_noise_sigma(r->p_gauge_Pa, r->n), SIGMA_P_FLOOR_PA);
}

static double p99(double *a, size_t n)
{
	if (n == 0)
		return NAN;
	qsort(a, n, sizeof *a, cmp_double);
	size_t k = (size_t)ceil(0.99 * (double)n);
	return a[k > 0 ? k - 1 : 0];
}

static int stats(const struct recin *r, const double *xs, const double *ps, int lag,
		 struct ident_residuals *out)
{
	double *ax = malloc(r->n * sizeof *ax), *ap = malloc(r->n * sizeof *ap);
	if (ax == NULL || ap == NULL) {
		free(ax);
		free(ap);
		return -1;
	}
	size_t k = 0;
	double sx = 0.0, sp = 0.0;
	for (size_t i = 1; i < r->n; i++) {
		if (!ident_row_used(r, i, lag))
			continue;
		const size_t j = i - (size_t)lag;
		const double ex = xs[j] - r->x_m[i], ep = ps[j] - r->p_gauge_Pa[i];
		sx += ex * ex, sp += ep * ep;
		ax[k] = fabs(ex), ap[k] = fabs(ep);
		k++;
	}
	out->n = k;
	out->rms_x_m = k ? sqrt(sx / (double)k) : NAN;
	out->rms_p_Pa = k ? sqrt(sp / (double)k) : NAN;
	out->p99_x_m = p99(ax, k);
	out->p99_p_Pa = p99(ap, k);
	free(ax);
	free(ap);
	return 0;
}

int ident_residuals(const struct recin *rec, const struct pam_params *p, int lag,
		    struct ident_residuals *out, char *msg, size_t len)
{
	double *xs = malloc(rec->n * sizeof *xs), *ps = malloc(rec->n * sizeof *ps);
	int rc = -1;
	memset(out, 0, sizeof *out);
	if (xs == NULL || ps == NULL) {
		snprintf(msg, len, "out of memory");
		goto out;
	}
	const double sx = ident_sigma_x_m(rec);
	const double sp = ident_sigma_p_Pa(rec);
	if (!ident_replay(rec, p, sx, sp, xs, ps, &out->replay_failed, msg, len))
		goto out;
	if (stats(rec, xs, ps, lag, out) != 0) {
		snprintf(msg, len, "out of memory");
		goto out;
	}
	rc = 0;
out:
	free(xs);
	free(ps);
	return rc;
}
