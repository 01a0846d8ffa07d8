/* pamhil_mcap.h - a pamhil recording as an MCAP file: one channel per
 * recorded topic (named as the DDS topic), its JSON Schema and JSON
 * messages (idl/pamhil_json.h), zstd chunks (mcap_writer.h). pamhild writes
 * its recordings and black-box files with it, pamctl what it sees on DDS.
 *
 * Times: log_time and publish_time are CLOCK_MONOTONIC nanoseconds of the
 * machine that records (the caller gives them); each message's sequence is
 * its sample's seq modulo 2^32 (PlantState: the period index).
 */
#ifndef PAMHIL_MCAP_H
#define PAMHIL_MCAP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "mcap_writer.h"
#include "pamhil_json.h"

enum pamhil_mcap_channel {
	PAMHIL_MCAP_PLANT_STATE = 0,
	PAMHIL_MCAP_VALVE_COMMAND,
	PAMHIL_MCAP_OPERATOR_INPUT,
	PAMHIL_MCAP_DISTURBANCE,
	PAMHIL_MCAP_SAFETY_EVENT,
	PAMHIL_MCAP_SERVER_STATUS,
	PAMHIL_MCAP_CHANNELS
};

struct pamhil_mcap_options {
	const char *library;       /* Header.library, e.g. "pamhild 0.1.0" */
	/* per channel: what its messages are (channel metadata "source"), or NULL */
	const char *source[PAMHIL_MCAP_CHANNELS];
	/* the Metadata record "pamhil": {key, value, ..., NULL}, or NULL */
	const char *const *metadata;
	struct mcap_writer_options writer; /* chunk bounds, exclusive, file; profile and library are set here */
};

struct pamhil_mcap;

/* Create the file with its schemas, channels and metadata. NULL with msg
 * (path and reason) on failure. */
struct pamhil_mcap *pamhil_mcap_open(const char *path, const struct pamhil_mcap_options *o,
				     char *msg, size_t len);
/* One sample (a pointer to the channel's pamhil type). 0 or -1 (then
 * pamhil_mcap_error() says why and the recording is broken: close it). */
int pamhil_mcap_write(struct pamhil_mcap *r, enum pamhil_mcap_channel ch, const void *sample,
		      int64_t log_time_ns, int64_t publish_time_ns);
/* The time bound of the open chunk (mcap_writer_flush_older). 0 or -1. */
int pamhil_mcap_tick(struct pamhil_mcap *r, int64_t now_ns);
/* Summary and footer, close, free. 0, or -1 with msg. */
int pamhil_mcap_close(struct pamhil_mcap *r, char *msg, size_t len);
/* Close without the summary (after an error), free. */
void pamhil_mcap_abandon(struct pamhil_mcap *r);

uint64_t pamhil_mcap_count(const struct pamhil_mcap *r, enum pamhil_mcap_channel ch);
void pamhil_mcap_stats(const struct pamhil_mcap *r, struct mcap_writer_stats *st);
const char *pamhil_mcap_error(const struct pamhil_mcap *r);
const struct pamhil_type *pamhil_mcap_type(enum pamhil_mcap_channel ch);
/* Whether path names an MCAP file (ends in ".mcap", any case). */
bool pamhil_mcap_is_mcap_path(const char *path);

#endif /* PAMHIL_MCAP_H */
