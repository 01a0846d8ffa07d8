/* recorder.h - the server's recording (pamhild --record, ServerCommand
 * RECORD_START in [log] record_dir): a CSV of every period's state in the columns of
 * idl/pamhil_recording.h, or, for a path ending in .mcap, an MCAP file of
 * every channel (server/mcap/pamhil_mcap.h; the publisher feeds its
 * channels through rec_tap.h). Written by the publisher thread, never by
 * the RT thread; CSV buffered, flushed on stop and on exit; MCAP flushed
 * chunk by chunk.
 */
#ifndef RECORDER_H
#define RECORDER_H

#include <stdbool.h>
#include <stdio.h>

#include "hil_core.h"
#include "pamhil_mcap.h"

struct recorder {
	FILE *f;                  /* CSV */
	struct pamhil_mcap *mcap; /* or MCAP */
	char path[4096];
	unsigned long long rows;  /* periods recorded */
	bool by_command;          /* opened by RECORD_START (else by --record) */
	char *buf;
	/* MCAP: the Metadata record ({key, value, ..., NULL}, or NULL): set
	 * before recorder_open, kept by the caller */
	const char *const *mcap_metadata;
};

/* the mode of a file RECORD_START creates */
#define RECORDER_FILE_MODE 0640

/* --record: CSV, or MCAP for a path ending in .mcap (any case); an open
 * recording is closed first */
int recorder_open(struct recorder *r, const char *path, char *msg, size_t len);
/* RECORD_START: a new file name (checked by record_name.h) in the
 * directory dirfd (dir: its path, for the messages), created with
 * O_CREAT | O_EXCL | O_NOFOLLOW, mode RECORDER_FILE_MODE: an existing file
 * or symbolic link is neither replaced nor followed. Refused (-1, the reason
 * in msg) while a recording is open. */
int recorder_open_at(struct recorder *r, int dirfd, const char *dir, const char *name, char *msg,
		     size_t len);
/* CSV: the row of this period (nothing for MCAP: its PlantState comes
 * through recorder_put) */
void recorder_write(struct recorder *r, const struct hil_sample *s, double p_atm_Pa);
/* MCAP: one message on a channel (nothing for CSV). A write error closes
 * the recording with one log line. */
void recorder_put(struct recorder *r, enum pamhil_mcap_channel ch, const void *sample,
		  int64_t log_ns, int64_t publish_ns);
/* MCAP: the open chunk's time bound (now: CLOCK_MONOTONIC) */
void recorder_tick(struct recorder *r, int64_t now_ns);
void recorder_close(struct recorder *r);
bool recorder_active(const struct recorder *r);
bool recorder_is_mcap(const struct recorder *r);

#endif /* RECORDER_H */
