/* xoshiro256** 1.0 (Blackman and Vigna, public domain reference algorithm), splitmix64 seeding,
 * Marsaglia polar Gaussian. */
#include "vmm/host/rng.h"

#include <math.h>

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static uint64_t splitmix64(uint64_t *z)
{
    uint64_t r = (*z += UINT64_C(0x9E3779B97F4A7C15));
    r = (r ^ (r >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    r = (r ^ (r >> 27)) * UINT64_C(0x94D049BB133111EB);
    return r ^ (r >> 31);
}

void vmm_rng_seed(vmm_rng *rng, uint64_t seed)
{
    uint64_t z = seed;
    int i;
    for (i = 0; i < 4; i++) rng->s[i] = splitmix64(&z);
    rng->have_spare = 0;
    rng->spare = 0.0;
}

uint64_t vmm_rng_u64(vmm_rng *rng)
{
    uint64_t *s = rng->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double vmm_rng_uniform(vmm_rng *rng)
{
    return (double)(vmm_rng_u64(rng) >> 11) * (1.0 / 9007199254740992.0);
}

double vmm_rng_gauss(vmm_rng *rng)
{
    double a, b, s, f;
    if (rng->have_spare) {
        rng->have_spare = 0;
        return rng->spare;
    }
    do {
        a = 2.0 * vmm_rng_uniform(rng) - 1.0;
        b = 2.0 * vmm_rng_uniform(rng) - 1.0;
        s = a * a + b * b;
    } while (s >= 1.0 || s == 0.0);
    f = sqrt(-2.0 * log(s) / s);
    rng->spare = b * f;
    rng->have_spare = 1;
    return a * f;
}

void vmm_rng_mvn(double *out, const double *mean, const double *L, size_t n, vmm_rng *rng)
{
    double z[64];
    size_t i, j, base;
    /* draw in blocks so no allocation is needed for any n */
    for (i = 0; i < n; i++) out[i] = mean[i];
    for (base = 0; base < n; base += 64) {
        size_t m = n - base < 64 ? n - base : 64;
        for (j = 0; j < m; j++) z[j] = vmm_rng_gauss(rng);
        for (i = base; i < n; i++)
            for (j = 0; j < m && base + j <= i; j++) out[i] += L[i * n + base + j] * z[j];
    }
}
