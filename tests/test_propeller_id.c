/* Propeller model identification (vmm/host/propeller_id.h) on synthetic data, against independent
 * references: the K_T fit recovers an exact quadratic; the K_T inversion inverts the core's
 * K_T (vmm_propeller_thrust); the wake fit recovers the coefficients of the truth propeller
 * model (the core's vmm_propeller_thrust generated the "measured" thrust); bad input gives
 * errors naming file and line; `vmm propeller` writes a ship file that reads back. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "vmm/propeller.h"
#include "vmm/host/io.h"
#include "vmm/host/propeller_id.h"

static vmm_ship kvlcc2(void)
{
    vmm_ship s;
    vmm_err err;
    if (vmm_ship_read(&s, "data/kvlcc2.ship", &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    return s;
}

static void test_kt_fit_exact(void **state)
{
    double J[7], KT[7], kt[3], se[3], rms;
    const double ref[3] = {0.31, -0.25, -0.12};
    size_t i;
    (void)state;
    for (i = 0; i < 7; i++) {
        J[i] = 0.15 * (double)i;
        KT[i] = ref[0] + ref[1] * J[i] + ref[2] * J[i] * J[i];
    }
    assert_int_equal(vmm_kt_fit(kt, se, &rms, J, KT, 7, NULL), 0);
    for (i = 0; i < 3; i++) {
        assert_close(kt[i], ref[i], VMM_TOL(1e-10, 1e-5), VMM_TOL(1e-12, 1e-6));
        assert_true(se[i] < VMM_TOL(1e-8, 1e-4));
    }
    assert_true(rms < VMM_TOL(1e-12, 1e-5));
    /* a line plus a perturbation that is itself a parabola: the fit adds its coefficients */
    {
        double J2[4] = {0, 1, 2, 3}, K2[4], b[3];
        for (i = 0; i < 4; i++) K2[i] = 1.0 + 2.0 * J2[i] + (i == 0 || i == 3 ? 0.1 : -0.1);
        assert_int_equal(vmm_kt_fit(b, NULL, NULL, J2, K2, 4, NULL), 0);
        /* parabola through (0,.1),(1,-.1),(2,-.1),(3,.1): c + bJ + aJ^2 with a = 0.1, b = -0.3, c = 0.1 */
        assert_close(b[0], 1.0 + 0.1, VMM_TOL(1e-10, 1e-5), VMM_TOL(1e-12, 1e-6));
        assert_close(b[1], 2.0 - 0.3, VMM_TOL(1e-10, 1e-5), VMM_TOL(1e-12, 1e-6));
        assert_close(b[2], 0.1, VMM_TOL(1e-10, 1e-5), VMM_TOL(1e-12, 1e-6));
    }
    {
        vmm_err err;
        double Jc[3] = {0.5, 0.5, 0.5}, Kc[3] = {0.1, 0.2, 0.3};
        assert_int_equal(vmm_kt_fit(kt, NULL, NULL, Jc, Kc, 3, &err), -1);
        assert_non_null(strstr(err.msg, "K_T fit"));
        assert_int_equal(vmm_kt_fit(kt, NULL, NULL, Jc, Kc, 2, &err), -1);
    }
}

static void test_kt_invert(void **state)
{
    const double kt[3] = {0.32419, -0.22091, -0.14905};
    double J, j;
    (void)state;
    for (j = 0.01; j < 0.95; j += 0.01) {
        double K = kt[0] + kt[1] * j + kt[2] * j * j;
        assert_int_equal(vmm_kt_invert(&J, kt, K), 0);
        assert_close(J, j, 1e-12, 1e-14);
    }
    /* K_T above kt0: J would be negative; no root */
    assert_int_equal(vmm_kt_invert(&J, kt, 0.33), -1);
    assert_true(isnan(J));
    /* K_T far below the curve's range still has its falling-branch root, beyond the data */
    assert_int_equal(vmm_kt_invert(&J, kt, -0.5), 0);
    assert_close(kt[0] + kt[1] * J + kt[2] * J * J, -0.5, 1e-12, 1e-12);
    /* linear K_T */
    {
        const double lin[3] = {0.3, -0.4, 0.0};
        assert_int_equal(vmm_kt_invert(&J, lin, 0.1), 0);
        assert_close(J, 0.5, 1e-14, 1e-15);
    }
    assert_int_equal(vmm_kt_invert(&J, kt, NAN), -1);
}

/* The core's thrust model generates the thrust; the fit must give its coefficients back. */
static void test_wake_recovers_truth(void **state)
{
    vmm_ship s = kvlcc2();
    vmm_wake_fit wf;
    vmm_wake_result wr;
    vmm_err err;
    unsigned long seed = 12345;
    int i, k;
    (void)state;
    assert_int_equal(vmm_wake_fit_init(&wf), 0);
    for (i = 0; i < 4000; i++) {
        double u, v, r, delta, rev = 10.3, w_meas, bp;
        vmm_real T, w_true, bpr;
        /* simple LCG for a spread of states */
#define RND()                                                                                                \
    ((seed = seed * 6364136223846793005UL + 1442695040888963407UL),                                          \
     (double)((seed >> 11) & 0xfffff) / 1048576.0)
        u = 0.6 + 0.6 * RND();
        v = 0.25 * (RND() - 0.5);
        r = 0.12 * (RND() - 0.5);
        delta = 0.7 * (RND() - 0.5);
        assert_int_equal(vmm_propeller_thrust(&T, NULL, &s, u, v, r, delta, rev), VMM_OK);
        assert_int_equal(vmm_propeller_wake(&w_true, &s, u, v, r, delta), VMM_OK);
        assert_int_equal(vmm_wake_measured(&w_meas, &bp, &s, u, v, r, rev, T), VMM_WAKE_USED);
        assert_close(w_meas, w_true, VMM_TOL(1e-9, 1e-5), VMM_TOL(1e-11, 1e-6));
        assert_int_equal(vmm_propeller_beta_p(&bpr, &s, u, v, r), VMM_OK);
        assert_close(bp, bpr, 0, VMM_TOL(1e-15, 1e-7));
        assert_int_equal(vmm_wake_fit_add(&wf, &s, u, v, r, delta, rev, T), VMM_WAKE_USED);
    }
    assert_int_equal(vmm_wake_fit_solve(&wr, &wf, &err), 0);
    for (k = 0; k < 4; k++) {
        assert_close(wr.c_pos[k], s.wake_pos[k], VMM_TOL(1e-8, 1e-3), VMM_TOL(1e-10, 1e-4));
        assert_close(wr.c_neg[k], s.wake_neg[k], VMM_TOL(1e-8, 1e-3), VMM_TOL(1e-10, 1e-4));
    }
    assert_int_equal(wr.n_pos + wr.n_neg, 4000);
    assert_true(wr.n_pos > 1000 && wr.n_neg > 1000);
    assert_true(wr.rms_pos < VMM_TOL(1e-9, 2e-3) && wr.rms_neg < VMM_TOL(1e-9, 2e-3));
}

static void test_wake_skips(void **state)
{
    vmm_ship s = kvlcc2();
    vmm_wake_fit wf;
    vmm_wake_result wr;
    vmm_err err;
    double w, bp;
    (void)state;
    assert_int_equal(vmm_wake_measured(&w, &bp, &s, 1.0, 0, 0, 0.0, 40), VMM_WAKE_SKIP_REV);
    assert_int_equal(vmm_wake_measured(&w, &bp, &s, 1.0, 0, 0, 10, -1), VMM_WAKE_SKIP_REV);
    assert_int_equal(vmm_wake_measured(&w, &bp, &s, 0.05, 0, 0, 10, 40), VMM_WAKE_SKIP_SPEED);
    assert_int_equal(vmm_wake_measured(&w, &bp, &s, NAN, 0, 0, 10, 40), VMM_WAKE_SKIP_NONFINITE);
    /* K_T,meas = 0.5 > kt0: no physical J */
    assert_int_equal(vmm_wake_measured(&w, &bp, &s, 1.0, 0, 0, 10, 0.5 * 1000 * 100 * pow(0.204, 4)),
                     VMM_WAKE_SKIP_ROOT);
    assert_true(isnan(w) && isnan(bp));
    assert_int_equal(vmm_wake_fit_init(&wf), 0);
    assert_int_equal(vmm_wake_fit_add(&wf, &s, 1.0, 0, 0, NAN, 10, 40), VMM_WAKE_SKIP_NONFINITE);
    assert_int_equal(vmm_wake_fit_solve(&wr, &wf, &err), -1);
    assert_non_null(strstr(err.msg, "too few"));
}

static void test_open_water_file_errors(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char p[512];
    vmm_open_water ow;
    vmm_err err;
    (void)state;
    snprintf(p, sizeof p, "%s/ow1.csv", dir);
    assert_int_equal(vmm_test_write(p, "J,Kt\n0,0.3\n0.5,x\n1,0.1\n"), 0);
    assert_int_equal(vmm_open_water_read(&ow, p, &err), -1);
    assert_non_null(strstr(err.msg, ":3:"));
    assert_non_null(strstr(err.msg, "Kt"));
    snprintf(p, sizeof p, "%s/ow2.csv", dir);
    assert_int_equal(vmm_test_write(p, "J,Kq\n0,0.3\n0.5,0.2\n1,0.1\n"), 0);
    assert_int_equal(vmm_open_water_read(&ow, p, &err), -1);
    assert_non_null(strstr(err.msg, "'Kt' missing"));
    snprintf(p, sizeof p, "%s/ow3.csv", dir);
    assert_int_equal(vmm_test_write(p, "J,Kt\n0,0.3\n0.5,nan\n1,0.1\n"), 0);
    assert_int_equal(vmm_open_water_read(&ow, p, &err), -1);
    assert_non_null(strstr(err.msg, ":3: column 'Kt'"));
    snprintf(p, sizeof p, "%s/ow4.csv", dir);
    assert_int_equal(vmm_test_write(p, "J,Kt\n0,0.3\n0.5,0.2\n"), 0);
    assert_int_equal(vmm_open_water_read(&ow, p, &err), -1);
    assert_non_null(strstr(err.msg, "at least 3"));
    snprintf(p, sizeof p, "%s/ow5.csv", dir);
    assert_int_equal(vmm_test_write(p, "J,KT,eta\n0,0.3,0\n0.5,0.2,0.4\n1,0.1,0.5\n"), 0);
    assert_int_equal(vmm_open_water_read(&ow, p, &err), 0);
    assert_int_equal(ow.n, 3);
    assert_close(ow.KT[1], 0.2, 0, 0);
    vmm_open_water_free(&ow);
}

/* The command on a synthetic run (thrust from the truth model, u v r used as they are). */
static void test_cli(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char run[512], ow[512], out[512], buf[8192];
    vmm_ship s = kvlcc2(), back;
    vmm_err err;
    FILE *f;
    int i, k, rc;
    (void)state;
    snprintf(run, sizeof run, "%s/syn.csv", dir);
    snprintf(ow, sizeof ow, "%s/ow.csv", dir);
    snprintf(out, sizeof out, "%s/out.ship", dir);
    f = fopen(ow, "w");
    assert_non_null(f);
    fprintf(f, "J,Kt,10Kq,Eta\n");
    for (i = 0; i < 10; i++) {
        double J = 0.1 * i;
        fprintf(f, "%.17g,%.17g,0,0\n", J, (double)s.kt[0] + (double)s.kt[1] * J + (double)s.kt[2] * J * J);
    }
    fclose(f);
    f = fopen(run, "w");
    assert_non_null(f);
    fprintf(f, "time,x0,y0,psi,u,v,r,delta,thrust,rev\n");
    for (i = 0; i < 2000; i++) {
        double t = 0.05 * i, u = 0.8 + 0.3 * cos(0.05 * t), v = 0.1 * sin(0.31 * t),
               r = 0.05 * sin(0.23 * t + 1), delta = 0.5 * sin(0.17 * t);
        vmm_real T;
        assert_int_equal(vmm_propeller_thrust(&T, NULL, &s, u, v, r, delta, 10.3), VMM_OK);
        fprintf(f, "%.17g,0,0,0,%.17g,%.17g,%.17g,%.17g,%.17g,10.3\n", t, u, v, r, delta, (double)T);
    }
    fclose(f);
    rc = vmm_test_run(buf, sizeof buf,
                      "%s propeller --ship data/kvlcc2.ship --open-water %s --as-is %s --out %s",
                      vmm_test_prog(), ow, run, out);
    if (rc != 0) print_error("%s\n", buf);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(buf, "beta_p>0"));
    assert_int_equal(vmm_ship_read(&back, out, &err), 0);
    assert_int_equal(back.has_propeller, 1);
    for (k = 0; k < 3; k++) assert_close(back.kt[k], s.kt[k], VMM_TOL(1e-9, 1e-5), VMM_TOL(1e-12, 1e-6));
    for (k = 0; k < 4; k++) {
        assert_close(back.wake_pos[k], s.wake_pos[k], VMM_TOL(1e-6, 1e-3), VMM_TOL(1e-8, 1e-4));
        assert_close(back.wake_neg[k], s.wake_neg[k], VMM_TOL(1e-6, 1e-3), VMM_TOL(1e-8, 1e-4));
    }
    assert_close(back.L, s.L, 0, 0);
    assert_close(back.x_p, s.x_p, 0, 0);
    /* errors */
    rc = vmm_test_run(buf, sizeof buf, "%s propeller --ship data/kvlcc2.ship --open-water %s --out %s",
                      vmm_test_prog(), ow, out);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(buf, "no run files"));
    rc = vmm_test_run(buf, sizeof buf,
                      "%s propeller --ship data/kvlcc2.ship --open-water %s/none.csv %s --out %s",
                      vmm_test_prog(), dir, run, out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(buf, "none.csv"));
    snprintf(run, sizeof run, "%s/nothrust.csv", dir);
    assert_int_equal(vmm_test_write(run, "time,x0,y0,psi,u,v,r,delta,rev,u_dot\n0,0,0,0,1,0,0,0,10,0\n"), 0);
    rc = vmm_test_run(buf, sizeof buf, "%s propeller --ship data/kvlcc2.ship --open-water %s %s --out %s",
                      vmm_test_prog(), ow, run, out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(buf, "thrust"));
    assert_non_null(strstr(buf, "nothrust.csv"));
    rc = vmm_test_run(buf, sizeof buf, "%s propeller --bogus", vmm_test_prog());
    assert_int_equal(rc, 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kt_fit_exact),           cmocka_unit_test(test_kt_invert),
        cmocka_unit_test(test_wake_recovers_truth),    cmocka_unit_test(test_wake_skips),
        cmocka_unit_test(test_open_water_file_errors), cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
