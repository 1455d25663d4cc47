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
#include "vmm/host/ofile.h"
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

/* the measurement noise the filter's defaults assume: e_pos 0.05 m, e_psi 0.5 deg as 3 sigma */
#define SIG_POS 0.0167
#define SIG_PSI (0.167 * DEG)
/* A rate gyro among the measurements (gyro_sd > 0): the yaw rate with white noise gyro_sd
 * [rad/s] from its own generator (the other draws stay as without it). */
static double gyro_sd;
static uint64_t rng_gyro = 777;
static double gauss_gyro(void)
{
    const uint64_t keep = rng;
    double g;
    rng = rng_gyro;
    g = gauss();
    rng_gyro = rng;
    rng = keep;
    return g;
}
static void measurement(vmm_lcm_measurement *m, const double *truth, size_t k)
{
    memset(m, 0, sizeof *m);
    m->utime = T0_US + (int64_t)k * 100000;
    m->x0 = VMM_STATE_AT(truth, k)[VMM_X0] + SIG_POS * gauss();
    m->y0 = VMM_STATE_AT(truth, k)[VMM_Y0] + SIG_POS * gauss();
    m->psi = VMM_STATE_AT(truth, k)[VMM_PSI] + SIG_PSI * gauss();
    m->delta = rudder((double)k * DT);
    m->thrust = thrust((double)k * DT);
    m->rev = NAN;
    m->valid =
        VMM_LCM_VALID_X0 | VMM_LCM_VALID_Y0 | VMM_LCM_VALID_PSI | VMM_LCM_VALID_DELTA | VMM_LCM_VALID_THRUST;
    if (gyro_sd > 0) {
        m->r = VMM_STATE_AT(truth, k)[VMM_R] + gyro_sd * gauss_gyro();
        m->valid |= VMM_LCM_VALID_R;
    }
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

/* The mean end-point error [m] of 60 s predictions with model m from true states of
 * truth[k0..k1) (every 60 s), under the voyage's own rudder and thrust, against the same
 * predictions with the truth ref. */
static double pred_error(const vmm_model *m, const vmm_system *ref, const double *truth, size_t k0, size_t k1)
{
    vmm_system ps;
    double d = 0;
    size_t k, nk = 0;
    assert_int_equal(vmm_system_init(&ps, &ship, m, VMM_THRUST_GIVEN), VMM_OK);
    for (k = k0; k + 600 <= k1; k += 600) {
        vmm_real xt[VMM_NX], xm[VMM_NX];
        size_t q;
        int j;
        for (j = 0; j < VMM_NX; j++) xt[j] = xm[j] = (vmm_real)VMM_STATE_AT(truth, k)[j];
        for (q = 0; q < 600; q++) {
            double t = (double)(k + q) * DT;
            vmm_controls c = {(vmm_real)rudder(t), (vmm_real)thrust(t), 0};
            for (j = 0; j < 2; j++) {
                vmm_rk4_step(xt, vmm_system_f, ref, xt, &c, (vmm_real)(DT / 2));
                vmm_rk4_step(xm, vmm_system_f, &ps, xm, &c, (vmm_real)(DT / 2));
            }
        }
        d += hypot((double)xm[VMM_X0] - xt[VMM_X0], (double)xm[VMM_Y0] - xt[VMM_Y0]);
        nk++;
    }
    return d / (double)nk;
}

/* The settings of these tests: `vmm bridge --adapt` with its defaults (the kinematic source),
 * predictions every 50 states; source VMM_BRIDGE_ADAPT_EKF: the filter's states instead, with
 * RK4 propagation (Euler at 10 Hz biases the samples by a few %, vmm/adapt.h) and the process
 * noise 10 times the defaults, so that the forward filter follows a changed ship closely enough
 * for its states to carry part of the change (with the defaults they keep much of the old
 * model's bias; much more and the NIS no longer tells the models apart). */
static int kin_split; /* the next bridges with --kin-split */
static void adapt_options(vmm_bridge_options *opt, int source)
{
    vmm_bridge_options_default(opt);
    opt->adapt = 1;
    opt->kin_split = kin_split;
    opt->verbose = 0;
    opt->pred_every = 50;
    opt->adapt_source = source;
    if (source == VMM_BRIDGE_ADAPT_EKF) {
        opt->filter.q_u *= 10;
        opt->filter.q_v *= 10;
        opt->filter.q_r *= 10;
        opt->filter.rk4 = 1;
    }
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
 * SWITCHED, whose test passed (nis_candidate <= nis_model, pos_candidate <= pos_model, margin
 * 0) and which counts one more switch; the estimate's standard errors are positive. Returns the
 * switches seen. */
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
            assert_true(m->pos_candidate <= m->pos_model && m->pos_model > 0);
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

/* The model message in use when the prediction starting at utime ut was requested: the last
 * one before ut, or at ut unless it is the switch of that message (the prediction is requested
 * with the state, before the switch). */
static const vmm_lcm_model *model_for_prediction(const capture *cap, int64_t ut)
{
    const vmm_lcm_model *m = NULL;
    size_t k;
    for (k = 0; k < cap->nm; k++) {
        if (cap->m[k].utime > ut || (cap->m[k].utime == ut && (cap->m[k].status & VMM_LCM_MODEL_SWITCHED)))
            break;
        m = &cap->m[k];
    }
    return m;
}

/* Every `every`-th published prediction equals an RK4 prediction (the bridge's step 0.05 s,
 * 121 points) from its starting state, with its controls held, under the published
 * coefficients of the model in use when it was requested. Some checked predictions come after
 * a switch, and there the old model's predictions differ by more than 5 cm (the check can
 * fail). */
static void check_predictions(const capture *cap, size_t every)
{
    size_t i, k, after = 0;
    double dafter = 0;
    for (i = 0; i < cap->np; i += every) {
        const vmm_lcm_prediction *p = &cap->p[i];
        const vmm_lcm_filtered_state *st = NULL;
        const vmm_lcm_model *mm = model_for_prediction(cap, p->utime);
        vmm_model pm;
        vmm_system ps;
        vmm_real x[VMM_NX], xa[VMM_NX];
        vmm_controls c;
        double dmax = 0;
        int q, j;
        assert_non_null(mm);
        for (k = 0; k < cap->ns; k++)
            if (cap->s[k].utime == p->utime) st = &cap->s[k];
        assert_non_null(st);
        msg_model(&pm, mm, 0);
        assert_int_equal(vmm_system_init(&ps, &ship, &pm, VMM_THRUST_GIVEN), VMM_OK);
        for (j = 0; j < VMM_NX; j++) x[j] = xa[j] = (vmm_real)st->x[j];
        c.delta = (vmm_real)st->delta;
        c.thrust = (vmm_real)st->thrust;
        c.rev = (vmm_real)st->rev;
        assert_int_equal(p->n, 121);
        for (q = 1; q < p->n; q++) {
            for (j = 0; j < 10; j++) {
                vmm_rk4_step(x, vmm_system_f, &ps, x, &c, (vmm_real)0.05);
                vmm_rk4_step(xa, vmm_system_f, &sys_a, xa, &c, (vmm_real)0.05);
            }
            assert_close(p->x0[q], x[VMM_X0], 0, FLT ? 1e-2 : 1e-9);
            assert_close(p->y0[q], x[VMM_Y0], 0, FLT ? 1e-2 : 1e-9);
            assert_close(p->psi[q], x[VMM_PSI], 0, FLT ? 1e-4 : 1e-11);
            if (fabs(p->x0[q] - xa[VMM_X0]) > dmax) dmax = fabs(p->x0[q] - xa[VMM_X0]);
        }
        if (mm->n_switches > 0) {
            after++;
            if (dmax > dafter) dafter = dmax;
        }
    }
    assert_true(after > 0 && dafter > 0.05);
}

/* The change tracking: N_r and Y_v +20 % at 600 s of a 30 min voyage. Before the change the
 * model in use stays at the truth (forces within 5 % (N'), 50 % (Y') of the change). After it
 * the published model follows the new truth: 60 s predictions along the last 10 min, from true
 * states under the voyage's own controls, within pred_bound of the old model's error, both for
 * the model in use and for the running estimate, and the yaw moment within moment_bound of the
 * change. Every switch passed the test (check_models); the predictions the bridge publishes are
 * those of the published model in use (an RK4 prediction from the published coefficients
 * reproduces them).
 * Under the sanitizers (VMM_TEST_SAN) the voyage is 20 min: the change at 600 s, the same bridge
 * and every assertion above, "the last 10 min" then the 10 min right after the change (the
 * tracking has to be done by 10 min after it, not by 20); the plain suite sails the 30 min. */
static void run_change(int source, double pred_bound, double moment_bound, double gyro)
{
    enum { NFULL = 18000 };
    static double truth[NFULL * VMM_NX];
    const size_t nv = VMM_TEST_SAN ? NFULL * 2 / 3 : NFULL;
    vmm_bridge_options opt;
    capture cap;
    vmm_bridge *b;
    const vmm_bridge_counts *n;
    vmm_model mu, me;
    double ey, en;
    size_t k;
    int sw;
    memset(&cap, 0, sizeof cap);
    rng = 12345;
    rng_gyro = 777;
    gyro_sd = gyro;
    simulate(truth, nv, T_CHANGE);
    adapt_options(&opt, source);
    b = new_bridge(&cap, &opt);
    assert_int_equal(feed_voyage(b, truth, nv, 0), nv);
    n = vmm_bridge_counts_get(b);
    assert_int_equal(cap.bad, 0);
    assert_int_equal(n->states, nv);
    assert_int_equal(cap.nm, n->models);
    assert_true(cap.nm >= (size_t)(nv / opt.model_every));
    sw = check_models(&cap);
    assert_int_equal(sw, (int)n->switches);
    /* the test refuses too: some candidates failed it (flagged REFUSED until the next test) */
    assert_true(n->tests > n->switches);
    for (k = 0; k < cap.nm && !(cap.m[k].status & VMM_LCM_MODEL_REFUSED); k++) {}
    assert_true(k < cap.nm);
    assert_true(cap.m[k].nis_candidate > cap.m[k].nis_model || cap.m[k].pos_candidate > cap.m[k].pos_model);
    assert_int_equal(n->tests + n->tests_void, (unsigned long)cap.m[cap.nm - 1].n_tests + n->tests_void);
    /* tests of adapt_window (300) messages back to back, less the waits for a new sample:
       50 in the plain suite's 30 min (measured 51, 50), 30 in 20 min (measured 31, 30) */
    assert_true(n->tests >= (nv - 3000) / 300);
    assert_true(n->adapt_pushed > nv * 9 / 10 && n->adapt_used > 0);
    /* before the change */
    msg_model(&mu, &cap.m[model_at(&cap, T_CHANGE - 1)], 0);
    distance(&ey, &en, &mu, &model_a, truth, 0, 6000);
    fprintf(stderr, "model in use before the change: N' %.3f, Y' %.3f of the change from the truth\n", en,
            ey);
    assert_true(en < 0.05);
    assert_true(ey < 0.5);
    /* switches after the change */
    for (k = model_at(&cap, T_CHANGE); k < cap.nm && !(cap.m[k].status & VMM_LCM_MODEL_SWITCHED); k++) {}
    assert_true(k < cap.nm);
    fprintf(stderr, "first switch after the change at %.1f s\n",
            (double)(cap.m[k].utime - T0_US) / 1e6 - T_CHANGE);
    /* the end: the model in use and the estimate against the new truth, in forces along the
       voyage's last 10 min and in 60 s predictions along it */
    msg_model(&mu, &cap.m[cap.nm - 1], 0);
    msg_model(&me, &cap.m[cap.nm - 1], 1);
    distance(&ey, &en, &model_a, &model_b, truth, nv - 6000, nv);
    assert_close(en, 1.0, 1e-12, 0); /* the reference of the scale */
    {
        double eny, enn, pa, pu, pe;
        distance(&ey, &en, &mu, &model_b, truth, nv - 6000, nv);
        distance(&eny, &enn, &me, &model_b, truth, nv - 6000, nv);
        pa = pred_error(&model_a, &sys_b, truth, nv - 6000, nv);
        pu = pred_error(&mu, &sys_b, truth, nv - 6000, nv);
        pe = pred_error(&me, &sys_b, truth, nv - 6000, nv);
        fprintf(stderr,
                "at the end, of the change: model in use N' %.3f Y' %.3f, estimate N' %.3f Y' %.3f; 60 s "
                "predictions off the new truth: in use %.2f m, estimate %.2f m, old model %.2f m; Nr %.5f "
                "(truth %.5f) Yv %.5f (truth %.5f); switches %d, tests %lu\n",
                en, ey, enn, eny, pu, pe, pa, coef(&mu, "Nr"), coef(&model_b, "Nr"), coef(&mu, "Yv"),
                coef(&model_b, "Yv"), sw, n->tests);
        assert_true(pu < pred_bound * pa);
        assert_true(pe < pred_bound * pa);
        /* the yaw moment (the sway force is not resolved as well from the filter's states: the
           change 0.2 Y_v v' is small beside its other terms; printed) */
        assert_true(en < moment_bound);
        /* when the model in use first predicted within half the old model's error: at a switch */
        for (k = model_at(&cap, T_CHANGE); k < cap.nm; k++) {
            vmm_model mk;
            if (!(cap.m[k].status & VMM_LCM_MODEL_SWITCHED)) continue;
            msg_model(&mk, &cap.m[k], 0);
            if (pred_error(&mk, &sys_b, truth, nv - 6000, nv) < 0.5 * pa) break;
        }
        assert_true(k < cap.nm);
        fprintf(stderr, "predictions within half the old model's error %.0f s after the change\n",
                (double)(cap.m[k].utime - T0_US) / 1e6 - T_CHANGE);
    }
    /* the predictions: reproduced from the published coefficients of the model in use */
    check_predictions(&cap, 7);
    if (gyro > 0) assert_int_equal(n->yaw_rate, nv);
    gyro_sd = 0;
    vmm_bridge_free(b);
    cap_free(&cap);
}

/* With the defaults (samples from the kinematic smoother of the measurements): the predictions
 * within 5 % of the old model's error, the yaw moment within 10 % of the change. */
static void test_change_tracking(void **state)
{
    (void)state;
    run_change(VMM_BRIDGE_ADAPT_KINEMATIC, 0.05, 0.1, 0);
}

/* The same with a rate gyro (0.02 deg/s white noise, --sigma-r default) among the
 * measurements, its yaw rate in the EKF and in the kinematic estimator (with the bridge's
 * settings for a gyro: q_pos 3e-5, lag 50, the bias estimated): measured (double), the yaw
 * moment along the last 10 min within 0.001 of the change (without the gyro 0.013), the sway
 * force 0.044 (0.102), 60 s predictions 0.02 m off the new truth (0.04 m), 16 switches in 51
 * tests. With the estimator's defaults (q_pos 1e-3, lag 30) and its bias state: 0.002, 0.056,
 * 0.01 m; without the bias state as well: 0.002, 0.064, 0.01 m. Asserted: the predictions within
 * 1 % of the old model's error, the yaw moment within 1 % of the change. */
static void test_change_tracking_gyro(void **state)
{
    (void)state;
    run_change(VMM_BRIDGE_ADAPT_KINEMATIC, 0.01, 0.01, 0.02 * DEG);
}

/* The same with --kin-split (the split-sample noise compensation of the N equation, two more
 * smoothers on the even and the odd messages): measured (double), see the assertions. */
static void test_change_tracking_gyro_split(void **state)
{
    (void)state;
    kin_split = 1;
    run_change(VMM_BRIDGE_ADAPT_KINEMATIC, 0.01, 0.01, 0.02 * DEG);
    kin_split = 0;
}

/* From the filter's states (--adapt-source ekf, --rk4, 10 x Q): within half the old model's
 * error, the yaw moment closer than the old model's. */
static void test_change_tracking_ekf(void **state)
{
    (void)state;
    run_change(VMM_BRIDGE_ADAPT_EKF, 0.5, 1.0, 0);
}

/* The filter's states with the gyro (its yaw rate in the EKF): measured (double), the yaw moment
 * within 0.029 of the change (without the gyro 0.46: the measured r no longer leans on the
 * filter's model), 60 s predictions 0.10 m off the new truth (2.5 m); asserted: within 5 % of
 * the old model's error, the yaw moment within 10 % of the change. */
static void test_change_tracking_ekf_gyro(void **state)
{
    (void)state;
    run_change(VMM_BRIDGE_ADAPT_EKF, 0.05, 0.1, 0.02 * DEG);
}

/* The predictions on the worker thread (the default of `vmm bridge`): each published one is
 * that of the model in use when it was requested, although the filter switches meanwhile (the
 * worker gets a copy of the model with each request); published + dropped = requested. */
static void test_async_predictions(void **state)
{
    enum { N = 9000 };
    static double truth[N * VMM_NX];
    vmm_bridge_options opt;
    capture cap;
    vmm_bridge *b;
    const vmm_bridge_counts *n;
    (void)state;
    memset(&cap, 0, sizeof cap);
    rng = 777;
    simulate(truth, N, T_CHANGE);
    adapt_options(&opt, VMM_BRIDGE_ADAPT_KINEMATIC);
    opt.pred_async = 1;
    opt.pred_every = 20;
    b = new_bridge(&cap, &opt);
    feed_voyage(b, truth, N, 0);
    vmm_bridge_flush(b);
    n = vmm_bridge_counts_get(b);
    assert_int_equal(n->predictions + n->pred_dropped, N / 20);
    assert_int_equal(cap.np, n->predictions);
    assert_true(n->switches > 0);
    fprintf(stderr, "worker predictions: %lu published, %lu dropped, %lu switches\n", n->predictions,
            n->pred_dropped, n->switches);
    check_predictions(&cap, 1);
    vmm_bridge_free(b);
    cap_free(&cap);
}

/* The same voyage with the bridge's faults: outliers, NaN positions and rudders, dropouts,
 * duplicates and reordered messages. Counted as such; every published model finite, every
 * switch a passed test; the model in use at the end predicts the new truth (60 s predictions
 * within 10 % of the old model's error). Without the change the faults leave the model in use
 * at the truth: its 60 s predictions within 5 % of the change's effect, its forces within 20 %
 * (N') and 50 % (Y') of the change. */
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
    /* Under the sanitizers (VMM_TEST_SAN) the first pass only: the second feeds the same faults
       through the same bridge on a voyage without the change (the same code paths, a statistic
       of the model at the end); the plain suite runs both. */
    for (pass = 0; pass < (VMM_TEST_SAN ? 1 : 2); pass++) {
        memset(&cap, 0, sizeof cap);
        rng = 4242;
        simulate(truth, N, pass ? -1.0 : T_CHANGE);
        adapt_options(&opt, VMM_BRIDGE_ADAPT_KINEMATIC);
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
            double pa = pred_error(&model_a, &sys_b, truth, N - 6000, N),
                   pu = pred_error(&mu, &sys_b, truth, N - 6000, N);
            distance(&ey, &en, &mu, &model_b, truth, N - 6000, N);
            fprintf(stderr,
                    "faults: model in use at the end: N' %.3f, Y' %.3f of the change; 60 s predictions %.2f "
                    "m off "
                    "the new truth (old model %.2f m); switches %lu\n",
                    en, ey, pu, pa, n->switches);
            assert_true(pu < 0.1 * pa);
            assert_true(n->switches > 0);
        } else {
            /* the scale: how far the change moves the 60 s predictions */
            double pc = pred_error(&model_b, &sys_a, truth, N - 6000, N),
                   pu = pred_error(&mu, &sys_a, truth, N - 6000, N);
            distance(&ey, &en, &mu, &model_a, truth, N - 6000, N);
            fprintf(stderr,
                    "faults, no change: N' %.3f, Y' %.3f of the change from the truth; 60 s predictions %.2f "
                    "m off "
                    "it (the change: %.2f m); Nr %.5f (truth %.5f), Yv %.5f (%.5f)\n",
                    en, ey, pu, pc, coef(&mu, "Nr"), coef(&model_a, "Nr"), coef(&mu, "Yv"),
                    coef(&model_a, "Yv"));
            assert_true(pu < 0.05 * pc);
            assert_true(en < 0.2 && ey < 0.5);
        }
        vmm_bridge_free(b);
        cap_free(&cap);
    }
}

/* ---- the commands ---- */

/* The voyage's measurements as a run file (time x0 y0 psi delta thrust). */
static void write_run(const char *path, const double *truth, size_t n)
{
    FILE *f = fopen(path, "w");
    size_t k;
    assert_non_null(f);
    fprintf(f, "time,x0,y0,psi,delta,thrust\n");
    for (k = 0; k < n; k++) {
        vmm_lcm_measurement m;
        measurement(&m, truth, k);
        fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", (double)k * DT, m.x0, m.y0, m.psi, m.delta,
                m.thrust);
    }
    fclose(f);
}

/* The voyage's measurements as an LCM log whose event times are the messages' utimes (so that
 * a reader's speed=S paces them). */
static void write_log(const char *path, const double *truth, size_t n)
{
    vmm_lcmlog l;
    vmm_err err;
    size_t k, len;
    assert_int_equal(vmm_lcmlog_create(&l, path, "w", &err), 0);
    for (k = 0; k < n; k++) {
        vmm_lcm_measurement m;
        unsigned char buf[VMM_LCM_MEASUREMENT_SIZE];
        measurement(&m, truth, k);
        assert_int_equal(vmm_lcm_measurement_encode(buf, sizeof buf, &len, &m), VMM_OK);
        assert_int_equal(vmm_lcmlog_write(&l, m.utime, VMM_BRIDGE_CH_MEAS, buf, len), 0);
    }
    assert_int_equal(vmm_lcmlog_close(&l, &err), 0);
}

#define ADAPT_CMD                                                                                            \
    "%s bridge --ship data/wpcc.ship --params data/wpcc_mavmm.params --quiet --adapt --rk4 --q-u 0.03 "      \
    "--q-v 0.03 --q-r 0.019 "

static unsigned long count_after(const char *out, const char *name)
{
    const char *p = strstr(out, name);
    assert_non_null(p);
    return strtoul(p + strlen(name), NULL, 10);
}

/* A 10 min voyage (change at 100 s) replayed into a log, bridged with --adapt log to log,
 * dumped: the model CSV has the columns time, status, counters, NIS and position error means,
 * forgetting and four per term (22 MAVMM terms: 99), one row per vmm.model_t the bridge published (its summary's
 * count), the last one flagged FINAL; the parameter file written at the end parses with the
 * ship and holds exactly the last published coefficients in use (and their se). */
static void test_cli_log_to_log(void **state)
{
    enum { N = 6000 };
    static double truth[N * VMM_NX];
    static char out[16384];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char run[256], in_log[256], out_log[256], states[256], models[256], params[256];
    static const char *const first[] = {"time",       "status",        "n_updates", "n_tests",
                                        "n_switches", "window",        "nis_model", "nis_candidate",
                                        "pos_model",  "pos_candidate", "forgetting"};
    unsigned long nmodels, nsw;
    vmm_run r;
    vmm_model pm;
    vmm_err err;
    size_t k, last;
    int dof;
    (void)state;
    rng = 99;
    simulate(truth, N, 100.0);
    snprintf(run, sizeof run, "%s/run.csv", dir);
    snprintf(in_log, sizeof in_log, "%s/in.log", dir);
    snprintf(out_log, sizeof out_log, "%s/out.log", dir);
    snprintf(states, sizeof states, "%s/states.csv", dir);
    snprintf(models, sizeof models, "%s/models.csv", dir);
    snprintf(params, sizeof params, "%s/adapted.params", dir);
    write_run(run, truth, N);
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s lcm-replay %s --lcm-url 'file://%s?mode=w'", vmm, run, in_log), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  ADAPT_CMD
                                  "--pred-inline --model-every 20 --adapt-window 200 --model-out %s "
                                  "--lcm-url 'file://%s?mode=r' --out-url 'file://%s?mode=w'",
                                  vmm, params, in_log, out_log),
                     0);
    assert_non_null(strstr(out, "states 6000\n"));
    nmodels = count_after(out, "\nmodels ");
    nsw = count_after(out, "\nswitches ");
    assert_true(nmodels >= N / 20);
    assert_true(nsw >= 1);
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s lcm-dump %s --out %s --models %s", vmm, out_log, states, models),
        0);
    assert_int_equal(count_after(out, "models "), nmodels);
    assert_int_equal(count_after(out, "undecodable "), 0);
    vmm_run_init(&r);
    assert_int_equal(vmm_run_read(&r, models, &err), 0);
    assert_int_equal(r.n, nmodels);
    assert_int_equal(r.ncol, 11 + 4 * 22);
    for (k = 0; k < 11; k++) assert_int_equal(vmm_run_col(&r, first[k]), (int)k);
    assert_int_equal(vmm_run_col(&r, "Xu"), 11);
    assert_int_equal(vmm_run_col(&r, "se_Xu"), 12);
    assert_int_equal(vmm_run_col(&r, "est_Xu"), 13);
    assert_int_equal(vmm_run_col(&r, "se_est_Xu"), 14);
    assert_true(vmm_run_col(&r, "Ythrust") > 0 && vmm_run_col(&r, "Nvvdelta") == (int)r.ncol - 4);
    last = r.n - 1;
    assert_true((int)VMM_RUN_AT(&r, last, 1) & VMM_LCM_MODEL_FINAL);
    assert_close(VMM_RUN_AT(&r, last, 4), (double)nsw, 0, 0);
    assert_close(VMM_RUN_AT(&r, last, 5), 200.0, 0, 0);
    assert_close(VMM_RUN_AT(&r, last, 10), 300.0, 0, 0); /* the estimator's default forgetting */
    for (k = 1; k < r.n; k++) assert_true(VMM_RUN_AT(&r, k, 0) >= VMM_RUN_AT(&r, k - 1, 0));
    /* the parameter file: every coefficient and se equal to the last row's in use */
    assert_int_equal(vmm_params_read(&pm, &ship, params, &err), 0);
    for (dof = 0; dof < 3; dof++) {
        size_t nt = vmm_model_nterms(&pm, (vmm_dof)dof);
        for (k = 0; k < nt; k++) {
            char name[64], col[80];
            vmm_model_term_name(name, sizeof name, &pm, (vmm_dof)dof, k);
            snprintf(col, sizeof col, "se_%s", name);
            assert_true(vmm_run_col(&r, name) > 0);
            assert_close(vmm_model_coef_c(&pm, (vmm_dof)dof)[k], VMM_RUN_AT(&r, last, vmm_run_col(&r, name)),
                         FLT ? 1e-6 : 0, FLT ? 1e-9 : 0);
            assert_close(vmm_model_se_c(&pm, (vmm_dof)dof)[k], VMM_RUN_AT(&r, last, vmm_run_col(&r, col)),
                         FLT ? 1e-6 : 0, FLT ? 1e-9 : 0);
        }
    }
    /* it is not the prior any more (a switch happened); the free terms carry the estimate's se */
    assert_true(coef(&pm, "Nr") != coef(&model_a, "Nr"));
    assert_true(vmm_test_se(&pm, "Nr") > 0 && vmm_test_se(&pm, "Xuu") > 0);
    assert_close(vmm_test_se(&pm, "Xthrust"), 0.0, 0, 0); /* fixed */
    vmm_run_free(&r);
}

/* SIGUSR1 while the bridge adapts (a log read at 100 times its speed, about 2 s): the model file
 * is written at each signal, atomically: every copy taken while the signals come is a complete
 * parameter file (parses, as many lines as the final one) and no temporary is left behind.
 * On memq:// (nothing arriving) a SIGUSR1 writes the prior and the bridge carries on; SIGINT
 * ends it with exit 0 and the file written again; without --model-out SIGUSR1 says so. */
static void test_cli_sigusr1(void **state)
{
    enum { N = 2000 };
    static double truth[N * VMM_NX];
    static char out[16384];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char in_log[256], params[256], snap[300], *text;
    unsigned long nsnap, k, nlines = 0, written;
    vmm_model pm;
    vmm_err err;
    FILE *f;
    int c, rc;
    (void)state;
    rng = 5;
    simulate(truth, N, 100.0);
    snprintf(in_log, sizeof in_log, "%s/in1.log", dir);
    snprintf(params, sizeof params, "%s/usr1.params", dir);
    write_log(in_log, truth, N);
    rc = vmm_test_run(
        out, sizeof out,
        "(d=%s; " ADAPT_CMD "--adapt-window 100 --model-out %s --lcm-url 'file://%s?mode=r&speed=100' "
        "--out-url \"file://$d/out1.log?mode=w\" >$d/usr1.out 2>$d/usr1.err & pid=$!; i=0; "
        "while ! grep -qs subscribed $d/usr1.err && [ $i -lt 400 ]; do sleep 0.01; i=$((i+1)); done; "
        "n=0; while kill -0 $pid 2>/dev/null; do kill -USR1 $pid 2>/dev/null; sleep 0.04; "
        "if cp %s $d/snap.$n 2>/dev/null; then n=$((n+1)); fi; done; wait $pid; rc=$?; "
        "echo snaps $n; grep -c 'SIGUSR1: model written' $d/usr1.err; "
        "ls -a $d | grep -c '^\\.usr1\\.params\\.' ; exit $rc)",
        dir, vmm, params, in_log, params);
    fprintf(stderr, "%s", out);
    assert_int_equal(rc, 0);
    nsnap = count_after(out, "snaps ");
    written = strtoul(strchr(strstr(out, "snaps "), '\n') + 1, &text, 10);
    assert_true(nsnap >= 20);
    assert_true(written >= 20);
    assert_int_equal(strtoul(text, NULL, 10), 0); /* no temporary left */
    /* the final file (written at the end) and every copy: complete */
    f = fopen(params, "r");
    assert_non_null(f);
    while ((c = fgetc(f)) != EOF)
        if (c == '\n') nlines++;
    fclose(f);
    assert_true(nlines > 30);
    assert_int_equal(vmm_params_read(&pm, &ship, params, &err), 0);
    for (k = 0; k < nsnap; k++) {
        unsigned long nl = 0;
        int last = '\n';
        snprintf(snap, sizeof snap, "%s/snap.%lu", dir, k);
        f = fopen(snap, "r");
        assert_non_null(f);
        while ((c = fgetc(f)) != EOF) {
            if (c == '\n') nl++;
            last = c;
        }
        fclose(f);
        assert_int_equal(last, '\n');
        assert_int_equal(nl, nlines);
        if (vmm_params_read(&pm, &ship, snap, &err)) fprintf(stderr, "%s\n", err.msg);
        assert_int_equal(vmm_params_read(&pm, &ship, snap, &err), 0);
        remove(snap);
    }
    /* memq: SIGUSR1 writes the prior and the bridge goes on; SIGINT: exit 0, written again */
    remove(params);
    rc = vmm_test_run(
        out, sizeof out,
        "(d=%s; " ADAPT_CMD "--model-out %s --lcm-url memq:// >$d/usr2.out 2>&1 & pid=$!; i=0; "
        "while ! grep -qs subscribed $d/usr2.out && [ $i -lt 400 ]; do sleep 0.01; i=$((i+1)); done; "
        "kill -USR1 $pid; i=0; while ! test -f %s && [ $i -lt 400 ]; do sleep 0.01; i=$((i+1)); done; "
        "cp %s $d/usr2.params; kill -USR1 $pid; sleep 0.1; kill -INT $pid; wait $pid; rc=$?; "
        "cat $d/usr2.out; exit $rc)",
        dir, vmm, params, params, params);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "SIGUSR1: model written"));
    assert_non_null(strstr(out, "signal received"));
    assert_non_null(strstr(out, "received 0\n"));
    assert_non_null(strstr(out, "models 1\n")); /* the final one */
    assert_int_equal(vmm_params_read(&pm, &ship, params, &err), 0);
    assert_close(coef(&pm, "Nr"), coef(&model_a, "Nr"), 0, 0);
    assert_close(coef(&pm, "Yvvdelta"), coef(&model_a, "Yvvdelta"), FLT ? 1e-6 : 1e-15, 0);
    snprintf(snap, sizeof snap, "%s/usr2.params", dir);
    assert_int_equal(vmm_params_read(&pm, &ship, snap, &err), 0);
    assert_close(coef(&pm, "Xuu"), coef(&model_a, "Xuu"), 0, 0);
    /* without --model-out */
    rc = vmm_test_run(
        out, sizeof out,
        "(d=%s; " ADAPT_CMD "--lcm-url memq:// >$d/usr3.out 2>&1 & pid=$!; i=0; "
        "while ! grep -qs subscribed $d/usr3.out && [ $i -lt 400 ]; do sleep 0.01; i=$((i+1)); done; "
        "kill -USR1 $pid; sleep 0.2; kill -TERM $pid; wait $pid; rc=$?; cat $d/usr3.out; exit $rc)",
        dir, vmm);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "no --model-out given"));
}

/* Bad options and priors are refused, naming the option or file (usage: 2, input: 1). */
static void test_cli_options(void **state)
{
    static char out[8192];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char lv[256], txt[512];
    static const char *const bad[][2] = {
        {"--adapt-window 5", "--adapt-window"},     {"--forgetting 0", "--forgetting"},
        {"--adapt-margin -1", "--adapt-margin"},    {"--nis-clip 0", "--nis-clip"},
        {"--outlier-ratio 0.5", "--outlier-ratio"}, {"--outlier-hold -1", "--outlier-hold"},
        {"--model-every 0", "--model-every"},       {"--adapt-horizon -1", "--adapt-horizon"},
        {"--adapt-source x", "--adapt-source"},     {"--adapt-block 1", "--adapt-block"}};
    size_t i;
    (void)state;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(vmm_test_run(out, sizeof out, ADAPT_CMD "%s --lcm-url memq://", vmm, bad[i][0]), 2);
        assert_non_null(strstr(out, bad[i][1]));
    }
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s bridge --ship data/wpcc.ship --params data/wpcc_mavmm.params "
                                  "--model-out x.params --lcm-url memq://",
                                  vmm),
                     2);
    assert_non_null(strstr(out, "--model-out needs --adapt"));
    assert_int_equal(
        vmm_test_run(out, sizeof out, ADAPT_CMD "--prior %s/none.params --lcm-url memq://", vmm, dir), 1);
    assert_non_null(strstr(out, "none.params"));
    /* a prior of another kind (other terms) */
    snprintf(lv, sizeof lv, "%s/lvmm.params", dir);
    snprintf(txt, sizeof txt, "model lvmm\nXu -0.02\nYv -0.02\nYr 0.005\nNv -0.006\nNr -0.003\n");
    assert_int_equal(vmm_test_write(lv, txt), 0);
    assert_int_equal(vmm_test_run(out, sizeof out, ADAPT_CMD "--prior %s --lcm-url memq://", vmm, lv), 1);
    assert_non_null(strstr(out, "--prior"));
    assert_non_null(strstr(out, "other terms"));
}

static uint64_t digest(const char *path)
{
    uint64_t h;
    vmm_err err;
    if (vmm_file_fnv1a64(&h, path, &err)) fail_msg("%s", err.msg);
    return h;
}

/* --model-out and the --out-url log never overwrite an input (the input log, --params, --prior,
 * by another name of the same file) nor each other: exit 2, every file unchanged (digests), the
 * log not created. */
static void test_cli_outputs_not_inputs(void **state)
{
    enum { N = 50 };
    static double truth[N * VMM_NX];
    static char out[8192];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    const char *base;
    char in_log[256], out_log[256], params[256], cmd[2048];
    uint64_t h_log, h_params;
    size_t i;
    (void)state;
    rng = 7;
    simulate(truth, N, -1.0);
    snprintf(in_log, sizeof in_log, "%s/in.log", dir);
    snprintf(out_log, sizeof out_log, "%s/out.log", dir);
    snprintf(params, sizeof params, "%s/p.params", dir);
    write_log(in_log, truth, N);
    assert_int_equal(vmm_test_run(out, sizeof out, "cp data/wpcc_mavmm.params %s", params), 0);
    h_log = digest(in_log);
    h_params = digest(params);
    base = strrchr(dir, '/') + 1;
    {
        /* %1$s vmm, the directory, its base name */
        const char *const cases[][2] = {
            {"--model-out D/./in.log --lcm-url file://D/in.log --out-url file://D/out.log?mode=w",
             "also an input"},
            {"--model-out D/out.log --lcm-url file://D/in.log --out-url file://D/./out.log?mode=w",
             "same file as the --out-url log"},
            {"--params D/p.params --model-out D/../B/p.params --lcm-url memq://", "also an input"},
            {"--prior D/p.params --model-out D/./p.params --lcm-url memq://", "also an input"},
            {"--lcm-url file://D/in.log --out-url file://D//in.log?mode=w", "also an input"},
            {"--params D/p.params --lcm-url file://D/in.log --out-url file://D/./p.params?mode=a",
             "also an input"}};
        for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
            const char *p;
            size_t n = (size_t)snprintf(cmd, sizeof cmd, ADAPT_CMD, vmm);
            for (p = cases[i][0]; *p && n + 300 < sizeof cmd; p++) {
                if (*p == 'D' && p[1] == '/') {
                    n += (size_t)snprintf(cmd + n, sizeof cmd - n, "%s", dir);
                } else if (*p == 'B' && p[1] == '/') {
                    n += (size_t)snprintf(cmd + n, sizeof cmd - n, "%s", base);
                } else {
                    cmd[n++] = *p;
                }
            }
            cmd[n] = '\0';
            if (vmm_test_run(out, sizeof out, "%s", cmd) != 2) fail_msg("not exit 2: %s\n%s", cmd, out);
            if (!strstr(out, cases[i][1])) fail_msg("no '%s': %s\n%s", cases[i][1], cmd, out);
            assert_true(digest(in_log) == h_log);
            assert_true(digest(params) == h_params);
            assert_int_equal(access(out_log, F_OK), -1);
        }
    }
    /* an existing out log named twice: refused as well, and unchanged */
    assert_int_equal(vmm_test_write(out_log, "keep\n"), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  ADAPT_CMD "--model-out %s/./out.log --lcm-url 'file://%s?mode=r' "
                                            "--out-url 'file://%s?mode=w'",
                                  vmm, dir, in_log, out_log),
                     2);
    assert_non_null(strstr(out, "same file as the --out-url log"));
    assert_true(digest(out_log) == vmm_fnv1a64(VMM_FNV1A64_INIT, "keep\n", 5));
}

/* --model-out is checked at the start, not at the end of the voyage: a missing directory or a
 * directory is exit 1 naming it at once; every option of the adaptation without --adapt is exit 2
 * naming it; a model the adaptation cannot start from names the equation and why, exit 1, and
 * leaves no output log behind. */
static void test_cli_adapt_checks(void **state)
{
    enum { N = 50 };
    static double truth[N * VMM_NX];
    static char out[8192];
    static const char *const only[][2] = {
        {"--forgetting 100", "--forgetting"},      {"--prior data/wpcc_mavmm.params", "--prior"},
        {"--model-channel M", "--model-channel"},  {"--model-every 5", "--model-every"},
        {"--adapt-window=100", "--adapt-window"},  {"--adapt-margin 0.1", "--adapt-margin"},
        {"--adapt-source ekf", "--adapt-source"},  {"--adapt-block 11", "--adapt-block"},
        {"--adapt-horizon 10", "--adapt-horizon"}, {"--nis-clip 50", "--nis-clip"},
        {"--outlier-ratio 10", "--outlier-ratio"}, {"--outlier-hold 5", "--outlier-hold"},
        {"--model-out x.params", "--model-out"},   {"--kin-q-pos 1e-4", "--kin-q-pos"},
        {"--kin-q-psi 1e-4", "--kin-q-psi"},       {"--kin-lag 10", "--kin-lag"},
        {"--kin-q-bias 0", "--kin-q-bias"},        {"--kin-split", "--kin-split"}};
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char in_log[256], out_log[256], bad[256], txt[512], needle[64];
    size_t i;
    (void)state;
    assert_int_equal(
        vmm_test_run(out, sizeof out, ADAPT_CMD "--model-out /nonexistent/x.params --lcm-url memq://", vmm),
        1);
    assert_non_null(strstr(out, "--model-out /nonexistent/x.params: cannot create"));
    assert_int_equal(vmm_test_run(out, sizeof out, ADAPT_CMD "--model-out %s --lcm-url memq://", vmm, dir),
                     1);
    assert_non_null(strstr(out, "is a directory"));
    for (i = 0; i < sizeof only / sizeof only[0]; i++) {
        assert_int_equal(vmm_test_run(out, sizeof out,
                                      "%s bridge --ship data/wpcc.ship --params data/wpcc_mavmm.params %s "
                                      "--lcm-url memq://",
                                      vmm, only[i][0]),
                         2);
        snprintf(needle, sizeof needle, "%s needs --adapt", only[i][1]);
        if (!strstr(out, needle)) fail_msg("%s: no '%s':\n%s", only[i][0], needle, out);
    }
    rng = 8;
    simulate(truth, N, -1.0);
    snprintf(in_log, sizeof in_log, "%s/in.log", dir);
    snprintf(out_log, sizeof out_log, "%s/out.log", dir);
    write_log(in_log, truth, N);
    /* Y and N all zero, no standard errors: no prior spread in Y */
    snprintf(bad, sizeof bad, "%s/zero.params", dir);
    snprintf(txt, sizeof txt, "model mavmm\nXu -0.02\nXuu 0.02\n");
    assert_int_equal(vmm_test_write(bad, txt), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s bridge --ship data/wpcc.ship --params %s --quiet --adapt "
                                  "--lcm-url 'file://%s?mode=r' --out-url 'file://%s?mode=w'",
                                  vmm, bad, in_log, out_log),
                     1);
    assert_non_null(strstr(out, "zero.params: the free terms of the Y equation are all 0"));
    assert_null(strstr(out, "invalid argument"));
    assert_int_equal(access(out_log, F_OK), -1);
    /* a custom model without X terms */
    snprintf(bad, sizeof bad, "%s/nox.params", dir);
    snprintf(txt, sizeof txt, "model custom\nterms Yv Yr Nv Nr\nYv -0.02\nYr 0.005\nNv -0.006\nNr -0.003\n");
    assert_int_equal(vmm_test_write(bad, txt), 0);
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s bridge --ship data/wpcc.ship --params %s --quiet --adapt "
                                  "--lcm-url 'file://%s?mode=r' --out-url 'file://%s?mode=w'",
                                  vmm, bad, in_log, out_log),
                     1);
    assert_non_null(strstr(out, "nox.params: the X equation has no free term"));
    assert_int_equal(access(out_log, F_OK), -1);
    /* the same model without --adapt runs (the check is the adaptation's) */
    assert_int_equal(vmm_test_run(out, sizeof out,
                                  "%s bridge --ship data/wpcc.ship --params %s --quiet "
                                  "--lcm-url 'file://%s?mode=r' --out-url 'file://%s?mode=w'",
                                  vmm, bad, in_log, out_log),
                     0);
    assert_int_equal(access(out_log, F_OK), 0);
}

/* The bridged log's model CSV (vmm bridge --adapt with the options opts, then lcm-dump --models)
 * into *r. */
static void kin_models(vmm_run *r, const char *in_log, const char *opts, const char *tag)
{
    static char out[16384];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char out_log[256], states[256], models[256];
    vmm_err err;
    snprintf(out_log, sizeof out_log, "%s/out_%s.log", dir, tag);
    snprintf(states, sizeof states, "%s/states_%s.csv", dir, tag);
    snprintf(models, sizeof models, "%s/models_%s.csv", dir, tag);
    if (vmm_test_run(out, sizeof out,
                     ADAPT_CMD
                     "--pred-every 0 --model-every 49 --adapt-block 11 %s --lcm-url 'file://%s?mode=r' "
                     "--out-url 'file://%s?mode=w'",
                     vmm, opts, in_log, out_log) != 0)
        fail_msg("vmm bridge %s:\n%s", opts, out);
    assert_int_equal(
        vmm_test_run(out, sizeof out, "%s lcm-dump %s --out %s --models %s", vmm, out_log, states, models),
        0);
    vmm_run_init(r);
    if (vmm_run_read(r, models, &err)) fail_msg("%s", err.msg);
    assert_true(r->n > 2);
}

/* The last row's value of a column. */
static double last_of(const vmm_run *r, const char *col)
{
    const int c = vmm_run_col(r, col);
    assert_true(c >= 0);
    return VMM_RUN_AT(r, r->n - 1, (size_t)c);
}

/* The kinematic smoother's options reach it: the smoothing lag delays the samples (n_updates at
 * the end: one 11-state block less per 10 samples of lag, exactly), q_pos changes the estimate;
 * on a log with a gyro the defaults are q_pos 3e-5 and lag 50 (the same CSV as those given) and
 * --kin-q-bias 0 (no bias state) changes the estimate; --kin-split runs on the log and moves N's
 * estimate, with lag 50 and with lag 0; each needs --adapt (test_cli_adapt_checks), bad values
 * are bad usage naming the option. */
static void test_cli_kin_options(void **state)
{
    enum { N = 1000 };
    static double truth[N * VMM_NX];
    static char out[8192];
    static const char *const bad[][2] = {
        {"--kin-q-pos 0", "--kin-q-pos"},    {"--kin-q-pos -1e-5", "--kin-q-pos"},
        {"--kin-q-pos inf", "--kin-q-pos"},  {"--kin-q-psi 0", "--kin-q-psi"},
        {"--kin-lag 51", "--kin-lag"},       {"--kin-lag -1", "--kin-lag"},
        {"--kin-lag x", "--kin-lag"},        {"--kin-q-bias -1e-12", "--kin-q-bias"},
        {"--kin-q-bias nan", "--kin-q-bias"}};
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char in_log[256], gyro_log[256];
    vmm_run r0, r50, rq, g, g1, g0, gs, gs0, g00;
    size_t i, k;
    (void)state;
    rng = 31;
    simulate(truth, N, -1.0);
    snprintf(in_log, sizeof in_log, "%s/in.log", dir);
    snprintf(gyro_log, sizeof gyro_log, "%s/gyro.log", dir);
    write_log(in_log, truth, N);
    rng = 31;
    rng_gyro = 777;
    gyro_sd = 0.02 * DEG;
    write_log(gyro_log, truth, N);
    gyro_sd = 0;
    /* no gyro: lag 0 against 50 (the default 30 in between), q_pos */
    kin_models(&r0, in_log, "--kin-lag 0", "lag0");
    kin_models(&r50, in_log, "--kin-lag=50", "lag50");
    kin_models(&rq, in_log, "--kin-q-pos 1e-5 --kin-q-psi 2e-5", "qpos");
    fprintf(stderr, "n_updates at the end: lag 0 %.0f, lag 50 %.0f; est_Yv (lag 50) %.6g, q_pos 1e-5 %.6g\n",
            last_of(&r0, "n_updates"), last_of(&r50, "n_updates"), last_of(&r50, "est_Yv"),
            last_of(&rq, "est_Yv"));
    assert_close(last_of(&r0, "n_updates") - last_of(&r50, "n_updates"), 5.0, 0, 0);
    assert_true(last_of(&rq, "est_Yv") != last_of(&r0, "est_Yv") &&
                last_of(&rq, "est_Yv") != last_of(&r50, "est_Yv"));
    /* with the gyro: the defaults are the gyro's settings; the bias state matters */
    kin_models(&g, gyro_log, "", "g");
    kin_models(&g1, gyro_log, "--kin-q-pos 3e-5 --kin-lag 50 --kin-q-bias 1e-11", "g1");
    kin_models(&g0, gyro_log, "--kin-q-bias 0", "g0");
    assert_int_equal(g.n, g1.n);
    assert_int_equal(g.ncol, g1.ncol);
    for (k = 0; k < g.n * g.ncol; k++)
        assert_true(g.data[k] == g1.data[k] || (isnan(g.data[k]) && isnan(g1.data[k])));
    assert_true(last_of(&g0, "est_Nr") != last_of(&g, "est_Nr"));
    assert_true(last_of(&g, "n_updates") < last_of(&r0, "n_updates")); /* lag 50 */
    /* --kin-split on the gyro log: the same updates, N's estimate moved by the compensation; so
       too with lag 0 (the halves then still take alternate messages) */
    kin_models(&gs, gyro_log, "--kin-split", "gs");
    kin_models(&gs0, gyro_log, "--kin-split --kin-lag 0", "gs0");
    kin_models(&g00, gyro_log, "--kin-lag 0", "g00");
    fprintf(stderr, "est_Nr at the end: lag 50 %.9g, split %.9g; lag 0 %.9g, split %.9g\n",
            last_of(&g, "est_Nr"), last_of(&gs, "est_Nr"), last_of(&g00, "est_Nr"), last_of(&gs0, "est_Nr"));
    assert_true(last_of(&gs, "n_updates") == last_of(&g, "n_updates"));
    assert_true(last_of(&gs, "est_Nr") != last_of(&g, "est_Nr"));
    assert_true(last_of(&gs0, "n_updates") == last_of(&g00, "n_updates"));
    assert_true(last_of(&gs0, "est_Nr") != last_of(&g00, "est_Nr"));
    vmm_run_free(&gs);
    vmm_run_free(&gs0);
    vmm_run_free(&g00);
    vmm_run_free(&r0);
    vmm_run_free(&r50);
    vmm_run_free(&rq);
    vmm_run_free(&g);
    vmm_run_free(&g1);
    vmm_run_free(&g0);
    /* bad values: exit 2, the option named, before anything is opened */
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(vmm_test_run(out, sizeof out, ADAPT_CMD "%s --lcm-url 'file://%s?mode=r'", vmm,
                                      bad[i][0], in_log),
                         2);
        if (!strstr(out, bad[i][1])) fail_msg("%s: no '%s':\n%s", bad[i][0], bad[i][1], out);
    }
}

/* lcm-dump --models: a model message with an impossible exponent, and one with other terms than
 * the first, are counted undecodable; the others are rows. */
static void test_lcm_dump_models(void **state)
{
    static char out[8192];
    const char *dir = vmm_test_tmpdir(), *vmm = vmm_test_prog();
    char logp[256], csv[256];
    static vmm_lcm_model m;
    static unsigned char buf[VMM_LCM_MODEL_SIZE];
    vmm_lcmlog l;
    vmm_err err;
    vmm_run r;
    size_t len;
    int i;
    (void)state;
    snprintf(logp, sizeof logp, "%s/models.log", dir);
    snprintf(csv, sizeof csv, "%s/m.csv", dir);
    memset(&m, 0, sizeof m);
    m.kind = VMM_MAVMM;
    m.nX = 2;
    m.nYN = 1;
    m.eX[0] = 1;     /* Xu */
    m.eX[5 + 2] = 2; /* Xrr */
    m.eYN[1] = 1;    /* v */
    m.flagX[1] = VMM_LCM_FLAG_FIXED;
    m.flagY[0] = VMM_LCM_FLAG_ABSENT; /* Nv only */
    assert_int_equal(vmm_lcmlog_create(&l, logp, "w", &err), 0);
    for (i = 0; i < 5; i++) {
        vmm_lcm_model e = m;
        e.utime = 1000000 * (i + 1);
        e.X[0] = 0.1 * i;
        e.se_estN[0] = 0.01 * i;
        if (i == 2) e.eX[0] = 7; /* not a monomial of the catalogue's powers */
        if (i == 3) e.nX = 1;    /* other terms */
        assert_int_equal(vmm_lcm_model_encode(buf, sizeof buf, &len, &e), VMM_OK);
        assert_int_equal(vmm_lcmlog_emit(&l, VMM_BRIDGE_CH_MODEL, buf, len), 0);
    }
    assert_int_equal(vmm_lcmlog_close(&l, &err), 0);
    assert_int_equal(vmm_test_run(out, sizeof out, "%s lcm-dump %s --out - --models %s", vmm, logp, csv), 0);
    assert_int_equal(count_after(out, "models "), 3);
    assert_int_equal(count_after(out, "undecodable "), 2);
    vmm_run_init(&r);
    assert_int_equal(vmm_run_read(&r, csv, &err), 0);
    assert_int_equal(r.n, 3);
    assert_int_equal(r.ncol, 11 + 4 * 3);
    assert_int_equal(vmm_run_col(&r, "Xu"), 11);
    assert_int_equal(vmm_run_col(&r, "se_est_Xrr"), 18);
    assert_int_equal(vmm_run_col(&r, "Nv"), 19);
    assert_int_equal(vmm_run_col(&r, "Yv"), -1);
    assert_close(VMM_RUN_AT(&r, 2, 0), 5.0, 0, 0);
    assert_close(VMM_RUN_AT(&r, 2, 11), 0.4, 1e-15, 0);
    assert_close(VMM_RUN_AT(&r, 2, 22), 0.04, 1e-15, 0);
    vmm_run_free(&r);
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
        cmocka_unit_test(test_change_tracking_ekf),
        cmocka_unit_test(test_change_tracking_gyro),
        cmocka_unit_test(test_change_tracking_gyro_split),
        cmocka_unit_test(test_change_tracking_ekf_gyro),
        cmocka_unit_test(test_cli_kin_options),
        cmocka_unit_test(test_faults),
        cmocka_unit_test(test_async_predictions),
        cmocka_unit_test(test_cli_log_to_log),
        cmocka_unit_test(test_cli_sigusr1),
        cmocka_unit_test(test_cli_options),
        cmocka_unit_test(test_lcm_dump_models),
        cmocka_unit_test(test_cli_outputs_not_inputs),
        cmocka_unit_test(test_cli_adapt_checks),
    };
    return cmocka_run_group_tests_name("bridge_adapt", tests, setup, NULL);
}
