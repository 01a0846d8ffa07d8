/* pamhil_steptime.c - the lockstep round-trip histogram (pamhil_steptime.h). */
#include <math.h>
#include <string.h>

#include "pamhil_steptime.h"

#define NBINS (PAMHIL_STEPTIME_FINE + PAMHIL_STEPTIME_COARSE + 1)

void pamhil_steptime_init(struct pamhil_steptime *t)
{
	memset(t, 0, sizeof *t);
}

static unsigned bin_of(int64_t ns)
{
	if (ns < 0)
		ns = 0;
	if (ns < PAMHIL_STEPTIME_FINE * 1000LL)
		return (unsigned)(ns / 1000);
	int64_t k = (ns - PAMHIL_STEPTIME_FINE * 1000LL) / 100000;
	return k < PAMHIL_STEPTIME_COARSE ? PAMHIL_STEPTIME_FINE + (unsigned)k : NBINS - 1;
}

/* the bin's upper edge, us */
static double bin_top_us(unsigned b)
{
	if (b < PAMHIL_STEPTIME_FINE)
		return b + 1.0;
	return PAMHIL_STEPTIME_FINE + (b - PAMHIL_STEPTIME_FINE + 1) * 100.0;
}

void pamhil_steptime_add(struct pamhil_steptime *t, int64_t ns)
{
	t->bins[bin_of(ns)]++;
	t->n++;
	t->sum_ns += ns;
	if (ns > t->max_ns)
		t->max_ns = ns;
}

static double percentile(const struct pamhil_steptime *t, double q)
{
	uint64_t want = (uint64_t)ceil(q * (double)t->n), seen = 0;
	if (want < 1)
		want = 1;
	for (unsigned b = 0; b < NBINS - 1; b++) {
		seen += t->bins[b];
		if (seen >= want)
			return fmin(bin_top_us(b), t->max_ns * 1e-3);
	}
	return t->max_ns * 1e-3;
}

void pamhil_steptime_summarize(const struct pamhil_steptime *t, struct pamhil_steptime_summary *out)
{
	out->n = t->n;
	if (t->n == 0) {
		out->mean_us = out->p50_us = out->p99_us = out->max_us = NAN;
		return;
	}
	out->mean_us = (double)t->sum_ns / (double)t->n * 1e-3;
	out->p50_us = percentile(t, 0.50);
	out->p99_us = percentile(t, 0.99);
	out->max_us = t->max_ns * 1e-3;
}
