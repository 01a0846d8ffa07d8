/* pamhil_steptime.h - a lockstep client's round trips: the time from writing
 * a StepRequest to holding both its StepReply and the PlantState of its last
 * period, in a fixed histogram (1 us bins below 1 ms, 100 us bins to 1 s),
 * and the wall time of the control loop, for the real-time factor.
 */
#ifndef PAMHIL_STEPTIME_H
#define PAMHIL_STEPTIME_H

#include <stdint.h>

#define PAMHIL_STEPTIME_FINE 1000   /* 1 us bins: [0, 1 ms) */
#define PAMHIL_STEPTIME_COARSE 9990 /* 100 us bins: [1 ms, 1 s) */

struct pamhil_steptime {
	uint64_t n;
	int64_t max_ns;
	int64_t sum_ns;
	uint32_t bins[PAMHIL_STEPTIME_FINE + PAMHIL_STEPTIME_COARSE + 1]; /* the last: >= 1 s */
};

struct pamhil_steptime_summary {
	uint64_t n;
	double mean_us, p50_us, p99_us, max_us; /* NAN without a sample */
};

void pamhil_steptime_init(struct pamhil_steptime *t);
void pamhil_steptime_add(struct pamhil_steptime *t, int64_t ns);
/* Percentiles as the upper edge of their bin (at most 1 us / 100 us high). */
void pamhil_steptime_summarize(const struct pamhil_steptime *t, struct pamhil_steptime_summary *out);

#endif /* PAMHIL_STEPTIME_H */
