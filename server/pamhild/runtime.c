/* runtime.c - pamhild's clock and log (see runtime.h). */
#include <sched.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "runtime.h"

static atomic_int verbosity = 1;

int64_t server_now_ns(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

void server_set_verbosity(int level)
{
	atomic_store(&verbosity, level);
}

void server_log(int level, const char *fmt, ...)
{
	if (level > atomic_load(&verbosity))
		return;
	/* one write per line, so that lines of different threads never mix */
	char line[512];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(line, sizeof line, fmt, ap);
	va_end(ap);
	fprintf(stderr, "pamhild: %s\n", line);
}

void server_thread_priority(pthread_t t, int priority, const char *name)
{
	if (priority <= 0)
		return;
	struct sched_param sp = {.sched_priority = priority};
	int rc = pthread_setschedparam(t, SCHED_FIFO, &sp);
	if (rc != 0)
		server_log(0, "%s thread: no SCHED_FIFO %d (%s): normal priority", name, priority,
			   strerror(rc));
}
