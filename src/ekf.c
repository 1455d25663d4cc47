/*
 * ekf.c -- the fixed-size extended Kalman filter of vmm/ekf.h (method.md sec. 7).
 *
 * Structure exploited: C = [I3 0] selects rows, so S = P[rows,rows] + R[rows,rows] and
 * K = P[:,rows] S^-1 need no multiplication by C; the Joseph form is evaluated as
 * T = P - K P[rows,:], P+ = T - T[:,rows] K^T + (K R) K^T, upper triangle only, mirrored.
 * Every public function computes into locals and commits only on success.
 */
#include "vmm/ekf.h"

#define NX VMM_NX
#define NY VMM_NY
#define NV VMM_NV

static int all_finite(const vmm_real *a, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!VMM_ISFINITE(a[i])) return 0;
    return 1;
}

/* In-place-safe Cholesky of a small SPD matrix A[n x n] (lower triangle read) into L. */
static vmm_status chol_small(vmm_real *L, const vmm_real *A, size_t n)
{
    size_t i, j, k;
    for (j = 0; j < n; j++) {
        vmm_real d = A[j * n + j];
        for (k = 0; k < j; k++) d -= L[j * n + k] * L[j * n + k];
        if (!(d > VMM_R(0.0)) || !VMM_ISFINITE(d)) return VMM_ENOTPD;
        d = VMM_SQRT(d);
        L[j * n + j] = d;
        for (i = j + 1; i < n; i++) {
            vmm_real s = A[i * n + j];
            for (k = 0; k < j; k++) s -= L[i * n + k] * L[j * n + k];
            L[i * n + j] = s / d;
        }
        for (i = 0; i < j; i++) L[i * n + j] = VMM_R(0.0);
    }
    return VMM_OK;
}

/* Solves (L L^T) x = b in place, L[n x n] lower. */
static void chol_solve_small(const vmm_real *L, vmm_real *b, size_t n)
{
    size_t i, k;
    for (i = 0; i < n; i++) {
        vmm_real s = b[i];
        for (k = 0; k < i; k++) s -= L[i * n + k] * b[k];
        b[i] = s / L[i * n + i];
    }
    for (i = n; i-- > 0;) {
        vmm_real s = b[i];
        for (k = i + 1; k < n; k++) s -= L[k * n + i] * b[k];
        b[i] = s / L[i * n + i];
    }
}

vmm_status vmm_ekf_wrap_angle(vmm_real *out, vmm_real a)
{
    const vmm_real two_pi = VMM_R(2.0) * VMM_PI;
    vmm_real w;
    if (!out) return VMM_EINVAL;
    if (!VMM_ISFINITE(a)) return VMM_ENONFINITE;
    if (a > -VMM_PI && a <= VMM_PI) {
        *out = a;
        return VMM_OK;
    }
    /* ceil((a - pi) / 2pi) = -floor((pi - a) / 2pi) */
    w = a + two_pi * VMM_FLOOR((VMM_PI - a) / two_pi);
    if (w <= -VMM_PI) w += two_pi;
    if (w > VMM_PI) w -= two_pi;
    *out = w;
    return VMM_OK;
}

vmm_status vmm_ekf_init(vmm_ekf *ekf, const vmm_real *x0, const vmm_real *P0,
                        const vmm_real *Q, const vmm_real *R)
{
    vmm_real Ps[NX * NX], L[NX * NX];
    size_t i, j;
    vmm_status st;
    if (!ekf || !x0 || !P0 || !Q || !R) return VMM_EINVAL;
    if (!all_finite(x0, NX) || !all_finite(P0, NX * NX) || !all_finite(Q, NV * NV) ||
        !all_finite(R, NY * NY))
        return VMM_ENONFINITE;
    for (i = 0; i < NX; i++)
        for (j = 0; j < NX; j++)
            Ps[i * NX + j] = VMM_R(0.5) * (P0[i * NX + j] + P0[j * NX + i]);
    st = chol_small(L, Ps, NX);
    if (st != VMM_OK) return st;
    for (i = 0; i < NX; i++) ekf->x[i] = x0[i];
    for (i = 0; i < NX * NX; i++) ekf->P[i] = Ps[i];
    for (i = 0; i < NV; i++)
        for (j = 0; j < NV; j++) {
            ekf->Q[i * NV + j] = VMM_R(0.5) * (Q[i * NV + j] + Q[j * NV + i]);
            ekf->R[i * NY + j] = VMM_R(0.5) * (R[i * NY + j] + R[j * NY + i]);
        }
    ekf->gate = VMM_R(0.0);
    ekf->prop = VMM_EKF_EULER;
    for (i = 0; i < NY; i++) ekf->innov[i] = VMM_R(0.0);
    for (i = 0; i < NY * NY; i++) ekf->S[i] = VMM_R(0.0);
    ekf->nis = VMM_R(0.0);
    ekf->rows = 0;
    ekf->mask = 0;
    ekf->n_accepted = 0;
    ekf->n_rejected = 0;
    ekf->n_predict_only = 0;
    return VMM_OK;
}

/* ---- prediction ---- */

/* D = J + s * J * Dprev  (6 x 6), D must not alias J or Dprev. */
static void rk4_stage_jac(vmm_real *D, const vmm_real *J, const vmm_real *Dprev, vmm_real s)
{
    size_t i, j, k;
    for (i = 0; i < NX; i++)
        for (j = 0; j < NX; j++) {
            vmm_real acc = VMM_R(0.0);
            for (k = 0; k < NX; k++) acc += J[i * NX + k] * Dprev[k * NX + j];
            D[i * NX + j] = J[i * NX + j] + s * acc;
        }
}

/* RK4 step of the mean, xn = RK4(x), and its exact Jacobian A = d xn / d x. */
static vmm_status rk4_transition(vmm_real *xn, vmm_real *A, vmm_dynamics_fn f, const void *ctx,
                                 const vmm_real *x, const vmm_controls *c, vmm_real dt)
{
    vmm_real J[NX * NX], Da[NX * NX], Db[NX * NX];
    vmm_real k[NX], xs[NX], acc[NX];
    vmm_real *D = Da, *Dn = Db, *tmp;
    const vmm_real half = VMM_R(0.5) * dt;
    size_t i, stage;
    vmm_status st;

    st = f(ctx, k, D, x, c); /* k1, D1 = J1 */
    if (st != VMM_OK) return st;
    for (i = 0; i < NX; i++) acc[i] = k[i];
    for (i = 0; i < NX * NX; i++) A[i] = D[i];
    for (stage = 2; stage <= 4; stage++) {
        const vmm_real s = (stage == 4) ? dt : half;
        const vmm_real w = (stage == 4) ? VMM_R(1.0) : VMM_R(2.0);
        for (i = 0; i < NX; i++) xs[i] = x[i] + s * k[i];
        st = f(ctx, k, J, xs, c);
        if (st != VMM_OK) return st;
        rk4_stage_jac(Dn, J, D, s);
        for (i = 0; i < NX; i++) acc[i] += w * k[i];
        for (i = 0; i < NX * NX; i++) A[i] += w * Dn[i];
        tmp = D;
        D = Dn;
        Dn = tmp;
    }
    for (i = 0; i < NX; i++) xn[i] = x[i] + (dt / VMM_R(6.0)) * acc[i];
    for (i = 0; i < NX * NX; i++) A[i] *= dt / VMM_R(6.0);
    for (i = 0; i < NX; i++) A[i * NX + i] += VMM_R(1.0);
    return VMM_OK;
}

/* xn, Pn, A from the filter's x, P (nothing of *ekf written). */
static vmm_status predict_core(const vmm_ekf *ekf, vmm_dynamics_fn f, const void *ctx,
                               const vmm_controls *c, vmm_real dt,
                               vmm_real *xn, vmm_real *Pn, vmm_real *A)
{
    vmm_real T[NX * NX];
    const vmm_real dt2 = dt * dt;
    size_t i, j, k;
    vmm_status st;

    if (!f || !c) return VMM_EINVAL;
    if (!VMM_ISFINITE(dt) || !(dt > VMM_R(0.0))) return VMM_EINVAL;
    if (!VMM_ISFINITE(c->delta) || !VMM_ISFINITE(c->thrust)) return VMM_ENONFINITE;

    if (ekf->prop == VMM_EKF_RK4) {
        st = rk4_transition(xn, A, f, ctx, ekf->x, c, dt);
        if (st != VMM_OK) return st;
    } else if (ekf->prop == VMM_EKF_EULER) {
        vmm_real xdot[NX];
        st = f(ctx, xdot, A, ekf->x, c);
        if (st != VMM_OK) return st;
        for (i = 0; i < NX; i++) xn[i] = ekf->x[i] + dt * xdot[i];
        for (i = 0; i < NX * NX; i++) A[i] *= dt;
        for (i = 0; i < NX; i++) A[i * NX + i] += VMM_R(1.0);
    } else {
        return VMM_EINVAL;
    }
    if (!all_finite(xn, NX) || !all_finite(A, NX * NX)) return VMM_ENONFINITE;

    /* T = A P; Pn = T A^T (upper triangle, mirrored) + dt^2 E Q E^T */
    for (i = 0; i < NX; i++)
        for (j = 0; j < NX; j++) {
            vmm_real s = VMM_R(0.0);
            for (k = 0; k < NX; k++) s += A[i * NX + k] * ekf->P[k * NX + j];
            T[i * NX + j] = s;
        }
    for (i = 0; i < NX; i++)
        for (j = i; j < NX; j++) {
            vmm_real s = VMM_R(0.0);
            for (k = 0; k < NX; k++) s += T[i * NX + k] * A[j * NX + k];
            if (i >= NY && j >= NY) s += dt2 * ekf->Q[(i - NY) * NV + (j - NY)];
            Pn[i * NX + j] = s;
            Pn[j * NX + i] = s;
        }
    if (!all_finite(Pn, NX * NX)) return VMM_ENONFINITE;
    for (i = 0; i < NX; i++)
        if (!(Pn[i * NX + i] > VMM_R(0.0))) return VMM_ENOTPD;
    return VMM_OK;
}

vmm_status vmm_ekf_predict(vmm_ekf *ekf, vmm_dynamics_fn f, const void *ctx,
                           const vmm_controls *c, vmm_real dt, vmm_real *A_out)
{
    vmm_real xn[NX], Pn[NX * NX], A[NX * NX];
    size_t i;
    vmm_status st;
    if (!ekf) return VMM_EINVAL;
    st = predict_core(ekf, f, ctx, c, dt, xn, Pn, A);
    if (st != VMM_OK) return st;
    for (i = 0; i < NX; i++) ekf->x[i] = xn[i];
    for (i = 0; i < NX * NX; i++) ekf->P[i] = Pn[i];
    if (A_out)
        for (i = 0; i < NX * NX; i++) A_out[i] = A[i];
    return VMM_OK;
}

/* ---- update ---- */

typedef struct upd_diag {
    vmm_real innov[NY], S[NY * NY], nis;
    unsigned rows, mask;
} upd_diag;

/* Update of (x, P) by z with the filter's R and gate. Writes d always when it returns VMM_OK
 * or VMM_EREJECTED; writes x_out, P_out only on VMM_OK, at the very end (so they may alias
 * x, P). */
static vmm_status update_core(const vmm_ekf *ekf, const vmm_real *x, const vmm_real *P,
                              const vmm_real *z, unsigned mask, vmm_real *x_out,
                              vmm_real *P_out, upd_diag *d)
{
    size_t idx[NY], m = 0, i, j, l, q;
    vmm_real nu[NY] = {0}, S[NY * NY] = {0}, L[NY * NY] = {0}, w[NY] = {0};
    vmm_real K[NX * NY], KR[NX * NY], T[NX * NX], Pn[NX * NX], xn[NX];
    vmm_real nis = VMM_R(0.0);
    vmm_status st;

    for (i = 0; i < NY; i++)
        if (mask & (1u << i)) idx[m++] = i;
    for (j = 0; j < m; j++) {
        if (!VMM_ISFINITE(z[idx[j]])) return VMM_ENONFINITE;
        nu[j] = z[idx[j]] - x[idx[j]];
        if (idx[j] == VMM_PSI) {
            st = vmm_ekf_wrap_angle(&nu[j], nu[j]);
            if (st != VMM_OK) return st;
        }
    }
    for (j = 0; j < m; j++)
        for (l = 0; l < m; l++)
            S[j * m + l] = P[idx[j] * NX + idx[l]] + ekf->R[idx[j] * NY + idx[l]];
    st = chol_small(L, S, m);
    if (st != VMM_OK) return st;
    for (j = 0; j < m; j++) {
        vmm_real s = nu[j];
        for (l = 0; l < j; l++) s -= L[j * m + l] * w[l];
        w[j] = s / L[j * m + j];
        nis += w[j] * w[j];
    }
    if (!VMM_ISFINITE(nis)) return VMM_ENONFINITE;

    for (i = 0; i < NY; i++) d->innov[i] = VMM_R(0.0);
    for (i = 0; i < NY * NY; i++) d->S[i] = VMM_R(0.0);
    for (j = 0; j < m; j++) {
        d->innov[idx[j]] = nu[j];
        for (l = 0; l < m; l++) d->S[idx[j] * NY + idx[l]] = S[j * m + l];
    }
    d->nis = nis;
    d->rows = (unsigned)m;
    d->mask = mask;
    if (ekf->gate > VMM_R(0.0) && nis > ekf->gate) return VMM_EREJECTED;

    /* K[i, :] = S^-1 P[rows, i]  (K = P C^T S^-1, S symmetric) */
    for (i = 0; i < NX; i++) {
        vmm_real b[NY];
        for (j = 0; j < m; j++) b[j] = P[idx[j] * NX + i];
        chol_solve_small(L, b, m);
        for (j = 0; j < m; j++) K[i * NY + j] = b[j];
    }
    /* KR = K R[rows, rows] */
    for (i = 0; i < NX; i++)
        for (j = 0; j < m; j++) {
            vmm_real s = VMM_R(0.0);
            for (l = 0; l < m; l++) s += K[i * NY + l] * ekf->R[idx[l] * NY + idx[j]];
            KR[i * NY + j] = s;
        }
    for (i = 0; i < NX; i++) {
        vmm_real s = x[i];
        for (j = 0; j < m; j++) s += K[i * NY + j] * nu[j];
        xn[i] = s;
    }
    /* T = (I - K C) P = P - K P[rows, :] */
    for (i = 0; i < NX; i++)
        for (q = 0; q < NX; q++) {
            vmm_real s = P[i * NX + q];
            for (j = 0; j < m; j++) s -= K[i * NY + j] * P[idx[j] * NX + q];
            T[i * NX + q] = s;
        }
    /* Pn = T (I - K C)^T + K R K^T = T - T[:, rows] K^T + KR K^T */
    for (i = 0; i < NX; i++)
        for (q = i; q < NX; q++) {
            vmm_real s = T[i * NX + q];
            vmm_real s2 = T[q * NX + i];
            for (j = 0; j < m; j++) {
                s -= T[i * NX + idx[j]] * K[q * NY + j];
                s2 -= T[q * NX + idx[j]] * K[i * NY + j];
                s += KR[i * NY + j] * K[q * NY + j];
                s2 += KR[q * NY + j] * K[i * NY + j];
            }
            s = VMM_R(0.5) * (s + s2);
            Pn[i * NX + q] = s;
            Pn[q * NX + i] = s;
        }
    if (!all_finite(xn, NX) || !all_finite(Pn, NX * NX)) return VMM_ENONFINITE;
    st = chol_small(T, Pn, NX);
    if (st != VMM_OK) return st;
    for (i = 0; i < NX; i++) x_out[i] = xn[i];
    for (i = 0; i < NX * NX; i++) P_out[i] = Pn[i];
    return VMM_OK;
}

static void commit_diag(vmm_ekf *ekf, const upd_diag *d)
{
    size_t i;
    for (i = 0; i < NY; i++) ekf->innov[i] = d->innov[i];
    for (i = 0; i < NY * NY; i++) ekf->S[i] = d->S[i];
    ekf->nis = d->nis;
    ekf->rows = d->rows;
    ekf->mask = d->mask;
}

vmm_status vmm_ekf_update(vmm_ekf *ekf, const vmm_real *z, unsigned mask)
{
    upd_diag d;
    vmm_status st;
    if (!ekf || mask > VMM_EKF_MEAS_ALL) return VMM_EINVAL;
    if (mask == 0) {
        ekf->n_predict_only++;
        return VMM_OK;
    }
    if (!z) return VMM_EINVAL;
    st = update_core(ekf, ekf->x, ekf->P, z, mask, ekf->x, ekf->P, &d);
    if (st == VMM_OK) {
        commit_diag(ekf, &d);
        ekf->n_accepted++;
    } else if (st == VMM_EREJECTED) {
        commit_diag(ekf, &d);
        ekf->n_rejected++;
    }
    return st;
}

vmm_status vmm_ekf_step(vmm_ekf *ekf, vmm_dynamics_fn f, const void *ctx,
                        const vmm_controls *c, vmm_real dt, const vmm_real *z, unsigned mask,
                        vmm_real *A_out)
{
    vmm_real xn[NX], Pn[NX * NX], A[NX * NX];
    upd_diag d;
    size_t i;
    vmm_status st, su = VMM_OK;
    if (!ekf || mask > VMM_EKF_MEAS_ALL || (mask != 0 && !z)) return VMM_EINVAL;
    st = predict_core(ekf, f, ctx, c, dt, xn, Pn, A);
    if (st != VMM_OK) return st;
    if (mask != 0) {
        su = update_core(ekf, xn, Pn, z, mask, xn, Pn, &d);
        if (su != VMM_OK && su != VMM_EREJECTED) return su;
        commit_diag(ekf, &d);
        if (su == VMM_OK)
            ekf->n_accepted++;
        else
            ekf->n_rejected++;
    } else {
        ekf->n_predict_only++;
    }
    for (i = 0; i < NX; i++) ekf->x[i] = xn[i];
    for (i = 0; i < NX * NX; i++) ekf->P[i] = Pn[i];
    if (A_out)
        for (i = 0; i < NX * NX; i++) A_out[i] = A[i];
    return su;
}
