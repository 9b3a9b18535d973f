/* Seeded generator and variates (rng.h). */
#include "stats/rng.h"

#include <math.h>

uint64_t bc_splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

uint64_t bc_rng_stream_seed(uint64_t seed, long i)
{
    uint64_t s = seed ^ ((uint64_t)i * 0xd1b54a32d192ed03ull);
    return bc_splitmix64(&s);
}

void bc_rng_seed(bc_rng *r, uint64_t seed)
{
    uint64_t sm = seed;
    for (int i = 0; i < 4; i++)
        r->s[i] = bc_splitmix64(&sm);
    if ((r->s[0] | r->s[1] | r->s[2] | r->s[3]) == 0)
        r->s[0] = 1; /* cannot happen (splitmix64 is a bijection), kept as a guard */
    r->has_spare = 0;
    r->spare = 0.0;
}

void bc_rng_set_state(bc_rng *r, const uint64_t s[4])
{
    for (int i = 0; i < 4; i++)
        r->s[i] = s[i];
    r->has_spare = 0;
    r->spare = 0.0;
}

static inline uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t bc_rng_next(bc_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double bc_rng_uniform(bc_rng *r)
{
    return (double)(bc_rng_next(r) >> 11) * 0x1.0p-53;
}

double bc_rng_normal(bc_rng *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    double x, y, q;
    do {
        x = 2.0 * bc_rng_uniform(r) - 1.0;
        y = 2.0 * bc_rng_uniform(r) - 1.0;
        q = x * x + y * y;
    } while (q >= 1.0 || q == 0.0);
    const double f = sqrt(-2.0 * log(q) / q);
    r->spare = y * f;
    r->has_spare = 1;
    return x * f;
}

double bc_rng_gamma(bc_rng *r, double shape)
{
    if (!(shape > 0.0) || isinf(shape))
        return NAN;
    if (shape < 1.0) {
        /* G(a) = G(a + 1) U^(1/a) (Marsaglia and Tsang, section 6) */
        double g = bc_rng_gamma(r, shape + 1.0);
        double u;
        do
            u = bc_rng_uniform(r);
        while (u == 0.0);
        return g * pow(u, 1.0 / shape);
    }
    const double d = shape - 1.0 / 3.0;
    const double c = 1.0 / sqrt(9.0 * d);
    for (;;) {
        double x, v;
        do {
            x = bc_rng_normal(r);
            v = 1.0 + c * x;
        } while (v <= 0.0);
        v = v * v * v;
        const double u = bc_rng_uniform(r);
        const double x2 = x * x;
        if (u < 1.0 - 0.0331 * x2 * x2)
            return d * v;
        if (u > 0.0 && log(u) < 0.5 * x2 + d * (1.0 - v + log(v)))
            return d * v;
    }
}

double bc_rng_chi2(bc_rng *r, double dof)
{
    return 2.0 * bc_rng_gamma(r, 0.5 * dof);
}
