/* HSVA KVLCC2 loader: the 13 files of data/kvlcc2/hsva (vendored; fails, saying so, when missing)
 * load with the README's row counts and durations; units (psi in rad, approach speed ~1.18 m/s);
 * the yaw-rate column agrees with dpsi/dt; the earth-fixed velocity columns agree with dx0/dt;
 * the rudder sign follows the method (delta > 0 turns to port). Malformed texts give errors
 * naming file and line (always run). */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "vmm/host/hsva.h"
#include "vmm/host/run.h"

static const struct {
    const char *file;
    size_t rows;
    double duration;
} files[13] = {
    {"HSVA_CPMC_KVLCC2_Z_05_01.dat", 2901, 145},   {"HSVA_CPMC_KVLCC2_Z_10_01.dat", 3301, 165},
    {"HSVA_CPMC_KVLCC2_Z_10_05.dat", 3501, 175},   {"HSVA_CPMC_KVLCC2_Z_10_10_P.dat", 1321, 66},
    {"HSVA_CPMC_KVLCC2_Z_10_10_S.dat", 1341, 67},  {"HSVA_CPMC_KVLCC2_Z_15_01.dat", 3301, 165},
    {"HSVA_CPMC_KVLCC2_Z_15_05.dat", 3701, 185},   {"HSVA_CPMC_KVLCC2_Z_20_05.dat", 3541, 177},
    {"HSVA_CPMC_KVLCC2_Z_20_10_P.dat", 3801, 190}, {"HSVA_CPMC_KVLCC2_Z_20_10_S.dat", 3801, 190},
    {"HSVA_CPMC_KVLCC2_Z_25_05.dat", 3701, 185},   {"HSVA_CPMC_KVLCC2_Z_30_05.dat", 4001, 200},
    {"HSVA_CPMC_KVLCC2_Z_35_05.dat", 4201, 210},
};

#define COL(run, name) col_or_fail(run, name)
static int col_or_fail(const vmm_run *run, const char *name)
{
    int c = vmm_run_col(run, name);
    if (c < 0) {
        print_error("column '%s' missing\n", name);
        fail();
    }
    return c;
}

static void test_all_files(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    size_t f;
    double worst_r = 0, worst_rel = 0, worst_xd = 0;
    (void)state;
    if (!dir) {
        fail_msg("test_hsva: data/kvlcc2/hsva is missing (vendored in the repository)");
    }
    for (f = 0; f < 13; f++) {
        char path[512];
        vmm_run run;
        vmm_err err;
        size_t i, n;
        int ct, cx, cpsi, cu, cv, cr, cd, cth, crev, cxd, cyd, cphi;
        double s_rr = 0, s_dd = 0, s_xd = 0, u0 = 0, sdd = 0, max_psi = 0, max_phi = 0, cross = 0;
        snprintf(path, sizeof path, "%s/%s", dir, files[f].file);
        if (vmm_hsva_read(&run, path, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        assert_int_equal(run.n, files[f].rows);
        assert_int_equal(run.ncol, 14);
        ct = COL(&run, "time");
        cx = COL(&run, "x0");
        cpsi = COL(&run, "psi");
        cu = COL(&run, "u");
        cv = COL(&run, "v");
        cr = COL(&run, "r");
        cd = COL(&run, "delta");
        cth = COL(&run, "thrust");
        crev = COL(&run, "rev");
        cxd = COL(&run, "x0_dot");
        cyd = COL(&run, "y0_dot");
        cphi = COL(&run, "phi");
        (void)COL(&run, "y0");
        (void)COL(&run, "torque");
        n = run.n;
        /* 20 Hz, duration as in the README table; file lines: 4 header lines, data from line 5 */
        assert_close(VMM_RUN_AT(&run, n - 1, ct) - VMM_RUN_AT(&run, 0, ct), files[f].duration, 0, 1e-6);
        assert_int_equal(vmm_run_line(&run, 0), 5);
        for (i = 0; i + 1 < n; i++)
            assert_close(VMM_RUN_AT(&run, i + 1, ct) - VMM_RUN_AT(&run, i, ct), 0.05, 0, 1e-9);
        for (i = 0; i < 20; i++) u0 += VMM_RUN_AT(&run, i, cu) / 20;
        /* approach speed about 1.18 m/s (README, method sec. 13) in the first second */
        assert_close(u0, 1.18, 0, 0.03);
        for (i = 1; i + 1 < n; i++) {
            double h2 = VMM_RUN_AT(&run, i + 1, ct) - VMM_RUN_AT(&run, i - 1, ct);
            double dpsi = (VMM_RUN_AT(&run, i + 1, cpsi) - VMM_RUN_AT(&run, i - 1, cpsi)) / h2;
            double dx0 = (VMM_RUN_AT(&run, i + 1, cx) - VMM_RUN_AT(&run, i - 1, cx)) / h2;
            double d = VMM_RUN_AT(&run, i, cr) - dpsi;
            double dr = (VMM_RUN_AT(&run, i + 1, cr) - VMM_RUN_AT(&run, i - 1, cr)) / h2;
            double uu = VMM_RUN_AT(&run, i, cu), vv = VMM_RUN_AT(&run, i, cv);
            double xd = VMM_RUN_AT(&run, i, cxd), yd = VMM_RUN_AT(&run, i, cyd);
            s_rr += d * d;
            s_dd += dpsi * dpsi;
            s_xd += (xd - dx0) * (xd - dx0);
            /* rotation to ship axes keeps the speed */
            assert_close(uu * uu + vv * vv, xd * xd + yd * yd, 1e-12, 1e-15);
            sdd += VMM_RUN_AT(&run, i, cd) * dr;
            cross += VMM_RUN_AT(&run, i, cphi) * uu * VMM_RUN_AT(&run, i, cr);
            if (fabs(VMM_RUN_AT(&run, i, cpsi)) > max_psi) max_psi = fabs(VMM_RUN_AT(&run, i, cpsi));
            if (fabs(VMM_RUN_AT(&run, i, cphi)) > max_phi) max_phi = fabs(VMM_RUN_AT(&run, i, cphi));
            assert_true(VMM_RUN_AT(&run, i, cth) > 20 && VMM_RUN_AT(&run, i, cth) < 80); /* N */
            assert_close(VMM_RUN_AT(&run, i, crev), 10.23, 0, 0.05);                     /* 1/s */
            assert_true(fabs(VMM_RUN_AT(&run, i, cd)) <= 36 * VMM_PI_D / 180);           /* rad */
        }
        s_rr = sqrt(s_rr / (double)(n - 2));
        s_dd = sqrt(s_dd / (double)(n - 2));
        s_xd = sqrt(s_xd / (double)(n - 2));
        /* yaw rate vs dpsi/dt (central differences): rms difference below 0.0015 rad/s
           (0.086 deg/s) and below 15 % of the rms yaw rate; measured 0.0005-0.0008 rad/s, 2-10 % */
        assert_true(s_rr < 0.0015);
        assert_true(s_rr < 0.15 * s_dd);
        /* the earth-fixed velocity columns are dx0/dt: rms difference below 0.002 m/s */
        assert_true(s_xd < 0.002);
        /* psi is in radians: a zigzag of at most 35 deg rudder stays within +-0.6 rad but turns
           more than 1 deg; phi (roll) is well below 2 deg */
        assert_true(max_psi < 0.6 && max_psi > 1.0 * VMM_PI_D / 180);
        assert_true(max_phi < 2.0 * VMM_PI_D / 180);
        /* delta > 0 turns to port (method sec. 1): delta and yaw acceleration anti-correlated */
        assert_true(sdd < 0);
        /* the ship heels outward in a turn: phi against u*r negative */
        assert_true(cross < 0);
        if (s_rr > worst_r) worst_r = s_rr;
        if (s_rr / s_dd > worst_rel) worst_rel = s_rr / s_dd;
        if (s_xd > worst_xd) worst_xd = s_xd;
        vmm_run_free(&run);
    }
    print_message(
        "hsva: 13 files; worst rms(r - dpsi/dt) %.5f rad/s (%.1f %% of rms dpsi/dt); worst rms(x0_dot - "
        "dx0/dt) %.5f m/s\n",
        worst_r, 100 * worst_rel, worst_xd);
}

static const char head[] =
    " HSVA, experimental data CPMC\n KVLCC2\n Z35M-0/5M-0 \xb0\n Time series of motions\n";

static void expect(const char *body, const char *const *frags)
{
    char text[4096];
    vmm_run run;
    vmm_err err;
    size_t k;
    snprintf(text, sizeof text, "%s%s", body[0] == '!' ? "" : head, body[0] == '!' ? body + 1 : body);
    err.msg[0] = '\0';
    if (!frags) {
        if (vmm_hsva_parse(&run, text, strlen(text), "h.dat", &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        vmm_run_free(&run);
        return;
    }
    assert_int_equal(vmm_hsva_parse(&run, text, strlen(text), "h.dat", &err), -1);
    assert_int_equal(run.n, 0);
    for (k = 0; frags[k]; k++)
        if (!strstr(err.msg, frags[k])) {
            print_error("message '%s' lacks '%s'\n", err.msg, frags[k]);
            fail();
        }
}

#define ROW                                                                                                  \
    "  .000000000  2.93  .00045  .043137920  1.1783  .00051  .0382  -.0082  -.0122  10.2295  40.85  1.01\n"
#define ROW2                                                                                                 \
    "  .050000000  2.99  .00046  .043510710  1.1781  .00078  .0375  -.0059  -.0122  10.2295  40.81  1.01\n"

static void test_parse_small(void **state)
{
    vmm_run run;
    vmm_err err;
    char text[1024];
    (void)state;
    snprintf(text, sizeof text, "%s%s%s\n\n", head, ROW, ROW2);
    assert_int_equal(vmm_hsva_parse(&run, text, strlen(text), "h.dat", &err), 0);
    assert_int_equal(run.n, 2);
    assert_int_equal(vmm_run_line(&run, 1), 6);
    /* independent: the numbers typed above, converted by hand */
    assert_close(VMM_RUN_AT(&run, 0, vmm_run_col(&run, "psi")), 0.043137920 * VMM_PI_D / 180, 1e-15, 0);
    assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "r")), 0.0375 * VMM_PI_D / 180, 1e-15, 0);
    assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "phi")), -0.0059 * VMM_PI_D / 180, 1e-15, 0);
    assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "delta")), -0.0122 * VMM_PI_D / 180, 1e-15, 0);
    assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "thrust")), 40.81, 1e-15, 0);
    assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "rev")), 10.2295, 1e-15, 0);
    assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "torque")), 1.01, 1e-15, 0);
    assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "x0_dot")), 1.1781, 1e-15, 0);
    {
        double psi = 0.043510710 * VMM_PI_D / 180;
        assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "u")), 1.1781 * cos(psi) + 0.00078 * sin(psi),
                     1e-14, 0);
        assert_close(VMM_RUN_AT(&run, 1, vmm_run_col(&run, "v")), -1.1781 * sin(psi) + 0.00078 * cos(psi),
                     1e-12, 1e-16);
    }
    vmm_run_free(&run);
}

static void test_parse_errors(void **state)
{
    (void)state;
    {
        const char *f[] = {"h.dat:6", "wrong number of fields: 11", NULL};
        expect(ROW "  .05 1 2 3 4 5 6 7 8 9 10\n", f);
    }
    {
        const char *f[] = {"h.dat:5:", "column 'thrust'", "not a number", "'4O.85'", NULL};
        expect("  .000000000  2.93  .00045  .0431  1.17  .0005  .038  -.008  -.012  10.2  4O.85  1.01\n", f);
    }
    {
        const char *f[] = {"h.dat:5", "column 'psi'", "NaN", NULL};
        expect("  0 2.93 .00045 nan 1.17 .0005 .038 -.008 -.012 10.2 40.85 1.01\n", f);
    }
    {
        const char *f[] = {"h.dat:6", "column 'time'", "repeats", NULL};
        expect(ROW ROW, f);
    }
    {
        const char *f[] = {"h.dat:1", "header", NULL};
        expect("!" ROW ROW2 ROW2 ROW2 ROW2, f);
    }
    {
        const char *f[] = {"h.dat", "header only", NULL};
        expect("", f);
    }
    {
        const char *f[] = {"h.dat", "empty file", NULL};
        expect("!", f);
    }
    {
        const char *f[] = {"h.dat:2", "inside the header", NULL};
        expect("! HSVA\n KVLCC2", f);
    }
    {
        const char *f[] = {"h.dat:5", "NUL", NULL};
        vmm_run run;
        vmm_err err;
        char text[512];
        size_t n = (size_t)snprintf(text, sizeof text, "%s  .0 1 2", head);
        text[n] = '\0';
        text[n + 1] = '3';
        text[n + 2] = '\n';
        assert_int_equal(vmm_hsva_parse(&run, text, n + 3, "h.dat", &err), -1);
        assert_non_null(strstr(err.msg, f[0]));
        assert_non_null(strstr(err.msg, f[1]));
    }
    {
        const char *f[] = {"cannot open", NULL};
        vmm_run run;
        vmm_err err;
        assert_int_equal(vmm_hsva_read(&run, "/nonexistent/x.dat", &err), -1);
        assert_non_null(strstr(err.msg, f[0]));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_all_files),
        cmocka_unit_test(test_parse_small),
        cmocka_unit_test(test_parse_errors),
    };
    return cmocka_run_group_tests_name("hsva", tests, NULL, NULL);
}
