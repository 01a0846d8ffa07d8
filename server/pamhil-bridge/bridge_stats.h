/* bridge_stats.h - the bridge's own figures: the latency of PlantState
 * frames (server's end of period -> the frame handed to the socket, both
 * CLOCK_MONOTONIC on one machine) over the newest samples, and the
 * process's resident memory and CPU time. */
#ifndef BRIDGE_STATS_H
#define BRIDGE_STATS_H

#include <stddef.h>
#include <stdint.h>

#define BRIDGE_LATENCY_WINDOW 16384

struct bridge_latency {
	int64_t ns[BRIDGE_LATENCY_WINDOW];
	size_t next, count;
	uint64_t total;
};

struct bridge_latency_summary {
	uint64_t count; /* frames measured in all */
	size_t window;  /* the newest ones the percentiles are of */
	double p50_us, p99_us, max_us;
};

void bridge_latency_add(struct bridge_latency *l, int64_t ns);
/* percentiles of the window, which it then empties */
void bridge_latency_take(struct bridge_latency *l, struct bridge_latency_summary *out);

/* resident set in kB (0 if unknown); user + system CPU time in s */
long bridge_rss_kb(void);
double bridge_cpu_s(void);

#endif /* BRIDGE_STATS_H */
