/* RTS smoother: linear-Gaussian exactness against the batch least-squares solution of the whole
 * trajectory (solved densely here), in-place aliasing, errors. */
#include "testutil.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/ekf.h"
#include "vmm/rts.h"
#include "ekf_testmodels.h"
#include "vmm/host/filter.h"
#include "vmm/host/io.h"
#include "zigzag_sim.h"

#define NS 60                 /* samples */
#define NT (6 + 3 * (NS - 1)) /* unknowns: x_0 and the velocity noises w_1 .. w_{N-1} */

/* Dense Cholesky of H[n x n] in place (lower), and solve. */
static int dchol(double *H, int n)
{
    int i, j, k;
    for (j = 0; j < n; j++) {
        double d = H[j * n + j];
        for (k = 0; k < j; k++) d -= H[j * n + k] * H[j * n + k];
        if (!(d > 0)) return -1;
        d = sqrt(d);
        H[j * n + j] = d;
        for (i = j + 1; i < n; i++) {
            double s = H[i * n + j];
            for (k = 0; k < j; k++) s -= H[i * n + k] * H[j * n + k];
            H[i * n + j] = s / d;
        }
    }
    return 0;
}
static void dsolve(const double *L, double *b, int n)
{
    int i, k;
    for (i = 0; i < n; i++) {
        double s = b[i];
        for (k = 0; k < i; k++) s -= L[i * n + k] * b[k];
        b[i] = s / L[i * n + i];
    }
    for (i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (k = i + 1; k < n; k++) s -= L[k * n + i] * b[k];
        b[i] = s / L[i * n + i];
    }
}

typedef struct problem {
    vmm_real t[NS], dt[NS];
    vmm_controls c[NS];
    vmm_real z[NS * 3];
    unsigned mask[NS];
    vmm_real m0[6], P0[36], Q[9], R[9];
} problem;

static void make_problem(problem *pb, trng *g)
{
    vmm_real x[6] = {0, 0, 0, 1.0, 0, 0}, xd[6];
    int k, i;
    memset(pb, 0, sizeof *pb);
    for (k = 0; k < NS; k++) {
        pb->dt[k] = k ? 0.05 + 0.05 * trng_uniform(g) : 0;
        pb->t[k] = k ? pb->t[k - 1] + pb->dt[k] : 0;
        pb->c[k].delta = 0.2 * sin(0.3 * k);
        pb->c[k].thrust = 1.0;
    }
    for (k = 0; k < NS; k++) {
        if (k) { /* Euler truth with noise on the velocities */
            lin_f(NULL, xd, NULL, x, &pb->c[k - 1]);
            for (i = 0; i < 6; i++) x[i] += pb->dt[k] * xd[i];
            for (i = 3; i < 6; i++) x[i] += pb->dt[k] * 0.1 * trng_normal(g);
        }
        pb->z[k * 3 + 0] = x[0] + 0.02 * trng_normal(g);
        pb->z[k * 3 + 1] = x[1] + 0.02 * trng_normal(g);
        pb->z[k * 3 + 2] = x[2] + 0.005 * trng_normal(g);
        pb->mask[k] = (k % 11 == 5) ? 0u : (k % 7 == 3) ? 5u : 7u; /* some missing rows */
    }
    pb->m0[3] = 0.95;
    for (i = 0; i < VMM_NX; i++) pb->P0[VMM_IJ(i, i)] = i < VMM_U ? 4e-4 : 1e-2;
    pb->P0[VMM_IJ(VMM_V, VMM_R)] = pb->P0[VMM_IJ(VMM_R, VMM_V)] = 2e-3;
    pb->Q[0] = 0.01;
    pb->Q[4] = 0.02;
    pb->Q[8] = 0.005;
    pb->Q[5] = pb->Q[7] = 0.002;
    pb->R[0] = 4e-4;
    pb->R[4] = 4e-4;
    pb->R[8] = 2.5e-5;
    pb->R[1] = pb->R[3] = 1e-4;
}

/* Batch least squares. x_k = Phi_k x_0 + sum_j Gamma_kj w_j + d_k (affine in the unknowns theta
 * = [x_0; w_1..w_{N-1}]), w_j ~ N(0, dt_j^2 Q) entering as E w_j at step j. Minimises
 *   (x_0-m0)^T P0^-1 (x_0-m0) + sum_j w_j^T (dt_j^2 Q)^-1 w_j + sum_k (z_k - C x_k)^T R^-1 (...)
 * over the present rows. J[k] (6 x NT) and d[k] describe x_k; returns theta and H^-1. */
static void batch_ls(const problem *pb, double *xs, double *Ps)
{
    static double J[NS][VMM_NX * NT], H[NT * NT], Hinv[NT * NT];
    double d[NS][6], A[36], g[NT], Li[9], Ri[9];
    vmm_real F[36], b[6];
    double theta[NT];
    int k, i, j, l, q;

    lin_F(F);
    memset(J, 0, sizeof J);
    memset(H, 0, sizeof H);
    memset(g, 0, sizeof g);
    for (i = 0; i < 6; i++) J[0][i * NT + i] = 1.0, d[0][i] = 0.0;
    for (k = 1; k < NS; k++) {
        lin_b(b, &pb->c[k - 1]);
        for (i = 0; i < VMM_NX * VMM_NX; i++) A[i] = (i % (VMM_NX + 1) == 0) + pb->dt[k] * F[i];
        for (i = 0; i < 6; i++) {
            double s = pb->dt[k] * b[i];
            for (l = 0; l < VMM_NX; l++) s += A[VMM_IJ(i, l)] * d[k - 1][l];
            d[k][i] = s;
            for (q = 0; q < NT; q++) {
                double s2 = 0;
                for (l = 0; l < VMM_NX; l++) s2 += A[VMM_IJ(i, l)] * J[k - 1][l * NT + q];
                J[k][i * NT + q] = s2;
            }
        }
        for (i = 0; i < 3; i++) J[k][(3 + i) * NT + 6 + 3 * (k - 1) + i] += 1.0;
    }
    /* prior on x_0 */
    {
        double P0c[36], rhs[6];
        for (i = 0; i < 36; i++) P0c[i] = pb->P0[i];
        dchol(P0c, 6);
        for (j = 0; j < 6; j++) { /* columns of P0^-1 */
            double e[6] = {0};
            e[j] = 1;
            dsolve(P0c, e, 6);
            for (i = 0; i < 6; i++) H[i * NT + j] += e[i];
        }
        for (i = 0; i < 6; i++) rhs[i] = pb->m0[i];
        dsolve(P0c, rhs, 6);
        for (i = 0; i < 6; i++) g[i] += rhs[i];
    }
    /* process noise priors */
    for (k = 1; k < NS; k++) {
        double Qk[9];
        for (i = 0; i < 9; i++) Qk[i] = pb->dt[k] * pb->dt[k] * pb->Q[i];
        dchol(Qk, 3);
        for (j = 0; j < 3; j++) {
            double e[3] = {0};
            e[j] = 1;
            dsolve(Qk, e, 3);
            for (i = 0; i < 3; i++) H[(6 + 3 * (k - 1) + i) * NT + 6 + 3 * (k - 1) + j] += e[i];
        }
    }
    /* measurements */
    for (k = 0; k < NS; k++) {
        int idx[3], m = 0;
        for (i = 0; i < 3; i++)
            if (pb->mask[k] & (1u << i)) idx[m++] = i;
        if (!m) continue;
        for (i = 0; i < m; i++)
            for (j = 0; j < m; j++) Li[i * m + j] = pb->R[idx[i] * 3 + idx[j]];
        dchol(Li, m);
        for (j = 0; j < m; j++) {
            double e[3] = {0};
            e[j] = 1;
            dsolve(Li, e, m);
            for (i = 0; i < m; i++) Ri[i * m + j] = e[i];
        }
        for (i = 0; i < m; i++)
            for (j = 0; j < m; j++) {
                const double w = Ri[i * m + j];
                const double *Ji = &J[k][idx[i] * NT], *Jj = &J[k][idx[j] * NT];
                double rj = pb->z[k * 3 + idx[j]] - d[k][idx[j]];
                for (l = 0; l < NT; l++) {
                    if (Ji[l] == 0) continue;
                    g[l] += Ji[l] * w * rj;
                    for (q = 0; q < NT; q++) H[l * NT + q] += Ji[l] * w * Jj[q];
                }
            }
    }
    assert_int_equal(dchol(H, NT), 0);
    memcpy(theta, g, sizeof theta);
    dsolve(H, theta, NT);
    for (j = 0; j < NT; j++) {
        double e[NT];
        memset(e, 0, sizeof e);
        e[j] = 1;
        dsolve(H, e, NT);
        for (i = 0; i < NT; i++) Hinv[i * NT + j] = e[i];
    }
    for (k = 0; k < NS; k++) {
        for (i = 0; i < 6; i++) {
            double s = d[k][i];
            for (l = 0; l < NT; l++) s += J[k][i * NT + l] * theta[l];
            VMM_STATE_AT(xs, k)[i] = s;
        }
        for (i = 0; i < 6; i++)
            for (j = 0; j < 6; j++) {
                double s = 0;
                for (l = 0; l < NT; l++) {
                    double a = J[k][i * NT + l];
                    if (a == 0) continue;
                    for (q = 0; q < NT; q++) s += a * Hinv[l * NT + q] * J[k][j * NT + q];
                }
                VMM_COV_AT(Ps, k)[VMM_IJ(i, j)] = s;
            }
    }
}

/* Runs the EKF over the problem (update at sample 0 from the prior, then predict/update),
 * storing the per-step arrays for the smoother. */
static void run_filter(const problem *pb, vmm_real *xf, vmm_real *Pf, vmm_real *xp, vmm_real *Pp, vmm_real *A)
{
    vmm_ekf ekf;
    int k;
    assert_int_equal(vmm_ekf_init(&ekf, pb->m0, pb->P0, pb->Q, pb->R), VMM_OK);
    for (k = 0; k < NS; k++) {
        if (k)
            assert_int_equal(vmm_ekf_predict(&ekf, lin_f, NULL, &pb->c[k - 1], pb->dt[k], VMM_COV_AT(A, k)),
                             VMM_OK);
        memcpy(VMM_STATE_AT(xp, k), ekf.x, VMM_NX * sizeof(vmm_real));
        memcpy(VMM_COV_AT(Pp, k), ekf.P, VMM_NX * VMM_NX * sizeof(vmm_real));
        assert_int_equal(vmm_ekf_update(&ekf, pb->z + 3 * k, pb->mask[k]), VMM_OK);
        memcpy(VMM_STATE_AT(xf, k), ekf.x, VMM_NX * sizeof(vmm_real));
        memcpy(VMM_COV_AT(Pf, k), ekf.P, VMM_NX * VMM_NX * sizeof(vmm_real));
    }
}

static void test_linear_gaussian_exact(void **state)
{
    static problem pb;
    static vmm_real xf[NS * VMM_NX], Pf[NS * VMM_NX * VMM_NX], xp[NS * VMM_NX], Pp[NS * VMM_NX * VMM_NX],
        A[NS * VMM_NX * VMM_NX];
    static vmm_real xs[NS * VMM_NX], Ps[NS * VMM_NX * VMM_NX];
    static double xb[NS * VMM_NX], Pb[NS * VMM_NX * VMM_NX];
    trng g = {0x9E3779B97F4A7C15ULL, 0, 0};
    double maxdx = 0, maxdp = 0;
    size_t kf = 999;
    int i;
    (void)state;
    make_problem(&pb, &g);
    run_filter(&pb, xf, Pf, xp, Pp, A);
    assert_int_equal(vmm_rts_smooth(xs, Ps, &kf, xf, Pf, xp, Pp, A, NS), VMM_OK);
    batch_ls(&pb, xb, Pb);
    for (i = 0; i < NS * VMM_NX; i++) {
        assert_close(xs[i], xb[i], 0, VMM_TOL(1e-9, 1e-3));
        if (fabs(xs[i] - xb[i]) > maxdx) maxdx = fabs(xs[i] - xb[i]);
    }
    for (i = 0; i < NS * VMM_NX * VMM_NX; i++) {
        assert_close(Ps[i], Pb[i], 0, VMM_TOL(1e-9, 1e-5));
        if (fabs(Ps[i] - Pb[i]) > maxdp) maxdp = fabs(Ps[i] - Pb[i]);
    }
    print_message("RTS vs batch LS: max |dx| %.3g, max |dP| %.3g\n", maxdx, maxdp);
    /* the filtered last sample is the batch solution too (no later data) */
    for (i = 0; i < VMM_NX; i++)
        assert_close(VMM_STATE_AT(xf, NS - 1)[i], VMM_STATE_AT(xb, NS - 1)[i], 0, VMM_TOL(1e-9, 1e-3));
    /* and smoothing changed something earlier (the test can fail) */
    assert_true(fabs(xs[4] - xf[4]) > 1e-6);

    /* in place gives the same numbers */
    assert_int_equal(vmm_rts_smooth(xf, Pf, NULL, xf, Pf, xp, Pp, A, NS), VMM_OK);
    assert_memory_equal(xf, xs, sizeof xs);
    assert_memory_equal(Pf, Ps, sizeof Ps);
}

static void test_rts_errors(void **state)
{
    vmm_real xf[12] = {0}, Pf[72] = {0}, xp[12] = {0}, Pp[72] = {0}, A[72] = {0}, xs[12], Ps[72];
    size_t kf = 99;
    int i;
    (void)state;
    for (i = 0; i < VMM_NX; i++)
        Pf[VMM_IJ(i, i)] = VMM_COV_AT(Pf, 1)[VMM_IJ(i, i)] = 1, VMM_COV_AT(A, 1)[VMM_IJ(i, i)] = 1;
    /* Pp of sample 1 not PD */
    assert_int_equal(vmm_rts_smooth(xs, Ps, &kf, xf, Pf, xp, Pp, A, 2), VMM_ENOTPD);
    assert_int_equal(kf, 0);
    assert_int_equal(vmm_rts_smooth(xs, Ps, &kf, xf, Pf, xp, Pp, A, 0), VMM_EINVAL);
    for (i = 0; i < VMM_NX; i++) VMM_COV_AT(Pp, 1)[VMM_IJ(i, i)] = 2;
    /* psi difference across +-pi: smoothed with the wrapped difference */
    VMM_STATE_AT(xf, 1)[VMM_PSI] = 3.1;
    VMM_STATE_AT(xp, 1)[VMM_PSI] = -3.1;
    assert_int_equal(vmm_rts_smooth(xs, Ps, &kf, xf, Pf, xp, Pp, A, 2), VMM_OK);
    /* G = Pf A^T Pp^-1 = 1/2 I; dx_psi = wrap(3.1 - -3.1) = 6.2 - 2 pi */
    assert_close(xs[2], 0.5 * (6.2 - 2 * VMM_PI_D), VMM_TOL(1e-12, 1e-4), 0);
    assert_close(Ps[0], 1 + 0.25 * (1 - 2), VMM_TOL(1e-12, 1e-6), 0);
    /* n == 1: copies */
    assert_int_equal(vmm_rts_smooth(xs, Ps, &kf, VMM_STATE_AT(xf, 1), VMM_COV_AT(Pf, 1), NULL, NULL, NULL, 1),
                     VMM_OK);
    assert_close(xs[2], xf[8], 0, 0);
}

/* vmm_filter_run keeps only x and the packed P of each filtered sample and recomputes every
 * prediction and transition in the backward pass. Reference: the same EKF (the same start,
 * vmm_filter_start) keeping every prior x-, P- and transition A, then vmm_rts_smooth over the
 * full arrays. Equal to the last bit, Euler and RK4, with missing measurements and a gap. */
static void test_filter_run_recomputes_priors_exactly(void **state)
{
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_err err;
    zz_opts o;
    zz_run r;
    int mode;
    (void)state;
    assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
    assert_int_equal(vmm_params_read(&model, &ship, "data/wpcc_mavmm.params", &err), 0);
    assert_int_equal(vmm_system_init(&sys, &ship, &model, VMM_THRUST_GIVEN), VMM_OK);
    zz_default(&o);
    o.duration = 20;
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    /* missing elements and a sample with none, and a 0.05 s gap (one sample dropped) */
    r.z[3 * 100] = NAN;
    r.z[3 * 200 + 1] = r.z[3 * 200 + 2] = NAN;
    r.z[3 * 300] = r.z[3 * 300 + 1] = r.z[3 * 300 + 2] = NAN;
    memmove(&r.t[400], &r.t[401], (r.n - 401) * sizeof r.t[0]);
    memmove(&r.z[3 * 400], &r.z[3 * 401], (r.n - 401) * 3 * sizeof r.z[0]);
    memmove(&r.c[400], &r.c[401], (r.n - 401) * sizeof r.c[0]);
    r.n--;
    for (mode = 0; mode < 2; mode++) {
        const size_t n = r.n;
        vmm_filter_settings s;
        vmm_filter_result res;
        vmm_real *xf = malloc(n * VMM_NX * sizeof *xf), *Pf = malloc(n * VMM_NX * VMM_NX * sizeof *Pf);
        vmm_real *xp = malloc(n * VMM_NX * sizeof *xp), *Pp = malloc(n * VMM_NX * VMM_NX * sizeof *Pp);
        vmm_real *A = malloc(n * VMM_NX * VMM_NX * sizeof *A), P[VMM_NX * VMM_NX];
        vmm_ekf ekf;
        size_t k, i;
        assert_non_null(xf);
        assert_non_null(Pf);
        assert_non_null(xp);
        assert_non_null(Pp);
        assert_non_null(A);
        vmm_filter_settings_default(&s);
        s.rk4 = mode;
        s.keep_cov = 1;
        assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, n, vmm_system_f, &sys, &s, &err), 0);
        assert_int_equal(vmm_filter_start(&ekf, r.t, r.z, n, &s, res.h, &err), 0);
        for (k = 0; k < n; k++) {
            vmm_real zk[3];
            unsigned mask = 0;
            vmm_status st;
            for (i = 0; i < 3; i++) {
                zk[i] = isfinite(r.z[3 * k + i]) ? (vmm_real)r.z[3 * k + i] : 0;
                if (isfinite(r.z[3 * k + i])) mask |= 1u << i;
            }
            if (k)
                assert_int_equal(vmm_ekf_predict(&ekf, vmm_system_f, &sys, &r.c[k - 1],
                                                 (vmm_real)(r.t[k] - r.t[k - 1]), VMM_COV_AT(A, k)),
                                 VMM_OK);
            memcpy(VMM_STATE_AT(xp, k), ekf.x, sizeof ekf.x);
            memcpy(VMM_COV_AT(Pp, k), ekf.P, sizeof ekf.P);
            st = vmm_ekf_update(&ekf, zk, mask);
            assert_true(st == VMM_OK || st == VMM_EREJECTED);
            memcpy(VMM_STATE_AT(xf, k), ekf.x, sizeof ekf.x);
            memcpy(VMM_COV_AT(Pf, k), ekf.P, sizeof ekf.P);
        }
        assert_int_equal(vmm_rts_smooth(xf, Pf, NULL, xf, Pf, xp, Pp, A, n), VMM_OK);
        assert_memory_equal(res.x, xf, n * VMM_NX * sizeof *xf);
        for (k = 0; k < n; k++) {
            assert_int_equal(vmm_filter_cov(P, &res, k), 0);
            assert_memory_equal(P, VMM_COV_AT(Pf, k), sizeof P);
            for (i = 0; i < VMM_NX; i++)
                assert_true(VMM_STATE_AT(res.Pdiag, k)[i] == VMM_COV_AT(Pf, k)[VMM_IJ(i, i)]);
        }
        assert_int_equal(vmm_filter_cov(P, &res, n), -1);
        vmm_filter_result_free(&res);
        s.keep_cov = 0;
        assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, n, vmm_system_f, &sys, &s, &err), 0);
        assert_null(res.Pup);
        assert_int_equal(vmm_filter_cov(P, &res, 0), -1);
        assert_memory_equal(res.x, xf, n * VMM_NX * sizeof *xf);
        vmm_filter_result_free(&res);
        free(xf);
        free(Pf);
        free(xp);
        free(Pp);
        free(A);
    }
    zz_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_gaussian_exact),
        cmocka_unit_test(test_rts_errors),
        cmocka_unit_test(test_filter_run_recomputes_priors_exactly),
    };
    return cmocka_run_group_tests_name("rts", tests, NULL, NULL);
}
