/* test_mcap_writer.c - libpammcap's records, read back by a parser written
 * here from the specification's tables (not from the writer's code): the
 * magic at both ends, every record's length, the chunks' sizes and CRCs
 * (zstd and uncompressed), each MessageIndex entry pointing at its message,
 * the ChunkIndex, Statistics, SummaryOffset and Footer records and the
 * data-section and summary CRCs; a file flushed but not closed (as a killed
 * writer leaves it) is a sequence of complete records; the time bound
 * closes a chunk. The npm reader @mcap/core reads pamhild's files in
 * tests/integration/test_mcap_record.py.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zstd.h>

#include <cmocka.h>

#include "mcap_crc32.h"
#include "mcap_writer.h"

static const unsigned char MAGIC[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

struct file {
	unsigned char *p;
	size_t n;
};

/* a file of this test's own in the temporary directory */
static const char *tmp_path(const char *name)
{
	static char path[4][512];
	static int k;
	char *p = path[k++ % 4];
	snprintf(p, 512, "%s/pamhil-%d-%s", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", (int)getpid(),
		 name);
	return p;
}

static struct file slurp(const char *path)
{
	struct file f = {0};
	FILE *in = fopen(path, "rb");
	assert_non_null(in);
	fseek(in, 0, SEEK_END);
	f.n = (size_t)ftell(in);
	fseek(in, 0, SEEK_SET);
	f.p = malloc(f.n + 1);
	assert_int_equal(fread(f.p, 1, f.n, in), f.n);
	fclose(in);
	return f;
}

static uint64_t le(const unsigned char *p, int bytes)
{
	uint64_t v = 0;
	for (int i = bytes - 1; i >= 0; i--)
		v = v << 8 | p[i];
	return v;
}

/* a cursor over a record's content */
struct rd {
	const unsigned char *p;
	size_t n, at;
};

static uint64_t rd_le(struct rd *r, int bytes)
{
	assert_true(r->at + (size_t)bytes <= r->n);
	uint64_t v = le(r->p + r->at, bytes);
	r->at += (size_t)bytes;
	return v;
}

static void rd_str(struct rd *r, char *out, size_t cap)
{
	uint32_t n = (uint32_t)rd_le(r, 4);
	assert_true(r->at + n <= r->n);
	assert_true(n < cap);
	memcpy(out, r->p + r->at, n);
	out[n] = '\0';
	r->at += n;
}

#define N_MESSAGES 2000
#define N_CHANNELS 2

/* what was written: message i on channel 1 + i % 2, seq i, log 1000 + 10 i, publish log + 1 */
static void message_text(int i, char *buf, size_t cap)
{
	snprintf(buf, cap, "{\"i\":%d,\"pad\":\"%.*s\"}", i, i % 50, "..................................................");
}

static void write_test_file(const char *path, bool uncompressed, size_t chunk_bytes, bool close)
{
	char msg[256];
	struct mcap_writer_options o = {.library = "test", .chunk_bytes = chunk_bytes,
					.chunk_ns = 1000000000ull, .uncompressed = uncompressed};
	struct mcap_writer *w = mcap_writer_open(path, &o, msg, sizeof msg);
	assert_non_null(w);
	assert_int_equal(mcap_writer_schema(w, "s", "jsonschema", "{}", 2), 1);
	const char *meta[] = {"source", "test", NULL};
	assert_int_equal(mcap_writer_channel(w, 1, "topic_a", "json", meta), 1);
	assert_int_equal(mcap_writer_channel(w, 1, "topic_b", "json", NULL), 2);
	const char *md[] = {"rate_hz", "1000", "mode", "sim", NULL};
	assert_int_equal(mcap_writer_metadata(w, "pamhil", md), 0);
	char text[128];
	for (int i = 0; i < N_MESSAGES; i++) {
		message_text(i, text, sizeof text);
		uint64_t log = 1000 + 10 * (uint64_t)i;
		assert_int_equal(mcap_writer_message(w, (uint16_t)(1 + i % N_CHANNELS), (uint32_t)i, log,
						     log + 1, text, strlen(text)),
				 0);
	}
	if (close) {
		assert_int_equal(mcap_writer_close(w, msg, sizeof msg), 0);
	} else {
		assert_int_equal(mcap_writer_flush(w), 0);
		mcap_writer_abandon(w);
	}
}

struct seen {
	int messages[N_CHANNELS + 1];
	int chunks, message_indexes;
	uint64_t chunk_offsets[64], chunk_lengths[64];
	int next_i;
};

/* the records of one chunk's content: only Messages here, in the order written */
static void check_chunk_records(const unsigned char *p, size_t n, struct seen *s)
{
	size_t at = 0;
	char text[128];
	while (at < n) {
		assert_true(at + 9 <= n);
		uint8_t op = p[at];
		uint64_t len = le(p + at + 1, 8);
		assert_true(at + 9 + len <= n);
		assert_int_equal(op, 0x05);
		struct rd r = {p + at + 9, len, 0};
		uint16_t ch = (uint16_t)rd_le(&r, 2);
		uint32_t seq = (uint32_t)rd_le(&r, 4);
		uint64_t log = rd_le(&r, 8), pub = rd_le(&r, 8);
		int i = s->next_i++;
		message_text(i, text, sizeof text);
		assert_int_equal(ch, 1 + i % N_CHANNELS);
		assert_int_equal(seq, (uint32_t)i);
		assert_int_equal(log, 1000 + 10 * (uint64_t)i);
		assert_int_equal(pub, log + 1);
		assert_int_equal(len - r.at, strlen(text));
		assert_memory_equal(p + at + 9 + r.at, text, strlen(text));
		s->messages[ch]++;
		at += 9 + len;
	}
}

/* A Chunk record's content: sizes, CRC, decompression; returns the records. */
static unsigned char *open_chunk(const unsigned char *p, uint64_t len, size_t *out_n,
				 uint64_t *start, uint64_t *end, char *compression)
{
	struct rd r = {p, len, 0};
	*start = rd_le(&r, 8);
	*end = rd_le(&r, 8);
	uint64_t usize = rd_le(&r, 8);
	uint32_t crc = (uint32_t)rd_le(&r, 4);
	rd_str(&r, compression, 16);
	uint64_t csize = rd_le(&r, 8);
	assert_int_equal(r.at + csize, len);
	unsigned char *u = malloc(usize + 1);
	if (strcmp(compression, "zstd") == 0) {
		size_t got = ZSTD_decompress(u, usize, p + r.at, csize);
		assert_false(ZSTD_isError(got));
		assert_int_equal(got, usize);
	} else {
		assert_string_equal(compression, "");
		assert_int_equal(csize, usize);
		memcpy(u, p + r.at, usize);
	}
	assert_int_equal(mcap_crc32(0, u, usize), crc);
	*out_n = usize;
	return u;
}

/* the MessageIndex records after a chunk point at its messages */
static size_t check_message_indexes(const struct file *f, size_t at, const unsigned char *u,
				    size_t un, struct seen *s)
{
	while (at + 9 <= f->n && f->p[at] == 0x07) {
		uint64_t len = le(f->p + at + 1, 8);
		struct rd r = {f->p + at + 9, len, 0};
		uint16_t ch = (uint16_t)rd_le(&r, 2);
		uint32_t bytes = (uint32_t)rd_le(&r, 4);
		assert_int_equal(bytes % 16, 0);
		assert_int_equal(r.at + bytes, len);
		for (uint32_t k = 0; k < bytes / 16; k++) {
			uint64_t log = rd_le(&r, 8), off = rd_le(&r, 8);
			assert_true(off + 9 + 22 <= un);
			assert_int_equal(u[off], 0x05);
			assert_int_equal(le(u + off + 9, 2), ch);
			assert_int_equal(le(u + off + 9 + 6, 8), log);
		}
		s->message_indexes++;
		at += 9 + len;
	}
	return at;
}

/* The data section from after the magic: returns the DataEnd's offset (or
 * the file's end when there is none: a flushed, unclosed file). */
static size_t walk_data(const struct file *f, struct seen *s, bool closed)
{
	size_t at = 8;
	char text[64];
	assert_int_equal(f->p[at], 0x01); /* Header */
	struct rd h = {f->p + at + 9, le(f->p + at + 1, 8), 0};
	rd_str(&h, text, sizeof text);
	assert_string_equal(text, "");
	rd_str(&h, text, sizeof text);
	assert_string_equal(text, "test");
	assert_int_equal(h.at, h.n);
	at += 9 + h.n;
	while (at < f->n) {
		assert_true(at + 9 <= f->n);
		uint8_t op = f->p[at];
		uint64_t len = le(f->p + at + 1, 8);
		assert_true(at + 9 + len <= f->n);
		if (op == 0x0F) {
			assert_true(closed);
			assert_int_equal(len, 4);
			assert_int_equal(le(f->p + at + 9, 4), mcap_crc32(0, f->p, at));
			return at;
		}
		if (op == 0x06) {
			size_t un;
			uint64_t start, end;
			char comp[16];
			unsigned char *u = open_chunk(f->p + at + 9, len, &un, &start, &end, comp);
			int first = s->next_i;
			check_chunk_records(u, un, s);
			assert_int_equal(start, 1000 + 10 * (uint64_t)first);
			assert_int_equal(end, 1000 + 10 * (uint64_t)(s->next_i - 1));
			s->chunk_offsets[s->chunks] = at;
			s->chunk_lengths[s->chunks] = 9 + len;
			s->chunks++;
			at = check_message_indexes(f, at + 9 + len, u, un, s);
			free(u);
			continue;
		}
		assert_true(op == 0x03 || op == 0x04 || op == 0x0C);
		at += 9 + len;
	}
	assert_false(closed);
	return at;
}

static void check_chunk_index(const struct file *f, struct rd *r, struct seen *s, int k)
{
	r->at += 16; /* start, end: checked on the chunk */
	uint64_t off = rd_le(r, 8), len = rd_le(r, 8);
	assert_int_equal(off, s->chunk_offsets[k]);
	assert_int_equal(len, s->chunk_lengths[k]);
	uint32_t map = (uint32_t)rd_le(r, 4);
	assert_int_equal(map % 10, 0);
	uint64_t first_mi = 0;
	for (uint32_t i = 0; i < map / 10; i++) {
		uint16_t ch = (uint16_t)rd_le(r, 2);
		uint64_t mi = rd_le(r, 8);
		assert_int_equal(f->p[mi], 0x07);
		assert_int_equal(le(f->p + mi + 9, 2), ch);
		if (i == 0)
			first_mi = mi;
	}
	uint64_t mi_len = rd_le(r, 8);
	assert_int_equal(first_mi, off + len);
	/* the indexes end where the next chunk (or the DataEnd) begins */
	uint64_t next = first_mi + mi_len;
	assert_true(f->p[next] == 0x06 || f->p[next] == 0x0F);
	char comp[16];
	rd_str(r, comp, sizeof comp);
	uint64_t csize = rd_le(r, 8), usize = rd_le(r, 8);
	struct rd c = {f->p + off + 9, len - 9, 28};
	assert_int_equal(le(f->p + off + 9 + 16, 8), usize);
	char comp2[16];
	rd_str(&c, comp2, sizeof comp2);
	assert_string_equal(comp, comp2);
	assert_int_equal(rd_le(&c, 8), csize);
}

static void check_statistics(struct rd *r, const struct seen *s)
{
	assert_int_equal(rd_le(r, 8), N_MESSAGES);
	assert_int_equal(rd_le(r, 2), 1);          /* schemas */
	assert_int_equal(rd_le(r, 4), N_CHANNELS); /* channels */
	assert_int_equal(rd_le(r, 4), 0);          /* attachments */
	assert_int_equal(rd_le(r, 4), 1);          /* metadata */
	assert_int_equal(rd_le(r, 4), s->chunks);
	assert_int_equal(rd_le(r, 8), 1000);
	assert_int_equal(rd_le(r, 8), 1000 + 10 * (N_MESSAGES - 1));
	uint32_t map = (uint32_t)rd_le(r, 4);
	assert_int_equal(map, 10 * N_CHANNELS);
	for (int i = 0; i < N_CHANNELS; i++) {
		uint16_t ch = (uint16_t)rd_le(r, 2);
		assert_int_equal(rd_le(r, 8), s->messages[ch]);
	}
	assert_int_equal(r->at, r->n);
}

/* The summary and its offsets and the footer, after the DataEnd at de. */
static void walk_summary(const struct file *f, size_t de, struct seen *s)
{
	size_t footer = f->n - 8 - (9 + 20);
	assert_int_equal(f->p[footer], 0x02);
	assert_int_equal(le(f->p + footer + 1, 8), 20);
	uint64_t sum_start = le(f->p + footer + 9, 8), off_start = le(f->p + footer + 17, 8);
	assert_int_equal(sum_start, de + 9 + 4);
	uint32_t crc = mcap_crc32(0, f->p + sum_start, footer + 1 + 8 + 16 - sum_start);
	assert_int_equal(le(f->p + footer + 25, 4), crc);

	uint64_t group_start[256] = {0}, group_len[256] = {0};
	int chunk_indexes = 0, stats = 0, last_op = -1;
	size_t at = sum_start;
	while (at < off_start) {
		uint8_t op = f->p[at];
		uint64_t len = le(f->p + at + 1, 8);
		if (op != last_op) { /* grouped by opcode: each opcode one run */
			assert_int_equal(group_start[op], 0);
			group_start[op] = at;
		}
		group_len[op] += 9 + len;
		last_op = op;
		struct rd r = {f->p + at + 9, len, 0};
		if (op == 0x08)
			check_chunk_index(f, &r, s, chunk_indexes++);
		else if (op == 0x0B) {
			check_statistics(&r, s);
			stats++;
		} else
			assert_true(op == 0x03 || op == 0x04 || op == 0x0D);
		at += 9 + len;
	}
	assert_int_equal(at, off_start);
	assert_int_equal(chunk_indexes, s->chunks);
	assert_int_equal(stats, 1);
	int offsets = 0;
	while (at < footer) {
		assert_int_equal(f->p[at], 0x0E);
		assert_int_equal(le(f->p + at + 1, 8), 17);
		uint8_t op = f->p[at + 9];
		assert_int_equal(le(f->p + at + 10, 8), group_start[op]);
		assert_int_equal(le(f->p + at + 18, 8), group_len[op]);
		offsets++;
		at += 9 + 17;
	}
	assert_int_equal(at, footer);
	assert_int_equal(offsets, 5); /* schema, channel, chunk index, metadata index, statistics */
}

static void check_file(const char *path, bool uncompressed, size_t chunk_bytes, int min_chunks)
{
	write_test_file(path, uncompressed, chunk_bytes, true);
	struct file f = slurp(path);
	assert_memory_equal(f.p, MAGIC, 8);
	assert_memory_equal(f.p + f.n - 8, MAGIC, 8);
	struct seen s = {0};
	size_t de = walk_data(&f, &s, true);
	assert_int_equal(s.next_i, N_MESSAGES);
	assert_true(s.chunks >= min_chunks);
	assert_int_equal(s.message_indexes, N_CHANNELS * s.chunks);
	walk_summary(&f, de, &s);
	free(f.p);
	unlink(path);
}

static void test_crc32(void **state)
{
	(void)state;
	assert_int_equal(mcap_crc32(0, "123456789", 9), 0xCBF43926u);
	assert_int_equal(mcap_crc32(0, "", 0), 0);
	uint32_t part = mcap_crc32(mcap_crc32(0, "1234", 4), "56789", 5);
	assert_int_equal(part, 0xCBF43926u);
	unsigned char big[1000];
	for (int i = 0; i < 1000; i++)
		big[i] = (unsigned char)(i * 7);
	uint32_t whole = mcap_crc32(0, big, sizeof big);
	uint32_t pieces = mcap_crc32(mcap_crc32(mcap_crc32(0, big, 3), big + 3, 500), big + 503, 497);
	assert_int_equal(whole, pieces);
}

static void test_zstd_file(void **state)
{
	(void)state;
	check_file(tmp_path("test-mcap-zstd.mcap"), false, 8192, 8);
}

static void test_uncompressed_file(void **state)
{
	(void)state;
	check_file(tmp_path("test-mcap-raw.mcap"), true, 8192, 8);
}

static void test_one_chunk(void **state)
{
	(void)state;
	check_file(tmp_path("test-mcap-one.mcap"), false, 1 << 20, 1);
}

/* flushed, never closed: complete records up to the last chunk's indexes */
static void test_unclosed_file(void **state)
{
	(void)state;
	const char *path = tmp_path("test-mcap-open.mcap");
	write_test_file(path, false, 8192, false);
	struct file f = slurp(path);
	struct seen s = {0};
	assert_int_equal(walk_data(&f, &s, false), f.n);
	assert_int_equal(s.next_i, N_MESSAGES);
	free(f.p);
	unlink(path);
}

/* a chunk older than chunk_ns is closed by flush_older; a younger one not */
static void test_time_bound(void **state)
{
	(void)state;
	char msg[256];
	struct mcap_writer_options o = {.chunk_ns = 1000000};
	const char *path = tmp_path("test-mcap-time.mcap");
	struct mcap_writer *w = mcap_writer_open(path, &o, msg, sizeof msg);
	assert_non_null(w);
	assert_int_equal(mcap_writer_channel(w, 0, "t", "json", NULL), 1);
	assert_int_equal(mcap_writer_message(w, 1, 1, 5000000, 5000000, "{}", 2), 0);
	struct mcap_writer_stats st;
	assert_int_equal(mcap_writer_flush_older(w, 5500000), 0);
	mcap_writer_get_stats(w, &st);
	assert_int_equal(st.chunks, 0);
	assert_int_equal(mcap_writer_flush_older(w, 6000000), 0);
	mcap_writer_get_stats(w, &st);
	assert_int_equal(st.chunks, 1);
	/* a message 1 ms of log time after the chunk's first closes it at once */
	assert_int_equal(mcap_writer_message(w, 1, 2, 7000000, 7000000, "{}", 2), 0);
	assert_int_equal(mcap_writer_message(w, 1, 3, 8000000, 8000000, "{}", 2), 0);
	mcap_writer_get_stats(w, &st);
	assert_int_equal(st.chunks, 2);
	assert_int_equal(mcap_writer_close(w, msg, sizeof msg), 0);
	unlink(path);
}

static void test_errors(void **state)
{
	(void)state;
	char msg[256];
	struct mcap_writer_options o = {0};
	assert_null(mcap_writer_open("/nonexistent-dir/x.mcap", &o, msg, sizeof msg));
	assert_non_null(strstr(msg, "/nonexistent-dir/x.mcap: No such file or directory"));
	const char *path = tmp_path("test-mcap-err.mcap");
	struct mcap_writer *w = mcap_writer_open(path, &o, msg, sizeof msg);
	assert_non_null(w);
	assert_int_equal(mcap_writer_message(w, 3, 0, 0, 0, "{}", 2), -1);
	assert_non_null(strstr(mcap_writer_error(w), "channel"));
	assert_int_equal(mcap_writer_close(w, msg, sizeof msg), -1);
	o.exclusive = true;
	assert_null(mcap_writer_open(path, &o, msg, sizeof msg));
	assert_non_null(strstr(msg, "File exists"));
	unlink(path);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_crc32),
		cmocka_unit_test(test_zstd_file),
		cmocka_unit_test(test_uncompressed_file),
		cmocka_unit_test(test_one_chunk),
		cmocka_unit_test(test_unclosed_file),
		cmocka_unit_test(test_time_bound),
		cmocka_unit_test(test_errors),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
