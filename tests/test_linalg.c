/* Dense linear algebra against hand-computed products, an analytic Cholesky factor and the
 * identity A A^-1 = I. */
#include "testutil.h"
#include <math.h>
#include "vmm/linalg.h"

static void test_mul(void **state)
{
    /* A 2x3, B 3x2; C = A B computed by hand */
    const vmm_real A[6] = {1, 2, 3, 4, 5, 6};
    const vmm_real B[6] = {7, 8, 9, 10, 11, 12};
    const vmm_real AB[4] = {58, 64, 139, 154};
    /* A * A^T = [[14, 32], [32, 77]]; A^T * A (3x3) */
    const vmm_real AAt[4] = {14, 32, 32, 77};
    const vmm_real AtA[9] = {17, 22, 27, 22, 29, 36, 27, 36, 45};
    vmm_real C[9];
    int i;
    (void)state;
    assert_int_equal(vmm_mat_mul(C, A, B, 2, 3, 2), VMM_OK);
    for (i = 0; i < 4; i++) assert_close(C[i], AB[i], 0, 0);
    assert_int_equal(vmm_mat_mul_nt(C, A, A, 2, 3, 2), VMM_OK);
    for (i = 0; i < 4; i++) assert_close(C[i], AAt[i], 0, 0);
    assert_int_equal(vmm_mat_mul_tn(C, A, A, 3, 2, 3), VMM_OK);
    for (i = 0; i < 9; i++) assert_close(C[i], AtA[i], 0, 0);
    assert_int_equal(vmm_mat_mul(C, A, B, 0, 3, 2), VMM_EINVAL);
    assert_int_equal(vmm_mat_mul(NULL, A, B, 2, 3, 2), VMM_EINVAL);
}

static void test_transpose_symmetrize(void **state)
{
    const vmm_real A[6] = {1, 2, 3, 4, 5, 6};
    const vmm_real At[6] = {1, 4, 2, 5, 3, 6};
    vmm_real T[6], S[4] = {1, 2, 4, 3};
    int i;
    (void)state;
    assert_int_equal(vmm_mat_transpose(T, A, 2, 3), VMM_OK);
    for (i = 0; i < 6; i++) assert_close(T[i], At[i], 0, 0);
    assert_int_equal(vmm_mat_symmetrize(S, 2), VMM_OK);
    assert_close(S[1], 3, 0, 0);
    assert_close(S[2], 3, 0, 0);
    assert_close(S[0], 1, 0, 0);
}

/* A = L L^T with a known lower-triangular L: the factor must come back exactly (to rounding). */
static void test_chol_known(void **state)
{
    const vmm_real L0[16] = {2, 0, 0, 0, -1, 3, 0, 0, 0.5, 1, 1.5, 0, 4, -2, 0.25, 0.7};
    vmm_real A[16], L[16], b[4], x[4], r[4];
    int i, j, k;
    (void)state;
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            double s = 0;
            for (k = 0; k < 4; k++) s += L0[i * 4 + k] * L0[j * 4 + k];
            A[i * 4 + j] = (vmm_real)s;
        }
    assert_int_equal(vmm_chol(L, A, 4), VMM_OK);
    for (i = 0; i < 16; i++) assert_close(L[i], L0[i], VMM_TOL(1e-5, 3e-5), 1e-5);
    /* in place: L aliases A; upper triangle zeroed */
    assert_int_equal(vmm_chol(A, A, 4), VMM_OK);
    for (i = 0; i < 16; i++) assert_close(A[i], L0[i], VMM_TOL(1e-5, 3e-5), 1e-5);
    /* triangular solves: residuals */
    b[0] = 1;
    b[1] = -2;
    b[2] = 0.5;
    b[3] = 3;
    assert_int_equal(vmm_trsv_lower(x, L, b, 4), VMM_OK);
    for (i = 0; i < 4; i++) {
        double s = 0;
        for (k = 0; k < 4; k++) s += L[i * 4 + k] * x[k];
        assert_close(s, b[i], VMM_TOL(1e-5, 3e-5), 1e-6);
    }
    assert_int_equal(vmm_trsv_lower_t(x, L, b, 4), VMM_OK);
    for (i = 0; i < 4; i++) {
        double s = 0;
        for (k = 0; k < 4; k++) s += L[k * 4 + i] * x[k];
        assert_close(s, b[i], VMM_TOL(1e-5, 3e-5), 1e-6);
    }
    /* chol_solve with x aliasing b */
    for (i = 0; i < 4; i++) r[i] = b[i];
    for (i = 0; i < 4; i++)
        for (j = 0; j < 4; j++) {
            double s = 0;
            for (k = 0; k < 4; k++) s += L0[i * 4 + k] * L0[j * 4 + k];
            A[i * 4 + j] = (vmm_real)s;
        }
    assert_int_equal(vmm_chol_solve(r, L, r, 4), VMM_OK);
    for (i = 0; i < 4; i++) {
        double s = 0;
        for (k = 0; k < 4; k++) s += A[i * 4 + k] * r[k];
        assert_close(s, b[i], 1e-4, 1e-5);
    }
}

/* Hilbert matrix H_ij = 1/(i+j+1): its inverse has the closed form
 * (H^-1)_ij = (-1)^(i+j) (i+j+1) C(n+i, n-j-1) C(n+j, n-i-1) C(i+j, i)^2. */
static double binom(int n, int k)
{
    double r = 1;
    int i;
    if (k < 0 || k > n) return 0;
    for (i = 1; i <= k; i++) r = r * (n - k + i) / i;
    return r;
}

static void test_spd_inv_hilbert(void **state)
{
    enum { n = 4 };
    vmm_real H[n * n], Hi[n * n], W[n * n];
    int i, j;
    (void)state;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) H[i * n + j] = (vmm_real)(1.0 / (i + j + 1));
    assert_int_equal(vmm_spd_inv(Hi, H, n, W), VMM_OK);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double ref = ((i + j) % 2 ? -1.0 : 1.0) * (i + j + 1) * binom(n + i, n - j - 1) *
                         binom(n + j, n - i - 1) * binom(i + j, i) * binom(i + j, i);
            assert_close(Hi[i * n + j], ref, sizeof(vmm_real) == 4 ? 5e-2 : 1e-9, 0);
        }
    /* H * H^-1 = I; then in place (Ainv aliases A) */
    {
        vmm_real P[n * n];
        assert_int_equal(vmm_mat_mul(P, H, Hi, n, n, n), VMM_OK);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++)
                assert_close(P[i * n + j], i == j ? 1.0 : 0.0, 0, sizeof(vmm_real) == 4 ? 5e-2 : 1e-9);
        assert_int_equal(vmm_spd_inv(H, H, n, W), VMM_OK);
        for (i = 0; i < n * n; i++) assert_close(H[i], Hi[i], VMM_TOL(1e-12, 3e-5), 0);
    }
}

static void test_not_pd(void **state)
{
    vmm_real A[9] = {1, 2, 0, 2, 1, 0, 0, 0, 1}; /* eigenvalues 3, -1, 1 */
    vmm_real L[9], W[9];
    vmm_real N[4] = {1, 0, 0, 0};
    vmm_real Z[4] = {4, 2, 2, 1}; /* singular: pivot 0 */
    (void)state;
    assert_int_equal(vmm_chol(L, A, 3), VMM_ENOTPD);
    assert_int_equal(vmm_spd_inv(L, A, 3, W), VMM_ENOTPD);
    N[3] = (vmm_real)NAN;
    assert_int_equal(vmm_chol(L, N, 2), VMM_ENOTPD);
    N[3] = 1;
    N[2] = (vmm_real)NAN;
    assert_int_equal(vmm_chol(L, N, 2), VMM_ENOTPD);
    assert_int_equal(vmm_chol(L, Z, 2), VMM_ENOTPD);
    {
        vmm_real M[4] = {-1, 0, 0, 1};
        assert_int_equal(vmm_chol(L, M, 2), VMM_ENOTPD);
    }
    {
        vmm_real Ls[4] = {1, 0, 3, 0}, b[2] = {1, 1}, y[2];
        assert_int_equal(vmm_trsv_lower(y, Ls, b, 2), VMM_ESINGULAR);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mul),        cmocka_unit_test(test_transpose_symmetrize),
        cmocka_unit_test(test_chol_known), cmocka_unit_test(test_spd_inv_hilbert),
        cmocka_unit_test(test_not_pd),
    };
    return cmocka_run_group_tests_name("linalg", tests, NULL, NULL);
}
