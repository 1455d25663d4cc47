/* num.c -- vmm/host/num.h. */
#include "vmm/host/num.h"

#include <math.h>

#include "vmm/config.h"

double vmm_wrap_pi(double a)
{
    return a - 2.0 * VMM_PI_D * floor((a + VMM_PI_D) / (2.0 * VMM_PI_D));
}

int vmm_cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

size_t vmm_chol_d(double *A, size_t n)
{
    size_t i, j, k;
    for (j = 0; j < n; j++) {
        double s = A[j * n + j];
        for (k = 0; k < j; k++) s -= A[j * n + k] * A[j * n + k];
        if (!(s > 0) || !isfinite(s)) return j + 1;
        A[j * n + j] = sqrt(s);
        for (i = j + 1; i < n; i++) {
            double t = A[i * n + j];
            for (k = 0; k < j; k++) t -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = t / A[j * n + j];
        }
    }
    return 0;
}

void vmm_chol_solve_d(const double *L, double *b, size_t n)
{
    size_t i, k;
    for (i = 0; i < n; i++) {
        double s = b[i];
        for (k = 0; k < i; k++) s -= L[i * n + k] * b[k];
        b[i] = s / L[i * n + i];
    }
    for (i = n; i-- > 0;) {
        double s = b[i];
        for (k = i + 1; k < n; k++) s -= L[k * n + i] * b[k];
        b[i] = s / L[i * n + i];
    }
}

int vmm_chol_psd_d(double *L, const double *C, size_t p, double *jitter)
{
    double eps = 0;
    int attempt;
    size_t i, j;
    for (attempt = 0; attempt < 12; attempt++) {
        /* a zero-variance row and column factor as an identity row and column (exact zeros in
           the other columns of L), zeroed afterwards: the coefficient is held */
        for (i = 0; i < p; i++)
            for (j = 0; j <= i; j++) {
                if (C[i * p + i] == 0 || C[j * p + j] == 0) L[i * p + j] = i == j ? 1 : 0;
                else if (i == j) L[i * p + i] = C[i * p + i] + eps * C[i * p + i];
                else L[i * p + j] = C[i * p + j];
            }
        if (vmm_chol_d(L, p) == 0) {
            for (i = 0; i < p; i++) {
                if (C[i * p + i] == 0) L[i * p + i] = 0;
                for (j = i + 1; j < p; j++) L[i * p + j] = 0;
            }
            if (eps > *jitter) *jitter = eps;
            return 0;
        }
        eps = eps == 0 ? 1e-14 : eps * 10;
    }
    return -1;
}
