/* fuzz_bytes.h - reads typed values off a fuzzer's input, for the libFuzzer
 * targets of tests/fuzz/ (docs/fuzzing.md). When the bytes run out every
 * reader returns zeros, so a short input is still a whole (small) test case.
 * Doubles: one selector byte; below FB_SPECIAL_COUNT it picks a special value
 * (NaN, infinities, zeros, extremes, the field's bound and its neighbours),
 * else 8 raw bytes follow (any bit pattern, payload NaNs and denormals too).
 * Header-only (static inline): each target is one translation unit.
 */
#ifndef PAM_FUZZ_BYTES_H
#define PAM_FUZZ_BYTES_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

struct fuzz_bytes {
	const uint8_t *p;
	size_t n;
};

static inline size_t fb_left(const struct fuzz_bytes *b)
{
	return b->n;
}

/* Copies up to len bytes (zero-fills the rest); returns how many were real. */
static inline size_t fb_take(struct fuzz_bytes *b, void *out, size_t len)
{
	size_t k = len < b->n ? len : b->n;
	if (k)
		memcpy(out, b->p, k);
	if (k < len)
		memset((uint8_t *)out + k, 0, len - k);
	b->p += k;
	b->n -= k;
	return k;
}

static inline uint8_t fb_u8(struct fuzz_bytes *b)
{
	uint8_t v;
	fb_take(b, &v, 1);
	return v;
}

static inline uint16_t fb_u16(struct fuzz_bytes *b)
{
	uint8_t d[2];
	fb_take(b, d, 2);
	return (uint16_t)(d[0] | d[1] << 8);
}

static inline uint32_t fb_u32(struct fuzz_bytes *b)
{
	uint8_t d[4];
	fb_take(b, d, 4);
	return (uint32_t)d[0] | (uint32_t)d[1] << 8 | (uint32_t)d[2] << 16 | (uint32_t)d[3] << 24;
}

static inline uint64_t fb_u64(struct fuzz_bytes *b)
{
	uint64_t lo = fb_u32(b);
	return lo | (uint64_t)fb_u32(b) << 32;
}

#define FB_SPECIAL_COUNT 16

/* bound: the value the code under test compares this field with. */
static inline double fb_double(struct fuzz_bytes *b, double bound)
{
	uint8_t s = fb_u8(b);
	switch (s) {
	case 0: return NAN;
	case 1: return -NAN;
	case 2: return INFINITY;
	case 3: return -INFINITY;
	case 4: return 0.0;
	case 5: return -0.0;
	case 6: return DBL_MAX;
	case 7: return -DBL_MAX;
	case 8: return DBL_TRUE_MIN;
	case 9: return 1e300;
	case 10: return -1e300;
	case 11: return bound;
	case 12: return -bound;
	case 13: return nextafter(bound, INFINITY);
	case 14: return nextafter(-bound, -INFINITY);
	case 15: return nextafter(bound, -INFINITY);
	default: break;
	}
	uint64_t bits = fb_u64(b);
	double v;
	memcpy(&v, &bits, sizeof v);
	return v;
}

#endif /* PAM_FUZZ_BYTES_H */
