/* runtime.h - pamhild's runtime services: the clock every thread reads and
 * the log every thread writes to. Its own module, so that the RT loop, the
 * comms thread and the publisher link without main.
 *
 * Error convention of the daemon (docs/architecture.md): a function that can
 * fail returns 0 or -1 and has logged one line naming the cause before it
 * returns -1; only main turns that into an exit code.
 */
#ifndef RUNTIME_H
#define RUNTIME_H

#include <pthread.h>
#include <stdint.h>

/* CLOCK_MONOTONIC in ns: the clock of every period, deadline and age */
int64_t server_now_ns(void);

/* One line "pamhild: ..." on stderr when level <= the verbosity (0: errors
 * and warnings, 1: info, 2: debug). Not for the RT loop's periods: it
 * formats and writes, the loop reports through counters instead. */
void server_log(int level, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void server_set_verbosity(int level);

/* priority > 0: SCHED_FIFO for a comms-side thread (the DDS path of a
 * loaded machine); one line if refused, the thread runs on. */
void server_thread_priority(pthread_t t, int priority, const char *name);

#endif /* RUNTIME_H */
