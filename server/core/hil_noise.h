/* hil_noise.h - the draws of the seeded sensor-noise fault (FAULT_SENSOR_NOISE).
 * Counter-based: the draw of period k on channel c is a pure function of
 * (seed, c, k), with no generator state, so a lockstep run gives the same
 * noise whatever the timing, and a plant reset or a fault injected later
 * changes no other period's draw.
 */
#ifndef HIL_NOISE_H
#define HIL_NOISE_H

#include <stdint.h>

/* 64 well-mixed bits of (seed, channel, period): splitmix64's finaliser
 * over the three, chained. RT-SAFE. */
uint64_t hil_noise_bits(uint64_t seed, uint32_t channel, uint64_t period);

/* A standard normal draw N(0, 1) for (seed, channel, period): Box-Muller on
 * two uniforms of 53 bits each (|z| <= 8.6). RT-SAFE. */
double hil_noise_normal(uint64_t seed, uint32_t channel, uint64_t period);

#endif /* HIL_NOISE_H */
