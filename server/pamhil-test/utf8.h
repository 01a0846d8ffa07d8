/* utf8.h - the length of one well-formed UTF-8 sequence, for the reports'
 * escaping (JSON needs well-formed UTF-8; XML 1.0 further excludes some
 * code points). Header only. */
#ifndef PAMHIL_TEST_UTF8_H
#define PAMHIL_TEST_UTF8_H

#include <stddef.h>
#include <stdint.h>

/* The length (2..4) of the well-formed sequence of a non-ASCII lead byte
 * at s (n bytes left), its code point in *cp; 0 if it is not one
 * (a stray byte, overlong, a surrogate, beyond U+10FFFF, cut short). */
static inline size_t utf8_seq_len(const unsigned char *s, size_t n, uint32_t *cp)
{
	size_t len;
	uint32_t c;
	if (s[0] >= 0xC2 && s[0] <= 0xDF) {
		len = 2;
		c = s[0] & 0x1Fu;
	} else if (s[0] >= 0xE0 && s[0] <= 0xEF) {
		len = 3;
		c = s[0] & 0x0Fu;
	} else if (s[0] >= 0xF0 && s[0] <= 0xF4) {
		len = 4;
		c = s[0] & 0x07u;
	} else {
		return 0;
	}
	if (n < len)
		return 0;
	for (size_t i = 1; i < len; i++) {
		if ((s[i] & 0xC0) != 0x80)
			return 0;
		c = c << 6 | (s[i] & 0x3Fu);
	}
	if ((len == 3 && c < 0x800) || (len == 4 && (c < 0x10000 || c > 0x10FFFF)))
		return 0;
	if (c >= 0xD800 && c <= 0xDFFF)
		return 0;
	*cp = c;
	return len;
}

#endif
