/* Ship and parameter files: the data/ ship files against method.md sec. 13 (typed in here), the parameter files
 * against sec. 14 and the sec. 6 table (to the printed digits), the ties and fixed terms of sec. 4,
 * bit-exact write/read round trips, and the error rules (file:line: field 'x': problem). */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "vmm/host/io.h"
#include "vmm/host/montecarlo.h"
#include "vmm/host/ofile.h"
#include "vmm/brix.h"

static void read_ship(vmm_ship *s, const char *path)
{
    vmm_err err;
    if (vmm_ship_read(s, path, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
}

static void read_params(vmm_model *m, const vmm_ship *s, const char *path)
{
    vmm_err err;
    if (vmm_params_read(m, s, path, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
}

/* |a - b| below half a unit of the last printed digit of b x1000 (dec decimals). */
static void assert_printed(double a, double b1000, int dec)
{
    assert_close(a * 1000.0, b1000, 0, 0.5 * pow(10.0, -dec) + 1e-9);
}

static void test_ship_files(void **state)
{
    vmm_ship s;
    const double eps = VMM_TOL(1e-15, 1.2e-7);
    (void)state;
    read_ship(&s, "data/wpcc.ship");
    assert_close(s.L, 5.014563106796117, eps, 0);
    assert_close(s.B, 0.9466019417475728, eps, 0);
    assert_close(s.T, 0.2063106796116504, eps, 0);
    assert_close(s.CB, 0.45034232, eps, 0);
    assert_close(s.volume, 0.4410267843660858, eps, 0);
    assert_close(s.m, 441.0267843660858, eps, 0);
    assert_close(s.I_z, 693.124396594905, eps, 0);
    assert_close(s.x_G, 0, 0, 0);
    assert_close(s.rho, 1000, 0, 0);
    assert_int_equal(s.n_prop, 2);
    assert_close(s.D, 0.12, eps, 0);
    assert_close(s.x_p, -2.42, eps, 0);
    assert_close(s.x_r, -2.42, eps, 0);
    assert_close(s.w_p0, 0.15, eps, 0);
    assert_close(1 - s.tdf, 0.883, VMM_TOL(1e-15, 1.2e-7), 0);
    assert_close(s.lambda, 41.2, eps, 0);
    assert_close(s.speed, 0.96177, eps, 0);
    assert_close(s.rudder_rate, 2.32 * sqrt(41.2), 0, 0.01); /* sec. 11, rounded to 14.9 */
    assert_int_equal(s.has_propeller, 0);
    /* consistency of the table: m = rho volume, I_z = m (0.25 L)^2 */
    assert_close(s.m, s.rho * s.volume, VMM_TOL(1e-14, 1e-6), 0);
    assert_close(s.I_z, s.m * pow(0.25 * s.L, 2), VMM_TOL(1e-13, 1e-6), 0);

    read_ship(&s, "data/kvlcc2.ship");
    assert_close(s.L, 7.0, eps, 0);
    assert_close(s.B, 1.2688, eps, 0);
    assert_close(s.T, 0.455, eps, 0);
    assert_close(s.CB, 0.810, eps, 0);
    assert_close(s.volume, 3.27, eps, 0);
    assert_close(s.m, 3272, eps, 0);
    assert_close(s.I_z, 9908.58464288, eps, 0);
    assert_close(s.I_z, s.m * pow(0.2486 * s.L, 2), VMM_TOL(1e-12, 1e-6), 0);
    assert_close(s.x_G, 0.2436, eps, 0);
    assert_int_equal(s.n_prop, 1);
    assert_close(s.D, 0.204, eps, 0);
    assert_close(s.x_p, -3.386214442013129, eps, 0);
    assert_close(s.x_r, -3.5, eps, 0);
    assert_close(s.w_p0, 0.40, eps, 0);
    assert_close(1 - s.tdf, 0.755, VMM_TOL(1e-15, 1.2e-7), 0);
    assert_close(s.lambda, 45.7, eps, 0);
    assert_close(s.speed, 1.18, eps, 0);
    assert_close(s.rudder_rate, 2.32 * sqrt(45.7), 0, 0.005);
    assert_int_equal(s.has_propeller, 1);
    assert_close(s.kt[0], 0.32419, eps, 0);
    assert_close(s.kt[1], -0.22091, eps, 0);
    assert_close(s.kt[2], -0.14905, eps, 0);
    {
        const double pos[4] = {-0.1735, 0.4589, -1.8865, 0.0515}, neg[4] = {-0.1066, 0.0771, 1.2958, 0.0514};
        int i;
        for (i = 0; i < 4; i++) {
            assert_close(s.wake_pos[i], pos[i], eps, 0);
            assert_close(s.wake_neg[i], neg[i], eps, 0);
        }
    }
}

static void test_ship_roundtrip(void **state)
{
    vmm_ship a, b;
    vmm_err err;
    char path[256];
    const char *files[2] = {"data/wpcc.ship", "data/kvlcc2.ship"};
    int f;
    (void)state;
    snprintf(path, sizeof path, "%s/s.ship", vmm_test_tmpdir());
    for (f = 0; f < 2; f++) {
        read_ship(&a, files[f]);
        a.L = (vmm_real)(a.L * (1 + 1e-13)); /* a value needing all 17 digits */
        assert_int_equal(vmm_ship_write(&a, path, &err), 0);
        read_ship(&b, path);
        assert_memory_equal(&a, &b, sizeof a);
    }
    remove(path);
}

static void expect_ship_error(const char *text, const char *const *frags)
{
    vmm_ship s;
    vmm_err err;
    size_t k;
    err.msg[0] = '\0';
    assert_int_equal(vmm_ship_parse(&s, text, strlen(text), "s.ship", &err), -1);
    for (k = 0; frags[k]; k++)
        if (!strstr(err.msg, frags[k])) {
            print_error("message '%s' lacks '%s'\n", err.msg, frags[k]);
            fail();
        }
}

#define SHIP_BASE                                                                                            \
    "L 7\nB 1.2688\nT .455\nCB 0.81\nvolume 3.27\nm 3272\nI_z 9908.58464288\nx_G 0.2436\nrho 1000\n"         \
    "n_prop 1\nD 0.204\nx_p -3.38\nx_r -3.5\nw_p0 0.4\ntdf 0.245\nlambda 45.7\nspeed 1.18\n"
/* line 18 follows */

static void test_ship_errors(void **state)
{
    vmm_ship s;
    vmm_err err;
    (void)state;
    {
        const char *t = SHIP_BASE "rudder_rate 15.68   # the last required one\n";
        assert_int_equal(vmm_ship_parse(&s, t, strlen(t), "s.ship", &err), 0);
        assert_int_equal(s.has_propeller, 0);
        assert_close(s.T, 0.455, VMM_TOL(1e-15, 1.2e-7), 0);
    }
    {
        const char *f[] = {"s.ship", "field 'rudder_rate'", "missing", NULL};
        expect_ship_error(SHIP_BASE, f);
    }
    {
        const char *f[] = {"s.ship:18:1", "field 'rudder_rat'", "unknown name", NULL};
        expect_ship_error(SHIP_BASE "rudder_rat 15\n", f);
    }
    {
        const char *f[] = {"s.ship:19", "field 'L'", "duplicate", "line 1", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate 15\nL 7\n", f);
    }
    {
        const char *f[] = {"s.ship:18:13", "field 'rudder_rate'", "NaN", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate nan\n", f);
    }
    {
        const char *f[] = {"s.ship:18", "field 'rudder_rate'", "infinite", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate inf\n", f);
    }
    {
        const char *f[] = {"s.ship:18", "field 'rudder_rate'", "not a number", "'fast'", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate fast\n", f);
    }
    {
        const char *f[] = {"s.ship:18", "field 'rudder_rate'", "not a number", "'15deg'", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate 15deg\n", f);
    }
    {
        const char *f[] = {"s.ship:18", "field 'rudder_rate'", "unexpected text", "'deg/s'", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate 15 deg/s\n", f);
    }
    {
        const char *f[] = {"s.ship:18", "field 'rudder_rate'", "value missing", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate\n", f);
    }
    {
        const char *f[] = {"s.ship:1", "field 'L'", "positive", "zero", NULL};
        expect_ship_error("L 0\n", f);
    }
    {
        const char *f[] = {"s.ship:1", "field 'm'", "negative", NULL};
        expect_ship_error("m -3272\n", f);
    }
    {
        const char *f[] = {"s.ship:1", "field 'speed'", "positive", NULL};
        expect_ship_error("speed 0\n", f);
    }
    {
        const char *f[] = {"s.ship:1", "field 'x_r'", "zero", NULL};
        expect_ship_error("x_r 0\n", f);
    }
    {
        const char *f[] = {"s.ship:1", "field 'tdf'", "[0, 1)", NULL};
        expect_ship_error("tdf 1.2\n", f);
    }
    {
        const char *f[] = {"s.ship:1", "field 'CB'", "(0, 1]", NULL};
        expect_ship_error("CB 1.2\n", f);
    }
    {
        const char *f[] = {"s.ship:1", "field 'n_prop'", "whole number", NULL};
        expect_ship_error("n_prop 1.5\n", f);
    }
    {
        const char *f[] = {"s.ship", "empty ship file", NULL};
        expect_ship_error("", f);
    }
    {
        const char *f[] = {"s.ship", "empty ship file", NULL};
        expect_ship_error("# comment\n\n  \n", f);
    }
    {
        const char *f[] = {"s.ship:2", "NUL", NULL};
        static const char t[] = "L 7\nB \0\x01\n";
        assert_int_equal(vmm_ship_parse(&s, t, sizeof t - 1, "s.ship", &err), -1);
        assert_non_null(strstr(err.msg, f[0]));
        assert_non_null(strstr(err.msg, f[1]));
    }
    /* propeller group: all or none */
    {
        const char *f[] = {"s.ship", "field 'kt2'", "missing", "all or none", "'kt0'", "line 19", NULL};
        expect_ship_error(SHIP_BASE "rudder_rate 15\nkt0 0.3\nkt1 -0.2\n", f);
    }
    {
        const char *t =
            SHIP_BASE "rudder_rate 15\nkt0 0.3\nkt1 -0.2\nkt2 -.1\nwake_c1_pos 1\nwake_c2_pos 2\n"
                      "wake_c3_pos 3\nwake_c4_pos 4\nwake_c1_neg 5\nwake_c2_neg 6\nwake_c3_neg 7\n"
                      "wake_c4_neg 8\n";
        assert_int_equal(vmm_ship_parse(&s, t, strlen(t), "s.ship", &err), 0);
        assert_int_equal(s.has_propeller, 1);
        assert_close(s.kt[2], -0.1, VMM_TOL(1e-15, 1.2e-7), 0);
        assert_close(s.wake_pos[3], 4, 0, 0);
        assert_close(s.wake_neg[0], 5, 0, 0);
    }
    assert_int_equal(vmm_ship_read(&s, "/nonexistent/a.ship", &err), -1);
    assert_non_null(strstr(err.msg, "cannot open"));
}

static void test_params_wpcc(void **state)
{
    vmm_ship s;
    vmm_model m;
    double xr;
    (void)state;
    read_ship(&s, "data/wpcc.ship");
    read_params(&m, &s, "data/wpcc_mavmm.params");
    assert_int_equal(m.kind, VMM_MAVMM);
    /* sec. 14 (x1000) */
    assert_printed(vmm_test_coef(&m, "Xu"), -20.948, 3);
    assert_printed(vmm_test_coef(&m, "Xuu"), 20.124, 3);
    assert_printed(vmm_test_coef(&m, "Xrr"), -1.413, 3);
    assert_printed(vmm_test_coef(&m, "Xvr"), -7.737, 3);
    assert_printed(vmm_test_coef(&m, "Xdeltadelta"), -2.927, 3);
    assert_printed(vmm_test_coef(&m, "Yv"), -20.347, 3);
    assert_printed(vmm_test_coef(&m, "Yr"), 64.14, 2);
    assert_printed(vmm_test_coef(&m, "Yu"), -0.027, 3);
    assert_printed(vmm_test_coef(&m, "Yur"), -65.507, 3);
    assert_printed(vmm_test_coef(&m, "Nv"), -0.05, 2);
    assert_printed(vmm_test_coef(&m, "Nr"), -37.341, 3);
    assert_printed(vmm_test_coef(&m, "Nu"), -0.003, 3);
    assert_printed(vmm_test_coef(&m, "Nur"), 35.525, 3);
    assert_printed(vmm_test_coef(&m, "Ndelta"), -1.993, 3);
    assert_printed(vmm_test_coef(&m, "Nthrustdelta"), -5.392, 3);
    assert_printed(vmm_test_coef(&m, "Nvvdelta"), -19.051, 3);
    /* fixed and tied (sec. 4) */
    assert_close(vmm_test_coef(&m, "Xthrust"), 0.883, VMM_TOL(1e-15, 1.2e-7), 0);
    assert_int_equal(vmm_test_flag(&m, "Xthrust"), VMM_TERM_FIXED);
    assert_close(vmm_test_coef(&m, "Ythrust"), 0, 0, 0);
    assert_close(vmm_test_coef(&m, "Nthrust"), 0, 0, 0);
    assert_int_equal(vmm_test_flag(&m, "Ythrust"), VMM_TERM_FIXED);
    assert_int_equal(vmm_test_flag(&m, "Nthrust"), VMM_TERM_FIXED);
    xr = -2.42 / 5.014563106796117;
    assert_close(vmm_test_coef(&m, "Ydelta"), -1.993e-3 / xr, VMM_TOL(1e-12, 1e-6), 0);
    assert_close(vmm_test_coef(&m, "Ythrustdelta"), -5.392e-3 / xr, VMM_TOL(1e-12, 1e-6), 0);
    assert_close(vmm_test_coef(&m, "Yvvdelta"), -19.051e-3 / xr, VMM_TOL(1e-12, 1e-6), 0);
    assert_int_equal(vmm_test_flag(&m, "Ydelta"), VMM_TERM_TIED);
    /* added masses: the sec. 6 table x1000 to its printed digits */
    assert_printed(m.Xudot, 0.179, 3);
    assert_printed(m.Yvdot, -6.109, 3);
    assert_printed(m.Yrdot, -0.303, 3);
    assert_printed(m.Nvdot, -0.128, 3);
    assert_printed(m.Nrdot, -0.299, 3);
    assert_close(vmm_test_se(&m, "Xu"), 0, 0, 0);
}

static void test_params_kvlcc2(void **state)
{
    vmm_ship s;
    vmm_model m;
    (void)state;
    read_ship(&s, "data/kvlcc2.ship");
    read_params(&m, &s, "data/kvlcc2_mavmm.params");
    assert_printed(vmm_test_coef(&m, "Xu"), -81.415, 3);
    assert_printed(vmm_test_se(&m, "Xu"), 0.618, 3);
    assert_printed(vmm_test_coef(&m, "Xuu"), 80.508, 3);
    assert_printed(vmm_test_coef(&m, "Xrr"), -1.406, 3);
    assert_printed(vmm_test_se(&m, "Xrr"), 0.068, 3);
    assert_printed(vmm_test_coef(&m, "Xvr"), -11.454, 3);
    assert_printed(vmm_test_coef(&m, "Xdeltadelta"), -2.719, 3);
    assert_printed(vmm_test_se(&m, "Xdeltadelta"), 0.013, 3);
    assert_printed(vmm_test_coef(&m, "Yv"), -24.467, 3);
    assert_printed(vmm_test_se(&m, "Yv"), 0.02, 2);
    assert_printed(vmm_test_coef(&m, "Yr"), 256.065, 3);
    assert_printed(vmm_test_coef(&m, "Yu"), -0.119, 3);
    assert_printed(vmm_test_coef(&m, "Yur"), -252.991, 3);
    assert_printed(vmm_test_coef(&m, "Ythrust"), 77.34, 2);
    assert_printed(vmm_test_se(&m, "Ythrust"), 1.23, 2);
    assert_int_equal(vmm_test_flag(&m, "Ythrust"), VMM_TERM_FREE); /* single screw */
    assert_printed(vmm_test_coef(&m, "Nv"), -7.156, 3);
    assert_printed(vmm_test_coef(&m, "Nr"), -105.618, 3);
    assert_printed(vmm_test_coef(&m, "Nu"), 0.063, 3);
    assert_printed(vmm_test_se(&m, "Nu"), 0.001, 3);
    assert_printed(vmm_test_coef(&m, "Nur"), 102.252, 3);
    assert_printed(vmm_test_coef(&m, "Ndelta"), -1.274, 3);
    assert_printed(vmm_test_coef(&m, "Nthrustdelta"), -391.596, 3);
    assert_printed(vmm_test_se(&m, "Nthrustdelta"), 0.941, 3);
    assert_printed(vmm_test_coef(&m, "Nthrust"), -32.523, 3);
    assert_printed(vmm_test_coef(&m, "Nvvdelta"), -19.257, 3);
    assert_close(vmm_test_coef(&m, "Xthrust"), 0.755, VMM_TOL(1e-15, 1.2e-7), 0);
    assert_close(vmm_test_coef(&m, "Ydelta"), -1.274e-3 / -0.5, VMM_TOL(1e-12, 1e-6), 0);
    assert_close(vmm_test_se(&m, "Ydelta"), 0.003e-3 / 0.5, VMM_TOL(1e-12, 1e-6), 0);
    assert_close(vmm_test_coef(&m, "Ythrustdelta"), -391.596e-3 / -0.5, VMM_TOL(1e-12, 1e-6), 0);
    assert_printed(m.Xudot, 1.05, 2);
    assert_printed(m.Yvdot, -15.846, 3);
    assert_printed(m.Yrdot, -1.271, 3);
    assert_printed(m.Nvdot, -1.166, 3);
    assert_printed(m.Nrdot, -0.822, 3);
}

static void test_params_roundtrip(void **state)
{
    vmm_ship s;
    vmm_model a, b;
    vmm_err err;
    char path[256];
    const char *ships[2] = {"data/wpcc.ship", "data/kvlcc2.ship"};
    const char *params[2] = {"data/wpcc_mavmm.params", "data/kvlcc2_mavmm.params"};
    int f;
    vmm_model_kind kind;
    (void)state;
    snprintf(path, sizeof path, "%s/p.params", vmm_test_tmpdir());
    for (f = 0; f < 2; f++) {
        read_ship(&s, ships[f]);
        read_params(&a, &s, params[f]);
        assert_int_equal(vmm_params_write(&a, path, &err), 0);
        read_params(&b, &s, path);
        assert_memory_equal(&a, &b, sizeof a);
    }
    /* every model kind, every term set to a value needing 17 digits */
    read_ship(&s, "data/kvlcc2.ship");
    for (kind = VMM_LVMM; kind <= VMM_MAVMM; kind = (vmm_model_kind)(kind + 1)) {
        int d;
        size_t k;
        FILE *fp;
        char buf[8192];
        size_t n;
        assert_int_equal(vmm_model_init(&a, kind, &s), VMM_OK);
        for (d = 0; d < 3; d++)
            for (k = 0; k < vmm_model_nterms(&a, (vmm_dof)d); k++)
                if (vmm_model_flags(&a, (vmm_dof)d)[k] == VMM_TERM_FREE) {
                    vmm_model_coef(&a, (vmm_dof)d)[k] = (vmm_real)(1.0 / (3.0 + (double)k + 10.0 * d));
                    vmm_model_se(&a, (vmm_dof)d)[k] = (vmm_real)(k % 2 ? 0.0 : 1e-3 / 7.0);
                }
        a.Xudot = (vmm_real)(1.0 / 700.0); /* below m' = 0.019: a positive effective mass */
        a.Nrdot = (vmm_real)(-2.0 / 7.0);
        assert_int_equal(vmm_model_apply_ties(&a), VMM_OK);
        assert_int_equal(vmm_params_write(&a, path, &err), 0);
        read_params(&b, &s, path);
        assert_memory_equal(&a, &b, sizeof a);
        /* the written file marks fixed and tied terms */
        fp = fopen(path, "r");
        assert_non_null(fp);
        n = fread(buf, 1, sizeof buf - 1, fp);
        buf[n] = '\0';
        fclose(fp);
        assert_non_null(strstr(buf, "model "));
        assert_non_null(strstr(buf, "# tied"));
        if (kind != VMM_LVMM) assert_non_null(strstr(buf, "# fixed"));
    }
    remove(path);
}

static void expect_params_error(const vmm_ship *s, const char *text, const char *const *frags)
{
    vmm_model m;
    vmm_err err;
    size_t k;
    err.msg[0] = '\0';
    assert_int_equal(vmm_params_parse(&m, s, text, strlen(text), "p.params", &err), -1);
    for (k = 0; frags[k]; k++)
        if (!strstr(err.msg, frags[k])) {
            print_error("message '%s' lacks '%s'\n", err.msg, frags[k]);
            fail();
        }
}

static void test_params_errors(void **state)
{
    vmm_ship s;
    vmm_model m;
    vmm_err err;
    (void)state;
    read_ship(&s, "data/wpcc.ship");
    {
        const char *t =
            "# comment\nmodel mavmm\nXu -.02 .001\nNdelta -0.002\nXthrust 0.883 # fixed, agrees\n";
        assert_int_equal(vmm_params_parse(&m, &s, t, strlen(t), "p.params", &err), 0);
        assert_close(vmm_test_coef(&m, "Xu"), -0.02, VMM_TOL(1e-15, 1.2e-7), 0);
        assert_close(vmm_test_se(&m, "Xu"), 0.001, VMM_TOL(1e-15, 1.2e-7), 0);
        assert_close(vmm_test_coef(&m, "Ydelta"), -0.002 / (-2.42 / 5.014563106796117), VMM_TOL(1e-12, 1e-6),
                     0);                                 /* tie applied */
        assert_close(vmm_test_coef(&m, "Xuu"), 0, 0, 0); /* missing terms are zero */
    }
    {
        const char *f[] = {"p.params:2:1", "field 'Xuuu'", "unknown coefficient", "mavmm", NULL};
        expect_params_error(&s, "model mavmm\nXuuu 1\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xu'", "NaN", NULL};
        expect_params_error(&s, "model mavmm\nXu nan\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xu'", "not a number", "'abc'", NULL};
        expect_params_error(&s, "model mavmm\nXu abc\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xu'", "standard error", "not a number", NULL};
        expect_params_error(&s, "model mavmm\nXu 1 x\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xu'", "standard error", "negative", NULL};
        expect_params_error(&s, "model mavmm\nXu 1 -0.1\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xu'", "unexpected text", NULL};
        expect_params_error(&s, "model mavmm\nXu 1 0.1 0.2\n", f);
    }
    {
        const char *f[] = {"p.params:3", "field 'Xu'", "duplicate", "line 2", NULL};
        expect_params_error(&s, "model mavmm\nXu 1\nXu 2\n", f);
    }
    {
        const char *f[] = {"p.params:3", "field 'Yvdot'", "duplicate", NULL};
        expect_params_error(&s, "model mavmm\nYvdot 1\nYvdot 2\n", f);
    }
    {
        const char *f[] = {"p.params:1", "field 'model'", "unknown model 'mmg'", NULL};
        expect_params_error(&s, "model mmg\n", f);
    }
    {
        const char *f[] = {"p.params:1", "field 'model'", "first line", "'Xu'", NULL};
        expect_params_error(&s, "Xu 1\nmodel mavmm\n", f);
    }
    {
        const char *f[] = {"p.params", "field 'model'", "missing", NULL};
        expect_params_error(&s, "", f);
    }
    {
        const char *f[] = {"p.params:3", "field 'model'", "duplicate", NULL};
        expect_params_error(&s, "model mavmm\nXu 1\nmodel lvmm\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xthrust'", "fixed", "0.9", "0.883", NULL};
        expect_params_error(&s, "model mavmm\nXthrust 0.9\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Ythrust'", "fixed", "twin-screw", NULL};
        expect_params_error(&s, "model mavmm\nYthrust 0.07\n", f);
    }
    {
        const char *f[] = {"p.params:3", "field 'Ydelta'", "tied", "Ndelta", NULL};
        expect_params_error(&s, "model mavmm\nNdelta -0.002\nYdelta 0.003\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xudot'", "no standard error", NULL};
        expect_params_error(&s, "model mavmm\nXudot 0.001 0.1\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'Xuu'", "unknown coefficient", "lvmm", NULL};
        expect_params_error(&s, "model lvmm\nXuu 1\n", f);
    }
    assert_int_equal(vmm_params_read(&m, &s, "/nonexistent/p.params", &err), -1);
    assert_non_null(strstr(err.msg, "cannot open"));
}

/* The sec. 6 model has independent Ydelta and Ndelta (no ties): it is written with "ties none"
 * and reads back bit-exactly; "ties" errors name the line. */
static void test_params_ties_none(void **state)
{
    vmm_ship s;
    vmm_model a, b;
    vmm_err err;
    char path[256];
    (void)state;
    snprintf(path, sizeof path, "%s/brix.params", vmm_test_tmpdir());
    read_ship(&s, "data/wpcc.ship");
    assert_int_equal(vmm_brix(&a, &s, VMM_XUDOT_PUBLISHED), VMM_OK);
    assert_int_equal(a.tie_rudder, 0);
    assert_int_equal(vmm_params_write(&a, path, &err), 0);
    read_params(&b, &s, path);
    assert_int_equal(b.tie_rudder, 0);
    assert_int_equal(vmm_test_flag(&b, "Ydelta"), VMM_TERM_FREE);
    assert_close(vmm_test_coef(&b, "Ydelta"), (vmm_real)0.003, 0, 0); /* sec. 6: Ydelta = 0.003 ... */
    assert_close(vmm_test_coef(&b, "Ndelta"), (vmm_real)-0.0015, 1e-15,
                 0); /* ... Ndelta = -Ydelta/2, not tied */
    assert_memory_equal(&a, &b, sizeof a);
    remove(path);
    {
        const char *t = "model mavmm\nties none\nNdelta -0.002\nYdelta 0.003\n";
        assert_int_equal(vmm_params_parse(&b, &s, t, strlen(t), "p.params", &err), 0);
        assert_close(vmm_test_coef(&b, "Ydelta"), (vmm_real)0.003, 0, 0);
    }
    {
        const char *t = "model mavmm\nties rudder\nNdelta -0.002\n";
        assert_int_equal(vmm_params_parse(&b, &s, t, strlen(t), "p.params", &err), 0);
        assert_int_equal(vmm_test_flag(&b, "Ydelta"), VMM_TERM_TIED);
    }
    {
        const char *f[] = {"p.params:2", "field 'ties'", "'ties rudder' or 'ties none'", NULL};
        expect_params_error(&s, "model mavmm\nties maybe\n", f);
    }
    {
        const char *f[] = {"p.params:3", "field 'ties'", "duplicate", NULL};
        expect_params_error(&s, "model mavmm\nties none\nties none\n", f);
    }
    {
        const char *f[] = {"p.params:3", "field 'ties'", "before the coefficients", NULL};
        expect_params_error(&s, "model mavmm\nYdelta 0.003\nties none\n", f);
    }
}

/* ---- reader plausibility bounds (README, "Bad input"): at the edges, references by hand ---- */

/* The ship bounds: data/wpcc.ship has m = rho volume (ratio 1); m moved to just inside and just
 * outside [0.5, 2] rho volume, I_z to [0.001, 1] m L^2, B and T to L. */
static void test_ship_plausibility_edges(void **state)
{
    vmm_ship s, t;
    vmm_ship_issue is;
    double rv, mL2;
    (void)state;
    read_ship(&s, "data/wpcc.ship");
    assert_int_equal(vmm_ship_plausible(&s, &is), VMM_OK);
    rv = (double)s.rho * (double)s.volume;
    t = s;
    t.m = (vmm_real)(0.5 * rv * (1 + 1e-5));
    t.I_z = (vmm_real)(0.05 * (double)t.m * (double)t.L * (double)t.L);
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_OK);
    t.m = (vmm_real)(0.5 * rv * (1 - 1e-5));
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_ERANGE);
    assert_string_equal(is.field, "m");
    assert_close((double)is.value, 0.5 * (1 - 1e-5), VMM_TOL(1e-12, 1e-6), 0);
    t.m = (vmm_real)(2 * rv * (1 + 1e-5));
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_ERANGE);
    assert_true(is.lo == VMM_R(0.5) && is.hi == VMM_R(2.0));
    t = s;
    mL2 = (double)s.m * (double)s.L * (double)s.L;
    t.I_z = (vmm_real)(1.0 * mL2 * (1 - 1e-5));
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_OK);
    t.I_z = (vmm_real)(1.0 * mL2 * (1 + 1e-5));
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_ERANGE);
    assert_string_equal(is.field, "I_z");
    t.I_z = (vmm_real)(0.001 * mL2 * (1 - 1e-5));
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_ERANGE);
    t = s;
    t.B = t.L;
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_ERANGE);
    assert_string_equal(is.field, "B");
    t = s;
    t.T = t.L;
    assert_int_equal(vmm_ship_plausible(&t, &is), VMM_ERANGE);
    assert_string_equal(is.field, "T");
    assert_int_equal(vmm_ship_check(&t), VMM_ERANGE);
    /* a huge mass must not overflow into a pass */
    t = s;
    t.m = VMM_R(1e30);
    assert_int_equal(vmm_ship_check(&t), VMM_ERANGE);
}

/* The params bounds: |c| < 1000 (999 passes, 1000 fails); the effective sway mass m' - Yvdot'
 * with m' = m / (rho/2 L^3) computed here: Yvdot just below m' passes, just above fails. */
static void test_params_plausibility_edges(void **state)
{
    vmm_ship s;
    vmm_model m;
    vmm_err err;
    char text[256];
    double mp;
    (void)state;
    read_ship(&s, "data/wpcc.ship");
    assert_int_equal(vmm_params_parse(&m, &s, "model mavmm\nXu -999\n", 20, "p", &err), 0);
    assert_int_equal(vmm_params_parse(&m, &s, "model mavmm\nXu 1000\n", 20, "p", &err), -1);
    assert_non_null(strstr(err.msg, "p:2:4: field 'Xu': implausible"));
    mp = (double)s.m / (0.5 * (double)s.rho * pow((double)s.L, 3));
    snprintf(text, sizeof text, "model mavmm\nYvdot %.17g\n", mp * (1 - 1e-4));
    assert_int_equal(vmm_params_parse(&m, &s, text, strlen(text), "p", &err), 0);
    snprintf(text, sizeof text, "model mavmm\nYvdot %.17g\n", mp * (1 + 1e-4));
    assert_int_equal(vmm_params_parse(&m, &s, text, strlen(text), "p", &err), -1);
    assert_non_null(strstr(err.msg, "p:2: field 'Yvdot': implausible: the effective sway mass"));
    snprintf(text, sizeof text, "model mavmm\nXudot %.17g\n", mp * (1 + 1e-4));
    assert_int_equal(vmm_params_parse(&m, &s, text, strlen(text), "p", &err), -1);
    assert_non_null(strstr(err.msg, "p:2: field 'Xudot': implausible: the effective surge mass"));
    /* a determinant <= 0 with a positive diagonal: Yrdot Nvdot = (m' - Yvdot')(I_z' - Nrdot') */
    {
        double iz = (double)s.I_z / (0.5 * (double)s.rho * pow((double)s.L, 5)),
               xg = (double)s.x_G / (double)s.L;
        double c = sqrt(mp * iz) * 1.01;
        snprintf(text, sizeof text, "model mavmm\nYrdot %.17g\nNvdot %.17g\n", mp * xg - c, mp * xg - c);
        assert_int_equal(vmm_params_parse(&m, &s, text, strlen(text), "p", &err), -1);
        assert_non_null(strstr(err.msg, "p:2: field 'Yrdot': implausible: the sway-yaw mass matrix"));
        c = sqrt(mp * iz) * 0.99;
        snprintf(text, sizeof text, "model mavmm\nYrdot %.17g\nNvdot %.17g\n", mp * xg - c, mp * xg - c);
        assert_int_equal(vmm_params_parse(&m, &s, text, strlen(text), "p", &err), 0);
    }
}

/* ------------------------------------------------------------------ coefficient covariance files */

static vmm_ship cov_ship;
static vmm_model cov_model;

static void load_cov_model(void)
{
    read_ship(&cov_ship, "data/wpcc.ship");
    read_params(&cov_model, &cov_ship, "data/wpcc_mavmm.params");
}

/* vmm_model_cov_read of text written to dir/NAME; returns its status, err in *err. */
static int read_cov_text(vmm_model_cov *mc, const char *dir, const char *name, const char *text, vmm_err *err)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (text && vmm_test_write(path, text)) fail_msg("cannot write %s", path);
    return vmm_model_cov_read(mc, &cov_model, path, err);
}

static void expect_cov_error(const char *dir, const char *text, const char *w1, const char *w2)
{
    vmm_model_cov *mc = malloc(sizeof *mc);
    vmm_err err = VMM_ERR_INIT;
    int rc;
    assert_non_null(mc);
    rc = read_cov_text(mc, dir, "c.cov", text, &err);
    free(mc);
    if (rc != -1 || !strstr(err.msg, w1) || (w2 && !strstr(err.msg, w2)))
        fail_msg("cov file:\n%s\nrc %d, expected -1 with '%s'%s%s; got '%s'", text, rc, w1, w2 ? " and " : "",
                 w2 ? w2 : "", err.msg);
}

static void test_cov_empty_or_directory_is_an_error_not_zero_covariance(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char path[512];
    vmm_model_cov *mc = malloc(sizeof *mc);
    vmm_err err = VMM_ERR_INIT;
    (void)state;
    assert_non_null(mc);
    load_cov_model();
    expect_cov_error(dir, "", "c.cov:1", "no 'cov");
    expect_cov_error(dir, "# only a comment\n\n", "c.cov:2", "no 'cov");
    snprintf(path, sizeof path, "%s/d.cov", dir);
    assert_int_equal(mkdir(path, 0755), 0);
    assert_int_equal(vmm_model_cov_read(mc, &cov_model, path, &err), -1);
    assert_non_null(strstr(err.msg, "d.cov"));
    assert_non_null(strstr(err.msg, "directory"));
    /* a missing file is still "none" (1): the standard errors are used */
    snprintf(path, sizeof path, "%s/none.cov", dir);
    assert_int_equal(vmm_model_cov_read(mc, &cov_model, path, &err), 1);
    free(mc);
}

static void test_cov_duplicate_entry_is_an_error_naming_both_lines(void **state)
{
    const char *dir = vmm_test_tmpdir();
    (void)state;
    load_cov_model();
    expect_cov_error(dir, "cov Xu Xu 1e-6\ncov Yv Nr 1e-9\n# c\ncov Yv Nr 2e-9\n", "c.cov:4", "line 2");
    expect_cov_error(dir, "cov Yv Nr 1e-9\ncov Nr Yv 1e-9\n", "c.cov:2", "line 1");
    expect_cov_error(dir, "cov Xu Xu 1e-6\ncov Xu Xu 1e-6\n", "c.cov:2", "line 1");
}

static void test_cov_long_lines_read_with_the_right_line_number(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char *text = malloc(8192);
    vmm_model_cov *mc = malloc(sizeof *mc);
    vmm_err err = VMM_ERR_INIT;
    size_t q, i;
    (void)state;
    assert_non_null(text);
    assert_non_null(mc);
    load_cov_model();
    /* a 3000-character comment, then two entries; the values must be those given */
    strcpy(text, "# ");
    for (i = 0; i < 3000; i++) strcat(text, "x");
    strcat(text, "\ncov Xu Xu 4e-6    # a trailing comment\ncov Nr Nr 9e-6\n");
    if (read_cov_text(mc, dir, "long.cov", text, &err) != 0) fail_msg("%s", err.msg);
    q = vmm_model_cov_pos(mc, VMM_DOF_X, 0);
    assert_close(mc->cov[q * mc->n + q], 4e-6, 0, 0);
    /* an error after the long line names line 3, not a line counted in 511-byte pieces */
    strcpy(text, "# ");
    for (i = 0; i < 3000; i++) strcat(text, "y");
    strcat(text, "\ncov Xu Xu 4e-6\ncov Xu Nfoo 1e-6\n");
    expect_cov_error(dir, text, "c.cov:3", "Nfoo");
    /* a long entry line (padded with blanks) is read too */
    strcpy(text, "cov Xu Xu");
    for (i = 0; i < 1000; i++) strcat(text, " ");
    strcat(text, "4e-6\n");
    if (read_cov_text(mc, dir, "pad.cov", text, &err) != 0) fail_msg("%s", err.msg);
    free(text);
    free(mc);
}

static void test_cov_parse_in_memory_cr_only_lines(void **state)
{
    static const char cr[] = "cov Xu Xu 4e-6\rcov Xu Xu 4e-6\r";
    static const char ok[] = "params_digest 00000000000000ff\r\ncov Xu Xu 4e-6\r\ncov Nr Nr 9e-6";
    vmm_model_cov *mc = malloc(sizeof *mc);
    vmm_err err = VMM_ERR_INIT;
    uint64_t h = 1;
    size_t line = 7, q;
    (void)state;
    assert_non_null(mc);
    load_cov_model();
    /* CR-only line ends: two lines, the second a duplicate of the first */
    assert_int_equal(vmm_model_cov_parse(mc, &cov_model, cr, sizeof cr - 1, "mem", &h, &line, &err), -1);
    assert_non_null(strstr(err.msg, "mem:2"));
    assert_non_null(strstr(err.msg, "line 1"));
    /* CRLF, no final newline; the digest is handed back for the caller to check */
    if (vmm_model_cov_parse(mc, &cov_model, ok, sizeof ok - 1, "mem", &h, &line, &err))
        fail_msg("%s", err.msg);
    assert_true(h == UINT64_C(0xff));
    assert_int_equal(line, 1);
    q = vmm_model_cov_pos(mc, VMM_DOF_N, 1);
    assert_close(mc->cov[q * mc->n + q], 9e-6, 0, 0);
    free(mc);
}

static void test_cov_negative_variance_or_not_psd_is_an_error_naming_the_term(void **state)
{
    const char *dir = vmm_test_tmpdir();
    (void)state;
    load_cov_model();
    expect_cov_error(dir, "cov Xu Xu 1e-6\ncov Nr Nr -1e-6\n", "c.cov:2", "'Nr'");
    /* |correlation| = 2 between Yv and Nr: the leading block fails at Nr (Yv comes first) */
    expect_cov_error(dir, "cov Yv Yv 1e-6\ncov Nr Nr 1e-6\ncov Yv Nr 2e-6\n", "'Nr'",
                     "positive semidefinite");
    /* a correlation of 0.9 is fine */
    {
        vmm_model_cov *mc = malloc(sizeof *mc);
        vmm_err err = VMM_ERR_INIT;
        assert_non_null(mc);
        if (read_cov_text(mc, dir, "ok.cov", "cov Yv Yv 1e-6\ncov Nr Nr 1e-6\ncov Yv Nr 0.9e-6\n", &err))
            fail_msg("%s", err.msg);
        free(mc);
    }
}

static void test_cov_of_another_params_file_is_refused(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char p[512], pc[512];
    vmm_model_cov *mc = malloc(sizeof *mc), *back = malloc(sizeof *back);
    vmm_err err = VMM_ERR_INIT;
    size_t i;
    uint64_t h;
    (void)state;
    assert_non_null(mc);
    assert_non_null(back);
    load_cov_model();
    vmm_model_cov_from_se(mc, &cov_model);
    for (i = 0; i < mc->n; i++) mc->cov[i * mc->n + i] = 1e-8 * (double)(i + 1);
    mc->cov[0 * mc->n + 1] = mc->cov[1 * mc->n + 0] = 3e-9;
    snprintf(p, sizeof p, "%s/P", dir);
    snprintf(pc, sizeof pc, "%s/P.cov", dir);
    if (vmm_params_cov_write(&cov_model, NULL, mc, p, &err)) fail_msg("%s", err.msg);
    /* the digest line is the FNV-1a 64 of P (checked against a digest computed here, byte by byte) */
    {
        FILE *f = fopen(p, "rb");
        char line[64];
        int c;
        h = UINT64_C(0xcbf29ce484222325);
        assert_non_null(f);
        while ((c = fgetc(f)) != EOF) h = (h ^ (uint64_t)(unsigned char)c) * UINT64_C(0x100000001b3);
        fclose(f);
        snprintf(line, sizeof line, "params_digest %016llx\n", (unsigned long long)h);
        assert_int_equal(vmm_test_run(NULL, 0, "grep -qx '%.30s' '%s'", line, pc), 0);
    }
    if (vmm_model_cov_read(back, &cov_model, pc, &err)) fail_msg("%s", err.msg);
    assert_int_equal(back->n, mc->n);
    for (i = 0; i < mc->n * mc->n; i++) assert_true(back->cov[i] == mc->cov[i]); /* %.17g: exact */
    /* P changed by another identification (here: one coefficient rewritten): P.cov is refused */
    {
        vmm_model other = cov_model;
        other.N[1] = (vmm_real)-0.04;
        if (vmm_params_write(&other, p, &err)) fail_msg("%s", err.msg);
    }
    assert_int_equal(vmm_model_cov_read(back, &cov_model, pc, &err), -1);
    assert_non_null(strstr(err.msg, "P.cov does not belong to"));
    assert_non_null(strstr(err.msg, "re-run vmm identify or delete it"));
    /* an older .cov without a digest line is read (with a warning on stderr) */
    assert_int_equal(
        vmm_test_run(NULL, 0, "grep -v params_digest '%s' > '%s.new' && mv '%s.new' '%s'", pc, pc, pc, pc),
        0);
    assert_int_equal(vmm_model_cov_read(back, &cov_model, pc, &err), 0);
    /* a bad digest field */
    expect_cov_error(dir, "params_digest 12zz\ncov Xu Xu 1e-6\n", "c.cov:1", "params_digest");
    expect_cov_error(dir, "params_digest 0123456789abcdef\nparams_digest 0123456789abcdef\ncov Xu Xu 1e-6\n",
                     "c.cov:2", "line 1");
    free(mc);
    free(back);
}

static void test_params_and_cov_pair_with_cov_unwritable_replaces_neither(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char p[512], pc[512];
    vmm_model_cov *mc = malloc(sizeof *mc);
    vmm_err err = VMM_ERR_INIT;
    struct stat st;
    (void)state;
    assert_non_null(mc);
    load_cov_model();
    vmm_model_cov_from_se(mc, &cov_model);
    snprintf(p, sizeof p, "%s/P", dir);
    snprintf(pc, sizeof pc, "%s/P.cov", dir);
    assert_int_equal(vmm_test_write(p, "old\n"), 0);
    assert_int_equal(mkdir(pc, 0755), 0);
    assert_int_equal(vmm_params_cov_write(&cov_model, NULL, mc, p, &err), -1);
    assert_non_null(strstr(err.msg, "P.cov"));
    assert_int_equal(vmm_test_run(NULL, 0, "printf 'old\\n' | cmp -s - '%s'", p), 0);
    assert_int_equal(stat(pc, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_int_equal(vmm_test_run(NULL, 0, "ls -A '%s' | grep -q '^\\.'", dir), 1); /* no temporaries left */
    assert_int_equal(vmm_params_cov_write(&cov_model, NULL, mc, "-", &err), -1);
    free(mc);
}

/* The rudder inflow's check (vmm_ship_rudder_check) applies to a file that gives a rudder_*
 * field: a ship file that gives none is not refused for the defaults it never wrote (x_r' 0.0714
 * makes the default tie denominator x_r' + 0.312 * -0.464 negative; D 200 m is beyond the
 * slipstream's (0, 127]); with one rudder field given the same ship is refused at the line of
 * the field named (a defaulted one: at the first rudder field's, said so). */
#define SHIP_XR(xr, d)                                                                                       \
    "L 7\nB 1.2688\nT .455\nCB 0.81\nvolume 3.27\nm 3272\nI_z 9908.58464288\nx_G 0.2436\nrho 1000\n"         \
    "n_prop 1\nD " d "\nx_p -3.38\nx_r " xr "\nw_p0 0.4\ntdf 0.245\nlambda 45.7\nspeed 1.18\n"               \
    "rudder_rate 15.68\n"
static void test_ship_rudder_defaults_no_error_of_the_file(void **state)
{
    static const char *const ok[] = {SHIP_XR("0.5", "0.204"), SHIP_XR("-3.5", "200")};
    vmm_ship s;
    vmm_err err = VMM_ERR_INIT;
    size_t i;
    (void)state;
    for (i = 0; i < 2; i++) {
        if (vmm_ship_parse(&s, ok[i], strlen(ok[i]), "s.ship", &err)) fail_msg("refused: %s", err.msg);
        assert_int_equal(vmm_ship_check(&s), VMM_OK);
        assert_true(vmm_ship_rudder_check(&s, NULL) != VMM_OK); /* the rudder term would refuse it */
    }
    {
        const char *f[] = {"s.ship:19: field 'rudder_x_H': x_r' + a_H x_H' = -0.0733", "x_r' = 0.0714",
                           "(the field not given: its default)", NULL};
        expect_ship_error(SHIP_XR("0.5", "0.204") "rudder_eps 1.0\n", f);
    }
    {
        const char *f[] = {"s.ship:20: field 'rudder_x_H': x_r' + a_H x_H' = ", NULL};
        expect_ship_error(SHIP_XR("0.5", "0.204") "rudder_eps 1.0\nrudder_x_H -0.5\n", f);
    }
    {
        const char *f[] = {"s.ship:11: field 'D': out of range", "(0, 127]", "): 200", NULL};
        expect_ship_error(SHIP_XR("-3.5", "200") "rudder_kappa 0.4\n", f);
    }
}

/* A rudder term refused for the ship's rudder inflow names the field and its problem (it said
 * "invalid argument" and listed all eight fields): in a term list, a parameter file's 'terms'
 * line and for a ship built in memory (no inflow set: rudder_eps 0). */
static void test_rudder_term_refused_names_the_ship_field(void **state)
{
    static const char xr[] = SHIP_XR("0.5", "0.204"), big_d[] = SHIP_XR("-3.5", "200");
    static const char params[] = "model custom\nterms Xu\nterms Yv Nv Nrudder Yrudder\nXu -0.02\n";
    vmm_ship s;
    vmm_model m;
    vmm_err err = VMM_ERR_INIT;
    (void)state;
    assert_int_equal(vmm_ship_parse(&s, xr, strlen(xr), "s.ship", &err), 0);
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &s), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&m, &s, "Nv,Nrudder", "option --terms", &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg,
                           "option --terms: item 2: field 'Nrudder': cannot add it: the ship's rudder "
                           "inflow: field 'rudder_x_H': x_r' + a_H x_H' = -0.0733"));
    assert_int_equal(vmm_params_parse(&m, &s, params, strlen(params), "p.params", &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "p.params:3:"));
    assert_non_null(
        strstr(err.msg, "field 'Nrudder': cannot add it: the ship's rudder inflow: field 'rudder_x_H'"));
    assert_int_equal(vmm_ship_parse(&s, big_d, strlen(big_d), "s.ship", &err), 0);
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &s), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&m, &s, "Xrudder", "option --add-terms", &err), -1);
    assert_non_null(strstr(err.msg,
                           "field 'Xrudder': cannot add it: the ship's rudder inflow: field 'D': out of "
                           "range (propeller diameter [m]; the rudder inflow's slipstream needs it in "
                           "(0, 127]): 200"));
    s.rudder_eps = s.rudder_kappa = s.rudder_eta = s.rudder_gamma_p = s.rudder_gamma_m = 0;
    s.rudder_l_R = s.rudder_a_H = s.rudder_x_H = 0;
    s.D = VMM_R(0.204);
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &s), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&m, &s, "Yv Nrudder", "terms", &err), -1);
    assert_non_null(strstr(err.msg,
                           "field 'Nrudder': cannot add it: the ship's rudder inflow: field "
                           "'rudder_eps': out of range (rudder flow-speed ratio epsilon, in (0, 3] [-]): 0"));
    /* a term that is not the rudder's keeps its own message */
    assert_int_equal(vmm_model_add_term_list(&m, &s, "Yv Nvvq", "terms", &err), -1);
    assert_null(strstr(err.msg, "rudder"));
}

/* A custom model: 'terms' lines, written back in evaluation order and read bit-exactly (also
 * with ties off and with a Y-only and an N-only monomial); term-list errors name file, line,
 * column and field (the files of tests/bad: test_bad_input.c). */
/* The name lists' one tokenizer: blanks, tabs and commas separate, in any mix and number; the
   items come back in order with their lengths, the list untouched; an empty or all-separator list
   has none. */
static void test_list_next_items_and_separators(void **state)
{
    const char *const list = " ,Yvvv,\tNvvv  Xvvvv,,";
    const char *p = list, *b = NULL;
    (void)state;
    assert_int_equal(vmm_list_next(&p, &b), 4);
    assert_memory_equal(b, "Yvvv", 4);
    assert_ptr_equal(b, list + 2);
    assert_int_equal(vmm_list_next(&p, &b), 4);
    assert_memory_equal(b, "Nvvv", 4);
    assert_int_equal(vmm_list_next(&p, &b), 5);
    assert_memory_equal(b, "Xvvvv", 5);
    assert_int_equal(vmm_list_next(&p, &b), 0);
    assert_int_equal(vmm_list_next(&p, &b), 0); /* stays at the end */
    assert_int_equal(*p, '\0');
    p = " \t,, ";
    assert_int_equal(vmm_list_next(&p, &b), 0);
    p = "";
    assert_int_equal(vmm_list_next(&p, &b), 0);
    {
        /* a tab now separates the --terms list too (vmm_model_add_term_list) */
        vmm_ship ship;
        vmm_model m;
        vmm_err err = VMM_ERR_INIT;
        assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
        assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &ship), VMM_OK);
        assert_int_equal(vmm_model_add_term_list(&m, &ship, "Xu\tYv,Nv\tNr", "test", &err), 0);
        assert_int_equal(m.nX, 1);
        assert_int_equal(m.nYN, 2);
    }
    {
        /* the copying form: the name with its NUL when it fits (length < size), "" otherwise */
        char nm[5] = "junk";
        p = " Nvvv,Xvvvv\tY";
        assert_int_equal(vmm_list_next_name(nm, sizeof nm, &p, &b), 4);
        assert_string_equal(nm, "Nvvv");
        assert_int_equal(vmm_list_next_name(nm, sizeof nm, &p, &b), 5); /* 5 characters: too long */
        assert_string_equal(nm, "");
        assert_memory_equal(b, "Xvvvv", 5);
        assert_int_equal(vmm_list_next_name(nm, sizeof nm, &p, &b), 1);
        assert_string_equal(nm, "Y");
        assert_int_equal(vmm_list_next_name(nm, sizeof nm, &p, &b), 0);
    }
}

static void test_params_custom(void **state)
{
    vmm_ship s;
    vmm_model a, b;
    vmm_err err;
    char path[256], buf[8192];
    size_t i, k, n;
    int ties, d;
    FILE *fp;
    (void)state;
    snprintf(path, sizeof path, "%s/custom.params", vmm_test_tmpdir());
    read_ship(&s, "data/kvlcc2.ship");
    for (ties = 0; ties < 2; ties++) {
        static const char *const terms[] = {"Xu",   "Xuu", "Xvvvv",    "Xthrust", "Yv",     "Nv",
                                            "Yvvv", "Nr",  "Nvvdelta", "Yrrr",    "Ndelta", NULL};
        assert_int_equal(vmm_model_init(&a, VMM_CUSTOM, &s), VMM_OK);
        assert_int_equal(vmm_model_set_ties(&a, ties), VMM_OK);
        for (i = 0; terms[i]; i++) assert_int_equal(vmm_model_add_term(&a, &s, terms[i]), VMM_OK);
        for (d = 0; d < 3; d++)
            for (k = 0; k < vmm_model_nterms(&a, (vmm_dof)d); k++)
                if (vmm_model_flags(&a, (vmm_dof)d)[k] == VMM_TERM_FREE) {
                    vmm_model_coef(&a, (vmm_dof)d)[k] = (vmm_real)(1.0 / (3.0 + (double)k + 10.0 * d));
                    vmm_model_se(&a, (vmm_dof)d)[k] = (vmm_real)(k % 2 ? 0.0 : 1e-3 / 7.0);
                }
        a.Yvdot = (vmm_real)(-1.0 / 7.0);
        assert_int_equal(vmm_model_apply_ties(&a), VMM_OK);
        assert_int_equal(vmm_params_write(&a, path, &err), 0);
        read_params(&b, &s, path);
        assert_memory_equal(&a, &b, sizeof a);
        fp = fopen(path, "r");
        assert_non_null(fp);
        n = fread(buf, 1, sizeof buf - 1, fp);
        buf[n] = '\0';
        fclose(fp);
        assert_non_null(strstr(buf, "model custom\n"));
        assert_non_null(strstr(buf, "terms Xu Xuu Xvvvv Xthrust\n"));
        if (ties) {
            assert_non_null(strstr(buf, "terms Yv Nv Yvvv Nr Yvvdelta Nvvdelta Yrrr Ydelta Ndelta\n"));
        } else {
            assert_non_null(strstr(buf, "ties none\n"));
            assert_non_null(strstr(buf, "terms Yv Nv Yvvv Nr Nvvdelta Yrrr Ndelta\n"));
        }
        assert_null(strstr(buf, "\nNvvv")); /* absent terms are not written */
        assert_null(strstr(buf, "\nYr "));
    }
    remove(path);
    /* missing terms are zero, fixed ones the ship's; errors of the custom syntax */
    {
        const char *t = "model custom\nterms Xu Xthrust\nterms Yv,Nv\nXu -0.02\n";
        vmm_dof dof;
        assert_int_equal(vmm_params_parse(&b, &s, t, strlen(t), "p.params", &err),
                         -1); /* "Yv,Nv" is one word */
        t = "model custom\nterms Xu Xthrust\nterms Yv Nv\nXu -0.02\n";
        assert_int_equal(vmm_params_parse(&b, &s, t, strlen(t), "p.params", &err), 0);
        assert_int_equal(b.kind, VMM_CUSTOM);
        assert_close(vmm_test_coef(&b, "Xthrust"), (double)(VMM_R(1.0) - s.tdf), 0, 0);
        assert_close(vmm_test_coef(&b, "Nv"), 0, 0, 0);
        assert_int_equal(vmm_model_find_term(&b, "Nr", &dof, &k), VMM_ENOTFOUND);
    }
    {
        const char *f[] = {"p.params:2:1", "field 'terms'", "only a 'model custom'", NULL};
        expect_params_error(&s, "model mavmm\nterms Yvvv\n", f);
    }
    {
        const char *f[] = {"p.params:2:1", "field 'terms'", "missing", NULL};
        expect_params_error(&s, "model custom\nXu 1\n", f);
    }
    {
        const char *f[] = {"p.params:4:1", "field 'terms'", "before the values", NULL};
        expect_params_error(&s, "model custom\nterms Xu Yv Nv\nXu 1\nterms Xuu\n", f);
    }
    {
        const char *f[] = {"p.params:3", "field 'ties'", "before the 'terms'", NULL};
        expect_params_error(&s, "model custom\nterms Xu Yv Nv\nties none\n", f);
    }
    {
        const char *f[] = {"p.params:2", "field 'terms'", "no term named", NULL};
        expect_params_error(&s, "model custom\nterms\n", f);
    }
    {
        const char *f[] = {"p.params:2:10", "field 'Xu'", "duplicate term", NULL};
        expect_params_error(&s, "model custom\nterms Xu Xu\n", f);
    }
    /* the option lists of vmm identify */
    assert_int_equal(vmm_model_init(&a, VMM_MAVMM, &s), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&a, &s, "Yvvv,Nvvv Xvvvv", "option --add-terms", &err), 0);
    assert_int_equal(a.kind, VMM_CUSTOM);
    assert_int_equal(a.nX, 7);
    assert_int_equal(vmm_model_add_term_list(&a, &s, "Yvvr,Yfoo", "option --add-terms", &err), -1);
    assert_non_null(strstr(err.msg, "option --add-terms: item 2: field 'Yfoo': unknown term"));
    assert_int_equal(vmm_model_add_term_list(&a, &s, "Yvrr,Yvrr", "option --terms", &err), -1);
    assert_non_null(strstr(err.msg, "item 2: field 'Yvrr': duplicate term (first named as item 1)"));
    assert_int_equal(vmm_model_add_term_list(&a, &s, ",", "option --terms", &err), -1);
    assert_non_null(strstr(err.msg, "no term named"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ship_files),
        cmocka_unit_test(test_ship_roundtrip),
        cmocka_unit_test(test_ship_errors),
        cmocka_unit_test(test_ship_rudder_defaults_no_error_of_the_file),
        cmocka_unit_test(test_rudder_term_refused_names_the_ship_field),
        cmocka_unit_test(test_params_wpcc),
        cmocka_unit_test(test_params_kvlcc2),
        cmocka_unit_test(test_params_roundtrip),
        cmocka_unit_test(test_params_errors),
        cmocka_unit_test(test_params_ties_none),
        cmocka_unit_test(test_ship_plausibility_edges),
        cmocka_unit_test(test_params_plausibility_edges),
        cmocka_unit_test(test_cov_empty_or_directory_is_an_error_not_zero_covariance),
        cmocka_unit_test(test_cov_duplicate_entry_is_an_error_naming_both_lines),
        cmocka_unit_test(test_cov_long_lines_read_with_the_right_line_number),
        cmocka_unit_test(test_cov_parse_in_memory_cr_only_lines),
        cmocka_unit_test(test_cov_negative_variance_or_not_psd_is_an_error_naming_the_term),
        cmocka_unit_test(test_cov_of_another_params_file_is_refused),
        cmocka_unit_test(test_params_and_cov_pair_with_cov_unwritable_replaces_neither),
        cmocka_unit_test(test_list_next_items_and_separators),
        cmocka_unit_test(test_params_custom),
    };
    return cmocka_run_group_tests_name("io", tests, NULL, NULL);
}
