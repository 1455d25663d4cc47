/* Model term tables: names spelled from the exponents (an independent speller here), the exact
 * published term lists of method.md sec. 4, lookup, fixed and tied terms, and the prime forces
 * against the sec. 4 formulas written out by hand. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "vmm/model.h"
#include "vmm/system.h"
#include "core_fixtures.h"

static void spell(char *buf, char dof, const vmm_monomial *e)
{
    int i;
    buf[0] = dof;
    buf[1] = '\0';
    if (e->delta == VMM_EXP_RUDDER) { /* the rudder pseudo-monomial */
        strcat(buf, "rudder");
        return;
    }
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
    names(buf, &m, VMM_DOF_X);
    assert_string_equal(buf, "Xu Xv Xr Xdelta");
    names(buf, &m, VMM_DOF_Y);
    assert_string_equal(buf, "Yu Yv Yr Ydelta");
    names(buf, &m, VMM_DOF_N);
    assert_string_equal(buf, "Nu Nv Nr Ndelta");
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
    names(buf, &m, VMM_DOF_X);
    assert_string_equal(buf, "Xu Xuu Xrr Xvr Xdeltadelta Xthrust");
    names(buf, &m, VMM_DOF_Y);
    assert_string_equal(buf, "Yv Yr Yu Yur Ydelta Ythrustdelta Ythrust Yvvdelta");
    names(buf, &m, VMM_DOF_N);
    assert_string_equal(buf, "Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust Nvvdelta");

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
    assert_close(vmm_test_coef(&m, "Ydelta"), -1.993e-3 / (-2.42 / 5.014563106796117), VMM_TOL(1e-12, 3e-5),
                 0);
    assert_close(vmm_test_coef(&m, "Yvvdelta"), -19.051e-3 / (-2.42 / 5.014563106796117),
                 VMM_TOL(1e-12, 3e-5), 0);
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
        for (k = 0; k < m.nYN; k++)
            if (m.flagY[k] == VMM_TERM_TIED) ntied++;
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
        double Y = -24.467e-3 * v + 256.065e-3 * r - 0.119e-3 * u - 252.991e-3 * u * r + -1.274e-3 / xr * d -
                   391.596e-3 / xr * T * d + 77.34e-3 * T - 19.257e-3 / xr * v * v * d;
        assert_int_equal(
            vmm_model_forces(F, &m, (vmm_real)u, (vmm_real)v, (vmm_real)r, (vmm_real)d, (vmm_real)T), VMM_OK);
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
        assert_close(d[i], (fp - fm) / ((double)(vmm_real)pp[i] - (double)(vmm_real)pm[i]),
                     VMM_TOL(1e-6, 1e-3), VMM_TOL(1e-15, 1e-9));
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

/* ---- the catalogue and custom models ---- */

/* A custom model with the terms of `kind`, named in the kind's order (Y then N per monomial),
 * the kind's coefficients and added masses copied by name. */
static void custom_like(vmm_model *c, const vmm_model *kind_model, const vmm_ship *s)
{
    int d;
    size_t k;
    char nm[VMM_NAME_MAX];
    assert_int_equal(vmm_model_init(c, VMM_CUSTOM, s), VMM_OK);
    assert_int_equal(vmm_model_set_ties(c, kind_model->tie_rudder), VMM_OK);
    for (k = 0; k < kind_model->nX; k++) {
        assert_int_equal(vmm_model_term_name(nm, sizeof nm, kind_model, VMM_DOF_X, k), VMM_OK);
        assert_int_equal(vmm_model_add_term(c, s, nm), VMM_OK);
    }
    for (k = 0; k < kind_model->nYN; k++)
        for (d = VMM_DOF_Y; d <= VMM_DOF_N; d++) {
            assert_int_equal(vmm_model_term_name(nm, sizeof nm, kind_model, (vmm_dof)d, k), VMM_OK);
            assert_int_equal(vmm_model_add_term(c, s, nm), VMM_OK);
        }
    assert_int_equal(c->kind, VMM_CUSTOM);
    assert_int_equal(c->nX, kind_model->nX);
    assert_int_equal(c->nYN, kind_model->nYN);
    for (d = 0; d < 3; d++)
        for (k = 0; k < vmm_model_nterms(c, (vmm_dof)d); k++) {
            assert_int_equal(vmm_model_flags_c(c, (vmm_dof)d)[k],
                             vmm_model_flags_c(kind_model, (vmm_dof)d)[k]);
            if (vmm_model_flags_c(c, (vmm_dof)d)[k] == VMM_TERM_FIXED) /* the ship's value, not copied */
                assert_true(vmm_model_coef_c(c, (vmm_dof)d)[k] ==
                            vmm_model_coef_c(kind_model, (vmm_dof)d)[k]);
            vmm_model_coef(c, (vmm_dof)d)[k] = vmm_model_coef_c(kind_model, (vmm_dof)d)[k];
        }
    vmm_model_copy_added_masses(c, kind_model);
}

/* f and df/dx of a custom model with exactly a kind's terms are bit-identical to the kind's
 * (the kind is the reference) at random states, thrust given and from rev. */
static void expect_same_system(const vmm_ship *s, const vmm_model *ref, const vmm_model *cus,
                               vmm_thrust_source ts)
{
    vmm_system a, b;
    fx_rng g = {77};
    int i, nok = 0;
    assert_int_equal(vmm_system_init(&a, s, ref, ts), VMM_OK);
    assert_int_equal(vmm_system_init(&b, s, cus, ts), VMM_OK);
    for (i = 0; i < 500; i++) {
        vmm_real x[VMM_NX], fa[VMM_NX], fb[VMM_NX], Ja[36], Jb[36], Fa[3], Fb[3];
        vmm_controls c;
        double V = fx_range(&g, 0.3, 1.6), beta = fx_range(&g, -0.5, 0.5);
        vmm_status sa, sb;
        x[VMM_X0] = (vmm_real)fx_range(&g, -9, 9);
        x[VMM_Y0] = (vmm_real)fx_range(&g, -9, 9);
        x[VMM_PSI] = (vmm_real)fx_range(&g, -3, 3);
        x[VMM_U] = (vmm_real)(V * cos(beta));
        x[VMM_V] = (vmm_real)(V * sin(beta));
        x[VMM_R] = (vmm_real)(fx_range(&g, -0.8, 0.8) * V / (double)s->L);
        c.delta = (vmm_real)fx_range(&g, -0.6, 0.6);
        c.thrust = (vmm_real)fx_range(&g, 0, 40);
        c.rev = (vmm_real)fx_range(&g, 4, 16);
        sa = vmm_system_f(&a, fa, Ja, x, &c);
        sb = vmm_system_f(&b, fb, Jb, x, &c);
        assert_int_equal(sa, sb);
        if (sa != VMM_OK) continue;
        nok++;
        assert_memory_equal(fa, fb, sizeof fa);
        assert_memory_equal(Ja, Jb, sizeof Ja);
        /* and f alone (its own product order, not the Jacobian path's) */
        assert_int_equal(vmm_system_f(&a, fa, NULL, x, &c), VMM_OK);
        assert_int_equal(vmm_system_f(&b, fb, NULL, x, &c), VMM_OK);
        assert_memory_equal(fa, fb, sizeof fa);
        assert_int_equal(vmm_model_forces(Fa, &a.model, x[VMM_U] / (vmm_real)V, x[VMM_V] / (vmm_real)V,
                                          x[VMM_R], c.delta, VMM_R(0.001)),
                         VMM_OK);
        assert_int_equal(vmm_model_forces(Fb, &b.model, x[VMM_U] / (vmm_real)V, x[VMM_V] / (vmm_real)V,
                                          x[VMM_R], c.delta, VMM_R(0.001)),
                         VMM_OK);
        assert_memory_equal(Fa, Fb, sizeof Fa);
    }
    assert_true(nok > 400);
}

static void test_custom_equals_kinds(void **state)
{
    vmm_ship s;
    vmm_model ref, cus;
    size_t k;
    fx_rng g = {5};
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(fx_mavmm_wpcc(&ref, &s), 0);
    custom_like(&cus, &ref, &s);
    expect_same_system(&s, &ref, &cus, VMM_THRUST_GIVEN);
    fx_ship_kvlcc2(&s);
    assert_int_equal(fx_mavmm_kvlcc2(&ref, &s), 0);
    custom_like(&cus, &ref, &s);
    expect_same_system(&s, &ref, &cus, VMM_THRUST_GIVEN);
    expect_same_system(&s, &ref, &cus, VMM_THRUST_FROM_REV);
    /* AVMM, every term a random coefficient, ties on and off */
    assert_int_equal(vmm_model_init(&ref, VMM_AVMM, &s), VMM_OK);
    assert_int_equal(fx_added_masses(&ref, &s), 0);
    for (k = 0; k < ref.nX; k++)
        if (ref.flagX[k] == VMM_TERM_FREE) ref.X[k] = (vmm_real)fx_range(&g, -0.03, 0.03);
    for (k = 0; k < ref.nYN; k++) {
        ref.Y[k] = (vmm_real)fx_range(&g, -0.05, 0.05);
        ref.N[k] = (vmm_real)fx_range(&g, -0.03, 0.03);
    }
    assert_int_equal(vmm_model_apply_ties(&ref), VMM_OK);
    custom_like(&cus, &ref, &s);
    expect_same_system(&s, &ref, &cus, VMM_THRUST_GIVEN);
    expect_same_system(&s, &ref, &cus, VMM_THRUST_FROM_REV);
    assert_int_equal(vmm_model_set_ties(&ref, 0), VMM_OK);
    custom_like(&cus, &ref, &s);
    assert_int_equal(cus.tie_rudder, 0);
    expect_same_system(&s, &ref, &cus, VMM_THRUST_GIVEN);
}

/* The catalogue: the families are in it, every entry adds, spells and is found; the
 * kinds are subsets; names that spell no monomial and monomials outside it are refused. */
static void test_catalogue(void **state)
{
    static const char *const families[] = {"Yvvv",     "Yvvr",     "Yvrr",         "Yrrr",     "Nvvv",
                                           "Nvvr",     "Nvrr",     "Nrrr",         "Xvv",      "Xrr",
                                           "Xvvvv",    "Yvvdelta", "Yvdeltadelta", "Yrrdelta", "Yrdeltadelta",
                                           "Yvrdelta", "Nvvdelta", "Nvdeltadelta", "Nrrdelta", "Nrdeltadelta",
                                           "Nvrdelta", "Ythrustv", "Ythrustr", "Nthrustv", "Nthrustr", NULL};
    vmm_ship s;
    vmm_model m, kind_m, m2;
    vmm_dof d, d2;
    vmm_monomial e;
    size_t k, k2, i;
    char nm[VMM_NAME_MAX], buf[2048];
    vmm_model_kind kd;
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_model_kind_parse(&kd, "custom"), VMM_OK);
    assert_int_equal(kd, VMM_CUSTOM);
    assert_string_equal(vmm_model_kind_name(VMM_CUSTOM), "custom");
    assert_int_equal(vmm_catalogue_nterms(VMM_DOF_X), 21); /* the 20 monomials and Xrudder */
    /* Y/N: the AVMM's 24, the 6 even-degree monomials, the thrust-loaded thrustv thrustr and the
       rudder term, more than one model holds */
    assert_int_equal(vmm_catalogue_nterms(VMM_DOF_Y), 33);
    assert_int_equal(vmm_catalogue_nterms(VMM_DOF_N), 33);
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &s), VMM_OK);
    assert_int_equal(vmm_model_init(&m2, VMM_CUSTOM, &s), VMM_OK);
    assert_int_equal(m.nX + m.nYN, 0);
    for (d = VMM_DOF_X; d <= VMM_DOF_N; d++)
        for (k = 0; k < vmm_catalogue_nterms(d); k++) {
            /* the first VMM_MAX_TERMS into m, the rest (refused by the full m) into m2 */
            vmm_model *to = k < VMM_MAX_TERMS ? &m : &m2;
            assert_int_equal(vmm_catalogue_term_name(nm, sizeof nm, d, k), VMM_OK);
            if (k >= VMM_MAX_TERMS) assert_int_equal(vmm_model_add_term(&m, &s, nm), VMM_ERANGE);
            assert_int_equal(vmm_model_add_term(to, &s, nm), VMM_OK);
            assert_int_equal(vmm_model_find_term(to, nm, &d2, &k2), VMM_OK);
            assert_int_equal(d2, d);
            assert_int_equal(vmm_model_term_name(buf, sizeof buf, to, d2, k2), VMM_OK);
            assert_string_equal(buf, nm);
        }
    assert_int_equal(vmm_catalogue_term_name(nm, sizeof nm, VMM_DOF_X, 21), VMM_ERANGE);
    assert_int_equal(vmm_catalogue_term_name(nm, sizeof nm, VMM_DOF_N, 33), VMM_ERANGE);
    assert_int_equal(m.nX, 21);
    assert_int_equal(m.nYN, VMM_MAX_TERMS);
    assert_int_equal(m2.nYN, 9);
    check_spelling(&m2);
    check_spelling(&m);
    for (i = 0; families[i]; i++)
        if (vmm_model_find_term(&m, families[i], &d, &k) != VMM_OK &&
            vmm_model_find_term(&m2, families[i], &d, &k) != VMM_OK)
            fail_msg("%s not in the catalogue", families[i]);
    /* the fixed and tied rules of the kinds */
    assert_int_equal(vmm_test_flag(&m, "Xthrust"), VMM_TERM_FIXED);
    assert_close(vmm_test_coef(&m, "Xthrust"), (double)(VMM_R(1.0) - s.tdf), 0, 0);
    assert_int_equal(vmm_test_flag(&m, "Ythrust"), VMM_TERM_FIXED); /* twin screw */
    assert_int_equal(vmm_test_flag(&m, "Yvvdelta"), VMM_TERM_TIED);
    assert_int_equal(vmm_test_flag(&m, "Nvvdelta"), VMM_TERM_FREE);
    assert_int_equal(vmm_test_flag(&m2, "Ythrustv"), VMM_TERM_FREE); /* no delta: not tied */
    assert_int_equal(vmm_test_flag(&m2, "Ythrustr"), VMM_TERM_FREE);
    /* every kind is in the catalogue */
    for (kd = VMM_LVMM; kd <= VMM_MAVMM; kd = (vmm_model_kind)(kd + 1)) {
        assert_int_equal(vmm_model_init(&kind_m, kd, &s), VMM_OK);
        for (d = VMM_DOF_X; d <= VMM_DOF_N; d++)
            for (k = 0; k < vmm_model_nterms(&kind_m, d); k++) {
                assert_int_equal(vmm_model_term_name(nm, sizeof nm, &kind_m, d, k), VMM_OK);
                assert_int_equal(vmm_model_find_term(&m, nm, &d2, &k2), VMM_OK);
            }
    }
    /* refused names */
    assert_int_equal(vmm_model_add_term(&m, &s, "Yfoo"), VMM_EFORMAT);
    assert_int_equal(vmm_model_add_term(&m, &s, "Yvu"), VMM_EFORMAT); /* factors out of order */
    assert_int_equal(vmm_model_add_term(&m, &s, "Y"), VMM_EFORMAT);
    assert_int_equal(vmm_model_add_term(&m, &s, ""), VMM_EFORMAT);
    assert_int_equal(vmm_model_add_term(&m, &s, "Zv"), VMM_EFORMAT);
    assert_int_equal(vmm_model_add_term(&m, &s, "Yvvvvv"), VMM_ENOTFOUND); /* spelled, not catalogued */
    assert_int_equal(vmm_model_add_term(&m, &s, "Xvvv"), VMM_ENOTFOUND);
    assert_int_equal(vmm_term_parse(&d, &e, "Nthrustdelta"), VMM_OK);
    assert_int_equal(d, VMM_DOF_N);
    assert_true(e.thrust == 1 && e.delta == 1 && e.u == 0 && e.v == 0 && e.r == 0);
    assert_int_equal(vmm_model_init(&kind_m, VMM_LVMM, &s), VMM_OK);
    assert_int_equal(vmm_model_add_term(&kind_m, &s, "Yvvv"), VMM_EINVAL); /* linearised equations */
    /* a kind plus terms: custom, the kind's terms first, flags kept */
    assert_int_equal(vmm_model_init(&kind_m, VMM_MAVMM, &s), VMM_OK);
    assert_int_equal(vmm_model_add_term(&kind_m, &s, "Yv"), VMM_OK); /* already there: no change */
    assert_int_equal(kind_m.kind, VMM_MAVMM);
    assert_int_equal(vmm_model_add_term(&kind_m, &s, "Nvvv"), VMM_OK);
    assert_int_equal(kind_m.kind, VMM_CUSTOM);
    names(buf, &kind_m, VMM_DOF_N);
    assert_string_equal(buf, "Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust Nvvdelta Nvvv");
    assert_int_equal(vmm_test_flag(&kind_m, "Yvvdelta"), VMM_TERM_TIED);
}

/* Y/N monomials chosen for one dof only: the other is absent (zero, no feature, not found). */
static void test_custom_absent(void **state)
{
    vmm_ship s;
    vmm_model m;
    vmm_dof d;
    size_t k, nf, idx[VMM_MAX_TERMS];
    vmm_real feat[VMM_MAX_TERMS], prime[VMM_NPRIME] = {0.99, 0.14, 0.2, 0.1, 0.001, 1}, F[3];
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &s), VMM_OK);
    assert_int_equal(vmm_model_add_term(&m, &s, "Yv"), VMM_OK);
    assert_int_equal(vmm_model_add_term(&m, &s, "Nr"), VMM_OK);
    assert_int_equal(vmm_model_add_term(&m, &s, "Nvvdelta"), VMM_OK); /* the tie brings Yvvdelta */
    assert_int_equal(m.nYN, 3);
    assert_int_equal(m.flagN[0], VMM_TERM_ABSENT);
    assert_int_equal(m.flagY[1], VMM_TERM_ABSENT);
    assert_int_equal(m.flagY[2], VMM_TERM_TIED);
    assert_int_equal(vmm_model_find_term(&m, "Nv", &d, &k), VMM_ENOTFOUND);
    assert_int_equal(vmm_model_find_term(&m, "Yr", &d, &k), VMM_ENOTFOUND);
    assert_int_equal(vmm_model_find_term(&m, "Yvvdelta", &d, &k), VMM_OK);
    assert_int_equal(vmm_model_features(feat, &nf, idx, &m, VMM_DOF_N, prime), VMM_OK);
    assert_int_equal(nf, 2);
    assert_int_equal(idx[0], 1);
    assert_int_equal(idx[1], 2);
    assert_int_equal(vmm_model_features(feat, &nf, idx, &m, VMM_DOF_Y, prime), VMM_OK);
    assert_int_equal(nf, 1);
    assert_int_equal(idx[0], 0);
    /* ties off and on again: absent stays absent; a Y delta term without its N stays free */
    assert_int_equal(vmm_model_set_ties(&m, 0), VMM_OK);
    assert_int_equal(m.flagY[2], VMM_TERM_FREE);
    assert_int_equal(vmm_model_add_term(&m, &s, "Ydelta"), VMM_OK); /* no tie: N stays absent */
    assert_int_equal(m.flagN[3], VMM_TERM_ABSENT);
    assert_int_equal(vmm_model_set_ties(&m, 1), VMM_OK);
    assert_int_equal(m.flagY[2], VMM_TERM_TIED);
    assert_int_equal(m.flagY[3], VMM_TERM_FREE);
    assert_int_equal(m.flagN[0], VMM_TERM_ABSENT);
    /* forces: Y' = Yv v' + Yvvdelta v'^2 delta + Ydelta delta, N' = Nr r' + Nvvdelta v'^2 delta */
    m.Y[0] = VMM_R(-0.02);
    m.N[1] = VMM_R(-0.03);
    m.N[2] = VMM_R(-0.01);
    m.Y[3] = VMM_R(0.004);
    assert_int_equal(vmm_model_apply_ties(&m), VMM_OK);
    assert_int_equal(vmm_model_forces(F, &m, prime[0], prime[1], prime[2], prime[3], prime[4]), VMM_OK);
    assert_close(F[0], 0, 0, 0);
    assert_close(F[1], -0.02 * 0.14 + (-0.01 / (double)m.x_r_prime) * 0.14 * 0.14 * 0.1 + 0.004 * 0.1,
                 VMM_TOL(1e-14, 1e-6), 0);
    assert_close(F[2], -0.03 * 0.2 - 0.01 * 0.14 * 0.14 * 0.1, VMM_TOL(1e-14, 1e-6), 0);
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
        cmocka_unit_test(test_custom_equals_kinds),
        cmocka_unit_test(test_catalogue),
        cmocka_unit_test(test_custom_absent),
    };
    return cmocka_run_group_tests_name("model", tests, NULL, NULL);
}
