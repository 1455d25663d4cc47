/*
 * vmm/host/rng.h -- a small deterministic pseudo-random number generator (xoshiro256**,
 * seeded through splitmix64) with uniform and Gaussian draws. Same seed, same sequence, on
 * every platform (integer arithmetic; the Gaussian uses the Marsaglia polar method in double).
 * Used for measurement noise (vmm simulate --noise-*) and Monte Carlo parameter draws.
 * The state is caller-owned; there are no globals. Not for cryptography.
 */
#ifndef VMM_HOST_RNG_H
#define VMM_HOST_RNG_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include <stdint.h>

typedef struct vmm_rng {
    uint64_t s[4];
    int have_spare; /* the polar method makes two normals per draw; the second is kept */
    double spare;
} vmm_rng;

/* Seeds the generator (any seed, 0 included, gives a valid state). */
void vmm_rng_seed(vmm_rng *rng, uint64_t seed);
/* Next 64 random bits. */
uint64_t vmm_rng_u64(vmm_rng *rng);
/* Uniform on [0, 1) with 53 random bits. */
double vmm_rng_uniform(vmm_rng *rng);
/* Standard normal N(0, 1). */
double vmm_rng_gauss(vmm_rng *rng);
/* A multivariate normal draw out[n] = mean[n] + L[n x n] z, z ~ N(0, I_n), with L the lower
 * Cholesky factor (row-major) of the covariance. out must not alias mean or L. */
void vmm_rng_mvn(double *out, const double *mean, const double *L, size_t n, vmm_rng *rng);

#ifdef __cplusplus
}
#endif

#endif
