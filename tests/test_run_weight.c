/* The regression's run weights (vmm_identify_opts.run_weight, run_weights; vmm_regress_extra.run_w)
 * against independent references: the explicitly weighted normal equations of the core's rows,
 * solved here by Gaussian elimination; a run of weight 2 against the same run given twice (one
 * regression, the whole two-pass identification and the collinearity report); equal weights
 * N / (R N_j) from the runs' sample counts; the default (weight 1) bit for bit; the command line. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/collinearity.h"
#include "vmm/host/identify.h"
#include "vmm/host/manoeuvre.h"

#include "wpcc_truth.h"

/* A synthetic smoothed run of n samples: u, v, r, delta, thrust as sines of their own frequencies
 * (k shifts them, so the runs differ), accelerations that no model term explains exactly (the
 * regressions have residuals, so the weights matter). */
static void synth_run(vmm_smoothed_run *d, size_t n, int k, const char *name)
{
    size_t i;
    double f = 1.0 + 0.37 * k;
    memset(d, 0, sizeof *d);
    d->n = n;
    d->name = name;
    d->t = calloc(n, sizeof *d->t);
    d->x = calloc(n * VMM_NX, sizeof *d->x);
    d->acc = calloc(n * VMM_NV, sizeof *d->acc);
    d->c = calloc(n, sizeof *d->c);
    assert_true(d->t && d->x && d->acc && d->c);
    for (i = 0; i < n; i++) {
        double t = 0.1 * (double)i;
        VMM_STATE_AT(d->x, i)[VMM_U] = (vmm_real)(ship.speed * (0.9 + 0.08 * sin(0.05 * f * t)));
        VMM_STATE_AT(d->x, i)[VMM_V] = (vmm_real)(0.06 * sin(0.13 * f * t + 0.3 * k));
        VMM_STATE_AT(d->x, i)[VMM_R] = (vmm_real)(0.05 * cos(0.21 * f * t));
        VMM_ACC_AT(d->acc, i)[0] = (vmm_real)(0.004 * cos(0.7 * f * t) + 0.001 * k);
        VMM_ACC_AT(d->acc, i)[1] = (vmm_real)(0.003 * sin(0.9 * f * t));
        VMM_ACC_AT(d->acc, i)[2] = (vmm_real)(0.002 * sin(1.3 * f * t + k));
        d->c[i].delta = (vmm_real)(0.35 * sin(0.11 * f * t + 0.5 * k));
        d->c[i].thrust = (vmm_real)(30 + 6 * sin(0.017 * f * t + k));
        d->t[i] = t;
    }
}

/* Solves A x = b (n x n, row-major, overwritten) by Gaussian elimination with partial pivoting. */
static void gauss(double *x, double *A, double *b, size_t n)
{
    size_t i, j, k;
    for (k = 0; k < n; k++) {
        size_t piv = k;
        for (i = k + 1; i < n; i++)
            if (fabs(A[i * n + k]) > fabs(A[piv * n + k])) piv = i;
        if (piv != k) {
            double t;
            for (j = 0; j < n; j++) {
                t = A[k * n + j];
                A[k * n + j] = A[piv * n + j];
                A[piv * n + j] = t;
            }
            t = b[k];
            b[k] = b[piv];
            b[piv] = t;
        }
        assert_true(A[k * n + k] != 0);
        for (i = k + 1; i < n; i++) {
            double m = A[i * n + k] / A[k * n + k];
            for (j = k; j < n; j++) A[i * n + j] -= m * A[k * n + j];
            b[i] -= m * b[k];
        }
    }
    for (k = n; k-- > 0;) {
        double s = b[k];
        for (j = k + 1; j < n; j++) s -= A[k * n + j] * x[j];
        x[k] = s / A[k * n + k];
    }
}

static void free_runs(vmm_smoothed_run *d, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) vmm_smoothed_run_free(&d[i]);
}

/* The largest relative difference of the free coefficients of a and b (relative to the largest
 * |coefficient| of the dof) */
static double coef_diff(const vmm_model *a, const vmm_model *b)
{
    double worst = 0;
    int d;
    for (d = 0; d < 3; d++) {
        size_t k, n = vmm_model_nterms(a, (vmm_dof)d);
        const vmm_real *ca = vmm_model_coef_c(a, (vmm_dof)d), *cb = vmm_model_coef_c(b, (vmm_dof)d);
        double big = 0;
        for (k = 0; k < n; k++) big = fmax(big, fabs((double)ca[k]));
        for (k = 0; k < n; k++)
            if (big > 0) worst = fmax(worst, fabs((double)ca[k] - (double)cb[k]) / big);
    }
    return worst;
}

/* Equal weights N / (R N_j) over three synthetic runs of 300, 500 and 900 samples: the
 * regression equals the explicitly weighted normal equations sum_j w_j X_j^T X_j b = sum_j w_j
 * X_j^T y_j, built here from the core's rows (vmm_invdyn_rows) and solved by elimination; R^2
 * is the weighted one; and it differs from the unweighted regression (the weights act). */
static void test_weighted_normal_equations(void **state)
{
    static const size_t len[3] = {300, 500, 900};
    vmm_smoothed_run data[3];
    vmm_model init, tmpl, m, m1;
    vmm_lsq_result *reg = malloc(3 * sizeof *reg);
    vmm_system *sys = malloc(sizeof *sys);
    vmm_invdyn_reg *id = malloc(sizeof *id);
    vmm_regress_extra ex;
    vmm_err err = VMM_ERR_INIT;
    double w[3], r2[3], ntot = 0, worst = 0;
    size_t r, i, j, k;
    int d;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    assert_true(reg && sys && id);
    for (r = 0; r < 3; r++) {
        synth_run(&data[r], len[r], (int)r, r == 0 ? "run a" : r == 1 ? "run b" : "run c");
        ntot += (double)len[r];
    }
    for (r = 0; r < 3; r++) w[r] = ntot / (3.0 * (double)len[r]);
    assert_int_equal(vmm_brix(&init, &ship, VMM_XUDOT_PUBLISHED), VMM_OK);
    memset(&ex, 0, sizeof ex);
    ex.run_w = w;
    if (vmm_identify_regress_x(&m, reg, r2, NULL, NULL, &ship, VMM_MAVMM, &init, VMM_THRUST_GIVEN, data, 3, 0,
                               0, NULL, 0, &ex, &err))
        fail_msg("%s", err.msg);
    /* the reference: the template as the regression builds it, the rows of the core */
    assert_int_equal(vmm_model_init(&tmpl, VMM_MAVMM, &ship), VMM_OK);
    vmm_model_copy_added_masses(&tmpl, &init);
    assert_int_equal(vmm_identify_structural_reduce(&tmpl, NULL, 0), 0);
    assert_int_equal(vmm_system_init(sys, &ship, &tmpl, VMM_THRUST_GIVEN), VMM_OK);
    assert_int_equal(vmm_invdyn_reg_init(id, sys), VMM_OK);
    {
        /* A[d] = sum w x x^T, B[d][l] = sum w x l_l (label l: 0 the force, 1 + j the tied monomials) */
        double A[3][VMM_MAX_TERMS * VMM_MAX_TERMS], B[3][VMM_LSQ_MAX_LABELS][VMM_MAX_TERMS];
        double b[3][VMM_MAX_TERMS], rhs[VMM_MAX_TERMS], Ac[VMM_MAX_TERMS * VMM_MAX_TERMS];
        double sw = 0, sy[3] = {0, 0, 0}, syy[3] = {0, 0, 0}, ssr[3] = {0, 0, 0};
        const int order[3] = {VMM_DOF_X, VMM_DOF_N, VMM_DOF_Y}; /* Y's label needs N */
        int oi;
        memset(A, 0, sizeof A);
        memset(B, 0, sizeof B);
        for (r = 0; r < 3; r++)
            for (i = 0; i < data[r].n; i++) {
                vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
                assert_int_equal(vmm_invdyn_rows(feat, lab, sys, id->nfree,
                                                 (const size_t(*)[VMM_MAX_TERMS])id->free_idx, id->ntied,
                                                 id->tied_idx, VMM_STATE_AT(data[r].x, i),
                                                 VMM_ACC_AT(data[r].acc, i), &data[r].c[i]),
                                 VMM_OK);
                for (d = 0; d < 3; d++) {
                    size_t p = id->nfree[d], nl = id->acc[d].nl;
                    for (j = 0; j < p; j++) {
                        for (k = 0; k < p; k++)
                            A[d][j * p + k] += w[r] * (double)feat[d][j] * (double)feat[d][k];
                        for (k = 0; k < nl; k++) B[d][k][j] += w[r] * (double)feat[d][j] * (double)lab[d][k];
                    }
                }
            }
        for (oi = 0; oi < 3; oi++) {
            size_t p;
            d = order[oi];
            p = id->nfree[d];
            for (j = 0; j < p; j++) {
                rhs[j] = B[d][0][j];
                if (d == VMM_DOF_Y)
                    for (k = 0; k < id->ntied; k++)
                        rhs[j] -= (double)tmpl.N[id->tied_idx[k]] / (double)tmpl.x_r_prime * B[d][1 + k][j];
            }
            memcpy(Ac, A[d], p * p * sizeof *Ac);
            gauss(b[d], Ac, rhs, p);
            for (j = 0; j < p; j++) vmm_model_coef(&tmpl, (vmm_dof)d)[id->free_idx[d][j]] = (vmm_real)b[d][j];
            for (j = 0; j < p; j++) {
                double got = (double)vmm_model_coef_c(&m, (vmm_dof)d)[id->free_idx[d][j]], big = 0;
                for (k = 0; k < p; k++) big = fmax(big, fabs(b[d][k]));
                worst = fmax(worst, fabs(got - b[d][j]) / big);
            }
        }
        /* the weighted R^2 from the reference's residuals */
        for (r = 0; r < 3; r++)
            for (i = 0; i < data[r].n; i++) {
                vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
                (void)vmm_invdyn_rows(feat, lab, sys, id->nfree, (const size_t(*)[VMM_MAX_TERMS])id->free_idx,
                                      id->ntied, id->tied_idx, VMM_STATE_AT(data[r].x, i),
                                      VMM_ACC_AT(data[r].acc, i), &data[r].c[i]);
                for (d = 0; d < 3; d++) {
                    double y = (double)lab[d][0], e;
                    if (d == VMM_DOF_Y)
                        for (k = 0; k < id->ntied; k++)
                            y -= (double)tmpl.N[id->tied_idx[k]] / (double)tmpl.x_r_prime *
                                 (double)lab[d][1 + k];
                    e = y;
                    for (j = 0; j < id->nfree[d]; j++) e -= b[d][j] * (double)feat[d][j];
                    ssr[d] += w[r] * e * e;
                    sy[d] += w[r] * y;
                    syy[d] += w[r] * y * y;
                }
                sw += w[r];
            }
        for (d = 0; d < 3; d++) {
            double want = 1 - ssr[d] / (syy[d] - sy[d] * sy[d] / sw);
            print_message("dof %c: weighted R^2 %.12f (reference %.12f)\n", "XYN"[d], r2[d], want);
            assert_close(r2[d], want, 1e-9, 1e-9);
        }
        assert_close(sw, ntot, 1e-12, 0); /* the weights sum to the samples' total */
    }
    print_message("equal run weights %.4f %.4f %.4f: largest relative difference from the weighted normal "
                  "equations %.3g\n",
                  w[0], w[1], w[2], worst);
    assert_true(worst < 1e-8);
    /* the weights act: unweighted, other coefficients */
    if (vmm_identify_regress_x(&m1, reg, NULL, NULL, NULL, &ship, VMM_MAVMM, &init, VMM_THRUST_GIVEN, data, 3,
                               0, 0, NULL, 0, NULL, &err))
        fail_msg("%s", err.msg);
    print_message("equal against sample weights: relative difference %.3g\n", coef_diff(&m, &m1));
    assert_true(coef_diff(&m, &m1) > 1e-4);
    /* weights 1 given explicitly: the default's bits */
    {
        double one[3] = {1, 1, 1};
        vmm_model m2;
        ex.run_w = one;
        if (vmm_identify_regress_x(&m2, reg, NULL, NULL, NULL, &ship, VMM_MAVMM, &init, VMM_THRUST_GIVEN,
                                   data, 3, 0, 0, NULL, 0, &ex, &err))
            fail_msg("%s", err.msg);
        for (d = 0; d < 3; d++)
            assert_memory_equal(vmm_model_coef_c(&m1, (vmm_dof)d), vmm_model_coef_c(&m2, (vmm_dof)d),
                                vmm_model_nterms(&m1, (vmm_dof)d) * sizeof(vmm_real));
    }
    free_runs(data, 3);
    free(reg);
    free(sys);
    free(id);
}

/* A run of weight 2 is the run given twice: the same coefficients, R^2 and residual variance (the
 * standard errors differ by the degrees of freedom only: n - p rows against 2 n_a + ... - p). */
static void test_weight_two_is_run_twice(void **state)
{
    vmm_smoothed_run a[3], b[4];
    vmm_model init, m1, m2;
    vmm_lsq_result *g1 = malloc(3 * sizeof *g1), *g2 = malloc(3 * sizeof *g2);
    vmm_regress_extra ex;
    vmm_err err = VMM_ERR_INIT;
    double w[3] = {2, 1, 1}, q1[3], q2[3];
    int d;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    assert_true(g1 && g2);
    synth_run(&a[0], 400, 0, "run a");
    synth_run(&a[1], 600, 1, "run b");
    synth_run(&a[2], 700, 2, "run c");
    synth_run(&b[0], 400, 0, "run a");
    synth_run(&b[1], 400, 0, "run a again");
    synth_run(&b[2], 600, 1, "run b");
    synth_run(&b[3], 700, 2, "run c");
    assert_int_equal(vmm_brix(&init, &ship, VMM_XUDOT_PUBLISHED), VMM_OK);
    memset(&ex, 0, sizeof ex);
    ex.run_w = w;
    if (vmm_identify_regress_x(&m1, g1, q1, NULL, NULL, &ship, VMM_MAVMM, &init, VMM_THRUST_GIVEN, a, 3, 0, 0,
                               NULL, 0, &ex, &err))
        fail_msg("%s", err.msg);
    if (vmm_identify_regress_x(&m2, g2, q2, NULL, NULL, &ship, VMM_MAVMM, &init, VMM_THRUST_GIVEN, b, 4, 0, 0,
                               NULL, 0, NULL, &err))
        fail_msg("%s", err.msg);
    print_message("weight 2 against twice: coefficients %.3g relative\n", coef_diff(&m1, &m2));
    assert_true(coef_diff(&m1, &m2) < 1e-7);
    for (d = 0; d < 3; d++) {
        double p = (double)g1[d].p, dof1 = (double)g1[d].n - p, dof2 = (double)g2[d].n - p;
        assert_close(q1[d], q2[d], 1e-11, 1e-12);
        assert_close((double)g1[d].ssr, (double)g2[d].ssr, 1e-9, 0);
        /* sigma2 = SSR / (rows - p): the rows differ, the SSR not */
        assert_close((double)g1[d].sigma2 * dof1, (double)g2[d].sigma2 * dof2, 1e-9, 0);
        assert_close((double)g1[d].se[0] * sqrt(dof1), (double)g2[d].se[0] * sqrt(dof2), 1e-8, 0);
    }
    free_runs(a, 3);
    free_runs(b, 4);
    free(g1);
    free(g2);
}

/* The whole identification (two passes: the filter model's regression weighted too, then the
 * smoothing with it) with run weights 2, 1 against the first run given twice; equal weights;
 * the collinearity report weighted alike. */
static void test_identify_weights(void **state)
{
    vmm_run tr[2];
    const vmm_run *p1[2], *p2[3];
    const char *n1[2] = {"zigzag 10/10", "zigzag -20/20"},
               *n2[3] = {"zigzag 10/10", "zigzag 10/10 again", "zigzag -20/20"};
    vmm_identify_opts o;
    vmm_identify_result *ra = malloc(sizeof *ra), *rb = malloc(sizeof *rb), *rc = malloc(sizeof *rc);
    vmm_err err = VMM_ERR_INIT;
    double w[2] = {2, 1};
    size_t r;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    assert_true(ra && rb && rc);
    vmm_test_simulate(&tr[0], &ship, &truth, VMM_MAN_ZIGZAG, 10, 10, -1, 0.05);
    vmm_test_simulate(&tr[1], &ship, &truth, VMM_MAN_ZIGZAG, -20, 20, -1, 0.05);
    p1[0] = p2[0] = p2[1] = &tr[0];
    p1[1] = p2[2] = &tr[1];
    vmm_identify_opts_default(&o);
    o.kind = VMM_LVMM; /* not the truth's structure: residuals, so the weights matter */
    /* the filter model of pass 2 regressed with the weights too: the MAVMM (the AVMM sits at a
       collinearity limit on these two runs, where the features it drops flip with the last bits) */
    o.filter_kind = VMM_MAVMM;
    vmm_identify_result_init(ra);
    vmm_identify_result_init(rb);
    vmm_identify_result_init(rc);
    o.run_weights = w;
    if (vmm_identify(ra, &ship, p1, n1, 2, &o, &err)) fail_msg("%s", err.msg);
    o.run_weights = NULL;
    if (vmm_identify(rb, &ship, p2, n2, 3, &o, &err)) fail_msg("%s", err.msg);
    if (vmm_identify(rc, &ship, p1, n1, 2, &o, &err)) fail_msg("%s", err.msg);
    assert_null(rc->run_w);
    assert_non_null(ra->run_w);
    print_message("filter model dropped: '%s' / '%s'; filter models %.3g relative\n", ra->filter_dropped,
                  rb->filter_dropped, coef_diff(&ra->filter_model, &rb->filter_model));
    print_message("identify, weight 2 against twice: %.3g relative; against weight 1: %.3g\n",
                  coef_diff(&ra->model, &rb->model), coef_diff(&ra->model, &rc->model));
    assert_true(coef_diff(&ra->model, &rb->model) < 1e-9);
    assert_true(coef_diff(&ra->model, &rc->model) > 1e-4);
    assert_close(ra->r2[1], rb->r2[1], 1e-10, 1e-10);
    /* the filter model of the last pass's input: weighted as well */
    assert_true(coef_diff(&ra->filter_model, &rb->filter_model) < 1e-9);
    assert_true(coef_diff(&ra->filter_model, &rc->filter_model) > 1e-6);
    /* the collinearity report: the VIFs and correlations of the weighted rows (the sample counts
       are rows, so those lines differ) */
    {
        char *ba = NULL, *bb = NULL, *la, *lb;
        size_t sa = 0, sb = 0;
        FILE *fa = open_memstream(&ba, &sa), *fb = open_memstream(&bb, &sb);
        int nvif = 0;
        assert_true(fa && fb);
        assert_int_equal(vmm_collinearity_report(fa, ra, &ship, o.thrust_source, o.rank_tol, &err), 0);
        assert_int_equal(vmm_collinearity_report(fb, rb, &ship, o.thrust_source, o.rank_tol, &err), 0);
        fclose(fa);
        fclose(fb);
        for (la = strstr(ba, ":   VIF "), lb = strstr(bb, ":   VIF "); la && lb;
             la = strstr(la + 1, ":   VIF "), lb = strstr(lb + 1, ":   VIF ")) {
            /* name value pairs, the values printed to 4 digits: equal within that */
            char xa[1024], xb[1024], *sa_, *sb_, *ta, *tb;
            snprintf(xa, sizeof xa, "%.*s", (int)strcspn(la, "\n"), la);
            snprintf(xb, sizeof xb, "%.*s", (int)strcspn(lb, "\n"), lb);
            for (ta = strtok_r(xa, " ", &sa_), tb = strtok_r(xb, " ", &sb_); ta || tb;
                 ta = strtok_r(NULL, " ", &sa_), tb = strtok_r(NULL, " ", &sb_)) {
                char *ea, *eb;
                double va, vb;
                assert_true(ta && tb);
                va = strtod(ta, &ea);
                vb = strtod(tb, &eb);
                if (*ea || *eb || ea == ta) assert_string_equal(ta, tb);
                else assert_close(va, vb, 2e-3, 0);
            }
            nvif++;
        }
        assert_int_equal(nvif, 3);
        /* and not the unweighted report's */
        {
            char *bc = NULL;
            size_t sc = 0;
            FILE *fc = open_memstream(&bc, &sc);
            assert_non_null(fc);
            assert_int_equal(vmm_collinearity_report(fc, rc, &ship, o.thrust_source, o.rank_tol, &err), 0);
            fclose(fc);
            assert_true(strcmp(strstr(ba, ":   VIF "), strstr(bc, ":   VIF ")) != 0);
            free(bc);
        }
        free(ba);
        free(bb);
    }
    /* equal: N / (R N_j) from the smoothed (trimmed) sample counts, summing to N */
    o.run_weight = VMM_OEM_RUN_WEIGHT_EQUAL;
    if (vmm_identify(ra, &ship, p1, n1, 2, &o, &err)) fail_msg("%s", err.msg);
    assert_non_null(ra->run_w);
    {
        double nt = (double)(ra->data[0].n + ra->data[1].n);
        for (r = 0; r < 2; r++) assert_close(ra->run_w[r], nt / (2.0 * (double)ra->data[r].n), 1e-15, 0);
        assert_true(ra->data[0].n != ra->data[1].n);
        print_message("equal: weights %.4f %.4f (samples %zu %zu)\n", ra->run_w[0], ra->run_w[1],
                      ra->data[0].n, ra->data[1].n);
    }
    /* a bad explicit weight: an error naming the run */
    {
        double bad[2] = {1, -1};
        o.run_weights = bad;
        assert_int_equal(vmm_identify(rb, &ship, p1, n1, 2, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "zigzag -20/20"));
        assert_non_null(strstr(err.msg, "run weight"));
    }
    vmm_identify_result_free(ra);
    vmm_identify_result_free(rb);
    vmm_identify_result_free(rc);
    free(ra);
    free(rb);
    free(rc);
    for (r = 0; r < 2; r++) vmm_run_free(&tr[r]);
}

/* vmm identify --run-weight: the line it prints, a bad value's usage error (exit 2) */
static void test_cli(void **state)
{
    char dir[512], out[16384];
    const char *v = vmm_test_prog();
    int rc;
    (void)state;
    snprintf(dir, sizeof dir, "%s", vmm_test_tmpdir());
    rc = vmm_test_run(
        out, sizeof out,
        "%s simulate --ship data/wpcc.ship --params data/wpcc_mavmm.params --manoeuvre zigzag:10/10 "
        "--dt 0.05 --out %s/a.csv && %s simulate --ship data/wpcc.ship --params "
        "data/wpcc_mavmm.params --manoeuvre zigzag:-20/20 --dt 0.05 --out %s/b.csv",
        v, dir, v, dir);
    assert_int_equal(rc, 0);
    rc = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --model lvmm --run-weight equal %s/a.csv %s/b.csv "
                      "--out %s/e.params",
                      v, dir, dir, dir);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "# regression: run weights equal (--run-weight equal)"));
    rc = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --model lvmm %s/a.csv %s/b.csv --out %s/s.params", v,
                      dir, dir, dir);
    assert_int_equal(rc, 0);
    assert_null(strstr(out, "run weights equal"));
    rc = vmm_test_run(out, sizeof out,
                      "%s identify --ship data/wpcc.ship --run-weight runs %s/a.csv --out %s/x.params", v,
                      dir, dir);
    print_message("%s", out);
    assert_int_equal(rc, 2);
    assert_non_null(strstr(out, "--run-weight"));
    rc = vmm_test_run(out, sizeof out, "%s cv --ship data/wpcc.ship --run-weight runs %s/a.csv %s/b.csv", v,
                      dir, dir);
    print_message("%s", out);
    assert_non_null(strstr(out, "--run-weight"));
    assert_int_equal(rc, 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weighted_normal_equations),
        cmocka_unit_test(test_weight_two_is_run_twice),
        cmocka_unit_test(test_identify_weights),
        cmocka_unit_test(test_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
