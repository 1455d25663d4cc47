/* KVLCC2 on the real HSVA data (../shared/data/kvlcc2_hsva; every test skips, saying so, when
 * it is absent). References: the published values of method.md sec. 5 and 14.
 *  - K_T: a quadratic least-squares fit over all 19 open-water points equals the published
 *    k0 k1 k2 to 4 decimals.
 *  - Wake, from the tank's own velocity estimates (--as-is): within 2 % / 0.02 of the published
 *    sets (this is how the published values evidently were obtained).
 */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "vmm/host/hsva.h"
#include "vmm/host/io.h"
#include "vmm/host/propeller_id.h"

static const char *const runs13[13] = {
    "Z_05_01", "Z_10_01", "Z_10_05", "Z_10_10_P", "Z_10_10_S", "Z_15_01", "Z_15_05",
    "Z_20_05", "Z_20_10_P", "Z_20_10_S", "Z_25_05", "Z_30_05", "Z_35_05",
};

#define NEED_DATA(dir)                                                                        \
    do {                                                                                      \
        if (!(dir)) {                                                                         \
            print_message("test_kvlcc2: SKIPPED: ../shared/data/kvlcc2_hsva is absent\n");   \
            skip();                                                                           \
        }                                                                                     \
    } while (0)

static vmm_ship kvlcc2_ship(void)
{
    vmm_ship s;
    vmm_err err;
    if (vmm_ship_read(&s, "data/kvlcc2.ship", &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    return s;
}

static void test_kt_published(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    char p[512];
    vmm_open_water ow;
    vmm_err err;
    double kt[3], se[3], rms;
    int k;
    (void)state;
    NEED_DATA(dir);
    snprintf(p, sizeof p, "%s/open_water_characteristics.csv", dir);
    if (vmm_open_water_read(&ow, p, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    assert_int_equal(ow.n, 19);
    assert_int_equal(vmm_kt_fit(kt, se, &rms, ow.J, ow.KT, ow.n, &err), 0);
    for (k = 0; k < 3; k++) {
        print_message("kt%d %.6f (published %.5f)\n", k, kt[k], vmm_kvlcc2_kt_published[k]);
        assert_true(fabs(kt[k] - vmm_kvlcc2_kt_published[k]) < 0.5e-4);
    }
    assert_true(rms < 2e-3);
    vmm_open_water_free(&ow);
}

static void test_wake_tank_estimates(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    vmm_ship s = kvlcc2_ship();
    vmm_wake_fit wf;
    vmm_wake_result wr;
    vmm_err err;
    int f, k;
    (void)state;
    NEED_DATA(dir);
    assert_int_equal(vmm_wake_fit_init(&wf), 0);
    for (f = 0; f < 13; f++) {
        char p[512];
        vmm_run run;
        size_t used;
        snprintf(p, sizeof p, "%s/HSVA_CPMC_KVLCC2_%s.dat", dir, runs13[f]);
        if (vmm_hsva_read(&run, p, &err) || vmm_wake_fit_add_run(&wf, &s, &run, p, &used, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        assert_int_equal(used, run.n);
        vmm_run_free(&run);
    }
    assert_int_equal(vmm_wake_fit_solve(&wr, &wf, &err), 0);
    for (k = 0; k < 4; k++) {
        print_message("C%d pos %.4f (%.4f)  neg %.4f (%.4f)\n", k + 1, wr.c_pos[k],
                      vmm_kvlcc2_wake_pos_published[k], wr.c_neg[k], vmm_kvlcc2_wake_neg_published[k]);
        assert_close(wr.c_pos[k], vmm_kvlcc2_wake_pos_published[k], 0.02, 0.002);
        assert_close(wr.c_neg[k], vmm_kvlcc2_wake_neg_published[k], 0.03, 0.002);
    }
}

/* The wake fit of the brief: from the measured thrust of the runs smoothed here (EKF + RTS with the
 * semi-empirical LVMM and the KVLCC2 first-pass covariances). Required: the published signs and
 * magnitudes of the same order (ratio 0.5..2); observed within 6 %, so 10 % + 0.005 is asserted
 * too, to catch a regression of the filter or the fit. */
static void test_wake_smoothed(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    vmm_ship s = kvlcc2_ship();
    vmm_wake_fit wf;
    vmm_wake_result wr;
    vmm_err err;
    int f, k;
    (void)state;
    NEED_DATA(dir);
    assert_int_equal(vmm_wake_fit_init(&wf), 0);
    for (f = 0; f < 13; f++) {
        char p[512];
        vmm_run run, sm;
        size_t used;
        snprintf(p, sizeof p, "%s/HSVA_CPMC_KVLCC2_%s.dat", dir, runs13[f]);
        if (vmm_hsva_read(&run, p, &err) || vmm_propeller_smooth_run(&sm, &s, &run, p, &err) ||
            vmm_wake_fit_add_run(&wf, &s, &sm, p, &used, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        assert_int_equal(sm.n, run.n);
        assert_true(vmm_run_col(&sm, "u_dot") >= 0);
        assert_int_equal(used, run.n);
        vmm_run_free(&run);
        vmm_run_free(&sm);
    }
    assert_int_equal(vmm_wake_fit_solve(&wr, &wf, &err), 0);
    for (k = 0; k < 4; k++) {
        double pp = vmm_kvlcc2_wake_pos_published[k], pn = vmm_kvlcc2_wake_neg_published[k];
        print_message("smoothed: C%d pos %.4f (%.4f)  neg %.4f (%.4f)\n", k + 1, wr.c_pos[k], pp,
                      wr.c_neg[k], pn);
        assert_true(wr.c_pos[k] / pp > 0.5 && wr.c_pos[k] / pp < 2.0);
        assert_true(wr.c_neg[k] / pn > 0.5 && wr.c_neg[k] / pn < 2.0);
        assert_close(wr.c_pos[k], pp, 0.10, 0.005);
        assert_close(wr.c_neg[k], pn, 0.10, 0.005);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kt_published),
        cmocka_unit_test(test_wake_tank_estimates),
        cmocka_unit_test(test_wake_smoothed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
