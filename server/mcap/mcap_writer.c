/* mcap_writer.c - the MCAP writer (see mcap_writer.h). Record layouts are
 * those of the specification's tables; every integer little-endian. The
 * summary records are kept serialized as they are made (a Schema and a
 * Channel when added, a ChunkIndex per chunk) and written out on close.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#include "mcap_crc32.h"
#include "mcap_writer.h"

enum {
	OP_HEADER = 0x01,
	OP_FOOTER = 0x02,
	OP_SCHEMA = 0x03,
	OP_CHANNEL = 0x04,
	OP_MESSAGE = 0x05,
	OP_CHUNK = 0x06,
	OP_MESSAGE_INDEX = 0x07,
	OP_CHUNK_INDEX = 0x08,
	OP_STATISTICS = 0x0B,
	OP_METADATA = 0x0C,
	OP_METADATA_INDEX = 0x0D,
	OP_SUMMARY_OFFSET = 0x0E,
	OP_DATA_END = 0x0F,
};

static const unsigned char magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/* a growing byte buffer; ok false once an allocation failed */
struct buf {
	unsigned char *p;
	size_t n, cap;
	bool ok;
};

static bool buf_reserve(struct buf *b, size_t more)
{
	if (!b->ok)
		return false;
	if (b->n + more <= b->cap)
		return true;
	size_t cap = b->cap ? b->cap : 256;
	while (cap < b->n + more)
		cap *= 2;
	unsigned char *p = realloc(b->p, cap);
	if (p == NULL) {
		b->ok = false;
		return false;
	}
	b->p = p;
	b->cap = cap;
	return true;
}

static void put_bytes(struct buf *b, const void *data, size_t n)
{
	if (n > 0 && buf_reserve(b, n)) {
		memcpy(b->p + b->n, data, n);
		b->n += n;
	}
}

static void put_le(struct buf *b, uint64_t v, int bytes)
{
	unsigned char x[8];
	for (int i = 0; i < bytes; i++)
		x[i] = (unsigned char)(v >> (8 * i));
	put_bytes(b, x, (size_t)bytes);
}

static void put_u8(struct buf *b, uint8_t v) { put_le(b, v, 1); }
static void put_u16(struct buf *b, uint16_t v) { put_le(b, v, 2); }
static void put_u32(struct buf *b, uint32_t v) { put_le(b, v, 4); }
static void put_u64(struct buf *b, uint64_t v) { put_le(b, v, 8); }

static void put_str(struct buf *b, const char *s)
{
	size_t n = s ? strlen(s) : 0;
	put_u32(b, (uint32_t)n);
	put_bytes(b, s, n);
}

/* Map<string, string> of {key, value, ..., NULL} */
static void put_str_map(struct buf *b, const char *const *kv)
{
	size_t bytes = 0;
	for (size_t i = 0; kv != NULL && kv[i] != NULL && kv[i + 1] != NULL; i += 2)
		bytes += 8 + strlen(kv[i]) + strlen(kv[i + 1]);
	put_u32(b, (uint32_t)bytes);
	for (size_t i = 0; kv != NULL && kv[i] != NULL && kv[i + 1] != NULL; i += 2) {
		put_str(b, kv[i]);
		put_str(b, kv[i + 1]);
	}
}

/* Begin a record: opcode and a length to patch (record_end). */
static size_t record_begin(struct buf *b, uint8_t op)
{
	put_u8(b, op);
	size_t at = b->n;
	put_u64(b, 0);
	return at;
}

static void record_end(struct buf *b, size_t at)
{
	if (!b->ok)
		return;
	uint64_t len = b->n - at - 8;
	for (int i = 0; i < 8; i++)
		b->p[at + i] = (unsigned char)(len >> (8 * i));
}

struct chan {
	bool used;
	uint64_t count;
	struct buf index; /* this chunk's (log_time, offset) pairs, serialized */
};

struct mcap_writer {
	FILE *f;
	char err[256];
	bool failed;
	uint64_t offset;     /* bytes written to the file */
	uint32_t data_crc;   /* of every byte up to the DataEnd */
	size_t chunk_bytes;
	uint64_t chunk_ns;
	int level;
	bool uncompressed;

	struct buf chunk;    /* the open chunk's records */
	uint64_t chunk_start, chunk_end; /* log-time range of its messages */
	uint64_t chunk_messages;
	struct buf packed;   /* its compressed records */
	ZSTD_CCtx *zstd;
	struct buf scratch;  /* a record being composed */

	uint16_t n_schemas, n_channels;
	struct chan chans[MCAP_MAX_CHANNELS + 1];
	struct buf schemas, channels, chunk_indexes, metadata_indexes; /* summary records */
	uint32_t n_metadata;

	struct mcap_writer_stats st;
	uint64_t start_time, end_time; /* over all messages */
};

static int fail(struct mcap_writer *w, const char *what)
{
	if (!w->failed) {
		snprintf(w->err, sizeof w->err, "%s: %s", what, errno ? strerror(errno) : "failed");
		w->failed = true;
	}
	return -1;
}

static int out(struct mcap_writer *w, const void *p, size_t n)
{
	if (w->failed)
		return -1;
	if (n > 0 && fwrite(p, 1, n, w->f) != n)
		return fail(w, "write");
	w->data_crc = mcap_crc32(w->data_crc, p, n);
	w->offset += n;
	w->st.bytes = w->offset;
	return 0;
}

static int out_buf(struct mcap_writer *w, struct buf *b)
{
	if (!b->ok) {
		errno = ENOMEM;
		return fail(w, "out of memory");
	}
	return out(w, b->p, b->n);
}

static bool reserve_all(struct mcap_writer *w, size_t chunk_cap)
{
	w->chunk.ok = w->packed.ok = w->scratch.ok = true;
	w->schemas.ok = w->channels.ok = w->chunk_indexes.ok = w->metadata_indexes.ok = true;
	for (int i = 0; i <= MCAP_MAX_CHANNELS; i++)
		w->chans[i].index.ok = true;
	return buf_reserve(&w->chunk, chunk_cap) &&
	       buf_reserve(&w->packed, ZSTD_compressBound(chunk_cap)) && buf_reserve(&w->scratch, 4096);
}

static void free_all(struct mcap_writer *w)
{
	free(w->chunk.p);
	free(w->packed.p);
	free(w->scratch.p);
	free(w->schemas.p);
	free(w->channels.p);
	free(w->chunk_indexes.p);
	free(w->metadata_indexes.p);
	for (int i = 0; i <= MCAP_MAX_CHANNELS; i++)
		free(w->chans[i].index.p);
	ZSTD_freeCCtx(w->zstd);
	free(w);
}

struct mcap_writer *mcap_writer_open(const char *path, const struct mcap_writer_options *opt,
				     char *msg, size_t len)
{
	struct mcap_writer *w = calloc(1, sizeof *w);
	if (w == NULL) {
		snprintf(msg, len, "%s: out of memory", path);
		if (opt->file != NULL)
			fclose(opt->file);
		return NULL;
	}
	w->chunk_bytes = opt->chunk_bytes ? opt->chunk_bytes : MCAP_CHUNK_BYTES_DEFAULT;
	w->chunk_ns = opt->chunk_ns ? opt->chunk_ns : MCAP_CHUNK_NS_DEFAULT;
	w->level = opt->zstd_level ? opt->zstd_level : 1;
	w->uncompressed = opt->uncompressed;
	w->zstd = ZSTD_createCCtx();
	if (w->zstd == NULL || !reserve_all(w, w->chunk_bytes + 65536)) {
		snprintf(msg, len, "%s: out of memory", path);
		if (opt->file != NULL)
			fclose(opt->file);
		free_all(w);
		return NULL;
	}
	w->f = opt->file != NULL ? opt->file : fopen(path, opt->exclusive ? "wbx" : "wb");
	if (w->f == NULL) {
		snprintf(msg, len, "%s: %s", path, strerror(errno));
		free_all(w);
		return NULL;
	}
	struct buf *b = &w->scratch;
	b->n = 0;
	put_bytes(b, magic, sizeof magic);
	size_t at = record_begin(b, OP_HEADER);
	put_str(b, opt->profile ? opt->profile : "");
	put_str(b, opt->library ? opt->library : "libpammcap");
	record_end(b, at);
	if (out_buf(w, b) != 0) {
		snprintf(msg, len, "%s: %s", path, w->err);
		fclose(w->f);
		free_all(w);
		return NULL;
	}
	return w;
}

/* a record composed in scratch: to the file, and a copy into a summary group */
static int emit_scratch(struct mcap_writer *w, struct buf *summary)
{
	if (out_buf(w, &w->scratch) != 0)
		return -1;
	if (summary != NULL) {
		put_bytes(summary, w->scratch.p, w->scratch.n);
		if (!summary->ok) {
			errno = ENOMEM;
			return fail(w, "out of memory");
		}
	}
	return 0;
}

int mcap_writer_schema(struct mcap_writer *w, const char *name, const char *encoding,
		       const void *data, size_t size)
{
	if (w->failed)
		return -1;
	if (w->n_schemas >= MCAP_MAX_SCHEMAS) {
		errno = ENOSPC;
		return fail(w, "too many schemas");
	}
	uint16_t id = (uint16_t)(w->n_schemas + 1);
	struct buf *b = &w->scratch;
	b->n = 0;
	size_t at = record_begin(b, OP_SCHEMA);
	put_u16(b, id);
	put_str(b, name);
	put_str(b, encoding);
	put_u32(b, (uint32_t)size);
	put_bytes(b, data, size);
	record_end(b, at);
	if (emit_scratch(w, &w->schemas) != 0)
		return -1;
	w->n_schemas = id;
	return id;
}

int mcap_writer_channel(struct mcap_writer *w, uint16_t schema_id, const char *topic,
			const char *message_encoding, const char *const *metadata)
{
	if (w->failed)
		return -1;
	if (w->n_channels >= MCAP_MAX_CHANNELS || schema_id > w->n_schemas) {
		errno = EINVAL;
		return fail(w, w->n_channels >= MCAP_MAX_CHANNELS ? "too many channels" : "no such schema");
	}
	uint16_t id = (uint16_t)(w->n_channels + 1);
	struct buf *b = &w->scratch;
	b->n = 0;
	size_t at = record_begin(b, OP_CHANNEL);
	put_u16(b, id);
	put_u16(b, schema_id);
	put_str(b, topic);
	put_str(b, message_encoding);
	put_str_map(b, metadata);
	record_end(b, at);
	if (emit_scratch(w, &w->channels) != 0)
		return -1;
	w->n_channels = id;
	w->chans[id].used = true;
	return id;
}

int mcap_writer_metadata(struct mcap_writer *w, const char *name, const char *const *pairs)
{
	if (w->failed)
		return -1;
	uint64_t offset = w->offset;
	struct buf *b = &w->scratch;
	b->n = 0;
	size_t at = record_begin(b, OP_METADATA);
	put_str(b, name);
	put_str_map(b, pairs);
	record_end(b, at);
	uint64_t length = b->n;
	if (emit_scratch(w, NULL) != 0)
		return -1;
	struct buf *s = &w->metadata_indexes;
	at = record_begin(s, OP_METADATA_INDEX);
	put_u64(s, offset);
	put_u64(s, length);
	put_str(s, name);
	record_end(s, at);
	w->n_metadata++;
	return 0;
}

/* The open chunk's records compressed (or not): *records, *size, the name. */
static int pack_chunk(struct mcap_writer *w, const void **records, size_t *size, const char **compression)
{
	struct buf *c = &w->chunk;
	*records = c->p;
	*size = c->n;
	*compression = "";
	if (w->uncompressed)
		return 0;
	size_t z = ZSTD_compressCCtx(w->zstd, w->packed.p, w->packed.cap, c->p, c->n, w->level);
	if (ZSTD_isError(z)) {
		errno = EIO;
		return fail(w, ZSTD_getErrorName(z));
	}
	*records = w->packed.p;
	*size = z;
	*compression = "zstd";
	return 0;
}

/* A MessageIndex per channel with messages in the chunk; their offsets
 * into mi_offset (0: none), their count. */
static int write_message_indexes(struct mcap_writer *w, uint64_t *mi_offset, unsigned *n_mi)
{
	struct buf *b = &w->scratch;
	*n_mi = 0;
	for (uint16_t id = 1; id <= w->n_channels; id++) {
		struct buf *ix = &w->chans[id].index;
		mi_offset[id] = 0;
		if (ix->n == 0)
			continue;
		mi_offset[id] = w->offset;
		(*n_mi)++;
		b->n = 0;
		put_u8(b, OP_MESSAGE_INDEX);
		put_u64(b, 2 + 4 + ix->n);
		put_u16(b, id);
		put_u32(b, (uint32_t)ix->n);
		if (out_buf(w, b) != 0 || out_buf(w, ix) != 0)
			return -1;
		ix->n = 0;
	}
	return 0;
}

struct chunk_place {
	uint64_t offset, length;         /* of the Chunk record */
	uint64_t mi_start, mi_length;    /* of its message indexes */
	const uint64_t *mi_offset;       /* by channel, 0: none */
	unsigned n_mi;
	const char *compression;
	uint64_t compressed, uncompressed;
};

static int add_chunk_index(struct mcap_writer *w, const struct chunk_place *k)
{
	struct buf *s = &w->chunk_indexes;
	size_t at = record_begin(s, OP_CHUNK_INDEX);
	put_u64(s, w->chunk_start);
	put_u64(s, w->chunk_end);
	put_u64(s, k->offset);
	put_u64(s, k->length);
	put_u32(s, k->n_mi * 10u);
	for (uint16_t id = 1; id <= w->n_channels; id++) {
		if (k->mi_offset[id] == 0)
			continue;
		put_u16(s, id);
		put_u64(s, k->mi_offset[id]);
	}
	put_u64(s, k->mi_length);
	put_str(s, k->compression);
	put_u64(s, k->compressed);
	put_u64(s, k->uncompressed);
	record_end(s, at);
	if (!s->ok) {
		errno = ENOMEM;
		return fail(w, "out of memory");
	}
	return 0;
}

/* The open chunk into the file: the Chunk record, a MessageIndex per
 * channel that has messages in it, its ChunkIndex into the summary. */
static int write_chunk(struct mcap_writer *w)
{
	struct buf *c = &w->chunk;
	if (c->n == 0 || w->failed)
		return w->failed ? -1 : 0;
	uint32_t crc = mcap_crc32(0, c->p, c->n);
	const void *records;
	size_t size;
	const char *compression;
	if (pack_chunk(w, &records, &size, &compression) != 0)
		return -1;
	uint64_t mi_offset[MCAP_MAX_CHANNELS + 1];
	struct chunk_place k = {.offset = w->offset, .mi_offset = mi_offset, .compression = compression,
				.compressed = size, .uncompressed = c->n};
	struct buf *b = &w->scratch;
	b->n = 0;
	put_u8(b, OP_CHUNK);
	put_u64(b, 8 + 8 + 8 + 4 + 4 + strlen(compression) + 8 + size);
	put_u64(b, w->chunk_start);
	put_u64(b, w->chunk_end);
	put_u64(b, c->n);
	put_u32(b, crc);
	put_str(b, compression);
	put_u64(b, size);
	if (out_buf(w, b) != 0 || out(w, records, size) != 0)
		return -1;
	k.length = w->offset - k.offset;
	k.mi_start = w->offset;
	if (write_message_indexes(w, mi_offset, &k.n_mi) != 0)
		return -1;
	k.mi_length = w->offset - k.mi_start;
	if (add_chunk_index(w, &k) != 0)
		return -1;
	w->st.chunks++;
	w->st.uncompressed_bytes += c->n;
	w->st.compressed_bytes += size;
	c->n = 0;
	w->chunk_messages = 0;
	if (fflush(w->f) != 0)
		return fail(w, "write");
	return 0;
}

int mcap_writer_message(struct mcap_writer *w, uint16_t channel_id, uint32_t sequence,
			uint64_t log_time_ns, uint64_t publish_time_ns, const void *data, size_t size)
{
	if (w->failed)
		return -1;
	if (channel_id == 0 || channel_id > w->n_channels) {
		errno = EINVAL;
		return fail(w, "message on a channel not added");
	}
	size_t rec = 1 + 8 + 2 + 4 + 8 + 8 + size;
	if (w->chunk.n > 0 && w->chunk.n + rec > w->chunk_bytes && write_chunk(w) != 0)
		return -1;
	if (!buf_reserve(&w->chunk, rec) ||
	    (!w->uncompressed && !buf_reserve(&w->packed, ZSTD_compressBound(w->chunk.cap) - w->packed.n))) {
		errno = ENOMEM;
		return fail(w, "out of memory");
	}
	uint64_t at = w->chunk.n;
	struct buf *c = &w->chunk;
	put_u8(c, OP_MESSAGE);
	put_u64(c, rec - 9);
	put_u16(c, channel_id);
	put_u32(c, sequence);
	put_u64(c, log_time_ns);
	put_u64(c, publish_time_ns);
	put_bytes(c, data, size);

	struct chan *ch = &w->chans[channel_id];
	put_u64(&ch->index, log_time_ns);
	put_u64(&ch->index, at);
	if (!ch->index.ok) {
		errno = ENOMEM;
		return fail(w, "out of memory");
	}
	ch->count++;
	if (w->chunk_messages == 0 || log_time_ns < w->chunk_start)
		w->chunk_start = log_time_ns;
	if (w->chunk_messages == 0 || log_time_ns > w->chunk_end)
		w->chunk_end = log_time_ns;
	if (w->st.messages == 0 || log_time_ns < w->start_time)
		w->start_time = log_time_ns;
	if (w->st.messages == 0 || log_time_ns > w->end_time)
		w->end_time = log_time_ns;
	w->chunk_messages++;
	w->st.messages++;
	if (c->n >= w->chunk_bytes || w->chunk_end - w->chunk_start >= w->chunk_ns)
		return write_chunk(w);
	return 0;
}

int mcap_writer_flush_older(struct mcap_writer *w, uint64_t now_ns)
{
	if (w->failed)
		return -1;
	if (w->chunk_messages > 0 && now_ns >= w->chunk_start && now_ns - w->chunk_start >= w->chunk_ns)
		return write_chunk(w);
	return 0;
}

int mcap_writer_flush(struct mcap_writer *w)
{
	if (write_chunk(w) != 0)
		return -1;
	if (fflush(w->f) != 0)
		return fail(w, "write");
	return 0;
}

static void put_statistics(struct mcap_writer *w, struct buf *s)
{
	size_t at = record_begin(s, OP_STATISTICS);
	put_u64(s, w->st.messages);
	put_u16(s, w->n_schemas);
	put_u32(s, w->n_channels);
	put_u32(s, 0); /* attachments */
	put_u32(s, w->n_metadata);
	put_u32(s, (uint32_t)w->st.chunks);
	put_u64(s, w->st.messages ? w->start_time : 0);
	put_u64(s, w->st.messages ? w->end_time : 0);
	put_u32(s, w->n_channels * 10u);
	for (uint16_t id = 1; id <= w->n_channels; id++) {
		put_u16(s, id);
		put_u64(s, w->chans[id].count);
	}
	record_end(s, at);
}

/* The summary section (the groups in the order of the spec's example) and
 * its summary offsets, into sum; summary_start is its file offset. */
static void compose_summary(struct mcap_writer *w, struct buf *sum, uint64_t summary_start,
			    uint64_t *offsets_start)
{
	struct {
		uint8_t op;
		uint64_t start, length;
	} groups[5];
	int n = 0;
	struct buf *parts[4] = {&w->schemas, &w->channels, &w->chunk_indexes, &w->metadata_indexes};
	const uint8_t ops[4] = {OP_SCHEMA, OP_CHANNEL, OP_CHUNK_INDEX, OP_METADATA_INDEX};
	for (int i = 0; i < 4; i++) {
		if (parts[i]->n == 0)
			continue;
		groups[n].op = ops[i];
		groups[n].start = summary_start + sum->n;
		put_bytes(sum, parts[i]->p, parts[i]->n);
		groups[n].length = parts[i]->n;
		n++;
	}
	groups[n].op = OP_STATISTICS;
	groups[n].start = summary_start + sum->n;
	put_statistics(w, sum);
	groups[n].length = summary_start + sum->n - groups[n].start;
	n++;
	*offsets_start = summary_start + sum->n;
	for (int i = 0; i < n; i++) {
		size_t at = record_begin(sum, OP_SUMMARY_OFFSET);
		put_u8(sum, groups[i].op);
		put_u64(sum, groups[i].start);
		put_u64(sum, groups[i].length);
		record_end(sum, at);
	}
}

static int write_tail(struct mcap_writer *w)
{
	if (write_chunk(w) != 0)
		return -1;
	struct buf *b = &w->scratch;
	b->n = 0;
	put_u8(b, OP_DATA_END);
	put_u64(b, 4);
	put_u32(b, w->data_crc);
	if (out_buf(w, b) != 0)
		return -1;
	uint64_t summary_start = w->offset, offsets_start;
	struct buf sum = {.ok = true};
	compose_summary(w, &sum, summary_start, &offsets_start);
	put_u8(&sum, OP_FOOTER);
	put_u64(&sum, 8 + 8 + 4);
	put_u64(&sum, summary_start);
	put_u64(&sum, offsets_start);
	if (!sum.ok) {
		free(sum.p);
		errno = ENOMEM;
		return fail(w, "out of memory");
	}
	put_u32(&sum, mcap_crc32(0, sum.p, sum.n));
	put_bytes(&sum, magic, sizeof magic);
	int rc = out_buf(w, &sum);
	free(sum.p);
	return rc;
}

int mcap_writer_close(struct mcap_writer *w, char *msg, size_t len)
{
	int rc = write_tail(w);
	if (fclose(w->f) != 0 && rc == 0)
		rc = fail(w, "close");
	if (rc != 0)
		snprintf(msg, len, "%s", w->err);
	free_all(w);
	return rc;
}

void mcap_writer_abandon(struct mcap_writer *w)
{
	fclose(w->f);
	free_all(w);
}

void mcap_writer_get_stats(const struct mcap_writer *w, struct mcap_writer_stats *st)
{
	*st = w->st;
}

const char *mcap_writer_error(const struct mcap_writer *w)
{
	return w->failed ? w->err : "";
}
