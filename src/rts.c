/*
 * rts.c -- the Rauch-Tung-Striebel smoother of vmm/rts.h (method.md sec. 7).
 *
 * G^T = (Pp_{k+1})^-1 (A_{k+1} Pf_k) is found by a Cholesky solve with the six columns of
 * B = A Pf (Pp and Pf are symmetric), never by an explicit inverse.
 */
#include "vmm/rts.h"
#include "vmm/ekf.h"
#include "linalg_inline.h"

#define NX VMM_NX

vmm_status vmm_rts_step(vmm_real *xs_k, vmm_real *Ps_k, vmm_real *G_out,
                        const vmm_real *xf_k, const vmm_real *Pf_k,
                        const vmm_real *xp_k1, const vmm_real *Pp_k1, const vmm_real *A_k1,
                        const vmm_real *xs_k1, const vmm_real *Ps_k1)
{
    vmm_real L[NX * NX], Gt[NX * NX], D[NX * NX], W[NX * NX];
    vmm_real dx[NX], xn[NX];
    size_t i, j, k;
    vmm_status st;

    if (!xs_k || !Ps_k || !xf_k || !Pf_k || !xp_k1 || !Pp_k1 || !A_k1 || !xs_k1 || !Ps_k1)
        return VMM_EINVAL;
    st = vmm_chol_(L, Pp_k1, NX);
    if (st != VMM_OK) return st;
    /* Gt = A Pf (6 x 6; A's zeros skipped: the ship models' transitions are about half zeros),
       then column-wise solve Pp Gt = A Pf */
    for (i = 0; i < NX; i++) {
        for (j = 0; j < NX; j++) Gt[i * NX + j] = VMM_R(0.0);
        for (k = 0; k < NX; k++) {
            const vmm_real a = A_k1[i * NX + k];
            if (a == VMM_R(0.0)) continue;
            for (j = 0; j < NX; j++) Gt[i * NX + j] += a * Pf_k[k * NX + j];
        }
    }
    for (j = 0; j < NX; j++) {
        for (i = 0; i < NX; i++) { /* forward: L y = b (column j) */
            vmm_real s = Gt[i * NX + j];
            for (k = 0; k < i; k++) s -= L[i * NX + k] * Gt[k * NX + j];
            Gt[i * NX + j] = s / L[i * NX + i];
        }
        for (i = NX; i-- > 0;) { /* backward: L^T x = y */
            vmm_real s = Gt[i * NX + j];
            for (k = i + 1; k < NX; k++) s -= L[k * NX + i] * Gt[k * NX + j];
            Gt[i * NX + j] = s / L[i * NX + i];
        }
    }
    /* dx = xs_{k+1} - xp_{k+1} (psi wrapped); xn = xf + G dx, G[i][k] = Gt[k][i] */
    for (i = 0; i < NX; i++) dx[i] = xs_k1[i] - xp_k1[i];
    st = vmm_ekf_wrap_angle(&dx[VMM_PSI], dx[VMM_PSI]);
    if (st != VMM_OK) return st;
    for (i = 0; i < NX; i++) {
        vmm_real s = xf_k[i];
        for (k = 0; k < NX; k++) s += Gt[k * NX + i] * dx[k];
        xn[i] = s;
    }
    /* D = Ps_{k+1} - Pp_{k+1}; W = G D; Ps = Pf + W G^T (upper, mirrored) */
    for (i = 0; i < NX; i++)
        for (j = i; j < NX; j++) {
            vmm_real s = VMM_R(0.5) * ((Ps_k1[i * NX + j] + Ps_k1[j * NX + i]) -
                                       (Pp_k1[i * NX + j] + Pp_k1[j * NX + i]));
            D[i * NX + j] = s;
            D[j * NX + i] = s;
        }
    for (i = 0; i < NX; i++)
        for (j = 0; j < NX; j++) {
            vmm_real s = VMM_R(0.0);
            for (k = 0; k < NX; k++) s += Gt[k * NX + i] * D[k * NX + j];
            W[i * NX + j] = s;
        }
    /* D is free now: it receives the new Ps */
    for (i = 0; i < NX; i++)
        for (j = i; j < NX; j++) {
            vmm_real s = VMM_R(0.0);
            for (k = 0; k < NX; k++) s += W[i * NX + k] * Gt[k * NX + j];
            s += VMM_R(0.5) * (Pf_k[i * NX + j] + Pf_k[j * NX + i]);
            D[i * NX + j] = s;
            D[j * NX + i] = s;
        }
    if (!vmm_all_finite_(xn, NX) || !vmm_all_finite_(D, NX * NX)) return VMM_ENONFINITE;
    for (i = 0; i < NX; i++) xs_k[i] = xn[i];
    for (i = 0; i < NX * NX; i++) Ps_k[i] = D[i];
    if (G_out)
        for (i = 0; i < NX; i++)
            for (j = 0; j < NX; j++) G_out[i * NX + j] = Gt[j * NX + i];
    return VMM_OK;
}

vmm_status vmm_rts_smooth(vmm_real *xs, vmm_real *Ps, size_t *k_fail,
                          const vmm_real *xf, const vmm_real *Pf,
                          const vmm_real *xp, const vmm_real *Pp, const vmm_real *A, size_t n)
{
    size_t k, i;
    if (!xs || !Ps || !xf || !Pf || n == 0 || (n > 1 && (!xp || !Pp || !A))) return VMM_EINVAL;
    if (xs != xf)
        for (i = 0; i < NX; i++) VMM_STATE_AT(xs, n - 1)[i] = VMM_STATE_AT(xf, n - 1)[i];
    if (Ps != Pf)
        for (i = 0; i < NX * NX; i++) VMM_COV_AT(Ps, n - 1)[i] = VMM_COV_AT(Pf, n - 1)[i];
    for (k = n - 1; k-- > 0;) {
        vmm_status st = vmm_rts_step(VMM_STATE_AT(xs, k), VMM_COV_AT(Ps, k), NULL,
                                     VMM_STATE_AT(xf, k), VMM_COV_AT(Pf, k),
                                     VMM_STATE_AT(xp, k + 1), VMM_COV_AT(Pp, k + 1),
                                     VMM_COV_AT(A, k + 1),
                                     VMM_STATE_AT(xs, k + 1), VMM_COV_AT(Ps, k + 1));
        if (st != VMM_OK) {
            if (k_fail) *k_fail = k;
            return st;
        }
    }
    return VMM_OK;
}
