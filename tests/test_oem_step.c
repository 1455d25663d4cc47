/* The output-error refinement's simulation step of several log samples (vmm_oem_opts.max_step,
 * `--oem-step`): K = 1 gives the full-rate refinement bit for bit; at K > 1 the truth model is
 * recovered from its CVODE zigzags (not integrated by the refinement's RK4) within the full-rate
 * bounds; the start model's residuals against an independent simulation on the same grid; the
 * analytic sensitivities on the grid against central differences of that simulation, the
 * residuals against the means of the grid samples' windows (missing values included); the same
 * result on 1 and 2 threads; the standard errors of K = 1 kept at K = 3 and 5; bad usage. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/num.h"
#include "vmm/host/oem.h"
#include "vmm/host/oem_sens.h"
#include "vmm/host/sim.h"

#include "wpcc_truth.h"

#include "oem_fixtures.h"

/* the spans over the two zigzags from their exact first states, and the start: every free
 * coefficient 5 % off, the initial states off (test_oem's) */
static void start_of(vmm_model *start, vmm_oem_span *sp, const vmm_run *tr, size_t n)
{
    size_t r;
    oem_perturbed(start);
    for (r = 0; r < n; r++) {
        oem_span_of(&sp[r], &tr[r], r ? "zigzag -10/10" : "zigzag 20/20");
        sp[r].x_init[0] += 0.02;
        sp[r].x_init[1] -= 0.01;
        sp[r].x_init[2] += 0.002;
        sp[r].x_init[3] *= 1.01;
        sp[r].x_init[4] += 0.002;
        sp[r].x_init[5] -= 0.001;
    }
}

static void refine(vmm_oem_result *res, const vmm_model *start, const vmm_oem_span *sp, size_t n,
                   double max_step, int threads)
{
    vmm_oem_opts o;
    vmm_err err = VMM_ERR_INIT;
    vmm_oem_opts_default(&o);
    o.max_step = max_step;
    o.threads = threads;
    vmm_oem_result_init(res);
    if (vmm_oem_refine(res, &ship, start, VMM_THRUST_GIVEN, sp, n, &o, &err)) fail_msg("%s", err.msg);
}

/* the same refinement, bit for bit */
static void assert_same(const vmm_oem_result *a, const vmm_oem_result *b, size_t nruns)
{
    assert_memory_equal(&a->model, &b->model, sizeof a->model);
    assert_memory_equal(a->cov, b->cov, a->ncoef * a->ncoef * sizeof *a->cov);
    assert_memory_equal(a->x_init, b->x_init, 6 * nruns * sizeof *a->x_init);
    assert_memory_equal(a->rmse, b->rmse, nruns * sizeof *a->rmse);
    assert_true(a->cost == b->cost && a->cost_start == b->cost_start && a->sigma2 == b->sigma2);
    assert_int_equal(a->iterations, b->iterations);
    assert_int_equal(a->nobs, b->nobs);
}

/* samples on the grid of a span of n rows at K rows per step: every K-th from the first, and the
 * last */
static size_t grid_samples(size_t n, size_t K)
{
    size_t i, m = 0;
    for (i = 0; i < n; i++)
        if (i % K == 0 || i + 1 == n) m++;
    return m;
}

/* K = 1 is the full-rate refinement bit for bit: on 10 Hz zigzags a step of 0.03 s and
 * max_step 0 (the default) give the same result; on 100 Hz zigzags a step below 2 dt (0.015 s) and 0 do. */
static void test_k1_is_full_rate(void **state)
{
    vmm_run tr[2];
    vmm_oem_span sp[2];
    vmm_oem_result a, b;
    vmm_model start;
    size_t r;
    int q;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    for (q = 0; q < 2; q++) {
        const double dt = q ? 0.01 : 0.1;
        oem_zigzag(&tr[0], &truth, 20, 20, dt);
        oem_zigzag(&tr[1], &truth, -10, 10, dt);
        start_of(&start, sp, tr, 2);
        refine(&a, &start, sp, 2, 0, 0);
        refine(&b, &start, sp, 2, q ? 0.015 : 0.03, 0);
        print_message("K = 1 at dt %.2f s: %d iterations, J %.6e, nobs %zu, step %zu..%zu and %zu..%zu\n", dt,
                      b.iterations, b.cost, b.nobs, a.step_min, a.step_max, b.step_min, b.step_max);
        assert_int_equal(a.step_max, 1);
        assert_int_equal(b.step_min, 1);
        assert_int_equal(b.step_max, 1);
        assert_int_equal(b.nobs, 3 * (tr[0].n + tr[1].n));
        assert_same(&a, &b, 2);
        vmm_oem_result_free(&a);
        vmm_oem_result_free(&b);
        for (r = 0; r < 2; r++) vmm_run_free(&tr[r]);
    }
}

/* At K > 1 on test_oem's noise-free CVODE zigzags (100 Hz) from the start 5 % off: converged,
 * J down by 1e6, every coefficient within 1 % of its standard error at the campaign's noise
 * (test_oem's full-rate bound; measured 2.3e-3 at K = 3, 5.6e-3 at K = 5), the initial states
 * within 1e-6 (K = 3) and 5e-6 (K = 5) and the position RMSE below 1e-5 m. Besides RK4's
 * truncation error (as h^4) the grid state is compared with its window's mean: an offset of
 * x'' h (h + 1) dt^2 / 6 (h = 1, 2), about 1e-6 m here (position RMSE 3.6e-7 m at K = 3, 1.4e-6
 * m at K = 5; initial x0 2.0e-6 m at K = 5), four orders below the campaign's noise. The
 * relative coefficient error (K = 1: 2.6e-4), on Ythrustdelta, the weakest term: 1.0e-3 at K = 3
 * (a step of 0.03 s) within 2e-3, 1.8e-3 at K = 5 (0.05 s) within 2.5e-3. n_obs counts the
 * samples on the grid. */
static void test_recovery_on_the_grid(void **state)
{
    static const struct {
        double step;
        size_t K;
        double rel;
        double xtol;
    } cases[] = {{0.03, 3, 2e-3, 1e-6}, {0.05, 5, 2.5e-3, 5e-6}};
    vmm_run tr[2];
    vmm_oem_span sp[2];
    vmm_oem_result res;
    vmm_model start;
    char worst[VMM_NAME_MAX] = "";
    size_t q, r, j;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    oem_zigzag(&tr[0], &truth, 20, 20, 0.01);
    oem_zigzag(&tr[1], &truth, -10, 10, 0.01);
    for (q = 0; q < sizeof cases / sizeof *cases; q++) {
        double w, ws;
        start_of(&start, sp, tr, 2);
        refine(&res, &start, sp, 2, cases[q].step, 0);
        w = oem_worst_rel(&res.model, worst, sizeof worst);
        ws = oem_worst_se(&res);
        print_message(
            "step %.2f s (K %zu): %d iterations, J %.3e -> %.3e, n_obs %zu, worst %s %.2e, %.2e se, "
            "RMSE %.2e %.2e m\n",
            cases[q].step, res.step_max, res.iterations, res.cost_start, res.cost, res.nobs, worst, w, ws,
            res.rmse[0], res.rmse[1]);
        assert_int_equal(res.step_min, cases[q].K);
        assert_int_equal(res.step_max, cases[q].K);
        assert_int_equal(res.nobs,
                         3 * (grid_samples(tr[0].n, cases[q].K) + grid_samples(tr[1].n, cases[q].K)));
        assert_true(res.converged);
        assert_true(res.cost < 1e-6 * res.cost_start);
        assert_true(ws < 0.01);
        assert_true(w < cases[q].rel);
        for (r = 0; r < 2; r++) {
            vmm_oem_span ex;
            oem_span_of(&ex, &tr[r], "");
            for (j = 0; j < 6; j++) assert_close(VMM_STATE_AT(res.x_init, r)[j], ex.x_init[j], 0, cases[q].xtol);
            assert_true(res.rmse[r] < 1e-5);
        }
        vmm_oem_result_free(&res);
    }
    for (r = 0; r < 2; r++) vmm_run_free(&tr[r]);
}

/* ---- an independent simulation on the grid: RK4 from grid sample to grid sample, the stages'
 * controls the log's interpolated linearly in time (at the step's midpoint) ---- */

typedef struct grid_c {
    vmm_controls c0, cm, c1;
} grid_c;

static int grid_controls(void *u, vmm_controls *c, int stage, double t, const double *x, vmm_err *err)
{
    const grid_c *g = u;
    (void)t;
    (void)x;
    (void)err;
    *c = stage == 0 ? g->c0 : stage == 3 ? g->c1 : g->cm;
    return 0;
}

/* the log's controls at time tm, linear between its samples t[n], c[n] */
static vmm_controls interp(const double *t, const vmm_controls *c, size_t n, double tm)
{
    size_t i = 0;
    double f;
    vmm_controls r;
    while (i + 2 < n && t[i + 1] <= tm) i++;
    f = (tm - t[i]) / (t[i + 1] - t[i]);
    r.delta = (vmm_real)((double)c[i].delta + f * ((double)c[i + 1].delta - (double)c[i].delta));
    r.thrust = (vmm_real)((double)c[i].thrust + f * ((double)c[i + 1].thrust - (double)c[i].thrust));
    r.rev = (vmm_real)((double)c[i].rev + f * ((double)c[i + 1].rev - (double)c[i].rev));
    return r;
}

/* the measurements of the grid rows g[ng] (every K-th of the log's z[3n], and the last): zg[3ng]
 * the mean of the rows g - h .. g + h (h = (K - 1) / 2; 0 at the first and last grid row; at
 * most the rows before the next grid row), a value missing (NaN) left out with its mirror about
 * g; swg[3ng] the square root of the number averaged (1 with none, zg NaN) */
static void window_means(double *zg, double *swg, const double *z, const size_t *g, size_t ng, size_t K)
{
    size_t i, d;
    int j;
    for (i = 0; i < ng; i++) {
        size_t h = i == 0 || i + 1 == ng ? 0 : (K - 1) / 2;
        if (i + 1 < ng && g[i] + h >= g[i + 1]) h = g[i + 1] - g[i] - 1;
        for (j = 0; j < 3; j++) {
            double sum = 0;
            size_t m = 0;
            if (!isnan(z[3 * g[i] + (size_t)j])) {
                sum = z[3 * g[i] + (size_t)j];
                m = 1;
            }
            for (d = 1; d <= h; d++) {
                const double a = z[3 * (g[i] - d) + (size_t)j], b = z[3 * (g[i] + d) + (size_t)j];
                if (isnan(a) || isnan(b)) continue;
                sum += a + b;
                m += 2;
            }
            zg[3 * i + (size_t)j] = m ? sum / (double)m : NAN;
            swg[3 * i + (size_t)j] = m ? sqrt((double)m) : 1;
        }
    }
}

/* weighted residuals res[3m] of model m's simulation from x_init on the grid rows g[m] of the
 * log (t, c, n rows), against the grid's measurements zg[3m] weighted by swg[3m] */
static void grid_residuals(double *res, const vmm_model *m, const double *t, const double *zg,
                           const double *swg, const vmm_controls *c, size_t n, const size_t *g, size_t ng,
                           const double *x_init, const double *w)
{
    vmm_system sys;
    double x[6], k1[6];
    vmm_status st;
    grid_c gc;
    size_t i;
    int j;
    assert_int_equal(vmm_system_init(&sys, &ship, m, VMM_THRUST_GIVEN), VMM_OK);
    for (j = 0; j < 6; j++) x[j] = x_init[j];
    for (i = 0; i < ng; i++) {
        const double *zi = zg + 3 * i;
        for (j = 0; j < 3; j++) {
            double e = j == 2 ? vmm_wrap_pi(zi[2] - x[2]) : zi[j] - x[j];
            res[3 * i + (size_t)j] = isnan(zi[j]) ? 0 : swg[3 * i + (size_t)j] * e / w[j];
        }
        if (i + 1 < ng) {
            gc.c0 = c[g[i]];
            gc.c1 = c[g[i + 1]];
            gc.cm = interp(t, c, n, t[g[i]] + 0.5 * (t[g[i + 1]] - t[g[i]]));
            assert_int_equal(vmm_sim_rk4_step(x, k1, 0, vmm_system_f, &sys, grid_controls, &gc, t[g[i]], x,
                                              (double)(vmm_real)(t[g[i + 1]] - t[g[i]]), &st, NULL),
                             0);
        }
    }
}

/* The start model's residuals of the refinement on the grid (its rmse_start, against the
 * windows' means) against the independent simulation and means above, on a 100 Hz zigzag with
 * perturbed positions and two missing y0 (one a grid row's, one inside a window) at K = 5 (a
 * midpoint between two samples), 0.04 s (rounded down to the odd K = 3) and 0.08 s (K = 7: the
 * last step of one sample, the window before it cut to its grid row): equal to 1e-12 relative. */
static void test_start_residuals_independent(void **state)
{
    static const struct {
        double step;
        size_t K;
    } cases[] = {{0.05, 5}, {0.04, 3}, {0.08, 7}};
    vmm_run tr;
    vmm_oem_span sp;
    vmm_oem_result res;
    vmm_model start;
    vmm_oem_opts o;
    vmm_err err = VMM_ERR_INIT;
    double *t, *z, *zg, *swg, *res_i, w[3];
    vmm_controls *c;
    size_t *g, n, ng, i, q, npos;
    int jt, jx, jy, jp, jd, jT;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    n = tr.n;
    t = malloc(n * sizeof *t);
    z = malloc(3 * n * sizeof *z);
    c = malloc(n * sizeof *c);
    g = malloc(n * sizeof *g);
    res_i = malloc(3 * n * sizeof *res_i);
    zg = malloc(3 * n * sizeof *zg);
    swg = malloc(3 * n * sizeof *swg);
    assert_true(t && z && c && g && res_i && zg && swg);
    jt = vmm_run_col(&tr, "time");
    jx = vmm_run_col(&tr, "x0");
    jy = vmm_run_col(&tr, "y0");
    jp = vmm_run_col(&tr, "psi");
    jd = vmm_run_col(&tr, "delta");
    jT = vmm_run_col(&tr, "thrust");
    for (i = 0; i < n; i++) { /* the positions perturbed, so the windows' means matter */
        VMM_RUN_AT(&tr, i, jx) += 0.01 * sin(0.7 * (double)i);
        VMM_RUN_AT(&tr, i, jy) -= 0.01 * cos(0.3 * (double)i);
        if (i == 600 || i == 801) VMM_RUN_AT(&tr, i, jy) = NAN;
        t[i] = VMM_RUN_AT(&tr, i, jt);
        z[3 * i] = VMM_RUN_AT(&tr, i, jx);
        z[3 * i + 1] = VMM_RUN_AT(&tr, i, jy);
        z[3 * i + 2] = VMM_RUN_AT(&tr, i, jp);
        c[i].delta = (vmm_real)VMM_RUN_AT(&tr, i, jd);
        c[i].thrust = (vmm_real)VMM_RUN_AT(&tr, i, jT);
        c[i].rev = 0;
    }
    vmm_oem_opts_default(&o);
    w[0] = w[1] = o.sigma_pos;
    w[2] = o.sigma_psi;
    for (q = 0; q < sizeof cases / sizeof *cases; q++) {
        double s = 0, ref;
        start_of(&start, &sp, &tr, 1);
        for (ng = 0, i = 0; i < n; i++)
            if (i % cases[q].K == 0 || i + 1 == n) g[ng++] = i;
        window_means(zg, swg, z, g, ng, cases[q].K);
        grid_residuals(res_i, &start, t, zg, swg, c, n, g, ng, sp.x_init, w);
        for (i = 0, npos = 0; i < ng; i++) {
            const double ex = res_i[3 * i] / swg[3 * i], ey = res_i[3 * i + 1] / swg[3 * i + 1];
            if (isnan(zg[3 * i]) || isnan(zg[3 * i + 1])) continue;
            s += ex * ex + ey * ey;
            npos++;
        }
        ref = o.sigma_pos * sqrt(s / (double)npos);
        o.max_iter = 1;
        o.max_step = cases[q].step;
        vmm_oem_result_init(&res);
        if (vmm_oem_refine(&res, &ship, &start, VMM_THRUST_GIVEN, &sp, 1, &o, &err)) fail_msg("%s", err.msg);
        print_message("K %zu: %zu grid samples; start RMSE %.15e m, independent %.15e m\n", res.step_max, ng,
                      res.rmse_start[0], ref);
        assert_int_equal(res.step_max, cases[q].K);
        assert_int_equal(res.npos[0], npos);
        assert_close(res.rmse_start[0], ref, 1e-12, 0);
        vmm_oem_result_free(&res);
    }
    free(t);
    free(z);
    free(c);
    free(g);
    free(res_i);
    free(zg);
    free(swg);
    vmm_run_free(&tr);
}

/* The analytic sensitivities on the grid (vmm_oem_sens_mid, K = 4 and 5 on 3 s of a 100 Hz
 * zigzag from t = 10 s, the rudder moving; positions perturbed, two missing: a grid row's y0 at
 * K = 5, an x0 inside a window at both) against central differences of the independent grid
 * simulation, the residuals against the windows' means and weighted by them (window_means):
 * every column (16 coefficients, 6 initial states) within 1e-6 of its largest entry, as
 * test_oem_sens's full-rate columns. With the midpoint controls the mean of each step's ends it
 * is vmm_oem_sens bit for bit. */
static void test_sens_on_the_grid(void **state)
{
    enum { N0 = 1000, NR = 301 };
    static const size_t Ks[] = {4, 5};
    vmm_run tr;
    vmm_oem_opts oo;
    static double t[NR], z[3 * NR], gt[NR], gz[3 * NR], gsw[3 * NR], rp[3 * NR], rm[3 * NR];
    static vmm_controls c[NR], gcn[NR], cmid[NR];
    static size_t g[NR];
    double x0[6], w[3], *cols, *cols2, *work, tf = 0;
    int d[3 * VMM_MAX_TERMS];
    size_t k[3 * VMM_MAX_TERMS], nc, nl, i, j, q, ng;
    vmm_oem_coefs cf;
    vmm_oem_sens_run o;
    vmm_system sys;
    vmm_status st;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    assert_true(tr.n > N0 + NR);
    oem_log_rows(t, z, c, x0, &tr, N0, NR, 1);
    z[3 * 50 + 1] = NAN;
    z[3 * 49] = NAN;
    vmm_run_free(&tr);
    vmm_oem_opts_default(&oo);
    w[0] = w[1] = oo.sigma_pos;
    w[2] = oo.sigma_psi;
    nc = oem_free_coefs(d, k);
    assert_int_equal(nc, 16);
    nl = nc + 6;
    cf.nc = nc;
    cf.d = d;
    cf.k = k;
    cols = malloc(nl * 3 * NR * sizeof *cols);
    cols2 = malloc(nl * 3 * NR * sizeof *cols2);
    work = malloc(vmm_oem_sens_work_size(nc) * sizeof *work);
    assert_true(cols && cols2 && work);
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    for (q = 0; q < sizeof Ks / sizeof *Ks; q++) {
        double worst = 0;
        for (ng = 0, i = 0; i < NR; i++)
            if (i % Ks[q] == 0 || i + 1 == NR) g[ng++] = i;
        for (i = 0; i < ng; i++) {
            gt[i] = t[g[i]];
            gcn[i] = c[g[i]];
            cmid[i] = i + 1 < ng ? interp(t, c, NR, t[g[i]] + 0.5 * (t[g[i + 1]] - t[g[i]])) : c[g[i]];
        }
        window_means(gz, gsw, z, g, ng, Ks[q]);
        o.n = ng;
        o.t = gt;
        o.z = gz;
        o.c = gcn;
        o.x_init = x0;
        o.w = w;
        o.sw = gsw;
        assert_int_equal(vmm_oem_sens_mid(NULL, NULL, cols, &sys, &cf, &o, cmid, NULL, work, &tf, &st), 0);
        for (j = 0; j < nl; j++) {
            double xp[6], xm[6], h, cmax = 0, emax = 0;
            vmm_model mp, mm;
            h = oem_cdiff_pair(&mp, &mm, xp, xm, &truth, x0, d, k, nc, j);
            grid_residuals(rp, &mp, t, gz, gsw, c, NR, g, ng, xp, w);
            grid_residuals(rm, &mm, t, gz, gsw, c, NR, g, ng, xm, w);
            for (i = 0; i < 3 * ng; i++) {
                double fd = (rp[i] - rm[i]) / (2 * h), an = cols[j * 3 * ng + i];
                if (fabs(fd) > cmax) cmax = fabs(fd);
                if (fabs(fd - an) > emax) emax = fabs(fd - an);
            }
            assert_true(cmax > 0);
            if (emax / cmax > worst) worst = emax / cmax;
            assert_true(emax <= 1e-6 * cmax);
        }
        print_message("K %zu: %zu grid samples, worst column error %.2e of its largest entry\n", Ks[q], ng,
                      worst);
        /* the mean of the ends as the midpoint controls: vmm_oem_sens */
        for (i = 0; i + 1 < ng; i++) {
            cmid[i].delta = VMM_R(0.5) * (gcn[i].delta + gcn[i + 1].delta);
            cmid[i].thrust = VMM_R(0.5) * (gcn[i].thrust + gcn[i + 1].thrust);
            cmid[i].rev = VMM_R(0.5) * (gcn[i].rev + gcn[i + 1].rev);
        }
        assert_int_equal(vmm_oem_sens_mid(NULL, NULL, cols, &sys, &cf, &o, cmid, NULL, work, &tf, &st), 0);
        assert_int_equal(vmm_oem_sens(NULL, NULL, cols2, &sys, &cf, &o, NULL, work, &tf, &st), 0);
        assert_memory_equal(cols, cols2, nl * 3 * ng * sizeof *cols);
    }
    free(cols);
    free(cols2);
    free(work);
}

/* At K = 5 (noisy zigzags, 100 Hz): 1 and 2 threads give the same result bit for bit. */
static void test_threads_on_the_grid(void **state)
{
    vmm_run tr[2];
    vmm_oem_span sp[2];
    vmm_oem_result a, b;
    vmm_model start;
    size_t r, i;
    unsigned long s = 12345;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    oem_zigzag(&tr[0], &truth, 20, 20, 0.01);
    oem_zigzag(&tr[1], &truth, -10, 10, 0.01);
    for (r = 0; r < 2; r++) {
        int jx = vmm_run_col(&tr[r], "x0");
        for (i = 0; i < tr[r].n; i++) {
            s = s * 1103515245ul + 12345ul;
            VMM_RUN_AT(&tr[r], i, jx) += 0.01 * ((double)((s >> 16) & 0x7fff) / 32768.0 - 0.5);
        }
    }
    start_of(&start, sp, tr, 2);
    refine(&a, &start, sp, 2, 0.05, 1);
    refine(&b, &start, sp, 2, 0.05, 2);
    print_message("threads: K %zu, %d iterations, J %.9e on 1 and 2 threads\n", a.step_max, a.iterations,
                  a.cost);
    assert_int_equal(a.step_max, 5);
    assert_same(&a, &b, 2);
    vmm_oem_result_free(&a);
    vmm_oem_result_free(&b);
    for (r = 0; r < 2; r++) vmm_run_free(&tr[r]);
}

/* The window means keep the log's information: on the two 100 Hz zigzags with white noise of
 * the campaign's sigma on x0, y0 and psi (uniform, seeded), every coefficient's standard error at
 * K = 3 and K = 5 within 3 % of K = 1's (with the residuals at the grid samples only they grew by
 * sqrt(K): 1.73 and 2.24), and every coefficient within 0.2 of K = 1's standard errors of its
 * value at K = 1; sigma2 near 1 at every K. */
static void test_information_kept(void **state)
{
    static const double steps[] = {0.03, 0.05};
    vmm_run tr[2];
    vmm_oem_span sp[2];
    vmm_oem_result r1, rk;
    vmm_oem_opts o;
    vmm_model start;
    size_t r, i, q, j;
    unsigned long s = 987654321ul;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    vmm_oem_opts_default(&o);
    oem_zigzag(&tr[0], &truth, 20, 20, 0.01);
    oem_zigzag(&tr[1], &truth, -10, 10, 0.01);
    for (r = 0; r < 2; r++) {
        const int jc[3] = {vmm_run_col(&tr[r], "x0"), vmm_run_col(&tr[r], "y0"), vmm_run_col(&tr[r], "psi")};
        for (i = 0; i < tr[r].n; i++)
            for (j = 0; j < 3; j++) {
                const double a = sqrt(3.0) * (j < 2 ? o.sigma_pos : o.sigma_psi);
                s = s * 1103515245ul + 12345ul;
                VMM_RUN_AT(&tr[r], i, jc[j]) += a * (2 * (double)((s >> 16) & 0x7fff) / 32768.0 - 1);
            }
    }
    start_of(&start, sp, tr, 2);
    refine(&r1, &start, sp, 2, 0, 0);
    assert_true(r1.converged);
    for (q = 0; q < sizeof steps / sizeof *steps; q++) {
        double lo = 1e9, hi = 0, shift = 0;
        int d;
        refine(&rk, &start, sp, 2, steps[q], 0);
        assert_true(rk.converged);
        for (d = 0; d < 3; d++) {
            const vmm_real *c1 = vmm_model_coef_c(&r1.model, (vmm_dof)d),
                           *ck = vmm_model_coef_c(&rk.model, (vmm_dof)d),
                           *s1 = vmm_model_se_c(&r1.model, (vmm_dof)d),
                           *sk = vmm_model_se_c(&rk.model, (vmm_dof)d);
            for (j = 0; j < vmm_model_nterms(&r1.model, (vmm_dof)d); j++) {
                if (!(s1[j] > 0)) continue;
                lo = fmin(lo, (double)sk[j] / (double)s1[j]);
                hi = fmax(hi, (double)sk[j] / (double)s1[j]);
                shift = fmax(shift, fabs((double)(ck[j] - c1[j])) / (double)s1[j]);
            }
        }
        print_message("K %zu: se / K = 1's %.4f .. %.4f, largest shift %.3f se, sigma2 %.4f (K = 1: %.4f)\n",
                      rk.step_max, lo, hi, shift, rk.sigma2, r1.sigma2);
        assert_int_equal(rk.step_max, q ? 5 : 3);
        assert_true(lo > 0.97 && hi < 1.03);
        assert_true(shift < 0.2);
        assert_true(fabs(rk.sigma2 - 1) < 0.05);
        vmm_oem_result_free(&rk);
    }
    assert_true(fabs(r1.sigma2 - 1) < 0.05);
    vmm_oem_result_free(&r1);
    for (r = 0; r < 2; r++) vmm_run_free(&tr[r]);
}

/* Bad usage: a negative, infinite or NaN step is an error of the refinement (res untouched);
 * `vmm identify` and `vmm cv` refuse a negative or non-numeric --oem-step (exit 2). A step that
 * is not an odd multiple of the log's interval is not an error: it is rounded down to one (0.049
 * s at 100 Hz: K = 3). */
static void test_bad_usage(void **state)
{
    static const double bad[] = {-0.01, INFINITY, NAN};
    vmm_run tr;
    vmm_oem_span sp;
    vmm_oem_result res;
    vmm_oem_opts o;
    vmm_model start;
    vmm_err err = VMM_ERR_INIT;
    char *out = malloc(65536);
    const char *dir = vmm_test_tmpdir();
    size_t q;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(out);
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    start_of(&start, &sp, &tr, 1);
    vmm_oem_opts_default(&o);
    assert_close(o.max_step, 0.05, 0, 0); /* the default: 100 Hz logs every 5th sample */
    vmm_oem_result_init(&res);
    for (q = 0; q < sizeof bad / sizeof *bad; q++) {
        o.max_step = bad[q];
        assert_int_equal(vmm_oem_refine(&res, &ship, &start, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "largest step"));
        assert_null(res.rmse);
    }
    o.max_step = 0.049;
    o.max_iter = 1;
    if (vmm_oem_refine(&res, &ship, &start, VMM_THRUST_GIVEN, &sp, 1, &o, &err)) fail_msg("%s", err.msg);
    assert_int_equal(res.step_max, 3);
    vmm_oem_result_free(&res);
    vmm_run_free(&tr);
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-step -1 "
                     "data/wpcc_sim/zigzag_20_20.csv",
                     vmm_test_prog(), dir),
        2);
    print_message("%s", out);
    assert_non_null(strstr(out, "--oem-step"));
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-step "
                     "fast data/wpcc_sim/zigzag_20_20.csv",
                     vmm_test_prog(), dir),
        2);
    assert_non_null(strstr(out, "--oem-step"));
    assert_int_equal(vmm_test_run(out, 65536,
                                  "%s cv --ship data/wpcc.ship --output-error --oem-step -0.5 "
                                  "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/zigzag_10_10.csv",
                                  vmm_test_prog()),
                     2);
    assert_non_null(strstr(out, "--oem-step"));
    assert_int_equal(vmm_test_run(out, 65536, "%s help identify", vmm_test_prog()), 0);
    assert_non_null(strstr(out, "--oem-step T"));
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_k1_is_full_rate),
        cmocka_unit_test(test_recovery_on_the_grid),
        cmocka_unit_test(test_start_residuals_independent),
        cmocka_unit_test(test_sens_on_the_grid),
        cmocka_unit_test(test_threads_on_the_grid),
        cmocka_unit_test(test_information_kept),
        cmocka_unit_test(test_bad_usage),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
