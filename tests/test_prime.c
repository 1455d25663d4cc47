/* The prime system: conversions round-trip for every kind and match the sec. 2 table; the
 * prime-unit equations of motion in vmm_system_f give the same accelerations as the SI equations
 * of sec. 3 solved here from dimensional forces; VMM_ESPEED at zero speed. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include "vmm/prime.h"
#include "vmm/model.h"
#include "vmm/system.h"
#include "core_fixtures.h"

static void test_denominators(void **state)
{
    const double L = 7.0, rho = 1025.0, V = 1.3, h = 0.5 * rho;
    const struct {
        vmm_prime_kind k;
        double den;
    } tab[] = {{VMM_P_LENGTH, L},
               {VMM_P_AREA, L * L},
               {VMM_P_VOLUME, L * L * L},
               {VMM_P_MASS, h * L * L * L},
               {VMM_P_INERTIA, h * pow(L, 5)},
               {VMM_P_VELOCITY, V},
               {VMM_P_ANGULAR_VELOCITY, V / L},
               {VMM_P_ACCELERATION, V * V / L},
               {VMM_P_ANGULAR_ACCELERATION, V * V / (L * L)},
               {VMM_P_FORCE, h * V * V * L * L},
               {VMM_P_MOMENT, h * V * V * pow(L, 3)},
               {VMM_P_TIME, L / V},
               {VMM_P_ANGLE, 1.0},
               {VMM_P_DENSITY, h}};
    size_t i;
    (void)state;
    for (i = 0; i < sizeof tab / sizeof tab[0]; i++) {
        vmm_real den, p, back;
        const double x = 0.37 + (double)i;
        assert_int_equal(vmm_prime_denominator(&den, tab[i].k, (vmm_real)L, (vmm_real)rho, (vmm_real)V),
                         VMM_OK);
        assert_close(den, tab[i].den, VMM_TOL(1e-14, 3e-5), 0);
        assert_int_equal(vmm_prime(&p, (vmm_real)x, tab[i].k, (vmm_real)L, (vmm_real)rho, (vmm_real)V),
                         VMM_OK);
        assert_close(p, x / tab[i].den, VMM_TOL(1e-14, 3e-5), 0);
        assert_int_equal(vmm_unprime(&back, p, tab[i].k, (vmm_real)L, (vmm_real)rho, (vmm_real)V), VMM_OK);
        assert_close(back, x, VMM_TOL(1e-14, 3e-5), 0);
        /* zero speed: refused for the kinds that depend on V, fine for the others */
        {
            vmm_status st = vmm_prime(&p, (vmm_real)x, tab[i].k, (vmm_real)L, (vmm_real)rho, 0);
            int needs_V = tab[i].k >= VMM_P_VELOCITY && tab[i].k <= VMM_P_TIME;
            assert_int_equal(st, needs_V ? VMM_ESPEED : VMM_OK);
            st = vmm_unprime(&p, (vmm_real)x, tab[i].k, (vmm_real)L, (vmm_real)rho, (vmm_real)NAN);
            assert_int_equal(st, needs_V ? VMM_ENONFINITE : VMM_OK);
        }
        assert_int_equal(vmm_prime(&p, 1, tab[i].k, 0, (vmm_real)rho, (vmm_real)V), VMM_EINVAL);
        assert_int_equal(vmm_prime(&p, 1, tab[i].k, (vmm_real)L, -1, (vmm_real)V), VMM_EINVAL);
    }
}

static void test_total_speed(void **state)
{
    vmm_real V;
    (void)state;
    assert_int_equal(vmm_total_speed(&V, 3, -4), VMM_OK);
    assert_close(V, 5, VMM_TOL(1e-15, 3e-5), 0);
    assert_int_equal(vmm_total_speed(&V, 0, 0), VMM_ESPEED);
    assert_close(V, 0, 0, 0);
    assert_int_equal(vmm_total_speed(&V, (vmm_real)(0.5 * VMM_MIN_SPEED), 0), VMM_ESPEED);
    assert_int_equal(vmm_total_speed(&V, (vmm_real)NAN, 0), VMM_ENONFINITE);
}

/* SI equations of motion (sec. 3) from the dimensional forces. */
static void si_accel(double *acc, const vmm_system *sys, const vmm_real *x, const vmm_controls *c)
{
    const vmm_ship *s = &sys->ship;
    const vmm_model *m = &sys->model;
    const double u = x[3], v = x[4], r = x[5], V = sqrt(u * u + v * v), L = s->L, hr = 0.5 * s->rho;
    const double mass = s->m, Iz = s->I_z, xG = s->x_G;
    const double Xud = m->Xudot * hr * pow(L, 3), Yvd = m->Yvdot * hr * pow(L, 3);
    const double Yrd = m->Yrdot * hr * pow(L, 4), Nvd = m->Nvdot * hr * pow(L, 4);
    const double Nrd = m->Nrdot * hr * pow(L, 5);
    vmm_real Fp[3], T;
    double XD, YD, ND, FX, FY, FN, a11, a12, a21, a22, det;
    assert_int_equal(vmm_system_thrust(&T, sys, x, c), VMM_OK);
    assert_int_equal(vmm_model_forces(Fp, m, (vmm_real)(u / V), (vmm_real)(v / V), (vmm_real)(r * L / V),
                                      c->delta, (vmm_real)(T / (hr * V * V * L * L))),
                     VMM_OK);
    XD = Fp[0] * hr * V * V * L * L;
    YD = Fp[1] * hr * V * V * L * L;
    ND = Fp[2] * hr * V * V * L * L * L;
    if (m->linear_eom) { /* u replaced by the reference speed V, no surge coupling */
        FX = XD;
        FY = YD - mass * V * r;
        FN = ND - mass * xG * V * r;
    } else {
        FX = XD + mass * r * v + mass * xG * r * r;
        FY = YD - mass * u * r;
        FN = ND - mass * xG * u * r;
    }
    a11 = mass - Yvd;
    a12 = mass * xG - Yrd;
    a21 = mass * xG - Nvd;
    a22 = Iz - Nrd;
    det = a11 * a22 - a12 * a21;
    acc[0] = FX / (mass - Xud);
    acc[1] = (a22 * FY - a12 * FN) / det;
    acc[2] = (a11 * FN - a21 * FY) / det;
}

static void compare(const char *name, const vmm_ship *s, const vmm_model *m, vmm_thrust_source ts)
{
    vmm_system sys;
    fx_rng g = {1234};
    int n;
    double worst = 0;
    assert_int_equal(vmm_system_init(&sys, s, m, ts), VMM_OK);
    for (n = 0; n < 200; n++) {
        vmm_real x[6], f[6];
        vmm_controls c;
        double acc[3], b = fx_range(&g, -0.4, 0.4), V = fx_range(&g, 0.2, 1.5);
        int i;
        x[0] = 3;
        x[1] = -2;
        x[2] = (vmm_real)fx_range(&g, -3, 3);
        x[3] = (vmm_real)(V * cos(b));
        x[4] = (vmm_real)(V * sin(b));
        x[5] = (vmm_real)(fx_range(&g, -0.8, 0.8) * V / s->L);
        c.delta = (vmm_real)fx_range(&g, -0.6, 0.6);
        c.thrust = (vmm_real)fx_range(&g, 0, 40);
        c.rev = (vmm_real)fx_range(&g, 5, 15);
        assert_int_equal(vmm_system_f(&sys, f, NULL, x, &c), VMM_OK);
        si_accel(acc, &sys, x, &c);
        for (i = 0; i < 3; i++) {
            double e = fabs(f[3 + i] - acc[i]) / (fabs(acc[i]) + 1e-9);
            if (e > worst) worst = e;
            assert_close(f[3 + i], acc[i], VMM_TOL(1e-10, 3e-4), VMM_TOL(1e-14, 1e-6));
        }
        /* kinematics */
        assert_close(f[0], x[3] * cos(x[2]) - x[4] * sin(x[2]), VMM_TOL(1e-12, 3e-5), VMM_TOL(1e-15, 1e-08));
        assert_close(f[1], x[3] * sin(x[2]) + x[4] * cos(x[2]), VMM_TOL(1e-12, 3e-5), VMM_TOL(1e-15, 1e-08));
        assert_close(f[2], x[5], 0, 0);
    }
    fprintf(stderr, "prime vs SI %-14s worst rel diff %.2e\n", name, worst);
}

static void test_eom_prime_vs_si(void **state)
{
    vmm_ship s;
    vmm_model m;
    (void)state;
    fx_ship_wpcc(&s);
    assert_int_equal(fx_mavmm_wpcc(&m, &s), 0);
    compare("mavmm wpcc", &s, &m, VMM_THRUST_GIVEN);
    fx_ship_kvlcc2(&s);
    assert_int_equal(fx_mavmm_kvlcc2(&m, &s), 0);
    compare("mavmm kvlcc2", &s, &m, VMM_THRUST_GIVEN);
    compare("mavmm kvlcc2 n", &s, &m, VMM_THRUST_FROM_REV);
    assert_int_equal(vmm_brix(&m, &s, VMM_XUDOT_PHYSICAL), VMM_OK);
    m.X[0] = (vmm_real)-0.02; /* Xu: some surge force */
    compare("lvmm kvlcc2", &s, &m, VMM_THRUST_GIVEN);
    assert_int_equal(vmm_model_init(&m, VMM_AVMM, &s), VMM_OK);
    assert_int_equal(fx_added_masses(&m, &s), 0);
    {
        size_t k;
        for (k = 0; k < m.nX; k++)
            if (!m.flagX[k]) m.X[k] = (vmm_real)(0.001 * (double)k - 0.01);
        for (k = 0; k < m.nYN; k++) {
            m.N[k] = (vmm_real)(0.002 * (double)(k % 5) - 0.004);
            m.Y[k] = (vmm_real)(0.003 - 0.0005 * (double)k);
        }
    }
    compare("avmm kvlcc2", &s, &m, VMM_THRUST_GIVEN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_denominators),
        cmocka_unit_test(test_total_speed),
        cmocka_unit_test(test_eom_prime_vs_si),
    };
    return cmocka_run_group_tests_name("prime", tests, NULL, NULL);
}
