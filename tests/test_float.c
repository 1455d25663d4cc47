/* test_float: the float core (Cortex-M4F build) against the double core on the same synthetic
 * run. Both cores are in this one binary: mk/float.mk compiles the core sources (src/), the firmware's wPCC
 * system (examples/firmware/wpcc.c) and tests/float_driver.c twice (with and without
 * -DVMM_REAL_FLOAT), links each set with `ld -r` and keeps only the driver's entry points
 * global (objcopy --keep-global-symbol), so the two copies of vmm_* never meet. The result
 * does not depend on REAL: the same comparison runs in `make check` and in
 * `make check REAL=float`.
 *
 * The run: 30 s of the firmware stub (wPCC MAVMM truth, 20/20 zigzag at 100 Hz, noise
 * 0.0167 m / 0.167 deg), simulated once in double; both cores filter (EKF) and smooth (RTS)
 * the same measurements with the same controls. Asserted:
 *   - float and double agree to 1e-4 relative: for each state component j,
 *     max_k |x_float - x_double| <= 1e-4 * max_k |x_double_j|, for the EKF and the RTS output;
 *   - both are right (independent reference: the truth model that generated the data): the
 *     smoothed position RMSE is below the measurement sigma, and RTS beats EKF on v and r. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "float_driver.h"
#include "vmm/config.h" /* VMM_NX and the sample slices only: the interface is double */

#define N FDRV_NMAX

static double z[N * 3], delta[N], thrust[N], truth[N * VMM_NX];
static double xf_d[N * VMM_NX], xs_d[N * VMM_NX], xf_f[N * VMM_NX], xs_f[N * VMM_NX];

static const char *const state_name[6] = {"x0", "y0", "psi", "u", "v", "r"};

/* max over k of |a - b| / max over k of |b|, component j */
static double rel_diff(const double *a, const double *b, int j)
{
    double dmax = 0, bmax = 0;
    int k;
    for (k = 0; k < N; k++) {
        double d = fabs(VMM_STATE_AT(a, k)[j] - VMM_STATE_AT(b, k)[j]);
        if (d > dmax) dmax = d;
        if (fabs(VMM_STATE_AT(b, k)[j]) > bmax) bmax = fabs(VMM_STATE_AT(b, k)[j]);
    }
    return bmax > 0 ? dmax / bmax : dmax;
}

static double rmse(const double *x, int j)
{
    double s = 0;
    int k;
    for (k = 100; k < N - 100; k++) { /* away from the start-up and the end */
        double d = VMM_STATE_AT(x, k)[j] - VMM_STATE_AT(truth, k)[j];
        s += d * d;
    }
    return sqrt(s / (N - 200));
}

static int setup(void **state)
{
    (void)state;
    assert_int_equal(vmm_fdrv_double_simulate(z, delta, thrust, truth, N), 0);
    assert_int_equal(vmm_fdrv_double_filter(xf_d, xs_d, z, delta, thrust, N), 0);
    assert_int_equal(vmm_fdrv_float_filter(xf_f, xs_f, z, delta, thrust, N), 0);
    return 0;
}

static void test_float_double_agree(void **state)
{
    int j;
    (void)state;
    for (j = 0; j < 6; j++) {
        double ef = rel_diff(xf_f, xf_d, j), es = rel_diff(xs_f, xs_d, j);
        printf("float vs double %-3s: EKF %.2e  RTS %.2e (relative to max |x|)\n", state_name[j], ef, es);
        assert_true(ef <= 1e-4);
        assert_true(es <= 1e-4);
    }
}

static void test_both_track_truth(void **state)
{
    int j;
    (void)state;
    for (j = 0; j < 6; j++)
        printf("RMSE vs truth %-3s: EKF double %.3e float %.3e | RTS double %.3e float %.3e\n", state_name[j],
               rmse(xf_d, j), rmse(xf_f, j), rmse(xs_d, j), rmse(xs_f, j));
    /* positions: better than one measurement (sigma 0.0167 m) */
    assert_true(rmse(xs_d, 0) < 0.0167 && rmse(xs_d, 1) < 0.0167);
    assert_true(rmse(xs_f, 0) < 0.0167 && rmse(xs_f, 1) < 0.0167);
    /* the smoother uses the future samples too */
    assert_true(rmse(xs_d, 4) < rmse(xf_d, 4));
    assert_true(rmse(xs_d, 5) < rmse(xf_d, 5));
    assert_true(rmse(xs_f, 4) < rmse(xf_f, 4));
    assert_true(rmse(xs_f, 5) < rmse(xf_f, 5));
}

/* The float copy really is float: its simulation of the same stub differs from double's by
 * float rounding, not zero, and stays close (a float driver linked to a double core would give
 * bit-identical numbers). */
static void test_float_copy_is_float(void **state)
{
    static double z2[N * 3], d2[N], t2[N], tr2[N * VMM_NX];
    double dmax = 0;
    int k;
    (void)state;
    assert_int_equal(vmm_fdrv_float_simulate(z2, d2, t2, tr2, 500), 0);
    for (k = 0; k < 500 * VMM_NX; k++) {
        double d = fabs(tr2[k] - truth[k]);
        if (d > dmax) dmax = d;
    }
    printf("float vs double truth simulation, 5 s: max |diff| %.3e\n", dmax);
    assert_true(dmax > 0);
    assert_true(dmax < 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_float_double_agree),
        cmocka_unit_test(test_both_track_truth),
        cmocka_unit_test(test_float_copy_is_float),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
