/*
 * vmm/fixlag.h -- fixed-lag Rauch-Tung-Striebel smoothing over a window of the newest samples
 * (method.md sec. 7), for logs of unbounded length.
 *
 * The window is a ring of the last n <= cap samples j (oldest first). Each slot keeps the
 * filtered xf_j, Pf_j and, once sample j+1 has arrived, the prediction xp_{j+1}, Pp_{j+1} of
 * j+1 from j and the transposed smoother gain Gt_j = (Pp_{j+1})^-1 A_{j+1} Pf_j (vmm_rts_gain,
 * computed once, when j+1 arrives). The smoothed estimate of a window sample given every sample
 * in the window is one RTS backward pass from the newest (xs = xf, Ps = Pf there) with the
 * stored gains (vmm_rts_apply: no factorisation, the same bits as vmm_rts_step):
 * vmm_fixlag_smooth costs (n - 1 - i) applications for window index i, so emitting the oldest
 * sample of a window of N costs N - 1 applications per output sample (about 0.2 us each on the
 * host). A window that holds the whole run and is smoothed once with vmm_fixlag_finish gives
 * exactly (bit for bit) the full smoother vmm_rts_smooth over the same predictions.
 *
 * Everything is caller-owned: the slots are a caller array of cap elements (960 B each in
 * double, 480 B in float); no allocation, no globals. Indices: window index i = 0 .. n-1, the
 * oldest first; slot (head + i) % cap.
 */
#ifndef VMM_FIXLAG_H
#define VMM_FIXLAG_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/config.h"
#include "vmm/status.h"

typedef struct vmm_fixlag_slot {
    vmm_real xf[VMM_NX];          /* filtered state of sample j (smoothed in place by finish) */
    vmm_real Pf[VMM_NX * VMM_NX]; /* its covariance */
    vmm_real xp[VMM_NX];          /* prediction of j+1 from j (valid when j is not the newest) */
    vmm_real Pp[VMM_NX * VMM_NX]; /* its covariance */
    vmm_real Gt[VMM_NX * VMM_NX]; /* transposed smoother gain of j (vmm_rts_gain) */
} vmm_fixlag_slot;

typedef struct vmm_fixlag {
    vmm_fixlag_slot *slot; /* caller's array [cap] */
    size_t cap;            /* its length, >= 1 */
    size_t head;           /* slot of window index 0 (the oldest) */
    size_t n;              /* samples in the window, 0 .. cap */
} vmm_fixlag;

/* An empty window over the caller's slots[cap] (cap >= 1, else VMM_EINVAL). */
vmm_status vmm_fixlag_init(vmm_fixlag *fl, vmm_fixlag_slot *slots, size_t cap);

/* Moves the window into the caller's new slots[cap] (cap >= fl->n, else VMM_ERANGE; the old
 * array is then free). The arrays must not overlap. */
vmm_status vmm_fixlag_move(vmm_fixlag *fl, vmm_fixlag_slot *slots, size_t cap);

/* Appends the newest sample: filtered xf[6], Pf[36] (symmetric, as vmm_ekf writes them) and,
 * when the window is not empty, the prediction xp[6], Pp[36] of this sample from the previous
 * newest one and its transition A[36] (vmm_ekf_predict's A_out); they are not read (may be
 * NULL) when the window is empty. The previous newest sample's gain is computed here.
 * VMM_EBUFFER when the window is full (pop first), VMM_ENOTPD when Pp is not positive definite,
 * VMM_ENONFINITE for a non-finite xf or Pf; on error the window is unchanged. */
vmm_status vmm_fixlag_push(vmm_fixlag *fl, const vmm_real *xf, const vmm_real *Pf, const vmm_real *xp,
                           const vmm_real *Pp, const vmm_real *A);

/* xs[6], Ps[36] = the smoothed state and covariance of window index i < n given every sample in
 * the window (one backward pass from the newest; the window is unchanged). VMM_EINVAL for
 * i >= n; VMM_ENONFINITE from a step (nothing written). */
vmm_status vmm_fixlag_smooth(const vmm_fixlag *fl, vmm_real *xs, vmm_real *Ps, size_t i);

/* Smooths the whole window in place, once (the end of a log): every slot's xf, Pf become the
 * smoothed estimate given the window, as vmm_rts_smooth would give them. On error the window is
 * partly smoothed (the newest samples), *i_fail (may be NULL) = the window index that failed. */
vmm_status vmm_fixlag_finish(vmm_fixlag *fl, size_t *i_fail);

/* The slot of window index i < n (NULL otherwise): read xf, Pf after vmm_fixlag_finish. */
const vmm_fixlag_slot *vmm_fixlag_at(const vmm_fixlag *fl, size_t i);

/* Drops the oldest sample (VMM_EINVAL when the window is empty). */
vmm_status vmm_fixlag_pop(vmm_fixlag *fl);

#ifdef __cplusplus
}
#endif

#endif
