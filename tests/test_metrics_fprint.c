/* test_metrics_fprint: the printed metrics of `vmm predict` when a manoeuvre does not reach a
 * metric: `NAME not_reached` on stdout (never nan), the verdict undecided unless a reached metric
 * already exceeds its limit, one stderr note per missing metric saying which and why; the
 * expected text is written out here from the definitions in vmm/host/metrics.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "vmm/host/metrics.h"

/* what f received, NUL-terminated, in buf[size] */
static void slurp(char *buf, size_t size, FILE *f)
{
    size_t n;
    rewind(f);
    n = fread(buf, 1, size - 1, f);
    buf[n] = '\0';
    fclose(f);
}

static void print_metrics(char *buf, size_t size, const vmm_metrics *m)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    vmm_metrics_fprint(f, m);
    slurp(buf, size, f);
}

static int print_unreached(char *buf, size_t size, const vmm_metrics *m, const char *detail, const char *hint)
{
    FILE *f = tmpfile();
    int n;
    assert_non_null(f);
    n = vmm_metrics_fprint_unreached(f, "who", m, detail, hint);
    slurp(buf, size, f);
    return n;
}

/* A turning circle that reached 90 deg (advance 12 m, transfer 5 m) but not 180 deg; L 5 m, so
 * the limits are 4.5 L = 22.5 m and 5 L = 25 m. */
static void test_turning_not_reached(void **st)
{
    const double p0[2] = {0, 0}, p90[2] = {12, 5};
    vmm_metrics m;
    char out[1024];
    (void)st;
    vmm_metrics_clear(&m);
    vmm_turning_metrics(&m, p0, 0, p90, NULL);
    vmm_imo_assess(&m, 5, 1, 1);
    print_metrics(out, sizeof out, &m);
    assert_string_equal(out, "advance 12\ntransfer 5\ntactical_diameter not_reached\nadvance_limit 22.5\n"
                             "tactical_diameter_limit 25\nimo not_reached\n");
    assert_int_equal(print_unreached(out, sizeof out, &m, "the run ended at 20 s", "; increase --duration"), 1);
    assert_string_equal(out, "who: tactical diameter not reached: the heading never changed by 180 deg (the "
                             "run ended at 20 s); increase --duration\n");
    /* no 90 deg crossing either: three notes, no detail, no hint */
    vmm_metrics_clear(&m);
    vmm_turning_metrics(&m, p0, 0, NULL, NULL);
    vmm_imo_assess(&m, 5, 1, 1);
    print_metrics(out, sizeof out, &m);
    assert_string_equal(out, "advance not_reached\ntransfer not_reached\ntactical_diameter not_reached\n"
                             "advance_limit 22.5\ntactical_diameter_limit 25\nimo not_reached\n");
    assert_int_equal(print_unreached(out, sizeof out, &m, NULL, NULL), 3);
    assert_string_equal(out, "who: advance not reached: the heading never changed by 90 deg\n"
                             "who: transfer not reached: the heading never changed by 90 deg\n"
                             "who: tactical diameter not reached: the heading never changed by 180 deg\n");
    /* an advance beyond 22.5 m fails whatever the tactical diameter would be */
    {
        const double p90b[2] = {30, 5};
        vmm_metrics_clear(&m);
        vmm_turning_metrics(&m, p0, 0, p90b, NULL);
        vmm_imo_assess(&m, 5, 1, 1);
        print_metrics(out, sizeof out, &m);
        assert_non_null(strstr(out, "advance 30\n"));
        assert_non_null(strstr(out, "tactical_diameter not_reached\n"));
        assert_non_null(strstr(out, "imo fail\n"));
    }
    /* everything reached: no note, the ordinary verdict */
    {
        const double p180[2] = {8, 20};
        vmm_metrics_clear(&m);
        vmm_turning_metrics(&m, p0, 0, p90, p180);
        vmm_imo_assess(&m, 5, 1, 1);
        print_metrics(out, sizeof out, &m);
        assert_string_equal(out, "advance 12\ntransfer 5\ntactical_diameter 20\nadvance_limit 22.5\n"
                                 "tactical_diameter_limit 25\nimo pass\n");
        assert_int_equal(print_unreached(out, sizeof out, &m, "x", "y"), 0);
        assert_string_equal(out, "");
    }
}

/* A 10/10 zigzag with one reversal: the first overshoot 3 deg, the second not reached; limits at
 * L/V = 5 s (< 10 s): 10 and 25 deg. */
static void test_zigzag_not_reached(void **st)
{
    vmm_metrics m;
    char out[1024];
    (void)st;
    vmm_metrics_clear(&m);
    m.is_zigzag = 1;
    m.rudder_deg = 10;
    m.trigger_deg = 10;
    m.first_overshoot = 3;
    vmm_imo_assess(&m, 5, 1, 1);
    print_metrics(out, sizeof out, &m);
    assert_string_equal(out, "first_overshoot 3\nsecond_overshoot not_reached\nfirst_overshoot_limit 10\n"
                             "second_overshoot_limit 25\nimo not_reached\n");
    assert_int_equal(print_unreached(out, sizeof out, &m, NULL, "; increase --duration"), 1);
    assert_string_equal(out, "who: second overshoot not reached: no second rudder reversal followed by its "
                             "overshoot peak; increase --duration\n");
    /* a first overshoot beyond 10 deg fails already */
    m.first_overshoot = -12;
    vmm_imo_assess(&m, 5, 1, 1);
    print_metrics(out, sizeof out, &m);
    assert_non_null(strstr(out, "imo fail\n"));
}

/* vmm predict: the wPCC 35 deg turning circle turns 91.9 deg in 20 s (README, the full circle's
 * tactical diameter 14.7 m at 180 deg): stdout keeps the reached metrics and says not_reached,
 * stderr says which and why, exit status 1; the full run prints numbers only. */
static void test_cli_predict(void **st)
{
    char out[4096];
    int rc;
    (void)st;
    /* (vmm_test_run merges stderr into out) */
    rc = vmm_test_run(out, sizeof out,
                      "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params --manoeuvre turning:35 "
                      "--duration 20",
                      vmm_test_prog());
    print_message("%s", out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(out, "\ntactical_diameter not_reached\n"));
    assert_non_null(strstr(out, "advance_limit "));
    assert_non_null(strstr(out, "imo not_reached\n"));
    assert_null(strstr(out, "nan"));
    assert_non_null(strstr(out, "vmm predict: tactical diameter not reached: the heading never changed by "
                                "180 deg (turning circle: the heading changed by only 91.9 deg in 20 s"));
    assert_non_null(strstr(out, "; increase --duration\n"));
    assert_null(strstr(out, "advance not reached"));
    /* the zigzag 10/10 in 15 s: one reversal */
    rc = vmm_test_run(out, sizeof out,
                      "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params --manoeuvre zigzag:10/10 "
                      "--duration 15",
                      vmm_test_prog());
    print_message("%s", out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(out, "second overshoot not reached: no second rudder reversal"));
    assert_non_null(strstr(out, "\nsecond_overshoot not_reached\n"));
    assert_null(strstr(out, "first overshoot not reached"));
    /* complete: numbers, exit 0 */
    rc = vmm_test_run(out, sizeof out,
                      "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params --manoeuvre turning:35",
                      vmm_test_prog());
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "tactical_diameter 14.71"));
    assert_null(strstr(out, "not_reached"));
    assert_null(strstr(out, "not reached"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_turning_not_reached),
        cmocka_unit_test(test_zigzag_not_reached),
        cmocka_unit_test(test_cli_predict),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
