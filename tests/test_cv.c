/* `vmm cv` (leave-one-run-out cross-validation) against the truth model: zigzags simulated by
 * `vmm simulate` from the wPCC truth (data/wpcc_mavmm.params) with small noise; every held-out
 * run predicted by the model trained on the others must reproduce its measured overshoots and
 * track within the noise, and a held-out turning circle its advance and tactical diameter. Also the
 * zigzag metric of a measured track whose heading peak is a flat top of equal samples (tank data
 * are quantised): the second overshoot must be found, equal to the analytic peak. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/config.h"
#include "vmm/host/metrics.h"
#include "vmm/host/run.h"

static double line_value(const char *out, const char *name)
{
    const char *p = strstr(out, name);
    double v = NAN;
    if (!p || sscanf(p + strlen(name), " %lf", &v) != 1) {
        print_error("no line '%s' in:\n%s\n", name, out);
        fail();
    }
    return v;
}

/* In the float build: the note, out freed and the test skipped (skip() does not return; the 1
 * tells the caller to return); 0 in the double build. The regressions' normal equations lose
 * their rank in single precision on these runs (1 - R^2 of Xdeltadelta, Nur below float
 * resolution): identification is a double job. */
static int skipped_in_float(char *out)
{
    if (!VMM_TEST_FLOAT) return 0;
    printf("skipped in the float build: identification needs the double core\n");
    free(out);
    skip();
    return 1;
}

/* The KVLCC2 HSVA zigzags runs[n] (names Z_<rudder>_<trigger>...) converted by vmm convert --from
 * hsva from the directory hsva to dir/<prefix><run>.csv, each path appended to files after a
 * space; out[65536] holds vmm's output. */
static void convert_hsva(char *files, char *out, const char *dir, const char *hsva, const char *const *runs,
                         size_t n, const char *prefix)
{
    char p[512];
    size_t i;
    for (i = 0; i < n; i++) {
        snprintf(p, sizeof p, "%s/%s%s.csv", dir, prefix, runs[i]);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s convert --from hsva %s/HSVA_CPMC_KVLCC2_%s.dat --out %s",
                                      vmm_test_prog(), hsva, runs[i], p),
                         0);
        strcat(files, " ");
        strcat(files, p);
    }
}

static void test_cv_truth_zigzags(void **state)
{
    static const char *const man[] = {"10/10", "-10/10", "20/20", "-20/20", "15/5"};
    const char *dir = vmm_test_tmpdir();
    char files[2048] = "", *out = malloc(65536);
    size_t i;
    (void)state;
    assert_non_null(out);
    if (skipped_in_float(out)) return;
    for (i = 0; i < 5; i++) {
        char p[512];
        snprintf(p, sizeof p, "%s/Z_%zu.csv", dir, i);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--manoeuvre zigzag:%s --duration 60 --dt 0.05 --noise-pos 0.005 "
                                      "--noise-psi 0.05 --seed %zu --out %s",
                                      vmm_test_prog(), man[i], 7 + i, p),
                         0);
        strcat(files, " ");
        strcat(files, p);
    }
    {
        /* and a turning circle: a held-out turn is compared by advance and tactical diameter */
        char p[512];
        snprintf(p, sizeof p, "%s/T_25.csv", dir);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--manoeuvre turning:25 --duration 80 --dt 0.05 --noise-pos 0.005 "
                                      "--noise-psi 0.05 --seed 3 --out %s",
                                      vmm_test_prog(), p),
                         0);
        strcat(files, " ");
        strcat(files, p);
    }
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship%s", vmm_test_prog(), files), 0);
    /* measured advance 15.3 m, tactical diameter 20.5 m */
    assert_true(line_value(out, "cv_turn_max_error_m") < 0.3);
    {
        /* a pull-out (the rudder centred before the heading changes by 180 deg) among them: its
           recorded track has no tactical diameter, so it adds nothing to the turn max (it was inf) */
        char *o2 = malloc(65536);
        const char *p = "data/wpcc_sim/pullout_20.csv"; /* make data's pull-out */
        assert_non_null(o2);
        assert_int_equal(vmm_test_run(o2, 65536, "%s cv --ship data/wpcc.ship%s %s 2>&1", vmm_test_prog(),
                                      files, p),
                         0);
        assert_non_null(strstr(o2, "pullout_20.csv: measured: tactical diameter not reached"));
        assert_true(line_value(o2, "cv_turn_max_error_m") < 0.3);
        free(o2);
    }
    assert_non_null(strstr(out, "T_25.csv"));
    /* measured: 2.6 .. 6.9 deg overshoots; the truth trained without the run reproduces them */
    assert_true(line_value(out, "cv_overshoot_max_error_deg") < 0.5);
    assert_true(line_value(out, "cv_overshoot_replay_max_error_deg") < 0.5);
    assert_true(line_value(out, "cv_position_rmse_median_m") < 0.05);
    assert_true(line_value(out, "cv_position_rmse_max_m") < 0.1);
    assert_non_null(strstr(out, "Z_4.csv"));
    /* usage: one run cannot be cross-validated */
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship %s/Z_0.csv", vmm_test_prog(), dir),
                     2);
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship --captive %s/none.csv%s",
                                  vmm_test_prog(), dir, files),
                     1);
    assert_non_null(strstr(out, "none.csv"));
    free(out);
}

/* The rudder delay in `vmm cv`: zigzags simulated by the truth with rudder_delay 0.4 s (a params
 * file with the line; the runs record the commanded rudder): --rudder-delay 0.4 identifies and
 * predicts every held-out overshoot within 0.5 deg, without the delay the error is several
 * times larger; --out writes the delay. */
static void test_cv_rudder_delay(void **state)
{
    static const char *const man[] = {"10/10", "-10/10", "20/20", "-20/20", "15/5"};
    const char *dir = vmm_test_tmpdir();
    char files[2048] = "", params[512], outp[512], *out = malloc(65536);
    double e_right, e_wrong;
    FILE *in, *pf;
    char line[256];
    size_t i;
    (void)state;
    assert_non_null(out);
    if (skipped_in_float(out)) return;
    snprintf(params, sizeof params, "%s/delayed.params", dir);
    in = fopen("data/wpcc_mavmm.params", "r");
    pf = fopen(params, "w");
    assert_non_null(in);
    assert_non_null(pf);
    i = 0;
    while (fgets(line, sizeof line, in)) {
        fputs(line, pf);
        if (i++ == 0) fputs("rudder_delay 0.4\n", pf); /* after the model line */
    }
    fclose(in);
    fclose(pf);
    for (i = 0; i < 5; i++) {
        char p[512];
        snprintf(p, sizeof p, "%s/D_%zu.csv", dir, i);
        assert_int_equal(
            vmm_test_run(out, 65536,
                         "%s simulate --ship data/wpcc.ship --params %s --manoeuvre zigzag:%s "
                         "--duration 60 --dt 0.05 --noise-pos 0.005 --noise-psi 0.05 --seed %zu --out %s",
                         vmm_test_prog(), params, man[i], 7 + i, p),
            0);
        strcat(files, " ");
        strcat(files, p);
    }
    snprintf(outp, sizeof outp, "%s/cv_delay.params", dir);
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship --rudder-delay 0.4 --out %s%s",
                                  vmm_test_prog(), outp, files),
                     0);
    e_right = line_value(out, "cv_overshoot_max_error_deg");
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship%s", vmm_test_prog(), files), 0);
    e_wrong = line_value(out, "cv_overshoot_max_error_deg");
    print_message("cv overshoot max error: %.3f deg with the 0.4 s rudder delay, %.3f deg without\n", e_right,
                  e_wrong);
    assert_true(e_right < 0.5);
    assert_true(e_wrong > 0.8 && e_wrong > 3 * e_right);
    pf = fopen(outp, "r");
    assert_non_null(pf);
    i = 0;
    while (fgets(line, sizeof line, pf))
        if (!strcmp(line, "rudder_delay 0.4\n")) i = 1;
    fclose(pf);
    assert_int_equal(i, 1);
    /* vmm predict: --rudder-delay gives the parameter file's delay; bad values are usage errors */
    {
        double a, b;
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s predict --ship data/wpcc.ship --params %s --manoeuvre zigzag:10/10",
                                      vmm_test_prog(), params),
                         0);
        a = line_value(out, "first_overshoot");
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--rudder-delay 0.4 --manoeuvre zigzag:10/10",
                                      vmm_test_prog()),
                         0);
        b = line_value(out, "first_overshoot");
        assert_true(a == b);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s predict --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--manoeuvre zigzag:10/10",
                                      vmm_test_prog()),
                         0);
        assert_true(line_value(out, "first_overshoot") < a - 0.1);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s predict --ship data/wpcc.ship --params %s --rudder-delay -1 "
                                      "--manoeuvre zigzag:10/10",
                                      vmm_test_prog(), params),
                         2);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s predict --ship data/wpcc.ship --params %s --reaction abc "
                                      "--manoeuvre zigzag:10/10",
                                      vmm_test_prog(), params),
                         2);
    }
    free(out);
}

/* psi(t) = A sin(w t) after execute, with the samples at the peak repeated (a flat top) */
static void test_zigzag_metric_flat_top(void **state)
{
    vmm_run tr;
    vmm_metrics m;
    vmm_err err;
    int ct, cp, i;
    const double A = 30 * VMM_DEG_D, w = 2 * VMM_PI_D / 40;
    (void)state;
    vmm_run_init(&tr);
    ct = vmm_run_add_col(&tr, "time");
    cp = vmm_run_add_col(&tr, "psi");
    assert_true(ct >= 0 && cp >= 0);
    /* rudder +10 to port: the heading falls first (-A at t = 10), rises to +A at t = 30, ends at 34 */
    for (i = 0; i <= 680; i++) {
        double t = 0.05 * i, row[2], psi = -A * sin(w * t);
        if (fabs(t - 30.0) < 0.051) psi = A; /* three equal samples at the second peak */
        row[0] = t;
        row[1] = psi;
        assert_int_equal(vmm_run_append(&tr, NULL), 0);
        VMM_RUN_AT(&tr, tr.n - 1, ct) = row[0];
        VMM_RUN_AT(&tr, tr.n - 1, cp) = row[1];
    }
    assert_int_equal(vmm_zigzag_metrics_track(&m, &tr, 0.0, 10, 10, &err), 0);
    assert_close(m.first_overshoot, 20.0, 1e-3, 0);
    assert_true(isfinite(m.second_overshoot));
    assert_close(m.second_overshoot, 20.0, 1e-3, 0);
    vmm_run_free(&tr);
}

/* the value in column col (0: the run name) of the line of `vmm cv` output naming run */
static double cv_column(const char *out, const char *run, int col)
{
    const char *p = strstr(out, run), *q;
    double v = NAN;
    int k = 0;
    while (p && p[strlen(run)] != ' ') p = strstr(p + 1, run); /* the table's line, not a note */
    if (!p) {
        print_error("no line for '%s' in:\n%s\n", run, out);
        fail();
    }
    q = p + strlen(run);
    if (col == 1 && sscanf(q, " %lf", &v) == 1) return v;
    /* the last 7 fields: meas_1 pred_1 meas_2 pred_2 replay_1 replay_2 react_s (col 2..8) */
    {
        char line[512];
        const char *e = strchr(q, '\n');
        size_t n = e ? (size_t)(e - q) : strlen(q);
        double f[32];
        char *tok, *save = NULL;
        if (n >= sizeof line) n = sizeof line - 1;
        memcpy(line, q, n);
        line[n] = '\0';
        for (tok = strtok_r(line, " ", &save); tok && k < 32; tok = strtok_r(NULL, " ", &save))
            if (sscanf(tok, "%lf", &f[k]) == 1 && strchr(tok, '/') == NULL && strchr(tok, '@') == NULL) k++;
        if (k >= 8) v = f[k - 9 + col];
    }
    return v;
}

/* A fold that fails is reported and the others go on. Three truth zigzags and a fourth run
 * whose positions are scaled by 0.1 (the ship seems to move at a tenth of its speed): a model
 * identified with that run diverges in pass 2 on a good run (its prediction faster than 5 times
 * the run's measured speed), so the three folds holding out a good run fail, each named with
 * its error, while the fold holding out the bad run succeeds. Independent check: vmm identify
 * on the same training sets fails, resp. succeeds; the metrics are that one fold's. */
static void test_cv_failed_fold(void **state)
{
    static const char *const man[] = {"10/10", "-10/10", "20/20"};
    const char *dir = vmm_test_tmpdir();
    char files[2048] = "", good[2048] = "", bad[512], p[512], line[1024], *out = malloc(65536);
    const char *row;
    FILE *in, *fo;
    size_t i;
    double rmse;
    (void)state;
    assert_non_null(out);
    if (skipped_in_float(out)) return;
    for (i = 0; i < 3; i++) {
        snprintf(p, sizeof p, "%s/F_%zu.csv", dir, i);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--manoeuvre zigzag:%s --duration 60 --dt 0.05 --noise-pos 0.005 "
                                      "--noise-psi 0.05 --seed %zu --out %s",
                                      vmm_test_prog(), man[i], 7 + i, p),
                         0);
        strcat(good, " ");
        strcat(good, p);
    }
    /* the bad run: F_0 with x0, y0 (columns 2 and 3) times 0.03 (at 0.1 the pass-1 filter model is
       implausible, |Xu'| > 1000, and identify falls back to filtering with the MAVMM, which works) */
    snprintf(p, sizeof p, "%s/F_0.csv", dir);
    snprintf(bad, sizeof bad, "%s/F_slow.csv", dir);
    in = fopen(p, "r");
    fo = fopen(bad, "w");
    assert_non_null(in);
    assert_non_null(fo);
    assert_non_null(fgets(line, sizeof line, in));
    assert_true(strncmp(line, "time,x0,y0,", 11) == 0);
    fputs(line, fo);
    while (fgets(line, sizeof line, in)) {
        double t, x, y;
        int n = 0;
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%n", &t, &x, &y, &n), 3);
        fprintf(fo, "%.17g,%.17g,%.17g,%s", t, 0.03 * x, 0.03 * y, line + n);
    }
    fclose(in);
    fclose(fo);
    snprintf(files, sizeof files, "%s %s", good, bad);
    assert_int_equal(
        vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship --covariances wpcc%s", vmm_test_prog(), files),
        1);
    assert_true(line_value(out, "cv_folds") == 4);
    assert_true(line_value(out, "cv_folds_failed") == 3);
    assert_non_null(strstr(out, "# the metrics below are over the 1 of 4 folds that succeeded"));
    assert_non_null(strstr(out, "3 of 4 folds failed"));
    for (i = 0; i < 3; i++) {
        char head[600];
        const char *q;
        snprintf(head, sizeof head, "# %s/F_%zu.csv", dir, i);
        q = strstr(out, head);
        assert_non_null(q);
        q = strstr(q, " failed: pass 2: ");
        assert_non_null(q);
        assert_non_null(strstr(q, "filter prediction failed: diverged"));
    }
    /* the one fold that succeeded: its row, and the metrics are its own */
    snprintf(line, sizeof line, "\n  %s ", bad);
    row = strstr(out, line);
    assert_non_null(row);
    assert_int_equal(sscanf(row + strlen(line), "%lf", &rmse), 1);
    assert_true(isfinite(rmse));
    assert_close(line_value(out, "cv_position_rmse_median_m"), rmse, 1e-3, 0);
    assert_close(line_value(out, "cv_position_rmse_max_m"), rmse, 1e-3, 0);
    /* the same training sets by vmm identify: with the bad run it diverges, without it not */
    assert_int_equal(
        vmm_test_run(
            out, 65536,
            "%s identify --ship data/wpcc.ship --covariances wpcc --out %s/F.params %s/F_1.csv %s/F_2.csv %s",
            vmm_test_prog(), dir, dir, dir, bad),
        1);
    assert_non_null(strstr(out, "diverged"));
    assert_int_equal(vmm_test_run(out, 65536,
                                  "%s identify --ship data/wpcc.ship --covariances wpcc --out %s/F.params%s",
                                  vmm_test_prog(), dir, good),
                     0);
    free(out);
}

/* A held-out replay that fails (the model identified on two zigzags diverges when replaying a
 * turning circle: u beyond 100 x the approach speed) was silent: the row's rmse nan without a
 * reason and cv_position_rmse_median_m / _max_m over fewer runs than the "folds that
 * succeeded" they are said to be over. Now its reason is on stderr, the closed-loop metrics of
 * the run stay, and a comment says over how many runs the RMSE metrics are. The runs: the MMG
 * rudder model simulated on the KVLCC2 (rev 10 1/s); the options of the output error's tie. */
static void test_cv_replay_failure_said(void **state)
{
    static const char params[] = "model custom\nterms Xu Xuu Xthrust Xrudder\nterms Yv Nv Yr Nr Yrudder "
                                 "Nrudder\nXu -0.02\nXuu -0.01\nYv -0.02\nNv -0.005\nYr 0.005\nNr -0.003\n"
                                 "Nrudder -0.002\nXrudder -0.001\n";
    static const char *const man[3] = {"zigzag:10/10", "zigzag:-20/20", "turning:35 --duration 100"};
    static const char *const name[3] = {"z1", "z2", "t1"};
    const char *dir = vmm_test_tmpdir();
    char files[1024] = "", p[512], want[1024], *out = malloc(65536);
    const char *row;
    FILE *f;
    size_t i;
    (void)state;
    assert_non_null(out);
    if (skipped_in_float(out)) return;
    snprintf(p, sizeof p, "%s/rudder.params", dir);
    f = fopen(p, "w");
    assert_non_null(f);
    fputs(params, f);
    fclose(f);
    for (i = 0; i < 3; i++) {
        char run[512];
        snprintf(run, sizeof run, "%s/%s.csv", dir, name[i]);
        assert_int_equal(
            vmm_test_run(out, 65536,
                         "%s simulate --ship data/kvlcc2.ship --params %s --manoeuvre %s --rev 10 "
                         "--dt 0.1 --out %s",
                         vmm_test_prog(), p, man[i], run),
            0);
        strcat(files, " ");
        strcat(files, run);
    }
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s cv --ship data/kvlcc2.ship --model custom --terms 'Xu Xuu Xthrust Xrudder Yv "
                     "Nv Yr Nr Yrudder Nrudder' --output-error --oem-iterations 3 --oem-free-masses "
                     "Nvdot=Yrdot,Nrdot --oem-run-weight equal --run-weight equal --oem-segment 20%s",
                     vmm_test_prog(), files),
        1); /* the fold without z2 fails (its filter diverges on t1) */
    assert_true(line_value(out, "cv_folds_failed") == 1);
    snprintf(want, sizeof want,
             "vmm cv: %s/t1.csv: replay failed: %s/t1.csv (replayed from its first row): "
             "simulation: the state diverged",
             dir, dir);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, "\n  %s/t1.csv ", dir);
    row = strstr(out, want);
    assert_non_null(row);
    assert_non_null(strstr(row, " nan   turn 35 "));
    assert_non_null(strstr(out, "# the position RMSE metrics below are over the 1 of 2 held-out runs whose "
                                "replay succeeded (1 failed: said on stderr)"));
    /* the replay's metrics are not said "not reached": the replay failed */
    snprintf(want, sizeof want, "vmm cv: %s/t1.csv: replayed:", dir);
    assert_null(strstr(out, want));
    /* the RMSE metrics are z1's alone */
    snprintf(want, sizeof want, "\n  %s/z1.csv ", dir);
    row = strstr(out, want);
    assert_non_null(row);
    assert_close(line_value(out, "cv_position_rmse_max_m"), strtod(row + strlen(want), NULL), 0, 6e-4);
    assert_close(line_value(out, "cv_position_rmse_median_m"), line_value(out, "cv_position_rmse_max_m"), 0,
                 0);
    free(out);
}

/* --replay-start: smoothed replays the held-out run from its first state smoothed with the model
 * trained without it. Independent reference: the same chain by separate commands (vmm identify
 * on the other runs, vmm filter with the identification's later-pass settings, the run's first
 * row replaced by the smoothed state, vmm predict --manoeuvre replay:) gives the same RMSE;
 * first-row is the default; the closed-loop zigzag does not depend on the replay's start. */
static void test_cv_replay_start(void **state)
{
    static const char *const man[] = {"10/10", "-10/10", "20/20"};
    static const char *const sc[6] = {"x0", "y0", "psi", "u", "v", "r"};
    const char *dir = vmm_test_tmpdir();
    char files[2048] = "", *out = malloc(65536), *out2 = malloc(65536), p[512], run0[512];
    double rm_cv, rm_ref;
    vmm_run r, f;
    vmm_err err = VMM_ERR_INIT;
    size_t i;
    int j;
    (void)state;
    assert_non_null(out);
    assert_non_null(out2);
    if (VMM_TEST_FLOAT) free(out2);
    if (skipped_in_float(out)) return;
    for (i = 0; i < 3; i++) {
        snprintf(p, sizeof p, "%s/S_%zu.csv", dir, i);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--manoeuvre zigzag:%s --duration 60 --dt 0.05 --out %s",
                                      vmm_test_prog(), man[i], p),
                         0);
        strcat(files, " ");
        strcat(files, p);
    }
    snprintf(run0, sizeof run0, "%s/S_0.csv", dir);
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship --replay-start smoothed%s",
                                  vmm_test_prog(), files),
                     0);
    rm_cv = cv_column(out, run0, 1);
    /* the reference chain for the held-out S_0 */
    assert_int_equal(
        vmm_test_run(out2, 65536,
                     "%s identify --ship data/wpcc.ship %s/S_1.csv %s/S_2.csv --out %s/f0.params",
                     vmm_test_prog(), dir, dir, dir),
        0);
    assert_int_equal(
        vmm_test_run(out2, 65536,
                     "%s filter --ship data/wpcc.ship --params %s/f0.params --covariances wide --n-init 50 "
                     "--p0 data %s --out %s/f0.csv",
                     vmm_test_prog(), dir, run0, dir),
        0);
    snprintf(p, sizeof p, "%s/f0.csv", dir);
    if (vmm_run_read(&f, p, &err) || vmm_run_read(&r, run0, &err)) fail_msg("%s", err.msg);
    for (j = 0; j < 6; j++)
        VMM_RUN_AT(&r, 0, vmm_run_col(&r, sc[j])) = VMM_RUN_AT(&f, 0, vmm_run_col(&f, sc[j]));
    snprintf(p, sizeof p, "%s/S_0s.csv", dir);
    if (vmm_run_write(&r, p, &err)) fail_msg("%s", err.msg);
    vmm_run_free(&r);
    vmm_run_free(&f);
    assert_int_equal(
        vmm_test_run(out2, 65536,
                     "%s predict --ship data/wpcc.ship --params %s/f0.params --manoeuvre replay:%s",
                     vmm_test_prog(), dir, p),
        0);
    rm_ref = line_value(out2, "rmse");
    print_message(
        "held-out S_0 from its smoothed first state: vmm cv %.3f m, identify + filter + predict %.5f m\n",
        rm_cv, rm_ref);
    assert_close(rm_cv, rm_ref, 1e-3, 0);
    /* the default is the first row: it replays S_0 far better on these exact runs */
    assert_int_equal(vmm_test_run(out2, 65536, "%s cv --ship data/wpcc.ship%s", vmm_test_prog(), files), 0);
    print_message("held-out S_0 from its first row: %.3f m\n", cv_column(out2, run0, 1));
    assert_true(cv_column(out2, run0, 1) < 0.1 * rm_cv);
    for (j = 2; j <= 5; j++) assert_true(cv_column(out, run0, j) == cv_column(out2, run0, j));
    {
        char *a = malloc(65536);
        assert_non_null(a);
        assert_int_equal(vmm_test_run(a, 65536, "%s cv --ship data/wpcc.ship --replay-start first-row%s",
                                      vmm_test_prog(), files),
                         0);
        assert_string_equal(a, out2);
        free(a);
    }
    free(out);
    free(out2);
}

/* The manoeuvre field of vmm cv's zigzag lines: runs simulated as `make data` simulates
 * data/wpcc_sim (same ship, params, dt, noise, seeds, names): the truth is the simulated zigzag,
 * -10/10 and 20/20, which the table must state exactly (one token, the 7 numbers after it), and the
 * measured trigger must agree with it within 0.15 deg (the heading noise is 0.167 deg a sample). A
 * run whose name states no angles gets the measured ones (trigger to 0.1 deg); a run whose name
 * disagrees with its measurement gets the measured ones, with a note. */
static void test_cv_zigzag_field(void **state)
{
    static const char *const man[] = {"-10/10", "20/20", "10/10", "10/10"};
    static const char *const fname[] = {"zigzag_-10_10", "zigzag_20_20", "plain", "zigzag_10_5"};
    static const int seed[] = {102, 103, 101, 101};
    const char *dir = vmm_test_tmpdir();
    char files[2048] = "", *out = malloc(65536), p[512], want[64];
    const char *q;
    size_t i;
    (void)state;
    assert_non_null(out);
    if (skipped_in_float(out)) return;
    for (i = 0; i < 4; i++) {
        snprintf(p, sizeof p, "%s/%s.csv", dir, fname[i]);
        assert_int_equal(vmm_test_run(out, 65536,
                                      "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                      "--dt 0.01 --noise-pos 0.0167 --noise-psi 0.167 --manoeuvre zigzag:%s "
                                      "--duration 60 --seed %d --out %s",
                                      vmm_test_prog(), man[i], seed[i], p),
                         0);
        strcat(files, " ");
        strcat(files, p);
    }
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship%s", vmm_test_prog(), files), 0);
    for (i = 0; i < 4; i++) {
        char name[512], field[64], rest[512];
        double rm, tr, v[7];
        int nf;
        const char *e;
        snprintf(p, sizeof p, "# %s/%s.csv: zigzag measured ", dir, fname[i]);
        q = strstr(out, p);
        if (!q) print_error("no note '%s' in:\n%s\n", p, out);
        assert_non_null(q);
        assert_int_equal(sscanf(q + strlen(p), "%lf/%lf", &rm, &tr), 2);
        print_message("%s: measured %.3f/%.3f deg\n", fname[i], rm, tr);
        assert_close(rm, i == 1 ? 20 : 10, 1e-9, 0);
        assert_close(tr, i == 1 ? 20 : 10, 0.15, 0);
        /* the table's line: NAME RMSE zigzag FIELD and 7 numbers, nothing else */
        snprintf(p, sizeof p, "  %s/%s.csv ", dir, fname[i]);
        q = strstr(out, p);
        assert_non_null(q);
        e = strchr(q, '\n');
        assert_non_null(e);
        snprintf(rest, sizeof rest, "%.*s", (int)(e - q), q);
        nf = sscanf(rest, "%511s %lf zigzag %63s %lf %lf %lf %lf %lf %lf %lf %511s", name, &rm, field, &v[0],
                    &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], name);
        if (nf != 10) print_error("line '%s': %d fields read\n", rest, nf);
        assert_int_equal(nf, 10);
        if (i < 2) {
            snprintf(want, sizeof want, "%s@", i == 0 ? "10/10" : "20/20");
        } else {
            /* measured: the trigger to 0.1 deg */
            snprintf(want, sizeof want, "10/%.1f@", floor(tr / 0.1 + 0.5) * 0.1);
            if (!strcmp(want, "10/10.0@")) snprintf(want, sizeof want, "10/10@");
        }
        if (strncmp(field, want, strlen(want)))
            print_error("%s: field '%s', want '%s...'\n", fname[i], field, want);
        assert_true(strncmp(field, want, strlen(want)) == 0);
    }
    assert_non_null(strstr(out, "zigzag_10_5.csv: the name says zigzag 10/5 but the run measures"));
    free(out);
}

/* The 13 KVLCC2 HSVA zigzags (data/kvlcc2/hsva): their names say Z_<rudder>_<trigger>; the
 * measured rudder must agree with the name within 0.1 deg, the measured trigger must lie 0 to 1 deg
 * beyond the name's (the rudder starts back after the heading reached it: the steering's reaction),
 * and the table's manoeuvre field is the name's R/T@RATE. */
static void test_cv_kvlcc2_names(void **state)
{
    static const char *const runs[] = {"Z_05_01", "Z_10_01", "Z_10_05", "Z_10_10_P", "Z_10_10_S",
                                       "Z_15_01", "Z_15_05", "Z_20_05", "Z_20_10_P", "Z_20_10_S",
                                       "Z_25_05", "Z_30_05", "Z_35_05"};
    const char *dir = vmm_test_tmpdir(), *hsva = vmm_test_kvlcc2_dir(), *q;
    char files[4096] = "", *out = malloc(65536), p[512], want[64];
    size_t i;
    (void)state;
    assert_non_null(out);
    assert_non_null(hsva); /* the vendored KVLCC2 data must be there */
    if (VMM_TEST_SAN) {
        /* its code paths (vmm convert --from hsva, vmm cv, vmm identify's passes) run under the
           sanitizers in test_kvlcc2 and in this file's synthetic tests; the 13-run cross-validation
           itself runs in the plain suite */
        printf("skipped under the sanitizers: the plain suite runs it\n");
        free(out);
        skip();
        return;
    }
    if (skipped_in_float(out)) return;
    convert_hsva(files, out, dir, hsva, runs, 13, "");
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/kvlcc2.ship%s", vmm_test_prog(), files), 0);
    for (i = 0; i < 13; i++) {
        int R, T;
        double rm, tr;
        char field[64];
        assert_int_equal(sscanf(runs[i], "Z_%d_%d", &R, &T), 2);
        snprintf(p, sizeof p, "# %s/%s.csv: zigzag measured ", dir, runs[i]);
        q = strstr(out, p);
        if (!q) print_error("no note '%s' in:\n%s\n", p, out);
        assert_non_null(q);
        assert_int_equal(sscanf(q + strlen(p), "%lf/%lf", &rm, &tr), 2);
        print_message("%s: measured %.2f/%.2f deg\n", runs[i], rm, tr);
        assert_close(rm, R, 0.1, 0);
        assert_true(tr >= T && tr <= T + 1.0);
        snprintf(p, sizeof p, "  %s/%s.csv ", dir, runs[i]);
        q = strstr(out, p);
        assert_non_null(q);
        assert_int_equal(sscanf(q + strlen(p), "%*f zigzag %63s", field), 1);
        snprintf(want, sizeof want, "%d/%d@", R, T);
        assert_true(strncmp(field, want, strlen(want)) == 0);
    }
    {
        /* The fold without Z_15_05 with the kvlcc2 covariances: its pass-1 AVMM (the filter model)
           sits at a collinearity limit where --drop-collinear's choice flips with the last bits of
           the states, and came out with Xu' = -2.6e6 (on this toolchain: measured). identify must not
           filter with such a model (|c| >= 1000, which no parameter file is accepted with): it warns
           and filters pass 2 with the MAVMM, and the fit is the study's (R^2 X 0.95 measured). */
        char fold[4096] = "", *w;
        double r2x = 0;
        for (i = 0; i < 13; i++)
            if (strcmp(runs[i], "Z_15_05")) {
                snprintf(p, sizeof p, " %s/%s.csv", dir, runs[i]);
                strcat(fold, p);
            }
        snprintf(p, sizeof p, "%s/fold.params", dir);
        assert_int_equal(
            vmm_test_run(out, 65536,
                         "%s identify --ship data/kvlcc2.ship --covariances kvlcc2 --thrust-from-rev "
                         "--out %s%s",
                         vmm_test_prog(), p, fold),
            0);
        assert_non_null(strstr(out, "the avmm identified for filtering is implausible (Xu = "));
        w = strstr(out, "regression force R^2 X ");
        assert_non_null(w);
        assert_int_equal(sscanf(w, "regression force R^2 X %lf", &r2x), 1);
        assert_true(r2x > 0.9);
    }
    free(out);
}

/* --refit-wake: each fold's propeller wake is refitted on its training runs only. Three KVLCC2
 * zigzags; the reference is the same chain by separate commands (vmm propeller on the two
 * training runs, vmm identify, vmm predict --manoeuvre replay:): the fold's held-out RMSE must
 * equal it (the table's 3 decimals), and differ from the fold that keeps the wake of all three
 * runs. Bad usage: --refit-wake without --thrust-from-rev (2), a ship without a propeller model
 * (1, naming it). */
static void test_cv_refit_wake(void **state)
{
    static const char *const runs[] = {"Z_10_10_P", "Z_10_10_S", "Z_20_10_P"};
    const char *dir = vmm_test_tmpdir(), *hsva = vmm_test_kvlcc2_dir(), *q;
    char files[2048] = "", *out = malloc(65536), p[512], ship3[512], shipf[512], pf[512];
    const char *ow = "data/kvlcc2/hsva/open_water_characteristics.csv";
    const char *proc = "--covariances kvlcc2 --thrust-from-rev";
    double cv_refit = NAN, cv_all = NAN, ref = NAN;
    (void)state;
    assert_non_null(out);
    assert_non_null(hsva);
    if (skipped_in_float(out)) return;
    convert_hsva(files, out, dir, hsva, runs, 3, "W_");
    /* the ship: K_T from the open-water curve, the wake of all three runs */
    snprintf(ship3, sizeof ship3, "%s/w3.ship", dir);
    assert_int_equal(vmm_test_run(out, 65536,
                                  "%s propeller --ship data/kvlcc2.ship --open-water %s%s --out %s",
                                  vmm_test_prog(), ow, files, ship3),
                     0);
    /* the reference for the fold without Z_20_10_P */
    snprintf(shipf, sizeof shipf, "%s/w2.ship", dir);
    assert_int_equal(vmm_test_run(out, 65536,
                                  "%s propeller --ship %s --open-water %s %s/W_%s.csv %s/W_%s.csv --out %s",
                                  vmm_test_prog(), ship3, ow, dir, runs[0], dir, runs[1], shipf),
                     0);
    snprintf(pf, sizeof pf, "%s/w2.params", dir);
    assert_int_equal(vmm_test_run(out, 65536, "%s identify --ship %s %s %s/W_%s.csv %s/W_%s.csv --out %s",
                                  vmm_test_prog(), shipf, proc, dir, runs[0], dir, runs[1], pf),
                     0);
    assert_int_equal(vmm_test_run(out, 65536,
                                  "%s predict --ship %s --params %s --manoeuvre replay:%s/W_%s.csv",
                                  vmm_test_prog(), shipf, pf, dir, runs[2]),
                     0);
    ref = line_value(out, "rmse");
    snprintf(p, sizeof p, "  %s/W_%s.csv ", dir, runs[2]);
    assert_int_equal(
        vmm_test_run(out, 65536, "%s cv --ship %s %s --refit-wake%s", vmm_test_prog(), ship3, proc, files),
        0);
    assert_non_null(strstr(out, "# the propeller wake refitted in every fold"));
    q = strstr(out, p);
    assert_non_null(q);
    assert_int_equal(sscanf(q + strlen(p), "%lf", &cv_refit), 1);
    assert_close(cv_refit, ref, 0, 0.0006);
    /* the same folds with the wake of all three runs (the plain suite only: under the sanitizers
       the refitting folds and the reference chain above run) */
    if (!VMM_TEST_SAN) {
        assert_int_equal(
            vmm_test_run(out, 65536, "%s cv --ship %s %s%s", vmm_test_prog(), ship3, proc, files), 0);
        q = strstr(out, p);
        assert_non_null(q);
        assert_int_equal(sscanf(q + strlen(p), "%lf", &cv_all), 1);
        assert_true(fabs(cv_all - cv_refit) > 0.002);
    }
    print_message("held-out Z_20_10_P: RMSE %.3f m with the fold's wake (separate commands %.4f m), %.3f m "
                  "with the wake of all three runs\n",
                  cv_refit, ref, cv_all);
    /* bad usage and input */
    assert_int_equal(
        vmm_test_run(out, 65536, "%s cv --ship %s --refit-wake%s", vmm_test_prog(), ship3, files), 2);
    assert_non_null(strstr(out, "--refit-wake needs --thrust-from-rev"));
    assert_int_equal(vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship --thrust-from-rev --refit-wake%s",
                                  vmm_test_prog(), files),
                     1);
    assert_non_null(strstr(out, "data/wpcc.ship: --refit-wake needs a ship with a propeller model"));
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_zigzag_metric_flat_top), cmocka_unit_test(test_cv_truth_zigzags),
        cmocka_unit_test(test_cv_zigzag_field),        cmocka_unit_test(test_cv_kvlcc2_names),
        cmocka_unit_test(test_cv_rudder_delay),        cmocka_unit_test(test_cv_replay_start),
        cmocka_unit_test(test_cv_failed_fold),         cmocka_unit_test(test_cv_refit_wake),
        cmocka_unit_test(test_cv_replay_failure_said),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
