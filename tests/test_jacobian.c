/* The analytic Jacobian df/dx of vmm_system_f against central finite differences (Richardson
 * extrapolated), relative error 1e-6, at a few hundred random states per model: LVMM, AVMM
 * with random plausible coefficients, MAVMM with the sec. 14 wPCC and KVLCC2 tables; thrust
 * given and thrust from rev (the KVLCC2 propeller model of sec. 5). */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/propeller.h"
#include "core_fixtures.h"

#define NSTATES 300
/* float: FD in single precision cannot resolve 1e-6; the step is larger there too */
#define REL_TOL VMM_TOL(1e-6, 2e-2)
#define FLOOR   VMM_TOL(1e-3, 1e-1) /* entries below FLOOR x the row's largest are compared absolutely */
#define FD_STEP VMM_TOL(1e-3, 1e-2)

typedef struct jac_stats {
    int n;
    int skipped;
    double worst;
} jac_stats;

static void fd_column(double *col, const vmm_system *sys, const vmm_real *x, const vmm_controls *c, int j,
                      double h)
{
    /* Richardson: D = (4 D(h/2) - D(h)) / 3, D(h) = (f(x+h) - f(x-h)) / 2h */
    double Dh[6], Dh2[6];
    vmm_real xp[6], xm[6], fp[6], fm[6];
    int i, pass;
    for (pass = 0; pass < 2; pass++) {
        double hh = pass == 0 ? h : 0.5 * h;
        for (i = 0; i < 6; i++) xp[i] = xm[i] = x[i];
        xp[j] = (vmm_real)(x[j] + hh);
        xm[j] = (vmm_real)(x[j] - hh);
        assert_int_equal(vmm_system_f(sys, fp, NULL, xp, c), VMM_OK);
        assert_int_equal(vmm_system_f(sys, fm, NULL, xm, c), VMM_OK);
        for (i = 0; i < 6; i++) {
            double d = ((double)fp[i] - (double)fm[i]) / ((double)xp[j] - (double)xm[j]);
            if (pass == 0) Dh[i] = d;
            else Dh2[i] = d;
        }
    }
    for (i = 0; i < 6; i++) col[i] = (4.0 * Dh2[i] - Dh[i]) / 3.0;
}

static void check_state(jac_stats *st, const vmm_system *sys, const vmm_real *x, const vmm_controls *c)
{
    vmm_real f[6], J[36];
    double Jfd[36], col[6], scale[6], rowmax[6];
    double V = sqrt((double)x[3] * x[3] + (double)x[4] * x[4]);
    int i, j;
    scale[0] = scale[1] = sys->ship.L;
    scale[2] = 1.0;
    scale[3] = scale[4] = V;
    scale[5] = V / sys->ship.L;
    assert_int_equal(vmm_system_f(sys, f, J, x, c), VMM_OK);
    { /* f with and without the Jacobian request must agree */
        vmm_real f2[6];
        assert_int_equal(vmm_system_f(sys, f2, NULL, x, c), VMM_OK);
        for (i = 0; i < 6; i++) assert_close(f2[i], f[i], VMM_TOL(1e-10, 3e-5), VMM_TOL(1e-14, 1e-07));
    }
    for (j = 0; j < 6; j++) {
        fd_column(col, sys, x, c, j, FD_STEP * scale[j]);
        for (i = 0; i < VMM_NX; i++) Jfd[VMM_IJ(i, j)] = col[i];
    }
    for (i = 0; i < 6; i++) {
        rowmax[i] = 0;
        for (j = 0; j < 6; j++) {
            double a = fabs(Jfd[VMM_IJ(i, j)]) * scale[j];
            if (a > rowmax[i]) rowmax[i] = a;
        }
    }
    for (i = 0; i < 6; i++)
        for (j = 0; j < 6; j++) {
            double a = J[VMM_IJ(i, j)], b = Jfd[VMM_IJ(i, j)];
            double den = fmax(fabs(b), FLOOR * rowmax[i] / scale[j]);
            double err = den > 0 ? fabs(a - b) / den : fabs(a - b);
            if (err > st->worst) st->worst = err;
            if (!(err <= REL_TOL)) {
                print_error("J[%d][%d] analytic %.15g fd %.15g err %.3g at x = [%g %g %g %g %g %g] "
                            "delta %g thrust %g rev %g\n",
                            i, j, a, b, err, (double)x[0], (double)x[1], (double)x[2], (double)x[3],
                            (double)x[4], (double)x[5], (double)c->delta, (double)c->thrust, (double)c->rev);
                fail();
            }
        }
    st->n++;
}

static void random_state(fx_rng *g, vmm_real *x, vmm_controls *c, const vmm_ship *s)
{
    double u, v, V;
    do {
        u = fx_range(g, -0.2, 1.6);
        v = fx_range(g, -0.5, 0.5);
        V = sqrt(u * u + v * v);
    } while (V < 0.1);
    x[0] = (vmm_real)fx_range(g, -50, 50);
    x[1] = (vmm_real)fx_range(g, -50, 50);
    x[2] = (vmm_real)fx_range(g, -3.2, 3.2);
    x[3] = (vmm_real)u;
    x[4] = (vmm_real)v;
    x[5] = (vmm_real)(fx_range(g, -1.0, 1.0) * V / s->L);
    c->delta = (vmm_real)fx_range(g, -0.6, 0.6);
    c->thrust = (vmm_real)fx_range(g, 0.0, 40.0);
    c->rev = (vmm_real)fx_range(g, 4.0, 16.0);
}

static void run_model(const char *name, const vmm_ship *s, const vmm_model *m, vmm_thrust_source ts,
                      uint64_t seed)
{
    vmm_system sys;
    jac_stats st = {0, 0, 0};
    fx_rng g;
    int tries = 0;
    g.s = seed;
    assert_int_equal(vmm_system_init(&sys, s, m, ts), VMM_OK);
    while (st.n < NSTATES) {
        vmm_real x[6];
        vmm_controls c;
        random_state(&g, x, &c, s);
        tries++;
        assert_true(tries < 10 * NSTATES);
        if (ts == VMM_THRUST_FROM_REV) {
            /* stay away from the wake switch at beta_p = 0 (the FD stencil must not straddle it) */
            vmm_real bp;
            assert_int_equal(vmm_propeller_beta_p(&bp, s, x[3], x[4], x[5]), VMM_OK);
            if (fabs((double)bp) < 0.02) {
                st.skipped++;
                continue;
            }
        }
        check_state(&st, &sys, x, &c);
    }
    fprintf(stderr, "jacobian %-22s %d states (%d skipped near beta_p = 0), worst rel err %.2e\n", name, st.n,
            st.skipped, st.worst);
}

static void random_coefs(vmm_model *m, uint64_t seed)
{
    fx_rng g;
    size_t k;
    g.s = seed;
    for (k = 0; k < m->nX; k++)
        if (m->flagX[k] == VMM_TERM_FREE) m->X[k] = (vmm_real)fx_range(&g, -0.03, 0.03);
    for (k = 0; k < m->nYN; k++) {
        if (m->flagY[k] == VMM_TERM_FREE) m->Y[k] = (vmm_real)fx_range(&g, -0.05, 0.05);
        if (m->flagN[k] == VMM_TERM_FREE) m->N[k] = (vmm_real)fx_range(&g, -0.03, 0.03);
    }
}

static void test_lvmm(void **state)
{
    vmm_ship s;
    vmm_model m;
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_brix(&m, &s, VMM_XUDOT_PHYSICAL), VMM_OK);
    random_coefs(&m, 11);
    run_model("lvmm wpcc", &s, &m, VMM_THRUST_GIVEN, 1);
    fx_ship_kvlcc2(&s); /* x_G != 0 */
    assert_int_equal(vmm_brix(&m, &s, VMM_XUDOT_PUBLISHED), VMM_OK);
    random_coefs(&m, 12);
    run_model("lvmm kvlcc2 rev", &s, &m, VMM_THRUST_FROM_REV, 2);
}

static void test_avmm(void **state)
{
    vmm_ship s;
    vmm_model m;
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_model_init(&m, VMM_AVMM, &s), VMM_OK);
    assert_int_equal(fx_added_masses(&m, &s), 0);
    random_coefs(&m, 21);
    run_model("avmm wpcc thrust", &s, &m, VMM_THRUST_GIVEN, 3);
    fx_ship_kvlcc2(&s);
    assert_int_equal(vmm_model_init(&m, VMM_AVMM, &s), VMM_OK);
    assert_int_equal(fx_added_masses(&m, &s), 0);
    random_coefs(&m, 22);
    run_model("avmm kvlcc2 thrust", &s, &m, VMM_THRUST_GIVEN, 4);
    run_model("avmm kvlcc2 rev", &s, &m, VMM_THRUST_FROM_REV, 5);
}

static void test_mavmm(void **state)
{
    vmm_ship s;
    vmm_model m;
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(fx_mavmm_wpcc(&m, &s), 0);
    run_model("mavmm wpcc thrust", &s, &m, VMM_THRUST_GIVEN, 6);
    fx_ship_kvlcc2(&s);
    assert_int_equal(fx_mavmm_kvlcc2(&m, &s), 0);
    run_model("mavmm kvlcc2 thrust", &s, &m, VMM_THRUST_GIVEN, 7);
    run_model("mavmm kvlcc2 rev", &s, &m, VMM_THRUST_FROM_REV, 8);
}

/* A custom model with the cross-flow terms the AVMM lacks (Xvvvv) and those it has (Yvvv Nvvv
 * Yvvr ...), the thrust-loaded T'v' (a Y/N pair) and T'r' (N only), a Y-only and an N-only
 * monomial (the other absent), against central differences (with the thrust from rev, T' a
 * function of u, v, r too). */
static void test_custom(void **state)
{
    static const char *const terms[] = {
        "Xu",       "Xuu",          "Xvv",          "Xrr",  "Xvr",  "Xvvvv", "Xdeltadelta",
        "Xthrust",  "Yv",           "Nv",           "Yr",   "Nr",   "Yvvv",  "Nvvv",
        "Yvvr",     "Nvvr",         "Yvrr",         "Nvrr", "Yrrr", "Nrrr",  "Ndelta",
        "Nvvdelta", "Nvdeltadelta", "Nthrustdelta", "Yur",  "Nuu",  "Ythrustv", "Nthrustv",
        "Nthrustr", NULL};
    vmm_ship s;
    vmm_model m;
    size_t i;
    (void)state;
    fx_ship_kvlcc2(&s);
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &s), VMM_OK);
    for (i = 0; terms[i]; i++) assert_int_equal(vmm_model_add_term(&m, &s, terms[i]), VMM_OK);
    assert_int_equal(fx_added_masses(&m, &s), 0);
    random_coefs(&m, 31);
    assert_true(m.X[5] != 0); /* Xvvvv */
    assert_int_equal(vmm_model_apply_ties(&m), VMM_OK);
    run_model("custom kvlcc2 thrust", &s, &m, VMM_THRUST_GIVEN, 9);
    run_model("custom kvlcc2 rev", &s, &m, VMM_THRUST_FROM_REV, 10);
}

/* Guards: zero speed, NaN state, from-rev without a propeller model. */
static void test_guards(void **state)
{
    vmm_ship s;
    vmm_model m;
    vmm_system sys;
    vmm_real x[6] = {0, 0, 0, 0, 0, 0.1}, f[6], J[36];
    vmm_controls c = {0.1, 10, 10};
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(fx_mavmm_wpcc(&m, &s), 0);
    assert_int_equal(vmm_system_init(&sys, &s, &m, VMM_THRUST_FROM_REV), VMM_EINVAL);
    assert_int_equal(vmm_system_init(&sys, &s, &m, VMM_THRUST_GIVEN), VMM_OK);
    assert_int_equal(vmm_system_f(&sys, f, J, x, &c), VMM_ESPEED);
    x[3] = (vmm_real)(0.5 * VMM_MIN_SPEED);
    assert_int_equal(vmm_system_f(&sys, f, NULL, x, &c), VMM_ESPEED);
    x[3] = 1;
    x[4] = (vmm_real)NAN;
    assert_int_equal(vmm_system_f(&sys, f, J, x, &c), VMM_ENONFINITE);
    x[4] = 0;
    c.thrust = (vmm_real)INFINITY;
    assert_int_equal(vmm_system_f(&sys, f, J, x, &c), VMM_ENONFINITE);
    c.thrust = 10;
    assert_int_equal(vmm_system_f(&sys, f, J, x, &c), VMM_OK);
    /* a singular mass matrix is refused */
    m.Xudot = sys.m_p;
    assert_int_equal(vmm_system_init(&sys, &s, &m, VMM_THRUST_GIVEN), VMM_ESINGULAR);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lvmm),   cmocka_unit_test(test_avmm),   cmocka_unit_test(test_mavmm),
        cmocka_unit_test(test_custom), cmocka_unit_test(test_guards),
    };
    return cmocka_run_group_tests_name("jacobian", tests, NULL, NULL);
}
