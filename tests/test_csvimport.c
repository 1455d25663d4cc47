/* test_csvimport: a logger's CSV file to a run (vmm/host/csvimport.h, vmm convert --from csv).
 *  - a logger file made from a simulated zigzag (its own column names, time in ms, angles in
 *    degrees, speed in knots, semicolons, a quoted header, a BOM, CR LF, a quoted text column
 *    holding the delimiter) converts with --map to the original run's values (the reference:
 *    the run itself), and `vmm filter` gives the same smoothed states from it as from the run;
 *  - quoting: "" inside quotes, the delimiter inside quotes, blanks around fields, empty = NaN;
 *  - errors name file:line:column: a bad number, a time that does not increase, a missing
 *    mapped column, no time column, an unknown unit, a short row, an unterminated quote;
 *  - convert --from run rejects a quoted header and a run without time (exit 1). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "vmm/config.h"
#include "vmm/host/csvimport.h"
#include "vmm/host/run.h"

#define SIM "--ship data/wpcc.ship --params data/wpcc_mavmm.params"

static char out[1 << 16];

static int parse(vmm_run *run, const char *text, const char *map, char delim, vmm_err *err)
{
    vmm_csv_opts o;
    vmm_csv_opts_default(&o);
    o.map = map;
    if (delim) o.delimiter = delim;
    return vmm_csv_import_parse(run, text, strlen(text), "log.csv", &o, err);
}

static void expect_error(const char *text, const char *map, char delim, const char *needle)
{
    vmm_run run;
    vmm_err err = VMM_ERR_INIT;
    if (parse(&run, text, map, delim, &err) == 0) fail_msg("accepted: %s", text);
    if (!strstr(err.msg, needle)) fail_msg("message '%s' lacks '%s'", err.msg, needle);
    assert_int_equal(run.n, 0);
}

static void test_quoting(void **s)
{
    vmm_run run;
    vmm_err err = VMM_ERR_INIT;
    (void)s;
    assert_int_equal(parse(&run,
                           "\xEF\xBB\xBF\"time\" ; \"x\"\"q\" ;note\r\n 0 ; 1.5 ; \"a;b\"\r\n\r\n"
                           "1;;\"\"\"c\"\"\"\r\n",
                           "time=time,x=x\"q", ';', &err),
                     0);
    assert_int_equal(run.n, 2);
    assert_int_equal(run.ncol, 2);
    assert_string_equal(run.names[0], "time");
    assert_string_equal(run.names[1], "x");
    assert_true(VMM_RUN_AT(&run, 0, 1) == 1.5);
    assert_true(isnan(VMM_RUN_AT(&run, 1, 1)));
    assert_true(VMM_RUN_AT(&run, 1, 0) == 1.0);
    vmm_run_free(&run);
    /* units: 90 deg, 3600 ms, 1 knot */
    assert_int_equal(parse(&run, "t,h,v\n3600,90,1\n7200,-45,2\n", "time=t:ms,psi=h:deg,u=v:knots", 0, &err),
                     0);
    assert_true(fabs(VMM_RUN_AT(&run, 0, 0) - 3.6) < 1e-15);
    assert_true(fabs(VMM_RUN_AT(&run, 0, 1) - VMM_PI_D / 2) < 1e-15);
    assert_true(fabs(VMM_RUN_AT(&run, 1, 2) - 2 * 1852.0 / 3600.0) < 1e-15);
    vmm_run_free(&run);
    /* without a map: every column under its own name */
    assert_int_equal(parse(&run, "\"time\",\"x0\"\n0,1\n1,2\n", NULL, 0, &err), 0);
    assert_string_equal(run.names[0], "time");
    vmm_run_free(&run);
}

static void test_errors(void **s)
{
    (void)s;
    expect_error("time;x\n0;1\n1;abc\n", NULL, ';', "log.csv:3:3: column 'x': 'abc'");
    expect_error("time,x\n0,1\n0,2\n", NULL, 0, "log.csv:3:1: column 'time'");
    expect_error("t,x\n0,1\n", "time=t,y0=y", 0, "log.csv:1: --map y0=y: no column 'y'");
    expect_error("t,x\n0,1\n", NULL, 0, "no 'time' column");
    expect_error("t,x\n0,1\n", "time=t:furlong", 0, "unknown unit 'furlong'");
    expect_error("time,x\n0,1\n1\n", NULL, 0, "log.csv:3: 1 fields, the header (line 1) has 2");
    expect_error("time,x\n0,\"1\n1,2\n", NULL, 0, "log.csv:2:3: unterminated quoted field");
    expect_error("time,x y\n0,1\n", NULL, 0, "log.csv:1:6: column name 'x y'");
    expect_error("time,x\n", NULL, 0, "no rows");
}

/* the simulated zigzag written as a logger would write it */
static void write_logger(const char *path, const vmm_run *run)
{
    FILE *f = fopen(path, "wb");
    size_t i;
    int t = vmm_run_col(run, "time"), x = vmm_run_col(run, "x0"), y = vmm_run_col(run, "y0"),
        p = vmm_run_col(run, "psi"), d = vmm_run_col(run, "delta"), th = vmm_run_col(run, "thrust"),
        u = vmm_run_col(run, "u");
    assert_non_null(f);
    assert_true(t >= 0 && x >= 0 && y >= 0 && p >= 0 && d >= 0 && th >= 0 && u >= 0);
    fprintf(f, "\xEF\xBB\xBF\"t_ms\";\"status\";\"north_m\";\"east_m\";\"heading_deg\";\"rudder_deg\";"
               "\"prop thrust\";\"sog_kn\"\r\n");
    for (i = 0; i < run->n; i++)
        fprintf(f, "%.17g;\"ok; fix\";%.17g;%.17g;%.17g;%.17g;%.17g;%.17g\r\n", 1000 * VMM_RUN_AT(run, i, t),
                VMM_RUN_AT(run, i, x), VMM_RUN_AT(run, i, y), VMM_RUN_AT(run, i, p) / VMM_DEG_D,
                VMM_RUN_AT(run, i, d) / VMM_DEG_D, VMM_RUN_AT(run, i, th),
                VMM_RUN_AT(run, i, u) * 3600.0 / 1852.0);
    assert_int_equal(fclose(f), 0);
}

static double max_rel_diff(const vmm_run *a, const vmm_run *b, const char *col)
{
    int ca = vmm_run_col(a, col), cb = vmm_run_col(b, col);
    size_t i;
    double m = 0, scale = 0;
    assert_true(ca >= 0 && cb >= 0);
    assert_int_equal(a->n, b->n);
    for (i = 0; i < a->n; i++) scale = fmax(scale, fabs(VMM_RUN_AT(a, i, ca)));
    for (i = 0; i < a->n; i++)
        m = fmax(m, fabs(VMM_RUN_AT(a, i, ca) - VMM_RUN_AT(b, i, cb)) / fmax(scale, 1e-300));
    return m;
}

static void test_logger_to_filter(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    char p_run[512], p_log[512], p_conv[512], p_f1[512], p_f2[512];
    vmm_run run, conv, f1, f2;
    vmm_err err = VMM_ERR_INIT;
    static const char *const cols[] = {"time", "x0", "y0", "psi", "delta", "thrust", "u"};
    static const char *const fcols[] = {"x0", "y0", "psi", "u", "v", "r"};
    size_t k;
    (void)s;
    snprintf(p_run, sizeof p_run, "%s/zigzag.csv", tmp);
    snprintf(p_log, sizeof p_log, "%s/logger.csv", tmp);
    snprintf(p_conv, sizeof p_conv, "%s/converted.csv", tmp);
    snprintf(p_f1, sizeof p_f1, "%s/f_direct.csv", tmp);
    snprintf(p_f2, sizeof p_f2, "%s/f_converted.csv", tmp);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s simulate " SIM " --manoeuvre zigzag:10/10 --dt 0.5 "
                                  "--duration 60 --out %s",
                                  vmm_test_prog(), p_run),
                     0);
    assert_int_equal(vmm_run_read(&run, p_run, &err), 0);
    write_logger(p_log, &run);
    if (vmm_test_run(out, sizeof out,
                     "%s convert --from csv %s --delimiter ';' --out %s --map "
                     "time=t_ms:ms,x0=north_m,y0=east_m,psi=heading_deg:deg,delta=rudder_deg:deg,"
                     "'thrust=prop thrust',u=sog_kn:knots",
                     vmm_test_prog(), p_log, p_conv) != 0)
        fail_msg("convert failed: %s", out);
    assert_int_equal(vmm_run_read(&conv, p_conv, &err), 0);
    assert_int_equal(conv.ncol, 7);
    for (k = 0; k < sizeof cols / sizeof cols[0]; k++) {
        double d = max_rel_diff(&run, &conv, cols[k]);
        if (d > 1e-14) fail_msg("column %s: relative difference %g", cols[k], d);
    }
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s filter " SIM " %s --out %s", vmm_test_prog(), p_run, p_f1), 0);
    if (vmm_test_run(out, sizeof out, "%s filter " SIM " %s --out %s", vmm_test_prog(), p_conv, p_f2) != 0)
        fail_msg("filter rejected the converted run: %s", out);
    assert_int_equal(vmm_run_read(&f1, p_f1, &err), 0);
    assert_int_equal(vmm_run_read(&f2, p_f2, &err), 0);
    for (k = 0; k < sizeof fcols / sizeof fcols[0]; k++) {
        double d = max_rel_diff(&f1, &f2, fcols[k]);
        if (d > 1e-9) fail_msg("filtered %s: relative difference %g", fcols[k], d);
    }
    vmm_run_free(&run);
    vmm_run_free(&conv);
    vmm_run_free(&f1);
    vmm_run_free(&f2);
}

static void test_convert_run_checks(void **s)
{
    const char *tmp = vmm_test_tmpdir();
    char p[512];
    (void)s;
    snprintf(p, sizeof p, "%s/quoted.csv", tmp);
    assert_int_equal(vmm_test_write(p, "\"time\",\"x0\"\n0,1\n1,2\n"), 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s convert --from run %s --out -", vmm_test_prog(), p),
                     1);
    assert_non_null(strstr(out, "is quoted"));
    /* the same file through --from csv is fine */
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s convert --from csv %s --out - 2>/dev/null", vmm_test_prog(), p), 0);
    assert_non_null(strstr(out, "time,x0\n"));
    snprintf(p, sizeof p, "%s/notime.csv", tmp);
    assert_int_equal(vmm_test_write(p, "x0,y0\n0,1\n1,2\n"), 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s convert --from run %s --out -", vmm_test_prog(), p),
                     1);
    assert_non_null(strstr(out, "column 'time': missing"));
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s convert --from run %s --map time=x0 --out -", vmm_test_prog(), p),
        2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quoting),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_logger_to_filter),
        cmocka_unit_test(test_convert_run_checks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
