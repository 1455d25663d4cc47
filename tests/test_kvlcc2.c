/* KVLCC2 on the real HSVA data (data/kvlcc2/hsva, vendored; every test fails, saying so, when
 * it is missing). References: the published values of method.md sec. 5 and 14.
 *  - K_T: a quadratic least-squares fit over all 19 open-water points equals the published
 *    k0 k1 k2 to 4 decimals.
 *  - Wake, from the tank's own velocity estimates (--as-is): within 2-3 % of the published
 *    sets (this is how the published values evidently were obtained); from the runs smoothed
 *    here: the published signs, magnitudes within 10 %.
 *  - `vmm simulate/predict --rev N`: rev constant, thrust = the propeller model's thrust at the
 *    simulated u, v, r, delta at every sample (reference: vmm_propeller_thrust), no data needed.
 *  - The model development (vmm_kvlcc2_run, the job of `make kvlcc2`): validation RMSE on Z_35_05
 *    against the bound stated at test_job; coefficients against the published MAVMM (sec. 14);
 *    predictions against the published model's predictions; two runs give byte-identical files.
 */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "vmm/host/hsva.h"
#include "vmm/host/io.h"
#include "vmm/host/propeller_id.h"
#include "kvlcc2.h"
#include "vmm/propeller.h"
#include <stdlib.h>

static const char *const runs13[13] = {
    "Z_05_01", "Z_10_01",   "Z_10_05",   "Z_10_10_P", "Z_10_10_S", "Z_15_01", "Z_15_05",
    "Z_20_05", "Z_20_10_P", "Z_20_10_S", "Z_25_05",   "Z_30_05",   "Z_35_05",
};

/* The identification job runs in the double build (vmm/lsq.h: long runs need double; in float the
 * KVLCC2 EKF loses positive definiteness late in long runs). */
#define NEED_DOUBLE()                                                                                        \
    do {                                                                                                     \
        if (VMM_TEST_FLOAT) {                                                                                \
            print_message("test_kvlcc2: SKIPPED in the float build: the identification job "                 \
                          "needs the double build\n");                                                       \
            skip();                                                                                          \
        }                                                                                                    \
    } while (0)

#define NEED_DATA(dir)                                                                                       \
    do {                                                                                                     \
        if (!(dir)) {                                                                                        \
            fail_msg("test_kvlcc2: data/kvlcc2/hsva is missing (vendored in the repository)");               \
        }                                                                                                    \
    } while (0)

static vmm_ship kvlcc2_ship(void)
{
    vmm_ship s;
    vmm_err err;
    if (vmm_ship_read(&s, "data/kvlcc2.ship", &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    return s;
}

static void test_kt_published(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    char p[512];
    vmm_open_water ow;
    vmm_err err;
    double kt[3], se[3], rms;
    int k;
    (void)state;
    NEED_DATA(dir);
    snprintf(p, sizeof p, "%s/open_water_characteristics.csv", dir);
    if (vmm_open_water_read(&ow, p, &err)) {
        print_error("%s\n", err.msg);
        fail();
    }
    assert_int_equal(ow.n, 19);
    assert_int_equal(vmm_kt_fit(kt, se, &rms, ow.J, ow.KT, ow.n, &err), 0);
    for (k = 0; k < 3; k++) {
        print_message("kt%d %.6f (published %.5f)\n", k, kt[k], vmm_kvlcc2_kt_published[k]);
        assert_true(fabs(kt[k] - vmm_kvlcc2_kt_published[k]) < 0.5e-4);
    }
    assert_true(rms < 2e-3);
    vmm_open_water_free(&ow);
}

static void test_wake_tank_estimates(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    vmm_ship s = kvlcc2_ship();
    vmm_wake_fit wf;
    vmm_wake_result wr;
    vmm_err err;
    int f, k;
    (void)state;
    NEED_DATA(dir);
    assert_int_equal(vmm_wake_fit_init(&wf), 0);
    for (f = 0; f < 13; f++) {
        char p[512];
        vmm_run run;
        size_t used;
        snprintf(p, sizeof p, "%s/HSVA_CPMC_KVLCC2_%s.dat", dir, runs13[f]);
        if (vmm_hsva_read(&run, p, &err) || vmm_wake_fit_add_run(&wf, &s, &run, p, &used, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        assert_int_equal(used, run.n);
        vmm_run_free(&run);
    }
    assert_int_equal(vmm_wake_fit_solve(&wr, &wf, &err), 0);
    for (k = 0; k < 4; k++) {
        print_message("C%d pos %.4f (%.4f)  neg %.4f (%.4f)\n", k + 1, wr.c_pos[k],
                      vmm_kvlcc2_wake_pos_published[k], wr.c_neg[k], vmm_kvlcc2_wake_neg_published[k]);
        assert_close(wr.c_pos[k], vmm_kvlcc2_wake_pos_published[k], 0.02, 0.002);
        assert_close(wr.c_neg[k], vmm_kvlcc2_wake_neg_published[k], 0.03, 0.002);
    }
}

/* The wake fit of the brief: from the measured thrust of the runs smoothed here (EKF + RTS with the
 * semi-empirical LVMM and the KVLCC2 first-pass covariances). Required: the published signs and
 * magnitudes of the same order (ratio 0.5..2); observed within 6 %, so 10 % + 0.005 is asserted
 * too, to catch a regression of the filter or the fit. */
static void test_wake_smoothed(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    vmm_ship s = kvlcc2_ship();
    vmm_wake_fit wf;
    vmm_wake_result wr;
    vmm_err err;
    int f, k;
    (void)state;
    NEED_DATA(dir);
    assert_int_equal(vmm_wake_fit_init(&wf), 0);
    for (f = 0; f < 13; f++) {
        char p[512];
        vmm_run run, sm;
        size_t used;
        snprintf(p, sizeof p, "%s/HSVA_CPMC_KVLCC2_%s.dat", dir, runs13[f]);
        if (vmm_hsva_read(&run, p, &err) || vmm_propeller_smooth_run(&sm, &s, &run, p, &err) ||
            vmm_wake_fit_add_run(&wf, &s, &sm, p, &used, &err)) {
            print_error("%s\n", err.msg);
            fail();
        }
        assert_int_equal(sm.n, run.n);
        assert_true(vmm_run_col(&sm, "u_dot") >= 0);
        assert_int_equal(used, run.n);
        vmm_run_free(&run);
        vmm_run_free(&sm);
    }
    assert_int_equal(vmm_wake_fit_solve(&wr, &wf, &err), 0);
    for (k = 0; k < 4; k++) {
        double pp = vmm_kvlcc2_wake_pos_published[k], pn = vmm_kvlcc2_wake_neg_published[k];
        print_message("smoothed: C%d pos %.4f (%.4f)  neg %.4f (%.4f)\n", k + 1, wr.c_pos[k], pp, wr.c_neg[k],
                      pn);
        assert_true(wr.c_pos[k] / pp > 0.5 && wr.c_pos[k] / pp < 2.0);
        assert_true(wr.c_neg[k] / pn > 0.5 && wr.c_neg[k] / pn < 2.0);
        assert_close(wr.c_pos[k], pp, 0.10, 0.005);
        assert_close(wr.c_neg[k], pn, 0.10, 0.005);
    }
}

/* vmm simulate --rev: the rev stays constant and the thrust follows the speed through the
 * propeller model (sec. 5); vmm predict with the same options gives the same turning metrics as
 * the track. Uses data/kvlcc2.ship and data/kvlcc2_mavmm.params only (runs without the data). */
static void test_rev_thrust_follows_speed(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char path[512], buf[4096];
    vmm_ship s = kvlcc2_ship();
    vmm_run tr;
    vmm_err err;
    size_t i;
    int ct, cu, cv, cr, cd, cT, cn, rc;
    double tmin = 1e9, tmax = -1e9, umin = 1e9, worst = 0;
    (void)state;
    snprintf(path, sizeof path, "%s/tc.csv", dir);
    rc = vmm_test_run(buf, sizeof buf,
                      "%s simulate --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                      "--manoeuvre turning:-35 --rev 10.3 --speed 1.18 --rudder-rate 16 --dt 0.1 --out %s",
                      vmm_test_prog(), path);
    if (rc) print_error("%s\n", buf);
    assert_int_equal(rc, 0);
    assert_int_equal(vmm_run_read(&tr, path, &err), 0);
    ct = vmm_run_col(&tr, "time");
    cu = vmm_run_col(&tr, "u");
    cv = vmm_run_col(&tr, "v");
    cr = vmm_run_col(&tr, "r");
    cd = vmm_run_col(&tr, "delta");
    cT = vmm_run_col(&tr, "thrust");
    cn = vmm_run_col(&tr, "rev");
    assert_true(ct >= 0 && cu >= 0 && cv >= 0 && cr >= 0 && cd >= 0 && cT >= 0 && cn >= 0);
    assert_true(tr.n > 100);
    for (i = 0; i < tr.n; i++) {
        vmm_real T;
        double u = VMM_RUN_AT(&tr, i, cu);
        assert_close(VMM_RUN_AT(&tr, i, cn), 10.3, VMM_TOL(1e-12, 1e-6), 0);
        assert_int_equal(vmm_propeller_thrust(&T, NULL, &s, u, VMM_RUN_AT(&tr, i, cv), VMM_RUN_AT(&tr, i, cr),
                                              VMM_RUN_AT(&tr, i, cd), 10.3),
                         VMM_OK);
        if (fabs(VMM_RUN_AT(&tr, i, cT) - (double)T) > worst)
            worst = fabs(VMM_RUN_AT(&tr, i, cT) - (double)T);
        if (VMM_RUN_AT(&tr, i, cT) < tmin) tmin = VMM_RUN_AT(&tr, i, cT);
        if (VMM_RUN_AT(&tr, i, cT) > tmax) tmax = VMM_RUN_AT(&tr, i, cT);
        if (u < umin) umin = u;
    }
    print_message("rev 10.3: u from 1.18 down to %.3f m/s, thrust %.2f..%.2f N, worst |T - T_model| %.2g N\n",
                  umin, tmin, tmax, worst);
    assert_true(worst < VMM_TOL(1e-9, 1e-3));
    assert_true(umin < 0.6);        /* the ship slows in the turn ... */
    assert_true(tmax - tmin > 3.0); /* ... and the thrust changes with it (rev constant) */
    vmm_run_free(&tr);
    rc = vmm_test_run(buf, sizeof buf,
                      "%s predict --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
                      "--manoeuvre turning:-35 --rev 10.3 --speed 1.18 --rudder-rate 16",
                      vmm_test_prog());
    if (rc) print_error("%s\n", buf);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(buf, "tactical_diameter"));
}

/* make kvlcc2 and make report predict under the same conditions: the job's defaults (its printed
 * line), mk/kvlcc2.mk's KVLCC2_PREDICT, the fallbacks of scripts/report.sh and
 * scripts/kvlcc2_best.sh, and the words report.sh prints for them. Runs without the data. */
static void test_prediction_conditions(void **state)
{
    vmm_kvlcc2_opts o;
    char opts[256], line[512], buf[4096], *p;
    const char *dir = vmm_test_tmpdir();
    char path[600];
    FILE *f;
    int rc;
    (void)state;
    vmm_kvlcc2_opts_default(&o);
    snprintf(opts, sizeof opts, "--speed %g --rev %g --rudder-rate %g --integrator %s", o.approach_speed,
             o.rev, o.rudder_rate_deg, o.integrator == VMM_SIM_RK4 ? "rk4" : "cvode");
    snprintf(path, sizeof path, "%s/cond.txt", dir);
    f = fopen(path, "w");
    assert_non_null(f);
    vmm_kvlcc2_conditions_fprint(f, &o);
    fclose(f);
    f = fopen(path, "r");
    assert_non_null(f);
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    assert_non_null(strstr(line, "approach speed 1.18 m/s"));
    assert_non_null(strstr(line, "rudder rate 16 deg/s, integrator cvode"));
    /* the scripts' fallbacks */
    rc = vmm_test_run(buf, sizeof buf,
                      "sed -n 's/^KPRED=${VMM_KVLCC2_PREDICT:-\\(.*\\)}$/\\1/p' scripts/report.sh");
    assert_int_equal(rc, 0);
    if ((p = strchr(buf, '\n'))) *p = 0;
    assert_string_equal(buf, opts);
    rc = vmm_test_run(buf, sizeof buf,
                      "sed -n 's/^PRED=${VMM_KVLCC2_PREDICT:-\\(.*\\)}$/\\1/p' scripts/kvlcc2_best.sh");
    assert_int_equal(rc, 0);
    if ((p = strchr(buf, '\n'))) *p = 0;
    assert_string_equal(buf, opts);
    /* mk/kvlcc2.mk's defaults */
    rc = vmm_test_run(buf, sizeof buf,
                      "sed -n 's/^KVLCC2_\\(SPEED\\|REV\\|RUDDER_RATE\\|INTEGRATOR\\) ?= //p' mk/kvlcc2.mk "
                      "| tr '\\n' ' '");
    assert_int_equal(rc, 0);
    snprintf(line + 256, 256, "%g %g %g %s ", o.approach_speed, o.rev, o.rudder_rate_deg,
             o.integrator == VMM_SIM_RK4 ? "rk4" : "cvode");
    assert_string_equal(buf, line + 256);
    /* report.sh's words for them: the job's line */
    f = fopen(path, "r");
    assert_non_null(fgets(line, sizeof line, f));
    fclose(f);
    rc = vmm_test_run(buf, sizeof buf,
                      "sh -c \"$(sed -n '/^kvlcc2_conditions() {/,/^}/p' scripts/report.sh); "
                      "kvlcc2_conditions %s\"",
                      opts);
    assert_int_equal(rc, 0);
    if ((p = strchr(buf, '\n'))) *p = 0;
    assert_string_equal(buf, line);
}

/* One job result shared by the tests below (the job takes ~2 s, ~5 s under ASan). */
static vmm_kvlcc2_result *job1;
static char job1_dir[512];

static int run_job(vmm_kvlcc2_result *res, const char *out_dir)
{
    vmm_kvlcc2_opts o;
    vmm_err err;
    vmm_kvlcc2_opts_default(&o);
    o.data_dir = vmm_test_kvlcc2_dir();
    o.out_dir = out_dir;
    setenv("SOURCE_DATE_EPOCH", "1700000000", 1); /* the provenance's date: the files compare equal */
    if (vmm_kvlcc2_run(res, &o, NULL, &err)) {
        print_error("%s\n", err.msg);
        return -1;
    }
    return 0;
}

/*
 * The bound: the validation RMSE of the model trained on the 12 other runs must be below
 * 1.5 times the RMSE of the published MAVMM (method sec. 14, data/kvlcc2_mavmm.params with the
 * published propeller model) replaying the same run Z_35_05 with the same controls from the same
 * state, and below 2 L. Why: the published model was identified from all 13 runs, Z_35_05
 * included, so it is an optimistic reference for a holdout; Z_35_05 is the largest-rudder run,
 * so the training model extrapolates (the sec. 10 split puts the largest runs in test). Measured
 * (replayed from the run's first row as recorded, as vmm cv does): 10.62 m (1.52 L) against the
 * published 7.96 m (1.14 L), ratio 1.33. The final model (all 13 runs, like the published one)
 * must do as well as the published one within 10 % (measured 7.95 m).
 */
static void test_job(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    vmm_kvlcc2_result *r;
    const vmm_model *m, *pub;
    double L;
    int d;
    size_t k;
    (void)state;
    NEED_DATA(dir);
    NEED_DOUBLE();
    job1 = malloc(sizeof *job1);
    assert_non_null(job1);
    snprintf(job1_dir, sizeof job1_dir, "%s/job1", vmm_test_tmpdir());
    assert_int_equal(run_job(job1, job1_dir), 0);
    r = job1;
    L = (double)r->ship_final.L;
    print_message("validation RMSE: training model %.3f m, published %.3f m, final %.3f m (L %.1f m)\n",
                  r->rmse_val, r->rmse_val_ref, r->rmse_val_final, L);
    assert_true(r->have_published);
    assert_true(r->rmse_val < 1.5 * r->rmse_val_ref);
    assert_true(r->rmse_val < 2.0 * L);
    assert_true(r->rmse_val_final < 1.1 * r->rmse_val_ref);
    /* the propeller model used */
    for (k = 0; k < 3; k++) assert_true(fabs(r->kt[k] - vmm_kvlcc2_kt_published[k]) < 0.5e-4);
    /* coefficients: the published signs; sway and yaw within 25 %, surge within a factor 3
       (X_u, X_uu are nearly collinear, sec. 2: their sum within 5 %) */
    m = &r->final;
    pub = &r->published;
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(m, (vmm_dof)d), *pc = vmm_model_coef_c(pub, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(m, (vmm_dof)d); k++) {
            char name[VMM_NAME_MAX];
            double ratio = (double)c[k] / (double)pc[k];
            vmm_model_term_name(name, sizeof name, m, (vmm_dof)d, k);
            print_message("  %-14s %10.3f  published %10.3f  ratio %5.2f\n", name, 1000 * (double)c[k],
                          1000 * (double)pc[k], ratio);
            assert_true(ratio > 0);
            if (d == 0) assert_true(ratio > 1.0 / 3 && ratio < 3);
            else assert_true(ratio > 0.75 && ratio < 1.25);
        }
    }
    assert_close(m->X[0] + m->X[1], pub->X[0] + pub->X[1], 0.05, 0);
    /* predictions: the published model's within 3 %, IMO pass */
    {
        const vmm_metrics *a[6] = {&r->turn_port[0], &r->turn_stbd[0], &r->zz10_port[0],
                                   &r->zz10_stbd[0], &r->zz20_port[0], &r->zz20_stbd[0]};
        const vmm_metrics *b[6] = {&r->turn_port[1], &r->turn_stbd[1], &r->zz10_port[1],
                                   &r->zz10_stbd[1], &r->zz20_port[1], &r->zz20_stbd[1]};
        int i;
        for (i = 0; i < 6; i++) {
            assert_int_equal(a[i]->imo, VMM_IMO_PASS);
            if (i < 2) {
                assert_close(a[i]->advance, b[i]->advance, 0.03, 0);
                assert_close(a[i]->tactical_diameter, b[i]->tactical_diameter, 0.03, 0);
                assert_true(a[i]->advance > 2.5 * L && a[i]->advance < 3.5 * L);
            } else {
                assert_close(a[i]->first_overshoot, b[i]->first_overshoot, 0.05, 0.2);
                assert_close(a[i]->second_overshoot, b[i]->second_overshoot, 0.05, 0.2);
            }
        }
    }
    /* the files read back */
    {
        char p[600], q[600];
        vmm_ship s;
        vmm_model back;
        vmm_err err;
        snprintf(p, sizeof p, "%s/kvlcc2.ship", job1_dir);
        snprintf(q, sizeof q, "%s/mavmm.params", job1_dir);
        assert_int_equal(vmm_ship_read(&s, p, &err), 0);
        assert_int_equal(s.has_propeller, 1);
        assert_close(s.wake_pos[2], r->wake_final.c_pos[2], 1e-12, 0);
        assert_int_equal(vmm_params_read(&back, &s, q, &err), 0);
        assert_close(back.N[0], m->N[0], 1e-12, 0);
        assert_close(back.X[5], 0.755, 1e-12, 0); /* Xthrust fixed */
        /* the provenance comments, as vmm identify writes them */
        assert_int_equal(vmm_params_thrust_provenance(q), 1);
        snprintf(q, sizeof q, "%s/train_mavmm.params", job1_dir);
        assert_int_equal(vmm_params_thrust_provenance(q), 1);
    }
}

static int file_equal(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int ca, cb, same = fa && fb;
    while (same) {
        ca = getc(fa);
        cb = getc(fb);
        if (ca != cb) same = 0;
        if (ca == EOF || cb == EOF) break;
    }
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return same;
}

/* Identification is deterministic: a second job writes byte-identical files. Plain suite only
 * (VMM_TEST_SAN): the second job runs the first one's path again, which test_job has run under
 * the sanitizers already. */
static void test_deterministic(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    static const char *const files[] = {"mavmm.params", "kvlcc2.ship", "train_mavmm.params", "train.ship"};
    vmm_kvlcc2_result *r2;
    char d2[512];
    int i;
    (void)state;
    NEED_DATA(dir);
    NEED_DOUBLE();
    if (VMM_TEST_SAN) {
        print_message("skipped under the sanitizers: test_job ran the job's path\n");
        skip();
    }
    assert_non_null(job1);
    r2 = malloc(sizeof *r2);
    assert_non_null(r2);
    snprintf(d2, sizeof d2, "%s/job2", vmm_test_tmpdir());
    assert_int_equal(run_job(r2, d2), 0);
    for (i = 0; i < 4; i++) {
        char a[600], b[600];
        snprintf(a, sizeof a, "%s/%s", job1_dir, files[i]);
        snprintf(b, sizeof b, "%s/%s", d2, files[i]);
        if (!file_equal(a, b)) print_error("%s and %s differ\n", a, b);
        assert_true(file_equal(a, b));
    }
    assert_true(r2->rmse_val == job1->rmse_val);
    free(r2);
}

/* The KVLCC2 zigzags' mirror pattern (data/kvlcc2/hsva: Z_10_10_P / _S first overshoots 9.69 /
 * 9.69 deg, second 17.82 / 20.54; Z_20_10_P / _S 11.97 / 11.71 and 13.87 / 15.62: the second
 * overshoot of the starboard-first run, to port, is the larger, the first ones nearly equal) is
 * the reference: make kvlcc2's recommended procedure (scripts/kvlcc2_best.sh, on the 13 runs
 * converted as make kvlcc2 does) converges without a sign change, meets the captive target (Y', N' <= 0.10),
 * identifies N_rr negative (a turn to port at either yaw rate: the larger port overshoots),
 * keeps N_vv within the captive drift tests' bound (their even part in beta at delta = 0 is
 * flat, +3..5e-5 from 4 to 30 deg as at 0: |N_vv| < 1e-4; the heading weight without the
 * output error's captive weight gives -4.9e-4), and its in-sample 10/10 and 20/10 mirror
 * zigzags split the second overshoots the measured way by more than 0.5 deg and more than the
 * first ones (the procedure without the even terms: 0.01 and 0.12 deg, measured). Plain suite
 * only (VMM_TEST_SAN: the output error's time). */
static void test_best_procedure(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    char *buf, p[600];
    double os[4][2];
    vmm_ship s;
    vmm_model m;
    vmm_err err;
    vmm_dof d;
    size_t k;
    int rc, i;
    (void)state;
    NEED_DATA(dir);
    NEED_DOUBLE();
    if (VMM_TEST_SAN) {
        print_message("skipped under the sanitizers: the output error takes minutes there\n");
        skip();
    }
    assert_non_null(job1);
    buf = malloc(65536); /* after the skips: a skipped test leaks nothing */
    assert_non_null(buf);
    rc = vmm_test_run(
        buf, 65536,
        "K='%s' VMM='%s' D='%s' CAP=data/kvlcc2/captive/captive.csv "
        "OW=data/kvlcc2/captive/open_water_characteristics_captive.csv sh -c '"
        "for f in $D/HSVA_CPMC_KVLCC2_Z_*.dat; do r=${f##*KVLCC2_}; "
        "$VMM convert --from hsva $f --out $K/${r%%.dat}.csv >/dev/null 2>&1 || exit 4; done; "
        "eval \"$(sed -n \"/^MAVMM=/p;/^XF=/p;/^HYB=/p;/^BASE=/p;/^EVB=/p;/^BEST=/p;/^BEST_NAME=/p\" "
        "scripts/kvlcc2_best.sh)\"; "
        "grep -q \"^$BEST_NAME|\" scripts/kvlcc2_cv.sh || { echo no cv candidate $BEST_NAME; exit 3; }; "
        "eval \"$VMM identify --ship $K/kvlcc2.ship $BEST $(ls $K/Z_*.csv | tr \"\\n\" \" \") "
        "--out $K/best.params\" 2>&1 | grep \"converged\\|sign change\"; "
        "$VMM captive --ship $K/kvlcc2.ship --params $K/best.params $CAP --open-water $OW --no-table'",
        job1_dir, vmm_test_prog(), dir);
    print_message("%s", buf);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(buf, "output-error converged 1"));
    assert_non_null(strstr(buf, "sign changes 0"));
    {
        const char *y = strstr(buf, "rms_error_Y_rel "), *n = strstr(buf, "rms_error_N_rel ");
        assert_non_null(y);
        assert_non_null(n);
        assert_true(strtod(y + 16, NULL) <= 0.10);
        assert_true(strtod(n + 16, NULL) <= 0.10);
    }
    snprintf(p, sizeof p, "%s/kvlcc2.ship", job1_dir);
    assert_int_equal(vmm_ship_read(&s, p, &err), 0);
    snprintf(p, sizeof p, "%s/best.params", job1_dir);
    if (vmm_params_read(&m, &s, p, &err)) fail_msg("%s", err.msg);
    assert_int_equal(vmm_model_find_term(&m, "Nrr", &d, &k), VMM_OK);
    print_message("best.params: Nrr %.4g (se %.2g)\n", (double)m.N[k], (double)m.seN[k]);
    assert_true(m.N[k] < 0 && -m.N[k] > 3 * m.seN[k]);
    assert_int_equal(vmm_model_find_term(&m, "Nvv", &d, &k), VMM_OK);
    print_message("best.params: Nvv %.4g (se %.2g)\n", (double)m.N[k], (double)m.seN[k]);
    assert_true(fabs((double)m.N[k]) < 1e-4);
    for (i = 0; i < 4; i++) {
        static const char *const man[4] = {"zigzag:10/10", "zigzag:-10/10", "zigzag:20/10", "zigzag:-20/10"};
        const char *a, *b;
        rc = vmm_test_run(
            buf, 65536,
            "%s predict --ship %s/kvlcc2.ship --params %s --manoeuvre %s --speed 1.18 --rev 10.3 "
            "--rudder-rate 16",
            vmm_test_prog(), job1_dir, p, man[i]);
        assert_int_equal(rc, 0);
        a = strstr(buf, "first_overshoot "); /* not first_overshoot_limit */
        b = strstr(buf, "second_overshoot ");
        assert_non_null(a);
        assert_non_null(b);
        os[i][0] = strtod(a + 16, NULL);
        os[i][1] = strtod(b + 17, NULL);
        print_message("  %-14s %.2f / %.2f deg\n", man[i], os[i][0], os[i][1]);
    }
    for (i = 0; i < 4; i += 2) {
        const double d1 = os[i + 1][0] - os[i][0], d2 = os[i + 1][1] - os[i][1];
        assert_true(d2 > 0.5);
        assert_true(d2 > fabs(d1));
    }
    free(buf);
}

/* The value after "NAME " at the start of a line of out, or NAN. */
static double out_value(const char *out, const char *name)
{
    const size_t n = strlen(name);
    const char *p = out;
    while ((p = strstr(p, name)) != NULL) {
        if ((p == out || p[-1] == '\n') && p[n] == ' ') return strtod(p + n + 1, NULL);
        p += n;
    }
    return NAN;
}

/* The acceptance of the recommended procedure, against the measured HSVA zigzags: leave one run
 * out over the 13 (vmm cv, make kvlcc2's procedure of scripts/kvlcc2_best.sh, the measured
 * reaction), every held-out first and second overshoot within 1.5 deg of the measured one, the
 * held-out Z_35_05 within 8 m, and the output error no worse than the same procedure's
 * regression alone (the procedure up to --output-error) on the overshoot error, the median
 * position RMSE and Z_35_05. Plain suite only (VMM_TEST_SAN: the 13 output errors' time). */
static void test_best_procedure_cv(void **state)
{
    const char *dir = vmm_test_kvlcc2_dir();
    char *buf, *reg;
    double os, med, z35, os_r, med_r, z35_r;
    int rc;
    (void)state;
    NEED_DATA(dir);
    NEED_DOUBLE();
    if (VMM_TEST_SAN) {
        print_message("skipped under the sanitizers: 13 output errors take minutes there\n");
        skip();
    }
    assert_non_null(job1);
    buf = malloc(65536);
    reg = malloc(65536);
    assert_non_null(buf);
    assert_non_null(reg);
    for (rc = 0; rc < 2; rc++) {
        /* rc 0: the procedure; 1: its regression alone (BEST up to --output-error) */
        int r = vmm_test_run(
            rc ? reg : buf, 65536,
            "K='%s' VMM='%s' D='%s' CAP=data/kvlcc2/captive/captive.csv "
            "OW=data/kvlcc2/captive/open_water_characteristics_captive.csv sh -c '"
            "for f in $D/HSVA_CPMC_KVLCC2_Z_*.dat; do r=${f##*KVLCC2_}; "
            "$VMM convert --from hsva $f --out $K/${r%%.dat}.csv >/dev/null 2>&1 || exit 4; done; "
            "eval \"$(sed -n \"/^MAVMM=/p;/^XF=/p;/^HYB=/p;/^BASE=/p;/^EVB=/p;/^BEST=/p\" "
            "scripts/kvlcc2_best.sh)\"; %s"
            "eval \"$VMM cv --ship $K/kvlcc2.ship $BEST $(ls $K/Z_*.csv | tr \"\\n\" \" \") "
            "--out $K/cv_best.params\" 2>/dev/null'",
            job1_dir, vmm_test_prog(), dir, rc ? "BEST=${BEST%% --output-error*}; " : "");
        assert_int_equal(r, 0);
    }
    os = out_value(buf, "cv_overshoot_max_error_deg");
    med = out_value(buf, "cv_position_rmse_median_m");
    os_r = out_value(reg, "cv_overshoot_max_error_deg");
    med_r = out_value(reg, "cv_position_rmse_median_m");
    {
        const char *a = strstr(buf, "Z_35_05.csv "), *b = strstr(reg, "Z_35_05.csv ");
        assert_non_null(a);
        assert_non_null(b);
        z35 = strtod(a + 12, NULL);
        z35_r = strtod(b + 12, NULL);
    }
    print_message("held out: overshoot error %.3f deg (regression %.3f), median RMSE %.3f m (%.3f), "
                  "Z_35_05 %.3f m (%.3f)\n", os, os_r, med, med_r, z35, z35_r);
    assert_true(out_value(buf, "cv_folds_failed") == 0);
    assert_true(out_value(buf, "cv_folds") == 13);
    assert_true(os <= 1.5);
    assert_true(z35 <= 8.0);
    assert_true(os <= os_r);
    assert_true(med <= med_r);
    assert_true(z35 <= z35_r);
    free(buf);
    free(reg);
}

static void test_job_absent_data(void **state)
{
    vmm_kvlcc2_opts o;
    vmm_kvlcc2_result *r = malloc(sizeof *r);
    vmm_err err;
    (void)state;
    assert_non_null(r);
    vmm_kvlcc2_opts_default(&o);
    o.data_dir = "/nonexistent/kvlcc2_hsva";
    assert_int_equal(vmm_kvlcc2_run(r, &o, NULL, &err), -1);
    assert_non_null(strstr(err.msg, "KVLCC2 data not found"));
    assert_non_null(strstr(err.msg, "/nonexistent/kvlcc2_hsva"));
    free(r);
}

static int teardown(void **state)
{
    (void)state;
    free(job1);
    job1 = NULL;
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kt_published),
        cmocka_unit_test(test_wake_tank_estimates),
        cmocka_unit_test(test_wake_smoothed),
        cmocka_unit_test(test_rev_thrust_follows_speed),
        cmocka_unit_test(test_prediction_conditions),
        cmocka_unit_test(test_job_absent_data),
        cmocka_unit_test(test_job),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_best_procedure),
        cmocka_unit_test(test_best_procedure_cv),
    };
    return cmocka_run_group_tests(tests, NULL, teardown);
}
