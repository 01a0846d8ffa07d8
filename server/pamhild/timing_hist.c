/* timing_hist.c - the RT thread's latency histogram (see timing_hist.h).
 * RT-SAFE: timing_hist_add() is a handful of relaxed loads and stores.
 */
#include <limits.h>

#include "timing_hist.h"

void timing_hist_init(struct timing_hist *h)
{
	atomic_init(&h->count, 0);
	atomic_init(&h->sum_ns, 0);
	atomic_init(&h->min_ns, INT64_MAX);
	atomic_init(&h->max_ns, 0);
	for (unsigned i = 0; i < TIMING_HIST_BUCKETS; i++)
		atomic_init(&h->bucket[i], 0);
}

unsigned timing_hist_bucket_of(int64_t ns)
{
	if (ns < (int64_t)TIMING_HIST_SUB)
		return ns < 0 ? 0 : (unsigned)ns;
	uint64_t v = (uint64_t)ns;
	unsigned msb = 63u - (unsigned)__builtin_clzll(v);      /* >= SUB_BITS */
	unsigned exp = msb - TIMING_HIST_SUB_BITS + 1;          /* 1 .. */
	if (exp > TIMING_HIST_MAX_EXP)
		return TIMING_HIST_BUCKETS - 1;
	unsigned sub = (unsigned)(v >> (exp - 1)) - TIMING_HIST_SUB; /* 0 .. SUB-1 */
	return exp * TIMING_HIST_SUB + sub;
}

int64_t timing_hist_bucket_low(unsigned idx)
{
	unsigned exp = idx / TIMING_HIST_SUB, sub = idx % TIMING_HIST_SUB;
	if (exp == 0)
		return sub;
	return (int64_t)(TIMING_HIST_SUB + sub) << (exp - 1);
}

/* Single writer: a plain load + store is enough and cheaper than an RMW. */
static inline void add_relaxed(_Atomic uint64_t *a, uint64_t d)
{
	atomic_store_explicit(a, atomic_load_explicit(a, memory_order_relaxed) + d,
			      memory_order_relaxed);
}

void timing_hist_add(struct timing_hist *h, int64_t ns)
{
	if (ns < 0)
		ns = 0;
	add_relaxed(&h->bucket[timing_hist_bucket_of(ns)], 1);
	add_relaxed(&h->sum_ns, (uint64_t)ns);
	if (ns < atomic_load_explicit(&h->min_ns, memory_order_relaxed))
		atomic_store_explicit(&h->min_ns, ns, memory_order_relaxed);
	if (ns > atomic_load_explicit(&h->max_ns, memory_order_relaxed))
		atomic_store_explicit(&h->max_ns, ns, memory_order_relaxed);
	/* count last, with release: a reader that sees it sees the bucket too */
	atomic_store_explicit(&h->count, atomic_load_explicit(&h->count, memory_order_relaxed) + 1,
			      memory_order_release);
}

static double percentile_us(const uint64_t *b, uint64_t total, double q, int64_t max_ns)
{
	/* rank of the q-quantile, 1-based; interpolate linearly in the bucket */
	double rank = q * (double)total;
	uint64_t seen = 0;
	for (unsigned i = 0; i < TIMING_HIST_BUCKETS; i++) {
		if (b[i] == 0)
			continue;
		if ((double)(seen + b[i]) >= rank) {
			double lo = (double)timing_hist_bucket_low(i);
			double hi = i + 1 < TIMING_HIST_BUCKETS ? (double)timing_hist_bucket_low(i + 1) : lo;
			double frac = (rank - (double)seen) / (double)b[i];
			double v = lo + frac * (hi - lo);
			if (v > (double)max_ns)
				v = (double)max_ns;
			return v / 1e3;
		}
		seen += b[i];
	}
	return (double)max_ns / 1e3;
}

void timing_hist_summarize(const struct timing_hist *h, struct timing_summary *out)
{
	static _Thread_local uint64_t b[TIMING_HIST_BUCKETS]; /* off the stack: 7 KiB */
	uint64_t total = atomic_load_explicit(&h->count, memory_order_acquire);
	uint64_t in_buckets = 0;
	for (unsigned i = 0; i < TIMING_HIST_BUCKETS; i++) {
		b[i] = atomic_load_explicit(&h->bucket[i], memory_order_relaxed);
		in_buckets += b[i];
	}
	int64_t min_ns = atomic_load_explicit(&h->min_ns, memory_order_relaxed);
	int64_t max_ns = atomic_load_explicit(&h->max_ns, memory_order_relaxed);
	uint64_t sum = atomic_load_explicit(&h->sum_ns, memory_order_relaxed);
	out->count = total;
	if (in_buckets == 0) {
		out->min_us = out->mean_us = out->p50_us = out->p99_us = out->p999_us = out->max_us = 0;
		return;
	}
	out->min_us = (double)min_ns / 1e3;
	out->max_us = (double)max_ns / 1e3;
	out->mean_us = (double)sum / (double)in_buckets / 1e3;
	out->p50_us = percentile_us(b, in_buckets, 0.50, max_ns);
	out->p99_us = percentile_us(b, in_buckets, 0.99, max_ns);
	out->p999_us = percentile_us(b, in_buckets, 0.999, max_ns);
}
