/* linalg.c -- small dense linear algebra on flat row-major buffers (see vmm/linalg.h). */
#include "vmm/linalg.h"
#include "linalg_inline.h"

vmm_status vmm_mat_mul(vmm_real *C, const vmm_real *A, const vmm_real *B, size_t n, size_t m, size_t p)
{
    size_t i, j, k;
    if (!C || !A || !B || n == 0 || m == 0 || p == 0) return VMM_EINVAL;
    for (i = 0; i < n; i++) {
        vmm_real *ci = C + i * p;
        const vmm_real *ai = A + i * m;
        for (j = 0; j < p; j++) ci[j] = VMM_R(0.0);
        for (k = 0; k < m; k++) {
            const vmm_real aik = ai[k];
            const vmm_real *bk = B + k * p;
            for (j = 0; j < p; j++) ci[j] += aik * bk[j];
        }
    }
    return VMM_OK;
}

vmm_status vmm_mat_mul_nt(vmm_real *C, const vmm_real *A, const vmm_real *B, size_t n, size_t m, size_t p)
{
    size_t i, j, k;
    if (!C || !A || !B || n == 0 || m == 0 || p == 0) return VMM_EINVAL;
    for (i = 0; i < n; i++) {
        const vmm_real *ai = A + i * m;
        for (j = 0; j < p; j++) {
            const vmm_real *bj = B + j * m;
            vmm_real s = VMM_R(0.0);
            for (k = 0; k < m; k++) s += ai[k] * bj[k];
            C[i * p + j] = s;
        }
    }
    return VMM_OK;
}

vmm_status vmm_mat_mul_tn(vmm_real *C, const vmm_real *A, const vmm_real *B, size_t n, size_t m, size_t p)
{
    size_t i, j, k;
    if (!C || !A || !B || n == 0 || m == 0 || p == 0) return VMM_EINVAL;
    for (i = 0; i < n * p; i++) C[i] = VMM_R(0.0);
    for (k = 0; k < m; k++) {
        const vmm_real *ak = A + k * n;
        const vmm_real *bk = B + k * p;
        for (i = 0; i < n; i++) {
            const vmm_real aki = ak[i];
            vmm_real *ci = C + i * p;
            for (j = 0; j < p; j++) ci[j] += aki * bk[j];
        }
    }
    return VMM_OK;
}

vmm_status vmm_mat_transpose(vmm_real *At, const vmm_real *A, size_t n, size_t m)
{
    size_t i, j;
    if (!At || !A || n == 0 || m == 0) return VMM_EINVAL;
    for (i = 0; i < n; i++)
        for (j = 0; j < m; j++) At[j * n + i] = A[i * m + j];
    return VMM_OK;
}

vmm_status vmm_mat_symmetrize(vmm_real *A, size_t n)
{
    size_t i, j;
    if (!A || n == 0) return VMM_EINVAL;
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) {
            const vmm_real s = VMM_R(0.5) * (A[i * n + j] + A[j * n + i]);
            A[i * n + j] = s;
            A[j * n + i] = s;
        }
    return VMM_OK;
}

vmm_status vmm_chol(vmm_real *L, const vmm_real *A, size_t n)
{
    if (!L || !A || n == 0) return VMM_EINVAL;
    return vmm_chol_(L, A, n);
}

vmm_status vmm_trsv_lower(vmm_real *y, const vmm_real *L, const vmm_real *b, size_t n)
{
    size_t i;
    if (!y || !L || !b || n == 0) return VMM_EINVAL;
    for (i = 0; i < n; i++)
        if (L[i * n + i] == VMM_R(0.0)) return VMM_ESINGULAR;
    vmm_trsv_lower_(y, L, b, n);
    return VMM_OK;
}

vmm_status vmm_trsv_lower_t(vmm_real *x, const vmm_real *L, const vmm_real *y, size_t n)
{
    size_t i;
    if (!x || !L || !y || n == 0) return VMM_EINVAL;
    for (i = 0; i < n; i++)
        if (L[i * n + i] == VMM_R(0.0)) return VMM_ESINGULAR;
    vmm_trsv_lower_t_(x, L, y, n);
    return VMM_OK;
}

vmm_status vmm_chol_solve(vmm_real *x, const vmm_real *L, const vmm_real *b, size_t n)
{
    vmm_status st = vmm_trsv_lower(x, L, b, n);
    if (st != VMM_OK) return st;
    return vmm_trsv_lower_t(x, L, x, n);
}

vmm_status vmm_spd_inv(vmm_real *Ainv, const vmm_real *A, size_t n, vmm_real *work)
{
    size_t i, j, k;
    vmm_status st;
    if (!Ainv || !A || !work || n == 0) return VMM_EINVAL;
    st = vmm_chol(work, A, n);
    if (st != VMM_OK) return st;
    /* A is no longer read: column j of the inverse solves L L^T x = e_j, in place in Ainv. */
    for (j = 0; j < n; j++) {
        for (i = 0; i < n; i++) {
            const vmm_real *li = work + i * n;
            vmm_real s = (i == j) ? VMM_R(1.0) : VMM_R(0.0);
            for (k = 0; k < i; k++) s -= li[k] * Ainv[k * n + j];
            Ainv[i * n + j] = s / li[i];
        }
        for (i = n; i-- > 0;) {
            vmm_real s = Ainv[i * n + j];
            for (k = i + 1; k < n; k++) s -= work[k * n + i] * Ainv[k * n + j];
            Ainv[i * n + j] = s / work[i * n + i];
        }
    }
    return vmm_mat_symmetrize(Ainv, n);
}
