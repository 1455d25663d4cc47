/* The output-error refinement's analytic sensitivities (vmm/host/oem_sens.h): the sensitivity
 * columns against central differences of an independent simulation (vmm_sim_rk4_step, the
 * coefficients put into the model and the system rebuilt), the normal equations against the
 * columns' own products, the refinement with analytic against forward-difference sensitivities
 * on the synthetic wPCC runs, a run's normal equations chained from chunks against the run's in
 * one piece, the result on 1 and 2 threads bit for bit, and the distributed refinement's
 * (vmm/host/partial.h) bit for bit the same. */
#include "testutil.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/num.h"
#include "vmm/host/oem.h"
#include "vmm/host/oem_sens.h"
#include "vmm/host/partial.h"
#include "vmm/host/sim.h"

#include "wpcc_truth.h"

#include "oem_fixtures.h"

#define DEG VMM_DEG_D
enum { NS = 301 }; /* 3 s at 100 Hz */

/* a 20/20 zigzag of the truth model, its first NS samples, positions perturbed a little */
static void short_run(double *t, double *z, vmm_controls *c, double *x0)
{
    vmm_system sys;
    vmm_manoeuvre m;
    vmm_sim_opts so;
    vmm_run tr;
    vmm_err err = VMM_ERR_INIT;
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    vmm_manoeuvre_default(&m, &ship);
    m.kind = VMM_MAN_ZIGZAG;
    m.rudder = 20 * DEG;
    m.trigger = 20 * DEG;
    m.dt_out = 0.01;
    m.duration = 15;
    vmm_sim_opts_default(&so);
    vmm_run_init(&tr);
    if (vmm_manoeuvre_run(NULL, &tr, &sys, &m, &so, NULL, &err)) fail_msg("%s", err.msg);
    /* from t = 10 s on: the rudder moving, a turn under way */
    oem_log_rows(t, z, c, x0, &tr, 1000, NS, 1);
    z[3 * 50 + 1] = NAN; /* a missing measurement: no residual */
    vmm_run_free(&tr);
}

/* The setup of both sensitivity tests: the truth, its short run (t[NS], z[3 NS], c[NS], x0[6]),
 * its free coefficients (d, k) and the coefficients cf and the run o over them, weights w[3].
 * Returns nc. */
static size_t sens_setup(vmm_oem_coefs *cf, vmm_oem_sens_run *o, double *t, double *z, vmm_controls *c,
                         double *x0, int *d, size_t *k, const double *w)
{
    size_t nc;
    load_truth();
    short_run(t, z, c, x0);
    nc = oem_free_coefs(d, k);
    cf->nc = nc;
    cf->d = d;
    cf->k = k;
    o->n = NS;
    o->t = t;
    o->z = z;
    o->c = c;
    o->x_init = x0;
    o->w = w;
    o->sw = NULL;
    return nc;
}

/* Every sensitivity column (16 coefficients, 6 initial states) against central differences of
 * the independent simulation: relative 1e-6 of the column's largest entry (the central
 * difference's truncation error at a relative step of 1e-4 is ~1e-8, its rounding ~1e-11). */
static void test_columns_vs_central_differences(void **state)
{
    static double t[NS], z[3 * NS], rp[3 * NS], rm[3 * NS], rb[3 * NS];
    static vmm_controls c[NS];
    double x0[6], w[3] = {0.05 / 3, 0.05 / 3, 0.5 / 3 * VMM_PI_D / 180}, *cols, *work, *A, *g, tf = 0;
    int d[3 * VMM_MAX_TERMS];
    size_t k[3 * VMM_MAX_TERMS], nc, nl, j, i, a, b;
    vmm_oem_coefs cf;
    vmm_oem_sens_run o;
    vmm_system sys;
    vmm_status st;
    double worst = 0;
    (void)state;
    NEED_DOUBLE();
    nc = sens_setup(&cf, &o, t, z, c, x0, d, k, w);
    assert_int_equal(nc, 16);
    nl = nc + 6;
    cols = malloc(nl * 3 * NS * sizeof *cols);
    work = malloc(vmm_oem_sens_work_size(nc) * sizeof *work);
    A = malloc(nl * nl * sizeof *A);
    g = malloc(nl * sizeof *g);
    assert_non_null(cols);
    assert_non_null(work);
    assert_non_null(A);
    assert_non_null(g);
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    assert_int_equal(vmm_oem_sens(NULL, NULL, cols, &sys, &cf, &o, NULL, work, &tf, &st), 0);
    for (j = 0; j < nl; j++) {
        double xp[6], xm[6], h, cmax = 0, emax = 0;
        vmm_model mp, mm;
        h = oem_cdiff_pair(&mp, &mm, xp, xm, &truth, x0, d, k, nc, j);
        oem_log_residuals(rp, &mp, t, z, c, NS, xp, w);
        oem_log_residuals(rm, &mm, t, z, c, NS, xm, w);
        for (i = 0; i < 3 * NS; i++) {
            double fd = (rp[i] - rm[i]) / (2 * h), an = cols[j * 3 * NS + i];
            if (fabs(fd) > cmax) cmax = fabs(fd);
            if (fabs(fd - an) > emax) emax = fabs(fd - an);
        }
        assert_true(cmax > 0);
        if (emax / cmax > worst) worst = emax / cmax;
        if (!(emax / cmax < 1e-6)) fail_msg("column %zu: relative error %.3e", j, emax / cmax);
    }
    print_message("sensitivities: worst relative error against central differences %.2e\n", worst);
    /* the missing measurement's rows are 0 */
    for (j = 0; j < nl; j++) assert_true(cols[j * 3 * NS + 3 * 50 + 1] == 0);
    /* the normal equations: the columns' products */
    oem_log_residuals(rb, &truth, t, z, c, NS, x0, w);
    assert_int_equal(vmm_oem_sens(A, g, NULL, &sys, &cf, &o, rb, work, &tf, &st), 0);
    for (a = 0; a < nl; a++) {
        double s = 0;
        for (i = 0; i < 3 * NS; i++) s -= cols[a * 3 * NS + i] * rb[i];
        assert_close(g[a], s, 1e-10, 1e-12 * sqrt(A[a * nl + a]));
        for (b = 0; b < nl; b++) {
            double p = 0;
            for (i = 0; i < 3 * NS; i++) p += cols[a * 3 * NS + i] * cols[b * 3 * NS + i];
            assert_close(A[a * nl + b], p, 1e-10, 1e-12 * sqrt(A[a * nl + a] * A[b * nl + b]));
            assert_true(A[a * nl + b] == A[b * nl + a]);
        }
    }
    free(cols);
    free(work);
    free(A);
    free(g);
}

/* The state of the independent simulation (vmm_sim_rk4_step) at sample m from x_init. */
static void state_at(double *x, const vmm_system *sys, const double *t, const vmm_controls *c, size_t m,
                     const double *x_init)
{
    size_t i;
    memcpy(x, x_init, 6 * sizeof *x);
    for (i = 0; i < m; i++) oem_log_rk4_step(x, sys, t, c, i);
}

/* The run in three chunks (samples 0..99, 100..216, 217..300), each simulated from its own first
 * state and chained (vmm_oem_sens_chain), against the normal equations of the whole run in one
 * piece (checked above against the columns' products): relative 1e-10. Each chunk's end state
 * is the independent simulation's, bit for bit. And the split of vmm_oem_sens_chunk_start. */
static void test_chunks_chained(void **state)
{
    static double t[NS], z[3 * NS], rb[3 * NS];
    static vmm_controls c[NS];
    static const size_t cut[4] = {0, 100, 217, NS};
    double x0[6], w[3] = {0.05 / 3, 0.05 / 3, 0.5 / 3 * VMM_PI_D / 180}, *work, *A, *g, *Ac, *gc, *Ach, *gch,
                  *Sig, *Se, *wk, xc[6], xe[6], xr[6], tf = 0;
    int d[3 * VMM_MAX_TERMS];
    size_t k[3 * VMM_MAX_TERMS], nc, nl, a, b, q, j;
    vmm_oem_coefs cf;
    vmm_oem_sens_run o;
    vmm_system sys;
    vmm_status st;
    double worst = 0;
    (void)state;
    NEED_DOUBLE();
    nc = sens_setup(&cf, &o, t, z, c, x0, d, k, w);
    nl = nc + 6;
    work = malloc(vmm_oem_sens_work_size(nc) * sizeof *work);
    A = malloc(4 * nl * nl * sizeof *A);
    g = malloc(4 * nl * sizeof *g);
    Sig = malloc((2 * 6 * nl + nl * nl + 6 * nl) * sizeof *Sig);
    assert_non_null(work);
    assert_non_null(A);
    assert_non_null(g);
    assert_non_null(Sig);
    Ac = A + nl * nl;
    Ach = Ac + nl * nl;
    gc = g + nl;
    gch = gc + nl;
    Se = Sig + 6 * nl;
    wk = Se + 6 * nl;
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    oem_log_residuals(rb, &truth, t, z, c, NS, x0, w);
    assert_int_equal(vmm_oem_sens(A, g, NULL, &sys, &cf, &o, rb, work, &tf, &st), 0);
    memset(Ach, 0, nl * nl * sizeof *Ach);
    memset(gch, 0, nl * sizeof *gch);
    memset(Sig, 0, 6 * nl * sizeof *Sig);
    for (j = 0; j < 6; j++) Sig[j * nl + nc + j] = 1;
    memcpy(xc, x0, sizeof xc);
    for (q = 0; q < 3; q++) {
        const int last = q == 2;
        o.n = cut[q + 1] - cut[q] + (last ? 0 : 1);
        o.t = t + cut[q];
        o.z = z + 3 * cut[q];
        o.c = c + cut[q];
        o.x_init = xc;
        assert_int_equal(vmm_oem_sens_chunk(Ac, gc, last ? NULL : Se, xe, &sys, &cf, &o, cut[q + 1] - cut[q],
                                            rb + 3 * cut[q], work, &tf, &st),
                         0);
        vmm_oem_sens_chain(Ach, gch, Sig, Ac, gc, last ? NULL : Se, nc, wk);
        if (!last) {
            state_at(xr, &sys, t, c, cut[q + 1], x0);
            for (j = 0; j < 6; j++) assert_true(xe[j] == xr[j]);
            memcpy(xc, xe, sizeof xc);
        }
    }
    for (a = 0; a < nl; a++) {
        assert_close(gch[a], g[a], 0, 1e-10 * sqrt(A[a * nl + a]));
        for (b = 0; b < nl; b++) {
            double e = fabs(Ach[a * nl + b] - A[a * nl + b]) / sqrt(A[a * nl + a] * A[b * nl + b]);
            if (e > worst) worst = e;
            assert_true(Ach[a * nl + b] == Ach[b * nl + a]);
        }
    }
    print_message("chunks: worst relative difference of the chained normal matrix %.2e\n", worst);
    assert_true(worst < 1e-10);
    /* the split: about VMM_OEM_CHUNK samples, every sample in one chunk, depending on n only */
    assert_int_equal(vmm_oem_sens_nchunks(VMM_OEM_CHUNK), 1);
    assert_int_equal(vmm_oem_sens_nchunks(VMM_OEM_CHUNK + 1), 2);
    assert_int_equal(vmm_oem_sens_nchunks(6001), 13);
    assert_int_equal(vmm_oem_sens_chunk_start(6001, 0), 0);
    assert_int_equal(vmm_oem_sens_chunk_start(6001, 1), 461);
    assert_int_equal(vmm_oem_sens_chunk_start(6001, 13), 6001);
    free(work);
    free(A);
    free(g);
    free(Sig);
}

/* the identification of the wPCC MAVMM with the refinement (regress_only: without) on two of the
 * synthetic runs (data/wpcc_sim, make data) */
static void identify_oem(vmm_identify_result *res, int threads, int regress_only, vmm_run *runs)
{
    static const char *files[] = {"data/wpcc_sim/zigzag_10_10.csv", "data/wpcc_sim/zigzag_-20_20.csv"};
    const vmm_run *rp[2] = {&runs[0], &runs[1]};
    vmm_identify_opts o;
    vmm_err err = VMM_ERR_INIT;
    vmm_identify_opts_default(&o);
    o.output_error = !regress_only;
    o.oem_threads = threads;
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, rp, files, 2, &o, &err)) fail_msg("%s", err.msg);
}

static void read_runs(vmm_run *runs)
{
    static const char *files[] = {"data/wpcc_sim/zigzag_10_10.csv", "data/wpcc_sim/zigzag_-20_20.csv"};
    vmm_err err = VMM_ERR_INIT;
    int r;
    for (r = 0; r < 2; r++) {
        vmm_run_init(&runs[r]);
        if (vmm_run_read(&runs[r], files[r], &err)) fail_msg("%s (make data)", err.msg);
    }
}

/* The refinement from the same start (the regression's model and smoothed initial states) with
 * analytic and with forward-difference sensitivities: the same minimum within 1 % of each
 * standard error (the forward differences' own error is ~1e-6 relative), the same standard
 * errors within 1e-3 relative. */
static void test_analytic_vs_forward_differences(void **state)
{
    vmm_run runs[2];
    vmm_identify_result ra;
    vmm_oem_span sp[2];
    vmm_oem_opts o;
    vmm_oem_result an, fd;
    vmm_err err = VMM_ERR_INIT;
    double worst = 0, worst_se = 0;
    size_t r, q, j;
    int d;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    read_runs(runs);
    /* the regression's model and smoothed states (under the sanitizers without the refinement
       that follows them: it is not used here, and test_threads_bit_identical runs it) */
    identify_oem(&ra, 0, VMM_TEST_SAN, runs);
    for (r = 0; r < 2; r++) {
        const vmm_smoothed_run *dd = &ra.data[r];
        memset(&sp[r], 0, sizeof sp[r]);
        sp[r].run = &runs[r];
        sp[r].name = r ? "zigzag -20/20" : "zigzag 10/10";
        sp[r].t0 = dd->t[0];
        sp[r].t1 = dd->t[dd->n - 1];
        /* under the sanitizers the first 20 s of each run (the same code paths; the forward
           differences are 20 times slower there): the comparison is of the same kind */
        if (VMM_TEST_SAN && sp[r].t1 > sp[r].t0 + 20) sp[r].t1 = sp[r].t0 + 20;
        for (q = 0; q < 6; q++) sp[r].x_init[q] = (double)VMM_STATE_AT(dd->x, 0)[q];
    }
    vmm_oem_opts_default(&o);
    o.sigma_pos = 0.05 / 3;
    o.sigma_psi = 0.5 / 3 * VMM_PI_D / 180;
    vmm_oem_result_init(&an);
    vmm_oem_result_init(&fd);
    if (vmm_oem_refine(&an, &ship, &ra.regressed, VMM_THRUST_GIVEN, sp, 2, &o, &err)) fail_msg("%s", err.msg);
    o.fd_sensitivities = 1;
    if (vmm_oem_refine(&fd, &ship, &ra.regressed, VMM_THRUST_GIVEN, sp, 2, &o, &err)) fail_msg("%s", err.msg);
    assert_true(an.converged);
    assert_true(fd.converged);
    for (d = 0; d < 3; d++) {
        const vmm_real *ca = vmm_model_coef_c(&an.model, (vmm_dof)d),
                       *cb = vmm_model_coef_c(&fd.model, (vmm_dof)d);
        const vmm_real *sa = vmm_model_se_c(&an.model, (vmm_dof)d),
                       *sb = vmm_model_se_c(&fd.model, (vmm_dof)d);
        for (j = 0; j < vmm_model_nterms(&an.model, (vmm_dof)d); j++) {
            if (!(sa[j] > 0)) continue;
            if (fabs((double)(ca[j] - cb[j])) / (double)sa[j] > worst)
                worst = fabs((double)(ca[j] - cb[j])) / (double)sa[j];
            if (fabs((double)(sa[j] - sb[j])) / (double)sa[j] > worst_se)
                worst_se = fabs((double)(sa[j] - sb[j])) / (double)sa[j];
        }
    }
    print_message("analytic vs forward differences: %d and %d iterations, J %.6f and %.6f, worst coefficient "
                  "difference %.2e se, worst se difference %.2e relative\n",
                  an.iterations, fd.iterations, an.cost, fd.cost, worst, worst_se);
    assert_true(worst < 0.01);
    assert_true(worst_se < 1e-3);
    assert_close(an.cost, fd.cost, 1e-8, 0);
    vmm_oem_result_free(&an);
    vmm_oem_result_free(&fd);
    vmm_identify_result_free(&ra);
    for (r = 0; r < 2; r++) vmm_run_free(&runs[r]);
}

/* The refinement on 1 and 2 threads: the same result bit for bit (each run's sums on its own,
 * added in run order). */
static void test_threads_bit_identical(void **state)
{
    vmm_run runs[2];
    vmm_identify_result r1, rn;
    int threads;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    read_runs(runs);
    /* under the sanitizers the first 30 s of each run: the same threaded refinement, compared
       bit for bit */
    if (VMM_TEST_SAN) runs[0].n = runs[1].n = 3001;
    identify_oem(&r1, 1, 0, runs);
    assert_true(r1.refined);
    for (threads = 2; threads <= 2; threads++) {
        identify_oem(&rn, threads, 0, runs);
        assert_int_equal(rn.oem.iterations, r1.oem.iterations);
        assert_memory_equal(&rn.model.X, &r1.model.X, sizeof r1.model.X);
        assert_memory_equal(&rn.model.Y, &r1.model.Y, sizeof r1.model.Y);
        assert_memory_equal(&rn.model.N, &r1.model.N, sizeof r1.model.N);
        assert_memory_equal(&rn.model.seN, &r1.model.seN, sizeof r1.model.seN);
        assert_memory_equal(rn.oem.cov, r1.oem.cov, r1.oem.ncoef * r1.oem.ncoef * sizeof(double));
        assert_memory_equal(rn.oem.x_init, r1.oem.x_init, 2 * 6 * sizeof(double));
        assert_true(rn.oem.cost == r1.oem.cost);
        vmm_identify_result_free(&rn);
    }
    vmm_identify_result_free(&r1);
    vmm_run_free(&runs[0]);
    vmm_run_free(&runs[1]);
}

/* The parallel loop: every item once, on at most the threads asked for. */
typedef struct pf_ctx {
    int hits[100];
    int worker_max;
} pf_ctx;

/* The distributed refinement (vmm/host/partial.h: the spans' partials in process, added in span
 * order, vmm_oem_fit_next's steps) against vmm_oem_refine on the same two spans: the same
 * iterations, extrapolated steps and damping, so the same cost, coefficients, standard errors
 * and covariance bit for bit. */
static void test_distributed_bit_identical(void **state)
{
    static const char *const names[2] = {"data/wpcc_sim/zigzag_10_10.csv", "data/wpcc_sim/zigzag_-20_20.csv"};
    vmm_run runs[2];
    vmm_identify_result ra;
    vmm_identify_opts io;
    vmm_oem_opts o;
    vmm_oem_span sp[2];
    vmm_oem_fit f;
    vmm_oem_partial *q = malloc(sizeof *q);
    vmm_oem_result out, ref;
    vmm_err err = VMM_ERR_INIT;
    double x_init[12], p[3 * VMM_MAX_TERMS + 6];
    size_t r, j;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(q);
    load_truth();
    read_runs(runs);
    identify_oem(&ra, 0, 0, runs);
    vmm_identify_opts_default(&io);
    vmm_oem_opts_default(&o); /* as vmm_identify sets them */
    o.max_iter = io.oem_max_iter;
    o.sigma_pos = io.later.e_pos / 3;
    o.sigma_psi = io.later.e_psi / 3 * VMM_PI_D / 180;
    for (r = 0; r < 2; r++) {
        const vmm_smoothed_run *dd = &ra.data[r];
        memset(&sp[r], 0, sizeof sp[r]);
        sp[r].run = &runs[r];
        sp[r].name = names[r];
        sp[r].t0 = dd->t[0];
        sp[r].t1 = dd->t[dd->n - 1];
        /* under the sanitizers the first 20 s of each run (the same code paths) */
        if (VMM_TEST_SAN && sp[r].t1 > sp[r].t0 + 20) sp[r].t1 = sp[r].t0 + 20;
        for (j = 0; j < 6; j++) x_init[6 * r + j] = sp[r].x_init[j] = (double)VMM_STATE_AT(dd->x, 0)[j];
    }
    vmm_oem_result_init(&ref);
    if (vmm_oem_refine(&ref, &ship, &ra.regressed, VMM_THRUST_GIVEN, sp, 2, &o, &err))
        fail_msg("%s", err.msg);
    if (vmm_oem_fit_init(&f, &ra.regressed, 2, names, x_init, &o, &err)) fail_msg("%s", err.msg);
    while (f.need != VMM_OEM_NEED_DONE) {
        for (r = 0; r < 2; r++) {
            if (!vmm_oem_fit_active(&f, r)) continue;
            vmm_oem_fit_params(p, &f, r);
            if (vmm_oem_partial_run(q, &ship, &ra.regressed, VMM_THRUST_GIVEN, &sp[r], p,
                                    f.need == VMM_OEM_NEED_NORMAL, &o, &err) ||
                vmm_oem_fit_add(&f, r, q, &err))
                fail_msg("%s", err.msg);
        }
        if (vmm_oem_fit_next(&f, &err)) fail_msg("%s", err.msg);
    }
    vmm_oem_result_init(&out);
    if (vmm_oem_fit_result(&out, &f, &err)) fail_msg("%s", err.msg);
    print_message("distributed: %d iterations (vmm_oem_refine %d), cost %.17g (%.17g)\n", out.iterations,
                  ref.iterations, out.cost, ref.cost);
    assert_true(ref.converged);
    assert_int_equal(out.iterations, ref.iterations);
    assert_true(out.converged == ref.converged);
    assert_true(out.cost == ref.cost);
    assert_memory_equal(&out.model.X, &ref.model.X, sizeof ref.model.X);
    assert_memory_equal(&out.model.Y, &ref.model.Y, sizeof ref.model.Y);
    assert_memory_equal(&out.model.N, &ref.model.N, sizeof ref.model.N);
    assert_memory_equal(&out.model.seX, &ref.model.seX, sizeof ref.model.seX);
    assert_memory_equal(&out.model.seN, &ref.model.seN, sizeof ref.model.seN);
    assert_memory_equal(out.cov, ref.cov, ref.ncoef * ref.ncoef * sizeof(double));
    assert_memory_equal(out.x_init, ref.x_init, 2 * 6 * sizeof(double));
    vmm_oem_result_free(&out);
    vmm_oem_result_free(&ref);
    vmm_oem_fit_free(&f);
    vmm_identify_result_free(&ra);
    vmm_run_free(&runs[0]);
    vmm_run_free(&runs[1]);
    free(q);
}

static void pf_item(void *ctx, size_t i, int worker)
{
    pf_ctx *p = ctx;
    p->hits[i]++; /* item i is written by one thread only */
    (void)worker;
}

static void test_parallel_for(void **state)
{
    pf_ctx p;
    int t, i;
    (void)state;
    for (t = 0; t <= 4; t++) {
        memset(&p, 0, sizeof p);
        assert_true(vmm_oem_parallel_for(100, t, pf_item, &p) >= 1);
        for (i = 0; i < 100; i++) assert_int_equal(p.hits[i], 1);
    }
    assert_int_equal(vmm_oem_parallel_for(1, 8, pf_item, &p), 1);
    assert_int_equal(vmm_oem_parallel_for(0, 8, pf_item, &p), 1);
    assert_true(vmm_oem_default_threads() >= 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_columns_vs_central_differences),  cmocka_unit_test(test_chunks_chained),
        cmocka_unit_test(test_analytic_vs_forward_differences), cmocka_unit_test(test_threads_bit_identical),
        cmocka_unit_test(test_distributed_bit_identical),       cmocka_unit_test(test_parallel_for),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
