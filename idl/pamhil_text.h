/* pamhil_text.h - the one UTF-8 check and the one JSON string writer of
 * pamhil: the bridge, MCAP recordings, pamctl and pamhil-test's reports and
 * case files all use these. Pure: no allocation, no I/O.
 */
#ifndef PAMHIL_TEXT_H
#define PAMHIL_TEXT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* The length (1..4) of the well-formed UTF-8 sequence at s (n >= 1 bytes
 * left), its code point in *cp (may be NULL); 0 if there is none: a stray
 * continuation or lead byte, an overlong form, a surrogate (U+D800..DFFF),
 * beyond U+10FFFF, or cut short. */
size_t pamhil_utf8_seq_len(const unsigned char *s, size_t n, uint32_t *cp);

/* Is s[0..n) well-formed UTF-8? If not, the offset of the first bad byte in
 * *bad_at (may be NULL). */
bool pamhil_utf8_valid(const char *s, size_t n, size_t *bad_at);

/* The sink a writer appends to. */
typedef void pamhil_text_put_fn(void *ctx, const char *p, size_t n);

/* The first n bytes of s (up to a NUL) as a JSON string, quotes included:
 * '"' and '\' escaped, control characters as \u00XX, every byte that is
 * not well-formed UTF-8 as \ufffd (the output is always valid JSON). */
void pamhil_json_write_string(const char *s, size_t n, pamhil_text_put_fn *put, void *ctx);

/* The same into buf (cap bytes, NUL-terminated): the length it needs
 * without the NUL, as snprintf (cut short when that is >= cap). */
size_t pamhil_json_quote(char *buf, size_t cap, const char *s, size_t n);

#endif /* PAMHIL_TEXT_H */
