/* bench/naive_kf.h -- the in-run calibration of bench_ekf: the obvious dense C99 EKF (forward
 * Euler, Joseph form) and RTS step over plain 6x6 loops, no structure exploited (H = [I 0] as a
 * dense 3x6 matrix, E = [0; I] as a dense 6x3, full products, inverses by Gauss-Jordan),
 * compiled -O2 like the rest of the bench. Only bench_ekf.c includes it.
 *
 *   predict  A = I + dt J, x- = x + dt f, P- = A P A^T + (dt E) Q (dt E)^T
 *   update   S = H P H^T + R, K = P H^T S^-1, x+ = x- + K (z - H x-) (psi wrapped),
 *            P+ = (I - K H) P (I - K H)^T + K R K^T, symmetrised
 *   RTS      G = Pf A^T Pp^-1, xs = xf + G (xs1 - xp1) (psi wrapped),
 *            Ps = Pf + G (Ps1 - Pp1) G^T, symmetrised */
#ifndef BENCH_NAIVE_KF_H
#define BENCH_NAIVE_KF_H

#include <math.h>
#include "vmm/dynamics.h"

#define NV_N 6
#define NV_M 3

static void nv_mul(double *C, const double *A, const double *B, int n, int m, int p)
{
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < p; j++) {
            double s = 0.0;
            for (k = 0; k < m; k++) s += A[i * m + k] * B[k * p + j];
            C[i * p + j] = s;
        }
}

static void nv_transpose(double *T, const double *A, int n, int m)
{
    int i, j;
    for (i = 0; i < n; i++)
        for (j = 0; j < m; j++) T[j * n + i] = A[i * m + j];
}

/* Gauss-Jordan inverse with partial pivoting; 0 on success. */
static int nv_inv(double *Ai, const double *A0, int n)
{
    double A[NV_N * NV_N];
    int i, j, k;
    for (i = 0; i < n * n; i++) A[i] = A0[i];
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) Ai[i * n + j] = i == j ? 1.0 : 0.0;
    for (k = 0; k < n; k++) {
        int p = k;
        double piv;
        for (i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
        if (A[p * n + k] == 0.0) return -1;
        if (p != k)
            for (j = 0; j < n; j++) {
                double t = A[k * n + j];
                A[k * n + j] = A[p * n + j];
                A[p * n + j] = t;
                t = Ai[k * n + j];
                Ai[k * n + j] = Ai[p * n + j];
                Ai[p * n + j] = t;
            }
        piv = A[k * n + k];
        for (j = 0; j < n; j++) {
            A[k * n + j] /= piv;
            Ai[k * n + j] /= piv;
        }
        for (i = 0; i < n; i++)
            if (i != k) {
                double f = A[i * n + k];
                for (j = 0; j < n; j++) {
                    A[i * n + j] -= f * A[k * n + j];
                    Ai[i * n + j] -= f * Ai[k * n + j];
                }
            }
    }
    return 0;
}

static double nv_wrap(double a)
{
    while (a > VMM_PI_D) a -= 2.0 * VMM_PI_D;
    while (a <= -VMM_PI_D) a += 2.0 * VMM_PI_D;
    return a;
}

/* One naive step: x[6], P[36] in place; A_out[36], xp[6], Pp[36] (the prior) kept for RTS.
 * Q[9] velocity noise (added as dt^2 E Q E^T), R[9]. 0 on success. */
static int nv_ekf_step(double *x, double *P, double *A_out, double *xp, double *Pp,
                       vmm_dynamics_fn f, const void *ctx, const vmm_controls *c, double dt,
                       const double *Q, const double *R, const double *z)
{
    vmm_real xr[NV_N], fr[NV_N], Jr[NV_N * NV_N];
    double A[36], At[36], T[36], E[18], Et[18], EQ[18], EQE[36];
    double H[18], Ht[18], PHt[18], S[9], Si[9], K[18], KH[36], IKH[36], IKHt[36], KR[18], Kt[18],
        KRK[36], nu[3];
    int i, j;
    for (i = 0; i < NV_N; i++) xr[i] = (vmm_real)x[i];
    if (f(ctx, fr, Jr, xr, c) != VMM_OK) return -1;
    /* predict */
    for (i = 0; i < 36; i++) A[i] = dt * (double)Jr[i] + (i % 7 == 0 ? 1.0 : 0.0);
    for (i = 0; i < NV_N; i++) x[i] += dt * (double)fr[i];
    for (i = 0; i < 18; i++) E[i] = 0.0;
    for (i = 0; i < 3; i++) E[(3 + i) * 3 + i] = dt;
    nv_mul(T, A, P, 6, 6, 6);
    nv_transpose(At, A, 6, 6);
    nv_mul(P, T, At, 6, 6, 6);
    nv_mul(EQ, E, Q, 6, 3, 3);
    nv_transpose(Et, E, 6, 3);
    nv_mul(EQE, EQ, Et, 6, 3, 6);
    for (i = 0; i < 36; i++) P[i] += EQE[i];
    for (i = 0; i < 36; i++) A_out[i] = A[i];
    for (i = 0; i < 6; i++) xp[i] = x[i];
    for (i = 0; i < 36; i++) Pp[i] = P[i];
    /* update */
    for (i = 0; i < 18; i++) H[i] = 0.0;
    for (i = 0; i < 3; i++) H[i * 6 + i] = 1.0;
    nv_transpose(Ht, H, 3, 6);
    nv_mul(PHt, P, Ht, 6, 6, 3);
    nv_mul(S, H, PHt, 3, 6, 3);
    for (i = 0; i < 9; i++) S[i] += R[i];
    if (nv_inv(Si, S, 3)) return -1;
    nv_mul(K, PHt, Si, 6, 3, 3);
    for (i = 0; i < 3; i++) {
        double hx = 0.0;
        for (j = 0; j < 6; j++) hx += H[i * 6 + j] * x[j];
        nu[i] = z[i] - hx;
    }
    nu[2] = nv_wrap(nu[2]);
    for (i = 0; i < 6; i++)
        for (j = 0; j < 3; j++) x[i] += K[i * 3 + j] * nu[j];
    nv_mul(KH, K, H, 6, 3, 6);
    for (i = 0; i < 36; i++) IKH[i] = (i % 7 == 0 ? 1.0 : 0.0) - KH[i];
    nv_mul(T, IKH, P, 6, 6, 6);
    nv_transpose(IKHt, IKH, 6, 6);
    nv_mul(P, T, IKHt, 6, 6, 6);
    nv_mul(KR, K, R, 6, 3, 3);
    nv_transpose(Kt, K, 6, 3);
    nv_mul(KRK, KR, Kt, 6, 3, 6);
    for (i = 0; i < 36; i++) P[i] += KRK[i];
    for (i = 0; i < 6; i++)
        for (j = i + 1; j < 6; j++) P[i * 6 + j] = P[j * 6 + i] = 0.5 * (P[i * 6 + j] + P[j * 6 + i]);
    return 0;
}

/* One naive RTS step (outputs may not alias inputs). 0 on success. */
static int nv_rts_step(double *xs, double *Ps, const double *xf, const double *Pf,
                       const double *xp1, const double *Pp1, const double *A1,
                       const double *xs1, const double *Ps1)
{
    double At[36], PAt[36], Ppi[36], G[36], Gt[36], D[36], GD[36], dx[6];
    int i, j;
    nv_transpose(At, A1, 6, 6);
    nv_mul(PAt, Pf, At, 6, 6, 6);
    if (nv_inv(Ppi, Pp1, 6)) return -1;
    nv_mul(G, PAt, Ppi, 6, 6, 6);
    for (i = 0; i < 6; i++) dx[i] = xs1[i] - xp1[i];
    dx[2] = nv_wrap(dx[2]);
    for (i = 0; i < 6; i++) {
        double s = xf[i];
        for (j = 0; j < 6; j++) s += G[i * 6 + j] * dx[j];
        xs[i] = s;
    }
    for (i = 0; i < 36; i++) D[i] = Ps1[i] - Pp1[i];
    nv_mul(GD, G, D, 6, 6, 6);
    nv_transpose(Gt, G, 6, 6);
    nv_mul(Ps, GD, Gt, 6, 6, 6);
    for (i = 0; i < 36; i++) Ps[i] += Pf[i];
    for (i = 0; i < 6; i++)
        for (j = i + 1; j < 6; j++) Ps[i * 6 + j] = Ps[j * 6 + i] = 0.5 * (Ps[i * 6 + j] + Ps[j * 6 + i]);
    return 0;
}

#endif
