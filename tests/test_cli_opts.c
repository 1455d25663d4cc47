/* test_cli_opts: the one option parser of every vmm command, driven through $VMM.
 *  - `CMD --help` and `CMD -h` exit 0 with that command's usage on stdout, before any check of
 *    required options; an unknown option exits 2 naming it;
 *  - `--name=VALUE` gives the same output as `--name VALUE`;
 *  - `--out -` writes the run to stdout, byte-identical to the file `--out FILE` writes; status
 *    lines stay off stdout;
 *  - strict numbers: fractions, overflow and values outside the documented range of an integer
 *    option exit 2 naming the option (lcm-replay --utime0, predict --seed, identify --passes), and
 *    so do bridge --adapt's smoother settings beyond their bound;
 *  - usage errors exit 2 (`--manoeuvre turn:35`, a missing value, `--flag=x`); a bad value
 *    with a blank in it is quoted in the message;
 *  - `vmm --version` and `vmm version` print "vmm MAJOR.MINOR.PATCH" of vmm/version.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "vmm/version.h"
#include "vmm/host/version.h"

#define SHIP   "data/wpcc.ship"
#define PARAMS "data/wpcc_mavmm.params"
#define SIM    "--ship " SHIP " --params " PARAMS

static char out[1 << 20], out2[1 << 20];
static const char *tmp;

typedef struct {
    const char *cmd;   /* command and, for plot, its kind */
    const char *usage; /* the first words of its usage line */
} cmd_case;

static const cmd_case cmds[] = {
    {"simulate", "vmm simulate --ship S"}, {"predict", "vmm predict --ship S"},
    {"brix", "vmm brix --ship S"},         {"filter", "vmm filter --ship S"},
    {"identify", "vmm identify --ship S"}, {"select", "vmm select --ship S"},
    {"convert", "vmm convert --from"},     {"propeller", "vmm propeller --ship S"},
    {"bridge", "vmm bridge --ship S"},     {"lcm-replay", "vmm lcm-replay RUN.csv"},
    {"lcm-dump", "vmm lcm-dump LOG"},      {"plot", "vmm plot KIND"},
};
#define NCMDS (sizeof cmds / sizeof cmds[0])

/* Runs `$VMM ARGS` with stdout only (stderr discarded) into buf; returns the exit status. */
static int run_stdout(char *buf, size_t size, const char *args)
{
    return vmm_test_run(buf, size, "{ %s %s 2>/dev/null; }", vmm_test_prog(), args);
}

static void expect_usage_error(const char *needle, const char *args)
{
    int rc = vmm_test_run(out, sizeof out, "%s %s", vmm_test_prog(), args);
    if (rc != 2 || !strstr(out, needle))
        fail_msg("'vmm %s': rc %d, expected 2 and a message with '%s'; got:\n%s", args, rc, needle, out);
}

static void test_help_every_command(void **s)
{
    size_t i;
    char a[256];
    (void)s;
    for (i = 0; i < NCMDS; i++) {
        int rc;
        snprintf(a, sizeof a, "%s --help", cmds[i].cmd);
        rc = run_stdout(out, sizeof out, a);
        if (rc != 0 || strncmp(out, cmds[i].usage, strlen(cmds[i].usage)) != 0)
            fail_msg("'vmm %s': rc %d, expected 0 and stdout starting '%s'; got:\n%.300s", a, rc,
                     cmds[i].usage, out);
        snprintf(a, sizeof a, "%s -h", cmds[i].cmd);
        rc = run_stdout(out2, sizeof out2, a);
        if (rc != 0 || strcmp(out, out2) != 0)
            fail_msg("'vmm %s': rc %d, not the --help text:\n%.300s", a, rc, out2);
        /* the same text as `vmm help CMD` */
        snprintf(a, sizeof a, "help %s", cmds[i].cmd);
        assert_int_equal(run_stdout(out2, sizeof out2, a), 0);
        if (strcmp(out, out2) != 0) fail_msg("'vmm %s' differs from 'vmm %s --help'", a, cmds[i].cmd);
    }
    /* help comes before the check of required options, also after other options */
    assert_int_equal(run_stdout(out, sizeof out, "identify -h"), 0);
    assert_non_null(strstr(out, "--output-error"));
    assert_int_equal(run_stdout(out, sizeof out, "filter --q-u 1 --help"), 0);
    assert_non_null(strstr(out, "--lowpass"));
    assert_int_equal(run_stdout(out, sizeof out, "plot --out x.svg --help"), 0);
    assert_non_null(strstr(out, "montecarlo"));
}

static void test_unknown_option(void **s)
{
    size_t i;
    char a[256], needle[64];
    (void)s;
    for (i = 0; i < NCMDS; i++) {
        snprintf(a, sizeof a, "%s%s --no-such-option 1", cmds[i].cmd,
                 strcmp(cmds[i].cmd, "plot") ? "" : " track");
        snprintf(needle, sizeof needle, "vmm %s: unknown option '--no-such-option'", cmds[i].cmd);
        expect_usage_error(needle, a);
        snprintf(a, sizeof a, "%s%s --no-such-option=1", cmds[i].cmd,
                 strcmp(cmds[i].cmd, "plot") ? "" : " track");
        expect_usage_error(needle, a);
    }
    /* an unknown command too, its control characters escaped */
    expect_usage_error("vmm: unknown command 'fo\\x1bo' (try 'vmm help')", "\"fo$(printf '\\033')o\"");
    expect_usage_error("vmm: unknown command 'fo\\x1bo'", "help \"fo$(printf '\\033')o\"");
}

static void test_usage_errors(void **s)
{
    char a[1024];
    (void)s;
    expect_usage_error("turning:", "predict " SIM " --manoeuvre turn:35");
    /* a picture that is neither .svg nor .png is bad usage, as an unknown plot kind (exit 2) */
    expect_usage_error("a.jpg: the picture must end in .svg or .png",
                       "predict " SIM " --manoeuvre zigzag:10/10 --plot a.jpg");
    expect_usage_error("option --out: a.jpg: the picture must end in .svg or .png",
                       "plot track data/kvlcc2/captive/captive.csv --out a.jpg");
    expect_usage_error("option --out: a: the picture", "plot track x.csv --out=a");
    expect_usage_error("option --plot: a.JPG", "filter " SIM " r.csv --out x.csv --plot a.JPG");
    expect_usage_error("option --plot: a.pdf", "captive --ship " SHIP " c.csv --plot a.pdf");
    expect_usage_error("unknown kind 'circles'", "plot circles x.csv --out a.svg");
    expect_usage_error("zigzag:", "predict " SIM " --manoeuvre zigzag:20");
    expect_usage_error("needs a value", "predict " SIM " --manoeuvre turning:35 --dt");
    expect_usage_error("--dt", "predict " SIM " --manoeuvre turning:35 --dt=0.1x");
    expect_usage_error("takes no value", "brix --ship " SHIP " --physical-xudot=1");
    expect_usage_error("--seed", "predict " SIM " --manoeuvre turning:35 --seed 1.5");
    expect_usage_error("--seed", "predict " SIM " --manoeuvre turning:35 --seed 99999999999999999999");
    expect_usage_error("--monte-carlo", "predict " SIM " --manoeuvre turning:35 --monte-carlo 0");
    expect_usage_error("--passes", "identify --ship " SHIP " --passes 21 --out x.params r.csv");
    expect_usage_error("--passes", "identify --ship " SHIP " --passes 2.0 --out x.params r.csv");
    expect_usage_error("--n-init", "filter " SIM " --n-init 5.5 r.csv --out x.csv");
    expect_usage_error("--p0", "filter " SIM " --p0 exact r.csv --out x.csv");
    expect_usage_error("--integrator", "predict " SIM " --manoeuvre turning:35 --integrator euler");
    expect_usage_error("--xudot", "select --ship " SHIP " --xudot negative r.csv");
    /* a bad value with a blank in it is quoted (it showed as "got  ", nothing to see) */
    expect_usage_error("--oem-psi-weight: expected a number 1e-06..1e+06, got ' '",
                       "identify --ship " SHIP " --output-error --oem-psi-weight ' ' --out x.params r.csv");
    expect_usage_error("--oem-r-weight: expected a number 0..1e+06, got '1 '",
                       "cv --ship " SHIP " --output-error --oem-r-weight '1 ' r.csv s.csv");
    expect_usage_error("--oem-run-weight: expected samples|equal, got 'equal '",
                       "identify --ship " SHIP
                       " --output-error --oem-run-weight 'equal ' --out x.params r.csv");
    expect_usage_error("--passes: expected a whole number 1..20, got ''",
                       "identify --ship " SHIP " --passes= r.csv");
    /* an argument's control characters are escaped in the message, as in every file error (the
       terminal got them raw) */
    expect_usage_error("unknown option '--bo\\x1b[31mgus'", "identify --bo\"$(printf '\\033')\"[31mgus");
    expect_usage_error("--passes: expected a whole number 1..20, got \\x1b[2J",
                       "identify --ship " SHIP " --passes \"$(printf '\\033')[2J\" r.csv");
    /* a custom filter model is the custom model itself: with another --model it used to fall
       back to that model with only a warning */
    expect_usage_error("--filter-model custom needs --model custom",
                       "identify --ship " SHIP " --filter-model custom --out x.params r.csv");
    expect_usage_error("--filter-model custom needs --model custom",
                       "cv --ship " SHIP " --model avmm --filter-model custom r.csv s.csv");
    expect_usage_error("expected lvmm, avmm, mavmm or custom",
                       "identify --ship " SHIP " --filter-model lvm --out x.params r.csv");
    expect_usage_error("--from", "convert --from xls r.csv --out x.csv");
    expect_usage_error("--size", "plot track r.csv --out x.svg --size 10x");
    /* bridge --adapt: the kinematic smoother's spectral densities have an upper bound (a far
       larger one overflowed its covariances and silently refused every sample); checked before
       anything is opened, the option named (the input is a log that does not exist: a missing
       check ends with exit 1, not a wait for messages) */
    snprintf(a, sizeof a,
             "bridge " SIM
             " --lcm-url 'file://%s/none.log?mode=r' --out-url 'file://%s/o.log?mode=w' --adapt",
             tmp, tmp);
    {
        static const char *const bad[][2] = {
            {"--kin-q-pos 1e7", "--kin-q-pos: expected a number <= 1e+06, got 1e7"},
            {"--kin-q-psi 1e300", "--kin-q-psi: expected a number <= 1e+06, got 1e300"},
            {"--kin-q-bias=1e20", "--kin-q-bias: expected a number <= 1e+06, got 1e20"},
            {"--kin-q-pos 0", "option --kin-q-pos: must be > 0"},
            {"--kin-q-bias -1", "option --kin-q-bias: must be >= 0"},
            /* an option of the other sample source would do nothing */
            {"--adapt-source ekf --kin-lag 10", "--kin-lag needs --adapt-source kinematic"},
            {"--adapt-source=ekf --kin-q-bias 0", "--kin-q-bias needs --adapt-source kinematic"},
            {"--adapt-source ekf --kin-split", "--kin-split needs --adapt-source kinematic"},
            {"--outlier-ratio 5", "--outlier-ratio needs --adapt-source ekf"},
            {"--adapt-source kinematic --outlier-hold 3", "--outlier-hold needs --adapt-source ekf"}};
        size_t k;
        char c[2048];
        for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            snprintf(c, sizeof c, "%s %s", a, bad[k][0]);
            expect_usage_error(bad[k][1], c);
        }
        snprintf(c, sizeof c, "bridge " SIM " --lcm-url 'file://%s/none.log?mode=r' --kin-q-pos 1e-3", tmp);
        expect_usage_error("--kin-q-pos needs --adapt", c);
    }
    assert_int_equal(run_stdout(out, sizeof out, "bridge --help"), 0);
    assert_non_null(strstr(out, "each at most 1e6"));
    /* a params file with its .cov beside it cannot go to standard output */
    expect_usage_error("--out -", "identify --ship " SHIP " --out - r.csv");
    expect_usage_error("standard output", "lcm-dump x.log --out - --predictions -");
    expect_usage_error("--out -", "plot track r.csv --out -");
    /* lcm-replay --utime0: no wrap, no clamp; the documented range |US| <= 1e17 */
    snprintf(a, sizeof a, "%s/u.csv", tmp);
    assert_int_equal(vmm_test_write(a, "time,x0,y0,psi\n0,0,0,0\n1,1,0,0\n"), 0);
    {
        static const char *const bad[] = {"9223372036854775000",
                                          "99999999999999999999",
                                          "-99999999999999999999",
                                          "9223372036854775808",
                                          "100000000000000001",
                                          "1.5",
                                          "1e6",
                                          "",
                                          "0x10"};
        size_t k;
        char c[1024];
        for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            snprintf(c, sizeof c, "lcm-replay %s --lcm-url memq:// --utime0 '%s'", a, bad[k]);
            expect_usage_error("--utime0", c);
        }
        snprintf(c, sizeof c, "lcm-replay %s --lcm-url memq:// --utime0=100000000000000000", a);
        assert_int_equal(vmm_test_run(out, sizeof out, "%s %s", vmm_test_prog(), c), 0);
        assert_non_null(strstr(out, "published 2"));
        snprintf(c, sizeof c, "lcm-replay %s --lcm-url memq:// --utime0 -100000000000000000", a);
        assert_int_equal(vmm_test_run(out, sizeof out, "%s %s", vmm_test_prog(), c), 0);
        /* its counts are status: not on stdout */
        assert_int_equal(run_stdout(out, sizeof out, c), 0);
        assert_string_equal(out, "");
    }
}

static void test_equals_form(void **s)
{
    (void)s;
    assert_int_equal(
        run_stdout(out, sizeof out, "predict --ship " SHIP " --params " PARAMS " --manoeuvre turning:35"), 0);
    assert_non_null(strstr(out, "tactical_diameter "));
    assert_int_equal(
        run_stdout(out2, sizeof out2, "predict --ship=" SHIP " --params=" PARAMS " --manoeuvre=turning:35"),
        0);
    assert_string_equal(out, out2);
    assert_int_equal(run_stdout(out, sizeof out, "brix --ship " SHIP), 0);
    assert_non_null(strstr(out, "Yv "));
    assert_int_equal(run_stdout(out2, sizeof out2, "brix --ship=" SHIP), 0);
    assert_string_equal(out, out2);
    /* a value that starts with '-' is the option's value */
    assert_int_equal(run_stdout(out, sizeof out, "predict " SIM " --manoeuvre turning:-35"), 0);
    assert_int_equal(run_stdout(out2, sizeof out2, "predict " SIM " --manoeuvre=turning:-35"), 0);
    assert_string_equal(out, out2);
}

static void test_out_dash(void **s)
{
    char a[1024], path[512], text[1 << 16];
    FILE *f;
    size_t n;
    (void)s;
    snprintf(path, sizeof path, "%s/z.csv", tmp);
    snprintf(a, sizeof a, "simulate " SIM " --manoeuvre zigzag:10/10 --dt 0.5 --duration 40 --out %s", path);
    assert_int_equal(run_stdout(out, sizeof out, a), 0);
    assert_string_equal(out, ""); /* nothing but the result on stdout */
    f = fopen(path, "rb");
    assert_non_null(f);
    n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    assert_true(n > 100);
    assert_int_equal(run_stdout(out, sizeof out,
                                "simulate " SIM " --manoeuvre zigzag:10/10 --dt 0.5 --duration 40 --out -"),
                     0);
    assert_string_equal(out, text);
    /* no file named '-' was made */
    assert_int_equal(vmm_test_run(out2, sizeof out2, "test ! -e -"), 0);
    /* convert: the run on stdout, its row count on stderr; '-' also as the input */
    snprintf(a, sizeof a, "convert --from run %s --out -", path);
    assert_int_equal(run_stdout(out, sizeof out, a), 0);
    assert_string_equal(out, text);
    snprintf(a, sizeof a, "convert --from=run --out=- - < %s", path);
    assert_int_equal(run_stdout(out, sizeof out, a), 0);
    assert_string_equal(out, text);
    snprintf(a, sizeof a, "convert --from run --out %s/c.csv -- %s", tmp, path);
    assert_int_equal(run_stdout(out, sizeof out, a), 0);
    assert_string_equal(out, "");
    assert_int_equal(vmm_test_run(out, sizeof out, "%s %s", vmm_test_prog(), a), 0);
    assert_non_null(strstr(out, "rows"));
    /* a pipeline: simulate | filter, the filter's run on stdout equals its file */
    snprintf(a, sizeof a, "filter " SIM " %s --out %s/f.csv", path, tmp);
    assert_int_equal(run_stdout(out, sizeof out, a), 0);
    assert_string_equal(out, "");
    assert_int_equal(vmm_test_run(out2, sizeof out2, "cat %s/f.csv", tmp), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "{ { %s simulate " SIM " --manoeuvre zigzag:10/10 --dt 0.5 "
                                  "--duration 40 --out - | %s filter " SIM " - --out -; } 2>/dev/null; }",
                                  vmm_test_prog(), vmm_test_prog()),
                     0);
    assert_true(strlen(out) > 100);
    assert_string_equal(out, out2);
}

static void test_version(void **s)
{
    char want[64];
    int ma = -1, mi = -1, pa = -1;
    (void)s;
    /* "vmm MAJOR.MINOR.PATCH", then " (git DESCRIBE)" when built from git */
    if (*vmm_version_git())
        snprintf(want, sizeof want, "vmm %d.%d.%d (git %s)\n", VMM_VERSION_MAJOR, VMM_VERSION_MINOR,
                 VMM_VERSION_PATCH, vmm_version_git());
    else
        snprintf(want, sizeof want, "vmm %d.%d.%d\n", VMM_VERSION_MAJOR, VMM_VERSION_MINOR,
                 VMM_VERSION_PATCH);
    assert_int_equal(run_stdout(out, sizeof out, "--version"), 0);
    assert_string_equal(out, want);
    assert_int_equal(run_stdout(out, sizeof out, "version"), 0);
    assert_string_equal(out, want);
    assert_int_equal(strncmp(vmm_version(), VMM_VERSION_STRING, strlen(VMM_VERSION_STRING)), 0);
    assert_int_equal(sscanf(VMM_VERSION_STRING, "%d.%d.%d", &ma, &mi, &pa), 3);
    assert_int_equal(ma, 0);
    assert_int_equal(mi, 9);
    assert_int_equal(pa, 0);
    assert_int_equal(VMM_VERSION_NUMBER, 900);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_help_every_command), cmocka_unit_test(test_unknown_option),
        cmocka_unit_test(test_usage_errors),       cmocka_unit_test(test_equals_form),
        cmocka_unit_test(test_out_dash),           cmocka_unit_test(test_version),
    };
    tmp = vmm_test_tmpdir();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
