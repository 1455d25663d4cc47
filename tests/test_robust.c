/* test_robust: the reliability reproducers at the command line, each named after its defect.
 * Every one must end with a clear message and an exit status in 1..127, and leave no output file
 * replaced or half-written.
 *  - output lost on standard output: `> /dev/full` is exit 1 naming standard output (predict,
 *    brix, help, simulate --out -, filter --out -, identify, lcm-dump --out -), never exit 0; a
 *    pipe closed by its reader (`| head -c 1`) is exit 1 too, not death by SIGPIPE (141).
 *  - writes not atomic: convert onto a valid run on a full disk (a 64 KiB tmpfs; skipped when it
 *    cannot be mounted) keeps the old run; identify with P.cov unwritable (a directory, or a full
 *    disk) leaves P and P.cov as they were; kill -9 during a long simulate / convert leaves the
 *    old file readable; an output that is also an input is refused (exit 2) by every command.
 *  - a --plot picture that cannot be written (its directory missing) is refused before the work:
 *    predict prints no metrics or statistics, filter writes no --out, captive prints no table.
 *  - an output that cannot be written (a directory, a missing directory) is refused before any
 *    input is read and any work is done, by every command with output files (identify P, P.cov
 *    and --design-out, cv, simulate, convert, filter, propeller, select --out, lcm-dump's three):
 *    identify prints no table; lcm-dump writes no --out when --predictions cannot be written.
 *  - vmm cv's header row lines up with its data rows (names longer than 24 characters). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "testutil.h"
#include "vmm/host/err.h"
#include "vmm/host/run.h"

#define SHIP   "data/wpcc.ship"
#define PARAMS "data/wpcc_mavmm.params"

static char out[1 << 16];

/* `$VMM ARGS > /dev/full`: exit 1 and a message naming standard output. */
static void expect_stdout_error(const char *args)
{
    int rc = vmm_test_run(out, sizeof out, "{ %s %s 2>&1 >/dev/full; }", vmm_test_prog(), args);
    if (rc != 1 || !strstr(out, "write error"))
        fail_msg("'vmm %s > /dev/full': rc %d, expected 1 and 'write error'; got:\n%s", args, rc, out);
}

static void test_stdout_dev_full_is_exit_1(void **s)
{
    (void)s;
    expect_stdout_error("predict --ship " SHIP " --params " PARAMS " --manoeuvre turning:35");
    expect_stdout_error("brix --ship " SHIP);
    expect_stdout_error("help");
    expect_stdout_error("help identify");
    expect_stdout_error("simulate --ship " SHIP " --params " PARAMS
                        " --manoeuvre zigzag:10/10 --duration 5 --out -");
    expect_stdout_error("filter --ship " SHIP " --params " PARAMS " data/wpcc_sim/zigzag_10_10.csv --out -");
}

/* `$VMM ARGS | head -c 1`: the reader leaves after one byte of an output far larger than a pipe
 * holds, so vmm's later writes meet a closed pipe: exit 1 and a message naming standard output
 * (the status comes through a file: sh has no PIPESTATUS). */
static void expect_closed_pipe_error(const char *args)
{
    char d[64], cmd[1024];
    int rc = -1;
    FILE *f;
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    snprintf(cmd, sizeof cmd, "{ %s %s 2> %s/err; echo $? > %s/rc; } | head -c 1 > /dev/null; cat %s/err",
             vmm_test_prog(), args, d, d, d);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s", cmd), 0);
    snprintf(cmd, sizeof cmd, "%s/rc", d);
    f = fopen(cmd, "r");
    if (!f || fscanf(f, "%d", &rc) != 1) rc = -1;
    if (f) fclose(f);
    if (rc != 1 || !strstr(out, "standard output: write error"))
        fail_msg("'vmm %s | head -c 1': rc %d, expected 1 and 'standard output: write error'; got:\n%s", args,
                 rc, out);
}

static void test_stdout_closed_pipe_is_exit_1(void **s)
{
    (void)s;
    expect_closed_pipe_error("simulate --ship " SHIP " --params " PARAMS " --manoeuvre zigzag:10/10 --out -");
    expect_closed_pipe_error("filter --ship " SHIP " --params " PARAMS
                             " data/wpcc_sim/zigzag_10_10.csv --out -");
    expect_closed_pipe_error("convert --from run data/wpcc_sim/zigzag_10_10.csv --out -");
}

static void test_identify_and_lcm_dump_stdout_dev_full_is_exit_1(void **s)
{
    char args[1024], d[64];
    (void)s;
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    snprintf(args, sizeof args,
             "identify --ship " SHIP " --model mavmm --passes 1 data/wpcc_sim/zigzag_20_20.csv "
             "data/wpcc_sim/pullout_20.csv --out %s/P",
             d);
    expect_stdout_error(args);
    { /* the table was lost: P and P.cov are not written either */
        char p[256];
        struct stat st;
        snprintf(p, sizeof p, "%s/P", d);
        assert_int_not_equal(stat(p, &st), 0);
        snprintf(p, sizeof p, "%s/P.cov", d);
        assert_int_not_equal(stat(p, &st), 0);
    }
    if (vmm_test_run(out, sizeof out,
                     "%s lcm-replay data/wpcc_sim/zigzag_10_10.csv --lcm-url 'file://%s/m.log?mode=w'",
                     vmm_test_prog(), d) != 0)
        fail_msg("lcm-replay: %s", out);
    snprintf(args, sizeof args, "lcm-dump %s/m.log --out -", d);
    expect_stdout_error(args);
}

/* 1 when the two files have the same bytes. */
static int same_bytes(const char *a, const char *b)
{
    return vmm_test_run(NULL, 0, "cmp -s '%s' '%s'", a, b) == 0;
}

/* Temporaries vmm left in dir (".NAME.XXXXXX"): 0 expected after a failed command. */
static int leftover_temporaries(const char *dir)
{
    return vmm_test_run(NULL, 0, "ls -A '%s' | grep -q '^\\.'", dir) == 0;
}

/* A 64 KiB tmpfs at dir/m (the suite runs as root in CI); 0, or -1 (the caller skips). */
static int mount_small_tmpfs(char *mnt, size_t size, const char *dir)
{
    snprintf(mnt, size, "%s/m", dir);
    if (mkdir(mnt, 0755) != 0) return -1;
    if (vmm_test_run(out, sizeof out, "mount -t tmpfs -o size=64k tmpfs '%s' 2>&1", mnt) != 0) {
        print_message("skipped: cannot mount a 64 KiB tmpfs (needs root): %s\n", out);
        rmdir(mnt);
        return -1;
    }
    return 0;
}

static void umount_small_tmpfs(const char *mnt)
{
    (void)vmm_test_run(NULL, 0, "umount '%s'", mnt);
    rmdir(mnt);
}

static void test_convert_on_full_disk_keeps_old_run(void **s)
{
    char dir[64], mnt[128], run[256], keep[256];
    int rc;
    (void)s;
    snprintf(dir, sizeof dir, "%s", vmm_test_tmpdir());
    if (mount_small_tmpfs(mnt, sizeof mnt, dir)) skip();
    snprintf(run, sizeof run, "%s/run.csv", mnt);
    snprintf(keep, sizeof keep, "%s/keep.csv", dir);
    /* a valid 8 KB run on the small disk, then fill the disk up */
    rc = vmm_test_run(out, sizeof out,
                      "head -c 8000 data/wpcc_sim/zigzag_10_10.csv | sed '$d' > '%s' && cp '%s' '%s' && "
                      "{ dd if=/dev/zero of='%s/fill' bs=1k 2>/dev/null; true; }",
                      run, run, keep, mnt);
    if (rc != 0) {
        umount_small_tmpfs(mnt);
        fail_msg("setup: %s", out);
    }
    rc = vmm_test_run(out, sizeof out, "%s convert --from run data/wpcc_sim/zigzag_10_10.csv --out '%s' 2>&1",
                      vmm_test_prog(), run);
    {
        vmm_run r;
        vmm_err err = VMM_ERR_INIT;
        int ok_same = same_bytes(run, keep), left = leftover_temporaries(mnt),
            parsed = vmm_run_read(&r, run, &err) == 0;
        if (parsed) vmm_run_free(&r);
        umount_small_tmpfs(mnt);
        if (rc != 1 || !strstr(out, run) || !strstr(out, "unchanged"))
            fail_msg("convert onto a full disk: rc %d, expected 1 and a message naming %s; got:\n%s", rc, run,
                     out);
        assert_true(ok_same);
        assert_true(parsed);
        assert_false(left);
    }
}

/* identify a short campaign into P (with P.cov beside it); rc and output in out. */
static int identify_into(const char *p)
{
    return vmm_test_run(
        out, sizeof out,
        "{ %s identify --ship " SHIP " --model mavmm --passes 1 "
        "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/pullout_20.csv --out '%s' 2>&1 >/dev/null; }",
        vmm_test_prog(), p);
}

static void test_identify_with_unwritable_cov_keeps_params_and_cov(void **s)
{
    char dir[64], mnt[128], p[256], pc[256], keep[256], keepc[256];
    int rc;
    struct stat st;
    (void)s;
    snprintf(dir, sizeof dir, "%s", vmm_test_tmpdir());
    /* P.cov is a directory: P stays the old file */
    snprintf(p, sizeof p, "%s/P", dir);
    snprintf(pc, sizeof pc, "%s/P.cov", dir);
    assert_int_equal(vmm_test_run(NULL, 0, "cp " PARAMS " '%s' && mkdir '%s'", p, pc), 0);
    rc = identify_into(p);
    if (rc != 1 || !strstr(out, "P.cov") || !strstr(out, "directory"))
        fail_msg("identify with P.cov a directory: rc %d, expected 1 naming P.cov; got:\n%s", rc, out);
    assert_true(same_bytes(p, PARAMS));
    assert_int_equal(stat(pc, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_false(leftover_temporaries(dir));
    /* a full disk: P and P.cov from an earlier identification both stay */
    if (mount_small_tmpfs(mnt, sizeof mnt, dir)) skip();
    snprintf(p, sizeof p, "%s/P", mnt);
    snprintf(pc, sizeof pc, "%s/P.cov", mnt);
    snprintf(keep, sizeof keep, "%s/keep", dir);
    snprintf(keepc, sizeof keepc, "%s/keep.cov", dir);
    rc = identify_into(p);
    if (rc == 0)
        rc = vmm_test_run(out, sizeof out,
                          "cp '%s' '%s' && cp '%s' '%s' && "
                          "{ dd if=/dev/zero of='%s/fill' bs=1k 2>/dev/null; true; }",
                          p, keep, pc, keepc, mnt);
    if (rc != 0) {
        umount_small_tmpfs(mnt);
        fail_msg("setup: %s", out);
    }
    rc = identify_into(p);
    {
        int same_p = same_bytes(p, keep), same_c = same_bytes(pc, keepc), left = leftover_temporaries(mnt);
        umount_small_tmpfs(mnt);
        if (rc != 1 || !strstr(out, "write error"))
            fail_msg("identify onto a full disk: rc %d, expected 1 and 'write error'; got:\n%s", rc, out);
        assert_true(same_p);
        assert_true(same_c);
        assert_false(left);
    }
}

/* Starts `vmm ARGS --out DIR/out.csv` in the background, waits until it is writing (its temporary
 * appears in DIR, or out.csv itself changes), kills it with SIGKILL; the old DIR/out.csv must
 * still parse as before. */
static void kill_during_write_keeps_old_file(const char *dir, const char *args)
{
    char path[256];
    vmm_run r;
    vmm_err err = VMM_ERR_INIT;
    int rc;
    snprintf(path, sizeof path, "%s/out.csv", dir);
    assert_int_equal(vmm_test_run(NULL, 0, "cp data/wpcc_sim/zigzag_10_10.csv '%s'", path), 0);
    rc = vmm_test_run(out, sizeof out,
                      "%s %s --out '%s' 2>&1 & p=$!; i=0; "
                      "while [ $i -lt 3000 ] && ! ls -A '%s' | grep -q '^\\.out\\.csv\\.' && "
                      "cmp -s '%s' data/wpcc_sim/zigzag_10_10.csv; do sleep 0.01; i=$((i+1)); done; "
                      "if kill -9 $p 2>/dev/null; then wait $p; echo killed $?; else echo finished; fi",
                      vmm_test_prog(), args, path, dir, path);
    if (rc != 0 || !strstr(out, "killed 137"))
        fail_msg("vmm %s: not killed while writing (rc %d):\n%s", args, rc, out);
    assert_true(same_bytes(path, "data/wpcc_sim/zigzag_10_10.csv"));
    if (vmm_run_read(&r, path, &err)) fail_msg("the old file after kill -9: %s", err.msg);
    assert_int_equal(r.n, 6001);
    vmm_run_free(&r);
    (void)vmm_test_run(NULL, 0, "rm -f '%s'/.out.csv.*", dir); /* the killed process's temporary */
}

static void test_kill_9_during_simulate_and_convert_keeps_old_file(void **s)
{
    char dir[64], args[512];
    (void)s;
    snprintf(dir, sizeof dir, "%s", vmm_test_tmpdir());
    kill_during_write_keeps_old_file(dir, "simulate --ship " SHIP " --params " PARAMS
                                          " --manoeuvre zigzag:10/10 --duration 2000");
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s simulate --ship " SHIP " --params " PARAMS
                                  " --manoeuvre zigzag:10/10 --duration 2000 --out '%s/big.csv'",
                                  vmm_test_prog(), dir),
                     0);
    snprintf(args, sizeof args, "convert --from run '%s/big.csv'", dir);
    kill_during_write_keeps_old_file(dir, args);
    (void)vmm_test_run(NULL, 0, "rm -f '%s/big.csv'", dir);
}

/* `vmm ARGS` where an output is also an input: exit 2, a message, and file unchanged. */
static void expect_output_is_input(const char *args, const char *file, const char *ref)
{
    int rc = vmm_test_run(out, sizeof out, "%s %s 2>&1", vmm_test_prog(), args);
    if (rc != 2 || !strstr(out, "output is also an input"))
        fail_msg("'vmm %s': rc %d, expected 2 and 'output is also an input'; got:\n%s", args, rc, out);
    if (!same_bytes(file, ref)) fail_msg("'vmm %s' changed %s", args, file);
}

static void test_output_equal_to_input_is_refused(void **s)
{
    char d[64], run[128], ship[128], par[128], a[1024];
    (void)s;
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    snprintf(run, sizeof run, "%s/run.csv", d);
    snprintf(ship, sizeof ship, "%s/s.ship", d);
    snprintf(par, sizeof par, "%s/p.params", d);
    assert_int_equal(
        vmm_test_run(NULL, 0,
                     "cp data/wpcc_sim/zigzag_10_10.csv %s && cp " SHIP " %s && cp " PARAMS
                     " %s && %s lcm-replay %s --lcm-url 'file://%s/m.log?mode=w' >/dev/null 2>&1",
                     run, ship, par, vmm_test_prog(), run, d),
        0);
    snprintf(a, sizeof a, "convert --from run %s --out %s/./run.csv", run, d);
    expect_output_is_input(a, run, "data/wpcc_sim/zigzag_10_10.csv");
    snprintf(a, sizeof a, "filter --ship %s --params %s %s --out %s", ship, par, run, run);
    expect_output_is_input(a, run, "data/wpcc_sim/zigzag_10_10.csv");
    snprintf(a, sizeof a, "filter --ship %s --params %s %s --out %s", ship, par, run, par);
    expect_output_is_input(a, par, PARAMS);
    snprintf(a, sizeof a, "simulate --ship %s --params %s --manoeuvre replay:%s --out %s", ship, par, run,
             run);
    expect_output_is_input(a, run, "data/wpcc_sim/zigzag_10_10.csv");
    snprintf(a, sizeof a, "simulate --ship %s --params %s --manoeuvre turning:35 --out %s", ship, par, ship);
    expect_output_is_input(a, ship, SHIP);
    snprintf(a, sizeof a, "identify --ship %s --model mavmm --passes 1 %s --out %s", ship, run, run);
    expect_output_is_input(a, run, "data/wpcc_sim/zigzag_10_10.csv");
    snprintf(a, sizeof a, "identify --ship %s --model mavmm --passes 1 --initial %s %s --out %s", ship, par,
             run, par);
    expect_output_is_input(a, par, PARAMS);
    /* cv wrote its --out over an input after all the folds */
    snprintf(a, sizeof a, "cv --ship %s --passes 1 %s data/wpcc_sim/zigzag_-10_10.csv --out %s/../%s/run.csv",
             ship, run, d, strrchr(d, '/') + 1);
    expect_output_is_input(a, run, "data/wpcc_sim/zigzag_10_10.csv");
    snprintf(a, sizeof a, "cv --ship %s --passes 1 --initial %s %s data/wpcc_sim/zigzag_-10_10.csv --out %s",
             ship, par, run, par);
    expect_output_is_input(a, par, PARAMS);
    snprintf(a, sizeof a, "propeller --ship %s --open-water %s %s --out %s", ship, run, run, ship);
    expect_output_is_input(a, ship, SHIP);
    snprintf(a, sizeof a, "lcm-dump %s/m.log --out %s/m.log", d, d);
    {
        char log[128], keep[128];
        snprintf(log, sizeof log, "%s/m.log", d);
        snprintf(keep, sizeof keep, "%s/keep.log", d);
        assert_int_equal(vmm_test_run(NULL, 0, "cp %s %s", log, keep), 0);
        expect_output_is_input(a, log, keep);
    }
}

/* `vmm ARGS` with a --plot in a missing directory: exit 1 naming --plot and the picture, and
 * nothing on standard output (the command stopped before its work). */
static void expect_plot_refused(const char *args)
{
    int rc = vmm_test_run(out, sizeof out,
                          "{ %s %s 2>&1 >/dev/null; echo \"stdout $(%s %s 2>/dev/null | wc -c)\"; }",
                          vmm_test_prog(), args, vmm_test_prog(), args);
    if (rc != 0 || !strstr(out, "--plot: ") || !strstr(out, "cannot create") || !strstr(out, "stdout 0\n"))
        fail_msg("'vmm %s': expected '--plot: ... cannot create' and nothing on stdout; got:\n%s", args, out);
}

static void test_unwritable_plot_is_refused_first(void **s)
{
    char d[64], a[1024], f[160];
    struct stat st;
    (void)s;
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    snprintf(a, sizeof a,
             "predict --ship " SHIP " --params " PARAMS " --manoeuvre turning:35 --plot %s/no/dir.svg", d);
    expect_plot_refused(a);
    snprintf(a, sizeof a,
             "predict --ship " SHIP " --params " PARAMS
             " --manoeuvre zigzag:10/10 --monte-carlo 5 --plot %s/no/mc.svg",
             d);
    expect_plot_refused(a);
    snprintf(f, sizeof f, "%s/f.csv", d);
    snprintf(a, sizeof a,
             "filter --ship " SHIP " --params " PARAMS
             " data/wpcc_sim/zigzag_10_10.csv --out %s --plot %s/no/f.svg",
             f, d);
    expect_plot_refused(a);
    assert_int_equal(stat(f, &st), -1); /* the run was not filtered, --out not written */
    snprintf(
        a, sizeof a,
        "captive --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params data/kvlcc2/captive/captive.csv "
        "--plot %s/no/c.svg",
        d);
    expect_plot_refused(a);
}

/* `vmm ARGS` whose output BAD cannot be written and whose input is missing: exit 1 naming BAD
 * ("cannot create"), not the missing input (the output is checked first), nothing on stdout. */
static void expect_output_refused(const char *args, const char *bad)
{
    int rc = vmm_test_run(out, sizeof out,
                          "{ %s %s 2>&1 >/dev/null; echo \"rc $? stdout $(%s %s 2>/dev/null | wc -c)\"; }",
                          vmm_test_prog(), args, vmm_test_prog(), args);
    char want[512];
    snprintf(want, sizeof want, "%s: cannot create: ", bad);
    if (rc != 0 || !strstr(out, want) || strstr(out, "missing.csv") || !strstr(out, "rc 1 stdout 0\n"))
        fail_msg("'vmm %s': expected exit 1, '%s' and nothing on stdout; got:\n%s", args, want, out);
}

/* dst = t with every "@D" replaced by d and every "@O" by o. */
static void subst(char *dst, size_t size, const char *t, const char *d, const char *o)
{
    size_t n = 0;
    while (*t && n + 1 < size) {
        const char *r = t[0] == '@' && t[1] == 'D' ? d : t[0] == '@' && t[1] == 'O' ? o : NULL;
        if (r) {
            n += (size_t)snprintf(dst + n, size - n, "%s", r);
            t += 2;
        } else {
            dst[n++] = *t++;
        }
        if (n >= size) n = size - 1;
    }
    dst[n] = '\0';
}

static void test_unwritable_output_is_refused_first(void **s)
{
    char d[64], a[1024], adir[96], nodir[96], p[128], m[128];
    struct stat st;
    size_t i, k;
    static const char *const cmds[] = {
        "identify --ship " SHIP " @D/missing.csv --out @O",
        "identify --ship " SHIP " @D/missing.csv --out @D/P --design-out @O",
        "cv --ship " SHIP " @D/missing.csv @D/missing.csv --out @O",
        "simulate --ship " SHIP " --params @D/missing.csv --manoeuvre turning:35 --out @O",
        "convert --from run @D/missing.csv --out @O",
        "filter --ship " SHIP " --params " PARAMS " @D/missing.csv --out @O",
        "propeller --ship " SHIP " --open-water @D/missing.csv data/wpcc_sim/zigzag_10_10.csv --out @O",
        "select --ship " SHIP " @D/missing.csv --out @O",
        "lcm-dump @D/missing.csv --out @O",
        "lcm-dump @D/missing.csv --out - --predictions @O",
        "lcm-dump @D/missing.csv --out @D/s.csv --models @O",
    };
    (void)s;
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    snprintf(adir, sizeof adir, "%s/adir", d);
    snprintf(nodir, sizeof nodir, "%s/no/dir/f", d);
    assert_int_equal(vmm_test_run(NULL, 0, "mkdir -p '%s' '%s_X.csv'", adir, adir), 0);
    for (i = 0; i < sizeof cmds / sizeof cmds[0]; i++)
        for (k = 0; k < 2; k++) {
            char want[128];
            const char *bad = k ? nodir : adir;
            subst(a, sizeof a, cmds[i], d, bad);
            snprintf(want, sizeof want, "%s%s", bad, i == 1 ? "_X.csv" : "");
            expect_output_refused(a, want);
        }
    /* identify with the runs there: no identification, no table */
    snprintf(a, sizeof a, "identify --ship " SHIP " --passes 1 data/wpcc_sim/zigzag_20_20.csv --out %s",
             adir);
    expect_output_refused(a, adir);
    /* P.cov a directory: refused before the identification too */
    snprintf(p, sizeof p, "%s/P", d);
    assert_int_equal(vmm_test_run(NULL, 0, "mkdir -p '%s.cov'", p), 0);
    snprintf(a, sizeof a, "identify --ship " SHIP " --passes 1 data/wpcc_sim/zigzag_20_20.csv --out %s", p);
    snprintf(m, sizeof m, "%s.cov", p);
    expect_output_refused(a, m);
    assert_int_equal(stat(p, &st), -1);
    /* lcm-dump: --predictions cannot be written, so --out is not written either */
    snprintf(m, sizeof m, "%s/m.log", d);
    snprintf(p, sizeof p, "%s/s.csv", d);
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "%s lcm-replay data/wpcc_sim/pullout_20.csv --lcm-url 'file://%s?mode=w' 2>&1",
                     vmm_test_prog(), m),
        0);
    snprintf(a, sizeof a, "lcm-dump %s --out %s --predictions %s", m, p, adir);
    expect_output_refused(a, adir);
    assert_int_equal(stat(p, &st), -1);
    (void)vmm_test_run(NULL, 0, "rm -rf '%s' '%s_X.csv' '%s/P.cov' '%s'", adir, adir, d, m);
}

/* lcm-replay into a mode=w log that fails halfway (a file size limit: the writes past it fail
 * with EFBIG): exit 1, the old log is untouched (bytes equal) and no temporary is left; the same
 * replay without the limit then writes the new log completely (lcm-dump reads every row of the
 * run as a measurement, nothing corrupt). A mode=a log is appended in place, as documented. */
static void test_lcm_replay_failed_mode_w_keeps_old_log(void **s)
{
    char d[64], dd[128], log[256], keep[256];
    int rc;
    (void)s;
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    snprintf(dd, sizeof dd, "%s/replay", d);
    snprintf(log, sizeof log, "%s/m.log", dd);
    snprintf(keep, sizeof keep, "%s/keep.log", d);
    assert_int_equal(mkdir(dd, 0755), 0);
    if (vmm_test_run(out, sizeof out,
                     "%s lcm-replay data/wpcc_sim/zigzag_10_10.csv --lcm-url 'file://%s?mode=w' 2>&1 && "
                     "cp '%s' '%s'",
                     vmm_test_prog(), log, log, keep) != 0)
        fail_msg("setup: %s", out);
    rc = vmm_test_run(out, sizeof out,
                      "(trap '' XFSZ; ulimit -f 64; %s lcm-replay data/wpcc_sim/pullout_20.csv "
                      "--lcm-url 'file://%s?mode=w') 2>&1",
                      vmm_test_prog(), log);
    if (rc != 1 || !strstr(out, log) || !strstr(out, "published 0\n"))
        fail_msg("lcm-replay past a file size limit: rc %d, expected 1, the log named, published 0; got:\n%s",
                 rc, out);
    assert_true(same_bytes(log, keep));
    assert_false(leftover_temporaries(dd));
    rc = vmm_test_run(out, sizeof out,
                      "%s lcm-replay data/wpcc_sim/pullout_20.csv --lcm-url 'file://%s?mode=w' 2>&1 && "
                      "%s lcm-dump '%s' --out '%s/s.csv' --measurements '%s/z.csv' 2>&1",
                      vmm_test_prog(), log, vmm_test_prog(), log, d, d);
    if (rc != 0) fail_msg("replay, dump: %s", out);
    {
        vmm_run a, b;
        vmm_err err = VMM_ERR_INIT;
        char z[256];
        snprintf(z, sizeof z, "%s/z.csv", d);
        assert_int_equal(vmm_run_read(&a, "data/wpcc_sim/pullout_20.csv", &err), 0);
        assert_int_equal(vmm_run_read(&b, z, &err), 0);
        assert_int_equal(a.n, b.n);
        assert_true(VMM_RUN_AT(&b, b.n - 1, vmm_run_col(&b, "x0")) ==
                    VMM_RUN_AT(&a, a.n - 1, vmm_run_col(&a, "x0")));
        vmm_run_free(&a);
        vmm_run_free(&b);
    }
    assert_non_null(strstr(out, "published 6001\nfailed 0\n"));
    assert_non_null(strstr(out, "measurements 6001\n"));
    assert_null(strstr(out, "corrupt"));
    assert_false(leftover_temporaries(dd));
    /* mode=a: appended in place (the old events stay first) */
    if (vmm_test_run(out, sizeof out,
                     "cp '%s' '%s' && %s lcm-replay data/wpcc_sim/zigzag_10_10.csv --lcm-url "
                     "'file://%s?mode=a' 2>&1 && head -c $(wc -c < '%s') '%s' | cmp -s - '%s' && "
                     "test $(wc -c < '%s') -eq $(( $(wc -c < '%s') * 2 ))",
                     keep, log, vmm_test_prog(), log, keep, log, keep, log, keep) != 0)
        fail_msg("mode=a: %s", out);
    (void)vmm_test_run(NULL, 0, "rm -rf '%s' '%s' '%s/s.csv' '%s/z.csv'", dd, keep, d, d);
}

/* lcm-dump with outputs that are all or nothing: the last one (--predictions /dev/full, a
 * device written in place that refuses every byte) fails after the earlier ones were written
 * to their temporaries: exit 1 naming it, and neither --out nor --measurements is replaced (an
 * old file keeps its bytes, a new one is not created, no temporary left). With a writable
 * --predictions all three are written. */
static void test_lcm_dump_outputs_all_or_nothing(void **s)
{
    char d[64], dd[128], log[256], olog[256], a[256], z[256], keep[256];
    struct stat st;
    int rc;
    (void)s;
    if (access("/dev/full", W_OK)) skip();
    snprintf(d, sizeof d, "%s", vmm_test_tmpdir());
    snprintf(dd, sizeof dd, "%s/dump", d);
    snprintf(log, sizeof log, "%s/in.log", d);
    snprintf(olog, sizeof olog, "%s/out.log", d);
    snprintf(a, sizeof a, "%s/a.csv", dd);
    snprintf(z, sizeof z, "%s/z.csv", dd);
    snprintf(keep, sizeof keep, "%s/keep.csv", d);
    assert_int_equal(mkdir(dd, 0755), 0);
    /* a log of measurements, states and predictions: the input and the bridge's output
       concatenated (an LCM log is a sequence of events) */
    if (vmm_test_run(out, sizeof out,
                     "%s lcm-replay data/wpcc_sim/zigzag_10_10.csv --lcm-url 'file://%s?mode=w' 2>&1 && "
                     "%s bridge --ship " SHIP " --params " PARAMS " --quiet --pred-every 50 "
                     "--lcm-url 'file://%s' --out-url 'file://%s?mode=w' >/dev/null 2>&1 && "
                     "cat '%s' >> '%s' && cp data/wpcc_sim/zigzag_10_10.csv '%s' && cp '%s' '%s'",
                     vmm_test_prog(), log, vmm_test_prog(), log, olog, olog, log, a, a, keep) != 0)
        fail_msg("setup: %s", out);
    rc = vmm_test_run(out, sizeof out,
                      "%s lcm-dump '%s' --out '%s' --measurements '%s' --predictions /dev/full 2>&1",
                      vmm_test_prog(), log, a, z);
    if (rc != 1 || !strstr(out, "/dev/full"))
        fail_msg("lcm-dump with --predictions /dev/full: rc %d, expected 1 naming /dev/full; got:\n%s", rc,
                 out);
    assert_true(same_bytes(a, keep));
    assert_int_not_equal(stat(z, &st), 0);
    assert_false(leftover_temporaries(dd));
    /* the same with writable outputs: all three written, A replaced */
    rc = vmm_test_run(out, sizeof out,
                      "%s lcm-dump '%s' --out '%s' --measurements '%s' --predictions '%s/p.csv' 2>&1",
                      vmm_test_prog(), log, a, z, dd);
    if (rc != 0) fail_msg("lcm-dump: %s", out);
    assert_non_null(strstr(out, "states 6001\n"));
    assert_non_null(strstr(out, "measurements 6001\n"));
    assert_false(same_bytes(a, keep));
    {
        vmm_run r;
        vmm_err err = VMM_ERR_INIT;
        char p[256];
        snprintf(p, sizeof p, "%s/p.csv", dd);
        assert_int_equal(vmm_run_read(&r, a, &err), 0);
        assert_int_equal(r.n, 6001);
        vmm_run_free(&r);
        assert_int_equal(vmm_run_read(&r, z, &err), 0);
        assert_int_equal(r.n, 6001);
        vmm_run_free(&r);
        assert_int_equal(vmm_run_read(&r, p, &err), 0);
        assert_true(r.n > 0);
        vmm_run_free(&r);
    }
    (void)vmm_test_run(NULL, 0, "rm -rf '%s' '%s' '%s' '%s'", dd, log, olog, keep);
}

/* `vmm cv` on runs named longer than 24 characters: every label of the header row ends where its
 * column ends on every data row (manoeuvre: starts where it starts), zigzag and turn rows. */
static void test_cv_header_lines_up(void **s)
{
    static const char *const label[10] = {"rmse_m", "kind",   "manoeuvre", "meas_1",   "pred_1",
                                          "meas_2", "pred_2", "replay_1",  "replay_2", "react_s"};
    char *line, *hdr = NULL, *save = NULL;
    int rows = 0;
    (void)s;
    if (VMM_TEST_FLOAT) {
        /* the folds' regressions lose their rank in single precision on these runs (test_cv):
           identification is a double job, and a failed fold prints no row to line up */
        printf("skipped in the float build: identification needs the double core\n");
        skip();
        return;
    }
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s cv --ship " SHIP " --passes 1 data/wpcc_sim/zigzag_10_10.csv "
                                  "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/turning_35.csv 2>/dev/null",
                                  vmm_test_prog()),
                     0);
    for (line = strtok_r(out, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        const char *p = line + 2;
        int k, ntok = 0;
        if (!strncmp(line, "# held-out run ", 15)) hdr = line;
        if (strncmp(line, "  data/", 7)) continue;
        assert_non_null(hdr);
        while (*p != ' ') p++; /* the name */
        for (k = 0; k < 10; k++) {
            const char *b, *e, *h = strstr(hdr, label[k]);
            while (*p == ' ') p++;
            b = p;
            while (*p && *p != ' ') p++;
            e = p;
            if (b == e) break; /* a turn row has no react_s */
            ntok++;
            assert_non_null(h);
            if (k == 2 ? b - line != h - hdr : e - line != h + strlen(label[k]) - hdr)
                fail_msg("cv: column %s of\n%s\ndoes not line up with the header\n%s", label[k], line, hdr);
        }
        assert_true(ntok >= 9);
        rows++;
    }
    assert_int_equal(rows, 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stdout_dev_full_is_exit_1),
        cmocka_unit_test(test_stdout_closed_pipe_is_exit_1),
        cmocka_unit_test(test_identify_and_lcm_dump_stdout_dev_full_is_exit_1),
        cmocka_unit_test(test_convert_on_full_disk_keeps_old_run),
        cmocka_unit_test(test_identify_with_unwritable_cov_keeps_params_and_cov),
        cmocka_unit_test(test_kill_9_during_simulate_and_convert_keeps_old_file),
        cmocka_unit_test(test_output_equal_to_input_is_refused),
        cmocka_unit_test(test_unwritable_plot_is_refused_first),
        cmocka_unit_test(test_unwritable_output_is_refused_first),
        cmocka_unit_test(test_lcm_replay_failed_mode_w_keeps_old_log),
        cmocka_unit_test(test_lcm_dump_outputs_all_or_nothing),
        cmocka_unit_test(test_cv_header_lines_up),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
