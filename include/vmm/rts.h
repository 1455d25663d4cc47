/*
 * vmm/rts.h -- Rauch-Tung-Striebel smoother (method.md sec. 7) over caller-owned arrays.
 *
 * Backward step k (k = n-2 ... 0), with A_{k+1} the transition from sample k to k+1:
 *   G    = Pf_k A_{k+1}^T (Pp_{k+1})^-1        (L D L^T solve, no explicit inverse)
 *   xs_k = xf_k + G (xs_{k+1} - xp_{k+1})      (the psi difference wrapped to (-pi, pi])
 *   Ps_k = Pf_k + G (Ps_{k+1} - Pp_{k+1}) G^T  (its upper triangle mirrored: exactly symmetric)
 * xs_{n-1} = xf_{n-1}, Ps_{n-1} = Pf_{n-1}.
 *
 * Vectors are [6], matrices flat row-major [6 x 6]; the covariances given must be symmetric
 * (as vmm_ekf writes them: not averaged here). No allocation; stack < 1.5 KiB per frame.
 */
#ifndef VMM_RTS_H
#define VMM_RTS_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"

/* One backward step. Inputs: the filtered (posterior) xf_k[6], Pf_k[36] at sample k; the
 * prediction xp_k1[6], Pp_k1[36] of sample k+1 from k (the EKF's prior at k+1); the transition
 * A_k1[36] of that prediction; the smoothed xs_k1[6], Ps_k1[36] at k+1.
 * Outputs xs_k[6], Ps_k[36]; they may alias xf_k and Pf_k respectively (in-place smoothing), no
 * other aliasing. G_out[36] (may be NULL) receives the smoother gain.
 * VMM_ENOTPD when Pp_k1 is not positive definite, VMM_ENONFINITE on a non-finite input or
 * result; on error no output is written. */
vmm_status vmm_rts_step(vmm_real *xs_k, vmm_real *Ps_k, vmm_real *G_out, const vmm_real *xf_k,
                        const vmm_real *Pf_k, const vmm_real *xp_k1, const vmm_real *Pp_k1,
                        const vmm_real *A_k1, const vmm_real *xs_k1, const vmm_real *Ps_k1);

/* The two halves of vmm_rts_step, for a smoother that reuses the gain (vmm/fixlag.h):
 * vmm_rts_gain writes Gt[36] = G^T = (Pp_k1)^-1 A_k1 Pf_k (the transposed gain; depends on the
 * filter's quantities only); VMM_ENOTPD when Pp_k1 is not positive definite, Gt not written.
 * No aliasing of Gt with an input. */
vmm_status vmm_rts_gain(vmm_real *Gt, const vmm_real *Pf_k, const vmm_real *Pp_k1, const vmm_real *A_k1);
/* vmm_rts_apply: xs_k[6], Ps_k[36] from the transposed gain Gt[36] (vmm_rts_gain) and the other
 * inputs of vmm_rts_step; vmm_rts_step(...) is exactly vmm_rts_gain then vmm_rts_apply (the same
 * bits). xs_k, Ps_k may alias xf_k, Pf_k, or xs_k1, Ps_k1 (they are written last);
 * no other aliasing. VMM_ENONFINITE on a non-finite result (nothing written). */
vmm_status vmm_rts_apply(vmm_real *xs_k, vmm_real *Ps_k, const vmm_real *Gt, const vmm_real *xf_k,
                         const vmm_real *Pf_k, const vmm_real *xp_k1, const vmm_real *Pp_k1,
                         const vmm_real *xs_k1, const vmm_real *Ps_k1);

/* The whole backward pass over n >= 1 samples. Arrays (sample k at offset 6k resp. 36k):
 *   xf[n*6], Pf[n*36]  the filtered estimates (after the update of sample k, or the prediction
 *                      where sample k had no accepted update);
 *   xp[n*6], Pp[n*36]  the predictions of sample k from k-1 (the EKF's prior at k);
 *   A[n*36]            the transition from k-1 to k;  entries of index 0 of xp, Pp, A are not
 *                      read (sample 0 has no predecessor).
 * Writes the smoothed xs[n*6], Ps[n*36]. xs may be the same array as xf and Ps the same as Pf
 * (in-place); no other overlap. On error returns the status with *k_fail (may be NULL) = the
 * sample k whose step failed; samples k+1 .. n-1 of xs, Ps are then smoothed, the others are
 * unspecified (and, in place, may still hold filtered values). n == 0 or NULL: VMM_EINVAL. */
vmm_status vmm_rts_smooth(vmm_real *xs, vmm_real *Ps, size_t *k_fail, const vmm_real *xf, const vmm_real *Pf,
                          const vmm_real *xp, const vmm_real *Pp, const vmm_real *A, size_t n);

#ifdef __cplusplus
}
#endif

#endif
