/* RT-SAFE */
/* pamhil_text.c - strict UTF-8 and JSON string escaping (pamhil_text.h). */
#include <string.h>

#include "pamhil_text.h"

size_t pamhil_utf8_seq_len(const unsigned char *s, size_t n, uint32_t *cp)
{
	static const uint32_t least[5] = {0, 0, 0x80, 0x800, 0x10000};
	size_t len;
	uint32_t c;
	if (n == 0)
		return 0;
	if (s[0] < 0x80) {
		len = 1;
	} else if (s[0] >= 0xC2 && s[0] <= 0xDF) {
		len = 2;
	} else if (s[0] >= 0xE0 && s[0] <= 0xEF) {
		len = 3;
	} else if (s[0] >= 0xF0 && s[0] <= 0xF4) {
		len = 4;
	} else {
		return 0;
	}
	if (n < len)
		return 0;
	c = len == 1 ? s[0] : s[0] & (0x7Fu >> len);
	for (size_t i = 1; i < len; i++) {
		if ((s[i] & 0xC0) != 0x80)
			return 0;
		c = c << 6 | (s[i] & 0x3Fu);
	}
	if (c < least[len] || c > 0x10FFFF || (c >= 0xD800 && c <= 0xDFFF))
		return 0;
	if (cp != NULL)
		*cp = c;
	return len;
}

bool pamhil_utf8_valid(const char *s, size_t n, size_t *bad_at)
{
	const unsigned char *u = (const unsigned char *)s;
	for (size_t i = 0; i < n;) {
		size_t len = pamhil_utf8_seq_len(u + i, n - i, NULL);
		if (len == 0) {
			if (bad_at != NULL)
				*bad_at = i;
			return false;
		}
		i += len;
	}
	return true;
}

void pamhil_json_write_string(const char *s, size_t n, pamhil_text_put_fn *put, void *ctx)
{
	static const char hex[] = "0123456789abcdef";
	const unsigned char *u = (const unsigned char *)s;
	size_t run = 0; /* bytes that go out as they are, from i - run */
	size_t i = 0;
	put(ctx, "\"", 1);
	while (i < n && u[i] != '\0') {
		size_t len = pamhil_utf8_seq_len(u + i, n - i, NULL);
		if (len > 0 && u[i] >= 0x20 && u[i] != '"' && u[i] != '\\') {
			run += len;
			i += len;
			continue;
		}
		if (run > 0)
			put(ctx, s + i - run, run);
		run = 0;
		if (len == 0) {
			put(ctx, "\\ufffd", 6);
		} else if (u[i] == '"' || u[i] == '\\') {
			const char esc[2] = {'\\', (char)u[i]};
			put(ctx, esc, 2);
		} else {
			const char esc[6] = {'\\', 'u', '0', '0', hex[u[i] >> 4], hex[u[i] & 15]};
			put(ctx, esc, 6);
		}
		i++;
	}
	if (run > 0)
		put(ctx, s + i - run, run);
	put(ctx, "\"", 1);
}

struct buf {
	char *p;
	size_t cap, len;
};

static void put_buf(void *ctx, const char *p, size_t n)
{
	struct buf *b = ctx;
	if (b->len < b->cap) {
		size_t room = b->cap - 1 - b->len;
		memcpy(b->p + b->len, p, n < room ? n : room);
	}
	b->len += n;
}

size_t pamhil_json_quote(char *buf, size_t cap, const char *s, size_t n)
{
	struct buf b = {buf, cap, 0};
	pamhil_json_write_string(s, n, put_buf, &b);
	if (cap > 0)
		buf[b.len < cap ? b.len : cap - 1] = '\0';
	return b.len;
}
