/* The output error's relative weights (vmm/host/oem.h psi_weight, run_weight;
 * vmm/host/identify.h oem_psi_weight, oem_captive_weight, oem_run_weight): the heading weight
 * and the equal run weights against the objective's value computed by hand, the hybrid output
 * error's captive weight against the captive part of J recomputed from vmm_captive_predict, and
 * the bad values of all three (library and command line). */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/captive.h"
#include "vmm/host/hsva.h"
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/oem.h"

#define DEG VMM_DEG_D

#include "wpcc_truth.h"

#include "oem_fixtures.h"

/* A copy of run tr with a constant a [rad] added to every measured heading. */
static void psi_offset(vmm_run *out, const vmm_run *tr, double a)
{
    size_t i;
    int jp = vmm_run_col(tr, "psi");
    vmm_run_init(out);
    for (i = 0; i < tr->ncol; i++) assert_true(vmm_run_add_col(out, tr->names[i]) == (int)i);
    for (i = 0; i < tr->n; i++) {
        assert_true(vmm_run_append(out, &tr->data[i * tr->ncol]) == 0);
        VMM_RUN_AT(out, i, jp) += a;
    }
}

/* J at the start (the truth, the span's own initial state) of the span over tr with its measured
 * heading offset by a [rad] at every sample, at heading weight w, every sample a residual. */
static double start_cost(const vmm_run *tr, double a, double w)
{
    vmm_run off;
    vmm_oem_span sp;
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_err err = VMM_ERR_INIT;
    double J;
    psi_offset(&off, tr, a);
    oem_span_of(&sp, tr, "zigzag 20/20, heading offset");
    sp.run = &off; /* the initial state stays the true one */
    vmm_oem_opts_default(&o);
    o.max_iter = 1;
    o.max_step = 0; /* every sample */
    o.psi_weight = w;
    vmm_oem_result_init(&res);
    if (vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err)) fail_msg("%s", err.msg);
    assert_int_equal(res.nobs, 3 * off.n);
    assert_true(res.cost <= res.cost_start);
    J = res.cost_start;
    vmm_oem_result_free(&res);
    vmm_run_free(&off);
    return J;
}

/* The heading weight on the objective, by hand. A noise-free 20/20 zigzag of the truth (CVODE,
 * 100 Hz) simulated from the truth and its true initial state: the simulation differs from the
 * measurement by the integrators' difference e_k (RK4 against CVODE, the rudder linear between
 * samples; ~1e-5 m, ~1e-7 rad), the same for every offset a of the measured heading. With the
 * heading weight w, J(a) = J_pos + w sum_k (a + e_psi,k)^2 / sigma_psi^2, so the second
 * difference J(a) + J(-a) - 2 J(0) = 2 w n a^2 / sigma_psi^2 exactly (n the samples; a = 0.01
 * rad): checked to 1e-9 relative for w = 1, 4 and 0.25, and J(a) itself within 1e-4 of
 * w n (a / sigma_psi)^2. The position part J_pos does not depend on w: J(0) at w = 4 minus J(0)
 * at w = 1 is 3 times the heading part of J(0) at w = 1, and at w = 0.25 -0.75 times it. */
static void test_psi_weight_objective(void **state)
{
    static const double wts[3] = {1, 4, 0.25};
    const double a = 0.01, spsi = 0.5 / 3 * VMM_PI_D / 180; /* vmm_oem_opts_default's sigma_psi */
    vmm_run tr;
    vmm_oem_opts o;
    double J0[3];
    size_t k;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    vmm_oem_opts_default(&o);
    assert_true(o.psi_weight == 1);
    assert_true(o.sigma_psi == spsi);
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    for (k = 0; k < 3; k++) {
        const double w = wts[k], Jp = start_cost(&tr, a, w), Jm = start_cost(&tr, -a, w);
        const double hand = w * (double)tr.n * (a / spsi) * (a / spsi);
        J0[k] = start_cost(&tr, 0, w);
        print_message(
            "heading weight %g: J(a) %.9e J(-a) %.9e J(0) %.6e; J(a) + J(-a) - 2 J(0) %.12e, by hand "
            "2 w n (a / sigma_psi)^2 %.12e (n %zu)\n",
            w, Jp, Jm, J0[k], Jp + Jm - 2 * J0[k], 2 * hand, tr.n);
        assert_close(Jp + Jm - 2 * J0[k], 2 * hand, 1e-9, 0);
        assert_close(Jp, hand, 1e-4, 0);
        assert_true(J0[k] < 1e-3 * hand);
    }
    /* J(0) = J_pos + w E_psi: E_psi from w = 1 and 4, then w = 0.25 predicted */
    {
        const double Epsi = (J0[1] - J0[0]) / 3, Jpos = J0[0] - Epsi;
        print_message("J(0): position part %.6e, heading part %.6e; at w = 0.25 %.9e, predicted %.9e\n", Jpos,
                      Epsi, J0[2], Jpos + 0.25 * Epsi);
        assert_true(Epsi > 0 && Jpos > 0);
        assert_close(J0[2], Jpos + 0.25 * Epsi, 1e-9, 0);
    }
    vmm_run_free(&tr);
}

/* The span of run (not copied) over its rows i0 .. i1, from the TRUE state of tr at row i0 (tr:
 * the run before its heading offset). */
static void rows_span(vmm_oem_span *s, const vmm_run *run, const vmm_run *tr, size_t i0, size_t i1,
                      const char *name)
{
    static const char *const st[6] = {"x0", "y0", "psi", "u", "v", "r"};
    int jt = vmm_run_col(run, "time"), j;
    memset(s, 0, sizeof *s);
    s->run = run;
    s->name = name;
    s->t0 = VMM_RUN_AT(run, i0, jt);
    s->t1 = VMM_RUN_AT(run, i1, jt);
    for (j = 0; j < 6; j++) s->x_init[j] = VMM_RUN_AT(tr, i0, vmm_run_col(tr, st[j]));
}

/* J at the start (the truth) over the spans, every sample a residual, with run weight rw; the
 * measured values into *nobs. */
static double spans_cost(const vmm_oem_span *sp, size_t n, int rw, size_t *nobs, vmm_model *refined)
{
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_err err = VMM_ERR_INIT;
    double J;
    vmm_oem_opts_default(&o);
    o.max_iter = 1;
    o.max_step = 0;
    o.run_weight = rw;
    vmm_oem_result_init(&res);
    if (vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, sp, n, &o, &err)) fail_msg("%s", err.msg);
    J = res.cost_start;
    if (nobs) *nobs = res.nobs;
    if (refined) *refined = res.model;
    vmm_oem_result_free(&res);
    return J;
}

/* Equal run weights on the objective, by hand. Run A: a noise-free 20/20 zigzag of the truth
 * (100 Hz) with its measured heading offset by a1 = 0.01 rad; run B: the same zigzag offset by
 * a2 = 0.03 rad, of which only the first 45 % of the rows are fitted, as two spans (two
 * segments of one run: one run for the weights). The integrators' difference is ~1e-5 m and
 * ~1e-7 rad, so each span's J is its heading offset's n (a / sigma_psi)^2 within 1e-4.
 * - samples weighting (the default): J = J_A + J_B1 + J_B2, the spans' J alone;
 * - equal: J = N / (2 N_A) J_A + N / (2 N_B) (J_B1 + J_B2) with N_A, N_B the runs' measured
 *   values (3 per sample) and N their sum: to 1e-12 from the spans' J alone (a span alone: one
 *   run, weight 1), and within 1e-4 of (N / 6) ((a1 / sigma_psi)^2 + (a2 / sigma_psi)^2) by hand;
 *   it differs from the samples one (B, the shorter run, weighs more);
 * - one run alone: equal weights are 1, the refinement the samples one bit for bit. */
static void test_run_weight_objective(void **state)
{
    const double a1 = 0.01, a2 = 0.03, spsi = 0.5 / 3 * VMM_PI_D / 180;
    vmm_run tr, A, B;
    vmm_oem_span sp[3];
    vmm_oem_opts o;
    vmm_model m_s, m_e;
    size_t nA, nB1, nB2, m, e, nall, nall2;
    double JA, JB1, JB2, Js, Je, NA, NB, N, ref, hand;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    vmm_oem_opts_default(&o);
    assert_int_equal(o.run_weight, VMM_OEM_RUN_WEIGHT_SAMPLES);
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    psi_offset(&A, &tr, a1);
    psi_offset(&B, &tr, a2);
    e = 45 * tr.n / 100;
    m = e / 2;
    rows_span(&sp[0], &A, &tr, 0, A.n - 1, "A");
    rows_span(&sp[1], &B, &tr, 0, m, "B [0]");
    rows_span(&sp[2], &B, &tr, m + 1, e, "B [1]");
    JA = spans_cost(&sp[0], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, &nA, NULL);
    JB1 = spans_cost(&sp[1], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, &nB1, NULL);
    JB2 = spans_cost(&sp[2], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, &nB2, NULL);
    assert_int_equal(nA, 3 * A.n);
    assert_int_equal(nB1 + nB2, 3 * (e + 1));
    Js = spans_cost(sp, 3, VMM_OEM_RUN_WEIGHT_SAMPLES, &nall, NULL);
    Je = spans_cost(sp, 3, VMM_OEM_RUN_WEIGHT_EQUAL, &nall2, NULL);
    NA = (double)nA;
    NB = (double)(nB1 + nB2);
    N = NA + NB;
    ref = N / (2 * NA) * JA + N / (2 * NB) * (JB1 + JB2);
    hand = N / 6 * ((a1 / spsi) * (a1 / spsi) + (a2 / spsi) * (a2 / spsi));
    print_message("spans' J: A %.9e (%zu values), B %.9e + %.9e (%zu + %zu); samples %.9e, equal %.12e, "
                  "from the spans %.12e, by hand %.9e\n",
                  JA, nA, JB1, JB2, nB1, nB2, Js, Je, ref, hand);
    assert_int_equal(nall, nA + nB1 + nB2);
    assert_int_equal(nall2, nall);
    assert_close(Js, JA + JB1 + JB2, 1e-12, 0);
    assert_close(Je, ref, 1e-12, 0);
    assert_close(Je, hand, 1e-4, 0);
    assert_true(Je > 1.2 * Js);
    /* one run: the same refinement */
    (void)spans_cost(&sp[0], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, NULL, &m_s);
    (void)spans_cost(&sp[0], 1, VMM_OEM_RUN_WEIGHT_EQUAL, NULL, &m_e);
    {
        int d;
        for (d = 0; d < 3; d++)
            assert_memory_equal(vmm_model_coef_c(&m_s, (vmm_dof)d), vmm_model_coef_c(&m_e, (vmm_dof)d),
                                vmm_model_nterms(&m_s, (vmm_dof)d) * sizeof(vmm_real));
    }
    vmm_run_free(&A);
    vmm_run_free(&B);
    vmm_run_free(&tr);
}

/* The hybrid output error's captive weight, separate from the regression's: a noise-free 20/20
 * zigzag of the truth and its 35 static captive tests, identified with the regression's captive
 * weight 10 and the output error's 1000 (3 iterations). The captive part of J that the
 * refinement reports equals sum over tests and dofs of 1000 / sigma2_free,d (F'_meas - F'_model)^2
 * recomputed from vmm_captive_predict with the refined model and the regression's residual
 * variances, and not the one at the regression's weight (100 times smaller). */
static void test_captive_weight(void **state)
{
    static const char *const name = "zigzag_20_20.csv";
    vmm_run tr;
    const vmm_run *rp = &tr;
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_captive *cap = malloc(sizeof *cap);
    vmm_err err = VMM_ERR_INIT;
    char *text = malloc(16384);
    double *pred, rel[3], J = 0, TX;
    size_t i;
    int d;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(res);
    assert_non_null(cap);
    assert_non_null(text);
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.1);
    TX = VMM_RUN_AT(&tr, 0, vmm_run_col(&tr, "thrust")) /
         (0.5 * (double)ship.rho * (double)ship.L * (double)ship.L *
          VMM_RUN_AT(&tr, 0, vmm_run_col(&tr, "u")) * VMM_RUN_AT(&tr, 0, vmm_run_col(&tr, "u")));
    {
        size_t len = (size_t)snprintf(text, 16384, "Run No.,beta(deg),delta(deg),Speed(m/s),X',Y',N',TX'\n");
        int b, dl;
        for (b = -12; b <= 12; b += 4)
            for (dl = -20; dl <= 20; dl += 10) {
                vmm_real F[3];
                double beta = b * DEG;
                assert_int_equal(vmm_model_forces(F, &truth, (vmm_real)cos(beta), (vmm_real)-sin(beta), 0,
                                                  (vmm_real)(dl * DEG), (vmm_real)TX),
                                 VMM_OK);
                len +=
                    (size_t)snprintf(text + len, 16384 - len, "%zu,%d,%d,%.6f,%.17g,%.17g,%.17g,%.17g\n", len,
                                     b, dl, (double)ship.speed, (double)F[0], (double)F[1], (double)F[2], TX);
            }
    }
    if (vmm_captive_parse(cap, text, strlen(text), "truth_captive.csv", &err)) fail_msg("%s", err.msg);
    vmm_identify_opts_default(&o);
    assert_true(isnan(o.oem_captive_weight));
    assert_true(o.oem_psi_weight == 1);
    o.captive = cap;
    o.captive_thrust = VMM_CAPTIVE_THRUST_MEASURED;
    o.captive_weight = 10;
    o.oem_captive_weight = 1000;
    o.output_error = 1;
    o.oem_max_iter = 3;
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, &rp, &name, 1, &o, &err)) fail_msg("%s", err.msg);
    assert_int_equal(res->ncaptive, 35);
    pred = malloc(3 * cap->n * sizeof *pred);
    assert_non_null(pred);
    if (vmm_captive_predict(pred, rel, cap, &ship, &res->model, VMM_CAPTIVE_THRUST_MEASURED, &err))
        fail_msg("%s", err.msg);
    for (i = 0; i < cap->n; i++) {
        const double meas[3] = {cap->row[i].X, cap->row[i].Y, cap->row[i].N};
        for (d = 0; d < 3; d++) {
            const double e = meas[d] - pred[3 * i + d];
            J += 1000 / res->captive_s2free[d] * e * e;
        }
    }
    print_message("captive weight 1000 (regression 10: weights %g %g %g): captive J %.9e, recomputed %.9e\n",
                  res->captive_w[0], res->captive_w[1], res->captive_w[2], res->oem.cost_captive, J);
    for (d = 0; d < 3; d++) assert_true(res->captive_w[d] == 10);
    assert_true(J > 0);
    assert_close(res->oem.cost_captive, J, 1e-9, 0);
    vmm_identify_result_free(res);
    vmm_run_free(&tr);
    free(pred);
    free(res);
    free(cap);
    free(text);
}

/* One usage error: vmm CMD --ship data/wpcc.ship OPTS RUN exits 2 with msg in its output. */
static void usage_error(char *out, const char *dir, const char *run, const char *cmd, const char *opts,
                        const char *msg)
{
    if (!strcmp(cmd, "identify"))
        assert_int_equal(vmm_test_run(out, 65536, "%s identify --ship data/wpcc.ship --out %s/p.params %s %s",
                                      vmm_test_prog(), dir, opts, run),
                         2);
    else
        assert_int_equal(
            vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship %s %s %s", vmm_test_prog(), opts, run, run),
            2);
    print_message("%s %s: %s", cmd, opts, out);
    assert_non_null(strstr(out, msg));
}

/* Bad values: a heading weight <= 0 or not finite is an error of vmm_oem_refine (the result
 * untouched); on the command line both options' bad values and missing companions exit 2, and
 * vmm identify reports a heading weight it was given (the default wide preset: e_pos 0.05 m,
 * e_psi 0.5 deg, so sigma_pos 0.01667 m and sigma_psi 0.1667 deg). */
static void test_bad_values(void **state)
{
    static const double bad[4] = {0, -1, NAN, INFINITY};
    vmm_run tr;
    vmm_oem_span sp;
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_err err = VMM_ERR_INIT;
    char *out = malloc(65536);
    const char *dir = vmm_test_tmpdir();
    char run[512];
    size_t k;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(out);
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.1);
    oem_span_of(&sp, &tr, "zigzag 20/20");
    vmm_oem_opts_default(&o);
    vmm_oem_result_init(&res);
    for (k = 0; k < 4; k++) {
        o.psi_weight = bad[k];
        assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "heading weight"));
        assert_null(res.rmse);
    }
    o.psi_weight = 1;
    for (k = 0; k < 2; k++) {
        o.run_weight = k ? 2 : -1;
        assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "run weight"));
        assert_null(res.rmse);
    }
    snprintf(run, sizeof run, "%s/z.csv", dir);
    if (vmm_run_write(&tr, run, &err)) fail_msg("%s", err.msg);
    usage_error(out, dir, run, "identify", "--output-error --oem-psi-weight 0", "--oem-psi-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-psi-weight nan",
                "--oem-psi-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-psi-weight x", "--oem-psi-weight: expected");
    usage_error(out, dir, run, "identify", "--oem-psi-weight 2", "--oem-psi-weight needs --output-error");
    usage_error(out, dir, run, "identify", "--output-error --oem-captive-weight -3",
                "--oem-captive-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-captive-weight 3",
                "--oem-captive-weight needs --output-error and --captive");
    usage_error(out, dir, run, "identify", "--output-error --oem-run-weight runs",
                "--oem-run-weight: expected samples|equal, got runs");
    usage_error(out, dir, run, "identify", "--oem-run-weight equal", "--oem-run-weight needs --output-error");
    usage_error(out, dir, run, "cv", "--output-error --oem-run-weight 1",
                "--oem-run-weight: expected samples|equal, got 1");
    usage_error(out, dir, run, "cv", "--oem-run-weight samples", "--oem-run-weight needs --output-error");
    usage_error(out, dir, run, "cv", "--output-error --oem-psi-weight -1", "--oem-psi-weight: expected");
    usage_error(out, dir, run, "cv", "--oem-psi-weight 2", "--oem-psi-weight needs --output-error");
    usage_error(out, dir, run, "cv", "--output-error --oem-captive-weight 0",
                "--oem-captive-weight: expected");
    usage_error(out, dir, run, "cv", "--output-error --oem-captive-weight 3",
                "--oem-captive-weight needs --output-error and --captive");
    /* the weights are reported: one # line with both, absent at the defaults */
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-iterations 1 "
                     "--oem-psi-weight 2.5 %s",
                     vmm_test_prog(), dir, run),
        0);
    assert_non_null(strstr(out,
                           "# output error: residual weights: sigma_pos 0.01667 m, sigma_psi 0.1667 deg, "
                           "heading weight 2.5 (--oem-psi-weight)\n"));
    assert_int_equal(
        vmm_test_run(
            out, 65536,
            "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-iterations 1 %s",
            vmm_test_prog(), dir, run),
        0);
    assert_null(strstr(out, "residual weights"));
    assert_null(strstr(out, "run weights"));
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-iterations 1 "
                     "--oem-run-weight equal %s",
                     vmm_test_prog(), dir, run),
        0);
    assert_non_null(strstr(out, "# output error: run weights equal (--oem-run-weight equal)"));
    vmm_run_free(&tr);
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_psi_weight_objective),
        cmocka_unit_test(test_run_weight_objective),
        cmocka_unit_test(test_captive_weight),
        cmocka_unit_test(test_bad_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
