/* test_cmd_gaps: vmm filter --covariances and its NIS hint; vmm select --out.
 *  - filter --covariances kvlcc2 gives byte for byte the output of the method's KVLCC2
 *    later-pass values typed as options (q_u 0.003, q_v 0.003, q_r 0.0019, e_pos 0.1 m,
 *    e_psi 1 deg); --covariances FILE the output of --settings FILE; an unknown name exits 1;
 *  - a filter told of far too large measurement errors (e_pos 20 m, e_psi 20 deg) states a mean
 *    NIS below half its expected value and prints the hint (errors smaller than assumed);
 *  - select --out writes a parameter file that reads back as the model the table names;
 *  - identify warns on stderr (without --report) about a free term whose VIF exceeds 1000, with
 *    the VIF that --report prints for it (an AVMM from one KVLCC2 zigzag); vmm_identify_warnings on a made-up
 *    result: VIF = cov D^2 / sigma2 by hand, and Yv > 0, Ndelta > 0 flagged, Nr < 0 not. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "vmm/host/collinearity.h"
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/model.h"

#define SIM "--ship data/wpcc.ship --params data/wpcc_mavmm.params"
static char out[1 << 16], out2[1 << 16];

static void simulate(const char *tmp, const char *man, const char *name)
{
    if (vmm_test_run(out, sizeof out, "%s simulate " SIM " --manoeuvre %s --dt 0.5 --duration 60 --out %s/%s",
                     vmm_test_prog(), man, tmp, name))
        fail_msg("simulate: %s", out);
}

static void test_filter_covariances(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    (void)s;
    simulate(tmp, "zigzag:10/10", "z.csv");
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s filter " SIM " %s/z.csv --covariances kvlcc2 --out - 2>/dev/null",
                                  vmm_test_prog(), tmp),
                     0);
    assert_int_equal(vmm_test_run(out2, sizeof out2,
                                  "%s filter " SIM " %s/z.csv --q-u 0.003 --q-v 0.003 --q-r 0.0019 "
                                  "--e-pos 0.1 --e-psi 1 --out - 2>/dev/null",
                                  vmm_test_prog(), tmp),
                     0);
    assert_true(strlen(out) > 1000);
    assert_string_equal(out, out2);
    /* the defaults differ from the preset (else the comparison above proves nothing) */
    assert_int_equal(vmm_test_run(out2, sizeof out2, "%s filter " SIM " %s/z.csv --out - 2>/dev/null",
                                  vmm_test_prog(), tmp),
                     0);
    assert_true(strcmp(out, out2) != 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "printf 'q_u 0.01\\ne_pos 0.2\\n' > %s/s.txt", tmp), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s filter " SIM " %s/z.csv --covariances %s/s.txt --out - 2>/dev/null",
                                  vmm_test_prog(), tmp, tmp),
                     0);
    assert_int_equal(vmm_test_run(out2, sizeof out2,
                                  "%s filter " SIM " %s/z.csv --settings %s/s.txt --out - 2>/dev/null",
                                  vmm_test_prog(), tmp, tmp),
                     0);
    assert_string_equal(out, out2);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s filter " SIM " %s/z.csv --covariances nosuch --out -",
                                  vmm_test_prog(), tmp),
                     1);
    assert_non_null(strstr(out, "--covariances: nosuch"));
}

static void test_filter_nis_hint(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    const char *p;
    double nis = -1, expect = -1;
    (void)s;
    simulate(tmp, "zigzag:20/20", "z2.csv");
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s filter " SIM " %s/z2.csv --e-pos 20 --e-psi 20 --out %s/f.csv",
                                  vmm_test_prog(), tmp, tmp),
                     0);
    p = strstr(out, "mean NIS ");
    assert_non_null(p);
    assert_int_equal(sscanf(p, "mean NIS %lf (expected %lf)", &nis, &expect), 2);
    assert_true(nis < 0.5 * expect);
    assert_non_null(strstr(out, "hint: the mean NIS"));
    assert_non_null(strstr(out, "smaller than assumed"));
}

static void test_select_out(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    char path[512];
    vmm_ship ship;
    vmm_model m;
    vmm_err err = VMM_ERR_INIT;
    const char *best;
    (void)s;
    simulate(tmp, "zigzag:10/10", "a.csv");
    simulate(tmp, "zigzag:15/15", "b.csv");
    simulate(tmp, "zigzag:20/20", "c.csv");
    simulate(tmp, "zigzag:25/25", "d.csv");
    if (vmm_test_run(out, sizeof out,
                     "%s select --ship data/wpcc.ship --passes 1 --out %s/best.params %s/a.csv %s/b.csv "
                     "%s/c.csv %s/d.csv 2>/dev/null",
                     vmm_test_prog(), tmp, tmp, tmp, tmp, tmp))
        fail_msg("select: %s", out);
    best = strstr(out, "# best on validation: ");
    assert_non_null(best);
    best += strlen("# best on validation: ");
    snprintf(path, sizeof path, "%s/best.params", tmp);
    assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
    if (vmm_params_read(&m, &ship, path, &err)) fail_msg("%s", err.msg);
    assert_int_equal(strncmp(best, vmm_model_kind_name(m.kind), strlen(vmm_model_kind_name(m.kind))), 0);
    assert_int_equal(
        vmm_test_run(out, sizeof out, "grep -c '^# procedure: vmm select --ship data/wpcc.ship' %s", path),
        0);
}

static void test_identify_vif_warning(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    const char *p, *q;
    char name[32], pat[48];
    double vif_warn = -1, vif_report = -2;
    int nwarn = 0;
    (void)s;
    assert_non_null(vmm_test_kvlcc2_dir()); /* the vendored KVLCC2 data must be there */
    /* one zigzag cannot separate the AVMM's surge terms (double and float builds alike) */
    if (vmm_test_run(out, sizeof out,
                     "{ %s convert --from hsva %s/HSVA_CPMC_KVLCC2_Z_10_05.dat --out %s/k.csv "
                     "2>/dev/null && %s identify --ship data/kvlcc2.ship --model avmm --thrust-from-rev "
                     "--drop-collinear "
                     "%s/k.csv --out %s/k.params 2>&1 >/dev/null; }",
                     vmm_test_prog(), vmm_test_kvlcc2_dir(), tmp, vmm_test_prog(), tmp, tmp))
        fail_msg("identify: %s", out);
    for (p = out; (p = strstr(p, "vmm identify: warning: ")) != NULL; p++)
        if (strstr(p, " has VIF ") && strstr(p, " has VIF ") < strchr(p, '\n')) nwarn++;
    p = strstr(out, " has VIF ");
    if (!p) fail_msg("no VIF warning in:\n%s", out);
    while (p > out && p[-1] != ' ') p--;
    assert_int_equal(sscanf(p, "%31s has VIF %lf", name, &vif_warn), 2);
    assert_true(vif_warn > 1000);
    assert_true(nwarn >= 1);
    /* the same VIF in the --report's table */
    assert_int_equal(vmm_test_run(out2, sizeof out2,
                                  "%s identify --ship data/kvlcc2.ship --model avmm --thrust-from-rev "
                                  "--drop-collinear %s/k.csv --report --out %s/k2.params 2>/dev/null",
                                  vmm_test_prog(), tmp, tmp),
                     0);
    q = strstr(out2, "X:   VIF ");
    assert_non_null(q);
    snprintf(pat, sizeof pat, " %s ", name);
    q = strstr(q, pat);
    if (!q) fail_msg("'%s' not in the report's VIF lines", name);
    assert_int_equal(sscanf(q + strlen(pat), "%lf", &vif_report), 1);
    if (!(fabs(vif_warn - vif_report) <= 1e-3 * vif_report))
        fail_msg("%s: VIF %g in the warning, %g in the report", name, vif_warn, vif_report);
}

static void test_identify_warnings_made_up(void **s)
{
    static vmm_identify_result res;
    vmm_ship ship;
    vmm_err err = VMM_ERR_INIT;
    vmm_dof dy, dn, dd;
    size_t ky, kn, kd;
    FILE *f;
    char *buf = NULL;
    size_t len = 0;
    (void)s;
    memset(&res, 0, sizeof res);
    assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
    assert_int_equal(vmm_model_init(&res.model, VMM_LVMM, &ship), VMM_OK);
    assert_int_equal(vmm_model_find_term(&res.model, "Yv", &dy, &ky), VMM_OK);
    assert_int_equal(vmm_model_find_term(&res.model, "Nr", &dn, &kn), VMM_OK);
    assert_int_equal(vmm_model_find_term(&res.model, "Ndelta", &dd, &kd), VMM_OK);
    assert_int_equal(dn, dd);
    vmm_model_coef(&res.model, dy)[ky] = VMM_R(0.01);   /* wrong sign */
    vmm_model_coef(&res.model, dn)[kn] = VMM_R(-0.002); /* right sign */
    vmm_model_coef(&res.model, dd)[kd] = VMM_R(0.001);  /* wrong sign */
    res.nfree[dy] = 1;
    res.free_idx[dy][0] = ky;
    res.reg[dy].p = 1;
    res.reg[dy].sigma2 = VMM_R(2.0);
    res.reg[dy].scale[0] = VMM_R(10.0);
    res.reg[dy].cov[0] = VMM_R(50.0); /* VIF = 50 * 100 / 2 = 2500 */
    res.nfree[dn] = 2;
    res.free_idx[dn][0] = kn;
    res.free_idx[dn][1] = kd;
    res.reg[dn].p = 2;
    res.reg[dn].sigma2 = VMM_R(1.0);
    res.reg[dn].scale[0] = res.reg[dn].scale[1] = VMM_R(1.0);
    res.reg[dn].cov[0] = VMM_R(3.0);
    res.reg[dn].cov[3] = VMM_R(4.0);
    assert_true(fabs(vmm_collinearity_vif(&res.reg[dy], 0) - 2500.0) < 1e-9);
    f = open_memstream(&buf, &len);
    assert_non_null(f);
    assert_int_equal(vmm_identify_warnings(f, "x: ", &res, 1000.0), 3);
    fclose(f);
    assert_non_null(strstr(buf, "x: warning: Yv has VIF 2500 (above 1000)"));
    assert_non_null(strstr(buf, "x: warning: Yv = 0.01: the method expects a negative value"));
    assert_non_null(strstr(buf, "x: warning: Ndelta = 0.001: the method expects a negative value"));
    assert_null(strstr(buf, "Nr"));
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_filter_covariances),
        cmocka_unit_test(test_filter_nis_hint),
        cmocka_unit_test(test_select_out),
        cmocka_unit_test(test_identify_vif_warning),
        cmocka_unit_test(test_identify_warnings_made_up),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
