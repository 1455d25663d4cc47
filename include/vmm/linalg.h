/*
 * vmm/linalg.h -- small dense linear algebra on flat, row-major, caller-owned buffers.
 *
 * A matrix "A[n x m]" is a vmm_real array of n*m elements, element (i, j) at A[i*m + j].
 * Sizes are explicit and must be >= 1. No function allocates. Unless a prototype says
 * "may alias", the destination must not overlap any source.
 */
#ifndef VMM_LINALG_H
#define VMM_LINALG_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"

/* C[n x p] = A[n x m] * B[m x p]. */
vmm_status vmm_mat_mul(vmm_real *C, const vmm_real *A, const vmm_real *B, size_t n, size_t m, size_t p);
/* C[n x p] = A[n x m] * B[p x m]^T. */
vmm_status vmm_mat_mul_nt(vmm_real *C, const vmm_real *A, const vmm_real *B, size_t n, size_t m, size_t p);
/* C[n x p] = A[m x n]^T * B[m x p]. */
vmm_status vmm_mat_mul_tn(vmm_real *C, const vmm_real *A, const vmm_real *B, size_t n, size_t m, size_t p);
/* At[m x n] = A[n x m]^T. */
vmm_status vmm_mat_transpose(vmm_real *At, const vmm_real *A, size_t n, size_t m);
/* A[n x n] = (A + A^T)/2 in place. */
vmm_status vmm_mat_symmetrize(vmm_real *A, size_t n);

/* Cholesky A[n x n] = L L^T. Reads the lower triangle of A; writes L (lower, upper set to 0).
 * L may alias A. Returns VMM_ENOTPD (L unspecified) when a pivot is <= 0 or non-finite. */
vmm_status vmm_chol(vmm_real *L, const vmm_real *A, size_t n);
/* Solve L y = b (L lower triangular, n x n). y may alias b. VMM_ESINGULAR on a zero diagonal. */
vmm_status vmm_trsv_lower(vmm_real *y, const vmm_real *L, const vmm_real *b, size_t n);
/* Solve L^T x = y (L lower triangular). x may alias y. */
vmm_status vmm_trsv_lower_t(vmm_real *x, const vmm_real *L, const vmm_real *y, size_t n);
/* Solve A x = b given the Cholesky factor L of A. x may alias b. */
vmm_status vmm_chol_solve(vmm_real *x, const vmm_real *L, const vmm_real *b, size_t n);
/* Ainv[n x n] = A^-1 for SPD A through its Cholesky factor; work[n*n] scratch.
 * Ainv may alias A; work must not alias either. VMM_ENOTPD when A is not SPD. */
vmm_status vmm_spd_inv(vmm_real *Ainv, const vmm_real *A, size_t n, vmm_real *work);

#ifdef __cplusplus
}
#endif

#endif
