/* timing_hist.h - a log-linear histogram of durations in ns (wake latency,
 * compute time) written by the RT thread and read by the status thread
 * without a lock: one writer, relaxed atomics per bucket, so a reader may see
 * a sample in the total a moment before it sees it in its bucket, never a
 * torn or lost count. Relative bucket width 1/32 (about 3 %) from 32 ns up to
 * 2^31 ns; below 32 ns exact to the ns.
 */
#ifndef TIMING_HIST_H
#define TIMING_HIST_H

#include <stdatomic.h>
#include <stdint.h>

#define TIMING_HIST_SUB_BITS 5 /* 32 sub-buckets per power of two */
#define TIMING_HIST_SUB (1u << TIMING_HIST_SUB_BITS)
#define TIMING_HIST_MAX_EXP 26 /* covers up to 2^(26+5) ns = 2.1 s */
#define TIMING_HIST_BUCKETS (TIMING_HIST_SUB * (TIMING_HIST_MAX_EXP + 1))

struct timing_hist {
	_Atomic uint64_t count;
	_Atomic uint64_t sum_ns;
	_Atomic int64_t min_ns;
	_Atomic int64_t max_ns;
	_Atomic uint64_t bucket[TIMING_HIST_BUCKETS];
};

struct timing_summary {
	uint64_t count;
	double min_us, mean_us, p50_us, p99_us, p999_us, max_us;
};

void timing_hist_init(struct timing_hist *h);
/* RT-SAFE, single writer. Negative values (a clock step) count as 0. */
void timing_hist_add(struct timing_hist *h, int64_t ns);
/* Reader side: percentiles interpolated inside the bucket, clamped to max. */
void timing_hist_summarize(const struct timing_hist *h, struct timing_summary *out);
/* Bucket index of a value and the lower bound of a bucket (for tests, plots). */
unsigned timing_hist_bucket_of(int64_t ns);
int64_t timing_hist_bucket_low(unsigned idx);

#endif /* TIMING_HIST_H */
