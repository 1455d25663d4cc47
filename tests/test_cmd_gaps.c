/* test_cmd_gaps: vmm filter --covariances and its NIS hint; vmm select --out.
 *  - filter --covariances kvlcc2 gives byte for byte the output of the method's KVLCC2
 *    later-pass values typed as options (q_u 0.003, q_v 0.003, q_r 0.0019, e_pos 0.1 m,
 *    e_psi 1 deg); --covariances FILE the output of --settings FILE; an unknown name exits 1;
 *  - a filter told of far too large measurement errors (e_pos 20 m, e_psi 20 deg) states a mean
 *    NIS below half its expected value and prints the hint (errors smaller than assumed);
 *  - select --out writes a parameter file that reads back as the model the table names. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "vmm/host/io.h"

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
    assert_int_equal(vmm_test_run(out, sizeof out, "%s filter " SIM " %s/z.csv --covariances kvlcc2 --out - 2>/dev/null",
                                  vmm_test_prog(), tmp), 0);
    assert_int_equal(vmm_test_run(out2, sizeof out2, "%s filter " SIM " %s/z.csv --q-u 0.003 --q-v 0.003 --q-r 0.0019 "
                                  "--e-pos 0.1 --e-psi 1 --out - 2>/dev/null", vmm_test_prog(), tmp), 0);
    assert_true(strlen(out) > 1000);
    assert_string_equal(out, out2);
    /* the defaults differ from the preset (else the comparison above proves nothing) */
    assert_int_equal(vmm_test_run(out2, sizeof out2, "%s filter " SIM " %s/z.csv --out - 2>/dev/null", vmm_test_prog(), tmp), 0);
    assert_true(strcmp(out, out2) != 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "printf 'q_u 0.01\\ne_pos 0.2\\n' > %s/s.txt", tmp), 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s filter " SIM " %s/z.csv --covariances %s/s.txt --out - 2>/dev/null",
                                  vmm_test_prog(), tmp, tmp), 0);
    assert_int_equal(vmm_test_run(out2, sizeof out2, "%s filter " SIM " %s/z.csv --settings %s/s.txt --out - 2>/dev/null",
                                  vmm_test_prog(), tmp, tmp), 0);
    assert_string_equal(out, out2);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s filter " SIM " %s/z.csv --covariances nosuch --out -",
                                  vmm_test_prog(), tmp), 1);
    assert_non_null(strstr(out, "--covariances: nosuch"));
}

static void test_filter_nis_hint(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    const char *p;
    double nis = -1, expect = -1;
    (void)s;
    simulate(tmp, "zigzag:20/20", "z2.csv");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s filter " SIM " %s/z2.csv --e-pos 20 --e-psi 20 --out %s/f.csv",
                                  vmm_test_prog(), tmp, tmp), 0);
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
    if (vmm_test_run(out, sizeof out, "%s select --ship data/wpcc.ship --passes 1 --out %s/best.params %s/a.csv %s/b.csv "
                     "%s/c.csv %s/d.csv 2>/dev/null", vmm_test_prog(), tmp, tmp, tmp, tmp, tmp))
        fail_msg("select: %s", out);
    best = strstr(out, "# best on validation: ");
    assert_non_null(best);
    best += strlen("# best on validation: ");
    snprintf(path, sizeof path, "%s/best.params", tmp);
    assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
    if (vmm_params_read(&m, &ship, path, &err)) fail_msg("%s", err.msg);
    assert_int_equal(strncmp(best, vmm_model_kind_name(m.kind), strlen(vmm_model_kind_name(m.kind))), 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "grep -c '^# procedure: vmm select --ship data/wpcc.ship' %s", path), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_filter_covariances),
        cmocka_unit_test(test_filter_nis_hint),
        cmocka_unit_test(test_select_out),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
