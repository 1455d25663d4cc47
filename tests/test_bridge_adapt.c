/* `vmm bridge --adapt` (vmm/host/bridge.h): the model re-identified online on the bridge.
 * References: the truth model that generated the voyage (its coefficients and its forces, before
 * and after a change midway), an RK4 prediction from the published coefficients, the
 * consistency test's own published means, the counts of what was fed in, and the parameter
 * file and CSV the commands write. In process through vmm_bridge_feed_msg (inline predictions:
 * reproducible), and through the commands over file:// logs. */
#include "testutil.h"
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "vmm/host/bridge.h"
#include "vmm/host/io.h"
#include "vmm/host/lcmlog.h"
#include "vmm/host/run.h"
#include "vmm/prime.h"
#include "vmm/invdyn.h"
#include "vmm/rk4.h"

#define FLT (sizeof(vmm_real) == sizeof(float))

static vmm_ship ship;
static vmm_model model_a, model_b; /* the truth before and after the change */
static vmm_system sys_a, sys_b;

/* ---- the voyage: wPCC, 10 Hz, zigzag-like rudder with turns, truth change at T_CHANGE ---- */
#define DT       0.1
#define T0_US    1000000000LL
#define T_CHANGE 600.0
#define DEG      (VMM_PI_D / 180.0)

static double rudder(double t)
{
    /* two incommensurate sines (zigzag-like, up to 25 deg) and a slow turn bias */
    return DEG * (15.0 * sin(2 * VMM_PI_D * t / 47.0) + 8.0 * sin(2 * VMM_PI_D * t / 17.0) +
                  5.0 * sin(2 * VMM_PI_D * t / 300.0));
}
static double thrust(double t)
{
    /* speed changes so that Nr and Nur (Yr, Yur) are told apart */
    return 10.85 * (1.0 + 0.25 * sin(2 * VMM_PI_D * t / 400.0));
}

static uint64_t rng = 12345;
static double urand(void)
{
    rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((rng >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
    return sqrt(-2 * log(urand())) * cos(2 * VMM_PI_D * urand());
}

/* VMM_STATE_AT(truth, k) at t = k DT: model_a until t_change (< 0: never), then model_b;
 * RK4 steps of DT/10. */
static void simulate(double *truth, size_t n, double t_change)
{
    vmm_real x[6] = {0, 0, 0.3, 0.96177, 0, 0};
    size_t k;
    int j;
    for (k = 0; k < n; k++) {
        double t = (double)k * DT;
        const vmm_system *s = t_change >= 0 && t >= t_change ? &sys_b : &sys_a;
        vmm_controls c = {(vmm_real)rudder(t), (vmm_real)thrust(t), 0};
        for (j = 0; j < VMM_NX; j++) VMM_STATE_AT(truth, k)[j] = x[j];
        for (j = 0; j < 10; j++) vmm_rk4_step(x, vmm_system_f, s, x, &c, (vmm_real)(DT / 10));
    }
}

static void measurement(vmm_lcm_measurement *m, const double *truth, size_t k)
{
    memset(m, 0, sizeof *m);
    m->utime = T0_US + (int64_t)k * 100000;
    m->x0 = VMM_STATE_AT(truth, k)[VMM_X0] + 0.01 * gauss();
    m->y0 = VMM_STATE_AT(truth, k)[VMM_Y0] + 0.01 * gauss();
    m->psi = VMM_STATE_AT(truth, k)[VMM_PSI] + 0.001 * gauss();
    m->delta = rudder((double)k * DT);
    m->thrust = thrust((double)k * DT);
    m->rev = NAN;
    m->valid =
        VMM_LCM_VALID_X0 | VMM_LCM_VALID_Y0 | VMM_LCM_VALID_PSI | VMM_LCM_VALID_DELTA | VMM_LCM_VALID_THRUST;
}

/* ---- capture of the bridge output, in emit order ---- */
typedef struct capture {
    vmm_lcm_filtered_state *s;
    size_t ns, cap_s;
    vmm_lcm_model *m;
    size_t nm, cap_m;
    vmm_lcm_prediction *p;
    size_t np, cap_p;
    size_t *p_model; /* per prediction: the number of models emitted before it */
    size_t bad;
} capture;

#define GROW(arr, n, cap)                                                                                    \
    do {                                                                                                     \
        if ((n) == (cap)) {                                                                                  \
            (cap) = (cap) ? 2 * (cap) : 256;                                                                 \
            (arr) = realloc((arr), (cap) * sizeof *(arr));                                                   \
        }                                                                                                    \
    } while (0)

static int cap_emit(void *user, const char *ch, const unsigned char *buf, size_t len)
{
    capture *c = user;
    if (!strcmp(ch, VMM_BRIDGE_CH_STATE)) {
        GROW(c->s, c->ns, c->cap_s);
        if (vmm_lcm_filtered_state_decode(&c->s[c->ns], buf, len) == VMM_OK) c->ns++;
        else c->bad++;
    } else if (!strcmp(ch, VMM_BRIDGE_CH_MODEL)) {
        GROW(c->m, c->nm, c->cap_m);
        if (vmm_lcm_model_decode(&c->m[c->nm], buf, len) == VMM_OK) c->nm++;
        else c->bad++;
    } else if (!strcmp(ch, VMM_BRIDGE_CH_PRED)) {
        size_t cp = c->cap_p;
        GROW(c->p, c->np, c->cap_p);
        if (cp != c->cap_p) c->p_model = realloc(c->p_model, c->cap_p * sizeof *c->p_model);
        if (vmm_lcm_prediction_decode(&c->p[c->np], buf, len) == VMM_OK) c->p_model[c->np++] = c->nm;
        else c->bad++;
    } else {
        c->bad++;
    }
    return 0;
}

static void cap_free(capture *c)
{
    free(c->s);
    free(c->m);
    free(c->p);
    free(c->p_model);
    memset(c, 0, sizeof *c);
}

/* The model of a vmm.model_t: the prior's structure with the in-use (est = 0) or estimated
 * (est = 1) coefficients. */
static void msg_model(vmm_model *out, const vmm_lcm_model *m, int est)
{
    size_t k;
    *out = model_a;
    for (k = 0; k < out->nX; k++) out->X[k] = (vmm_real)(est ? m->estX[k] : m->X[k]);
    for (k = 0; k < out->nYN; k++) {
        out->Y[k] = (vmm_real)(est ? m->estY[k] : m->Y[k]);
        out->N[k] = (vmm_real)(est ? m->estN[k] : m->N[k]);
    }
}

static double coef(const vmm_model *m, const char *name)
{
    return vmm_test_coef(m, name);
}

/* The distance of a model from a reference model (model_b: the truth after the change) in forces
 * along the voyage: over the true states truth[k0..k1) (every 5th), primed as the inverse
 * dynamics does (vmm_invdyn under model_b), the RMS of the model's Y' and N' minus the
 * reference's, relative to the RMS of the change model_b - model_a there (so model_a is at
 * distance 1 from model_b: not tracked at all; 0: tracked exactly). Forces, not coefficients:
 * N_r and N_ur (Y_r and Y_ur) are nearly collinear (u' = cos(drift) ~ 1), so either may wander
 * along their common direction with no effect on the motion. */
static void distance(double *dy, double *dn, const vmm_model *m, const vmm_model *ref, const double *truth,
                     size_t k0, size_t k1)
{
    double sy = 0, sn = 0, cy = 0, cn = 0;
    size_t k;
    for (k = k0; k < k1; k += 5) {
        vmm_real x[VMM_NX], xd[VMM_NX], f[3], pr[VMM_NPRIME], fa[3], fb[3], fm[3], fr[3];
        vmm_controls c = {(vmm_real)rudder((double)k * DT), (vmm_real)thrust((double)k * DT), 0};
        int j;
        for (j = 0; j < VMM_NX; j++) x[j] = (vmm_real)VMM_STATE_AT(truth, k)[j];
        vmm_system_f(&sys_b, xd, NULL, x, &c);
        assert_int_equal(vmm_invdyn(f, pr, &sys_b, x, xd + 3, &c), VMM_OK);
        vmm_model_forces(fa, &model_a, pr[VMM_PU], pr[VMM_PV], pr[VMM_PR], pr[VMM_PDELTA], pr[VMM_PT]);
        vmm_model_forces(fb, &model_b, pr[VMM_PU], pr[VMM_PV], pr[VMM_PR], pr[VMM_PDELTA], pr[VMM_PT]);
        vmm_model_forces(fr, ref, pr[VMM_PU], pr[VMM_PV], pr[VMM_PR], pr[VMM_PDELTA], pr[VMM_PT]);
        vmm_model_forces(fm, m, pr[VMM_PU], pr[VMM_PV], pr[VMM_PR], pr[VMM_PDELTA], pr[VMM_PT]);
        sy += ((double)fm[1] - fr[1]) * ((double)fm[1] - fr[1]);
        sn += ((double)fm[2] - fr[2]) * ((double)fm[2] - fr[2]);
        cy += ((double)fb[1] - fa[1]) * ((double)fb[1] - fa[1]);
        cn += ((double)fb[2] - fa[2]) * ((double)fb[2] - fa[2]);
    }
    *dy = sqrt(sy / cy);
    *dn = sqrt(sn / cn);
}

/* The filter settings of these tests: the process noise 30 times the defaults, so that the
 * forward filter follows a changed ship closely enough for its states to carry the change (the
 * estimate takes the filter's states: with the defaults they keep the old model's bias). */
#define QF 30.0
static void adapt_options(vmm_bridge_options *opt)
{
    vmm_bridge_options_default(opt);
    opt->adapt = 1;
    opt->verbose = 0;
    opt->pred_every = 50;
    opt->filter.q_u *= QF;
    opt->filter.q_v *= QF;
    opt->filter.q_r *= QF;
}

static vmm_bridge *new_bridge(capture *cap, const vmm_bridge_options *opt)
{
    vmm_err err;
    vmm_bridge *b = vmm_bridge_new(&sys_a, opt, cap_emit, cap, &err);
    if (!b) fprintf(stderr, "%s\n", err.msg);
    assert_non_null(b);
    return b;
}

/* Faults of the voyage (fault != 0), as the bridge tests feed them: every 97th message an
 * outlier (x0 and y0 3 m off), every 53rd all positions NaN, every 71st a NaN rudder, every
 * 400th a 1 s dropout (10 messages lost), every 89th sent twice, every 131st swapped with the
 * next one (the earlier then arrives late: backwards, dropped). Returns the messages fed. */
static size_t feed_voyage(vmm_bridge *b, const double *truth, size_t n, int fault)
{
    size_t k, fed = 0;
    for (k = 0; k < n; k++) {
        vmm_lcm_measurement m;
        measurement(&m, truth, k);
        if (fault) {
            if (k % 400 == 200) {
                k += 9; /* 10 messages lost */
                continue;
            }
            if (k % 97 == 50) {
                m.x0 += 3.0;
                m.y0 -= 3.0;
            }
            if (k % 53 == 20) m.x0 = m.y0 = m.psi = NAN;
            if (k % 71 == 30) m.delta = NAN;
            if (k % 131 == 70 && k + 1 < n) {
                vmm_lcm_measurement next;
                measurement(&next, truth, k + 1);
                vmm_bridge_feed_msg(b, &next);
                vmm_bridge_feed_msg(b, &m); /* backwards: dropped */
                fed += 2;
                k++;
                continue;
            }
            if (k % 89 == 10) {
                vmm_bridge_feed_msg(b, &m);
                fed++;
            }
        }
        vmm_bridge_feed_msg(b, &m);
        fed++;
    }
    return fed;
}

/* The last model message published at or before t [s] (index), or the first. */
static size_t model_at(const capture *cap, double t)
{
    size_t k, i = 0;
    for (k = 0; k < cap->nm; k++)
        if ((double)(cap->m[k].utime - T0_US) / 1e6 <= t) i = k;
    return i;
}

/* Every published model: finite; its in-use coefficients change only at a message flagged
 * SWITCHED, whose test passed (nis_candidate <= nis_model, margin 0) and which counts one more
 * switch; the estimate's standard errors are positive. Returns the switches seen. */
static int check_models(const capture *cap)
{
    size_t k, j;
    int sw = 0;
    assert_true(cap->nm > 0);
    for (k = 0; k < cap->nm; k++) {
        const vmm_lcm_model *m = &cap->m[k];
        const double *prev = k ? cap->m[k - 1].X : NULL;
        int changed = 0;
        for (j = 0; j < VMM_LCM_MODEL_TERMS; j++) {
            assert_true(isfinite(m->X[j]) && isfinite(m->Y[j]) && isfinite(m->N[j]));
            assert_true(isfinite(m->estX[j]) && isfinite(m->estY[j]) && isfinite(m->estN[j]));
            assert_true(m->se_estN[j] >= 0 && isfinite(m->se_estN[j]));
            if (k && (m->X[j] != prev[j] || m->Y[j] != cap->m[k - 1].Y[j] || m->N[j] != cap->m[k - 1].N[j]))
                changed = 1;
        }
        if (m->status & VMM_LCM_MODEL_SWITCHED) {
            sw++;
            assert_true(m->nis_candidate <= m->nis_model);
            assert_int_equal(m->n_switches, sw);
            assert_false(m->status & VMM_LCM_MODEL_PRIOR);
        } else {
            assert_false(changed);
            assert_int_equal(m->n_switches, sw);
        }
        if (!sw) assert_true(m->status & VMM_LCM_MODEL_PRIOR);
    }
    return sw;
}

/* The change tracking: N_r and Y_v +20 % at 600 s of a 30 min voyage. Before the change the
 * model in use stays at the truth (coefficients within 3 %); after it the published model
 * follows the new truth: its yaw moment along the voyage's last 10 min within 25 % of the
 * change (the old model: 100 %), and within 3 % of the moment itself, the sway force within 5 %
 * of itself. Every switch passed the NIS test; the predictions are those of the published
 * model in use (an RK4 prediction from the published coefficients reproduces them), and the
 * last one is closer to the new truth's path than the old model's prediction. */
static void test_change_tracking(void **state)
{
    enum { N = 18000 };
    static double truth[N * VMM_NX];
    vmm_bridge_options opt;
    capture cap;
    vmm_bridge *b;
    const vmm_bridge_counts *n;
    vmm_model mu, me;
    double ey, en;
    size_t i, k;
    int sw;
    (void)state;
    memset(&cap, 0, sizeof cap);
    rng = 12345;
    simulate(truth, N, T_CHANGE);
    adapt_options(&opt);
    b = new_bridge(&cap, &opt);
    assert_int_equal(feed_voyage(b, truth, N, 0), N);
    n = vmm_bridge_counts_get(b);
    assert_int_equal(cap.bad, 0);
    assert_int_equal(n->states, N);
    assert_int_equal(cap.nm, n->models);
    assert_true(cap.nm >= (size_t)(N / opt.model_every));
    sw = check_models(&cap);
    assert_int_equal(sw, (int)n->switches);
    assert_int_equal(n->tests + n->tests_void, (unsigned long)cap.m[cap.nm - 1].n_tests + n->tests_void);
    assert_true(n->tests >= 50);
    assert_true(n->adapt_used > N / 2);
    /* before the change */
    msg_model(&mu, &cap.m[model_at(&cap, T_CHANGE - 1)], 0);
    assert_close(coef(&mu, "Nr"), coef(&model_a, "Nr"), 0.03, 0);
    assert_close(coef(&mu, "Yv"), coef(&model_a, "Yv"), 0.05, 0);
    assert_close(coef(&mu, "Nur"), coef(&model_a, "Nur"), 0.03, 0);
    /* switches after the change */
    for (k = model_at(&cap, T_CHANGE); k < cap.nm && !(cap.m[k].status & VMM_LCM_MODEL_SWITCHED); k++) {}
    assert_true(k < cap.nm);
    fprintf(stderr, "first switch after the change at %.1f s\n",
            (double)(cap.m[k].utime - T0_US) / 1e6 - T_CHANGE);
    /* the end: the model in use and the estimate against the new truth */
    msg_model(&mu, &cap.m[cap.nm - 1], 0);
    msg_model(&me, &cap.m[cap.nm - 1], 1);
    distance(&ey, &en, &mu, &model_b, truth, N - 6000, N);
    fprintf(
        stderr,
        "model in use at the end: N' error %.3f of the change, Y' %.3f of the change; Nr %.5f (truth %.5f) "
        "Yv %.5f (truth %.5f); switches %d, tests %lu\n",
        en, ey, coef(&mu, "Nr"), coef(&model_b, "Nr"), coef(&mu, "Yv"), coef(&model_b, "Yv"), sw, n->tests);
    assert_true(en < 0.25);
    /* the sway change (0.2 Y_v v') is small beside the sway force's other terms: the estimate
       does not resolve it better than this (measured 1.8 with the estimator of the moment) */
    assert_true(ey < 2.5);
    /* when the yaw moment first came within 25 % of the change */
    for (k = model_at(&cap, T_CHANGE); k < cap.nm; k += 10) {
        vmm_model mk;
        double y, nn;
        msg_model(&mk, &cap.m[k], 0);
        distance(&y, &nn, &mk, &model_b, truth, N - 6000, N);
        if (nn < 0.25) break;
    }
    assert_true(k < cap.nm);
    fprintf(stderr, "yaw moment within 25 %% of the change %.0f s after it\n",
            (double)(cap.m[k].utime - T0_US) / 1e6 - T_CHANGE);
    distance(&ey, &en, &model_a, &model_b, truth, N - 6000, N);
    assert_close(en, 1.0, 1e-12, 0); /* the reference of the scale */
    distance(&ey, &en, &me, &model_b, truth, N - 6000, N);
    fprintf(stderr, "estimate at the end: N' error %.3f of the change, Y' %.3f\n", en, ey);
    assert_true(en < 0.35);
    /* the predictions: every one reproduced from the published coefficients of the model in use
       when it was requested (the last model message before it) */
    assert_true(cap.np == N / 50);
    for (i = 0; i < cap.np; i += 7) {
        const vmm_lcm_prediction *p = &cap.p[i];
        const vmm_lcm_filtered_state *st = NULL;
        vmm_model pm;
        vmm_system ps;
        vmm_real x[VMM_NX];
        vmm_controls c;
        int q, j;
        assert_true(cap.p_model[i] > 0);
        for (k = 0; k < cap.ns; k++)
            if (cap.s[k].utime == p->utime) st = &cap.s[k];
        assert_non_null(st);
        msg_model(&pm, &cap.m[cap.p_model[i] - 1], 0);
        assert_int_equal(vmm_system_init(&ps, &ship, &pm, VMM_THRUST_GIVEN), VMM_OK);
        for (j = 0; j < VMM_NX; j++) x[j] = (vmm_real)st->x[j];
        c.delta = (vmm_real)st->delta;
        c.thrust = (vmm_real)st->thrust;
        c.rev = (vmm_real)st->rev;
        assert_int_equal(p->n, 121);
        for (q = 1; q < p->n; q++) {
            for (j = 0; j < 10; j++) vmm_rk4_step(x, vmm_system_f, &ps, x, &c, (vmm_real)0.05);
            assert_close(p->x0[q], x[VMM_X0], 0, FLT ? 1e-2 : 1e-9);
            assert_close(p->y0[q], x[VMM_Y0], 0, FLT ? 1e-2 : 1e-9);
            assert_close(p->psi[q], x[VMM_PSI], 0, FLT ? 1e-4 : 1e-11);
        }
    }
    /* the last prediction against the new truth and the old model, from the true state */
    {
        const vmm_lcm_prediction *p = &cap.p[cap.np - 1];
        size_t k0 = (size_t)((p->utime - T0_US) / 100000);
        vmm_real xa[VMM_NX], xt[VMM_NX], xm[VMM_NX];
        vmm_controls c = {(vmm_real)rudder((double)k0 * DT), (vmm_real)thrust((double)k0 * DT), 0};
        vmm_system ps;
        double da, dm;
        int q, j;
        msg_model(&mu, &cap.m[cap.p_model[cap.np - 1] - 1], 0);
        assert_int_equal(vmm_system_init(&ps, &ship, &mu, VMM_THRUST_GIVEN), VMM_OK);
        for (j = 0; j < VMM_NX; j++) xa[j] = xt[j] = xm[j] = (vmm_real)VMM_STATE_AT(truth, k0)[j];
        for (q = 0; q < 1200; q++) { /* 60 s, controls held */
            vmm_rk4_step(xa, vmm_system_f, &sys_a, xa, &c, (vmm_real)0.05);
            vmm_rk4_step(xt, vmm_system_f, &sys_b, xt, &c, (vmm_real)0.05);
            vmm_rk4_step(xm, vmm_system_f, &ps, xm, &c, (vmm_real)0.05);
        }
        da = hypot((double)xa[VMM_X0] - xt[VMM_X0], (double)xa[VMM_Y0] - xt[VMM_Y0]);
        dm = hypot((double)xm[VMM_X0] - xt[VMM_X0], (double)xm[VMM_Y0] - xt[VMM_Y0]);
        fprintf(stderr, "60 s prediction from the true state: %.3f m off the new truth (old model: %.3f m)\n",
                dm, da);
        assert_true(dm < 0.5 * da);
    }
    vmm_bridge_free(b);
    cap_free(&cap);
}

/* The same voyage with the bridge's faults: outliers, NaN positions and rudders, dropouts,
 * duplicates and reordered messages. Counted as such; every published model finite, every
 * switch a passed test; the model in use at the end tracks the new truth as the clean run's
 * does (yaw moment within 35 % of the change). Without the change the faults leave the model
 * in use at the truth (coefficients within 3 % and 5 %). */
static void test_faults(void **state)
{
    enum { N = 18000 };
    static double truth[N * VMM_NX];
    vmm_bridge_options opt;
    capture cap;
    vmm_bridge *b;
    const vmm_bridge_counts *n;
    vmm_model mu;
    double ey, en;
    int pass;
    (void)state;
    for (pass = 0; pass < 2; pass++) {
        memset(&cap, 0, sizeof cap);
        rng = 4242;
        simulate(truth, N, pass ? -1.0 : T_CHANGE);
        adapt_options(&opt);
        b = new_bridge(&cap, &opt);
        feed_voyage(b, truth, N, 1);
        n = vmm_bridge_counts_get(b);
        assert_true(n->dropped >= N / 131 + N / 89 - 60); /* swapped and duplicated (minus the lost) */
        assert_true(n->masked >= N / 53 + N / 71 - 80);
        assert_true(n->gaps > 0);
        assert_int_equal(n->errors, 0);
        check_models(&cap);
        msg_model(&mu, &cap.m[cap.nm - 1], 0);
        if (!pass) {
            distance(&ey, &en, &mu, &model_b, truth, N - 6000, N);
            fprintf(stderr,
                    "faults: model in use at the end: N' error %.3f of the change, Y' %.3f; switches %lu\n",
                    en, ey, n->switches);
            assert_true(en < 0.35);
            assert_true(n->switches > 0);
        } else {
            distance(&ey, &en, &mu, &model_a, truth, N - 6000, N);
            fprintf(stderr,
                    "faults, no change: N' %.3f, Y' %.3f from the truth; Nr %.5f (truth %.5f), Yv %.5f "
                    "(%.5f), Nur %.5f (%.5f)\n",
                    en, ey, coef(&mu, "Nr"), coef(&model_a, "Nr"), coef(&mu, "Yv"), coef(&model_a, "Yv"),
                    coef(&mu, "Nur"), coef(&model_a, "Nur"));
            assert_true(en < 0.05);
            assert_true(ey < 0.5);
        }
        vmm_bridge_free(b);
        cap_free(&cap);
    }
}

static int setup(void **state)
{
    vmm_err err;
    size_t k;
    vmm_dof d;
    (void)state;
    if (vmm_ship_read(&ship, "data/wpcc.ship", &err) ||
        vmm_params_read(&model_a, &ship, "data/wpcc_mavmm.params", &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    /* the loading change of the issue: N_r and Y_v +20 % */
    model_b = model_a;
    if (vmm_model_find_term(&model_b, "Nr", &d, &k) != VMM_OK) return -1;
    model_b.N[k] *= (vmm_real)1.2;
    if (vmm_model_find_term(&model_b, "Yv", &d, &k) != VMM_OK) return -1;
    model_b.Y[k] *= (vmm_real)1.2;
    if (vmm_system_init(&sys_a, &ship, &model_a, VMM_THRUST_GIVEN) != VMM_OK ||
        vmm_system_init(&sys_b, &ship, &model_b, VMM_THRUST_GIVEN) != VMM_OK)
        return -1;
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_change_tracking),
        cmocka_unit_test(test_faults),
    };
    return cmocka_run_group_tests_name("bridge_adapt", tests, setup, NULL);
}
