/* Fixed-lag smoothing: the core window (vmm/fixlag.h) against the full RTS smoother over the
 * same samples (the whole run, and the run truncated at the newest sample), its ring and error
 * handling; the streaming filter (vmm_filter_stream_*) against the whole-run pipeline with a
 * lag longer than the run, the error against the full smoother at two finite lags, a window
 * independent of the run's length; `vmm filter --lag` (output, reader errors naming the file's
 * lines across chunks, usage). */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/ekf.h"
#include "vmm/rts.h"
#include "vmm/fixlag.h"
#include "vmm/host/filter.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"
#include "core_fixtures.h"
#include "zigzag_sim.h"

#define NX  VMM_NX
#define NXX (VMM_NX * VMM_NX)

/* measured bounds of the finite-lag error (test_stream_finite_lag) */
#define LAG1_POS  4e-3   /* m: measured 1.8e-3 */
#define LAG1_VEL  3e-3   /* m/s: 1.3e-3 */
#define LAG10_POS 1.2e-4 /* m: 6.1e-5 */
#define LAG10_VEL 7e-5   /* m/s: 3.5e-5 */

static void make_truth(vmm_system *sys)
{
    vmm_ship ship;
    vmm_model model;
    fx_ship_wpcc(&ship);
    assert_int_equal(fx_mavmm_wpcc(&model, &ship), 0);
    assert_int_equal(vmm_system_init(sys, &ship, &model, VMM_THRUST_GIVEN), VMM_OK);
}

/* The forward pass of one run, every array the full smoother needs (the prediction and
 * transition of sample k at index k). */
typedef struct fwd {
    size_t n;
    vmm_real *xf, *Pf, *xp, *Pp, *A;
} fwd;

static void fwd_free(fwd *F)
{
    free(F->xf);
    free(F->Pf);
    free(F->xp);
    free(F->Pp);
    free(F->A);
}

static void run_forward(fwd *F, const zz_run *r, const vmm_system *sys)
{
    vmm_filter_settings s;
    vmm_ekf ekf;
    vmm_err err;
    size_t k, n = r->n;
    vmm_filter_settings_default(&s);
    F->n = n;
    F->xf = malloc(n * NX * sizeof *F->xf);
    F->Pf = malloc(n * NXX * sizeof *F->Pf);
    F->xp = calloc(n * NX, sizeof *F->xp);
    F->Pp = calloc(n * NXX, sizeof *F->Pp);
    F->A = calloc(n * NXX, sizeof *F->A);
    assert_non_null(F->xf);
    assert_non_null(F->A);
    if (vmm_filter_start(&ekf, r->t, r->z, n, &s, 0.01, &err)) fail_msg("%s", err.msg);
    for (k = 0; k < n; k++) {
        vmm_real z[3];
        size_t i;
        if (k) {
            assert_int_equal(vmm_ekf_predict(&ekf, vmm_system_f, sys, &r->c[k - 1],
                                             (vmm_real)(r->t[k] - r->t[k - 1]), VMM_COV_AT(F->A, k)),
                             VMM_OK);
            memcpy(VMM_STATE_AT(F->xp, k), ekf.x, sizeof ekf.x);
            memcpy(VMM_COV_AT(F->Pp, k), ekf.P, sizeof ekf.P);
        }
        for (i = 0; i < 3; i++) z[i] = (vmm_real)r->z[3 * k + i];
        assert_int_equal(vmm_ekf_update(&ekf, z, VMM_EKF_MEAS_ALL), VMM_OK);
        memcpy(VMM_STATE_AT(F->xf, k), ekf.x, sizeof ekf.x);
        memcpy(VMM_COV_AT(F->Pf, k), ekf.P, sizeof ekf.P);
    }
}

static double max_diff(const vmm_real *a, const vmm_real *b, size_t n)
{
    double m = 0;
    size_t i;
    for (i = 0; i < n; i++) {
        double d = fabs((double)a[i] - (double)b[i]);
        if (!(d <= m)) m = d;
    }
    return m;
}

static void push_sample(vmm_fixlag *fl, const fwd *F, size_t k)
{
    assert_int_equal(vmm_fixlag_push(fl, VMM_STATE_AT(F->xf, k), VMM_COV_AT(F->Pf, k),
                                     k ? VMM_STATE_AT(F->xp, k) : NULL, k ? VMM_COV_AT(F->Pp, k) : NULL,
                                     k ? VMM_COV_AT(F->A, k) : NULL),
                     VMM_OK);
}

/* A window holding the whole run: vmm_fixlag_smooth of any sample and vmm_fixlag_finish equal
 * vmm_rts_smooth over the same arrays (to 1e-12; they are the same arithmetic, so the same
 * bits). */
static void test_whole_window_equals_rts(void **state)
{
    vmm_system sys;
    zz_opts o;
    zz_run r;
    fwd F;
    vmm_real *xs, *Ps, x1[NX], P1[NXX];
    vmm_fixlag_slot *slots;
    vmm_fixlag fl;
    size_t k, n, pick[3];
    double dx = 0, dP = 0;
    (void)state;
    make_truth(&sys);
    zz_default(&o);
    o.duration = 12;
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    run_forward(&F, &r, &sys);
    n = F.n;
    xs = malloc(n * NX * sizeof *xs);
    Ps = malloc(n * NXX * sizeof *Ps);
    slots = malloc(n * sizeof *slots);
    assert_non_null(slots);
    assert_int_equal(vmm_rts_smooth(xs, Ps, NULL, F.xf, F.Pf, F.xp, F.Pp, F.A, n), VMM_OK);
    assert_int_equal(vmm_fixlag_init(&fl, slots, n), VMM_OK);
    for (k = 0; k < n; k++) push_sample(&fl, &F, k);
    assert_int_equal(fl.n, n);
    pick[0] = 0;
    pick[1] = n / 2;
    pick[2] = n - 1;
    for (k = 0; k < 3; k++) {
        assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, pick[k]), VMM_OK);
        assert_true(max_diff(x1, VMM_STATE_AT(xs, pick[k]), NX) <= 1e-12);
        assert_true(max_diff(P1, VMM_COV_AT(Ps, pick[k]), NXX) <= 1e-12);
    }
    /* the smoother moved the estimate (the check is not of the filtered values) */
    assert_true(max_diff(VMM_STATE_AT(xs, n / 2), VMM_STATE_AT(F.xf, n / 2), NX) > 1e-4);
    assert_int_equal(vmm_fixlag_finish(&fl, NULL), VMM_OK);
    for (k = 0; k < n; k++) {
        const vmm_fixlag_slot *s = vmm_fixlag_at(&fl, k);
        double a = max_diff(s->xf, VMM_STATE_AT(xs, k), NX), b = max_diff(s->Pf, VMM_COV_AT(Ps, k), NXX);
        if (a > dx) dx = a;
        if (b > dP) dP = b;
    }
    print_message("whole window vs vmm_rts_smooth over %zu samples: max |dx| %.3g, max |dP| %.3g\n", n, dx,
                  dP);
    assert_true(dx <= 1e-12);
    assert_true(dP <= 1e-12);
    free(xs);
    free(Ps);
    free(slots);
    fwd_free(&F);
    zz_free(&r);
}

/* A ring of N samples moved along a run: the smoothed oldest sample at newest k equals the full
 * smoother over the run truncated at k (vmm_rts_smooth of samples 0..k), read at k - N + 1. */
static void test_ring_equals_truncated_rts(void **state)
{
    enum { N = 40 };
    vmm_system sys;
    zz_opts o;
    zz_run r;
    fwd F;
    vmm_fixlag_slot slots[N];
    vmm_fixlag fl;
    vmm_real *xs, *Ps, x1[NX], P1[NXX];
    size_t k, checks = 0, kk[3] = {N - 1, 300, 777};
    (void)state;
    make_truth(&sys);
    zz_default(&o);
    o.duration = 8;
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    run_forward(&F, &r, &sys);
    xs = malloc(F.n * NX * sizeof *xs);
    Ps = malloc(F.n * NXX * sizeof *Ps);
    assert_int_equal(vmm_fixlag_init(&fl, slots, N), VMM_OK);
    for (k = 0; k < F.n; k++) {
        size_t q;
        if (fl.n == N) assert_int_equal(vmm_fixlag_pop(&fl), VMM_OK);
        push_sample(&fl, &F, k);
        for (q = 0; q < 3; q++)
            if (k == kk[q]) {
                assert_int_equal(vmm_rts_smooth(xs, Ps, NULL, F.xf, F.Pf, F.xp, F.Pp, F.A, k + 1), VMM_OK);
                assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, 0), VMM_OK);
                assert_true(max_diff(x1, VMM_STATE_AT(xs, k + 1 - N), NX) <= 1e-12);
                assert_true(max_diff(P1, VMM_COV_AT(Ps, k + 1 - N), NXX) <= 1e-12);
                /* and every window sample, the newest being the filtered one */
                assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, N / 2), VMM_OK);
                assert_true(max_diff(x1, VMM_STATE_AT(xs, k + 1 - N + N / 2), NX) <= 1e-12);
                assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, N - 1), VMM_OK);
                assert_true(max_diff(x1, VMM_STATE_AT(F.xf, k), NX) == 0);
                checks++;
            }
    }
    assert_int_equal(checks, 3);
    free(xs);
    free(Ps);
    fwd_free(&F);
    zz_free(&r);
}

/* The ring's bookkeeping and errors: full, empty, move, non-finite and non-PD input leave the
 * window as it was. */
static void test_ring_errors(void **state)
{
    vmm_system sys;
    zz_opts o;
    zz_run r;
    fwd F;
    vmm_fixlag_slot a[3], b[5];
    vmm_fixlag fl;
    vmm_real x1[NX], P1[NXX], x2[NX], P2[NXX], bad[NXX];
    size_t i;
    (void)state;
    make_truth(&sys);
    zz_default(&o);
    o.duration = 0.2;
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    run_forward(&F, &r, &sys);
    assert_int_equal(vmm_fixlag_init(&fl, a, 0), VMM_EINVAL);
    assert_int_equal(vmm_fixlag_init(NULL, a, 3), VMM_EINVAL);
    assert_int_equal(vmm_fixlag_init(&fl, a, 3), VMM_OK);
    assert_int_equal(vmm_fixlag_pop(&fl), VMM_EINVAL);
    assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, 0), VMM_EINVAL);
    assert_int_equal(vmm_fixlag_finish(&fl, NULL), VMM_OK);
    push_sample(&fl, &F, 0);
    /* a second sample without its prediction */
    assert_int_equal(vmm_fixlag_push(&fl, F.xf + NX, F.Pf + NXX, NULL, NULL, NULL), VMM_EINVAL);
    push_sample(&fl, &F, 1);
    /* a prediction covariance that is not positive definite, a non-finite state */
    for (i = 0; i < NXX; i++) bad[i] = 0;
    assert_int_equal(vmm_fixlag_push(&fl, F.xf + 2 * NX, F.Pf + 2 * NXX, F.xp + 2 * NX, bad, F.A + 2 * NXX),
                     VMM_ENOTPD);
    memcpy(x2, F.xf + 2 * NX, sizeof x2);
    x2[VMM_U] = NAN;
    assert_int_equal(vmm_fixlag_push(&fl, x2, F.Pf + 2 * NXX, F.xp + 2 * NX, F.Pp + 2 * NXX, F.A + 2 * NXX),
                     VMM_ENONFINITE);
    assert_int_equal(fl.n, 2);
    push_sample(&fl, &F, 2);
    assert_int_equal(
        vmm_fixlag_push(&fl, F.xf + 3 * NX, F.Pf + 3 * NXX, F.xp + 3 * NX, F.Pp + 3 * NXX, F.A + 3 * NXX),
        VMM_EBUFFER);
    assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, 3), VMM_EINVAL);
    assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, 0), VMM_OK);
    /* pop, push (the ring wraps), move into a larger array: the same smoothed estimates */
    assert_int_equal(vmm_fixlag_pop(&fl), VMM_OK);
    push_sample(&fl, &F, 3);
    assert_int_equal(vmm_fixlag_smooth(&fl, x1, P1, 0), VMM_OK);
    assert_int_equal(vmm_fixlag_move(&fl, b, 2), VMM_ERANGE);
    assert_int_equal(vmm_fixlag_move(&fl, b, 5), VMM_OK);
    assert_int_equal(fl.n, 3);
    assert_int_equal(vmm_fixlag_smooth(&fl, x2, P2, 0), VMM_OK);
    assert_true(max_diff(x1, x2, NX) == 0 && max_diff(P1, P2, NXX) == 0);
    push_sample(&fl, &F, 4);
    assert_int_equal(fl.n, 4);
    assert_null(vmm_fixlag_at(&fl, 4));
    assert_true(max_diff(vmm_fixlag_at(&fl, 0)->xf, F.xf + NX, NX) == 0);
    fwd_free(&F);
    zz_free(&r);
}

/* ---- the streaming filter ---- */

typedef struct collect {
    size_t n, cap;
    vmm_filter_out *o;
} collect;

static int collect_out(void *user, const vmm_filter_out *o, vmm_err *err)
{
    collect *c = user;
    (void)err;
    if (c->n == c->cap) return vmm_err_set(err, "too many outputs");
    if (o->k != c->n) return vmm_err_set(err, "out of order: %zu after %zu", o->k, c->n);
    c->o[c->n++] = *o;
    return 0;
}

static size_t stream_run(collect *c, const zz_run *r, const vmm_system *sys, const vmm_filter_settings *s,
                         double lag)
{
    vmm_err err;
    vmm_filter_stream *fs;
    size_t k, peak;
    c->n = 0;
    c->cap = r->n;
    c->o = malloc(r->n * sizeof *c->o);
    assert_non_null(c->o);
    fs = vmm_filter_stream_new(s, lag, vmm_system_f, sys, collect_out, c, &err);
    if (!fs) fail_msg("%s", err.msg);
    for (k = 0; k < r->n; k++) {
        double extra[3] = {(double)r->c[k].delta, 1.0 * (double)k, NAN};
        if (vmm_filter_stream_push(fs, r->t[k], r->z + 3 * k, &r->c[k], extra, &err)) fail_msg("%s", err.msg);
    }
    if (vmm_filter_stream_end(fs, &err)) fail_msg("%s", err.msg);
    assert_int_equal(c->n, r->n);
    peak = vmm_filter_stream_peak_window(fs);
    vmm_filter_stream_free(fs);
    return peak;
}

/* Max over the samples of |x_lag - x_full| per state component (after the first second). */
static void lag_error(double *e, const collect *c, const vmm_filter_result *res)
{
    size_t k, j;
    for (j = 0; j < NX; j++) e[j] = 0;
    for (k = 100; k < res->n; k++)
        for (j = 0; j < NX; j++) {
            double d = fabs((double)c->o[k].x[j] - (double)VMM_STATE_AT(res->x, k)[j]);
            if (d > e[j]) e[j] = d;
        }
}

/* With a lag longer than the run the stream gives vmm_filter_run's output (to 1e-12: the same
 * bits); with lag 0 the EKF estimates (forward_only); the values given with each sample come
 * out with it. */
static void test_stream_long_lag_equals_full(void **state)
{
    vmm_system sys;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result res;
    vmm_err err;
    collect c;
    size_t k, j;
    double dx = 0, dP = 0, da = 0;
    (void)state;
    make_truth(&sys);
    zz_default(&o);
    o.duration = 30;
    o.drop_elem = 0.02; /* missing elements: status and NaN NIS pass through as well */
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    vmm_filter_settings_default(&s);
    s.h = 0.01;
    s.gate = 16;
    assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &sys, &s, &err), 0);
    stream_run(&c, &r, &sys, &s, 1e9);
    for (k = 0; k < r.n; k++) {
        const vmm_filter_out *q = &c.o[k];
        assert_true(q->t == r.t[k]);
        for (j = 0; j < NX; j++) {
            double a = fabs((double)q->x[j] - (double)VMM_STATE_AT(res.x, k)[j]);
            double b = fabs((double)q->Pdiag[j] - (double)VMM_STATE_AT(res.Pdiag, k)[j]);
            if (a > dx) dx = a;
            if (b > dP) dP = b;
        }
        for (j = 0; j < VMM_NV; j++) {
            double a = fabs(q->acc[j] - VMM_ACC_AT(res.acc, k)[j]);
            if (a > da) da = a;
        }
        assert_int_equal(q->status, res.status[k]);
        assert_true(isnan(res.nis[k]) ? isnan(q->nis) : q->nis == res.nis[k]);
        assert_true(q->extra[0] == (double)r.c[k].delta && q->extra[1] == (double)k && isnan(q->extra[2]));
    }
    print_message(
        "lag > run vs the whole-run smoother (%zu samples): max |dx| %.3g, |dPdiag| %.3g, |dacc| %.3g\n", r.n,
        dx, dP, da);
    assert_true(dx <= 1e-12 && dP <= 1e-12 && da <= 1e-12);
    vmm_filter_result_free(&res);
    free(c.o);
    /* lag 0: the filter */
    s.forward_only = 1;
    assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &sys, &s, &err), 0);
    s.forward_only = 0;
    stream_run(&c, &r, &sys, &s, 0);
    for (k = 0; k < r.n; k++)
        for (j = 0; j < NX; j++) assert_true(c.o[k].x[j] == VMM_STATE_AT(res.x, k)[j]);
    vmm_filter_result_free(&res);
    free(c.o);
    zz_free(&r);
}

/* With a finite lag the error against the full smoother shrinks with the lag: measured
 * (wPCC 20/20 zigzag, 100 Hz, 50 s, after the first second; max over the samples) 1.8e-3 m and
 * 1.3e-3 m/s at 1 s, 6.1e-5 m and 3.5e-5 m/s at 10 s (5 s: 2.7e-4 m, 20 s: 1.6e-6 m); the EKF
 * alone (lag 0) 3.1e-3 m, 3.4e-3 m/s. The bounds are those figures with a margin of about 2.
 * The window stays the same size for a run twice as long. */
static void test_stream_finite_lag(void **state)
{
    vmm_system sys;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result res;
    vmm_err err;
    collect c;
    double e0[NX], e1[NX], e10[NX];
    size_t peak1, peak2;
    (void)state;
    make_truth(&sys);
    zz_default(&o);
    o.duration = 50;
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    vmm_filter_settings_default(&s);
    s.h = 0.01;
    assert_int_equal(vmm_filter_run(&res, r.t, r.z, r.c, r.n, vmm_system_f, &sys, &s, &err), 0);
    stream_run(&c, &r, &sys, &s, 0);
    lag_error(e0, &c, &res);
    free(c.o);
    peak1 = stream_run(&c, &r, &sys, &s, 1);
    lag_error(e1, &c, &res);
    free(c.o);
    stream_run(&c, &r, &sys, &s, 10);
    lag_error(e10, &c, &res);
    free(c.o);
    print_message("max |x_lag - x_full| (x0 y0 psi u v r): lag 0   %.2e %.2e %.2e %.2e %.2e %.2e\n", e0[0],
                  e0[1], e0[2], e0[3], e0[4], e0[5]);
    print_message("                                        lag 1   %.2e %.2e %.2e %.2e %.2e %.2e\n", e1[0],
                  e1[1], e1[2], e1[3], e1[4], e1[5]);
    print_message("                                        lag 10  %.2e %.2e %.2e %.2e %.2e %.2e\n", e10[0],
                  e10[1], e10[2], e10[3], e10[4], e10[5]);
    assert_true(fmax(e1[VMM_X0], e1[VMM_Y0]) < fmax(e0[VMM_X0], e0[VMM_Y0]));
    assert_true(fmax(e10[VMM_X0], e10[VMM_Y0]) < 0.1 * fmax(e1[VMM_X0], e1[VMM_Y0]));
    assert_true(fmax(e10[VMM_U], e10[VMM_V]) < 0.1 * fmax(e1[VMM_U], e1[VMM_V]));
    assert_true(fmax(e1[VMM_X0], e1[VMM_Y0]) < LAG1_POS);
    assert_true(fmax(e1[VMM_U], e1[VMM_V]) < LAG1_VEL);
    assert_true(fmax(e10[VMM_X0], e10[VMM_Y0]) < LAG10_POS);
    assert_true(fmax(e10[VMM_U], e10[VMM_V]) < LAG10_VEL);
    assert_true(fmax(e10[VMM_X0], e10[VMM_Y0]) > 0); /* a finite lag is not the full smoother */
    vmm_filter_result_free(&res);
    zz_free(&r);
    /* twice the run, the same window */
    o.duration = 100;
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    peak2 = stream_run(&c, &r, &sys, &s, 1);
    free(c.o);
    print_message("peak window at lag 1 s: %zu samples (50 s run), %zu (100 s run)\n", peak1, peak2);
    assert_int_equal(peak1, peak2);
    assert_true(peak1 >= 100 && peak1 <= 102);
    zz_free(&r);
}

/* Bad samples and settings: the stream names the sample and stops. */
static void test_stream_errors(void **state)
{
    vmm_system sys;
    vmm_filter_settings s;
    vmm_filter_stream *fs;
    vmm_err err;
    collect c = {0, 0, NULL};
    double z[3] = {0, 0, 0};
    vmm_controls u = {0, 10, 0};
    (void)state;
    make_truth(&sys);
    vmm_filter_settings_default(&s);
    assert_null(vmm_filter_stream_new(&s, -1, vmm_system_f, &sys, collect_out, &c, &err));
    assert_non_null(strstr(err.msg, "lag"));
    s.e_pos = -1;
    assert_null(vmm_filter_stream_new(&s, 1, vmm_system_f, &sys, collect_out, &c, &err));
    vmm_filter_settings_default(&s);
    fs = vmm_filter_stream_new(&s, 1, vmm_system_f, &sys, collect_out, &c, &err);
    assert_non_null(fs);
    assert_int_equal(vmm_filter_stream_push(fs, 0, z, &u, NULL, &err), 0);
    assert_int_equal(vmm_filter_stream_push(fs, 0, z, &u, NULL, &err), -1);
    assert_int_equal(err.sample, 1);
    assert_non_null(strstr(err.msg, "not after"));
    assert_int_equal(vmm_filter_stream_push(fs, 1, z, &u, NULL, &err), -1);
    assert_non_null(strstr(err.msg, "finished"));
    vmm_filter_stream_free(fs);
    fs = vmm_filter_stream_new(&s, 1, vmm_system_f, &sys, collect_out, &c, &err);
    assert_int_equal(vmm_filter_stream_push(fs, 0, z, &u, NULL, &err), 0);
    assert_int_equal(vmm_filter_stream_end(fs, &err), -1);
    assert_non_null(strstr(err.msg, "at least 2"));
    vmm_filter_stream_free(fs);
    fs = vmm_filter_stream_new(&s, 1, vmm_system_f, &sys, collect_out, &c, &err);
    u.delta = NAN;
    assert_int_equal(vmm_filter_stream_push(fs, 0, z, &u, NULL, &err), -1);
    assert_non_null(strstr(err.msg, "delta"));
    vmm_filter_stream_free(fs);
}

/* ---- the command line ---- */

static void write_run(const char *path, const zz_run *r, size_t bad_row)
{
    FILE *f = fopen(path, "w");
    size_t k;
    assert_non_null(f);
    fprintf(f, "# a comment line before the header\ntime,x0,y0,psi,delta,thrust # header comment\n");
    for (k = 0; k < r->n; k++) {
        if (k == 17) fprintf(f, "\n# a comment between rows\n");
        if (k == bad_row)
            fprintf(f, "%.17g,abc,%.17g,%.17g,%.17g,%.17g\n", r->t[k], r->z[3 * k + 1], r->z[3 * k + 2],
                    (double)r->c[k].delta, (double)r->c[k].thrust);
        else
            fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", r->t[k], r->z[3 * k], r->z[3 * k + 1],
                    r->z[3 * k + 2], (double)r->c[k].delta, (double)r->c[k].thrust);
    }
    fclose(f);
}

static char *slurp(const char *path, size_t *len)
{
    char *text;
    vmm_err err;
    if (vmm_read_file(&text, len, path, &err)) fail_msg("%s", err.msg);
    return text;
}

/* `vmm filter --lag T` with T longer than the run writes the same file, byte for byte, as
 * `vmm filter` (h given: the same h); a run of 2.5 MB (three reader chunks) with a bad field
 * far into it gives the same error, naming the same line, as the whole-run reader; so do the
 * filter's failures (a prediction of a buffered start sample, an update after an outlier); usage. */
static void test_cli_lag(void **state)
{
    const char *dir = vmm_test_tmpdir();
    char run_path[256], bad_path[256], out1[256], out2[256], out[8192], msg1[2048];
    vmm_system sys;
    zz_opts o;
    zz_run r;
    char *a, *b;
    size_t la, lb;
    int rc;
    (void)state;
    make_truth(&sys);
    zz_default(&o);
    o.duration = 250; /* 25001 rows, about 2.5 MB */
    assert_int_equal(zz_sim(&r, &sys, &o), 0);
    snprintf(run_path, sizeof run_path, "%s/run.csv", dir);
    snprintf(bad_path, sizeof bad_path, "%s/bad.csv", dir);
    snprintf(out1, sizeof out1, "%s/full.csv", dir);
    snprintf(out2, sizeof out2, "%s/lag.csv", dir);
    write_run(run_path, &r, (size_t)-1);
    write_run(bad_path, &r, 21000);
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s --out %s --h 0.01",
                      vmm_test_prog(), run_path, out1);
    assert_int_equal(rc, 0);
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s --out %s --h 0.01 "
                      "--lag 1000",
                      vmm_test_prog(), run_path, out2);
    print_message("%s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "fixed-lag"));
    assert_non_null(strstr(out, "25001 samples"));
    a = slurp(out1, &la);
    b = slurp(out2, &lb);
    assert_int_equal(la, lb);
    assert_true(memcmp(a, b, la) == 0);
    free(a);
    free(b);
    /* the reader's error, from the third chunk */
    rc = vmm_test_run(msg1, sizeof msg1,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s --out %s",
                      vmm_test_prog(), bad_path, out1);
    assert_int_equal(rc, 1);
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s --out %s --lag 2",
                      vmm_test_prog(), bad_path, out2);
    print_message("whole: %sstream: %s", msg1, out);
    assert_int_equal(rc, 1);
    assert_non_null(strstr(msg1, ":21005:"));
    assert_string_equal(out, msg1);
    /* the filter's errors name the same line: thrust 1e300 in every row (the prediction of
       sample 1 fails: with --lag while the start's samples are still buffered), an x0 outlier
       of 2e6 m on line 3000 (the update fails a few samples later; --h: the same h) */
    {
        static const char *const edit[2] = {"NR > 2 && $1 ~ /^[0-9]/ { $6 = \"1e300\" }",
                                            "NR == 3000 { $2 = \"2e6\" }"};
        for (la = 0; la < 2; la++) {
            char msg2[2048], *e1, *e2;
            unsigned long line = 0, sample = 0;
            rc = vmm_test_run(out, sizeof out, "awk -F, -v OFS=, '%s { print }' %s > %s", edit[la], run_path,
                              bad_path);
            assert_int_equal(rc, 0);
            rc = vmm_test_run(msg1, sizeof msg1,
                              "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s --out %s "
                              "--h 0.01 2>&1 | grep ' sample '",
                              vmm_test_prog(), bad_path, out1);
            rc = vmm_test_run(msg2, sizeof msg2,
                              "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s --out %s "
                              "--h 0.01 --lag 2 2>&1 | grep ' sample '",
                              vmm_test_prog(), bad_path, out2);
            print_message("whole: %sstream: %s", msg1, msg2);
            e1 = strstr(msg1, "bad.csv:");
            e2 = strstr(msg2, "bad.csv:");
            assert_non_null(e1);
            assert_non_null(e2);
            assert_int_equal(sscanf(e1, "bad.csv:%lu: sample %lu", &line, &sample), 2);
            /* the file: comment, header, rows from line 3; a blank and a comment after row 17 */
            assert_int_equal(line, sample + (sample < 17 ? 3 : 5));
            /* (float: 1e300 is no float, the control check refuses sample 0 already) */
            if (la == 0) assert_int_equal(sample, VMM_TEST_FLOAT ? 0 : 1);
            else assert_true(line >= 3000 && line < 3020);
            /* the stream's error names the line of its own sample too */
            assert_int_equal(sscanf(e2, "bad.csv:%lu: sample %lu", &line, &sample), 2);
            assert_int_equal(line, sample + (sample < 17 ? 3 : 5));
            /* the same failing sample (file, line, sample, time) in double; in float, after the
               outlier, the streaming smoother (it runs beside the forward pass) fails one sample
               before the whole run's forward pass. The step and reason may differ: the whole-run
               filter knows the run's largest speed and refuses a prediction faster than 5 times it
               ("prediction failed: diverged"), the stream cannot know it in advance (it fails later
               in the same sample: "non-finite value", or the update's "not positive definite"). */
            if (!VMM_TEST_FLOAT || la == 0) {
                const char *f1 = strstr(e1, "): "), *f2 = strstr(e2, "): ");
                assert_non_null(f1);
                assert_non_null(f2);
                assert_int_equal((int)(f1 - e1), (int)(f2 - e2));
                assert_true(strncmp(e1, e2, (size_t)(f1 - e1)) == 0);
            }
        }
    }
    /* usage */
    rc = vmm_test_run(out, sizeof out,
                      "%s filter --ship data/wpcc.ship --params data/wpcc_mavmm.params %s --out %s --lag -1",
                      vmm_test_prog(), run_path, out2);
    assert_int_equal(rc, 2);
    rc = vmm_test_run(out, sizeof out, "%s filter %s --out %s --lowpass 2 --lag 1", vmm_test_prog(), run_path,
                      out2);
    assert_int_equal(rc, 2);
    zz_free(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_whole_window_equals_rts),
        cmocka_unit_test(test_ring_equals_truncated_rts),
        cmocka_unit_test(test_ring_errors),
        cmocka_unit_test(test_stream_long_lag_equals_full),
        cmocka_unit_test(test_stream_finite_lag),
        cmocka_unit_test(test_stream_errors),
        cmocka_unit_test(test_cli_lag),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
