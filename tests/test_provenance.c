/* test_provenance: a parameter file written by vmm identify names where it came from, and
 * vmm predict warns when the model is used with another thrust source than it was made with.
 *  - identify --out: "# vmm VERSION", "# date: " (SOURCE_DATE_EPOCH=86400: 1970-01-02T00:00:00Z),
 *    "# ship: ", "# runs: " (both files), "# procedure: vmm identify ..." (the options), "# thrust: given";
 *    the file reads back as a model, its thrust mode as given;
 *  - predict without --rev on a "thrust: from-rev" model warns; with --rev on a "thrust: given"
 *    model warns; the matching uses do not. */
#include <stdio.h>
#include <string.h>

#include "testutil.h"
#include "vmm/host/io.h"
#include "vmm/host/version.h"

#define SIM "--ship data/wpcc.ship --params data/wpcc_mavmm.params"
static char out[1 << 16];

static void test_identify_writes_provenance(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    char want[256];
    (void)s;
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s simulate " SIM " --manoeuvre zigzag:10/10 --dt 0.5 --duration 60 "
                                  "--out %s/z1.csv && %s simulate " SIM
                                  " --manoeuvre zigzag:20/20 --dt 0.5 --duration 60 "
                                  "--out %s/z2.csv",
                                  vmm_test_prog(), tmp, vmm_test_prog(), tmp),
                     0);
    if (vmm_test_run(out, sizeof out,
                     "SOURCE_DATE_EPOCH=86400 %s identify --ship data/wpcc.ship --model lvmm "
                     "--passes 1 %s/z1.csv %s/z2.csv --out %s/m.params > /dev/null",
                     vmm_test_prog(), tmp, tmp, tmp))
        fail_msg("identify: %s", out);
    assert_int_equal(vmm_test_run(out, sizeof out, "head -6 %s/m.params", tmp), 0);
    snprintf(want, sizeof want,
             "# vmm %s\n# date: 1970-01-02T00:00:00Z\n# ship: data/wpcc.ship\n# runs: %s/z1.csv %s/z2.csv\n",
             vmm_version(), tmp, tmp);
    if (strncmp(out, want, strlen(want))) fail_msg("got:\n%s\nwanted:\n%s", out, want);
    assert_non_null(strstr(out, "# procedure: vmm identify --ship data/wpcc.ship --model lvmm --passes 1 "));
    assert_non_null(strstr(out, "# thrust: given\n"));
    { /* the comments do not disturb the reader */
        vmm_ship ship;
        vmm_model m;
        vmm_err err = VMM_ERR_INIT;
        char p[512];
        snprintf(p, sizeof p, "%s/m.params", tmp);
        assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
        if (vmm_params_read(&m, &ship, p, &err)) fail_msg("%s", err.msg);
        assert_int_equal(vmm_params_thrust_provenance(p), 0);
    }
}

static void test_predict_warns(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    (void)s;
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "{ echo '# thrust: from-rev'; cat data/wpcc_mavmm.params; } > %s/r.params && "
                     "{ echo '# thrust: given'; cat data/kvlcc2_mavmm.params; } > %s/g.params",
                     tmp, tmp),
        0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s predict --ship data/wpcc.ship --params %s/r.params "
                                  "--manoeuvre turning:35",
                                  vmm_test_prog(), tmp),
                     0);
    assert_non_null(strstr(out, "warning: "));
    assert_non_null(strstr(out, "identified with the thrust from rev"));
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s predict --ship data/kvlcc2.ship --params %s/g.params "
                                  "--manoeuvre turning:35 --rev 10",
                                  vmm_test_prog(), tmp),
                     0);
    assert_non_null(strstr(out, "identified with the given thrust"));
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s predict --ship data/kvlcc2.ship --params %s/g.params "
                                  "--manoeuvre turning:35",
                                  vmm_test_prog(), tmp),
                     0);
    assert_null(strstr(out, "warning"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_identify_writes_provenance),
        cmocka_unit_test(test_predict_warns),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
