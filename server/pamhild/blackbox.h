/* blackbox.h - pamhild's black box: the last seconds of every recorded
 * channel kept in memory, and on every safety trip a file of the seconds
 * before and after it (docs/observability.md).
 *
 * The publisher thread puts every message in (blackbox_put: a copy into a
 * preallocated ring per channel, no allocation, no lock, no system call) and
 * announces each trip (blackbox_trip). A thread of the black box's own, at
 * normal priority and niced, writes the file: it copies the window's
 * messages out of the rings as they come, so the RT thread and the
 * publisher never wait for a disk. The rings are sized at start from the
 * rate to hold before + after + BLACKBOX_SLACK_S seconds, so that the
 * window of a trip is still there while its file is written; a copy that
 * the publisher overwrote meanwhile is detected and counted as lost.
 *
 * The window is in log time, the server's CLOCK_MONOTONIC (as every
 * message's log time): [trip - before, trip + after]. A file is complete
 * when the clock has passed trip + after and the PlantStates have (in
 * lockstep, when no step comes, 2 s after that), or at shutdown with what
 * the rings hold then.
 */
#ifndef BLACKBOX_H
#define BLACKBOX_H

#include <limits.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "pamhil.h"
#include "pamhil_mcap.h"

#define BLACKBOX_SLACK_S 3.0
#define BLACKBOX_MAX_S 60.0       /* before_s, after_s bound: the rings' memory */
#define BLACKBOX_PENDING 16       /* trips waiting for their files */

struct blackbox_config {
	double before_s, after_s;  /* before_s > 0: on */
	char dir[PATH_MAX];        /* where the files go */
	double rate_hz;            /* periods per second: the ring sizes */
	double status_hz;
	const char *const *metadata; /* the files' Metadata record, kept by the caller */
	int64_t (*now_ns)(void);   /* CLOCK_MONOTONIC (tests: a clock of their own) */
};

struct blackbox;

/* The rings and the writer thread. NULL with msg on failure (memory, the
 * thread, a directory that is not writable). */
struct blackbox *blackbox_create(const struct blackbox_config *c, char *msg, size_t len);
/* The bytes the rings take. */
size_t blackbox_memory_bytes(const struct blackbox *b);
/* The publisher: one message (a pointer to the channel's pamhil type). */
void blackbox_put(struct blackbox *b, enum pamhil_mcap_channel ch, const void *sample,
		  int64_t log_ns, int64_t publish_ns);
/* The publisher: a trip (the SafetyEvent into TRIPPED, already put) at
 * log time log_ns: its file is written. False when BLACKBOX_PENDING trips
 * already wait (logged). */
bool blackbox_trip(struct blackbox *b, const pamhil_SafetyEvent *ev, int64_t log_ns);
/* Files written so far. */
unsigned blackbox_files(const struct blackbox *b);
/* Finish the pending files with what the rings hold, stop the thread, free. */
void blackbox_destroy(struct blackbox *b);

#endif /* BLACKBOX_H */
