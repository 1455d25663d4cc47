/* linalg_inline.h -- private to the core: the kernels behind vmm/linalg.h's Cholesky and
 * triangular solves, static inline so that the fixed-size hot paths (EKF update, RTS step)
 * get them inlined at their constant sizes, with no argument checks. One implementation:
 * linalg.c's public functions wrap these. */
#ifndef VMM_LINALG_INLINE_H
#define VMM_LINALG_INLINE_H

#include "vmm/config.h"
#include "vmm/status.h"

/* 1 when every one of a[0..n) is finite. */
static inline int vmm_all_finite_(const vmm_real *a, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!VMM_ISFINITE(a[i])) return 0;
    return 1;
}

/* Cholesky-Banachiewicz, row by row: A[n x n] = L L^T from A's lower triangle, L lower with
 * the upper triangle zeroed. Element (i, j), j <= i, of A is read exactly once, just before
 * L(i, j) is written at the same place, so L may alias A. VMM_ENOTPD when a pivot is <= 0 or
 * not finite (a non-finite element of A reaches its row's pivot). */
static inline vmm_status vmm_chol_(vmm_real *L, const vmm_real *A, size_t n)
{
    size_t i, j, k;
    for (i = 0; i < n; i++) {
        vmm_real *li = L + i * n;
        for (j = 0; j <= i; j++) {
            const vmm_real *lj = L + j * n;
            vmm_real s = A[i * n + j];
            for (k = 0; k < j; k++) s -= li[k] * lj[k];
            if (i == j) {
                if (!(s > VMM_R(0.0)) || !VMM_ISFINITE(s)) return VMM_ENOTPD;
                li[i] = VMM_SQRT(s);
            } else {
                li[j] = s / lj[j];
            }
        }
        for (j = i + 1; j < n; j++) li[j] = VMM_R(0.0);
    }
    return VMM_OK;
}

/* L y = b, L lower with a nonzero diagonal (a Cholesky factor). y may alias b. */
static inline void vmm_trsv_lower_(vmm_real *y, const vmm_real *L, const vmm_real *b, size_t n)
{
    size_t i, k;
    for (i = 0; i < n; i++) {
        vmm_real s = b[i];
        for (k = 0; k < i; k++) s -= L[i * n + k] * y[k];
        y[i] = s / L[i * n + i];
    }
}

/* L^T x = y, L as above. x may alias y. */
static inline void vmm_trsv_lower_t_(vmm_real *x, const vmm_real *L, const vmm_real *y, size_t n)
{
    size_t i, k;
    for (i = n; i-- > 0;) {
        vmm_real s = y[i];
        for (k = i + 1; k < n; k++) s -= L[k * n + i] * x[k];
        x[i] = s / L[i * n + i];
    }
}

#endif
