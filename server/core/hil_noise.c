/* RT-SAFE */
/* hil_noise.c - counter-based normal draws (see hil_noise.h). */
#include <math.h>

#include "hil_noise.h"

/* splitmix64's output function (Steele, Lea, Flood 2014): a bijection of
 * 64-bit words with full avalanche */
static uint64_t mix64(uint64_t z)
{
	z += 0x9e3779b97f4a7c15ull;
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

uint64_t hil_noise_bits(uint64_t seed, uint32_t channel, uint64_t period)
{
	return mix64(mix64(mix64(seed) ^ (uint64_t)channel) ^ period);
}

double hil_noise_normal(uint64_t seed, uint32_t channel, uint64_t period)
{
	const double two_pow_m53 = 1.0 / 9007199254740992.0;
	uint64_t h = hil_noise_bits(seed, channel, period);
	uint64_t h2 = mix64(h ^ 0x5851f42d4c957f2dull);
	double u1 = (double)((h >> 11) + 1) * two_pow_m53; /* (0, 1]: log finite */
	double u2 = (double)(h2 >> 11) * two_pow_m53;      /* [0, 1) */
	return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}
