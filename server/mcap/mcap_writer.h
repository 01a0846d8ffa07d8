/* mcap_writer.h - a writer of MCAP files (the format of mcap.dev/spec,
 * major version 0): the magic, a Header, Schema and Channel records in the
 * data section, Message records inside zstd-compressed Chunks each followed
 * by its MessageIndex records, and on close a DataEnd, the summary (Schema,
 * Channel, ChunkIndex, MetadataIndex and Statistics records, grouped),
 * SummaryOffset records and the Footer with the summary's CRC, so that an
 * indexed reader seeks by time and topic.
 *
 * A chunk is written and flushed to the file (fflush: the kernel has it)
 * when it holds chunk_bytes of records or its messages span chunk_ns of log
 * time, or when mcap_writer_flush_older() finds it older than that: a writer
 * killed at any moment leaves a file that a streaming reader reads up to its
 * last complete chunk. No fsync: a SIGKILL loses nothing the kernel has, a
 * power loss is not this layer's to handle.
 *
 * Pure file writing: no threads, no clock, no printing. One writer is used by
 * one thread. Memory is allocated at open (the chunk buffers) and grows only
 * with the summary (one ChunkIndex per chunk) and for a message larger than
 * a chunk. Errors: -1, and mcap_writer_error() says why (the first one);
 * after an error every call fails and close reports it.
 */
#ifndef MCAP_WRITER_H
#define MCAP_WRITER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define MCAP_CHUNK_BYTES_DEFAULT (1024 * 1024)
#define MCAP_CHUNK_NS_DEFAULT 1000000000ull
#define MCAP_MAX_SCHEMAS 64
#define MCAP_MAX_CHANNELS 64

struct mcap_writer_options {
	const char *profile;  /* Header.profile (NULL: "") */
	const char *library;  /* Header.library (NULL: "libpammcap") */
	size_t chunk_bytes;   /* close a chunk at this much uncompressed data (0: default) */
	uint64_t chunk_ns;    /* ... or when its messages span this much log time (0: default) */
	int zstd_level;       /* 0: 1 (fast; JSON compresses well at any level) */
	bool uncompressed;    /* chunks without compression (compression "") */
	bool exclusive;       /* fail if the file exists (O_EXCL) */
	/* an open stream to write instead of opening path (then only named in
	 * messages); the writer owns it from the open on, also if the open fails */
	FILE *file;
};

struct mcap_writer_stats {
	uint64_t messages;
	uint64_t chunks;
	uint64_t bytes;              /* written to the file so far */
	uint64_t uncompressed_bytes; /* records in the chunks written, before compression */
	uint64_t compressed_bytes;   /* the same after compression */
};

struct mcap_writer;

/* Create (truncate) path and write the magic and the Header. NULL with
 * msg on failure (the path and the system's reason). */
struct mcap_writer *mcap_writer_open(const char *path, const struct mcap_writer_options *opt,
				     char *msg, size_t len);
/* A Schema: its id (1, 2, ...), or -1. */
int mcap_writer_schema(struct mcap_writer *w, const char *name, const char *encoding,
		       const void *data, size_t size);
/* A Channel on a schema (0: none) with metadata pairs {key, value, key,
 * value, ..., NULL} (NULL: none): its id (1, 2, ...), or -1. */
int mcap_writer_channel(struct mcap_writer *w, uint16_t schema_id, const char *topic,
			const char *message_encoding, const char *const *metadata);
/* A Metadata record {key, value, ..., NULL} outside the chunks, indexed in
 * the summary. 0 or -1. */
int mcap_writer_metadata(struct mcap_writer *w, const char *name, const char *const *pairs);
/* A Message on a channel into the open chunk (closing it when full). 0 or -1. */
int mcap_writer_message(struct mcap_writer *w, uint16_t channel_id, uint32_t sequence,
			uint64_t log_time_ns, uint64_t publish_time_ns, const void *data, size_t size);
/* Close the open chunk if its earliest message is chunk_ns older than
 * now_ns (the log-time clock): bounds what a killed writer loses when
 * messages stop coming. 0 or -1. */
int mcap_writer_flush_older(struct mcap_writer *w, uint64_t now_ns);
/* Close the open chunk (if any) and flush the file. 0 or -1. */
int mcap_writer_flush(struct mcap_writer *w);
/* The last chunk, DataEnd, the summary, the Footer and the closing magic;
 * closes the file and frees w (always). 0, or -1 with msg. */
int mcap_writer_close(struct mcap_writer *w, char *msg, size_t len);
/* Free w and close the file as it is (no summary): an error path. */
void mcap_writer_abandon(struct mcap_writer *w);

void mcap_writer_get_stats(const struct mcap_writer *w, struct mcap_writer_stats *st);
const char *mcap_writer_error(const struct mcap_writer *w);

#endif /* MCAP_WRITER_H */
