/* A small seeded random number generator for the library's Monte Carlo runs
 * (docs/gamma-physics.md): xoshiro256** 1.0 (Blackman and Vigna, "Scrambled
 * linear pseudorandom number generators", ACM TOMS 47, 2021), its state
 * expanded from one 64-bit seed with splitmix64 as the authors recommend.
 * The state lives in the caller's struct: no global state, and the same seed
 * gives the same sequence on every platform (integer arithmetic only; the
 * variates below use sqrt, log and pow, so their bits are those of the libm).
 * Not for cryptography. */
#ifndef BC_STATS_RNG_H
#define BC_STATS_RNG_H

#include <stdint.h>

typedef struct bc_rng {
    uint64_t s[4];
    int has_spare; /* the polar method makes normals in pairs */
    double spare;
} bc_rng;

/* splitmix64 (Steele, Lea and Flood 2014; Vigna's public-domain C): advances
 * *state by 0x9e3779b97f4a7c15 and returns the mixed value. From state 0
 * the first outputs are 0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4. */
uint64_t bc_splitmix64(uint64_t *state);

/* The seed of stream i of a run seeded with `seed` (one stream per Monte
 * Carlo stop, so the result does not depend on how the stops are split over
 * threads): splitmix64 of seed ^ (i * 0xd1b54a32d192ed03). */
uint64_t bc_rng_stream_seed(uint64_t seed, long i);

/* Seed the generator: the four state words are four splitmix64 outputs from
 * `seed` (never all zero). Any seed, 0 included, is valid. */
void bc_rng_seed(bc_rng *r, uint64_t seed);

/* Set the raw state (for reference vectors); s must not be all zero. */
void bc_rng_set_state(bc_rng *r, const uint64_t s[4]);

/* Next 64-bit output of xoshiro256**. From state {1, 2, 3, 4}: 11520, 0,
 * 1509978240, 1215971899390074240. */
uint64_t bc_rng_next(bc_rng *r);

/* Uniform on [0, 1): the top 53 bits times 2^-53. */
double bc_rng_uniform(bc_rng *r);

/* Standard normal variate, Marsaglia's polar method (Marsaglia and Bray
 * 1964): exact, no trigonometric functions; the second value of each pair is
 * kept for the next call. */
double bc_rng_normal(bc_rng *r);

/* Gamma variate with the given shape > 0 and scale 1, Marsaglia and Tsang
 * (ACM TOMS 26, 2000) squeeze-and-reject method; for shape < 1 the shape + 1
 * variate times U^(1/shape). NaN for shape <= 0 or NaN. */
double bc_rng_gamma(bc_rng *r, double shape);

/* Chi-square variate with dof > 0 degrees of freedom: 2 Gamma(dof / 2). */
double bc_rng_chi2(bc_rng *r, double dof);

#endif
