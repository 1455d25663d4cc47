/* The semi-empirical initial model against the published table of method.md sec. 6 (x 1000),
 * for wPCC and KVLCC2 with the sec. 13 ship data, to the printed digits. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include "vmm/brix.h"
#include "core_fixtures.h"

typedef struct pub {
    const char *name;
    double value;
    int decimals;
} pub;

/* value x 1000 rounded to the printed number of decimals equals the printed value */
static void check_printed(double v, const pub *p, const char *ship)
{
    double scaled = v * 1000.0, f = pow(10.0, p->decimals);
    double rounded = floor(scaled * f + 0.5) / f;
    fprintf(stderr, "brix %-6s %-7s %10.5f (paper %g)\n", ship, p->name, scaled, p->value);
    assert_close(rounded, p->value, VMM_TOL(1e-12, 3e-5), VMM_TOL(1e-12, 1e-05));
}

static double get(vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    if (strcmp(name, "Xudot") == 0) return m->Xudot;
    if (strcmp(name, "Yvdot") == 0) return m->Yvdot;
    if (strcmp(name, "Yrdot") == 0) return m->Yrdot;
    if (strcmp(name, "Nvdot") == 0) return m->Nvdot;
    if (strcmp(name, "Nrdot") == 0) return m->Nrdot;
    assert_int_equal(vmm_model_find_term(m, name, &d, &k), VMM_OK);
    return vmm_model_coef(m, d)[k];
}

static void check_ship(const vmm_ship *s, const pub *tab, size_t n, const char *ship)
{
    vmm_model m;
    size_t i, k;
    assert_int_equal(vmm_brix(&m, s, VMM_XUDOT_PUBLISHED), VMM_OK);
    assert_int_equal(m.kind, VMM_LVMM);
    for (i = 0; i < n; i++) check_printed(get(&m, tab[i].name), &tab[i], ship);
    /* every other term is zero; no ties in the initial model */
    for (k = 0; k < m.nX; k++) assert_close(m.X[k], 0, 0, 0);
    assert_close(get(&m, "Yu"), 0, 0, 0);
    assert_close(get(&m, "Nu"), 0, 0, 0);
    assert_int_equal(m.tie_rudder, 0);
    for (k = 0; k < m.nYN; k++) assert_int_equal(m.flagY[k], VMM_TERM_FREE);
    /* the physical sign flips X_udot only */
    {
        vmm_model p;
        assert_int_equal(vmm_brix(&p, s, VMM_XUDOT_PHYSICAL), VMM_OK);
        assert_true(m.Xudot > 0);
        assert_close(p.Xudot, -m.Xudot, VMM_TOL(1e-15, 3e-5), 0);
        assert_close(p.Yvdot, m.Yvdot, 0, 0);
        assert_close(p.Nrdot, m.Nrdot, 0, 0);
        for (k = 0; k < m.nYN; k++) assert_close(p.N[k], m.N[k], 0, 0);
    }
    /* vmm_brix_added_mass agrees */
    {
        vmm_real am[5];
        assert_int_equal(vmm_brix_added_mass(am, s, VMM_XUDOT_PUBLISHED), VMM_OK);
        assert_close(am[0], m.Xudot, 0, 0);
        assert_close(am[1], m.Yvdot, 0, 0);
        assert_close(am[2], m.Yrdot, 0, 0);
        assert_close(am[3], m.Nvdot, 0, 0);
        assert_close(am[4], m.Nrdot, 0, 0);
    }
}

static void test_wpcc(void **state)
{
    const pub tab[] = {{"Ndelta", -1.5, 1},  {"Nr", -1.719, 3},   {"Nrdot", -0.299, 3}, {"Nv", -3.184, 3},
                       {"Nvdot", -0.128, 3}, {"Xudot", 0.179, 3}, {"Ydelta", 3.0, 1},   {"Yr", 2.402, 3},
                       {"Yrdot", -0.303, 3}, {"Yv", -9.713, 3},   {"Yvdot", -6.109, 3}};
    vmm_ship s;
    (void)state;
    fx_ship_wpcc(&s);
    check_ship(&s, tab, sizeof tab / sizeof tab[0], "wPCC");
}

static void test_kvlcc2(void **state)
{
    const pub tab[] = {{"Ndelta", -1.5, 1},  {"Nr", -3.415, 3},  {"Nrdot", -0.822, 3}, {"Nv", -8.707, 3},
                       {"Nvdot", -1.166, 3}, {"Xudot", 1.05, 2}, {"Ydelta", 3.0, 1},   {"Yr", 4.305, 3},
                       {"Yrdot", -1.271, 3}, {"Yv", -25.266, 3}, {"Yvdot", -15.846, 3}};
    vmm_ship s;
    (void)state;
    fx_ship_kvlcc2(&s);
    check_ship(&s, tab, sizeof tab / sizeof tab[0], "KVLCC2");
}

static void test_bad(void **state)
{
    vmm_ship s;
    vmm_model m;
    vmm_real am[5];
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(vmm_brix(&m, &s, (vmm_xudot_sign)3), VMM_EINVAL);
    s.L = 0;
    assert_int_equal(vmm_brix(&m, &s, VMM_XUDOT_PUBLISHED), VMM_EINVAL);
    fx_ship_wpcc(&s);
    s.volume = (vmm_real)NAN;
    assert_int_equal(vmm_brix_added_mass(am, &s, VMM_XUDOT_PUBLISHED), VMM_ENONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wpcc),
        cmocka_unit_test(test_kvlcc2),
        cmocka_unit_test(test_bad),
    };
    return cmocka_run_group_tests_name("brix", tests, NULL, NULL);
}
