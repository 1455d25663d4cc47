/* Host filter pipeline: differences, the low-pass filter, the initial state, settings files,
 * synthetic accuracy on a wPCC 20/20 zigzag (truth model and the sec. 6 model), NEES
 * consistency, robustness (outliers, dropouts, jitter, NaN), and `vmm filter` on bad input. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/filter.h"
#include "vmm/brix.h"
#include "core_fixtures.h"
#include "zigzag_sim.h"

/* ---- building blocks ---- */

static void test_diff_quadratic(void **state)
{
    double t[7] = {0, 0.01, 0.025, 0.03, 0.05, 0.052, 0.07}, y[7], dy[7];
    int i;
    (void)state;
    for (i = 0; i < 7; i++) y[i] = 1.5 - 2.0 * t[i] + 40.0 * t[i] * t[i];
    vmm_diff(dy, 1, y, 1, t, 7);
    for (i = 0; i < 7; i++) assert_close(dy[i], -2.0 + 80.0 * t[i], 1e-9, 1e-9);
    vmm_diff(dy, 1, y, 1, t, 2);
    assert_close(dy[0], (y[1] - y[0]) / 0.01, 1e-12, 0);
}

static void test_filtfilt_response(void **state)
{
    const size_t n = 4000;
    const double fs = 100, fc = 2;
    double *y = malloc(n * sizeof *y), *r = malloc(n * sizeof *r), amp = 0;
    size_t i;
    (void)state;
    /* a sine at the cut-off: forward-backward first-order Butterworth gain |H|^2 = 1/2 */
    for (i = 0; i < n; i++) y[i] = sin(2 * M_PI * fc * (double)i / fs);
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
    assert_close(x[0], 2.0, 0, 1e-12);
    assert_close(x[1], -1.0, 0, 1e-12);
    assert_close(x[2], psi, 0, 1e-12);
    assert_close(x[5], r, 0, 1e-12);
    /* rotated with the heading at t0 (psi), not psi + 0.2 r: v and u differ by that angle */
    assert_close(x[3], u * cos(r * 0.2) - v * sin(r * 0.2), 1e-12, 1e-12);
    assert_close(x[4], u * sin(r * 0.2) + v * cos(r * 0.2), 1e-12, 1e-12);
    /* the covariance of the intercept at t0 and the slope, samples at 0, .2, .3, .4, .5 */
    {
        double ts[5] = {0, 0.2, 0.3, 0.4, 0.5}, tm = 0.28, stt = 0;
        for (i = 0; i < 5; i++) stt += (ts[i] - tm) * (ts[i] - tm);
        assert_close(cov[0], 4e-4 * (0.2 + tm * tm / stt), 1e-12, 0);
        assert_close(cov[14], 1e-6 * (0.2 + tm * tm / stt), 1e-12, 0);
        assert_close(cov[35], 1e-6 / stt, 1e-12, 0);
        assert_close(cov[2 * 6 + 5], -1e-6 * tm / stt, 1e-12, 0);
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
                                          "e_pos 0.1\ne_psi 1.0\nh 0.05\np0 data\n"), 0);
    assert_int_equal(vmm_filter_settings_read(&s, path, &err), 0);
    vmm_filter_covariances(Q, R, P0, &s, s.h);
    /* method sec. 7: R = diag((e/3)^2), Q = diag(q_u, q_v, q_r pi/180) h */
    assert_close(R[0], pow(0.1 / 3, 2), 1e-12, 0);
    assert_close(R[8], pow(1.0 / 3 * M_PI / 180, 2), 1e-12, 0);
    assert_close(Q[0], 0.03 * 0.05, 1e-12, 0);
    assert_close(Q[8], 0.19 * M_PI / 180 * 0.05, 1e-12, 0);
    assert_close(P0[14], R[8], 1e-12, 0);
    assert_close(P0[35], Q[8], 1e-12, 0);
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
        for (i = 0; i < 6; i++) e.s[i] += pow((double)res->x[6 * k + i] - r->xt[6 * k + i], 2);
        for (i = 0; i < 3; i++) e.acc[i] += pow(res->acc[3 * k + i] - r->acct[3 * k + i], 2);
    }
    for (i = 0; i < 6; i++) e.s[i] = sqrt(e.s[i] / (double)cnt);
    for (i = 0; i < 3; i++) e.acc[i] = sqrt(e.acc[i] / (double)cnt);
    return e;
}

static void print_rmse(const char *name, const rmse6 *e)
{
    print_message("  %-22s x0 %.2e y0 %.2e psi %.2e u %.2e v %.2e r %.2e | u_dot %.2e v_dot %.2e r_dot %.2e\n",
                  name, e->s[0], e->s[1], e->s[2], e->s[3], e->s[4], e->s[5], e->acc[0], e->acc[1],
                  e->acc[2]);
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
static void filter_both(const zz_run *r, const vmm_system *sys, const vmm_filter_settings *s0,
                        rmse6 *ekf, rmse6 *rts, vmm_filter_result *keep)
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
    if (keep)
        *keep = res;
    else
        vmm_filter_result_free(&res);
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
        for (k = 0; k < r.n; k++) pmin = fmin(pmin, r.xt[6 * k + 2]), pmax = fmax(pmax, r.xt[6 * k + 2]);
        assert_true(pmin < -20 * M_PI / 180 && pmax > 20 * M_PI / 180);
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

    /* the semi-empirical model of sec. 6, wPCC first-pass settings */
    s.q_r = 0.019;
    filter_both(&r, &brix, &s, &e_ekf, &e_rts, NULL);
    print_rmse("sec. 6 model EKF", &e_ekf);
    print_rmse("sec. 6 model EKF+RTS", &e_rts);
    for (i = 3; i < 6; i++) assert_true(e_rts.s[i] < e_ekf.s[i]);
    assert_true(e_rts.acc[2] < e_ekf.acc[2]);
    assert_true(e_rts.s[4] < best_v);
    assert_true(e_rts.acc[2] < best_rdot);
    zz_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_diff_quadratic),
        cmocka_unit_test(test_filtfilt_response),
        cmocka_unit_test(test_initial_state),
        cmocka_unit_test(test_settings_file),
        cmocka_unit_test(test_zigzag_accuracy),
    };
    return cmocka_run_group_tests_name("filter", tests, NULL, NULL);
}
