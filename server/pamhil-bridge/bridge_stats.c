/* bridge_stats.c - latency window, memory and CPU of the bridge. */
#include "bridge_stats.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

void bridge_latency_add(struct bridge_latency *l, int64_t ns)
{
	l->ns[l->next] = ns;
	l->next = (l->next + 1) % BRIDGE_LATENCY_WINDOW;
	if (l->count < BRIDGE_LATENCY_WINDOW)
		l->count++;
	l->total++;
}

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
	return (x > y) - (x < y);
}

void bridge_latency_take(struct bridge_latency *l, struct bridge_latency_summary *out)
{
	static int64_t sorted[BRIDGE_LATENCY_WINDOW];
	memset(out, 0, sizeof *out);
	out->count = l->total;
	out->window = l->count;
	if (l->count == 0)
		return;
	memcpy(sorted, l->ns, l->count * sizeof *sorted);
	qsort(sorted, l->count, sizeof *sorted, cmp_i64);
	out->p50_us = (double)sorted[(l->count - 1) / 2] / 1e3;
	out->p99_us = (double)sorted[(size_t)((double)(l->count - 1) * 0.99)] / 1e3;
	out->max_us = (double)sorted[l->count - 1] / 1e3;
	l->count = 0;
	l->next = 0;
}

long bridge_rss_kb(void)
{
	FILE *f = fopen("/proc/self/statm", "r");
	long pages_total = 0, pages_rss = 0;
	if (f == NULL)
		return 0;
	if (fscanf(f, "%ld %ld", &pages_total, &pages_rss) != 2)
		pages_rss = 0;
	fclose(f);
	return pages_rss * (sysconf(_SC_PAGESIZE) / 1024);
}

double bridge_cpu_s(void)
{
	struct rusage ru;
	if (getrusage(RUSAGE_SELF, &ru) != 0)
		return 0.0;
	return (double)ru.ru_utime.tv_sec + (double)ru.ru_utime.tv_usec / 1e6 +
	       (double)ru.ru_stime.tv_sec + (double)ru.ru_stime.tv_usec / 1e6;
}
