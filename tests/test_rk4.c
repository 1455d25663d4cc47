/* RK4: fourth-order convergence on a linear ODE with a closed-form solution, and a straight-line
 * run of the wPCC MAVMM at its equilibrium thrust (computed by hand from X_D' = 0). */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include "vmm/rk4.h"
#include "vmm/model.h"
#include "vmm/system.h"
#include "core_fixtures.h"

/* x0' = x1, x1' = -w^2 x0 (oscillator); psi' = -a psi; u' = c.delta; v' = t-free 0; r' = -r. */
typedef struct osc {
    double w, a;
} osc;
static vmm_status osc_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                        const vmm_controls *c)
{
    const osc *o = (const osc *)ctx;
    (void)dfdx;
    xdot[0] = x[1];
    xdot[1] = (vmm_real)(-o->w * o->w) * x[0];
    xdot[2] = (vmm_real)(-o->a) * x[2];
    xdot[3] = c->delta;
    xdot[4] = 0;
    xdot[5] = -x[5] * x[5]; /* r' = -r^2: r(t) = r0 / (1 + r0 t) */
    return VMM_OK;
}

static double run_err(double h, double tend)
{
    osc o = {2.0, 0.7};
    vmm_controls c = {0.3, 0, 0};
    vmm_real x[6] = {1, 0, 1, 0, 5, 1};
    int n = (int)floor(tend / h + 0.5), k;
    double t, e = 0, ref[6];
    for (k = 0; k < n; k++) assert_int_equal(vmm_rk4_step(x, osc_f, &o, x, &c, (vmm_real)h), VMM_OK);
    t = n * h;
    ref[0] = cos(o.w * t);
    ref[1] = -o.w * sin(o.w * t);
    ref[2] = exp(-o.a * t);
    ref[3] = 0.3 * t;
    ref[4] = 5;
    ref[5] = 1.0 / (1.0 + t);
    for (k = 0; k < 6; k++) e = fmax(e, fabs((double)x[k] - ref[k]));
    return e;
}

static void test_order(void **state)
{
    double e1, e2, e3;
    (void)state;
    /* float: larger steps so that the truncation error stays well above single-precision rounding */
    e1 = run_err(VMM_TOL(0.1, 0.4), 4.0);
    e2 = run_err(VMM_TOL(0.05, 0.2), 4.0);
    e3 = run_err(VMM_TOL(0.025, 0.1), 4.0);
    fprintf(stderr, "rk4 errors %.3e %.3e %.3e, ratios %.2f %.2f\n", e1, e2, e3, e1 / e2, e2 / e3);
    assert_true(e1 < VMM_TOL(1e-3, 0.1));
    assert_close(e1 / e2, 16.0, VMM_TOL(0.1, 0.2), 0);
    assert_close(e2 / e3, 16.0, VMM_TOL(0.1, 0.2), 0);
}

static void test_euler_order(void **state)
{
    osc o = {2.0, 0.7};
    vmm_controls c = {0.3, 0, 0};
    double err[2];
    int p;
    (void)state;
    for (p = 0; p < 2; p++) {
        double h = p ? 0.0005 : 0.001;
        vmm_real x[6] = {1, 0, 1, 0, 5, 1};
        int k, n = (int)(1.0 / h + 0.5);
        for (k = 0; k < n; k++) assert_int_equal(vmm_euler_step(x, osc_f, &o, x, &c, (vmm_real)h), VMM_OK);
        err[p] = fabs((double)x[2] - exp(-0.7));
    }
    assert_close(err[0] / err[1], 2.0, 0.05, 0);
}

static void test_bad_args(void **state)
{
    osc o = {1, 1};
    vmm_controls c = {0, 0, 0};
    vmm_real x[6] = {0}, y[6] = {1, 2, 3, 4, 5, 6};
    (void)state;
    assert_int_equal(vmm_rk4_step(y, osc_f, &o, x, &c, 0), VMM_EINVAL);
    assert_int_equal(vmm_rk4_step(y, osc_f, &o, x, &c, (vmm_real)-0.1), VMM_EINVAL);
    assert_int_equal(vmm_rk4_step(y, NULL, &o, x, &c, (vmm_real)0.1), VMM_EINVAL);
    assert_close(y[0], 1, 0, 0); /* unchanged on error */
}

/* wPCC MAVMM with Yu = Nu = 0 (so the straight line is an exact equilibrium) at
 * T = -(Xu + Xuu)/X_T * 1/2 rho V^2 L^2: the ship must go straight at constant speed. */
static void test_straight_line(void **state)
{
    vmm_ship s;
    vmm_model m;
    vmm_system sys;
    vmm_controls c;
    const double U = 0.96177, psi0 = 0.4, h = 0.01, tend = 30.0;
    double Teq;
    vmm_real x[6];
    int k, n = (int)(tend / h + 0.5);
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(fx_mavmm_wpcc(&m, &s), 0);
    Teq = -(-20.948e-3 + 20.124e-3) / 0.883 * 0.5 * 1000.0 * U * U * s.L * s.L;
    fprintf(stderr, "wPCC equilibrium thrust %.4f N\n", Teq);
    assert_close(Teq, 10.85, 0.002, 0); /* sec. 14: about 10.85 N holds 0.96177 m/s */
    assert_int_equal(fx_set(&m, "Yu", 0), 0);
    assert_int_equal(fx_set(&m, "Nu", 0), 0);
    assert_int_equal(vmm_system_init(&sys, &s, &m, VMM_THRUST_GIVEN), VMM_OK);
    c.delta = 0;
    c.thrust = (vmm_real)Teq;
    c.rev = 0;
    x[0] = 0;
    x[1] = 0;
    x[2] = (vmm_real)psi0;
    x[3] = (vmm_real)U;
    x[4] = 0;
    x[5] = 0;
    for (k = 0; k < n; k++) assert_int_equal(vmm_rk4_step(x, vmm_system_f, &sys, x, &c, (vmm_real)h), VMM_OK);
    assert_close(x[3], U, VMM_TOL(1e-9, 3e-4), 0);
    assert_close(x[4], 0, 0, VMM_TOL(1e-12, 1e-05));
    assert_close(x[5], 0, 0, VMM_TOL(1e-12, 1e-05));
    assert_close(x[2], psi0, VMM_TOL(1e-12, 3e-5), 0);
    assert_close(x[0], U * tend * cos(psi0), VMM_TOL(1e-9, 3e-4), 0);
    assert_close(x[1], U * tend * sin(psi0), VMM_TOL(1e-9, 3e-4), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_order),
        cmocka_unit_test(test_euler_order),
        cmocka_unit_test(test_bad_args),
        cmocka_unit_test(test_straight_line),
    };
    return cmocka_run_group_tests_name("rk4", tests, NULL, NULL);
}
