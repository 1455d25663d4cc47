/* Propeller thrust and wake (sec. 5) with the KVLCC2 coefficients: thrust at a hand-computed J,
 * the sign of beta_p selecting the coefficient set, and dT/d(u, v, r) by central differences. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include "vmm/propeller.h"
#include "core_fixtures.h"

static void test_hand_J(void **state)
{
    vmm_ship s;
    vmm_real T, w, bp;
    (void)state;
    fx_ship_kvlcc2(&s);
    /* straight ahead u = 1 m/s, v = r = 0, delta = 0: beta_p = 0 selects the "<= 0" set;
       w = 0.40 + 0.0514 * 1 = 0.4514; J = 1 * 0.5486 / (10 * 0.204) = 0.268921568...;
       K_T = 0.32419 - 0.22091 J - 0.14905 J^2 = 0.2540034...; T = 1000 * 100 * 0.204^4 * K_T */
    assert_int_equal(vmm_propeller_beta_p(&bp, &s, 1, 0, 0), VMM_OK);
    assert_close(bp, 0, 0, 0);
    assert_int_equal(vmm_propeller_wake(&w, &s, 1, 0, 0, 0), VMM_OK);
    assert_close(w, 0.4514, VMM_TOL(1e-14, 3e-5), 0);
    assert_int_equal(vmm_propeller_thrust(&T, NULL, &s, 1, 0, 0, 0, 10), VMM_OK);
    {
        const double J = 0.5486 / 2.04;
        const double KT = 0.32419 - 0.22091 * J - 0.14905 * J * J;
        assert_close(J, 0.26892156862745098, VMM_TOL(1e-14, 3e-5), 0);
        assert_close(KT, 0.2540034, 0, 1e-6);
        assert_close(T, 1000.0 * 100.0 * pow(0.204, 4) * KT, VMM_TOL(1e-12, 3e-5), 0);
        assert_close(T, 44.0, 0.005, 0); /* 0.204^4 = 1.7319e-3: about 44 N */
    }
    /* twin screw doubles the thrust */
    s.n_prop = 2;
    {
        vmm_real T2;
        assert_int_equal(vmm_propeller_thrust(&T2, NULL, &s, 1, 0, 0, 0, 10), VMM_OK);
        assert_close(T2, 2 * T, VMM_TOL(1e-15, 3e-5), 0);
    }
}

static void test_sets(void **state)
{
    vmm_ship s;
    vmm_real w, bp;
    const double u = 1.1, d = 0.2;
    (void)state;
    fx_ship_kvlcc2(&s);
    /* v < 0 gives beta = -atan2(v, u) > 0: the "> 0" set */
    assert_int_equal(vmm_propeller_beta_p(&bp, &s, (vmm_real)u, (vmm_real)-0.1, 0), VMM_OK);
    assert_close(bp, atan2(0.1, u), VMM_TOL(1e-14, 3e-5), 0);
    assert_int_equal(vmm_propeller_wake(&w, &s, (vmm_real)u, (vmm_real)-0.1, 0, (vmm_real)d), VMM_OK);
    assert_close(w, 0.40 - 0.1735 * d + 0.4589 * d * d - 1.8865 * bp * bp + 0.0515 * u, VMM_TOL(1e-13, 3e-5),
                 0);
    assert_int_equal(vmm_propeller_beta_p(&bp, &s, (vmm_real)u, (vmm_real)0.1, 0), VMM_OK);
    assert_true(bp < 0);
    assert_int_equal(vmm_propeller_wake(&w, &s, (vmm_real)u, (vmm_real)0.1, 0, (vmm_real)d), VMM_OK);
    assert_close(w, 0.40 - 0.1066 * d + 0.0771 * d * d + 1.2958 * bp * bp + 0.0514 * u, VMM_TOL(1e-13, 3e-5),
                 0);
    /* yaw rate alone: beta_p = -x_p r / V, x_p < 0, so r > 0 gives beta_p > 0 */
    assert_int_equal(vmm_propeller_beta_p(&bp, &s, (vmm_real)u, 0, (vmm_real)0.05), VMM_OK);
    assert_close(bp, 3.386214442013129 * 0.05 / u, VMM_TOL(1e-13, 3e-5), 0);
    assert_int_equal(vmm_propeller_wake(&w, &s, (vmm_real)u, 0, (vmm_real)0.05, 0), VMM_OK);
    assert_close(w, 0.40 - 1.8865 * bp * bp + 0.0515 * u, VMM_TOL(1e-13, 3e-5), 0);
}

static void test_dT_fd(void **state)
{
    vmm_ship s;
    fx_rng g = {77};
    int n, checked = 0;
    (void)state;
    fx_ship_kvlcc2(&s);
    for (n = 0; n < 300; n++) {
        double x[3], h[3];
        vmm_real T, dT[3], bp;
        double delta = fx_range(&g, -0.6, 0.6), rev = fx_range(&g, 4, 16);
        int j;
        x[0] = fx_range(&g, 0.2, 1.6);
        x[1] = fx_range(&g, -0.4, 0.4);
        x[2] = fx_range(&g, -0.15, 0.15);
        assert_int_equal(vmm_propeller_beta_p(&bp, &s, (vmm_real)x[0], (vmm_real)x[1], (vmm_real)x[2]),
                         VMM_OK);
        if (fabs((double)bp) < 0.02) continue;
        assert_int_equal(vmm_propeller_thrust(&T, dT, &s, (vmm_real)x[0], (vmm_real)x[1], (vmm_real)x[2],
                                              (vmm_real)delta, (vmm_real)rev),
                         VMM_OK);
        h[0] = h[1] = h[2] = VMM_TOL(1e-5, 3e-3);
        for (j = 0; j < 3; j++) {
            double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
            vmm_real Tp, Tm;
            xp[j] += h[j];
            xm[j] -= h[j];
            assert_int_equal(vmm_propeller_thrust(&Tp, NULL, &s, (vmm_real)xp[0], (vmm_real)xp[1],
                                                  (vmm_real)xp[2], (vmm_real)delta, (vmm_real)rev),
                             VMM_OK);
            assert_int_equal(vmm_propeller_thrust(&Tm, NULL, &s, (vmm_real)xm[0], (vmm_real)xm[1],
                                                  (vmm_real)xm[2], (vmm_real)delta, (vmm_real)rev),
                             VMM_OK);
            assert_close(dT[j],
                         ((double)Tp - (double)Tm) / ((double)(vmm_real)xp[j] - (double)(vmm_real)xm[j]),
                         VMM_TOL(1e-6, 3e-3), VMM_TOL(1e-6, 3e-3) * fabs((double)T));
        }
        checked++;
    }
    assert_true(checked > 250);
}

static void test_edges(void **state)
{
    vmm_ship s;
    vmm_real T, dT[3], bp;
    (void)state;
    fx_ship_kvlcc2(&s);
    assert_int_equal(vmm_propeller_thrust(&T, dT, &s, 1, 0, 0, 0, 0), VMM_OK);
    assert_close(T, 0, 0, 0);
    assert_close(dT[0], 0, 0, 0);
    assert_int_equal(vmm_propeller_thrust(&T, dT, &s, 1, 0, 0, 0, -3), VMM_OK);
    assert_close(T, 0, 0, 0);
    assert_int_equal(vmm_propeller_thrust(&T, dT, &s, 0, 0, 0, 0, 10), VMM_ESPEED);
    assert_int_equal(vmm_propeller_beta_p(&bp, &s, 0, 0, 1), VMM_ESPEED);
    assert_int_equal(vmm_propeller_thrust(&T, dT, &s, 1, 0, 0, 0, (vmm_real)NAN), VMM_ENONFINITE);
    s.has_propeller = 0;
    assert_int_equal(vmm_propeller_thrust(&T, dT, &s, 1, 0, 0, 0, 10), VMM_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hand_J),
        cmocka_unit_test(test_sets),
        cmocka_unit_test(test_dT_fd),
        cmocka_unit_test(test_edges),
    };
    return cmocka_run_group_tests_name("propeller", tests, NULL, NULL);
}
