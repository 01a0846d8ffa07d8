/* lifecycle.h - how pamhild starts and stops: the stop signals, taken by
 * one thread of their own; the start-up's phases, each of which a stop
 * ends; the wait of a running server for its stop.
 *
 * SIGINT and SIGTERM are blocked in every thread from main's first line on
 * (lifecycle_stop_signals), so that none is lost or kills a half-started
 * server. The first asks for a stop; a second one, or a stop still not done
 * after its grace (3 s in start-up, 10 s running), ends the process at once
 * with one line and exit 1.
 */
#ifndef LIFECYCLE_H
#define LIFECYCLE_H

#include <signal.h>
#include <stdbool.h>

#include "server.h"

/* the signals that ask for a stop */
void lifecycle_stop_signals(sigset_t *set);
const char *lifecycle_signal_name(int sig);
/* the thread that takes them; 0 or -1 (errno) */
int lifecycle_start_signal_thread(struct server *s);
/* A start-up phase begins (named in the stop guard's line), unless a stop
 * was asked for: then one line and false. */
bool lifecycle_enter_phase(struct server *s, const char *name);
/* until a stop signal, the end of the RT thread (--duration), a failed
 * thread, or (lockstep) the end of --duration in wall time */
void lifecycle_wait_for_stop(struct server *s);

#endif /* LIFECYCLE_H */
