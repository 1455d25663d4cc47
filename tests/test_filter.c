/* Host filter pipeline: differences, the low-pass filter, the initial state, settings files,
 * synthetic accuracy on a wPCC 20/20 zigzag (truth model and the sec. 6 model), NEES
 * consistency, robustness (outliers, dropouts, jitter, NaN), and `vmm filter` on bad input. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/filter.h"
#include "vmm/host/lowpass.h"
#include "vmm/host/series.h"
#include "vmm/brix.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"
#include "core_fixtures.h"
#include "zigzag_sim.h"

/* ---- building blocks ---- */

static void test_diff_quadratic(void **state)
{
    double t[7] = {0, 0.01, 0.025, 0.03, 0.05, 0.052, 0.07}, y[7], dy[7];
    int i;
    (void)state;
    for (i = 0; i < 7; i++) y[i] = 1.5 - 2.0 * t[i] + 40.0 * t[i] * t[i];
    vmm_diff_span(dy, 1, y, 1, t, 7, 0);
    for (i = 0; i < 7; i++) assert_close(dy[i], -2.0 + 80.0 * t[i], 1e-9, 1e-9);
    vmm_diff_span(dy, 1, y, 1, t, 2, 0);
    assert_close(dy[0], (y[1] - y[0]) / 0.01, 1e-12, 0);
}

/* The windowed difference: on an exactly representable grid (dt = 1/8 s) a symmetric window
 * of +-span/2 differentiates a parabola exactly inside (2 t); at the ends it is the secant from
 * the end sample to the window's edge (t_a + t_b); a straight line on an uneven grid is exact
 * everywhere. The time check names its sample in err.sample. */
static void test_diff_span_window(void **state)
{
    double t[21], y[21], dy[21], tu[7] = {0, 0.01, 0.025, 0.03, 0.05, 0.052, 0.07};
    vmm_err err = VMM_ERR_INIT;
    int i;
    (void)state;
    for (i = 0; i < 21; i++) {
        t[i] = 0.125 * i;
        y[i] = t[i] * t[i];
    }
    vmm_diff_span(dy, 1, y, 1, t, 21, 0.5); /* +-0.25 s: two samples each side */
    for (i = 2; i < 19; i++) assert_close(dy[i], 2 * t[i], 1e-12, 1e-12);
    assert_close(dy[0], t[2] + t[0], 1e-12, 1e-12);
    assert_close(dy[1], t[3] + t[0], 1e-12, 1e-12);
    assert_close(dy[20], t[20] + t[18], 1e-12, 1e-12);
    vmm_diff_span(dy, 1, y, 1, t, 21, 0.01); /* narrower than dt: the neighbours */
    for (i = 1; i < 20; i++) assert_close(dy[i], 2 * t[i], 1e-12, 1e-12);
    for (i = 0; i < 7; i++) y[i] = 1.0 + 3.0 * tu[i];
    vmm_diff_span(dy, 1, y, 1, tu, 7, 0.03);
    for (i = 0; i < 7; i++) assert_close(dy[i], 3.0, 1e-9, 1e-9);
    /* three interleaved series at once: each the same bits as its own call, windowed and not,
       on uneven times (and n = 1, 2) */
    {
        double y3[21 * 3], d3[21 * 3], d1[21];
        size_t nn[4] = {21, 2, 1, 3};
        int j, s, q;
        for (i = 0; i < 21; i++) {
            t[i] = 0.125 * i + 0.01 * (i % 3);
            for (j = 0; j < 3; j++) y3[3 * i + j] = sin((1 + j) * t[i]) + j;
        }
        for (q = 0; q < 4; q++)
            for (s = 0; s < 3; s++) {
                const double span = s == 0 ? 0 : s == 1 ? 0.5 : 0.01;
                vmm_diff_span_m(d3, 3, y3, 3, 3, t, nn[q], span);
                for (j = 0; j < 3; j++) {
                    vmm_diff_span(d1, 1, y3 + j, 3, t, nn[q], span);
                    for (i = 0; i < (int)nn[q]; i++) assert_true(d3[3 * i + j] == d1[i]);
                }
            }
    }
    t[4] = t[3];
    assert_int_equal(vmm_check_times(t, 21, &err), -1);
    assert_int_equal(err.sample, 4);
    assert_non_null(strstr(err.msg, "sample 4"));
}

static void test_filtfilt_response(void **state)
{
    const size_t n = 4000;
    const double fs = 100, fc = 2;
    double *y = malloc(n * sizeof *y), *r = malloc(n * sizeof *r), amp = 0;
    size_t i;
    (void)state;
    /* a sine at the cut-off: forward-backward first-order Butterworth gain |H|^2 = 1/2 */
    for (i = 0; i < n; i++) y[i] = sin(2 * VMM_PI_D * fc * (double)i / fs);
    assert_int_equal(vmm_lowpass_filtfilt(y, n, fs, fc), 0);
    for (i = 1000; i < 3000; i++) amp = fmax(amp, fabs(y[i]));
    assert_close(amp, 0.5, 2e-3, 0);
    /* zero phase: the peak stays where it was (sample 1000 + k*50 + 12.5) */
    assert_true(fabs(y[1012] - y[1013]) < 0.01);
    /* a ramp passes unchanged (odd extension, unity DC gain, zero phase) */
    for (i = 0; i < n; i++) r[i] = y[i] = 3.0 + 0.2 * (double)i / fs;
    assert_int_equal(vmm_lowpass_filtfilt(y, n, fs, fc), 0);
    for (i = 0; i < n; i++) assert_close(y[i], r[i], 0, 1e-6);
    assert_int_equal(vmm_lowpass_filtfilt(y, n, fs, 60), -1);
    free(y);
    free(r);
}

static void test_initial_state(void **state)
{
    double t[8], z[24], cov[36];
    vmm_real x[6], R[9] = {4e-4, 0, 0, 0, 9e-4, 0, 0, 0, 1e-6};
    const double psi = 0.3, u = 1.1, v = -0.2, r = 0.05;
    int i;
    vmm_err err;
    (void)state;
    for (i = 0; i < 8; i++) {
        double ps = psi + r * 0.1 * i;
        t[i] = 0.1 * i;
        /* straight line in earth axes with the body velocity at the mean heading */
        z[3 * i + 0] = 2.0 + (u * cos(psi + r * 0.2) - v * sin(psi + r * 0.2)) * t[i];
        z[3 * i + 1] = -1.0 + (u * sin(psi + r * 0.2) + v * cos(psi + r * 0.2)) * t[i];
        z[3 * i + 2] = ps;
    }
    z[3 * 1 + 1] = NAN; /* sample 1 incomplete: skipped, the fit uses 0, 2, 3, 4, 5 */
    assert_int_equal(vmm_filter_initial_state(x, cov, t, z, 8, 5, R, &err), 0);
    assert_close(x[0], 2.0, 0, VMM_TOL(1e-12, 1e-6));
    assert_close(x[1], -1.0, 0, VMM_TOL(1e-12, 1e-6));
    assert_close(x[2], psi, 0, VMM_TOL(1e-12, 1e-6));
    assert_close(x[5], r, 0, VMM_TOL(1e-12, 1e-6));
    /* rotated with the heading at t0 (psi), not psi + 0.2 r: v and u differ by that angle */
    assert_close(x[3], u * cos(r * 0.2) - v * sin(r * 0.2), VMM_TOL(1e-12, 1e-6), VMM_TOL(1e-12, 1e-6));
    assert_close(x[4], u * sin(r * 0.2) + v * cos(r * 0.2), VMM_TOL(1e-12, 1e-6), VMM_TOL(1e-12, 1e-6));
    /* the covariance of the intercept at t0 and the slope, samples at 0, .2, .3, .4, .5 */
    {
        double ts[5] = {0, 0.2, 0.3, 0.4, 0.5}, tm = 0.28, stt = 0;
        for (i = 0; i < 5; i++) stt += (ts[i] - tm) * (ts[i] - tm);
        assert_close(cov[0], 4e-4 * (0.2 + tm * tm / stt), VMM_TOL(1e-12, 1e-6), 0);
        assert_close(cov[14], 1e-6 * (0.2 + tm * tm / stt), VMM_TOL(1e-12, 1e-6), 0);
        assert_close(cov[35], 1e-6 / stt, VMM_TOL(1e-12, 1e-6), 0);
        assert_close(cov[VMM_IJ(VMM_PSI, VMM_R)], -1e-6 * tm / stt, VMM_TOL(1e-12, 1e-6), 0);
    }
    for (i = 0; i < 24; i++) z[i] = NAN;
    z[0] = z[1] = z[2] = 0;
    assert_int_equal(vmm_filter_initial_state(x, cov, t, z, 8, 5, R, &err), -1);
}

static void test_settings_file(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char path[256];
    vmm_filter_settings s;
    vmm_real Q[9], R[9], P0[36];
    vmm_err err;
    (void)state;
    snprintf(path, sizeof path, "%s/s.txt", dir);
    vmm_filter_settings_default(&s);
    assert_int_equal(vmm_test_write(path, "# KVLCC2 first pass\nq_u 0.03\nq_v 0.03\nq_r 0.19\n"
                                          "e_pos 0.1\ne_psi 1.0\nh 0.05\np0 data\n"),
                     0);
    assert_int_equal(vmm_filter_settings_read(&s, path, &err), 0);
    vmm_filter_covariances(Q, R, P0, &s, s.h);
    /* method sec. 7: R = diag((e/3)^2), Q = diag(q_u, q_v, q_r pi/180) h */
    assert_close(R[0], pow(0.1 / 3, 2), VMM_TOL(1e-12, 1e-6), 0);
    assert_close(R[8], pow(1.0 / 3 * VMM_PI_D / 180, 2), VMM_TOL(1e-12, 1e-6), 0);
    assert_close(Q[0], 0.03 * 0.05, VMM_TOL(1e-12, 1e-6), 0);
    assert_close(Q[8], 0.19 * VMM_PI_D / 180 * 0.05, VMM_TOL(1e-12, 1e-6), 0);
    assert_close(P0[14], R[8], VMM_TOL(1e-12, 1e-6), 0);
    assert_close(P0[35], Q[8], VMM_TOL(1e-12, 1e-6), 0);
    assert_int_equal(s.p0, VMM_P0_DATA);
    assert_int_equal(vmm_test_write(path, "q_u 0.03\nq_w 0.1\n"), 0);
    assert_int_equal(vmm_filter_settings_read(&s, path, &err), -1);
    assert_non_null(strstr(err.msg, ":2:"));
    assert_non_null(strstr(err.msg, "q_w"));
    assert_int_equal(vmm_test_write(path, "e_pos -1\n"), 0);
    assert_int_equal(vmm_filter_settings_read(&s, path, &err), -1);
    assert_non_null(strstr(err.msg, "e_pos"));
}

/* ---- synthetic accuracy ---- */

typedef struct rmse6 {
    double s[6], acc[3];
} rmse6;

/* RMSE of the estimate against the truth over samples [k0, n - k0). */
static rmse6 rmse(const vmm_filter_result *res, const zz_run *r, size_t k0)
{
    rmse6 e;
    size_t k, i, cnt = 0;
    memset(&e, 0, sizeof e);
    for (k = k0; k + k0 < r->n; k++, cnt++) {
        for (i = 0; i < VMM_NX; i++)
            e.s[i] += pow((double)VMM_STATE_AT(res->x, k)[i] - VMM_STATE_AT(r->xt, k)[i], 2);
        for (i = 0; i < 3; i++) e.acc[i] += pow(res->acc[3 * k + i] - r->acct[3 * k + i], 2);
    }
    for (i = 0; i < 6; i++) e.s[i] = sqrt(e.s[i] / (double)cnt);
    for (i = 0; i < 3; i++) e.acc[i] = sqrt(e.acc[i] / (double)cnt);
    return e;
}

static void print_rmse(const char *name, const rmse6 *e)
{
    print_message(
        "  %-22s x0 %.2e y0 %.2e psi %.2e u %.2e v %.2e r %.2e | u_dot %.2e v_dot %.2e r_dot %.2e\n", name,
        e->s[0], e->s[1], e->s[2], e->s[3], e->s[4], e->s[5], e->acc[0], e->acc[1], e->acc[2]);
}

static void make_truth(vmm_system *sys)
{
    vmm_ship ship;
    vmm_model model;
    fx_ship_wpcc(&ship);
    assert_int_equal(fx_mavmm_wpcc(&model, &ship), 0);
    assert_int_equal(vmm_system_init(sys, &ship, &model, VMM_THRUST_GIVEN), VMM_OK);
}

static void make_brix(vmm_system *sys)
{
    vmm_ship ship;
    vmm_model model;
    fx_ship_wpcc(&ship);
    assert_int_equal(vmm_brix(&model, &ship, VMM_XUDOT_PUBLISHED), VMM_OK);
    assert_int_equal(vmm_system_init(sys, &ship, &model, VMM_THRUST_GIVEN), VMM_OK);
}

/* Filters one run forward only and smoothed; returns the RMSEs. */
static void filter_both(const zz_run *r, const vmm_system *sys, const vmm_filter_settings *s0, rmse6 *ekf,
                        rmse6 *rts, vmm_filter_result *keep)
{
    vmm_filter_settings s = *s0;
    vmm_filter_result res;
    vmm_err err;
    size_t k0 = 50;
    s.forward_only = 1;
    if (vmm_filter_run(&res, r->t, r->z, r->c, r->n, vmm_system_f, sys, &s, &err))
        fail_msg("filter: %s", err.msg);
    *ekf = rmse(&res, r, k0);
    vmm_filter_result_free(&res);
    s.forward_only = 0;
    if (vmm_filter_run(&res, r->t, r->z, r->c, r->n, vmm_system_f, sys, &s, &err))
        fail_msg("filter: %s", err.msg);
    *rts = rmse(&res, r, k0);
    if (keep) *keep = res;
    else vmm_filter_result_free(&res);
}

static void test_zigzag_accuracy(void **state)
{
    vmm_system truth, brix;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result res;
    rmse6 e_ekf, e_rts, e_lp, best_lp = {{0}, {0}};
    double best_v_fc = 0, best_r_fc = 0, fc;
    double best_v = INFINITY, best_rdot = INFINITY;
    vmm_err err;
    int i;
    (void)state;
    make_truth(&truth);
    make_brix(&brix);
    zz_default(&o);
    assert_int_equal(zz_sim(&r, &truth, &o), 0);
    /* the manoeuvre happened: heading beyond the 20 deg triggers both ways */
    {
        double pmin = 0, pmax = 0;
        size_t k;
        for (k = 0; k < r.n; k++) {
            pmin = fmin(pmin, VMM_STATE_AT(r.xt, k)[VMM_PSI]);
            pmax = fmax(pmax, VMM_STATE_AT(r.xt, k)[VMM_PSI]);
        }
        assert_true(pmin < -20 * VMM_PI_D / 180 && pmax > 20 * VMM_PI_D / 180);
    }

    /* low-pass scan 1..10 Hz (step 0.5 Hz): the best cut-off per quantity */
    for (fc = 1.0; fc <= 10.0 + 1e-9; fc += 0.5) {
        assert_int_equal(vmm_lowpass_run(&res, r.t, r.z, r.n, fc, &err), 0);
        e_lp = rmse(&res, &r, 50);
        vmm_filter_result_free(&res);
        if (e_lp.s[4] < best_v) best_v = e_lp.s[4], best_v_fc = fc, best_lp = e_lp;
        if (e_lp.acc[2] < best_rdot) best_rdot = e_lp.acc[2], best_r_fc = fc;
    }
    print_message("wPCC 20/20 zigzag, %zu samples at 100 Hz, sigma_pos 0.0167 m, sigma_psi 0.167 deg\n", r.n);
    print_message("  best low-pass: v at %.1f Hz (%.3e m/s), r_dot at %.1f Hz (%.3e rad/s^2)\n", best_v_fc,
                  best_v, best_r_fc, best_rdot);
    print_rmse("low-pass (best v)", &best_lp);

    /* the truth model, wPCC later-pass settings (method sec. 7), Euler as the method */
    vmm_filter_settings_default(&s);
    s.n_init = 50;
    s.p0 = VMM_P0_DATA;
    filter_both(&r, &truth, &s, &e_ekf, &e_rts, NULL);
    print_rmse("truth model EKF", &e_ekf);
    print_rmse("truth model EKF+RTS", &e_rts);
    for (i = 3; i < 6; i++) assert_true(e_rts.s[i] < e_ekf.s[i]);
    assert_true(e_rts.acc[2] < e_ekf.acc[2]);
    assert_true(e_rts.s[4] < best_v);
    assert_true(e_rts.acc[2] < best_rdot);

    /* the semi-empirical model of sec. 6: its model error needs a larger process noise than the
       wPCC first-pass values; 100 x (0.003, 0.003, 0.019) = (0.3, 0.3, 1.9) brings the mean
       NIS to about 3.8 (chi2(3) expects 3; with 1 x it is 67, the filter trusts a wrong model) */
    s.q_u = 0.3;
    s.q_v = 0.3;
    s.q_r = 1.9;
    filter_both(&r, &brix, &s, &e_ekf, &e_rts, NULL);
    print_rmse("sec. 6 model EKF", &e_ekf);
    print_rmse("sec. 6 model EKF+RTS", &e_rts);
    for (i = 3; i < 6; i++) assert_true(e_rts.s[i] < e_ekf.s[i]);
    assert_true(e_rts.acc[2] < e_ekf.acc[2]);
    assert_true(e_rts.s[4] < best_v);
    assert_true(e_rts.acc[2] < best_rdot);
    zz_free(&r);
}

/* ---- NEES consistency ---- */

/* Regularised lower incomplete gamma P(a, x) (series / continued fraction, Numerical Recipes). */
static double gammp(double a, double x)
{
    double gln = lgamma(a);
    if (x <= 0) return 0;
    if (x < a + 1) {
        double ap = a, sum = 1 / a, del = sum;
        int i;
        for (i = 0; i < 100000; i++) {
            ap += 1;
            del *= x / ap;
            sum += del;
            if (fabs(del) < fabs(sum) * 1e-15) break;
        }
        return sum * exp(-x + a * log(x) - gln);
    } else {
        double b = x + 1 - a, c = 1 / 1e-300, d = 1 / b, h = d;
        int i;
        for (i = 1; i < 100000; i++) {
            double an = -i * (i - a), del;
            b += 2;
            d = an * d + b;
            if (fabs(d) < 1e-300) d = 1e-300;
            c = b + an / c;
            if (fabs(c) < 1e-300) c = 1e-300;
            d = 1 / d;
            del = d * c;
            h *= del;
            if (fabs(del - 1) < 1e-15) break;
        }
        return 1 - exp(-x + a * log(x) - gln) * h;
    }
}

/* The p quantile of chi-square with k degrees of freedom, by bisection on P(k/2, x/2). */
static double chi2_quantile(double p, double k)
{
    double lo = 0, hi = k + 20 * sqrt(2 * k) + 100;
    int i;
    for (i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (gammp(0.5 * k, 0.5 * mid) < p) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

static double nees(const vmm_real *x, const vmm_real *P, const double *xt)
{
    double L[36], d[6], s = 0;
    int i, j, k;
    for (i = 0; i < 6; i++) d[i] = (double)x[i] - xt[i];
    for (j = 0; j < 6; j++) {
        double v = (double)P[VMM_IJ(j, j)];
        for (k = 0; k < j; k++) v -= L[VMM_IJ(j, k)] * L[VMM_IJ(j, k)];
        assert_true(v > 0);
        v = sqrt(v);
        L[VMM_IJ(j, j)] = v;
        for (i = j + 1; i < 6; i++) {
            double w = (double)P[VMM_IJ(i, j)];
            for (k = 0; k < j; k++) w -= L[VMM_IJ(i, k)] * L[VMM_IJ(j, k)];
            L[VMM_IJ(i, j)] = w / v;
        }
    }
    for (i = 0; i < 6; i++) {
        double w = d[i];
        for (k = 0; k < i; k++) w -= L[VMM_IJ(i, k)] * d[k];
        d[i] = w / L[VMM_IJ(i, i)];
        s += d[i] * d[i];
    }
    return s;
}

/* The truth model in the filter with RK4 propagation (the data are RK4 at h/4 substeps, so the
 * filter's model is exact to O(h^4)) and a process noise 1e-4 times the wPCC later-pass
 * values (q_u = q_v = 3e-7, q_r = 1.9e-7): the model is exact, Q only keeps P well
 * conditioned. P0 from the data (the initial estimate's own covariance), n_init 50.
 * The smoothed estimation errors of one run are strongly correlated in time (Q ~ 0: the run
 * is essentially 6 initial-state unknowns), so the time-average of one run is not a
 * chi2(6N)/N variable; the test therefore averages over M independent Monte Carlo runs at a
 * fixed sample (the middle of the run): M * mean NEES ~ chi2(6M) when the filter is
 * consistent. The time-averaged NEES is printed for information. */
static void test_nees_consistency(void **state)
{
    vmm_system truth;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result res;
    vmm_err err;
    const int M = 40;
    double sum_mid = 0, sum_time = 0, lo, hi;
    int run;
    (void)state;
    make_truth(&truth);
    vmm_filter_settings_default(&s);
    s.q_u *= 1e-4;
    s.q_v *= 1e-4;
    s.q_r *= 1e-4;
    s.rk4 = 1;
    s.n_init = 50;
    s.p0 = VMM_P0_DATA;
    s.keep_cov = 1;
    for (run = 0; run < M; run++) {
        size_t k, mid;
        double a = 0;
        vmm_real Pk[VMM_NX * VMM_NX];
        zz_default(&o);
        o.duration = 20;
        o.seed = 1000 + (unsigned long long)run;
        assert_int_equal(zz_sim(&r, &truth, &o), 0);
        if (vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err))
            fail_msg("filter: %s", err.msg);
        mid = r.n / 2;
        assert_int_equal(vmm_filter_cov(Pk, &res, mid), 0);
        sum_mid += nees(VMM_STATE_AT(res.x, mid), Pk, VMM_STATE_AT(r.xt, mid));
        for (k = 0; k < r.n; k++) {
            assert_int_equal(vmm_filter_cov(Pk, &res, k), 0);
            a += nees(VMM_STATE_AT(res.x, k), Pk, VMM_STATE_AT(r.xt, k));
        }
        sum_time += a / (double)r.n;
        vmm_filter_result_free(&res);
        zz_free(&r);
    }
    lo = chi2_quantile(0.025, 6.0 * M) / M;
    hi = chi2_quantile(0.975, 6.0 * M) / M;
    /* the quantile routine against a table value: chi2(240) 2.5 % = 198.98, 97.5 % = 284.80 */
    assert_close(chi2_quantile(0.025, 240), 198.984, 0, 0.01);
    assert_close(chi2_quantile(0.975, 240), 284.802, 0, 0.01);
    print_message("NEES (truth model, RK4, q x1e-4): mean over %d runs at mid-run %.3f, 95%% interval "
                  "[%.3f, %.3f] (chi2(%d)/%d); time-averaged (information) %.3f\n",
                  M, sum_mid / M, lo, hi, VMM_NX * M, M, sum_time / M);
    assert_true(sum_mid / M > lo && sum_mid / M < hi);
}

/* ---- robustness ---- */

/* A 1 m outlier in x0 is rejected by the gate, counted, and leaves the estimate as good as
 * without it; without the gate it pulls the estimate. */
static void test_outlier_gate(void **state)
{
    vmm_system truth;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result clean, gated, open;
    vmm_err err;
    const size_t ko = 2000;
    double e_clean, e_gated, e_open;
    (void)state;
    make_truth(&truth);
    zz_default(&o);
    o.duration = 30;
    assert_int_equal(zz_sim(&r, &truth, &o), 0);
    vmm_filter_settings_default(&s);
    s.n_init = 50;
    s.p0 = VMM_P0_DATA;
    s.gate = chi2_quantile(0.9999, 3); /* 21.1: about one false rejection in 10^4 */
    assert_int_equal(vmm_filter_run(&clean, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    r.z[3 * ko] += 1.0;
    assert_int_equal(vmm_filter_run(&gated, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    s.gate = 0;
    assert_int_equal(vmm_filter_run(&open, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    assert_int_equal(gated.status[ko], 1);
    assert_true(gated.n_rejected >= 1 && gated.n_rejected <= clean.n_rejected + 1);
    assert_int_equal(gated.n_rejected, clean.n_rejected + 1);
    assert_int_equal(open.n_rejected, 0);
    e_clean = fabs((double)VMM_STATE_AT(clean.x, ko)[VMM_X0] - VMM_STATE_AT(r.xt, ko)[VMM_X0]);
    e_gated = fabs((double)VMM_STATE_AT(gated.x, ko)[VMM_X0] - VMM_STATE_AT(r.xt, ko)[VMM_X0]);
    e_open = fabs((double)VMM_STATE_AT(open.x, ko)[VMM_X0] - VMM_STATE_AT(r.xt, ko)[VMM_X0]);
    print_message("x0 error at the outlier: clean %.2e, gated %.2e, no gate %.2e m (%lu rejected)\n", e_clean,
                  e_gated, e_open, gated.n_rejected);
    assert_true(e_gated < 2 * e_clean + 1e-3);
    assert_true(e_open > 3 * e_gated);
    vmm_filter_result_free(&clean);
    vmm_filter_result_free(&gated);
    vmm_filter_result_free(&open);
    zz_free(&r);
}

/* keep_pred (the smoother reads the forward pass's predictions instead of recomputing them):
 * every output bit for bit as without it, with the gate rejecting updates, missing elements
 * and RK4 propagation; acc_span gives what vmm_filter_accelerations over that span gives
 * afterwards. */
static void test_keep_pred(void **state)
{
    vmm_system truth, brix;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_err err;
    int rk4;
    (void)state;
    make_truth(&truth);
    make_brix(&brix); /* filtering with another model than the simulating one */
    zz_default(&o);
    o.duration = 20;
    assert_int_equal(zz_sim(&r, &truth, &o), 0);
    r.z[3 * 500] += 1.0;    /* an outlier for the gate */
    r.z[3 * 700 + 1] = NAN; /* a missing element */
    r.z[3 * 900 + 2] = NAN;
    vmm_filter_settings_default(&s);
    s.n_init = 50;
    s.gate = 16.27; /* chi2(3) 99.9 % */
    for (rk4 = 0; rk4 < 2; rk4++) {
        vmm_filter_result a, b;
        size_t n = r.n;
        s.rk4 = rk4;
        s.keep_pred = 0;
        s.acc_span = 0;
        assert_int_equal(vmm_filter_run(&a, r.t, r.z, r.c, n, vmm_system_f, &brix, &s, &err), 0);
        s.keep_pred = 1;
        assert_int_equal(vmm_filter_run(&b, r.t, r.z, r.c, n, vmm_system_f, &brix, &s, &err), 0);
        assert_true(a.n_rejected >= 1);
        assert_int_equal(a.n_rejected, b.n_rejected);
        assert_int_equal(a.n_predict_only, b.n_predict_only);
        assert_memory_equal(a.x, b.x, n * VMM_NX * sizeof *a.x);
        assert_memory_equal(a.Pdiag, b.Pdiag, n * VMM_NX * sizeof *a.Pdiag);
        assert_memory_equal(a.acc, b.acc, n * VMM_NV * sizeof *a.acc);
        assert_memory_equal(a.status, b.status, n);
        vmm_filter_result_free(&b);
        /* the accelerations over 0.1 s in the run = computed afterwards */
        s.acc_span = 0.1;
        assert_int_equal(vmm_filter_run(&b, r.t, r.z, r.c, n, vmm_system_f, &brix, &s, &err), 0);
        assert_int_equal(vmm_filter_accelerations(&a, 0.1), 0);
        assert_memory_equal(a.x, b.x, n * VMM_NX * sizeof *a.x);
        assert_memory_equal(a.acc, b.acc, n * VMM_NV * sizeof *a.acc);
        vmm_filter_result_free(&a);
        vmm_filter_result_free(&b);
    }
    s.acc_span = NAN;
    assert_int_equal(vmm_filter_settings_check(&s, &err), -1);
    assert_non_null(strstr(err.msg, "acc_span"));
    zz_free(&r);
}

/* 10 % dropped samples, +-30 % dt jitter and 3 % NaN elements: the filter runs through,
 * counts the predict-only steps, and stays close to the clean accuracy. */
static void test_dropouts_jitter(void **state)
{
    vmm_system truth;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result res;
    vmm_err err;
    rmse6 e_clean, e_bad;
    size_t k, ndrop = 0, i;
    (void)state;
    make_truth(&truth);
    vmm_filter_settings_default(&s);
    s.n_init = 50;
    s.p0 = VMM_P0_DATA;
    zz_default(&o);
    o.duration = 30;
    assert_int_equal(zz_sim(&r, &truth, &o), 0);
    assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    e_clean = rmse(&res, &r, 50);
    vmm_filter_result_free(&res);
    zz_free(&r);
    o.drop = 0.10;
    o.drop_elem = 0.03;
    o.jitter = 0.3;
    assert_int_equal(zz_sim(&r, &truth, &o), 0);
    for (k = 0; k < r.n; k++)
        ndrop += !isfinite(r.z[3 * k]) && !isfinite(r.z[3 * k + 1]) && !isfinite(r.z[3 * k + 2]);
    if (vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err)) fail_msg("%s", err.msg);
    for (k = 0; k < r.n * VMM_NX; k++) assert_true(isfinite((double)res.x[k]));
    for (k = 0; k < r.n * 3; k++) assert_true(isfinite(res.acc[k]));
    assert_int_equal(res.n_predict_only, ndrop);
    assert_int_equal(res.n_accepted + res.n_predict_only, r.n);
    assert_true(ndrop > r.n / 20 && ndrop < r.n / 5);
    e_bad = rmse(&res, &r, 50);
    print_rmse("clean", &e_clean);
    print_rmse("drops+jitter+NaN", &e_bad);
    for (i = 3; i < 6; i++) assert_true(e_bad.s[i] < 2.0 * e_clean.s[i]);
    assert_true(e_bad.acc[2] < 2.0 * e_clean.acc[2]);
    vmm_filter_result_free(&res);
    zz_free(&r);
}

/* ---- the command line ---- */

/* Writes a run file from a simulated run (time, x0, y0, psi, delta, thrust). */
static void write_run(const char *path, const zz_run *r)
{
    vmm_run run;
    vmm_err err;
    size_t k;
    vmm_run_init(&run);
    assert_int_equal(vmm_run_add_col(&run, "time"), 0);
    assert_int_equal(vmm_run_add_col(&run, "x0"), 1);
    assert_int_equal(vmm_run_add_col(&run, "y0"), 2);
    assert_int_equal(vmm_run_add_col(&run, "psi"), 3);
    assert_int_equal(vmm_run_add_col(&run, "delta"), 4);
    assert_int_equal(vmm_run_add_col(&run, "thrust"), 5);
    for (k = 0; k < r->n; k++) {
        double row[6] = {r->t[k],         r->z[3 * k],           r->z[3 * k + 1],
                         r->z[3 * k + 2], (double)r->c[k].delta, (double)r->c[k].thrust};
        assert_int_equal(vmm_run_append(&run, row), 0);
    }
    if (vmm_run_write(&run, path, &err)) fail_msg("%s", err.msg);
    vmm_run_free(&run);
}

/* `vmm filter` on a good run equals the library pipeline; its output has the documented
 * columns; --lowpass and --settings work. */
static void test_cli_good(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char run_path[256], out_path[256], set_path[256], out[8192];
    vmm_system truth;
    vmm_ship ship;
    vmm_model model;
    zz_opts o;
    zz_run r;
    vmm_run res_run;
    vmm_filter_settings s;
    vmm_filter_result res;
    vmm_err err;
    int rc, col;
    size_t k;
    static const char *const cols[] = {"time",  "x0",    "y0",    "psi",   "u",     "v",     "r",
                                       "u_dot", "v_dot", "r_dot", "P_x0",  "P_y0",  "P_psi", "P_u",
                                       "P_v",   "P_r",   "nis",   "delta", "thrust"};
    (void)state;
    /* the truth system as read from the data files (so the files and the fixture agree) */
    assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
    assert_int_equal(vmm_params_read(&model, &ship, "data/wpcc_mavmm.params", &err), 0);
    assert_int_equal(vmm_system_init(&truth, &ship, &model, VMM_THRUST_GIVEN), VMM_OK);
    zz_default(&o);
    o.duration = 10;
    assert_int_equal(zz_sim(&r, &truth, &o), 0);
    snprintf(run_path, sizeof run_path, "%s/run.csv", dir);
    snprintf(out_path, sizeof out_path, "%s/out.csv", dir);
    snprintf(set_path, sizeof set_path, "%s/settings.txt", dir);
    write_run(run_path, &r);
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s "
                      "--out %s --gate 30 --n-init 20",
                      vmm_test_prog(), run_path, out_path);
    print_message("%s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "accepted"));
    assert_non_null(strstr(out, "mean NIS"));
    vmm_run_init(&res_run);
    assert_int_equal(vmm_run_read(&res_run, out_path, &err), 0);
    assert_int_equal(res_run.n, r.n);
    for (k = 0; k < sizeof cols / sizeof cols[0]; k++) assert_true(vmm_run_col(&res_run, cols[k]) >= 0);
    vmm_filter_settings_default(&s);
    s.gate = 30;
    s.n_init = 20;
    assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    col = vmm_run_col(&res_run, "v");
    for (k = 0; k < r.n; k++)
        assert_close(VMM_RUN_AT(&res_run, k, col), (double)VMM_STATE_AT(res.x, k)[VMM_V], 1e-12, 1e-15);
    col = vmm_run_col(&res_run, "r_dot");
    for (k = 0; k < r.n; k++) assert_close(VMM_RUN_AT(&res_run, k, col), res.acc[3 * k + 2], 1e-12, 1e-15);
    col = vmm_run_col(&res_run, "P_r");
    for (k = 0; k < r.n; k++) {
        const double P_rr = (double)VMM_STATE_AT(res.Pdiag, k)[VMM_R];
        assert_close(VMM_RUN_AT(&res_run, k, col), P_rr, 1e-12, 0);
    }
    vmm_filter_result_free(&res);
    vmm_run_free(&res_run);

    /* a settings file, overridden by an option; --forward-only */
    assert_int_equal(vmm_test_write(set_path, "q_u 0.03\nq_v 0.03\nq_r 0.19\ne_pos 0.05\ne_psi 0.5\nrk4 1\n"),
                     0);
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s "
                      "--out %s --settings %s --q-r 0.019 --forward-only",
                      vmm_test_prog(), run_path, out_path, set_path);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "(RK4)"));
    vmm_filter_settings_default(&s);
    s.q_u = s.q_v = 0.03;
    s.q_r = 0.019;
    s.rk4 = 1;
    s.forward_only = 1;
    assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    vmm_run_init(&res_run);
    assert_int_equal(vmm_run_read(&res_run, out_path, &err), 0);
    col = vmm_run_col(&res_run, "u");
    for (k = 0; k < r.n; k++)
        assert_close(VMM_RUN_AT(&res_run, k, col), (double)VMM_STATE_AT(res.x, k)[VMM_U], 1e-12, 1e-15);
    vmm_filter_result_free(&res);
    vmm_run_free(&res_run);

    /* the low-pass baseline needs no model */
    rc = vmm_test_run(out, sizeof out, "%s filter %s --out %s --lowpass 2", vmm_test_prog(), run_path,
                      out_path);
    assert_int_equal(rc, 0);
    assert_int_equal(vmm_lowpass_run(&res, r.t, r.z, r.n, 2.0, &err), 0);
    vmm_run_init(&res_run);
    assert_int_equal(vmm_run_read(&res_run, out_path, &err), 0);
    col = vmm_run_col(&res_run, "v_dot");
    for (k = 0; k < r.n; k++) assert_close(VMM_RUN_AT(&res_run, k, col), res.acc[3 * k + 1], 1e-12, 1e-15);
    vmm_filter_result_free(&res);
    vmm_run_free(&res_run);
    zz_free(&r);
}

/* Bad input: each gives a clear error naming the row (file line) or column, exit 1..127. */
static void test_cli_bad_input(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char path[256], outp[256], out[4096];
    static const struct {
        const char *text, *expect1, *expect2;
    } cases[] = {
        {"time,x0,y0,psi,delta,thrust\n0,0,0,0,0,10\n0.01,0.01,0,0,0,10\n0.005,0.02,0,0,0,10\n", ":4",
         "time"},
        {"time,x0,y0,psi,delta,thrust\n0,0,0,0,0,10\n0.01,0.01,0,0,0,10\n0.01,0.02,0,0,0,10\n", ":4", "time"},
        {"time,x0,y0,psi,delta,thrust\n0,0,0,0,0,10\nnan,0.01,0,0,0,10\n0.02,0.02,0,0,0,10\n", ":3", "time"},
        {"time,x0,psi,delta,thrust\n0,0,0,0,10\n0.01,0.01,0,0,10\n", "y0", NULL},
        {"time,x0,y0,psi,thrust\n0,0,0,0,10\n0.01,0.01,0,0,10\n", "delta", NULL},
        {"time,x0,y0,psi,delta\n0,0,0,0,0\n0.01,0.01,0,0,0\n", "thrust", NULL},
        {"time,x0,y0,psi,delta,thrust\n0,0,0,0,0,10\n0.01,0.01,0,0,nan,10\n", ":3", "delta"},
        /* a ship at rest: the prime system is undefined, the first prediction fails */
        {"time,x0,y0,psi,delta,thrust\n0,0,0,0,0,10\n0.01,0,0,0,0,10\n0.02,0,0,0,0,10\n", ":3", "speed"},
    };
    size_t i;
    int rc;
    (void)state;
    snprintf(path, sizeof path, "%s/bad.csv", dir);
    snprintf(outp, sizeof outp, "%s/out.csv", dir);
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        assert_int_equal(vmm_test_write(path, cases[i].text), 0);
        rc = vmm_test_run(out, sizeof out,
                          "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                          "%s --out %s",
                          vmm_test_prog(), path, outp);
        print_message("case %zu: exit %d: %s", i, rc, out);
        assert_true(rc > 0 && rc < 128);
        assert_non_null(strstr(out, "bad.csv"));
        assert_non_null(strstr(out, cases[i].expect1));
        if (cases[i].expect2) assert_non_null(strstr(out, cases[i].expect2));
    }
    /* usage errors */
    rc = vmm_test_run(out, sizeof out,
                      "%s filter %s --out %s --q-u abc --ship data/wpcc.ship "
                      "--params data/wpcc_mavmm.params",
                      vmm_test_prog(), path, outp);
    assert_true(rc > 0 && rc < 128);
    assert_non_null(strstr(out, "--q-u"));
    rc = vmm_test_run(out, sizeof out, "%s filter %s --out %s --bogus", vmm_test_prog(), path, outp);
    assert_true(rc > 0 && rc < 128);
    assert_non_null(strstr(out, "--bogus"));
}

/* The heading measurement may be wrapped to (-pi, pi]: a turning circle of several full turns
 * filtered from wrapped headings gives the same estimates as from continuous ones (the
 * innovation and the smoother difference are wrapped; the state's heading stays continuous). */
static void test_wrapped_heading(void **state)
{
    vmm_system truth;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result a, b;
    vmm_err err;
    size_t k, i, nwrap = 0;
    (void)state;
    make_truth(&truth);
    zz_default(&o);
    o.trigger = 1e6; /* never reversed: a turning circle to port */
    o.rudder = 30;
    o.duration = 130; /* r ~ -0.057 rad/s: a full turn after ~115 s */
    assert_int_equal(zz_sim(&r, &truth, &o), 0);
    assert_true(VMM_STATE_AT(r.xt, r.n - 1)[VMM_PSI] < -2 * VMM_PI_D); /* more than a full turn */
    vmm_filter_settings_default(&s);
    assert_int_equal(vmm_filter_run(&a, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    for (k = 0; k < r.n; k++) {
        double p = r.z[3 * k + 2], w = p - 2 * VMM_PI_D * ceil((p - VMM_PI_D) / (2 * VMM_PI_D));
        nwrap += w != p;
        r.z[3 * k + 2] = w;
    }
    assert_true(nwrap > r.n / 2);
    assert_int_equal(vmm_filter_run(&b, r.t, r.z, r.c, r.n, vmm_system_f, &truth, &s, &err), 0);
    for (k = 0; k < r.n; k++) {
        for (i = 0; i < VMM_NX; i++)
            assert_close(VMM_STATE_AT(b.x, k)[i], VMM_STATE_AT(a.x, k)[i], 0, VMM_TOL(1e-9, 1e-3));
        assert_close(VMM_STATE_AT(b.x, k)[VMM_PSI], VMM_STATE_AT(r.xt, k)[VMM_PSI], 0, VMM_TOL(0.01, 0.02));
    }
    assert_int_equal(b.n_accepted, a.n_accepted);
    vmm_filter_result_free(&a);
    vmm_filter_result_free(&b);
    zz_free(&r);
}

/* End to end through the command line: `vmm simulate` (the sim helper's CVODE zigzag with
 * measurement noise and the true positions in extra columns), then `vmm filter`, forward only
 * and smoothed, and the low-pass: against the run's true columns the smoother beats the EKF
 * on u, v, r and the low-pass on v. */
static void test_cli_simulate_then_filter(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char out[4096];
    const char *names[3] = {"f.csv", "e.csv", "lp.csv"};
    double e[3][6];
    int rc, j;
    size_t m, k;
    vmm_run truth, est;
    vmm_err err;
    static const char *const cols[6] = {"x0", "y0", "psi", "u", "v", "r"};
    static const char *const tcols[6] = {"x0_true", "y0_true", "psi_true", "u", "v", "r"};
    (void)state;
    rc = vmm_test_run(out, sizeof out,
                      "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                      "--manoeuvre zigzag:20/20 --duration 40 --noise-pos 0.0167 --noise-psi 0.167 --seed 7 "
                      "--out %s/zz.csv",
                      vmm_test_prog(), dir);
    if (rc != 0) fail_msg("vmm simulate: %s", out);
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                      "%s/zz.csv --out %s/f.csv && %s filter --ship data/wpcc.ship --params "
                      "data/wpcc_mavmm.params %s/zz.csv --out %s/e.csv --forward-only && %s filter "
                      "%s/zz.csv --out %s/lp.csv --lowpass 1",
                      vmm_test_prog(), dir, dir, vmm_test_prog(), dir, dir, vmm_test_prog(), dir, dir);
    print_message("%s", out);
    assert_int_equal(rc, 0);
    {
        char p[300];
        snprintf(p, sizeof p, "%s/zz.csv", dir);
        vmm_run_init(&truth);
        assert_int_equal(vmm_run_read(&truth, p, &err), 0);
    }
    for (m = 0; m < 3; m++) {
        char p[300];
        snprintf(p, sizeof p, "%s/%s", dir, names[m]);
        vmm_run_init(&est);
        assert_int_equal(vmm_run_read(&est, p, &err), 0);
        assert_int_equal(est.n, truth.n);
        for (j = 0; j < 6; j++) {
            int ce = vmm_run_col(&est, cols[j]), ct = vmm_run_col(&truth, tcols[j]);
            double sum = 0;
            size_t cnt = 0;
            assert_true(ce >= 0 && ct >= 0);
            for (k = 50; k + 50 < truth.n; k++, cnt++)
                sum += pow(VMM_RUN_AT(&est, k, ce) - VMM_RUN_AT(&truth, k, ct), 2);
            e[m][j] = sqrt(sum / (double)cnt);
        }
        vmm_run_free(&est);
    }
    vmm_run_free(&truth);
    print_message("CLI RMSE u v r: RTS %.2e %.2e %.2e, EKF %.2e %.2e %.2e, low-pass 1 Hz %.2e %.2e %.2e\n",
                  e[0][3], e[0][4], e[0][5], e[1][3], e[1][4], e[1][5], e[2][3], e[2][4], e[2][5]);
    for (j = 3; j < 6; j++) assert_true(e[0][j] < e[1][j]);
    assert_true(e[0][4] < e[2][4]);
    for (j = 0; j < 2; j++) assert_true(e[0][j] < 0.0167); /* better than one measurement */
}

/* --thrust-from-rev: a KVLCC2 zigzag simulated at a constant rev (the propeller model of sec. 5
 * gives the thrust), the thrust column removed: the filter predicts the thrust from rev; without
 * the option the missing thrust column is an error naming it. */
static void test_cli_thrust_from_rev(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char out[4096], p[300];
    vmm_run full, cut, est;
    vmm_err err;
    size_t k, j;
    int rc, keep[32], nk = 0, cu, ct;
    double sum = 0;
    (void)state;
    rc = vmm_test_run(out, sizeof out,
                      "%s simulate --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                      "--manoeuvre zigzag:20/20 --rev 10 --duration 25 --noise-pos 0.0167 --noise-psi 0.167 "
                      "--out %s/kv.csv",
                      vmm_test_prog(), dir);
    if (rc != 0) fail_msg("vmm simulate: %s", out);
    snprintf(p, sizeof p, "%s/kv.csv", dir);
    vmm_run_init(&full);
    assert_int_equal(vmm_run_read(&full, p, &err), 0);
    assert_true(vmm_run_col(&full, "rev") >= 0 && vmm_run_col(&full, "thrust") >= 0);
    vmm_run_init(&cut);
    for (j = 0; j < full.ncol; j++)
        if (strcmp(full.names[j], "thrust")) {
            keep[nk++] = (int)j;
            assert_true(vmm_run_add_col(&cut, full.names[j]) >= 0);
        }
    for (k = 0; k < full.n; k++) {
        double row[32];
        int i;
        for (i = 0; i < nk; i++) row[i] = VMM_RUN_AT(&full, k, keep[i]);
        assert_int_equal(vmm_run_append(&cut, row), 0);
    }
    snprintf(p, sizeof p, "%s/kv_rev.csv", dir);
    assert_int_equal(vmm_run_write(&cut, p, &err), 0);
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                      "%s --out %s/kv_f.csv",
                      vmm_test_prog(), p, dir);
    assert_true(rc > 0 && rc < 128);
    assert_non_null(strstr(out, "'thrust'"));
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                      "%s --out %s/kv_f.csv --thrust-from-rev",
                      vmm_test_prog(), p, dir);
    print_message("%s", out);
    assert_int_equal(rc, 0);
    snprintf(p, sizeof p, "%s/kv_f.csv", dir);
    vmm_run_init(&est);
    assert_int_equal(vmm_run_read(&est, p, &err), 0);
    cu = vmm_run_col(&est, "u");
    ct = vmm_run_col(&full, "u");
    for (k = 50; k + 50 < est.n; k++) sum += pow(VMM_RUN_AT(&est, k, cu) - VMM_RUN_AT(&full, k, ct), 2);
    sum = sqrt(sum / (double)(est.n - 100));
    print_message("KVLCC2, thrust from rev: RMSE u %.2e m/s\n", sum);
    assert_true(sum < 2e-3);
    vmm_run_free(&full);
    vmm_run_free(&cut);
    vmm_run_free(&est);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_diff_quadratic),
        cmocka_unit_test(test_diff_span_window),
        cmocka_unit_test(test_filtfilt_response),
        cmocka_unit_test(test_initial_state),
        cmocka_unit_test(test_settings_file),
        cmocka_unit_test(test_zigzag_accuracy),
        cmocka_unit_test(test_nees_consistency),
        cmocka_unit_test(test_outlier_gate),
        cmocka_unit_test(test_keep_pred),
        cmocka_unit_test(test_dropouts_jitter),
        cmocka_unit_test(test_wrapped_heading),
        cmocka_unit_test(test_cli_good),
        cmocka_unit_test(test_cli_simulate_then_filter),
        cmocka_unit_test(test_cli_thrust_from_rev),
        cmocka_unit_test(test_cli_bad_input),
    };
    return cmocka_run_group_tests_name("filter", tests, NULL, NULL);
}
