/* The identification procedure (vmm/host/identify.h) against the truth model that generated
 * the data: noise-free simulated positions through EKF + RTS, the noisy data/wpcc_sim
 * campaign, the collinearity report, Monte Carlo draws and the command line. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/collinearity.h"
#include "vmm/host/identify.h"
#include "vmm/host/montecarlo.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/rng.h"

#define DEG VMM_DEG_D

#include "wpcc_truth.h"

/* A manoeuvre of the truth model, sampled at 100 Hz, positions only kept exact (noise-free). */
static void simulate(vmm_run *track, vmm_manoeuvre_kind kind, double rudder, double trigger, double duration)
{
    vmm_test_simulate(track, &ship, &truth, kind, rudder, trigger, duration, 0.01);
}

/* A pull-out: rudder 20 deg at the rudder rate, held 25 s, back to 0, 35 s more (replayed
 * controls of the truth model). */
static void simulate_pullout(vmm_run *track)
{
    vmm_system sys;
    vmm_manoeuvre m;
    vmm_run ctl;
    vmm_err err = VMM_ERR_INIT;
    double rate = ship.rudder_rate * DEG, t, thrust;
    static const char *cols[] = {"time", "x0", "y0", "psi", "u", "v", "r", "delta", "thrust"};
    size_t j;
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    if (vmm_approach_solve(&thrust, &sys, ship.speed, &err)) fail_msg("%s", err.msg);
    vmm_run_init(&ctl);
    for (j = 0; j < 9; j++) assert_true(vmm_run_add_col(&ctl, cols[j]) == (int)j);
    for (t = 0; t <= 60.0 + 1e-9; t += 0.01) {
        double d = t < 25 ? fmin(rate * t, 20 * DEG) : fmax(20 * DEG - rate * (t - 25), 0.0);
        double row[9] = {t, 0, 0, 0, ship.speed, 0, 0, d, thrust};
        assert_true(vmm_run_append(&ctl, row) == 0);
    }
    vmm_manoeuvre_default(&m, &ship);
    m.kind = VMM_MAN_REPLAY;
    m.replay = &ctl;
    m.replay_name = "pull-out controls";
    vmm_run_init(track);
    if (vmm_manoeuvre_run(NULL, track, &sys, &m, NULL, NULL, &err)) fail_msg("%s", err.msg);
    vmm_run_free(&ctl);
}

static void truth_turning(vmm_metrics *met, const vmm_model *model)
{
    vmm_system sys;
    vmm_manoeuvre m;
    vmm_err err = VMM_ERR_INIT;
    assert_int_equal(vmm_system_init(&sys, &ship, model, VMM_THRUST_GIVEN), VMM_OK);
    vmm_manoeuvre_default(&m, &ship);
    m.kind = VMM_MAN_TURNING;
    m.rudder = 35 * DEG;
    if (vmm_predict_manoeuvre(met, &sys, &m, NULL, NULL, &err)) fail_msg("%s", err.msg);
}

static double coef(const vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    assert_int_equal(vmm_model_find_term(m, name, &d, &k), VMM_OK);
    return (double)vmm_model_coef_c(m, d)[k];
}

static void print_comparison(const vmm_model *est)
{
    int d;
    size_t k;
    for (d = 0; d < 3; d++)
        for (k = 0; k < vmm_model_nterms(&truth, (vmm_dof)d); k++) {
            char name[VMM_NAME_MAX];
            vmm_model_term_name(name, sizeof name, &truth, (vmm_dof)d, k);
            print_message("  %-14s truth %10.4f  identified %10.4f (x1000)\n", name,
                          1000 * (double)vmm_model_coef_c(&truth, (vmm_dof)d)[k],
                          1000 * (double)vmm_model_coef_c(est, (vmm_dof)d)[k]);
        }
}

/* ---------- rudder delay ----------
 * Noise-free zigzags and a pull-out of the truth model with rudder_delay 0.3 s (the tracks
 * record the commanded rudder): identified with --rudder-delay 0.3 the rudder and yaw terms
 * come back within 5 %; identified with 0, Yr and Nr are off by 70-90 %. */
static void simulate_delayed(vmm_run *track, const vmm_model *model, double rudder, double trigger)
{
    vmm_test_simulate(track, &ship, model, VMM_MAN_ZIGZAG, rudder, trigger, -1, 0.01);
}

/* largest relative error of the sway, yaw and rudder terms against the truth */
static double delay_fit_error(const vmm_model *est)
{
    static const char *const names[] = {"Yv", "Yr", "Nr", "Ndelta"}; /* N_v ~ 0: no relative error */
    double e = 0;
    size_t i;
    for (i = 0; i < sizeof names / sizeof names[0]; i++) {
        double a = coef(&truth, names[i]), b = coef(est, names[i]);
        double r = fabs(b - a) / fabs(a);
        print_message("  %-7s truth %9.4f identified %9.4f (x1000) %+.2f %%\n", names[i], 1000 * a, 1000 * b,
                      100 * (b / a - 1));
        if (r > e) e = r;
    }
    return e;
}

static void test_rudder_delay_identify(void **state)
{
    vmm_model dtruth;
    vmm_run tr[4];
    const vmm_run *rp[4];
    const char *names[4] = {"zigzag 10/10", "zigzag -10/10", "zigzag 20/20", "zigzag -20/20"};
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_err err = VMM_ERR_INIT;
    double e_right, e_wrong;
    int i;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    dtruth = truth;
    dtruth.rudder_delay = 0.3;
    simulate_delayed(&tr[0], &dtruth, 10, 10);
    simulate_delayed(&tr[1], &dtruth, -10, 10);
    simulate_delayed(&tr[2], &dtruth, 20, 20);
    simulate_delayed(&tr[3], &dtruth, -20, 20);
    for (i = 0; i < 4; i++) rp[i] = &tr[i];
    vmm_identify_opts_default(&o);
    vmm_identify_result_init(res);
    o.rudder_delay = 0.3;
    if (vmm_identify(res, &ship, rp, names, 4, &o, &err)) fail_msg("%s", err.msg);
    print_message("identified with rudder_delay 0.3 s:\n");
    e_right = delay_fit_error(&res->model);
    assert_close((double)res->model.rudder_delay, 0.3, 0, 0);
    o.rudder_delay = 0;
    if (vmm_identify(res, &ship, rp, names, 4, &o, &err)) fail_msg("%s", err.msg);
    print_message("identified with rudder_delay 0 s:\n");
    e_wrong = delay_fit_error(&res->model);
    print_message("max relative error of Yv Yr Nr Ndelta: %.4f with the true delay, %.4f without\n", e_right,
                  e_wrong);
    /* 4 % is the noise-free zigzag-only pipeline's own accuracy on Yr (no pull-out here) */
    assert_true(e_right < 0.05);
    assert_true(e_wrong > 0.5);
    vmm_identify_result_free(res);
    free(res);
    for (i = 0; i < 4; i++) vmm_run_free(&tr[i]);
}

/* vmm_run_delay_rudder: delta(t_k - T) interpolated by hand on an uneven time grid, the first
 * T seconds at the first value, T = 0 unchanged, T < 0 refused. */
static void test_rudder_delay_controls(void **state)
{
    static const double tt[6] = {0, 0.1, 0.25, 0.3, 0.5, 0.9};
    static const char *cols[] = {"time", "delta"};
    vmm_run run;
    vmm_controls c[6];
    vmm_err err = VMM_ERR_INIT;
    double want[6];
    vmm_real before[6];
    size_t k;
    (void)state;
    vmm_run_init(&run);
    for (k = 0; k < 2; k++) assert_true(vmm_run_add_col(&run, cols[k]) == (int)k);
    for (k = 0; k < 6; k++) {
        double row[2] = {tt[k], tt[k] * tt[k]};
        assert_true(vmm_run_append(&run, row) == 0);
        c[k].delta = (vmm_real)row[1];
        c[k].thrust = c[k].rev = 0;
    }
    /* T = 0.2: t - T = -0.2, -0.1, 0.05, 0.1, 0.3, 0.7 */
    want[0] = 0;
    want[1] = 0;
    want[2] = 0.5 * 0.01;                       /* halfway 0 .. 0.1 */
    want[3] = 0.01;                             /* at 0.1 */
    want[4] = 0.09;                             /* at 0.3 */
    want[5] = 0.25 + (0.81 - 0.25) * 0.2 / 0.4; /* halfway 0.5 .. 0.9 */
    assert_int_equal(vmm_run_delay_rudder(c, &run, "r.csv", 0.2, &err), 0);
    for (k = 0; k < 6; k++) assert_close((double)c[k].delta, want[k], 0, VMM_TOL(1e-15, 1e-7));
    for (k = 0; k < 6; k++) before[k] = c[k].delta;
    assert_int_equal(vmm_run_delay_rudder(c, &run, "r.csv", 0, &err), 0);
    for (k = 0; k < 6; k++) assert_true(c[k].delta == before[k]);
    assert_int_equal(vmm_run_delay_rudder(c, &run, "r.csv", -0.1, &err), -1);
    assert_non_null(strstr(err.msg, "r.csv"));
    vmm_run_free(&run);
}

/* The parameter file's rudder_delay line: written when nonzero, read back, and bad values
 * refused with file:line:column. */
static void test_rudder_delay_params(void **state)
{
    vmm_model m, back;
    vmm_err err = VMM_ERR_INIT;
    char *buf = NULL;
    size_t len = 0;
    FILE *f;
    static const char *const bad[] = {"model mavmm\nrudder_delay -0.1\n", "model mavmm\nrudder_delay abc\n",
                                      "model mavmm\nrudder_delay 5.5\n", "model mavmm\nrudder_delay\n",
                                      "model mavmm\nrudder_delay 0.2\nrudder_delay 0.3\n"};
    static const char *const why[] = {
        "p.params:2:14: field 'rudder_delay'", "p.params:2:14: field 'rudder_delay'",
        "p.params:2:14: field 'rudder_delay'", "p.params:2: field 'rudder_delay'",
        "p.params:3: field 'rudder_delay': duplicate"};
    size_t i;
    (void)state;
    load_truth();
    m = truth;
    m.rudder_delay = (vmm_real)0.25; /* exact in float too */
    f = open_memstream(&buf, &len);
    assert_non_null(f);
    assert_int_equal(vmm_params_fprint(f, &m), 0);
    fclose(f);
    assert_non_null(strstr(buf, "\nrudder_delay 0.25\n"));
    if (vmm_params_parse(&back, &ship, buf, len, "w.params", &err)) fail_msg("%s", err.msg);
    assert_true(back.rudder_delay == m.rudder_delay);
    assert_true(back.Nrdot == m.Nrdot);
    free(buf);
    /* 0 (the default) writes no line and reads back as 0 */
    buf = NULL;
    f = open_memstream(&buf, &len);
    assert_non_null(f);
    assert_int_equal(vmm_params_fprint(f, &truth), 0);
    fclose(f);
    assert_null(strstr(buf, "rudder_delay"));
    if (vmm_params_parse(&back, &ship, buf, len, "w.params", &err)) fail_msg("%s", err.msg);
    assert_true(back.rudder_delay == 0);
    free(buf);
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(vmm_params_parse(&back, &ship, bad[i], strlen(bad[i]), "p.params", &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, why[i]));
    }
}

/* Noise-free positions of zigzags and a pull-out through EKF + RTS and two passes: the
 * identified MAVMM predicts the 35 deg turning circle's tactical diameter within 0.5 %. */
static void test_pipeline_noise_free(void **state)
{
    vmm_run tr[5];
    const vmm_run *rp[5];
    const char *names[5] = {"zigzag 10/10", "zigzag -10/10", "zigzag 20/20", "zigzag -20/20", "pull-out"};
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_metrics mt, me;
    vmm_err err = VMM_ERR_INIT;
    int i;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    simulate(&tr[0], VMM_MAN_ZIGZAG, 10, 10, 0);
    simulate(&tr[1], VMM_MAN_ZIGZAG, -10, 10, 0);
    simulate(&tr[2], VMM_MAN_ZIGZAG, 20, 20, 0);
    simulate(&tr[3], VMM_MAN_ZIGZAG, -20, 20, 0);
    simulate_pullout(&tr[4]);
    for (i = 0; i < 5; i++) rp[i] = &tr[i];
    vmm_identify_opts_default(&o);
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, rp, names, 5, &o, &err)) fail_msg("%s", err.msg);
    print_comparison(&res->model);
    truth_turning(&mt, &truth);
    truth_turning(&me, &res->model);
    print_message("noise-free pipeline: tactical diameter %.4f m (truth %.4f m, %+.3f %%), advance %.4f m "
                  "(truth %.4f m, %+.3f %%)\n",
                  me.tactical_diameter, mt.tactical_diameter,
                  100 * (me.tactical_diameter / mt.tactical_diameter - 1), me.advance, mt.advance,
                  100 * (me.advance / mt.advance - 1));
    assert_close(me.tactical_diameter, mt.tactical_diameter, 0.005, 0);
    assert_true(res->nsamples > 10000);
    print_message("force R^2: X %.6f Y %.6f N %.6f\n", res->r2[0], res->r2[1], res->r2[2]);
    assert_true(res->r2[0] > 0.9 && res->r2[1] > 0.9 && res->r2[2] > 0.9);
    /* the regression without its sample table (each sample's forces and monomials computed again
       where they are needed, vmm_invdyn_residual for the residuals): the same coefficients,
       standard errors and R^2, bit for bit, for the target (= the identification's last
       regression) and for the AVMM dropping collinear features (solved more than once) */
    {
        vmm_model init, m1, m2;
        vmm_lsq_result *g1 = malloc(3 * sizeof *g1), *g2 = malloc(3 * sizeof *g2);
        vmm_regress_extra ex;
        double q1[3], q2[3];
        char n1[256], n2[256];
        int kk, d;
        assert_non_null(g1);
        assert_non_null(g2);
        assert_int_equal(vmm_brix(&init, &ship, VMM_XUDOT_PUBLISHED), VMM_OK);
        for (kk = 0; kk < 2; kk++) {
            const vmm_model_kind kind = kk ? VMM_AVMM : VMM_MAVMM;
            memset(&ex, 0, sizeof ex);
            if (vmm_identify_regress_x(&m1, g1, q1, NULL, NULL, &ship, kind, &init, VMM_THRUST_GIVEN,
                                       res->data, res->nruns, 0, kk, n1, sizeof n1, &ex, &err))
                fail_msg("%s", err.msg);
            ex.table_max = 1;
            if (vmm_identify_regress_x(&m2, g2, q2, NULL, NULL, &ship, kind, &init, VMM_THRUST_GIVEN,
                                       res->data, res->nruns, 0, kk, n2, sizeof n2, &ex, &err))
                fail_msg("%s", err.msg);
            assert_string_equal(n1, n2);
            for (d = 0; d < 3; d++) {
                const size_t nt = vmm_model_nterms(&m1, (vmm_dof)d);
                assert_memory_equal(vmm_model_coef_c(&m1, (vmm_dof)d), vmm_model_coef_c(&m2, (vmm_dof)d),
                                    nt * sizeof(vmm_real));
                assert_memory_equal(vmm_model_se_c(&m1, (vmm_dof)d), vmm_model_se_c(&m2, (vmm_dof)d),
                                    nt * sizeof(vmm_real));
                assert_true(q1[d] == q2[d]);
                if (kk == 0) {
                    assert_memory_equal(vmm_model_coef_c(&m1, (vmm_dof)d),
                                        vmm_model_coef_c(&res->model, (vmm_dof)d), nt * sizeof(vmm_real));
                    assert_true(q1[d] == res->r2[d]);
                }
            }
            print_message("%s regression with and without the sample table: the same bits (dropped: %s)\n",
                          vmm_model_kind_name(kind), n1[0] ? n1 : "none");
        }
        /* the regression accumulates the Y and N rows once (the union of their columns) and
           takes each dof's normal equations from it: the same coefficients, bit for bit, as
           the core's one accumulator per dof fed one sample at a time (vmm_invdyn_reg_add) */
        {
            vmm_model tmpl, m3;
            vmm_system *sys = malloc(sizeof *sys);
            vmm_invdyn_reg *id = malloc(sizeof *id);
            size_t r, k, ngood = 0;
            assert_non_null(sys);
            assert_non_null(id);
            memset(&ex, 0, sizeof ex);
            if (vmm_identify_regress_x(&m1, g1, NULL, NULL, NULL, &ship, VMM_MAVMM, &init, VMM_THRUST_GIVEN,
                                       res->data, res->nruns, 0, 0, NULL, 0, &ex, &err))
                fail_msg("%s", err.msg);
            assert_int_equal(vmm_model_init(&tmpl, VMM_MAVMM, &ship), VMM_OK);
            vmm_model_copy_added_masses(&tmpl, &init);
            assert_int_equal(vmm_identify_structural_reduce(&tmpl, NULL, 0), 0);
            assert_int_equal(vmm_system_init(sys, &ship, &tmpl, VMM_THRUST_GIVEN), VMM_OK);
            assert_int_equal(vmm_invdyn_reg_init(id, sys), VMM_OK);
            assert_true(id->ntied > 0 && id->nfree[VMM_DOF_Y] > 0); /* Y's tied columns are N's features */
            for (r = 0; r < res->nruns; r++)
                for (k = 0; k < res->data[r].n; k++)
                    if (vmm_invdyn_reg_add(id, VMM_STATE_AT(res->data[r].x, k),
                                           VMM_ACC_AT(res->data[r].acc, k), &res->data[r].c[k]) == VMM_OK)
                        ngood++;
            assert_true(ngood > 10000);
            assert_int_equal(vmm_invdyn_reg_solve(&m3, g2, NULL, id, 0), VMM_OK);
            for (d = 0; d < 3; d++)
                assert_memory_equal(vmm_model_coef_c(&m1, (vmm_dof)d), vmm_model_coef_c(&m3, (vmm_dof)d),
                                    vmm_model_nterms(&m1, (vmm_dof)d) * sizeof(vmm_real));
            print_message("MAVMM regression against one accumulator per dof: the same coefficients "
                          "(%zu samples)\n",
                          ngood);
            free(sys);
            free(id);
        }
        free(g1);
        free(g2);
    }
    /* the collinearity report runs and CHOLMOD agrees with the dense Cholesky */
    {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        double diff;
        const char *p;
        assert_non_null(f);
        if (vmm_collinearity_report(f, res, &ship, VMM_THRUST_GIVEN, 0, &err)) fail_msg("%s", err.msg);
        fclose(f);
        print_message("%s", buf);
        p = buf;
        for (i = 0; i < 3; i++) {
            p = strstr(p, "max relative difference from the dense solve");
            assert_non_null(p);
            p += strlen("max relative difference from the dense solve");
            diff = strtod(p, NULL);
            assert_true(diff < 1e-8);
        }
        assert_non_null(strstr(buf, "numerical rank 5/5"));
        assert_non_null(strstr(buf, "positive definite"));
        free(buf);
    }
    vmm_identify_result_free(res);
    free(res);
    for (i = 0; i < 5; i++) vmm_run_free(&tr[i]);
}

/* The noisy synthetic campaign data/wpcc_sim (made by `make data` with vmm simulate):
 * identify the MAVMM from the zigzags and the pull-out with opts o; the sums, Y_v and N_delta
 * within 5 % of the truth, X_vr and N_v within tol_weak (see the callers), the 35 deg turning
 * circle's advance and tactical diameter within 2 %. */
static void check_wpcc_sim(const vmm_identify_opts *o, double tol_weak)
{
    static const char *files[] = {"data/wpcc_sim/zigzag_10_10.csv", "data/wpcc_sim/zigzag_-10_10.csv",
                                  "data/wpcc_sim/zigzag_20_20.csv", "data/wpcc_sim/zigzag_-20_20.csv",
                                  "data/wpcc_sim/pullout_20.csv"};
    vmm_run tr[5];
    const vmm_run *rp[5];
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_metrics mt, me;
    vmm_err err = VMM_ERR_INIT;
    int i;
    struct {
        const char *a, *b;
    } sums[] = {{"Xu", "Xuu"}, {"Yr", "Yur"}, {"Nr", "Nur"},   {"Xvr", NULL},
                {"Yv", NULL},  {"Nv", NULL},  {"Ndelta", NULL}};
    load_truth();
    for (i = 0; i < 5; i++) {
        vmm_run_init(&tr[i]);
        if (vmm_run_read(&tr[i], files[i], &err)) fail_msg("%s (run make data)", err.msg);
        rp[i] = &tr[i];
    }
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, rp, files, 5, o, &err)) fail_msg("%s", err.msg);
    print_comparison(&res->model);
    assert_int_equal(res->refined, o->output_error);
    if (res->refined) {
        vmm_model_cov mc;
        vmm_dof d;
        size_t k, j;
        print_message("output-error refinement: %d iterations, J/n %.4f -> %.4f, %.2f s\n",
                      res->oem.iterations, res->oem.cost_start / (double)res->oem.nobs,
                      res->oem.cost / (double)res->oem.nobs, res->oem.seconds);
        assert_true(res->oem.converged);
        /* the weights are the campaign's true noise: J/n ~ 1 */
        assert_close(res->oem.cost / (double)res->oem.nobs, 1.0, 0.02, 0);
        for (k = 0; k < 5; k++) assert_true(res->oem.rmse[k] < res->oem.rmse_start[k]);
        vmm_model_cov_from_result(&mc, res);
        assert_int_equal(vmm_model_find_term(&res->model, "Nv", &d, &k), VMM_OK);
        for (j = 0; j < mc.nfree[d] && mc.free_idx[d][j] != k; j++) {}
        assert_true(j < mc.nfree[d]);
        j = vmm_model_cov_pos(&mc, d, j);
        assert_close(sqrt(mc.cov[j * mc.n + j]), res->model.seN[k], 1e-12, 0);
        /* the refinement's covariance couples the dofs: Y_r with N_r */
        {
            size_t qy = vmm_model_cov_pos(&mc, VMM_DOF_Y, 1), qn = vmm_model_cov_pos(&mc, VMM_DOF_N, 1);
            double rho = mc.cov[qy * mc.n + qn] / sqrt(mc.cov[qy * mc.n + qy] * mc.cov[qn * mc.n + qn]);
            print_message("output-error correlation of Yr with Nr: %+.3f\n", rho);
            assert_true(fabs(rho) > 0.1 && fabs(rho) < 1);
        }
        assert_true(fabs((double)res->regressed.N[k] - (double)res->model.N[k]) > 0);
    }
    for (i = 0; i < 7; i++) {
        double t = coef(&truth, sums[i].a) + (sums[i].b ? coef(&truth, sums[i].b) : 0);
        double e = coef(&res->model, sums[i].a) + (sums[i].b ? coef(&res->model, sums[i].b) : 0);
        print_message("  %s%s%s: truth %.5f identified %.5f (x1000), %+.2f %%\n", sums[i].a,
                      sums[i].b ? "+" : "", sums[i].b ? sums[i].b : "", 1000 * t, 1000 * e,
                      100 * (e / t - 1));
        if (strcmp(sums[i].a, "Nv") && strcmp(sums[i].a, "Xvr")) {
            assert_close(e, t, 0.05, 0);
        } else {
            /* The regression alone does not resolve X_vr and N_v to 5 % on this campaign
               (README, Identification: over 24 noise realisations they scatter by 21 % / 56 %
               with the default procedure); the output-error refinement does (callers). */
            assert_true(e * t > 0);
            assert_close(e, t, tol_weak, 0);
        }
    }
    truth_turning(&mt, &truth);
    truth_turning(&me, &res->model);
    print_message(
        "wpcc_sim: advance %.4f m (truth %.4f, %+.3f %%), tactical diameter %.4f m (truth %.4f, %+.3f %%)\n",
        me.advance, mt.advance, 100 * (me.advance / mt.advance - 1), me.tactical_diameter,
        mt.tactical_diameter, 100 * (me.tactical_diameter / mt.tactical_diameter - 1));
    assert_close(me.advance, mt.advance, 0.02, 0);
    assert_close(me.tactical_diameter, mt.tactical_diameter, 0.02, 0);
    vmm_identify_result_free(res);
    free(res);
    for (i = 0; i < 5; i++) vmm_run_free(&tr[i]);
}

/* The default procedure (2 passes, AVMM filter model, covariances "wide"). X_vr and N_v: sign
 * and order only. */
static void test_wpcc_sim(void **state)
{
    vmm_identify_opts o;
    (void)state;
    NEED_DOUBLE();
    vmm_identify_opts_default(&o);
    check_wpcc_sim(&o, 0.75);
}

/* The converged procedure: later passes filter with the MAVMM being identified, covariances
 * "refine", 8 passes. Over six noise realisations of the campaign X_vr and N_v stayed within
 * 11.7 % and 14.6 % of the truth (README); the default procedure misses these bounds on the
 * committed seeds (X_vr -29 %). Under the sanitizers (VMM_TEST_SAN) 4 passes instead of 8: the
 * same procedure (the later passes filter with the MAVMM being identified), and the same bounds,
 * which 4 passes already meet (X_vr -8.3 %, N_v -10.3 %); the plain suite runs the 8. */
static void test_wpcc_sim_refine(void **state)
{
    vmm_identify_opts o;
    vmm_err err = VMM_ERR_INIT;
    (void)state;
    NEED_DOUBLE();
    vmm_identify_opts_default(&o);
    if (vmm_identify_opts_ship_preset(&o, "refine", &err)) fail_msg("%s", err.msg);
    assert_int_equal(o.later.n_init, 50);
    o.filter_kind = VMM_MAVMM;
    o.passes = VMM_TEST_SAN ? 4 : 8;
    check_wpcc_sim(&o, 0.20);
}

/* The main job's procedure: the default passes followed by the output-error refinement
 * (vmm/host/oem.h). All seven key quantities (Xu+Xuu Yr+Yur Nr+Nur Xvr Yv Nv Ndelta) within 5 % of the truth, the turning
 * circle within 2 %; the covariance kept beside the parameter file is the refinement's. Over
 * 24 noise realisations of the campaign (README, Identification) the refinement's scatter was
 * X_vr 1.3 %, N_v 2.9 % (its standard errors 1.35 %, 3.4 %), the largest N_v error 6.1 %.
 * Plain suite only (VMM_TEST_SAN): its code path, vmm_identify's passes and then the refinement
 * over several runs, runs under the sanitizers in test_oem (test_prior_wpcc: the same
 * identification of a data/wpcc_sim run with --output-error; test_kvlcc2_converges: four runs,
 * segments) and in test_cli below (vmm identify --output-error over two of these runs). */
static void test_wpcc_sim_output_error(void **state)
{
    vmm_identify_opts o;
    (void)state;
    NEED_DOUBLE();
    if (VMM_TEST_SAN) {
        print_message("skipped under the sanitizers: the same path runs in test_oem and test_cli\n");
        skip();
    }
    vmm_identify_opts_default(&o);
    o.output_error = 1;
    check_wpcc_sim(&o, 0.05);
}

/* A rudder that follows the yaw rate exactly (a proportional autopilot, delta = -2 r') makes
 * the delta feature a duplicate of the r feature: the error names both. */
static void test_duplicate_feature(void **state)
{
    vmm_smoothed_run data;
    vmm_model brix, est;
    vmm_lsq_result reg[3];
    vmm_err err = VMM_ERR_INIT;
    size_t i, n = 500;
    (void)state;
    load_truth();
    assert_int_equal(vmm_brix(&brix, &ship, VMM_XUDOT_PUBLISHED), VMM_OK);
    memset(&data, 0, sizeof data);
    data.n = n;
    data.name = "autopilot run";
    data.t = calloc(n, sizeof *data.t);
    data.x = calloc(n * VMM_NX, sizeof *data.x);
    data.acc = calloc(n * 3, sizeof *data.acc);
    data.c = calloc(n, sizeof *data.c);
    for (i = 0; i < n; i++) {
        double t = 0.1 * (double)i, u = 0.9 + 0.05 * sin(0.1 * t), v = 0.03 * sin(0.3 * t),
               r = 0.05 * cos(0.2 * t);
        data.t[i] = t;
        VMM_STATE_AT(data.x, i)[VMM_U] = u;
        VMM_STATE_AT(data.x, i)[VMM_V] = v;
        VMM_STATE_AT(data.x, i)[VMM_R] = r;
        data.acc[i * 3 + 0] = 0.001 * cos(t);
        data.acc[i * 3 + 1] = 0.002 * sin(0.7 * t);
        data.acc[i * 3 + 2] = 0.001 * sin(1.3 * t);
        data.c[i].delta = -2.0 * r * ship.L / sqrt(u * u + v * v);
        data.c[i].thrust = 10;
    }
    assert_int_equal(vmm_identify_regress(&est, reg, NULL, NULL, NULL, &ship, VMM_LVMM, &brix,
                                          VMM_THRUST_GIVEN, &data, 1, 0, 0, NULL, 0, &err),
                     -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "'Ndelta'"));
    assert_non_null(strstr(err.msg, "'Nr'"));
    assert_non_null(strstr(err.msg, "collinear"));
    /* dropping the collinear feature solves again from the sample table: the same model as
       without the table (each sample's forces and monomials computed again) */
    {
        vmm_model e2;
        vmm_lsq_result r2[3];
        vmm_regress_extra ex;
        char n1[256], n2[256];
        int d;
        memset(&ex, 0, sizeof ex);
        if (vmm_identify_regress_x(&est, reg, NULL, NULL, NULL, &ship, VMM_LVMM, &brix, VMM_THRUST_GIVEN,
                                   &data, 1, 0, 1, n1, sizeof n1, &ex, &err))
            fail_msg("%s", err.msg);
        ex.table_max = 1;
        if (vmm_identify_regress_x(&e2, r2, NULL, NULL, NULL, &ship, VMM_LVMM, &brix, VMM_THRUST_GIVEN, &data,
                                   1, 0, 1, n2, sizeof n2, &ex, &err))
            fail_msg("%s", err.msg);
        print_message("dropped: %s\n", n1);
        assert_true(strstr(n1, "Ndelta") || strstr(n1, "Nr"));
        assert_string_equal(n1, n2);
        for (d = 0; d < 3; d++) {
            const size_t nt = vmm_model_nterms(&est, (vmm_dof)d);
            assert_memory_equal(vmm_model_coef_c(&est, (vmm_dof)d), vmm_model_coef_c(&e2, (vmm_dof)d),
                                nt * sizeof(vmm_real));
            assert_memory_equal(vmm_model_se_c(&est, (vmm_dof)d), vmm_model_se_c(&e2, (vmm_dof)d),
                                nt * sizeof(vmm_real));
        }
    }
    vmm_smoothed_run_free(&data);
}

/* The AVMM on the four simulated zigzags alone: X_deltadelta is a combination of X_u, X_uu, X_uuu
 * and X_vv to machine precision there (X_rr in pass 2 with these four), and the Cholesky pivot 1 - R^2 comes out below zero by
 * rounding; the message says so instead of printing a negative 1 - R^2. Exit 1 (the data). */
static void test_cli_exact_collinear(void **state)
{
    static char out[8192];
    const char *dir = vmm_test_tmpdir();
    int st;
    (void)state;
    NEED_DOUBLE();
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --model avmm data/wpcc_sim/zigzag_10_10.csv "
                      "data/wpcc_sim/zigzag_-10_10.csv data/wpcc_sim/zigzag_20_20.csv "
                      "data/wpcc_sim/zigzag_-20_20.csv --out %s/a.params",
                      vmm_test_prog(), dir);
    print_message("%s", out);
    assert_int_equal(st, 1);
    assert_non_null(strstr(out, "avmm regression: X: feature '"));
    assert_non_null(strstr(out, "1 - R^2 below the rounding error"));
    assert_null(strstr(out, "1 - R^2 = -"));
}

/* Monte Carlo: the tied terms follow N in every draw, the sample covariance of the draws
 * approaches the regression covariance, and the covariance file round-trips. */
static void test_monte_carlo(void **state)
{
    vmm_model_cov mc, mc2;
    vmm_mc *m = malloc(sizeof *m);
    vmm_rng rng;
    vmm_model draw;
    vmm_err err = VMM_ERR_INIT;
    const char *dir = vmm_test_tmpdir();
    char path[512];
    double sx = 0, sxx = 0, sy = 0, syy = 0, sxy = 0, syn = 0;
    int i, n = 20000;
    size_t iu = 0, iuu = 1;
    (void)state;
    load_truth();
    vmm_model_cov_from_se(&mc, &truth); /* zero: se unknown in the truth file */
    assert_int_equal(mc.nfree[0], 5);
    assert_int_equal(mc.free_idx[2][4], 4);
    assert_int_equal(mc.n, 5 + 4 + 7);
    /* a hand-made covariance: Xu, Xuu strongly negatively correlated (as u' ~ 1 makes them);
       Ndelta; and across dofs Yr with Nr (correlation 0.8) */
    {
        size_t nn = mc.n, qu = vmm_model_cov_pos(&mc, VMM_DOF_X, iu),
               quu = vmm_model_cov_pos(&mc, VMM_DOF_X, iuu), qnd = vmm_model_cov_pos(&mc, VMM_DOF_N, 4),
               qyr = vmm_model_cov_pos(&mc, VMM_DOF_Y, 1), qnr = vmm_model_cov_pos(&mc, VMM_DOF_N, 1);
        assert_int_equal(mc.free_idx[1][1], 1); /* Yr */
        assert_int_equal(mc.free_idx[2][1], 1); /* Nr */
        mc.cov[qu * nn + qu] = 4e-6;
        mc.cov[quu * nn + quu] = 4e-6;
        mc.cov[qu * nn + quu] = mc.cov[quu * nn + qu] = -3.9e-6;
        mc.cov[qnd * nn + qnd] = 1e-8;
        mc.cov[qyr * nn + qyr] = 1e-6;
        mc.cov[qnr * nn + qnr] = 4e-6;
        mc.cov[qyr * nn + qnr] = mc.cov[qnr * nn + qyr] = 0.8 * 1e-3 * 2e-3;
    }
    if (vmm_mc_init(m, &truth, &mc, &err)) fail_msg("%s", err.msg);
    vmm_rng_seed(&rng, 42);
    for (i = 0; i < n; i++) {
        double a, b, c, d;
        assert_int_equal(vmm_mc_draw(&draw, m, &rng), 0);
        a = (double)draw.X[0] - (double)truth.X[0];
        b = (double)draw.X[1] - (double)truth.X[1];
        c = (double)draw.Y[1] - (double)truth.Y[1];
        d = (double)draw.N[1] - (double)truth.N[1];
        sx += a;
        sxx += a * a;
        sy += b;
        syy += b * b;
        sxy += a * b;
        syn += c * d;
        assert_close(draw.Y[4], draw.N[4] / draw.x_r_prime, 1e-12, 0);
        assert_close(draw.X[2], truth.X[2], 0, 0); /* zero variance: held */
    }
    assert_close(sxx / n, 4e-6, 0.05, 0);
    assert_close(syy / n, 4e-6, 0.05, 0);
    assert_close(sxy / n, -3.9e-6, 0.05, 0);
    assert_close(syn / n, 1.6e-6, 0.05, 0);
    assert_close(sx / n, 0, 0, 3e-5);
    snprintf(path, sizeof path, "%s/m.cov", dir);
    if (vmm_model_cov_write(&mc, &truth, path, &err)) fail_msg("%s", err.msg);
    assert_int_equal(vmm_model_cov_read(&mc2, &truth, path, &err), 0);
    assert_int_equal(mc2.n, mc.n);
    for (i = 0; i < (int)(mc.n * mc.n); i++) assert_close(mc2.cov[i], mc.cov[i], 1e-15, 0);
    snprintf(path, sizeof path, "%s/none.cov", dir);
    assert_int_equal(vmm_model_cov_read(&mc2, &truth, path, &err), 1);
    snprintf(path, sizeof path, "%s/bad.cov", dir);
    vmm_test_write(path, "cov Xu Yv 1e-6\ncov Xu Xthrust 1e-6\n");
    assert_int_equal(vmm_model_cov_read(&mc2, &truth, path, &err), -1);
    assert_non_null(strstr(err.msg, "bad.cov:2"));
    assert_non_null(strstr(err.msg, "fixed or tied"));
    vmm_test_write(path, "cov Xu Nfoo 1e-6\n");
    assert_int_equal(vmm_model_cov_read(&mc2, &truth, path, &err), -1);
    assert_non_null(strstr(err.msg, "bad.cov:1"));
    free(m);
}

/* The command line: table, parameter file with se, covariance file; bad input errors. */
static void test_cli(void **state)
{
    static char out[65536];
    const char *dir = vmm_test_tmpdir();
    int st;
    (void)state;
    NEED_DOUBLE();
    st = vmm_test_run(
        out, sizeof out,
        "%s identify --ship data/wpcc.ship --model mavmm --passes 1 "
        "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/zigzag_-20_20.csv data/wpcc_sim/pullout_20.csv "
        "--out %s/id.params",
        vmm_test_prog(), dir);
    if (st) fail_msg("%s", out);
    assert_non_null(strstr(out, "value*1000"));
    assert_non_null(strstr(out, "Nvvdelta"));
    assert_non_null(strstr(out, "tied"));
    {
        vmm_model m;
        vmm_err err = VMM_ERR_INIT;
        char p[512];
        snprintf(p, sizeof p, "%s/id.params", dir);
        load_truth();
        if (vmm_params_read(&m, &ship, p, &err)) fail_msg("%s", err.msg);
        assert_true(m.seN[1] > 0);
        assert_close(m.N[1], truth.N[1], 0.2, 0);
        snprintf(p, sizeof p, "%s/id.params.cov", dir);
        {
            vmm_model_cov mc;
            assert_int_equal(vmm_model_cov_read(&mc, &m, p, &err), 0);
            size_t q = vmm_model_cov_pos(&mc, VMM_DOF_N, 1);
            assert_close(sqrt(mc.cov[q * mc.n + q]), m.seN[1], 1e-9, 0);
        }
    }
    /* Monte Carlo from the identified parameters and their covariance file */
    st = vmm_test_run(out, sizeof out,
                      "%s predict --ship data/wpcc.ship --params %s/id.params --manoeuvre turning:35 "
                      "--monte-carlo 20 --seed 7",
                      vmm_test_prog(), dir);
    if (st) fail_msg("%s", out);
    {
        const char *p = strstr(out, "tactical_diameter_mean "), *lo = strstr(out, "tactical_diameter_p2.5 "),
                   *hi = strstr(out, "tactical_diameter_p97.5 ");
        double m, a, b;
        assert_non_null(p);
        assert_non_null(lo);
        assert_non_null(hi);
        assert_non_null(strstr(out, "id.params.cov"));
        m = strtod(p + 23, NULL);
        a = strtod(lo + 23, NULL);
        b = strtod(hi + 24, NULL);
        assert_true(a <= m && m <= b && a < b);
        assert_close(m, 14.7125, 0.05, 0);
    }
    /* --output-error: the refinement's summary and per-run RMSE lines; its covariance file holds
       cross-dof pairs; a bad iteration limit is a usage error */
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --output-error data/wpcc_sim/zigzag_20_20.csv "
                      "data/wpcc_sim/pullout_20.csv --out %s/oe.params",
                      vmm_test_prog(), dir);
    if (st) fail_msg("%s", out);
    assert_non_null(strstr(out, "# output-error refinement: "));
    assert_non_null(strstr(out, "#   data/wpcc_sim/pullout_20.csv: simulated position RMSE "));
    {
        char p[512], *text = NULL;
        size_t len;
        vmm_err err = VMM_ERR_INIT;
        snprintf(p, sizeof p, "%s/oe.params.cov", dir);
        if (vmm_read_file(&text, &len, p, &err)) fail_msg("%s", err.msg);
        assert_non_null(strstr(text, "cov Yr Nr "));
        free(text);
    }
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --output-error --oem-iterations 0 "
                      "data/wpcc_sim/pullout_20.csv --out %s/oe.params",
                      vmm_test_prog(), dir);
    assert_int_equal(st, 2);
    assert_non_null(strstr(out, "--oem-iterations: expected a whole number 1..1000, got 0"));
    /* vmm select: the split by size (the 10/10 zigzags smallest, the turning circle largest),
       three candidates scored, the best retrained and tested */
    st = vmm_test_run(
        out, sizeof out,
        "%s select --ship data/wpcc.ship data/wpcc_sim/turning_35.csv "
        "data/wpcc_sim/zigzag_10_10.csv data/wpcc_sim/zigzag_-10_10.csv data/wpcc_sim/zigzag_20_20.csv "
        "data/wpcc_sim/zigzag_-20_20.csv data/wpcc_sim/pullout_20.csv",
        vmm_test_prog());
    if (st) fail_msg("%s", out);
    assert_non_null(strstr(out, "train      data/wpcc_sim/zigzag_-10_10.csv"));
    assert_non_null(strstr(out, "test       data/wpcc_sim/turning_35.csv"));
    assert_non_null(strstr(out, "\nlvmm "));
    assert_non_null(strstr(out, "\navmm "));
    assert_non_null(strstr(out, "\nmavmm "));
    {
        const char *p = strstr(out, "rmse_m");
        if (p) p = strstr(p, "\ntest ");
        double rmse;
        assert_non_null(strstr(out, "# best on validation: "));
        assert_non_null(p);
        rmse = strtod(p + 6, NULL);
        print_message("select: test-set replay RMSE %.4f m\n", rmse);
        assert_true(rmse > 0 && rmse < 1.0); /* the turning circle is ~15 m across */
    }
    /* a run without delta */
    {
        char p[512];
        snprintf(p, sizeof p, "%s/nodelta.csv", dir);
        vmm_test_write(p, "time,x0,y0,psi,thrust\n0,0,0,0,10\n0.01,0.01,0,0,10\n0.02,0.02,0,0,10\n");
        st = vmm_test_run(out, sizeof out,
                          "%s identify --ship data/wpcc.ship --model mavmm %s --out %s/x.params",
                          vmm_test_prog(), p, dir);
        assert_int_not_equal(st, 0);
        assert_non_null(strstr(out, "nodelta.csv"));
        assert_non_null(strstr(out, "delta"));
    }
    st = vmm_test_run(out, sizeof out, "%s identify --ship data/wpcc.ship --model xvmm x.csv --out y",
                      vmm_test_prog());
    assert_int_not_equal(st, 0);
    assert_non_null(strstr(out, "--model"));
}

/* Thrust predicted from rev by the ship's propeller model (KVLCC2, single screw: Y_T, N_T
 * free), in filtering and regression: noisy zigzags simulated at constant rev with the KVLCC2
 * MAVMM of data/ identify it back (sums and N_delta within 5 %). */
static void test_thrust_from_rev(void **state)
{
    static char out[65536];
    const char *dir = vmm_test_tmpdir();
    static const char *zz[3] = {"20/20", "-20/20", "10/10"};
    vmm_ship ks;
    vmm_model kt, ke;
    vmm_err err = VMM_ERR_INIT;
    char p[512];
    int i, st;
    (void)state;
    NEED_DOUBLE();
    for (i = 0; i < 3; i++) {
        st = vmm_test_run(
            out, sizeof out,
            "%s simulate --ship data/kvlcc2.ship --params data/kvlcc2_mavmm.params "
            "--manoeuvre zigzag:%s --rev 10 --duration 80 --noise-pos 0.01 --noise-psi 0.1 --seed %d "
            "--out %s/kv%d.csv",
            vmm_test_prog(), zz[i], 3 + i, dir, i);
        if (st) fail_msg("%s", out);
    }
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/kvlcc2.ship --model mavmm --thrust-from-rev "
                      "%s/kv0.csv %s/kv1.csv %s/kv2.csv --out %s/kv.params",
                      vmm_test_prog(), dir, dir, dir, dir);
    if (st) fail_msg("%s", out);
    if (vmm_ship_read(&ks, "data/kvlcc2.ship", &err)) fail_msg("%s", err.msg);
    if (vmm_params_read(&kt, &ks, "data/kvlcc2_mavmm.params", &err)) fail_msg("%s", err.msg);
    snprintf(p, sizeof p, "%s/kv.params", dir);
    if (vmm_params_read(&ke, &ks, p, &err)) fail_msg("%s", err.msg);
    print_message("kvlcc2 from rev: Nr+Nur %.4f (truth %.4f), Ndelta %.4f (%.4f), Nthrust %.3f (%.3f), "
                  "Yv %.3f (%.3f) x1000\n",
                  1e3 * (coef(&ke, "Nr") + coef(&ke, "Nur")), 1e3 * (coef(&kt, "Nr") + coef(&kt, "Nur")),
                  1e3 * coef(&ke, "Ndelta"), 1e3 * coef(&kt, "Ndelta"), 1e3 * coef(&ke, "Nthrust"),
                  1e3 * coef(&kt, "Nthrust"), 1e3 * coef(&ke, "Yv"), 1e3 * coef(&kt, "Yv"));
    assert_close(coef(&ke, "Nr") + coef(&ke, "Nur"), coef(&kt, "Nr") + coef(&kt, "Nur"), 0.05, 0);
    assert_close(coef(&ke, "Yr") + coef(&ke, "Yur"), coef(&kt, "Yr") + coef(&kt, "Yur"), 0.05, 0);
    assert_close(coef(&ke, "Ndelta"), coef(&kt, "Ndelta"), 0.05, 0);
    assert_close(coef(&ke, "Yv"), coef(&kt, "Yv"), 0.05, 0);
    assert_true(coef(&ke, "Nthrust") < 0 && coef(&ke, "Ythrust") > 0);
    /* without rev the propeller model has nothing to predict from */
    snprintf(p, sizeof p, "%s/norev.csv", dir);
    vmm_test_write(p, "time,x0,y0,psi,delta,thrust\n0,0,0,0,0,40\n0.05,0.06,0,0,0,40\n0.1,0.12,0,0,0,40\n");
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/kvlcc2.ship --model mavmm --thrust-from-rev %s "
                      "--out %s/x.params",
                      vmm_test_prog(), p, dir);
    assert_int_not_equal(st, 0);
    assert_non_null(strstr(out, "'rev'"));
}

/* The report line starting with `start` contains `want` and not `not` (may be NULL). */
static void expect_report_line(const char *buf, const char *start, const char *want, const char * not )
{
    char line[512];
    const char *p = strstr(buf, start), *e;
    if (!p) fail_msg("report: no line '%s'", start);
    e = strchr(p, '\n');
    snprintf(line, sizeof line, "%.*s", (int)(e ? e - p : (long)strlen(p)), p);
    print_message("  %s\n", line);
    if (!strstr(line, want)) fail_msg("report line '%s' lacks '%s'", line, want);
    if (not &&strstr(line, not )) fail_msg("report line '%s' says '%s'", line, not );
}

/* A custom truth model -- the wPCC MAVMM plus the cross-flow terms Yvvv and Nvvv -- simulates
 * noise-free zigzags, a pull-out and a 35 deg turn; `--model custom --terms` with those terms
 * recovers Yvvv and Nvvv and the turning circle; the report judges both identified. */
static void test_custom_recovery(void **state)
{
    static const char *const terms = "Xu,Xuu,Xrr,Xvr,Xdeltadelta,Xthrust,Yv,Nv,Yr,Nr,Yu,Nu,Yur,Nur,Ndelta,"
                                     "Nthrustdelta,Ythrust,Nthrust,Nvvdelta,Yvvv,Nvvv";
    const double Yvvv = -0.15, Nvvv = -0.03;
    vmm_run tr[6];
    const vmm_run *rp[6];
    const char *names[6] = {"zigzag 10/10",  "zigzag -10/10", "zigzag 20/20",
                            "zigzag -20/20", "pull-out",      "turn 35"};
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_model mavmm;
    vmm_metrics mt, me;
    vmm_err err = VMM_ERR_INIT;
    vmm_dof d;
    size_t k;
    int i;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    mavmm = truth;
    assert_int_equal(vmm_model_add_term(&truth, &ship, "Yvvv"), VMM_OK);
    assert_int_equal(vmm_model_add_term(&truth, &ship, "Nvvv"), VMM_OK);
    assert_int_equal(truth.kind, VMM_CUSTOM);
    assert_int_equal(vmm_model_find_term(&truth, "Yvvv", &d, &k), VMM_OK);
    vmm_model_coef(&truth, d)[k] = (vmm_real)Yvvv;
    assert_int_equal(vmm_model_find_term(&truth, "Nvvv", &d, &k), VMM_OK);
    vmm_model_coef(&truth, d)[k] = (vmm_real)Nvvv;
    simulate(&tr[0], VMM_MAN_ZIGZAG, 10, 10, 0);
    simulate(&tr[1], VMM_MAN_ZIGZAG, -10, 10, 0);
    simulate(&tr[2], VMM_MAN_ZIGZAG, 20, 20, 0);
    simulate(&tr[3], VMM_MAN_ZIGZAG, -20, 20, 0);
    simulate_pullout(&tr[4]);
    simulate(&tr[5], VMM_MAN_TURNING, 35, 0, 60);
    for (i = 0; i < 6; i++) rp[i] = &tr[i];
    vmm_identify_opts_default(&o);
    o.kind = VMM_CUSTOM;
    o.free_terms = terms;
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, rp, names, 6, &o, &err)) fail_msg("%s", err.msg);
    print_comparison(&res->model);
    assert_int_equal(res->model.kind, VMM_CUSTOM);
    print_message("custom recovery: Yvvv %.5f (truth %.5f), Nvvv %.5f (truth %.5f)\n",
                  coef(&res->model, "Yvvv"), Yvvv, coef(&res->model, "Nvvv"), Nvvv);
    assert_close(coef(&res->model, "Yvvv"), Yvvv, 0.1, 0);
    assert_close(coef(&res->model, "Nvvv"), Nvvv, 0.1, 0);
    truth_turning(&mt, &truth);
    truth_turning(&me, &res->model);
    print_message("custom recovery: tactical diameter %.4f m (truth %.4f m)\n", me.tactical_diameter,
                  mt.tactical_diameter);
    assert_close(me.tactical_diameter, mt.tactical_diameter, 0.01, 0);
    { /* the cross-flow terms matter: the MAVMM alone misses the turn by more */
        vmm_metrics mm;
        truth_turning(&mm, &mavmm);
        print_message("  the truth without Yvvv, Nvvv: tactical diameter %.4f m\n", mm.tactical_diameter);
        assert_true(fabs(mm.tactical_diameter - mt.tactical_diameter) >
                    3 * fabs(me.tactical_diameter - mt.tactical_diameter));
    }
    { /* the report names each term and judges the two identified */
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        assert_non_null(f);
        if (vmm_collinearity_report(f, res, &ship, VMM_THRUST_GIVEN, 0, &err)) fail_msg("%s", err.msg);
        fclose(f);
        expect_report_line(buf, "Y:   Yvvv ", "identified", "not identified");
        expect_report_line(buf, "N:   Nvvv ", "identified", "not identified");
        expect_report_line(buf, "Y:   Ythrust ", "fixed by the ship", NULL);
        expect_report_line(buf, "Y:   Yvvdelta ", "tied to N", NULL);
        assert_null(strstr(buf, "Y:   Nvvv"));
        assert_null(strstr(buf, "Y:   Yvvr"));
        free(buf);
    }
    vmm_identify_result_free(res);
    free(res);
    for (i = 0; i < 6; i++) vmm_run_free(&tr[i]);
    load_truth();
}

/* `vmm identify --model custom --terms` and `--add-terms` on the command line: the custom model
 * with the MAVMM's terms reproduces `--model mavmm` digit for digit (the kind is the reference),
 * --add-terms writes a custom parameter file that predict reads with its .cov; term errors
 * are usage errors (exit 2) naming the option, item and field, as a custom model without terms
 * is (test_cli_terms has the others). */
static void test_cli_custom(void **state)
{
    static char out[65536], ref[65536];
    static const char *const runs = "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/pullout_20.csv";
    const char *dir = vmm_test_tmpdir();
    const char *t1, *t2;
    int st;
    (void)state;
    NEED_DOUBLE();
    /* standard output only: the warnings on stderr name terms too */
    st = vmm_test_run(ref, sizeof ref,
                      "{ %s identify --ship data/wpcc.ship --passes 1 %s --out %s/m.params "
                      "2>/dev/null; }",
                      vmm_test_prog(), runs, dir);
    if (st) fail_msg("%s", ref);
    st = vmm_test_run(
        out, sizeof out,
        "{ %s identify --ship data/wpcc.ship --passes 1 --model custom --terms "
        "Xu,Xuu,Xrr,Xvr,Xdeltadelta,Xthrust,Yv,Nv,Yr,Nr,Yu,Nu,Yur,Nur,Ndelta,Nthrustdelta,Ythrust,"
        "Nthrust,Nvvdelta %s --out %s/c.params 2>/dev/null; }",
        vmm_test_prog(), runs, dir);
    if (st) fail_msg("%s", out);
    t1 = strstr(ref, "Xu ");
    t2 = strstr(out, "Xu ");
    assert_non_null(t1);
    assert_non_null(t2);
    assert_string_equal(t1, t2); /* the table from Xu on: every value and se */
    assert_non_null(strstr(out, "# custom coefficients"));
    /* the rudder terms named by their tied Y partners: the N terms the ties bring are free too
       (they were fixed at 0 once, leaving the model without a rudder moment) */
    st = vmm_test_run(
        out, sizeof out,
        "{ %s identify --ship data/wpcc.ship --passes 1 --model custom --terms "
        "Xu,Xuu,Xrr,Xvr,Xdeltadelta,Xthrust,Yv,Nv,Yr,Nr,Yu,Nu,Yur,Nur,Ydelta,Ythrustdelta,Ythrust,"
        "Nthrust,Yvvdelta %s --out %s/y.params 2>/dev/null; }",
        vmm_test_prog(), runs, dir);
    if (st) fail_msg("%s", out);
    t2 = strstr(out, "Xu ");
    assert_non_null(t2);
    assert_string_equal(t1, t2);
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --passes 1 --add-terms Yvvv,Nvvv %s "
                      "--out %s/a.params && grep -c '^terms' %s/a.params && %s predict --ship data/wpcc.ship "
                      "--params %s/a.params --manoeuvre turning:35 --monte-carlo 4 --seed 3",
                      vmm_test_prog(), runs, dir, dir, vmm_test_prog(), dir);
    if (st) fail_msg("%s", out);
    assert_non_null(strstr(out, "Yvvv "));
    assert_non_null(strstr(out, "\n3\n")); /* the terms lines of the written file */
    assert_non_null(strstr(out, "tactical_diameter_mean "));
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --add-terms Yvvv,Nfoo %s --out %s/b.params",
                      vmm_test_prog(), runs, dir);
    assert_int_equal(st, 2);
    assert_non_null(strstr(out, "option --add-terms: item 2: field 'Nfoo': unknown term"));
    st = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --model custom --terms Xu,Xvvv %s --out "
                      "%s/b.params",
                      vmm_test_prog(), runs, dir);
    assert_int_equal(st, 2);
    assert_non_null(strstr(out, "field 'Xvvv': not in the catalogue"));
    st =
        vmm_test_run(out, sizeof out, "%s identify --ship data/wpcc.ship --model custom %s --out %s/b.params",
                     vmm_test_prog(), runs, dir);
    assert_int_equal(st, 2);
    assert_non_null(strstr(out, "--model custom needs --terms"));
}

/* A run whose thrust is 1e300 in every row: the smoother copes (the filter model is the
 * kinematic one in pass 1), the regression's rows are not finite; the error names the run file,
 * the line and sample of the first row the regression uses (after the 1 s trim: sample 20 at
 * dt 0.05, line 22) and the field, with and without --output-error. */
static void test_nonfinite_row_named(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char out[8192], run[512], bad[512];
    int k;
    (void)state;
    if (VMM_TEST_FLOAT) {
        /* 1e300 is no float: the reader refuses the column already (named: file, line, column) */
        printf("skipped in the float build: identification needs the double core\n");
        skip();
        return;
    }
    snprintf(run, sizeof run, "%s/zz.csv", dir);
    snprintf(bad, sizeof bad, "%s/hugethrust.csv", dir);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                  "--manoeuvre zigzag:10/10 --duration 30 --dt 0.05 --seed 5 --out %s",
                                  vmm_test_prog(), run),
                     0);
    assert_int_equal(
        vmm_test_run(out, sizeof out,
                     "awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == \"thrust\") c = i } "
                     "NR > 1 { $c = \"1e300\" } { print }' %s > %s",
                     run, bad),
        0);
    for (k = 0; k < 2; k++) {
        assert_int_equal(vmm_test_run(out, sizeof out,
                                      "%s identify --ship data/wpcc.ship%s %s --out %s/x.params",
                                      vmm_test_prog(), k ? " --output-error" : "", bad, dir),
                         1);
        print_message("%s", out);
        assert_non_null(strstr(out, "hugethrust.csv:22: sample 20 (t = 1 s): the regression row"));
        assert_non_null(strstr(out, "(field 'thrust' = 1e+300)"));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_duplicate_feature),
        cmocka_unit_test(test_monte_carlo),
        cmocka_unit_test(test_pipeline_noise_free),
        cmocka_unit_test(test_custom_recovery),
        cmocka_unit_test(test_cli_custom),
        cmocka_unit_test(test_cli_exact_collinear),
        cmocka_unit_test(test_wpcc_sim),
        cmocka_unit_test(test_wpcc_sim_refine),
        cmocka_unit_test(test_wpcc_sim_output_error),
        cmocka_unit_test(test_cli),
        cmocka_unit_test(test_thrust_from_rev),
        cmocka_unit_test(test_rudder_delay_identify),
        cmocka_unit_test(test_rudder_delay_params),
        cmocka_unit_test(test_rudder_delay_controls),
        cmocka_unit_test(test_nonfinite_row_named),
    };
    return cmocka_run_group_tests_name("identify", tests, NULL, NULL);
}
