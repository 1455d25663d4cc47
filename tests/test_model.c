/* Model term tables: names spelled from the exponents (an independent speller here), the exact
 * published term lists of method.md sec. 4, lookup, fixed and tied terms, and the prime forces
 * against the sec. 4 formulas written out by hand. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "vmm/model.h"
#include "core_fixtures.h"

static void spell(char *buf, char dof, const vmm_monomial *e)
{
    int i;
    buf[0] = dof;
    buf[1] = '\0';
    for (i = 0; i < e->thrust; i++) strcat(buf, "thrust");
    for (i = 0; i < e->u; i++) strcat(buf, "u");
    for (i = 0; i < e->v; i++) strcat(buf, "v");
    for (i = 0; i < e->r; i++) strcat(buf, "r");
    for (i = 0; i < e->delta; i++) strcat(buf, "delta");
    if (!e->thrust && !e->u && !e->v && !e->r && !e->delta) strcat(buf, "0");
}

/* The names, space-separated, of one dof. */
static void names(char *out, const vmm_model *m, vmm_dof d)
{
    size_t k;
    char b[64];
    out[0] = '\0';
    for (k = 0; k < vmm_model_nterms(m, d); k++) {
        assert_int_equal(vmm_model_term_name(b, sizeof b, m, d, k), VMM_OK);
        if (k) strcat(out, " ");
        strcat(out, b);
    }
}

static void check_spelling(const vmm_model *m)
{
    vmm_dof d;
    size_t k, j;
    char a[64], b[64];
    for (d = VMM_DOF_X; d <= VMM_DOF_N; d++) {
        const vmm_term *t = vmm_model_terms(m, d);
        for (k = 0; k < vmm_model_nterms(m, d); k++) {
            vmm_dof d2;
            size_t k2;
            spell(b, "XYN"[d], &t[k].e);
            assert_int_equal(vmm_model_term_name(a, sizeof a, m, d, k), VMM_OK);
            assert_string_equal(a, b);
            assert_true(strlen(a) < VMM_NAME_MAX);
            assert_int_equal(vmm_model_find_term(m, a, &d2, &k2), VMM_OK);
            assert_int_equal(d2, d);
            assert_int_equal(k2, k);
            for (j = 0; j < k; j++) /* distinct monomials */
                assert_false(memcmp(&t[j].e, &t[k].e, sizeof t[k].e) == 0);
        }
    }
}

static void test_names(void **state)
{
    vmm_ship s;
    vmm_model m;
    char buf[1024];
    vmm_dof d;
    size_t k;
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_model_init(&m, VMM_LVMM, &s), VMM_OK);
    check_spelling(&m);
    names(buf, &m, VMM_DOF_X); assert_string_equal(buf, "Xu Xv Xr Xdelta");
    names(buf, &m, VMM_DOF_Y); assert_string_equal(buf, "Yu Yv Yr Ydelta");
    names(buf, &m, VMM_DOF_N); assert_string_equal(buf, "Nu Nv Nr Ndelta");
    assert_int_equal(m.linear_eom, 1);

    assert_int_equal(vmm_model_init(&m, VMM_AVMM, &s), VMM_OK);
    check_spelling(&m);
    names(buf, &m, VMM_DOF_X);
    assert_string_equal(buf, "Xu Xuu Xuuu Xvv Xrr Xvr Xdeltadelta Xudeltadelta Xvdelta Xuvdelta Xuvv "
                             "Xurr Xuvr Xrdelta Xurdelta Xthrust");
    names(buf, &m, VMM_DOF_N);
    assert_string_equal(buf, "Nv Nr Nvvv Nvvr Nrrr Nvrr Nuuv Nuur Nuv Nur Ndelta Ndeltadeltadelta Nudelta "
                             "Nuudelta Nvdeltadelta Nvvdelta Nrdeltadelta Nrrdelta Nvrdelta Nthrustdelta "
                             "Nthrust N0 Nu Nuu");
    assert_int_equal(m.nYN, 24);
    assert_int_equal(m.linear_eom, 0);

    assert_int_equal(vmm_model_init(&m, VMM_MAVMM, &s), VMM_OK);
    check_spelling(&m);
    names(buf, &m, VMM_DOF_X); assert_string_equal(buf, "Xu Xuu Xrr Xvr Xdeltadelta Xthrust");
    names(buf, &m, VMM_DOF_Y); assert_string_equal(buf, "Yv Yr Yu Yur Ydelta Ythrustdelta Ythrust Yvvdelta");
    names(buf, &m, VMM_DOF_N); assert_string_equal(buf, "Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust Nvvdelta");

    assert_int_equal(vmm_model_find_term(&m, "Xuuu", &d, &k), VMM_ENOTFOUND);
    assert_int_equal(vmm_model_find_term(&m, "Zu", &d, &k), VMM_ENOTFOUND);
    assert_int_equal(vmm_model_find_term(&m, "Xudot", &d, &k), VMM_ENOTFOUND);
    assert_int_equal(vmm_model_find_term(&m, "", &d, &k), VMM_ENOTFOUND);
    assert_int_equal(vmm_model_term_name(buf, 3, &m, VMM_DOF_X, 1), VMM_EBUFFER);
    assert_int_equal(vmm_model_term_name(buf, 4, &m, VMM_DOF_X, 1), VMM_OK);
    assert_int_equal(vmm_model_term_name(buf, sizeof buf, &m, VMM_DOF_X, 6), VMM_ERANGE);
}

static void test_kinds_and_added_masses(void **state)
{
    vmm_model_kind kd;
    vmm_ship s;
    vmm_model m;
    vmm_real *p;
    size_t i;
    (void)state;
    for (i = 0; i < 3; i++) {
        assert_int_equal(vmm_model_kind_parse(&kd, vmm_model_kind_name((vmm_model_kind)i)), VMM_OK);
        assert_int_equal(kd, (vmm_model_kind)i);
    }
    assert_string_equal(vmm_model_kind_name(VMM_MAVMM), "mavmm");
    assert_int_equal(vmm_model_kind_parse(&kd, "MAVMM"), VMM_ENOTFOUND);
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_model_init(&m, VMM_MAVMM, &s), VMM_OK);
    for (i = 0; i < VMM_N_ADDED_MASS; i++) {
        assert_int_equal(vmm_model_added_mass(&p, &m, vmm_added_mass_name(i)), VMM_OK);
        *p = (vmm_real)(i + 1);
    }
    assert_null(vmm_added_mass_name(VMM_N_ADDED_MASS));
    assert_close(m.Xudot, 1, 0, 0);
    assert_close(m.Yvdot, 2, 0, 0);
    assert_close(m.Yrdot, 3, 0, 0);
    assert_close(m.Nvdot, 4, 0, 0);
    assert_close(m.Nrdot, 5, 0, 0);
    assert_int_equal(vmm_model_added_mass(&p, &m, "Xvdot"), VMM_ENOTFOUND);
    assert_int_equal(vmm_model_init(&m, (vmm_model_kind)7, &s), VMM_EINVAL);
}

static void test_fixed_and_tied(void **state)
{
    vmm_ship s;
    vmm_model m;
    (void)state;
    /* wPCC: twin screw */
    fx_ship_wpcc(&s);
    assert_int_equal(fx_mavmm_wpcc(&m, &s), 0);
    assert_int_equal(vmm_test_flag(&m, "Xthrust"), VMM_TERM_FIXED);
    assert_close(vmm_test_coef(&m, "Xthrust"), 0.883, VMM_TOL(1e-12, 3e-5), 0);
    assert_int_equal(vmm_test_flag(&m, "Ythrust"), VMM_TERM_FIXED);
    assert_int_equal(vmm_test_flag(&m, "Nthrust"), VMM_TERM_FIXED);
    assert_int_equal(vmm_test_flag(&m, "Ydelta"), VMM_TERM_TIED);
    assert_int_equal(vmm_test_flag(&m, "Ythrustdelta"), VMM_TERM_TIED);
    assert_int_equal(vmm_test_flag(&m, "Yvvdelta"), VMM_TERM_TIED);
    assert_int_equal(vmm_test_flag(&m, "Yv"), VMM_TERM_FREE);
    assert_int_equal(vmm_test_flag(&m, "Ndelta"), VMM_TERM_FREE);
    /* Y = N / x_r', x_r' = -2.42 / 5.0146 */
    assert_close(vmm_test_coef(&m, "Ydelta"), -1.993e-3 / (-2.42 / 5.014563106796117), VMM_TOL(1e-12, 3e-5), 0);
    assert_close(vmm_test_coef(&m, "Yvvdelta"), -19.051e-3 / (-2.42 / 5.014563106796117), VMM_TOL(1e-12, 3e-5), 0);
    /* KVLCC2: single screw, Ythrust free */
    fx_ship_kvlcc2(&s);
    assert_int_equal(fx_mavmm_kvlcc2(&m, &s), 0);
    assert_int_equal(vmm_test_flag(&m, "Ythrust"), VMM_TERM_FREE);
    assert_int_equal(vmm_test_flag(&m, "Nthrust"), VMM_TERM_FREE);
    assert_close(vmm_test_coef(&m, "Xthrust"), 0.755, VMM_TOL(1e-12, 3e-5), 0);
    assert_close(vmm_test_coef(&m, "Ythrustdelta"), -391.596e-3 / (-3.5 / 7.0), VMM_TOL(1e-12, 3e-5), 0);
    /* AVMM: every Y term with delta is tied */
    assert_int_equal(vmm_model_init(&m, VMM_AVMM, &s), VMM_OK);
    {
        size_t k, ntied = 0;
        for (k = 0; k < m.nYN; k++) if (m.flagY[k] == VMM_TERM_TIED) ntied++;
        assert_int_equal(ntied, 10);
        assert_int_equal(vmm_test_flag(&m, "Ydeltadeltadelta"), VMM_TERM_TIED);
        assert_int_equal(vmm_test_flag(&m, "Yvdeltadelta"), VMM_TERM_TIED);
        assert_int_equal(vmm_test_flag(&m, "Yvvr"), VMM_TERM_FREE);
    }
    /* no ties when tie_rudder is off */
    m.tie_rudder = 0;
    m.N[10] = 5;
    m.Y[10] = 1;
    assert_int_equal(vmm_model_apply_ties(&m), VMM_OK);
    assert_close(m.Y[10], 1, 0, 0);
}

/* The sec. 4 MAVMM formulas, typed out, against vmm_model_forces. */
static void test_forces_mavmm(void **state)
{
    vmm_ship s;
    vmm_model m;
    vmm_real F[3];
    fx_rng g = {99};
    int n;
    (void)state;
    fx_ship_kvlcc2(&s);
    assert_int_equal(fx_mavmm_kvlcc2(&m, &s), 0);
    for (n = 0; n < 50; n++) {
        double b = fx_range(&g, -0.5, 0.5), u = cos(b), v = sin(b), r = fx_range(&g, -0.8, 0.8);
        double d = fx_range(&g, -0.6, 0.6), T = fx_range(&g, 0, 0.02);
        double xr = -3.5 / 7.0;
        double X = -81.415e-3 * u + 80.508e-3 * u * u - 1.406e-3 * r * r - 11.454e-3 * v * r -
                   2.719e-3 * d * d + 0.755 * T;
        double N = -7.156e-3 * v - 105.618e-3 * r + 0.063e-3 * u + 102.252e-3 * u * r - 1.274e-3 * d -
                   391.596e-3 * T * d - 32.523e-3 * T - 19.257e-3 * v * v * d;
        double Y = -24.467e-3 * v + 256.065e-3 * r - 0.119e-3 * u - 252.991e-3 * u * r +
                   -1.274e-3 / xr * d - 391.596e-3 / xr * T * d + 77.34e-3 * T - 19.257e-3 / xr * v * v * d;
        assert_int_equal(vmm_model_forces(F, &m, (vmm_real)u, (vmm_real)v, (vmm_real)r, (vmm_real)d,
                                          (vmm_real)T), VMM_OK);
        assert_close(F[0], X, VMM_TOL(1e-12, 3e-5), VMM_TOL(1e-15, 1e-7));
        assert_close(F[1], Y, VMM_TOL(1e-12, 3e-5), VMM_TOL(1e-15, 1e-7));
        assert_close(F[2], N, VMM_TOL(1e-12, 3e-5), VMM_TOL(1e-15, 1e-7));
    }
}

/* Monomial derivatives by central differences. */
static void test_monomial(void **state)
{
    vmm_monomial e = {2, 1, 3, 1, 1};
    vmm_real d[5], d2[5];
    const double p[5] = {0.9, -0.2, 0.3, 0.15, 0.01};
    double val;
    int i;
    (void)state;
    val = (double)vmm_monomial_eval(&e, 0.9, -0.2, 0.3, 0.15, 0.01, d);
    assert_close(val, 0.81 * -0.2 * 0.027 * 0.15 * 0.01, VMM_TOL(1e-12, 3e-5), 0);
    for (i = 0; i < 5; i++) {
        double pp[5], pm[5], h = VMM_TOL(1e-6, 1e-3), fp, fm;
        memcpy(pp, p, sizeof pp);
        memcpy(pm, p, sizeof pm);
        pp[i] += h;
        pm[i] -= h;
        fp = (double)vmm_monomial_eval(&e, pp[0], pp[1], pp[2], pp[3], pp[4], NULL);
        fm = (double)vmm_monomial_eval(&e, pm[0], pm[1], pm[2], pm[3], pm[4], d2);
        assert_close(d[i], (fp - fm) / ((double)(vmm_real)pp[i] - (double)(vmm_real)pm[i]), VMM_TOL(1e-6, 1e-3), VMM_TOL(1e-15, 1e-9));
    }
}

static void test_ship_check(void **state)
{
    vmm_ship s;
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_ship_check(&s), VMM_OK);
    fx_ship_kvlcc2(&s);
    assert_int_equal(vmm_ship_check(&s), VMM_OK);
    s.L = 0;
    assert_int_equal(vmm_ship_check(&s), VMM_EINVAL);
    fx_ship_kvlcc2(&s);
    s.m = -1;
    assert_int_equal(vmm_ship_check(&s), VMM_EINVAL);
    fx_ship_kvlcc2(&s);
    s.I_z = (vmm_real)NAN;
    assert_int_equal(vmm_ship_check(&s), VMM_ENONFINITE);
    fx_ship_kvlcc2(&s);
    s.CB = (vmm_real)1.2;
    assert_int_equal(vmm_ship_check(&s), VMM_EINVAL);
    fx_ship_kvlcc2(&s);
    s.D = 0;
    assert_int_equal(vmm_ship_check(&s), VMM_EINVAL);
    fx_ship_kvlcc2(&s);
    s.wake_neg[2] = (vmm_real)INFINITY;
    assert_int_equal(vmm_ship_check(&s), VMM_ENONFINITE);
    fx_ship_kvlcc2(&s);
    s.tdf = 1;
    assert_int_equal(vmm_ship_check(&s), VMM_EINVAL);
    assert_int_equal(vmm_ship_check(NULL), VMM_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_kinds_and_added_masses),
        cmocka_unit_test(test_fixed_and_tied),
        cmocka_unit_test(test_forces_mavmm),
        cmocka_unit_test(test_monomial),
        cmocka_unit_test(test_ship_check),
    };
    return cmocka_run_group_tests_name("model", tests, NULL, NULL);
}
