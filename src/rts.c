/*
 * rts.c -- the Rauch-Tung-Striebel smoother of vmm/rts.h (method.md sec. 7).
 *
 * G^T = (Pp_{k+1})^-1 (A_{k+1} Pf_k) is found by an L D L^T solve (no square roots) with the
 * six columns of B = A Pf (Pp and Pf are symmetric), never by an explicit inverse; the pivots'
 * reciprocals turn every division of the solves into a multiplication. Every product is a sum
 * of six-element rows added up in registers (vmm_rowcomb6_); the inputs are symmetric as
 * the EKF writes them, so nothing is averaged, and the new Ps gets its upper triangle mirrored.
 * The step is the gain (vmm_rts_gain) followed by its application (vmm_rts_apply), so a
 * fixed-lag smoother that keeps the gains (vmm/fixlag.h) repeats the same arithmetic.
 */
#include "vmm/rts.h"
#include "vmm/ekf.h"
#include "linalg_inline.h"

#define NX VMM_NX

/* The gain half: Gt = (Pp)^-1 A Pf (no argument checks). */
static inline vmm_status rts_gain_(vmm_real *Gt, const vmm_real *Pf_k, const vmm_real *Pp_k1,
                                   const vmm_real *A_k1)
{
    vmm_real L[NX * NX], rd[NX];
    size_t i;
    vmm_status st = vmm_ldl_rd_(L, rd, Pp_k1, NX);
    if (st != VMM_OK) return st;
    /* Gt = A Pf, row i = sum_k A[i][k] Pf[k, :] (A's zeros skipped: the ship models'
       transitions are about half zeros); then Pp Gt = A Pf solved for all six columns at once
       (Gt = G^T, Pp and Pf symmetric) */
    for (i = 0; i < NX; i++) vmm_rowcomb6_(Gt + i * NX, NULL, A_k1 + i * NX, 1, NX, Pf_k, 0, 1);
    vmm_ldl_solve6_(Gt, L, rd, NX);
    return VMM_OK;
}

/* The application half (no argument checks); outputs written last. */
static inline vmm_status rts_apply_(vmm_real *xs_k, vmm_real *Ps_k, const vmm_real *Gt, const vmm_real *xf_k,
                                    const vmm_real *Pf_k, const vmm_real *xp_k1, const vmm_real *Pp_k1,
                                    const vmm_real *xs_k1, const vmm_real *Ps_k1)
{
    vmm_real D[NX * NX], W[NX * NX];
    vmm_real *const Pn = D; /* D is free once W = G D is formed: it receives the new Ps */
    vmm_real dx[NX], xn[NX];
    size_t i;
    vmm_status st;

    /* dx = xs_{k+1} - xp_{k+1} (psi wrapped); xn = xf + G dx = xf + sum_k dx[k] Gt[k, :] */
    for (i = 0; i < NX; i++) dx[i] = xs_k1[i] - xp_k1[i];
    st = vmm_ekf_wrap_angle(&dx[VMM_PSI], dx[VMM_PSI]);
    if (st != VMM_OK) return st;
    vmm_rowcomb6_(xn, xf_k, dx, 1, NX, Gt, 0, 0);
    /* D = Ps_{k+1} - Pp_{k+1} (both symmetric as stored: no averaging); W = G D, row i =
       sum_k G[i][k] D[k, :]; Ps = Pf + W G^T, row i = Pf[i, :] + sum_k W[i][k] Gt[k, :],
       then its upper triangle mirrored (exact symmetry) */
    for (i = 0; i < NX; i++) vmm_sub6_(D + i * NX, Ps_k1 + i * NX, Pp_k1 + i * NX);
    for (i = 0; i < NX; i++) vmm_rowcomb6_(W + i * NX, NULL, Gt + i, NX, NX, D, 0, 0);
    for (i = 0; i < NX; i++) vmm_rowcomb6_(Pn + i * NX, Pf_k + i * NX, W + i * NX, 1, NX, Gt, 0, 0);
    vmm_mirror6_(Pn);
    if (!vmm_all_finite_(xn, NX) || !vmm_all_finite_(Pn, NX * NX)) return VMM_ENONFINITE;
    for (i = 0; i < NX; i++) xs_k[i] = xn[i];
    for (i = 0; i < NX * NX; i++) Ps_k[i] = Pn[i];
    return VMM_OK;
}

vmm_status vmm_rts_gain(vmm_real *Gt, const vmm_real *Pf_k, const vmm_real *Pp_k1, const vmm_real *A_k1)
{
    if (!Gt || !Pf_k || !Pp_k1 || !A_k1) return VMM_EINVAL;
    return rts_gain_(Gt, Pf_k, Pp_k1, A_k1);
}

vmm_status vmm_rts_apply(vmm_real *xs_k, vmm_real *Ps_k, const vmm_real *Gt, const vmm_real *xf_k,
                         const vmm_real *Pf_k, const vmm_real *xp_k1, const vmm_real *Pp_k1,
                         const vmm_real *xs_k1, const vmm_real *Ps_k1)
{
    if (!xs_k || !Ps_k || !Gt || !xf_k || !Pf_k || !xp_k1 || !Pp_k1 || !xs_k1 || !Ps_k1) return VMM_EINVAL;
    return rts_apply_(xs_k, Ps_k, Gt, xf_k, Pf_k, xp_k1, Pp_k1, xs_k1, Ps_k1);
}

vmm_status vmm_rts_step(vmm_real *xs_k, vmm_real *Ps_k, vmm_real *G_out, const vmm_real *xf_k,
                        const vmm_real *Pf_k, const vmm_real *xp_k1, const vmm_real *Pp_k1,
                        const vmm_real *A_k1, const vmm_real *xs_k1, const vmm_real *Ps_k1)
{
    vmm_real Gt[NX * NX];
    size_t i, j;
    vmm_status st;

    if (!xs_k || !Ps_k || !xf_k || !Pf_k || !xp_k1 || !Pp_k1 || !A_k1 || !xs_k1 || !Ps_k1) return VMM_EINVAL;
    st = rts_gain_(Gt, Pf_k, Pp_k1, A_k1);
    if (st != VMM_OK) return st;
    st = rts_apply_(xs_k, Ps_k, Gt, xf_k, Pf_k, xp_k1, Pp_k1, xs_k1, Ps_k1);
    if (st != VMM_OK) return st;
    if (G_out)
        for (i = 0; i < NX; i++)
            for (j = 0; j < NX; j++) G_out[i * NX + j] = Gt[j * NX + i];
    return VMM_OK;
}

vmm_status vmm_rts_smooth(vmm_real *xs, vmm_real *Ps, size_t *k_fail, const vmm_real *xf, const vmm_real *Pf,
                          const vmm_real *xp, const vmm_real *Pp, const vmm_real *A, size_t n)
{
    size_t k, i;
    if (!xs || !Ps || !xf || !Pf || n == 0 || (n > 1 && (!xp || !Pp || !A))) return VMM_EINVAL;
    if (xs != xf)
        for (i = 0; i < NX; i++) VMM_STATE_AT(xs, n - 1)[i] = VMM_STATE_AT(xf, n - 1)[i];
    if (Ps != Pf)
        for (i = 0; i < NX * NX; i++) VMM_COV_AT(Ps, n - 1)[i] = VMM_COV_AT(Pf, n - 1)[i];
    for (k = n - 1; k-- > 0;) {
        vmm_status st = vmm_rts_step(VMM_STATE_AT(xs, k), VMM_COV_AT(Ps, k), NULL, VMM_STATE_AT(xf, k),
                                     VMM_COV_AT(Pf, k), VMM_STATE_AT(xp, k + 1), VMM_COV_AT(Pp, k + 1),
                                     VMM_COV_AT(A, k + 1), VMM_STATE_AT(xs, k + 1), VMM_COV_AT(Ps, k + 1));
        if (st != VMM_OK) {
            if (k_fail) *k_fail = k;
            return st;
        }
    }
    return VMM_OK;
}
