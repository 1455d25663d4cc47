/*
 * vmm/kinsplit.h -- the split-sample noise compensation of the measurement-driven adaptation:
 * two more kinematic estimators (vmm/kinfilt.h), one on the even and one on the odd
 * measurements, whose errors are therefore independent, and the half-difference of their block
 * samples taken out of the adaptation's information (vmm_adapt_update_rows_split).
 *
 * Why. The kinematic estimator's u, v and r carry white-noise errors. In the block samples they
 * are errors in the variables: the least squares attenuate the coefficients whose features they
 * enter. For the yaw damping the attenuation is large against the derivative: N_r + N_ur is the
 * small difference of two large terms whose features r' and u' r' differ only by (1 - u') r',
 * about beta^2 / 2 r', and the noise of v (through u') and of r enters that difference. On the
 * change voyage of the tests (a 0.02 deg/s gyro) the batch regression of the chain's own samples
 * leaves N_r + N_ur 1.7-4.8 % short on six of six noise seeds (docs/adaptation.md).
 *
 * Method. With two estimates A, B of the same block sample whose errors are independent, the mean
 * m = (A + B) / 2 and the half-difference d = (A - B) / 2 have E[d d^T] = E[e_m e_m^T], the noise
 * Gram matrix of m, and d carries no signal. The full-rate estimator's sample (the one
 * vmm_kinfilt_adapt_push pushes) has about the noise of m (the same measurements), so
 *     sum (w w^T - w_d w_d^T) theta = sum (w y - w_d y_d)
 * are the normal equations with the noise Gram taken out: no noise model, no gains or impulse
 * responses, the noise measured by the data themselves. Only the N equation is compensated
 * (measured: Y's error is its labels' smoothing bias, which this does not remove, and compensating
 * X and Y changed nothing); d's X and Y rows are zero.
 *
 * The halves. Measurement k goes to half k mod 2 (both halves take the one that (re)starts the
 * full-rate estimator); the other half predicts over it (a missing sample). Both run with the
 * full-rate estimator's options, so every estimator's smoothed state is at the same time; their
 * blocks are integrated alongside the full-rate block and restarted with it, so the three close
 * together. A block whose three samples are not aligned (a restart of one estimator alone) is used
 * without the compensation (n_unpaired).
 *
 * Cost: two more estimators and two block integrators (sizeof(vmm_kinsplit)), about three times the
 * kinematic estimator's time per sample. Everything is caller-owned and fixed-size (no
 * allocation, no globals, no stdio); float-clean.
 */
#ifndef VMM_KINSPLIT_H
#define VMM_KINSPLIT_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"
#include "vmm/adapt.h"
#include "vmm/kinfilt.h"

typedef struct vmm_kinsplit {
    vmm_kinfilt half[2];      /* the even- and the odd-sample estimators */
    vmm_adapt_block blk[2];   /* their blocks */
    unsigned long n;          /* measurements handed in */
    unsigned long n_paired;   /* blocks closed with the compensation */
    unsigned long n_unpaired; /* blocks closed without it (the three blocks not aligned) */
} vmm_kinsplit;

/* Starts the two halves with the full-rate estimator's options (NULL: the defaults; VMM_EINVAL as
 * vmm_kinfilt_init). */
vmm_status vmm_kinsplit_init(vmm_kinsplit *ks, const vmm_kinfilt_opts *opts);

/* vmm_kinfilt_adapt_push with the compensation: the measurement z[VMM_KINFILT_NZ] at t [s] with the
 * controls applied from t on goes into the full-rate estimator kf and into one half (the other
 * predicts); once the estimators are ready, their smoothed samples go into ad's block and the
 * halves' blocks; when ad's block closes, its sample updates ad through vmm_adapt_push_split with
 * the halves' half-difference in the N row (zero X and Y rows), or without it when the halves'
 * blocks did not close with it. Returns as vmm_kinfilt_adapt_push. kf must have been started with
 * the options ks was; VMM_EINVAL (nothing changed) when its lag or gap_max are not ks's (its
 * smoothed states would never be at the halves' times). ad, kf, ks must not alias each other or
 * z, c. */
vmm_status vmm_kinsplit_adapt_push(vmm_adapt *ad, vmm_kinfilt *kf, vmm_kinsplit *ks, vmm_real t,
                                   const vmm_real *z, const vmm_controls *c);

#ifdef __cplusplus
}
#endif

#endif
