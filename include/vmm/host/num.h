/*
 * vmm/host/num.h -- small numeric helpers shared by the host layer (double precision, also in
 * the float build of the core: the core's vmm_chol works in vmm_real, the host's identification
 * and Monte Carlo need double).
 */
#ifndef VMM_HOST_NUM_H
#define VMM_HOST_NUM_H

#include <stddef.h>

/* a wrapped into [-pi, pi) [rad]. */
double vmm_wrap_pi(double a);
/* qsort comparator of doubles, ascending. */
int vmm_cmp_double(const void *a, const void *b);

/* In-place Cholesky A = L L^T of a symmetric positive definite A[n*n] (row-major): the lower
 * triangle (diagonal included) is overwritten by L, the strict upper triangle is not touched.
 * Returns 0, or the failing pivot + 1 (a pivot not > 0 or not finite; A is then partly
 * overwritten). */
size_t vmm_chol_d(double *A, size_t n);
/* Solves L L^T x = b in place (b[n] in, x out) with L[n*n] the lower triangle from
 * vmm_chol_d. */
void vmm_chol_solve_d(const double *L, double *b, size_t n);
/* Cholesky L[p*p] (lower triangular, strict upper triangle zeroed) of a symmetric positive
 * semidefinite C[p*p]: a row and column of zero variance (C[i][i] = 0) gives a zero column of
 * L; when C is not positive definite, the diagonal is raised by eps * C[i][i], eps = 1e-14,
 * 1e-13, ... (12 tries). *jitter is raised to the eps used. L must not alias C. Returns 0, or
 * -1 when no eps up to 1e-3 works. */
int vmm_chol_psd_d(double *L, const double *C, size_t p, double *jitter);

#endif
