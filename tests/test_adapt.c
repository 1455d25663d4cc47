/* tests/test_adapt.c -- online adaptation (vmm/adapt.h) against the truth model that makes the
 * data: a simulated wPCC voyage (data/wpcc.ship, data/wpcc_mavmm.params), zigzags, turns and
 * heading-hold legs at 10 Hz, position and heading noise as the demo's (sigma 0.0167 m,
 * 0.167 deg), the core's EKF (method covariances, chi-square gate) on the prior model, its
 * filtered states pushed into the adaptation's fixed-lag window. The truth is integrated by the
 * core's RK4 (4 substeps per sample), independent of the EKF and of the adaptation.
 *   - the RLS step against a hand-computed one (one sample, two features' worth of algebra),
 *   - transactional errors, option checks, the trust band, the covariance reset,
 *   - change tracking: N_r and Y_v +20 % at t = 600 s, from idealised states (the truth with
 *     small white noise) and from the measurements (vmm_kinfilt_adapt_push, no model in the
 *     state estimation),
 *   - no drift: 1 h without a change against the batch regression of the same samples, from
 *     the EKF's states and from the measurements,
 *   - faults: outliers, dropouts and NaN elements in the measurements, NaN and outlier samples
 *     handed to the adaptation directly; the same measurement faults through the kinematic
 *     estimator,
 *   - the kinematic estimator against an exact (quadratic) trajectory, its restarts and gate. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/adapt.h"
#include "vmm/ekf.h"
#include "vmm/invdyn.h"
#include "vmm/kinfilt.h"
#include "vmm/kinsplit.h"
#include "vmm/rk4.h"
#include "vmm/host/manoeuvre.h"
#include "ekf_testmodels.h"
#include "wpcc_truth.h"

static int verbose(void)
{
    const char *v = getenv("VMM_TEST_VERBOSE");
    return v && *v && *v != '0';
}

/* ---- the voyage ---- */

typedef struct voy_opts {
    double h;          /* sample interval [s] */
    double duration;   /* [s] */
    double t_change;   /* the truth changes here (< 0: never) */
    double change;     /* factor on N_r and Y_v */
    double t_straight; /* heading hold from here on (< 0: never) */
    double outlier_p;  /* probability of a position/heading outlier in a sample */
    double outlier_m;  /* its size [m] (and the same number of degrees on psi) */
    double drop_p;     /* probability of a missing sample */
    double nan_p;      /* probability of a NaN element */
    unsigned long long seed;
    int batch;      /* also the batch regression of the same samples */
    double refresh; /* the EKF's model is the adapted one, refreshed every `refresh` s (0: the prior) */
    double q_scale; /* the EKF's process noise times this */
    int smooth_src; /* push the truth with white noise sig_uv, sig_r instead of the EKF's states */
    double sig_uv, sig_r;
    double st_spike_p, st_spike; /* probability of a v spike [m/s] in a pushed state */
    double st_nan_p;             /* probability of a NaN r in a pushed state */
    int kin_src; /* the measurements through the kinematic estimator (vmm/kinfilt.h) instead of the EKF's states */
    int kin_split; /* with kin_src: the split-sample noise compensation (vmm/kinsplit.h) */
    vmm_kinfilt_opts kopts;
    double gyro_sd;     /* a yaw-rate gyro among the measurements: white noise [rad/s] (<= 0: no gyro) */
    double gyro_bias;   /* its bias [rad/s] */
    double gyro_bias_t; /* from here on [s] (< 0: never) the bias is gyro_bias2 */
    double gyro_bias2;  /* [rad/s] */
    double gyro_nan_p;  /* probability of a NaN gyro sample */
    double gyro_out;    /* a gyro outlier [rad/s], with probability outlier_p */
} voy_opts;

#define HIST_MAX 4000 /* one entry per second */

typedef struct voy_out {
    vmm_adapt ad;
    vmm_invdyn_reg reg;
    size_t nh;
    double Nr[HIST_MAX], Yv[HIST_MAX], Nur[HIST_MAX];
    double Bg[HIST_MAX], Bsd[HIST_MAX]; /* the estimator's gyro bias, its sd [rad/s] (NaN: none) */
    unsigned long ekf_rejected, pushed;
    vmm_kinfilt kf;
    vmm_kinsplit ks;
} voy_out;

static void voy_default(voy_opts *o)
{
    o->h = 0.1;
    o->duration = 600;
    o->t_change = -1;
    o->change = 1.2;
    o->t_straight = -1;
    o->outlier_p = 0;
    o->outlier_m = 0;
    o->drop_p = 0;
    o->nan_p = 0;
    o->seed = 20261217;
    o->batch = 0;
    o->refresh = 10;
    o->q_scale = 1;
    o->smooth_src = 0;
    o->sig_uv = 0.001;
    o->sig_r = 0.00025;
    o->st_spike_p = 0;
    o->st_spike = 0;
    o->st_nan_p = 0;
    o->kin_src = 0;
    o->kin_split = 0;
    assert_int_equal(vmm_kinfilt_default_opts(&o->kopts), VMM_OK);
    o->gyro_sd = 0;
    o->gyro_bias = 0;
    o->gyro_bias_t = -1;
    o->gyro_bias2 = 0;
    o->gyro_nan_p = 0;
    o->gyro_out = 0;
}

/* The measurement-driven chain's settings: the kinematic estimator's defaults (3 s lag) and
 * 5 s integration blocks (its yaw-rate error, about 0.7 mrad/s RMS, is correlated over about a
 * second: longer blocks average it down; measured: 1 s blocks leave N_r + N_ur 60 % short of a
 * change, 5 s blocks 15-25 %, 10 s blocks no better). */
static void meas_driven(voy_opts *o, vmm_adapt_opts *ao)
{
    assert_int_equal(vmm_adapt_default_opts(ao), VMM_OK);
    ao->block = 51;
    o->kin_src = 1;
    assert_int_equal(vmm_kinfilt_default_opts(&o->kopts), VMM_OK);
}

/* The same with a yaw-rate gyro (white noise 0.02 deg/s at 10 Hz, the estimator's sigma_r the
 * same; its bias estimated, the estimator's default q_bias), the quiet-sample test on (info_min
 * 1), and the estimator's positions smoothed more (q_pos 3e-5 m^2/s^5, lag 50): with r measured
 * the yaw-damping sum is limited by the errors of u, v from the positions, not by the heading
 * (docs/adaptation.md: on the change voyage, without the bias state, N_r + N_ur 5.57 % off on the
 * straight leg with the defaults, 4.54 % so; Y_v 2.28 %, 1.77 %). */
static void gyro_driven(voy_opts *o, vmm_adapt_opts *ao)
{
    meas_driven(o, ao);
    o->gyro_sd = 0.02 * VMM_DEG_D;
    ao->info_min = 1;
    o->kopts.q_pos = 3e-5;
    o->kopts.lag = 50;
}

/* The gyro chain with the split-sample noise compensation of the N equation (vmm/kinsplit.h) and
 * the prior's spread 0.5 (the wPCC prior has no standard errors; after a detected change the
 * estimator re-opens at P0 around the old model, whose information otherwise holds the weakly
 * excited directions back; measured over twelve seeds, docs/adaptation.md). */
static void gyro_split_driven(voy_opts *o, vmm_adapt_opts *ao)
{
    gyro_driven(o, ao);
    o->kin_split = 1;
    ao->prior_rel = 0.5;
}

/* The manoeuvre schedule: a 440 s cycle of zigzags, turns and heading-hold legs. */
enum { SEG_ZIGZAG, SEG_TURN, SEG_HOLD };
typedef struct seg {
    int kind;
    double dur, rudder_deg, trigger_deg;
} seg;
static const seg schedule[] = {
    {SEG_ZIGZAG, 100, 20, 20}, {SEG_HOLD, 20, 0, 0}, {SEG_TURN, 70, 35, 0},  {SEG_HOLD, 30, 0, 0},
    {SEG_ZIGZAG, 100, 10, 10}, {SEG_HOLD, 20, 0, 0}, {SEG_TURN, 70, -35, 0}, {SEG_HOLD, 30, 0, 0},
};
#define NSEG (sizeof schedule / sizeof schedule[0])

typedef struct pilot {
    size_t seg;
    double seg_start, psi_base, target;
} pilot;

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* The rudder order at time t for the truth state x (delta > 0 turns to port, psi decreasing). */
static double pilot_order(pilot *p, double t, const vmm_real *x, const voy_opts *o)
{
    const double deg = VMM_DEG_D;
    const seg *s;
    int straight = o->t_straight >= 0 && t >= o->t_straight;
    if (!straight && t - p->seg_start >= schedule[p->seg].dur) {
        p->seg = (p->seg + 1) % NSEG;
        p->seg_start = t;
        p->psi_base = (double)x[VMM_PSI];
        p->target = 0;
    }
    if (straight && p->seg != NSEG) {
        p->seg = NSEG; /* hold from here on */
        p->psi_base = (double)x[VMM_PSI];
    }
    if (p->seg == NSEG || schedule[p->seg].kind == SEG_HOLD)
        return clampd(1.5 * ((double)x[VMM_PSI] - p->psi_base) + 4.0 * (double)x[VMM_R], -15 * deg, 15 * deg);
    s = &schedule[p->seg];
    if (s->kind == SEG_TURN) return s->rudder_deg * deg;
    {
        const double a = s->rudder_deg * deg, b = s->trigger_deg * deg,
                     dpsi = (double)x[VMM_PSI] - p->psi_base;
        if (p->target == 0) p->target = a;
        if (p->target > 0 && dpsi <= -b) p->target = -a;
        if (p->target < 0 && dpsi >= b) p->target = a;
        return p->target;
    }
}

static void system_of(vmm_system *sys, const vmm_model *m)
{
    assert_int_equal(vmm_system_init(sys, &ship, m, VMM_THRUST_GIVEN), VMM_OK);
}

/* The truth after the change: N_r and Y_v times `change`. */
static void changed_truth(vmm_model *m, double change)
{
    vmm_dof d;
    size_t k;
    *m = truth;
    assert_int_equal(vmm_model_find_term(m, "Nr", &d, &k), VMM_OK);
    m->N[k] *= (vmm_real)change;
    assert_int_equal(vmm_model_find_term(m, "Yv", &d, &k), VMM_OK);
    m->Y[k] *= (vmm_real)change;
}

static double coef(const vmm_model *m, const char *name)
{
    return vmm_test_coef(m, name);
}

/* Sails the voyage; the EKF filters with the prior model; its accepted states are pushed. */
static void voyage(voy_out *out, const vmm_model *prior, const vmm_adapt_opts *aopts, const voy_opts *o)
{
    vmm_system sys_a, sys_b, sys_f;
    vmm_model tb;
    vmm_ekf ekf;
    vmm_controls c_prev = {0, 0, 0};
    int rejected_run = 0;
    unsigned long nch = 0;
    vmm_real x[VMM_NX] = {0, 0, 0, 0, 0, 0}, Q[9], R[9], P0[36], x0[VMM_NX];
    trng g = {o->seed * 2654435761ULL + 88172645463325252ULL, 0, 0};
    trng gg = {o->seed * 2862933555777941757ULL + 3037000493ULL, 0, 0}; /* the gyro's: the other
                                                                            draws stay as without it */
    pilot pl = {0, 0, 0, 0};
    double delta = 0, thrust = 0, t = 0;
    const double rate = (double)ship.rudder_rate * VMM_DEG_D;
    const double sp = 0.0167, spsi = 0.167 * VMM_DEG_D;
    const size_t n = (size_t)(o->duration / o->h + 0.5);
    size_t k;
    vmm_err err = VMM_ERR_INIT;
    int i;

    system_of(&sys_a, &truth);
    changed_truth(&tb, o->change);
    system_of(&sys_b, &tb);
    system_of(&sys_f, prior);
    if (vmm_approach_solve(&thrust, &sys_a, (double)ship.speed, &err)) fail_msg("%s", err.msg);
    assert_int_equal(vmm_adapt_init(&out->ad, &sys_f, aopts), VMM_OK);
    if (o->batch) assert_int_equal(vmm_invdyn_reg_init(&out->reg, &sys_f), VMM_OK);
    assert_int_equal(vmm_kinfilt_init(&out->kf, &o->kopts), VMM_OK);
    assert_int_equal(vmm_kinsplit_init(&out->ks, &o->kopts), VMM_OK);
    out->nh = 0;
    out->ekf_rejected = out->pushed = 0;
    x[VMM_U] = ship.speed;
    assert_int_equal(vmm_ekf_method_covariances(Q, R, P0, 0.003, 0.003, 0.0019, 0.05, 0.5, (vmm_real)o->h),
                     VMM_OK);
    for (i = 0; i < 9; i++) Q[i] *= (vmm_real)o->q_scale;
    for (i = 0; i < VMM_NX; i++) x0[i] = x[i];
    assert_int_equal(vmm_ekf_init(&ekf, x0, P0, Q, R), VMM_OK);
    ekf.gate = 16.27;
    ekf.prop = VMM_EKF_RK4; /* Euler's discretisation error biases the samples by several % at 10 Hz */
    for (k = 0; k < n; k++, t = (double)k * o->h) {
        const vmm_system *truth_sys = (o->t_change >= 0 && t >= o->t_change) ? &sys_b : &sys_a;
        vmm_controls c;
        vmm_real z[VMM_KINFILT_NZ];
        unsigned mask = VMM_EKF_MEAS_ALL;
        double order;
        vmm_status st;
        c.delta = (vmm_real)delta;
        c.thrust = (vmm_real)thrust;
        c.rev = 0;
        /* the measurement of sample k (the truth at t), with its faults */
        z[0] = x[VMM_X0] + (vmm_real)(sp * trng_normal(&g));
        z[1] = x[VMM_Y0] + (vmm_real)(sp * trng_normal(&g));
        z[2] = x[VMM_PSI] + (vmm_real)(spsi * trng_normal(&g));
        if (o->outlier_p > 0 && trng_uniform(&g) < o->outlier_p) {
            z[0] += (vmm_real)o->outlier_m;
            z[2] += (vmm_real)(o->outlier_m * VMM_DEG_D);
        }
        if (o->drop_p > 0 && trng_uniform(&g) < o->drop_p) {
            mask = 0;
            z[0] = z[1] = z[2] = NAN;
        }
        if (o->nan_p > 0)
            for (i = 0; i < 3; i++)
                if (trng_uniform(&g) < o->nan_p) {
                    z[i] = NAN;
                    mask &= ~(1u << i);
                }
        z[VMM_KINFILT_Z_R] = (vmm_real)NAN;
        if (o->gyro_sd > 0) {
            const double bias = o->gyro_bias_t >= 0 && t >= o->gyro_bias_t ? o->gyro_bias2 : o->gyro_bias;
            z[VMM_KINFILT_Z_R] = x[VMM_R] + (vmm_real)(bias + o->gyro_sd * trng_normal(&gg));
            if (o->gyro_out > 0 && trng_uniform(&gg) < o->outlier_p)
                z[VMM_KINFILT_Z_R] += (vmm_real)o->gyro_out;
            if (o->gyro_nan_p > 0 && trng_uniform(&gg) < o->gyro_nan_p) z[VMM_KINFILT_Z_R] = (vmm_real)NAN;
        }
        if (o->kin_src) {
            /* the measurements (faults and all) through the kinematic estimator */
            st = o->kin_split ? vmm_kinsplit_adapt_push(&out->ad, &out->kf, &out->ks, (vmm_real)t, z, &c)
                              : vmm_kinfilt_adapt_push(&out->ad, &out->kf, (vmm_real)t, z, &c);
            assert_true(st == VMM_OK || st == VMM_EREJECTED || st == VMM_ESPEED);
            if (out->kf.ready) out->pushed++;
            if (o->batch && out->ad.blk.formed && st == VMM_OK) {
                int d;
                for (d = 0; d < 3; d++)
                    assert_int_equal(vmm_lsq_add(&out->reg.acc[d], out->ad.blk.sfeat[d], out->ad.blk.slab[d]),
                                     VMM_OK);
            }
        }
        if (k > 0) {
            /* the prediction from k-1 to k under the controls held over that interval */
            st = vmm_ekf_step(&ekf, vmm_system_f, &sys_f, &c_prev, (vmm_real)o->h, z, mask, NULL);
            if (st == VMM_EREJECTED) {
                out->ekf_rejected++;
                /* the harness's re-lock (as a bridge does): after 3 rejections in a row the
                   measurement is taken with the gate off (the filter's model is off, not the
                   sensors) */
                if (++rejected_run >= 3) {
                    const vmm_real gate = ekf.gate;
                    ekf.gate = 0;
                    st = vmm_ekf_update(&ekf, z, mask);
                    ekf.gate = gate;
                    assert_int_equal(st, VMM_OK);
                    rejected_run = 0;
                }
            } else {
                assert_int_equal(st, VMM_OK);
                rejected_run = 0;
            }
            if (st == VMM_OK && mask == VMM_EKF_MEAS_ALL && !o->kin_src) {
                vmm_real xs[VMM_NX];
                for (i = 0; i < VMM_NX; i++) xs[i] = ekf.x[i];
                if (o->smooth_src) {
                    /* a smoother-quality state: the truth with white velocity noise */
                    for (i = 0; i < VMM_NX; i++) xs[i] = x[i];
                    xs[VMM_U] += (vmm_real)(o->sig_uv * trng_normal(&g));
                    xs[VMM_V] += (vmm_real)(o->sig_uv * trng_normal(&g));
                    xs[VMM_R] += (vmm_real)(o->sig_r * trng_normal(&g));
                }
                if (o->st_spike_p > 0 && trng_uniform(&g) < o->st_spike_p) xs[VMM_V] += (vmm_real)o->st_spike;
                if (o->st_nan_p > 0 && trng_uniform(&g) < o->st_nan_p) xs[VMM_R] = NAN;
                st = vmm_adapt_push(&out->ad, (vmm_real)t, xs, &c);
                out->pushed++;
                assert_true(st == VMM_OK || st == VMM_EREJECTED || st == VMM_ESPEED);
                if (o->batch && out->ad.blk.formed && st == VMM_OK) {
                    int d;
                    for (d = 0; d < 3; d++)
                        assert_int_equal(
                            vmm_lsq_add(&out->reg.acc[d], out->ad.blk.sfeat[d], out->ad.blk.slab[d]), VMM_OK);
                }
            }
        }
        if (verbose() && out->ad.n_change + out->ad.n_reset != nch) {
            nch = out->ad.n_change + out->ad.n_reset;
            fprintf(stderr, "  t %.1f: change/reset %lu/%lu\n", t, out->ad.n_change, out->ad.n_reset);
        }
        if (k % (size_t)(1.0 / o->h + 0.5) == 0 && out->nh < HIST_MAX) {
            vmm_model m;
            assert_int_equal(vmm_adapt_model(&m, &out->ad), VMM_OK);
            out->Nr[out->nh] = coef(&m, "Nr");
            out->Yv[out->nh] = coef(&m, "Yv");
            out->Nur[out->nh] = coef(&m, "Nur");
            {
                vmm_real b, sd;
                const int ok = vmm_kinfilt_gyro_bias(&b, &sd, &out->kf) == VMM_OK;
                out->Bg[out->nh] = ok ? (double)b : NAN;
                out->Bsd[out->nh] = ok ? (double)sd : NAN;
            }
            if (o->refresh > 0 && k > 0 && out->nh % (size_t)o->refresh == 0) system_of(&sys_f, &m);
            out->nh++;
        }
        c_prev = c;
        /* the truth over the sample interval, rudder held; then the rudder towards its order */
        for (i = 0; i < 4; i++)
            assert_int_equal(vmm_rk4_step(x, vmm_system_f, truth_sys, x, &c, (vmm_real)(o->h / 4)), VMM_OK);
        order = pilot_order(&pl, t + o->h, x, o);
        if (order > delta) delta = fmin(order, delta + rate * o->h);
        if (order < delta) delta = fmax(order, delta - rate * o->h);
    }
}

/* The 35 deg turning circle's tactical diameter [m] of a model. */
static double tactical_diameter(const vmm_model *m)
{
    vmm_system sys;
    vmm_manoeuvre man;
    vmm_metrics met;
    vmm_err err = VMM_ERR_INIT;
    system_of(&sys, m);
    vmm_manoeuvre_default(&man, &ship);
    man.kind = VMM_MAN_TURNING;
    man.rudder = 35 * VMM_DEG_D;
    if (vmm_predict_manoeuvre(&met, &sys, &man, NULL, NULL, &err)) fail_msg("%s", err.msg);
    return met.tactical_diameter;
}

static void print_counters(const char *what, const voy_out *v)
{
    if (!verbose()) return;
    fprintf(
        stderr,
        "%s: used %lu warm %lu gated %lu nonfinite %lu slow %lu clamped %lu reset %lu change %lu restart %lu "
        "(pushed %lu, ekf rejected %lu)\n",
        what, v->ad.n_used, v->ad.n_warm, v->ad.n_gated, v->ad.n_nonfinite, v->ad.n_slow, v->ad.n_clamped,
        v->ad.n_reset, v->ad.n_change, v->ad.blk.n_restart, v->pushed, v->ekf_rejected);
}

static voy_out vout, vref; /* large: static storage */

/* The yaw-damping derivative at u' = 1, dN'/dr' = N_r + N_ur: with u' = cos(beta) >= 0.97 in these
 * manoeuvres the data determine it, and the manoeuvres depend on it; N_r and N_ur apart are
 * separated only through 1 - u' (a few %), i.e. weakly (reported, not asserted tightly). */
static double nr_eff(const vmm_model *m)
{
    return coef(m, "Nr") + coef(m, "Nur");
}

static double rel(double a, double b)
{
    return fabs(a / b - 1);
}

static void print_model_vs(const char *what, const vmm_model *m, const vmm_model *ref)
{
    int d;
    size_t k;
    if (!verbose()) return;
    fprintf(stderr, "%s:\n", what);
    for (d = 0; d < 3; d++)
        for (k = 0; k < vmm_model_nterms(m, (vmm_dof)d); k++) {
            char name[VMM_NAME_MAX];
            double a = (double)vmm_model_coef_c(m, (vmm_dof)d)[k],
                   b = (double)vmm_model_coef_c(ref, (vmm_dof)d)[k];
            if (vmm_model_flags_c(m, (vmm_dof)d)[k] != VMM_TERM_FREE) continue;
            assert_int_equal(vmm_model_term_name(name, sizeof name, m, (vmm_dof)d, k), VMM_OK);
            fprintf(stderr, "  %-14s %+.6e ref %+.6e  %+8.3f %%  se %.2e\n", name, a, b, 100 * (a / b - 1),
                    (double)vmm_model_se_c(m, (vmm_dof)d)[k]);
        }
}

/* ---- the recursion against an independent computation ---- */

/* Gauss-Jordan inverse of a small SPD matrix in double (the reference). */
static void ref_inverse(double *Ai, const double *A, size_t n)
{
    double M[2 * VMM_MAX_TERMS * VMM_MAX_TERMS * 2];
    size_t i, j, k, w = 2 * n;
    for (i = 0; i < n; i++)
        for (j = 0; j < w; j++) M[i * w + j] = j < n ? A[i * n + j] : (j - n == i ? 1.0 : 0.0);
    for (i = 0; i < n; i++) {
        double piv = M[i * w + i];
        for (j = 0; j < w; j++) M[i * w + j] /= piv;
        for (k = 0; k < n; k++)
            if (k != i) {
                double f = M[k * w + i];
                for (j = 0; j < w; j++) M[k * w + j] -= f * M[i * w + j];
            }
    }
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) Ai[i * n + j] = M[i * w + n + j];
}

static vmm_adapt ad1;

/* A prior system: the wPCC truth. */
static void truth_system(vmm_system *sys)
{
    load_truth();
    system_of(sys, &truth);
}

/* One directional-forgetting step of vmm_adapt_update_rows against the information form
 * R+ = R - (1 - mu) w w^T / (w^T P w) + w w^T, theta+ = theta + P+ w eps / sigma (in double). */
static void test_step_reference(void **state)
{
    vmm_system sys;
    vmm_adapt_opts o;
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
    double P[VMM_MAX_TERMS * VMM_MAX_TERMS], R[VMM_MAX_TERMS * VMM_MAX_TERMS],
        Pn[VMM_MAX_TERMS * VMM_MAX_TERMS];
    double th[VMM_MAX_TERMS], w[VMM_MAX_TERMS], eps, rho, mu, sig;
    const double dt = 1.0;
    size_t i, j, p;
    int d, step;
    trng g = {12345, 0, 0};
    (void)state;
    truth_system(&sys);
    assert_int_equal(vmm_adapt_default_opts(&o), VMM_OK);
    o.n_warm = 1;
    o.gate = 0; /* no gate, no change test: the bare recursion */
    o.change_run = 0;
    o.trust_rel = 100; /* no clamp */
    o.T_forget = 20;   /* strong forgetting: beta < 0 occurs */
    o.excite = 0;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &o), VMM_OK);
    for (step = 0; step < 40; step++) {
        vmm_adapt_dof before[3];
        for (d = 0; d < 3; d++) {
            for (j = 0; j < ad1.nfree[d]; j++) feat[d][j] = (vmm_real)(0.2 * trng_normal(&g));
            for (j = 0; j < VMM_LSQ_MAX_LABELS; j++) lab[d][j] = (vmm_real)(0.001 * trng_normal(&g));
        }
        memcpy(before, ad1.dof, sizeof before);
        assert_int_equal(vmm_adapt_update_rows(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                               (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, dt),
                         VMM_OK);
        if (step == 0) continue; /* the warm-up sample */
        for (d = 0; d < 3; d++) {
            const vmm_adapt_dof *e = &before[d];
            double y = (double)lab[d][0];
            p = ad1.nfree[d];
            if (d == VMM_DOF_Y)
                for (j = 0; j < ad1.ntied; j++) {
                    size_t kk = ad1.tied_pos[j];
                    double nk = kk < VMM_MAX_TERMS ? (double)before[VMM_DOF_N].theta[kk]
                                                   : (double)sys.model.N[ad1.tied_idx[j]];
                    y -= nk / (double)sys.model.x_r_prime * (double)lab[d][1 + j];
                }
            sig = sqrt((double)e->sigma2);
            eps = y;
            for (i = 0; i < p; i++) {
                eps -= (double)feat[d][i] * (double)e->theta[i];
                w[i] = (double)feat[d][i] / sig;
                th[i] = (double)e->theta[i];
                for (j = 0; j < p; j++) P[i * p + j] = (double)e->P[i * p + j];
            }
            ref_inverse(R, P, p);
            rho = 0;
            for (i = 0; i < p; i++)
                for (j = 0; j < p; j++) rho += w[i] * P[i * p + j] * w[j];
            mu = exp(-dt / (double)o.T_forget);
            for (i = 0; i < p; i++)
                for (j = 0; j < p; j++) R[i * p + j] += (1 - (1 - mu) / rho) * w[i] * w[j];
            ref_inverse(Pn, R, p);
            for (i = 0; i < p; i++) {
                double gi = 0;
                for (j = 0; j < p; j++) gi += Pn[i * p + j] * w[j];
                th[i] += gi * eps / sig;
            }
            for (i = 0; i < p; i++) {
                assert_close(ad1.dof[d].theta[i], th[i], VMM_TOL(1e-7, 1e-3),
                             VMM_TOL(1e-12, 1e-4) * sqrt(Pn[i * p + i]));
                for (j = 0; j < p; j++)
                    assert_close(ad1.dof[d].P[i * p + j], Pn[i * p + j], VMM_TOL(1e-6, 1e-3),
                                 VMM_TOL(1e-9, 1e-4) * sqrt(Pn[i * p + i] * Pn[j * p + j]));
            }
        }
    }
    assert_int_equal(ad1.n_used, 39);
    assert_int_equal(ad1.n_warm, 1);
}

/* The truth's system and options under which the recursion is the batch least squares: one
 * warm-up sample, no gate, no change test, no band, no forgetting (mu = 1), sigma2 fixed at its
 * warm-up value, a vague prior (sd 10). */
static void batch_like(vmm_system *sys, vmm_adapt_opts *o)
{
    size_t j;
    truth_system(sys);
    assert_int_equal(vmm_adapt_default_opts(o), VMM_OK);
    o->n_warm = 1;
    o->gate = 0;
    o->change_run = 0;
    o->trust_rel = 1e6;
    o->T_forget = 1e30;
    o->T_sigma = 1e30;
    for (j = 0; j < VMM_MAX_TERMS; j++) sys->model.seX[j] = sys->model.seY[j] = sys->model.seN[j] = 10;
}

/* Without forgetting and with a vague prior the recursion is the batch least squares of the
 * same rows (vmm_lsq). */
static void test_batch_equivalence(void **state)
{
    vmm_system sys;
    vmm_adapt_opts o;
    static vmm_lsq acc;
    static vmm_lsq_result res;
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
    size_t j, k;
    trng g = {777, 0, 0};
    const int d = VMM_DOF_N;
    (void)state;
    NEED_DOUBLE();
    batch_like(&sys, &o);
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &o), VMM_OK);
    assert_int_equal(vmm_lsq_init(&acc, ad1.nfree[d], 1), VMM_OK);
    for (k = 0; k < 400; k++) {
        int dd;
        for (dd = 0; dd < 3; dd++) {
            for (j = 0; j < VMM_MAX_TERMS; j++) feat[dd][j] = (vmm_real)trng_normal(&g);
            for (j = 0; j < VMM_LSQ_MAX_LABELS; j++) lab[dd][j] = (vmm_real)(0.01 * trng_normal(&g));
            lab[dd][0] += feat[dd][0] * VMM_R(0.03) - feat[dd][1] * VMM_R(0.02);
        }
        assert_int_equal(vmm_adapt_update_rows(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                               (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, 0.1),
                         VMM_OK);
        if (k > 0) assert_int_equal(vmm_lsq_add(&acc, feat[d], lab[d]), VMM_OK);
    }
    assert_int_equal(vmm_lsq_solve(&res, &acc, NULL, 0), VMM_OK);
    if (verbose())
        for (j = 0; j < ad1.nfree[d]; j++)
            fprintf(stderr, "j %zu rls %.9g batch %.9g  prior %.3g sd0 %.3g resets %lu clamped %lu\n", j,
                    (double)ad1.dof[d].theta[j], (double)res.b[j], (double)ad1.dof[d].prior[j],
                    (double)ad1.dof[d].sd0[j], ad1.n_reset, ad1.n_clamped);
    for (j = 0; j < ad1.nfree[d]; j++) {
        assert_close(ad1.dof[d].theta[j], res.b[j], 2e-5, 1e-9);
        /* the covariance is sigma2 (X^T X)^-1 with the adaptation's sigma2 */
        assert_close(ad1.dof[d].P[j * ad1.nfree[d] + j],
                     res.cov[j * ad1.nfree[d] + j] / res.sigma2 * ad1.dof[d].sigma2, 1e-4, 0);
    }
}

/* Errors leave the estimate exactly as it was; options are checked. */
/* The prior's conditions, one place (vmm_adapt_check_prior, also behind vmm_adapt_init): the
 * truth passes; each made-up fault is named with its equation and term, and init refuses it. */
/* The split-sample down-date (vmm_adapt_update_rows_split) against the batch solution of its
 * normal equations, sum (m m^T - d d^T) theta = sum (m y - d y_d), computed here independently
 * (the Gram matrices in double, Gauss-Jordan); without forgetting and with a vague prior as
 * test_batch_equivalence. The X rows, whose half-differences are zero, are bit for bit those of
 * a second estimator fed the same samples by vmm_adapt_update_rows; a half-difference
 * whose information rho_d is 1/2 or more is left out and counted (so the first 20 samples, while
 * P is still the vague prior, have none). */
static vmm_adapt ad2;
static void test_split_batch_equivalence(void **state)
{
    vmm_system sys;
    vmm_adapt_opts o;
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS], df[3][VMM_MAX_TERMS],
        dl[3][VMM_LSQ_MAX_LABELS];
    double A[VMM_MAX_TERMS * VMM_MAX_TERMS], Ai[VMM_MAX_TERMS * VMM_MAX_TERMS], b[VMM_MAX_TERMS];
    size_t i, j, k, p;
    trng g = {4242, 0, 0};
    const int d = VMM_DOF_N;
    (void)state;
    NEED_DOUBLE();
    batch_like(&sys, &o);
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &o), VMM_OK);
    assert_int_equal(vmm_adapt_init(&ad2, &sys, &o), VMM_OK);
    p = ad1.nfree[d];
    for (i = 0; i < p * p; i++) A[i] = 0;
    for (i = 0; i < p; i++) b[i] = 0;
    /* both: NULL rows must come in pairs */
    assert_int_equal(vmm_adapt_update_rows_split(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab,
                                                 (const vmm_real(*)[VMM_MAX_TERMS])df, NULL, 0.1),
                     VMM_EINVAL);
    for (k = 0; k < 400; k++) {
        int dd;
        for (dd = 0; dd < 3; dd++) {
            for (j = 0; j < VMM_MAX_TERMS; j++) {
                feat[dd][j] = (vmm_real)trng_normal(&g);
                df[dd][j] = dd == d ? (vmm_real)(0.3 * trng_normal(&g)) : VMM_R(0.0);
                if (k < 20) df[dd][j] = VMM_R(0.0); /* P still the vague prior: rho_d >= 1/2 */
            }
            for (j = 0; j < VMM_LSQ_MAX_LABELS; j++) {
                lab[dd][j] = (vmm_real)(0.01 * trng_normal(&g));
                dl[dd][j] = dd == d ? (vmm_real)(0.01 * trng_normal(&g)) : VMM_R(0.0);
                if (k < 20) dl[dd][j] = VMM_R(0.0);
            }
            lab[dd][0] += feat[dd][0] * VMM_R(0.03) - feat[dd][1] * VMM_R(0.02);
        }
        assert_int_equal(vmm_adapt_update_rows_split(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                                     (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab,
                                                     (const vmm_real(*)[VMM_MAX_TERMS])df,
                                                     (const vmm_real(*)[VMM_LSQ_MAX_LABELS])dl, 0.1),
                         VMM_OK);
        assert_int_equal(vmm_adapt_update_rows(&ad2, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                               (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, 0.1),
                         VMM_OK);
        if (k == 0) continue; /* the warm-up sample */
        for (i = 0; i < p; i++) {
            for (j = 0; j < p; j++)
                A[i * p + j] += (double)feat[d][i] * (double)feat[d][j] - (double)df[d][i] * (double)df[d][j];
            b[i] += (double)feat[d][i] * (double)lab[d][0] - (double)df[d][i] * (double)dl[d][0];
        }
    }
    ref_inverse(Ai, A, p);
    for (i = 0; i < p; i++) {
        double th = 0;
        for (j = 0; j < p; j++) th += Ai[i * p + j] * b[j];
        if (verbose())
            fprintf(stderr, "j %zu split rls %.9g batch %.9g (plain rls %.9g)\n", i,
                    (double)ad1.dof[d].theta[i], th, (double)ad2.dof[d].theta[i]);
        assert_close(ad1.dof[d].theta[i], th, 2e-5, 1e-9);
    }
    /* the compensation moves N's estimate (0.3 noise rows: by far more than the tolerance) */
    assert_true(fabs((double)ad1.dof[d].theta[0] - (double)ad2.dof[d].theta[0]) > 1e-4);
    assert_int_equal(ad1.n_split, 380);
    assert_int_equal(ad1.n_split_skip, 0);
    /* X bit for bit (Y's label carries N's tied rudder terms, so Y follows N) */
    for (j = 0; j < ad1.nfree[VMM_DOF_X]; j++)
        assert_true(ad1.dof[VMM_DOF_X].theta[j] == ad2.dof[VMM_DOF_X].theta[j]);
    /* a half-difference as large as the sample: left out, counted */
    {
        for (j = 0; j < p; j++) df[d][j] = VMM_R(1e3) * feat[d][j];
        assert_int_equal(vmm_adapt_update_rows_split(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                                     (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab,
                                                     (const vmm_real(*)[VMM_MAX_TERMS])df,
                                                     (const vmm_real(*)[VMM_LSQ_MAX_LABELS])dl, 0.1),
                         VMM_OK);
        assert_int_equal(ad1.n_split_skip, 1);
        assert_int_equal(ad1.n_split, 380);
    }
}

/* Hostile input to the split-sample rows: a non-finite half-difference is refused and counted
 * with the estimate exactly as before; one so large that its information rho_d overflows (not
 * finite) is left out and counted (n_split_skip), not taken for a zero row; half-difference rows
 * without their labels are refused by vmm_adapt_push_split before its block moves. */
static void test_split_errors(void **state)
{
    vmm_system sys;
    vmm_adapt_opts o;
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS], df[3][VMM_MAX_TERMS],
        dl[3][VMM_LSQ_MAX_LABELS], th[VMM_MAX_TERMS], P[VMM_MAX_TERMS * VMM_MAX_TERMS], s2;
    const vmm_real big = VMM_R(10.0) * VMM_SQRT(VMM_REAL_MAX);
    const vmm_real x[VMM_NX] = {0, 0, 0, 1, 0, VMM_R(0.01)};
    const vmm_controls c = {0, 10, 0};
    const int d = VMM_DOF_N;
    size_t i, j, p;
    int dd;
    (void)state;
    batch_like(&sys, &o);
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &o), VMM_OK);
    p = ad1.nfree[d];
    assert_true(p >= 2);
    for (dd = 0; dd < 3; dd++) {
        for (j = 0; j < VMM_MAX_TERMS; j++) feat[dd][j] = df[dd][j] = VMM_R(0.0);
        for (j = 0; j < VMM_LSQ_MAX_LABELS; j++) lab[dd][j] = dl[dd][j] = VMM_R(0.0);
        lab[dd][0] = VMM_R(0.01);
    }
    /* the warm-up sample (sigma 0.01) */
    assert_int_equal(vmm_adapt_update_rows_split(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab,
                                                 (const vmm_real(*)[VMM_MAX_TERMS])df,
                                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])dl, 0.1),
                     VMM_OK);
    /* a covariance with correlations (the prior's diagonal, 1/2 between neighbours) */
    for (i = 0; i < p; i++)
        for (j = 0; j < p; j++)
            ad1.dof[d].P[i * p + j] = i == j                     ? VMM_R(100.0)
                                      : i + 1 == j || j + 1 == i ? VMM_R(50.0)
                                                                 : VMM_R(0.0);
    for (i = 0; i < p; i++) th[i] = ad1.dof[d].theta[i];
    for (i = 0; i < p * p; i++) P[i] = ad1.dof[d].P[i];
    s2 = ad1.dof[d].sigma2;
    /* a non-finite half-difference: refused, counted, nothing changed */
    df[d][1] = (vmm_real)NAN;
    assert_int_equal(vmm_adapt_update_rows_split(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab,
                                                 (const vmm_real(*)[VMM_MAX_TERMS])df,
                                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])dl, 0.1),
                     VMM_ENONFINITE);
    assert_int_equal(ad1.n_nonfinite, 1);
    assert_int_equal(ad1.n_used, 0);
    assert_true(ad1.dof[d].sigma2 == s2);
    for (i = 0; i < p; i++) assert_true(ad1.dof[d].theta[i] == th[i]);
    for (i = 0; i < p * p; i++) assert_true(ad1.dof[d].P[i] == P[i]);
    /* a finite row whose information overflows with both signs (rho_d NaN); the sample's own
       features are zero, so that its update changes neither theta nor P */
    df[d][0] = big;
    df[d][1] = -big / 10;
    assert_int_equal(vmm_adapt_update_rows_split(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab,
                                                 (const vmm_real(*)[VMM_MAX_TERMS])df,
                                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])dl, 0.1),
                     VMM_OK);
    assert_int_equal(ad1.n_used, 1);
    assert_int_equal(ad1.n_split_skip, 1);
    assert_int_equal(ad1.n_split, 0);
    for (i = 0; i < p; i++) assert_true(ad1.dof[d].theta[i] == th[i]);
    for (i = 0; i < p * p; i++) assert_true(ad1.dof[d].P[i] == P[i]);
    /* rows without labels (or labels without rows): refused, the block not started */
    assert_int_equal(ad1.blk.bn, 0);
    assert_int_equal(vmm_adapt_push_split(&ad1, 0, x, &c, (const vmm_real(*)[VMM_MAX_TERMS])df, NULL),
                     VMM_EINVAL);
    assert_int_equal(vmm_adapt_push_split(&ad1, 0, x, &c, NULL, (const vmm_real(*)[VMM_LSQ_MAX_LABELS])dl),
                     VMM_EINVAL);
    assert_int_equal(ad1.blk.bn, 0);
    assert_int_equal(vmm_adapt_push_split(&ad1, 0, x, &c, NULL, NULL), VMM_OK);
    assert_int_equal(ad1.blk.bn, 1);
}

/* The measurements of a steady turn (V 0.9 m/s, r 0.02 rad/s from psi 0 at the origin) at t [s]
 * with the kinematic estimator's noise: positions 0.0167 m, heading 0.167 deg, a gyro 0.02 deg/s. */
static void turn_meas(vmm_real *z, double t, trng *g)
{
    const double V = 0.9, w = 0.02, R = V / w;
    z[0] = (vmm_real)(R * sin(w * t) + 0.0167 * trng_normal(g));
    z[1] = (vmm_real)(R * (1 - cos(w * t)) + 0.0167 * trng_normal(g));
    z[2] = (vmm_real)(w * t + 0.167 * VMM_DEG_D * trng_normal(g));
    z[VMM_KINFILT_Z_R] = (vmm_real)(w + 0.02 * VMM_DEG_D * trng_normal(g));
}

/* Measurements k0 .. k1 - 1 of the turn (10 Hz) through the split-sample chain. */
static void turn_push(vmm_adapt *ad, vmm_kinfilt *kf, vmm_kinsplit *ks, size_t k0, size_t k1, trng *g)
{
    const vmm_controls c = {VMM_R(0.05), 10, 0};
    vmm_real z[VMM_KINFILT_NZ];
    size_t k;
    for (k = k0; k < k1; k++) {
        const double t = 0.1 * (double)k;
        turn_meas(z, t, g);
        assert_int_equal(vmm_kinsplit_adapt_push(ad, kf, ks, (vmm_real)t, z, &c), VMM_OK);
    }
}

/* The split-sample chain's estimators and blocks (vmm/kinsplit.h) on a steady turn: after a 3 s
 * gap in the measurements (above gap_max) the three estimators restart together and the blocks
 * pair again (n_paired grows at the rate of the blocks, n_unpaired stays 0); with lag 0 the
 * halves still take alternate measurements (each predicts over the other's) and the
 * half-difference reaches the N equation; a full-rate estimator started with another lag or
 * gap_max than the halves' is refused (VMM_EINVAL, nothing changed). */
static vmm_kinfilt kf1;
static vmm_kinsplit ks1;
static void test_kinsplit_restarts(void **state)
{
    vmm_system sys;
    vmm_adapt_opts ao;
    vmm_kinfilt_opts ko, ko2;
    vmm_real z[VMM_KINFILT_NZ];
    const vmm_controls c = {0, 10, 0};
    unsigned long paired, unpaired;
    trng g = {99, 0, 0};
    int h;
    (void)state;
    truth_system(&sys);
    assert_int_equal(vmm_adapt_default_opts(&ao), VMM_OK);
    ao.block = 51;
    ao.n_warm = 5;
    ao.gate = 0;
    ao.change_run = 0;
    assert_int_equal(vmm_kinfilt_default_opts(&ko), VMM_OK);
    ko.q_pos = VMM_R(3e-5);
    ko.lag = 50;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &ao), VMM_OK);
    assert_int_equal(vmm_kinfilt_init(&kf1, &ko), VMM_OK);
    assert_int_equal(vmm_kinsplit_init(&ks1, &ko), VMM_OK);
    turn_push(&ad1, &kf1, &ks1, 0, 1000, &g); /* 100 s */
    paired = ks1.n_paired;
    unpaired = ks1.n_unpaired;
    if (verbose()) fprintf(stderr, "turn, 100 s: paired %lu unpaired %lu\n", paired, unpaired);
    assert_true(paired >= 17); /* (100 - 5) s / 5.1 s */
    assert_int_equal(unpaired, 0);
    turn_push(&ad1, &kf1, &ks1, 1030, 2500, &g); /* a 3 s gap, then 147 s */
    if (verbose())
        fprintf(stderr, "after the gap: paired %lu unpaired %lu; restarts kf %lu halves %lu %lu blocks %lu\n",
                ks1.n_paired, ks1.n_unpaired, kf1.n_restart, ks1.half[0].n_restart, ks1.half[1].n_restart,
                ad1.blk.n_restart);
    assert_int_equal(kf1.n_restart, 1);
    for (h = 0; h < 2; h++) assert_int_equal(ks1.half[h].n_restart, 1);
    assert_true(ad1.blk.n_restart >= 1);
    assert_true(ks1.n_paired - paired >= 26); /* (147 - 5) s / 5.1 s, the first block on restart */
    assert_int_equal(ks1.n_unpaired, 0);

    /* lag 0: the smoothed state is the filtered one, the ring one entry long */
    ko.lag = 0;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &ao), VMM_OK);
    assert_int_equal(vmm_kinfilt_init(&kf1, &ko), VMM_OK);
    assert_int_equal(vmm_kinsplit_init(&ks1, &ko), VMM_OK);
    turn_push(&ad1, &kf1, &ks1, 0, 1000, &g);
    if (verbose())
        fprintf(stderr, "lag 0: halves' missing components %lu %lu; paired %lu; split %lu skipped %lu\n",
                ks1.half[0].n_missing, ks1.half[1].n_missing, ks1.n_paired, ad1.n_split, ad1.n_split_skip);
    for (h = 0; h < 2; h++) assert_true(ks1.half[h].n_missing >= 3 * 499);
    assert_true(ks1.n_paired >= 17);
    assert_true(ad1.n_split + ad1.n_split_skip > 0);

    /* the full-rate estimator with another lag than the halves' */
    ko2 = ko;
    ko2.lag = 30;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &ao), VMM_OK);
    assert_int_equal(vmm_kinfilt_init(&kf1, &ko2), VMM_OK);
    assert_int_equal(vmm_kinsplit_init(&ks1, &ko), VMM_OK);
    turn_meas(z, 0, &g);
    assert_int_equal(vmm_kinsplit_adapt_push(&ad1, &kf1, &ks1, 0, z, &c), VMM_EINVAL);
    assert_int_equal(kf1.n_meas, 0);
    assert_int_equal(ks1.n, 0);
    assert_int_equal(ks1.half[0].n_meas, 0);
    ko2 = ko;
    ko2.gap_max = 2;
    assert_int_equal(vmm_kinfilt_init(&kf1, &ko2), VMM_OK);
    assert_int_equal(vmm_kinsplit_adapt_push(&ad1, &kf1, &ks1, 0, z, &c), VMM_EINVAL);
    assert_int_equal(kf1.n_meas, 0);
    assert_int_equal(vmm_kinsplit_adapt_push(&ad1, &kf1, NULL, 0, z, &c), VMM_EINVAL);
    assert_int_equal(vmm_kinsplit_init(NULL, &ko), VMM_EINVAL);
}

static void test_prior_check(void **state)
{
    vmm_system sys, bad;
    vmm_adapt_prior_fault f;
    int d;
    size_t t, k, n;
    vmm_real *c, *se;
    (void)state;
    truth_system(&sys);
    assert_int_equal(vmm_adapt_check_prior(&f, &d, &t, &sys.model, NULL), VMM_OK);
    assert_int_equal(f, VMM_ADAPT_PRIOR_OK);
    assert_int_equal(d, -1);
    /* a non-finite free coefficient: the third Y term */
    bad = sys;
    vmm_model_coef(&bad.model, VMM_DOF_Y)[2] = NAN;
    assert_int_equal(vmm_adapt_check_prior(&f, &d, &t, &bad.model, NULL), VMM_EINVAL);
    assert_int_equal(f, VMM_ADAPT_PRIOR_NONFINITE);
    assert_int_equal(d, VMM_DOF_Y);
    assert_int_equal((int)t, 2);
    assert_int_equal(vmm_adapt_init(&ad1, &bad, NULL), VMM_EINVAL);
    /* N all 0 without standard errors: no prior spread */
    bad = sys;
    c = vmm_model_coef(&bad.model, VMM_DOF_N);
    se = vmm_model_se(&bad.model, VMM_DOF_N);
    n = vmm_model_nterms(&bad.model, VMM_DOF_N);
    for (k = 0; k < n; k++) c[k] = se[k] = 0;
    assert_int_equal(vmm_adapt_check_prior(&f, &d, &t, &bad.model, NULL), VMM_EINVAL);
    assert_int_equal(f, VMM_ADAPT_PRIOR_NO_SPREAD);
    assert_int_equal(d, VMM_DOF_N);
    assert_int_equal(vmm_adapt_init(&ad1, &bad, NULL), VMM_EINVAL);
    /* ... with a standard error on every term it has a spread again */
    for (k = 0; k < n; k++) se[k] = VMM_R(0.001);
    assert_int_equal(vmm_adapt_check_prior(NULL, NULL, NULL, &bad.model, NULL), VMM_OK);
    /* tied Y/N terms (the MAVMM's rudder ties) with the rudder at midship */
    bad = sys;
    bad.model.x_r_prime = 0;
    assert_int_equal(vmm_adapt_check_prior(&f, &d, &t, &bad.model, NULL), VMM_EINVAL);
    assert_int_equal(f, VMM_ADAPT_PRIOR_TIED_XR);
    assert_int_equal(vmm_adapt_init(&ad1, &bad, NULL), VMM_EINVAL);
}

static void test_errors_and_options(void **state)
{
    vmm_system sys;
    vmm_adapt_opts o, bad;
    vmm_adapt_dof before[3];
    vmm_real x[VMM_NX] = {0, 0, 0, 0.9, 0.05, 0.01}, a[3] = {0.001, 0.002, 0.0003};
    vmm_controls c = {0.1, 10, 0};
    vmm_model m;
    size_t k;
    (void)state;
    truth_system(&sys);
    assert_int_equal(vmm_adapt_default_opts(&o), VMM_OK);
    o.n_warm = 2;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &o), VMM_OK);
    for (k = 0; k < 5; k++) assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_OK);
    memcpy(before, ad1.dof, sizeof before);
    x[VMM_V] = NAN;
    assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_ENONFINITE);
    x[VMM_V] = 0.05;
    a[1] = INFINITY;
    assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_ENONFINITE);
    a[1] = 0.002;
    c.delta = NAN;
    assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_ENONFINITE);
    c.delta = 0.1;
    assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0), VMM_EINVAL);
    assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, NAN), VMM_EINVAL);
    assert_int_equal(vmm_adapt_update(&ad1, NULL, a, &c, 0.1), VMM_EINVAL);
    x[VMM_U] = 0.001;
    x[VMM_V] = 0;
    assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_ESPEED);
    assert_memory_equal(before, ad1.dof, sizeof before);
    assert_int_equal(ad1.n_nonfinite, 3);
    assert_int_equal(ad1.n_slow, 1);
    /* the pushed path: a NaN state restarts the block, nothing else */
    x[VMM_U] = 0.9;
    assert_int_equal(vmm_adapt_push(&ad1, 0.0, x, &c), VMM_OK);
    x[VMM_R] = NAN;
    assert_int_equal(vmm_adapt_push(&ad1, 0.1, x, &c), VMM_OK);
    assert_int_equal(ad1.blk.n_restart, 1);
    assert_int_equal(ad1.blk.bn, 0);
    assert_memory_equal(before, ad1.dof, sizeof before);
    /* the model: free terms from theta, se from P, ties applied */
    assert_int_equal(vmm_adapt_model(&m, &ad1), VMM_OK);
    assert_close(coef(&m, "Ydelta"), coef(&m, "Ndelta") / (double)m.x_r_prime, VMM_TOL(1e-12, 1e-6), 0);
    assert_close(vmm_test_se(&m, "Nr"), sqrt((double)ad1.dof[VMM_DOF_N].P[1 * ad1.nfree[2] + 1]),
                 VMM_TOL(1e-12, 1e-6), 0);
    assert_int_equal(vmm_adapt_model(NULL, &ad1), VMM_EINVAL);
    /* options out of range */
    bad = o;
    bad.T_forget = 0;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_EINVAL);
    bad = o;
    bad.block = 1;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_EINVAL);
    bad = o;
    bad.p_max = 0.5;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_EINVAL);
    bad = o;
    bad.n_warm = 0;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_EINVAL);
    bad = o;
    bad.change_level = 1;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_EINVAL);
    bad = o;
    bad.info_min = -1;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_EINVAL);
    assert_int_equal(vmm_adapt_init(&ad1, NULL, &o), VMM_EINVAL);
    assert_int_equal(vmm_adapt_init(&ad1, &sys, NULL), VMM_OK); /* the defaults */
    /* the quiet-sample test: a dof whose sample adds less information than info_min (1 - mu)
       is left as it was (theta, P, sigma2), counted; with the test off the same samples update */
    x[VMM_U] = 0.9;
    x[VMM_V] = 0.05;
    x[VMM_R] = 0.01;
    bad = o;
    bad.info_min = 1e30;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_OK);
    for (k = 0; k < 2; k++) assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_OK); /* warm-up */
    memcpy(before, ad1.dof, sizeof before);
    for (k = 0; k < 3; k++) assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_OK);
    assert_memory_equal(before, ad1.dof, sizeof before);
    assert_int_equal(ad1.n_quiet, 9);
    bad.info_min = 0;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &bad), VMM_OK);
    for (k = 0; k < 3; k++) assert_int_equal(vmm_adapt_update(&ad1, x, a, &c, 0.1), VMM_OK);
    assert_true(memcmp(before, ad1.dof, sizeof before) != 0);
    assert_int_equal(ad1.n_quiet, 0);
}

/* The trust band clamps; the gate rejects outliers (counted, estimate unchanged); a persistent
 * misfit re-opens the estimator; a broken covariance is reset to P0. */
static void test_band_gate_resets(void **state)
{
    vmm_system sys;
    vmm_adapt_opts o;
    vmm_adapt_dof before[3];
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
    size_t j, k;
    int d;
    trng g = {99, 0, 0};
    vmm_status st;
    (void)state;
    truth_system(&sys);
    assert_int_equal(vmm_adapt_default_opts(&o), VMM_OK);
    o.n_warm = 20;
    o.change_run = 0;
    assert_int_equal(vmm_adapt_init(&ad1, &sys, &o), VMM_OK);
    /* rows consistent with the prior + noise */
    for (k = 0; k < 60; k++) {
        for (d = 0; d < 3; d++) {
            double y = 0;
            for (j = 0; j < ad1.nfree[d]; j++) {
                feat[d][j] = (vmm_real)trng_normal(&g);
                y += (double)feat[d][j] * (double)ad1.dof[d].prior[j];
            }
            for (j = 0; j < VMM_LSQ_MAX_LABELS; j++) lab[d][j] = 0;
            lab[d][0] = (vmm_real)(y + 1e-4 * trng_normal(&g));
        }
        /* Y's label as the prior's ties would add it back */
        for (j = 0; j < ad1.ntied; j++) lab[VMM_DOF_Y][1 + j] = 0;
        assert_int_equal(vmm_adapt_update_rows(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                               (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, 1.0),
                         VMM_OK);
    }
    /* an outlier: 1000 sigma in N */
    memcpy(before, ad1.dof, sizeof before);
    lab[VMM_DOF_N][0] += 0.1;
    st = vmm_adapt_update_rows(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                               (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, 1.0);
    assert_int_equal(st, VMM_EREJECTED);
    assert_int_equal(ad1.n_gated, 1);
    for (d = 0; d < 3; d++) {
        assert_memory_equal(before[d].theta, ad1.dof[d].theta, sizeof before[d].theta);
        assert_memory_equal(before[d].P, ad1.dof[d].P, sizeof before[d].P);
        assert_true(before[d].sigma2 == ad1.dof[d].sigma2);
    }
    /* the band: labels of 10 x the prior drive N_r to its band edge, exactly (a fresh estimate,
       gate off, sigma2 fixed) */
    {
        vmm_adapt_opts ob = o;
        ob.gate = 0;
        ob.n_warm = 1;
        ob.T_sigma = 1e30;
        assert_int_equal(vmm_adapt_init(&ad1, &sys, &ob), VMM_OK);
    }
    for (k = 0; k < 200; k++) {
        for (d = 0; d < 3; d++) {
            double y = 0;
            for (j = 0; j < ad1.nfree[d]; j++) {
                feat[d][j] = (vmm_real)trng_normal(&g);
                y += (double)feat[d][j] * (double)ad1.dof[d].prior[j] * (d == VMM_DOF_N ? 10.0 : 1.0);
            }
            lab[d][0] = (vmm_real)(y + 1e-4 * trng_normal(&g));
        }
        assert_int_equal(vmm_adapt_update_rows(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                               (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, 1.0),
                         VMM_OK);
    }
    assert_true(ad1.n_clamped > 0);
    for (j = 0; j < ad1.nfree[VMM_DOF_N]; j++) {
        const vmm_adapt_dof *e = &ad1.dof[VMM_DOF_N];
        const double w = (double)(o.trust_rel * VMM_FABS(e->prior[j]) + o.trust_sd * e->sd0[j]);
        assert_true(fabs((double)e->theta[j] - (double)e->prior[j]) <= w * (1 + 1e-12));
    }
    {
        const vmm_adapt_dof *e = &ad1.dof[VMM_DOF_N]; /* N_r (free term 1) sits on its edge */
        const double w = (double)(o.trust_rel * VMM_FABS(e->prior[1]) + o.trust_sd * e->sd0[1]);
        assert_close(fabs((double)e->theta[1] - (double)e->prior[1]), w, 1e-12, 0);
    }
    /* a broken covariance is reset to P0 at the next update (then updated) */
    ad1.dof[VMM_DOF_X].P[0] = -1;
    ad1.dof[VMM_DOF_Y].P[1] = NAN;
    assert_int_equal(vmm_adapt_update_rows(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                           (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, 1.0),
                     VMM_OK);
    assert_int_equal(ad1.n_reset, 2);
    for (d = 0; d < 2; d++)
        for (j = 0; j < ad1.nfree[d]; j++) {
            const vmm_real pjj = ad1.dof[d].P[j * ad1.nfree[d] + j];
            assert_true(pjj > 0 && pjj <= ad1.dof[d].sd0[j] * ad1.dof[d].sd0[j]);
        }
    ad1.opts.gate = 5;
    /* the change test: a persistent misfit (every residual ~ 6 sigma) re-opens the estimator */
    ad1.opts.change_run = 30;
    assert_int_equal(vmm_adapt_reset(&ad1), VMM_OK);
    ad1.nis_avg = 1;
    for (k = 0; k < 200 && ad1.n_change == 0; k++) {
        for (d = 0; d < 3; d++) {
            double y = 0;
            for (j = 0; j < ad1.nfree[d]; j++) {
                feat[d][j] = (vmm_real)(0.01 * trng_normal(&g));
                y += (double)feat[d][j] * (double)ad1.dof[d].theta[j];
            }
            lab[d][0] = (vmm_real)(y + 6 * sqrt((double)ad1.dof[d].sigma2));
        }
        (void)vmm_adapt_update_rows(&ad1, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                    (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, 1.0);
    }
    assert_int_equal(ad1.n_change, 1);
    assert_true(k < 60); /* about change_run ln(35/27) ... a few dozen samples */
}

/* ---- acceptance: the voyages ---- */

/* N_r and Y_v +20 % at t = 600 s; manoeuvres until 1500 s, then 10 min of heading hold. The
 * adaptation is fed idealised states: the truth with white velocity noise of 1 mm/s and
 * 0.014 deg/s, several times better than the forward EKF of this run delivers (3-5 mm/s and
 * about 0.15 deg/s RMS), and without its lean towards the filter's model. This tests the core's
 * recursion, change test, forgetting and band on the real manoeuvres; with the EKF's own states
 * a change of this size is not tracked (docs/adaptation.md). The EKF runs alongside on the
 * adapted model (refreshed every second). With the quiet-sample test (info_min 1) measured: Y_v
 * and N_r + N_ur within 5 % from 746 s on; on the straight leg Y_v within 0.25 %, N_r + N_ur
 * within 1.92 % (without the test 2.85 %: the leg's samples, whose yaw-rate feature is noise
 * only, pull it towards zero); the tactical diameter +0.36 % (without: +0.74 %). */
static void test_change_tracking(void **state)
{
    voy_opts o;
    vmm_model tb, m;
    double nr1, yv1, td1, td;
    size_t s, t_reach = 0;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    voy_default(&o);
    o.t_change = 600;
    o.duration = 2100;
    o.t_straight = 1500;
    o.refresh = 1;
    o.smooth_src = 1;
    {
        /* the quiet-sample test on: straight-leg samples, whose yaw-rate feature is noise only,
           update nothing (without it their errors-in-variables pull dN'/dr' towards zero: 2.85 %
           off the new value by the end of the leg, against 0.17 % with noise-free states) */
        vmm_adapt_opts ax;
        assert_int_equal(vmm_adapt_default_opts(&ax), VMM_OK);
        ax.info_min = 1;
        voyage(&vout, &truth, &ax, &o);
    }
    print_counters("change", &vout);
    changed_truth(&tb, o.change);
    nr1 = nr_eff(&tb);
    yv1 = coef(&tb, "Yv");
    if (verbose())
        for (s = 0; s < vout.nh; s += 60)
            fprintf(stderr, "t %4zu  Nr %+7.3f %%  Nr+Nur %+7.3f %%  Yv %+7.3f %%\n", s,
                    100 * (vout.Nr[s] / coef(&tb, "Nr") - 1), 100 * ((vout.Nr[s] + vout.Nur[s]) / nr1 - 1),
                    100 * (vout.Yv[s] / yv1 - 1));
    /* before the change: the prior (the truth) kept */
    assert_true(rel(vout.Nr[599] + vout.Nur[599], nr_eff(&truth)) < 0.03);
    assert_true(rel(vout.Yv[599], coef(&truth, "Yv")) < 0.03);
    /* the change detected (the estimator re-opened) */
    assert_true(vout.ad.n_change >= 1);
    /* within 5 % of the new values from t_reach on, through the manoeuvres */
    for (s = 600; s < 1500; s++)
        if (rel(vout.Nr[s] + vout.Nur[s], nr1) >= 0.05 || rel(vout.Yv[s], yv1) >= 0.05) t_reach = s + 1;
    if (verbose()) fprintf(stderr, "within 5 %% from t = %zu s on\n", t_reach);
    assert_true(t_reach <= 900); /* 300 s after the change (measured: 746 s) */
    /* straight sailing 1500 .. 2100 s: no wind-up */
    {
        double wy = 0, wn = 0;
        for (s = 1500; s < 2100; s++) {
            if (rel(vout.Yv[s], yv1) > wy) wy = rel(vout.Yv[s], yv1);
            if (rel(vout.Nr[s] + vout.Nur[s], nr1) > wn) wn = rel(vout.Nr[s] + vout.Nur[s], nr1);
        }
        if (verbose())
            fprintf(stderr, "straight leg: Y_v within %.2f %%, N_r + N_ur within %.2f %%\n", 100 * wy,
                    100 * wn);
        assert_true(wy < 0.02);
        assert_true(wn < 0.02); /* the target; measured 1.92 % */
    }
    /* the prediction follows the new truth */
    assert_int_equal(vmm_adapt_model(&m, &vout.ad), VMM_OK);
    td1 = tactical_diameter(&tb);
    td = tactical_diameter(&m);
    if (verbose())
        fprintf(stderr, "TD new truth %.4f adapted %.4f (%.2f %%) prior %.4f; N_r itself %+.2f %%\n", td1, td,
                100 * (td / td1 - 1), tactical_diameter(&truth),
                100 * (coef(&m, "Nr") / coef(&tb, "Nr") - 1));
    assert_true(rel(td, td1) < 0.01);
}

/* The figures of a change voyage driven by the measurements (N_r and Y_v +20 % at 600 s,
 * manoeuvres to 1500 s, heading hold to 2100 s). */
typedef struct change_figs {
    size_t t_yv, t_nreff, t_nr, t_nur; /* within 5 % of the new value from here on [s] (manoeuvres) */
    double wy, wn;  /* straight leg: Y_v's worst error, the worst error of the recovered N_r + N_ur change */
    double wn_rel;  /* straight leg: N_r + N_ur's worst error relative to its new value */
    double td1, td; /* 35 deg tactical diameter: the new truth's, the adapted model's [m] */
    double nr_end, nur_end; /* N_r, N_ur at the end relative to the new truth's (-1 .. ) */
} change_figs;

static void change_voyage_meas(change_figs *f, voy_opts *o, const vmm_adapt_opts *ao, const char *what)
{
    vmm_model tb, m;
    double nr1, yv1, nr0, nrn, nurn;
    size_t s;
    load_truth();
    o->t_change = 600;
    o->duration = 2100;
    o->t_straight = 1500;
    o->refresh = 0;
    voyage(&vout, &truth, ao, o);
    print_counters(what, &vout);
    changed_truth(&tb, o->change);
    nr1 = nr_eff(&tb);
    nr0 = nr_eff(&truth);
    yv1 = coef(&tb, "Yv");
    nrn = coef(&tb, "Nr");
    nurn = coef(&tb, "Nur");
    if (verbose())
        for (s = 0; s < vout.nh; s += 60)
            fprintf(stderr, "t %4zu  Nr %+7.3f %%  Nur %+7.3f %%  Nr+Nur %+7.3f %%  Yv %+7.3f %%\n", s,
                    100 * (vout.Nr[s] / nrn - 1), 100 * (vout.Nur[s] / nurn - 1),
                    100 * ((vout.Nr[s] + vout.Nur[s]) / nr1 - 1), 100 * (vout.Yv[s] / yv1 - 1));
    assert_true(vout.kf.n_restart == 0 && vout.kf.ready);
    /* before the change: near the prior (the truth) */
    assert_true(rel(vout.Yv[599], coef(&truth, "Yv")) < 0.06);
    assert_true(rel(vout.Nr[599] + vout.Nur[599], nr0) < 0.15);
    assert_true(vout.ad.n_change >= 1);
    memset(f, 0, sizeof *f);
    for (s = 600; s < 1500; s++) {
        if (rel(vout.Yv[s], yv1) >= 0.05) f->t_yv = s + 1;
        if (rel(vout.Nr[s] + vout.Nur[s], nr1) >= 0.05) f->t_nreff = s + 1;
        if (rel(vout.Nr[s], nrn) >= 0.05) f->t_nr = s + 1;
        if (rel(vout.Nur[s], nurn) >= 0.05) f->t_nur = s + 1;
    }
    for (s = 1500; s < 2100; s++) {
        const double frac = (vout.Nr[s] + vout.Nur[s] - nr0) / (nr1 - nr0);
        if (rel(vout.Yv[s], yv1) > f->wy) f->wy = rel(vout.Yv[s], yv1);
        if (fabs(1 - frac) > f->wn) f->wn = fabs(1 - frac);
        if (rel(vout.Nr[s] + vout.Nur[s], nr1) > f->wn_rel) f->wn_rel = rel(vout.Nr[s] + vout.Nur[s], nr1);
    }
    assert_int_equal(vmm_adapt_model(&m, &vout.ad), VMM_OK);
    f->td1 = tactical_diameter(&tb);
    f->td = tactical_diameter(&m);
    f->nr_end = coef(&m, "Nr") / nrn - 1;
    f->nur_end = coef(&m, "Nur") / nurn - 1;
    if (verbose())
        fprintf(stderr,
                "%s: within 5 %% from t = Y_v %zu, N_r + N_ur %zu, N_r %zu, N_ur %zu s; straight leg: Y_v "
                "within %.2f %%, N_r + N_ur within %.2f %% (change recovered within %.1f %%); end: N_r "
                "%+.1f %%, N_ur %+.1f %%; TD new truth %.4f adapted %.4f (%+.2f %%) prior %.4f\n",
                what, f->t_yv, f->t_nreff, f->t_nr, f->t_nur, 100 * f->wy, 100 * f->wn_rel, 100 * f->wn,
                100 * f->nr_end, 100 * f->nur_end, f->td1, f->td, 100 * (f->td / f->td1 - 1),
                tactical_diameter(&truth));
}

/* The same change, the adaptation fed from the MEASUREMENTS (positions and heading with the
 * demo's noise, no gyro) through the kinematic estimator (vmm_kinfilt_adapt_push), no model in
 * the loop. Measured (double): Y_v within 5 % of the new value from t = 838 s on and within
 * 2.5 % while sailing straight; N_r + N_ur (the small yaw-damping sum, -0.0018 -> -0.0093)
 * 15-28 % short of the new value from 900 s on, i.e. 64-80 % of the change recovered (the
 * errors-in-variables attenuation of the yaw rate differentiated from the noisy heading), and it
 * slides back by about 7 % of the new value over the 10 min straight leg; N_r itself within 5 %
 * from about 1380 s; the 35 deg tactical diameter +3.1 % off the new truth's (the prior's is 75 %
 * off). The asserted bounds are these figures with a margin; the targets (5 % / 2 % / 1 %) are
 * missed for N_r + N_ur and the diameter without a gyro (docs/adaptation.md; with one:
 * test_change_tracking_gyro). */
static void test_change_tracking_meas(void **state)
{
    voy_opts o;
    vmm_adapt_opts ao;
    change_figs f;
    (void)state;
    NEED_DOUBLE();
    voy_default(&o);
    meas_driven(&o, &ao);
    change_voyage_meas(&f, &o, &ao, "change (measurements, no gyro)");
    assert_true(f.t_yv <= 1000);
    assert_true(f.wy < 0.035);
    assert_true(f.wn < 0.45); /* measured 36 % */
    assert_true(rel(f.td, f.td1) < 0.05);
}

/* The same voyage with a yaw-rate gyro among the measurements (a MEMS/FOG rate gyro at 10 Hz,
 * white noise 0.02 deg/s, no bias, the estimator's bias state on as by default; gyro_driven:
 * the quiet-sample test on, the estimator's positions smoothed more). Measured (double): Y_v
 * within 5 % of the new value from t = 860 s on, N_r + N_ur from 1305 s on; on the straight leg
 * Y_v within 1.79 % and N_r + N_ur within 4.52 % of the new value (the 2 % and 5 % targets);
 * N_r and N_ur apart 11-13 % short at the end (their split is weakly determined); the 35 deg
 * tactical diameter +0.33 % off the new truth's (no gyro: +3.1 %). Without the bias state
 * (q_bias 0): 860 s, 1350 s, 1.77 %, 4.54 %, +0.36 %. With a bias: test_change_tracking_gyro_bias.
 * Over six noise seeds and gyro qualities: docs/adaptation.md. */
static void test_change_tracking_gyro(void **state)
{
    voy_opts o;
    vmm_adapt_opts ao;
    change_figs f;
    (void)state;
    NEED_DOUBLE();
    voy_default(&o);
    gyro_driven(&o, &ao);
    change_voyage_meas(&f, &o, &ao, "change (measurements, gyro)");
    assert_true(vout.kf.n_rate > 20000);
    assert_true(f.t_yv <= 900);           /* measured 860 s */
    assert_true(f.t_nreff <= 1400);       /* measured 1305 s */
    assert_true(f.wy < 0.02);             /* the target; measured 1.79 % */
    assert_true(f.wn_rel < 0.05);         /* the target; measured 4.52 % */
    assert_true(rel(f.td, f.td1) < 0.01); /* the target; measured 0.33 % */
}

/* The same voyage, the gyro chain with the split-sample noise compensation (gyro_split_driven):
 * the errors in the variables of N's features (v and r) no longer attenuate the small yaw-damping
 * sum. Measured (double): Y_v within 5 % of the new value from 980 s on, N_r + N_ur from 920 s; on
 * the straight leg Y_v within 1.14 %, N_r + N_ur within 1.24 % (plain chain 4.52 %); the 35 deg
 * tactical diameter +0.57 % off the new truth's. Over twelve seeds (docs/adaptation.md) N_r + N_ur
 * is within 2 % on ten (the plain chain: none), mean 1.51 % against 3.85 %. */
static void test_change_tracking_gyro_split(void **state)
{
    voy_opts o;
    vmm_adapt_opts ao;
    change_figs f;
    (void)state;
    NEED_DOUBLE();
    voy_default(&o);
    gyro_split_driven(&o, &ao);
    change_voyage_meas(&f, &o, &ao, "change (measurements, gyro, split-sample compensation)");
    if (verbose())
        fprintf(
            stderr,
            "split: paired %lu unpaired %lu, compensated %lu, skipped %lu; halves' gyro samples %lu %lu\n",
            vout.ks.n_paired, vout.ks.n_unpaired, vout.ad.n_split, vout.ad.n_split_skip,
            vout.ks.half[0].n_rate, vout.ks.half[1].n_rate);
    /* every block compensated; each half took every other measurement */
    assert_true(vout.ks.n_unpaired == 0 && vout.ks.n_paired > 400);
    assert_true(vout.ad.n_split > 200 && vout.ad.n_split_skip <= 2);
    assert_true(vout.ks.half[0].n_rate > 10000 && vout.ks.half[1].n_rate > 10000);
    assert_true(vout.ks.half[0].n_rate + vout.ks.half[1].n_rate < vout.kf.n_rate + 10);
    assert_true(f.t_yv <= 1000);          /* measured 980 s (the plain chain: 860 s) */
    assert_true(f.t_nreff <= 1000);       /* measured 920 s (the plain chain: 1305 s) */
    assert_true(f.wy < 0.02);             /* the target; measured 1.14 % */
    assert_true(f.wn_rel < 0.02);         /* the target; measured 1.24 % (the plain chain: 4.52 %) */
    assert_true(rel(f.td, f.td1) < 0.01); /* the target; measured 0.57 % */
}

/* The gyro with a bias the estimator does not know: a MEMS gyro's 0.05 deg/s (and 0.01), and a
 * step of the bias at 1200 s (0.05 -> -0.03 deg/s, a temperature jump), on the change voyage of
 * test_change_tracking_gyro. The kinematic estimator's bias state (vmm_kinfilt_opts.q_bias,
 * default 1e-11 rad^2/s^3) takes it out of the yaw rate against the heading. Asserted: with the
 * constant biases every figure of test_change_tracking_gyro; the estimated bias (the newest
 * filtered one, vmm_kinfilt_gyro_bias) within 0.008 deg/s of the true one from 60 s on (its
 * own sd 0.0012 deg/s) and from 120 s after the step. Measured (double): with 0.05 or 0.01 deg/s
 * the figures of the bias-free run (Y_v within 5 % from 860 s, N_r + N_ur from 1305 s; straight
 * leg 1.79 %, 4.52 %; the tactical diameter +0.33 %); the bias within 0.0052 deg/s from 60 s on
 *. The step: followed to 0.008 deg/s in 89 s (0.0036
 * deg/s from 120 s after); its transient, in the manoeuvres, costs the yaw damping (N_r + N_ur
 * on the straight leg 6.8 %, within 5 % only on the leg; not asserted), Y_v 1.80 % and the
 * diameter +0.82 % (asserted 2 %, 1 %). The control: the bias state off (q_bias 0) with the
 * 0.05 deg/s bias: the diameter +3.9 % (asserted > 2 %: the test sees the bias). */
static void test_change_tracking_gyro_bias(void **state)
{
    static const struct {
        double b, t_step, b2;
    } cases[] = {{0.05, -1, 0}, {0.01, -1, 0}, {0.05, 1200, -0.03}};
    voy_opts o;
    vmm_adapt_opts ao;
    change_figs f;
    size_t ci, s;
    (void)state;
    NEED_DOUBLE();
    for (ci = 0; ci < sizeof cases / sizeof cases[0]; ci++) {
        double worst = 0, worst_step = 0;
        size_t t_step_in = 0;
        voy_default(&o);
        gyro_driven(&o, &ao);
        o.gyro_bias = cases[ci].b * VMM_DEG_D;
        o.gyro_bias_t = cases[ci].t_step;
        o.gyro_bias2 = cases[ci].b2 * VMM_DEG_D;
        change_voyage_meas(&f, &o, &ao, "change (measurements, gyro with a bias)");
        assert_true(vout.kf.n_rate > 20000);
        assert_true(f.t_yv <= 900);
        assert_true(f.wy < 0.02);
        assert_true(rel(f.td, f.td1) < 0.01);
        if (cases[ci].t_step < 0) { /* the step's transient costs the yaw damping (below) */
            assert_true(f.t_nreff <= 1400);
            assert_true(f.wn_rel < 0.05);
        }
        /* the bias: converged from 60 s on, the step followed within 120 s */
        for (s = 60; s < vout.nh; s++) {
            const int after = cases[ci].t_step >= 0 && (double)s >= cases[ci].t_step;
            const double err = fabs(vout.Bg[s] - (after ? o.gyro_bias2 : o.gyro_bias)) / VMM_DEG_D;
            assert_true(vout.Bsd[s] > 0 && vout.Bsd[s] < 0.002 * VMM_DEG_D); /* its sd: 0.0012 deg/s */
            if (!after) {
                if (err > worst) worst = err;
            } else {
                if (err >= 0.008) t_step_in = s + 1;
                if ((double)s >= cases[ci].t_step + 120 && err > worst_step) worst_step = err;
            }
        }
        if (verbose())
            fprintf(
                stderr,
                "bias %.3f deg/s: estimate within %.4f deg/s from 60 s on; step to %.3f at %.0f s: within "
                "0.008 deg/s from %zu s, within %.4f deg/s from 120 s after\n",
                cases[ci].b, worst, cases[ci].b2, cases[ci].t_step, t_step_in, worst_step);
        assert_true(worst < 0.008);
        assert_true(worst_step < 0.008);
        if (cases[ci].t_step >= 0) assert_true((double)t_step_in <= cases[ci].t_step + 120);
    }
    /* the control: the same bias, no bias state */
    voy_default(&o);
    gyro_driven(&o, &ao);
    o.gyro_bias = 0.05 * VMM_DEG_D;
    o.kopts.q_bias = 0;
    change_voyage_meas(&f, &o, &ao, "change (measurements, gyro with a bias, no bias state)");
    assert_int_equal(vmm_kinfilt_gyro_bias(&(vmm_real){0}, NULL, &vout.kf), VMM_EINVAL);
    if (verbose()) fprintf(stderr, "no bias state: the diameter %+.2f %%\n", 100 * (f.td / f.td1 - 1));
    assert_true(rel(f.td, f.td1) > 0.02);
}

/* Force discrepancy of two models over the samples of a regression: RMS of (F_a - F_b) over RMS
 * of F_b, per dof, from the accumulated rows (features and labels), as max over dofs. */
static double force_distance(const vmm_model *a, const vmm_model *b, const vmm_invdyn_reg *reg)
{
    /* the Gram matrix holds sum x x^T: RMS(x^T (ta - tb)) = sqrt(d^T G d / n) */
    double worst = 0;
    int d;
    for (d = 0; d < 3; d++) {
        const vmm_lsq *acc = &reg->acc[d];
        const size_t p = acc->p, st = acc->p + acc->nl;
        double dd[VMM_MAX_TERMS], tb[VMM_MAX_TERMS], num = 0, den = 0;
        size_t i, j;
        for (j = 0; j < p; j++) {
            const size_t t = reg->free_idx[d][j];
            dd[j] = (double)vmm_model_coef_c(a, (vmm_dof)d)[t] - (double)vmm_model_coef_c(b, (vmm_dof)d)[t];
            tb[j] = (double)vmm_model_coef_c(b, (vmm_dof)d)[t];
        }
        for (i = 0; i < p; i++)
            for (j = 0; j < p; j++) {
                const double gij = (double)(i <= j ? acc->G[i * st + j] : acc->G[j * st + i]);
                num += dd[i] * gij * dd[j];
                den += tb[i] * gij * tb[j];
            }
        if (sqrt(num / den) > worst) worst = sqrt(num / den);
    }
    return worst;
}

/* No change over 1 h: the adapted model stays within 1 % of the batch regression of the same
 * samples. The real filter chain: the EKF's states (RK4 propagation) on the prior model (the
 * truth; the filter's model is switched by the bridge, not here). Under the sanitizers
 * (VMM_TEST_SAN) a shorter voyage: the same chain and every assertion, over 20 min from the
 * EKF's states (force distance 0.61 % against 0.21 % over the hour), 40 min from the
 * measurements (over 20 min the adapted N_r + N_ur is 1 % or more off the batch's, whose
 * samples are not yet 300 s of memory away from the start); the no-drift bounds from 600 s to
 * the end. The plain suite sails the hour. */
/* meas 0: the EKF's states; 1: the measurements; 2: the measurements with the gyro (0.02 deg/s,
 * the quiet-sample test on, as test_change_tracking_gyro). */
static void no_drift_1h(int meas)
{
    voy_opts o;
    vmm_adapt_opts ao;
    vmm_model m, b;
    vmm_lsq_result res[3];
    double dist, tdb, tda;
    size_t s;
    NEED_DOUBLE();
    load_truth();
    voy_default(&o);
    o.duration = VMM_TEST_SAN ? (meas ? 2400 : 1200) : 3600;
    o.batch = 1;
    o.refresh = 0;
    if (meas == 3) gyro_split_driven(&o, &ao);
    else if (meas == 2) gyro_driven(&o, &ao);
    else if (meas) meas_driven(&o, &ao);
    voyage(&vout, &truth, meas ? &ao : NULL, &o);
    print_counters(meas == 3   ? "1 h (measurements, gyro, split)"
                   : meas == 2 ? "1 h (measurements, gyro)"
                   : meas      ? "1 h (measurements)"
                               : "1 h",
                   &vout);
    assert_int_equal(vmm_adapt_model(&m, &vout.ad), VMM_OK);
    assert_int_equal(vmm_invdyn_reg_solve(&b, res, NULL, &vout.reg, 0), VMM_OK);
    print_model_vs("adapted vs batch", &m, &b);
    dist = force_distance(&m, &b, &vout.reg);
    tdb = tactical_diameter(&b);
    tda = tactical_diameter(&m);
    if (verbose())
        fprintf(stderr, "force distance %.3f %%, TD batch %.4f adapted %.4f truth %.4f\n", 100 * dist, tdb,
                tda, tactical_diameter(&truth));
    assert_true(dist < 0.01);
    assert_true(rel(tda, tdb) < 0.01);
    assert_true(rel(coef(&m, "Yv"), coef(&b, "Yv")) < 0.01);
    assert_true(rel(nr_eff(&m), nr_eff(&b)) < 0.01);
    /* and all along the last 50 min (no drift): Y_v and dN'/dr' within 2 % of the truth */
    if (!meas)
        for (s = 600; s < vout.nh; s++) {
            assert_true(rel(vout.Yv[s], coef(&truth, "Yv")) < 0.02);
            assert_true(rel(vout.Nr[s] + vout.Nur[s], nr_eff(&truth)) < 0.02);
        }
    else {
        double wy = 0, wn = 0;
        for (s = 600; s < vout.nh; s++) {
            if (rel(vout.Yv[s], coef(&truth, "Yv")) > wy) wy = rel(vout.Yv[s], coef(&truth, "Yv"));
            if (rel(vout.Nr[s] + vout.Nur[s], nr_eff(&truth)) > wn)
                wn = rel(vout.Nr[s] + vout.Nur[s], nr_eff(&truth));
        }
        if (verbose())
            fprintf(stderr,
                    "1 h (measurements%s), 600 s on: Y_v within %.2f %%, N_r + N_ur within %.2f %% of the "
                    "truth\n",
                    meas == 3   ? ", gyro, split"
                    : meas == 2 ? ", gyro"
                                : "",
                    100 * wy, 100 * wn);
        /* measured: Y_v 4.5 %, N_r + N_ur 4.2 %; with the gyro 1.05 %, 0.66 % */
        assert_true(wy < (meas >= 2 ? 0.02 : 0.05));
        assert_true(wn < (meas >= 2 ? 0.02 : 0.3));
    }
}

/* The EKF's states (the filter's model the truth: no lean) against the batch. */
static void test_no_drift_1h(void **state)
{
    (void)state;
    no_drift_1h(0);
}

/* The measurements through the kinematic estimator against the batch of the same samples. */
static void test_no_drift_1h_meas(void **state)
{
    (void)state;
    no_drift_1h(1);
}

/* The same with the yaw-rate gyro. */
static void test_no_drift_1h_gyro_split(void **state)
{
    (void)state;
    no_drift_1h(3);
}

static void test_no_drift_1h_gyro(void **state)
{
    (void)state;
    no_drift_1h(2);
}

/* The fault-free reference of the fault tests into vref: 900 s of the voyage o (the batch on, no
 * refresh) with the adaptation's options ao (NULL: the defaults). */
static void fault_free_run(voy_opts *o, const vmm_adapt_opts *ao)
{
    o->duration = 900;
    o->batch = 1;
    o->refresh = 0;
    voyage(&vref, &truth, ao, o);
}

/* The measurement faults of the fault tests: 1 % outliers (1 m position, 1 deg heading), 2 %
 * dropped samples, 1 % NaN elements. */
static void measurement_faults(voy_opts *o)
{
    o->outlier_p = 0.01;
    o->outlier_m = 1.0;
    o->drop_p = 0.02;
    o->nan_p = 0.01;
}

/* The adapted models of the faulty run (vout) into m and of the fault-free one (vref) into mref,
 * their force distances to the truth over vref's regressors into dist and dref. */
static void fault_distances(vmm_model *m, vmm_model *mref, double *dist, double *dref)
{
    assert_int_equal(vmm_adapt_model(m, &vout.ad), VMM_OK);
    assert_int_equal(vmm_adapt_model(mref, &vref.ad), VMM_OK);
    *dist = force_distance(m, &truth, &vref.reg);
    *dref = force_distance(mref, &truth, &vref.reg);
}

/* Faults: outliers (1 m position, 1 deg heading) and NaN elements in the measurements, dropped
 * samples, and spikes (0.2 m/s in v) and NaNs in the pushed states: the adapted model stays as
 * close to the truth as the fault-free run's (forces within 2.5 %; that run: 1.7 %), its tactical
 * diameter within 1 %; without the gate the same faults corrupt it. */
static void test_faults(void **state)
{
    voy_opts o;
    vmm_model m, mref;
    double dist, dref;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    voy_default(&o);
    fault_free_run(&o, NULL);
    measurement_faults(&o);
    o.st_spike_p = 0.005;
    o.st_spike = 0.2;
    o.st_nan_p = 0.005;
    o.batch = 0;
    voyage(&vout, &truth, NULL, &o);
    print_counters("faults", &vout);
    assert_true(vout.ad.n_gated > 0);
    assert_true(vout.ad.blk.n_restart > 0);
    assert_true(vout.ekf_rejected > 0);
    fault_distances(&m, &mref, &dist, &dref);
    if (verbose())
        fprintf(stderr,
                "faults: force distance to the truth %.3f %% (fault-free run %.3f %%), TD %.4f truth %.4f\n",
                100 * dist, 100 * dref, tactical_diameter(&m), tactical_diameter(&truth));
    assert_true(dist < 0.025); /* the fault-free run: 1.7 % (the scatter of 300 s of memory) */
    assert_true(rel(tactical_diameter(&m), tactical_diameter(&truth)) < 0.01);
    /* the same faults without the gate and the change test: the model is corrupted */
    {
        vmm_adapt_opts ao;
        vmm_model mb;
        assert_int_equal(vmm_adapt_default_opts(&ao), VMM_OK);
        ao.gate = 0;
        ao.change_run = 0;
        voyage(&vout, &truth, &ao, &o);
        print_counters("faults, no gate", &vout);
        assert_int_equal(vmm_adapt_model(&mb, &vout.ad), VMM_OK);
        if (verbose())
            fprintf(stderr, "faults, no gate: force distance to the truth %.3f %%\n",
                    100 * force_distance(&mb, &truth, &vref.reg));
        assert_true(force_distance(&mb, &truth, &vref.reg) > 2 * dist);
    }
}

/* The faults of test_faults in the measurements only (outliers, dropouts, NaN elements), through
 * the kinematic estimator: its gate takes the outliers, a dropout is predicted over; the adapted
 * model stays as close to the truth as the fault-free measurement-driven run's. */
static void faults_meas(int gyro)
{
    voy_opts o;
    vmm_adapt_opts ao;
    vmm_model m, mref;
    double dist, dref;
    NEED_DOUBLE();
    load_truth();
    voy_default(&o);
    if (gyro == 2) gyro_split_driven(&o, &ao);
    else if (gyro) gyro_driven(&o, &ao);
    else meas_driven(&o, &ao);
    fault_free_run(&o, &ao);
    measurement_faults(&o);
    if (gyro) {
        o.gyro_nan_p = 0.02;
        o.gyro_out = 1.0 * VMM_DEG_D; /* 1 deg/s, with the position outliers' probability */
    }
    o.batch = 0;
    voyage(&vout, &truth, &ao, &o);
    print_counters(gyro == 2 ? "faults (measurements, gyro, split)"
                   : gyro    ? "faults (measurements, gyro)"
                             : "faults (measurements)",
                   &vout);
    assert_true(vout.kf.n_gated > 0);
    assert_true(vout.kf.n_missing > 0);
    if (gyro == 2) /* the halves gate their own outliers; the faults do not unpair the blocks */
        assert_true(vout.ks.half[0].n_gated > 0 && vout.ks.half[1].n_gated > 0 && vout.ks.n_unpaired == 0);
    fault_distances(&m, &mref, &dist, &dref);
    if (verbose())
        fprintf(
            stderr,
            "faults (measurements%s): kf gated %lu missing %lu restart %lu rate %lu; force distance to the "
            "truth %.3f %% (fault-free %.3f %%), TD %.4f truth %.4f\n",
            gyro == 2 ? ", gyro, split"
            : gyro    ? ", gyro"
                      : "",
            vout.kf.n_gated, vout.kf.n_missing, vout.kf.n_restart, vout.kf.n_rate, 100 * dist, 100 * dref,
            tactical_diameter(&m), tactical_diameter(&truth));
    assert_true(dist < 1.5 * dref + 0.005);
    assert_true(rel(tactical_diameter(&m), tactical_diameter(&truth)) < 0.01);
    /* the same faults with the estimator's gate off: the outliers reach the adaptation */
    o.kopts.gate = 0;
    voyage(&vout, &truth, &ao, &o);
    assert_int_equal(vmm_adapt_model(&m, &vout.ad), VMM_OK);
    if (verbose())
        fprintf(stderr,
                "faults (measurements%s), no kinematic gate: force distance %.3f %%, adaptation gated %lu\n",
                gyro == 2 ? ", gyro, split"
                : gyro    ? ", gyro"
                          : "",
                100 * force_distance(&m, &truth, &vref.reg), vout.ad.n_gated);
    assert_true(force_distance(&m, &truth, &vref.reg) > 2 * dist); /* measured 3.6 % */
}

static void test_faults_meas(void **state)
{
    (void)state;
    faults_meas(0);
}

/* The same with the gyro, and gyro faults: 2 % NaN samples, 1 deg/s outliers (1 %). */
static void test_faults_gyro_split(void **state)
{
    (void)state;
    faults_meas(2);
}

static void test_faults_gyro(void **state)
{
    (void)state;
    faults_meas(1);
}

/* The exact trajectory of test_kinfilt_exact: x0 = vx t + ax t^2 / 2, y0 = vy t + ay t^2 / 2,
 * psi = p0 + r t (SI). */
typedef struct exact_traj {
    double ax, vx, ay, vy, r, p0;
} exact_traj;

/* Its measurements z[VMM_KINFILT_NZ] at t [s]: the positions and the heading, and the yaw rate
 * with a gyro (gyro 1; 0: NaN, none). */
static void exact_meas(vmm_real *z, const exact_traj *e, double t, int gyro)
{
    z[0] = (vmm_real)(e->vx * t + 0.5 * e->ax * t * t);
    z[1] = (vmm_real)(e->vy * t + 0.5 * e->ay * t * t);
    z[2] = (vmm_real)(e->p0 + e->r * t);
    z[VMM_KINFILT_Z_R] = gyro ? (vmm_real)e->r : (vmm_real)NAN;
}

/* The kinematic estimator against an exact reference: earth-frame positions quadratic in t and a
 * heading linear in t are in the constant-acceleration model, so with noise-free measurements
 * the filter and the smoother reproduce them (up to the start-up transient, gone after many
 * samples): u, v, r and their derivatives from the analytic trajectory. Then the restarts, the
 * gate and the errors. */
static void test_kinfilt_exact(void **state)
{
    static vmm_kinfilt kf;
    vmm_kinfilt_opts ko;
    vmm_controls c = {0.1, 5, 0};
    vmm_real z[VMM_KINFILT_NZ], x[VMM_NX], a[3], ts;
    vmm_controls cs;
    const double ax = 0.02, vx = 1.0, ay = -0.01, vy = 0.3, r = 0.05, p0 = 0.4;
    const exact_traj e = {ax, vx, ay, vy, r, p0};
    size_t k;
    (void)state;
    assert_int_equal(vmm_kinfilt_default_opts(&ko), VMM_OK);
    ko.lag = 20;
    assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_OK);
    for (k = 0; k < 2000; k++) {
        const double t = 0.1 * (double)k;
        exact_meas(z, &e, t, 0);
        c.delta = (vmm_real)(0.001 * (double)k);
        assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)t, z, &c), VMM_OK);
        assert_int_equal(kf.ready, k >= 20);
    }
    assert_int_equal(vmm_kinfilt_smoothed(&ts, x, a, &cs, &kf), VMM_OK);
    {
        const double t = 0.1 * 1979, xd = vx + ax * t, yd = vy + ay * t, psi = p0 + r * t;
        const double u = xd * cos(psi) + yd * sin(psi), v = -xd * sin(psi) + yd * cos(psi);
        const double tol = VMM_TOL(1e-6, 2e-3);
        assert_close((double)ts, t, 0, 1e-3);
        assert_close((double)x[VMM_PSI], psi, 0, tol * 10);
        assert_close((double)x[VMM_U], u, 0, tol);
        assert_close((double)x[VMM_V], v, 0, tol);
        assert_close((double)x[VMM_R], r, 0, tol);
        assert_close((double)a[0], ax * cos(psi) + ay * sin(psi) + r * v, 0, tol);
        assert_close((double)a[1], -ax * sin(psi) + ay * cos(psi) - r * u, 0, tol);
        assert_close((double)a[2], 0, 0, tol);
        assert_true(cs.delta == (vmm_real)(0.001 * 1979));
    }
    assert_true(kf.n_gated == 0 && kf.n_missing == 0 && kf.n_restart == 0);
    /* an outlier is gated, a NaN component missing, both leave the others updated */
    z[0] += 1;
    z[1] = NAN;
    assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)200.0, z, &c), VMM_OK);
    assert_true(kf.n_gated == 1 && kf.n_missing == 1);
    /* time backwards and a gap restart it, not ready until the ring is full again */
    assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)100.0, z, &c), VMM_OK);
    assert_true(kf.n_restart == 1 && kf.n == 0 && !kf.ready);
    z[1] = 0;
    assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)100.0, z, &c), VMM_OK);
    assert_true(kf.n == 1);
    assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)105.0, z, &c), VMM_OK);
    assert_true(kf.n_restart == 2 && kf.n == 1);
    assert_int_equal(vmm_kinfilt_smoothed(&ts, x, a, &cs, &kf), VMM_EINVAL);
    /* the yaw rate measured too (a gyro, exact): the same trajectory, the rate row used, the
       smoothed r and psi as exact; a gyro outlier is gated, the rest of the sample used */
    assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_OK);
    for (k = 0; k < 600; k++) {
        const double t = 0.1 * (double)k;
        exact_meas(z, &e, t, 1);
        assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)t, z, &c), VMM_OK);
    }
    assert_true(kf.n_rate == 599 && kf.n_gated == 0); /* the first sample starts the filter */
    assert_int_equal(vmm_kinfilt_smoothed(&ts, x, a, &cs, &kf), VMM_OK);
    assert_close((double)x[VMM_R], r, 0, VMM_TOL(1e-9, 1e-4));
    assert_close((double)x[VMM_PSI], p0 + r * (double)ts, 0, VMM_TOL(1e-8, 2e-3));
    z[0] = (vmm_real)(vx * 60.0 + 0.5 * ax * 3600.0);
    z[1] = (vmm_real)(vy * 60.0 + 0.5 * ay * 3600.0);
    z[2] = (vmm_real)(p0 + r * 60.0);
    z[VMM_KINFILT_Z_R] = (vmm_real)(r + 0.1);
    assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)60.0, z, &c), VMM_OK);
    assert_true(kf.n_rate == 599 && kf.n_gated == 1);
    /* a gyro bias (0.2 deg/s, exact otherwise): the bias state (the default) estimates it, the
       smoothed r is the true rate; the bias outlives a restart; without the bias state the
       smoothed r is the biased gyro's (10 sigma_r off) and the heading, which then disagrees, is
       refused by the gate */
    {
        const double bias = 0.2 * VMM_DEG_D;
        vmm_real b, sd;
        int off;
        for (off = 0; off < 2; off++) {
            ko.q_bias = off ? 0 : VMM_KINFILT_Q_BIAS;
            assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_OK);
            assert_int_equal(vmm_kinfilt_gyro_bias(&b, &sd, &kf), VMM_EINVAL); /* not started */
            for (k = 0; k < 1200; k++) {
                const double t = 0.1 * (double)k;
                exact_meas(z, &e, t, 1);
                z[VMM_KINFILT_Z_R] += (vmm_real)bias;
                assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)t, z, &c), VMM_OK);
            }
            assert_int_equal(vmm_kinfilt_smoothed(&ts, x, a, &cs, &kf), VMM_OK);
            if (off) {
                assert_int_equal(vmm_kinfilt_gyro_bias(&b, &sd, &kf), VMM_EINVAL);
                assert_close((double)x[VMM_R] - r, bias, 0, 0.01 * bias); /* the bias enters r */
                assert_true(kf.n_gated > 1000); /* and the heading then disagrees: refused */
                continue;
            }
            assert_true(kf.n_rate == 1199 && kf.n_gated == 0);
            assert_close((double)x[VMM_R], r, 0, VMM_TOL(1e-6, 1e-4));
            assert_int_equal(vmm_kinfilt_gyro_bias(&b, &sd, &kf), VMM_OK);
            assert_close((double)b, bias, 0, VMM_TOL(1e-6, 1e-4));
            assert_true(sd > 0 && (double)sd < 0.01 * VMM_DEG_D);
            /* a restart (a gap) keeps the bias */
            exact_meas(z, &e, 130.0, 1);
            assert_int_equal(vmm_kinfilt_step(&kf, (vmm_real)130.0, z, &c), VMM_OK);
            assert_true(kf.n_restart == 1 && kf.n == 1);
            assert_int_equal(vmm_kinfilt_gyro_bias(&b, NULL, &kf), VMM_OK);
            assert_close((double)b, bias, 0, VMM_TOL(1e-6, 1e-4));
        }
        ko.q_bias = VMM_KINFILT_Q_BIAS;
        assert_int_equal(vmm_kinfilt_gyro_bias(NULL, &sd, &kf), VMM_EINVAL);
        assert_int_equal(vmm_kinfilt_gyro_bias(&b, &sd, NULL), VMM_EINVAL);
        ko.q_bias = -1e-12;
        assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_EINVAL);
        ko.q_bias = (vmm_real)NAN;
        assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_EINVAL);
        ko.q_bias = VMM_KINFILT_Q_BIAS;
        ko.sigma_bias = 0;
        assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_EINVAL);
        ko.sigma_bias = (vmm_real)(0.5 * VMM_DEG_D);
    }
    ko.sigma_r = 0;
    assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_EINVAL);
    ko.sigma_r = (vmm_real)(0.02 * VMM_DEG_D);
    /* errors */
    assert_int_equal(vmm_kinfilt_step(NULL, 0, z, &c), VMM_EINVAL);
    assert_int_equal(vmm_kinfilt_step(&kf, 0, NULL, &c), VMM_EINVAL);
    ko.lag = VMM_KINFILT_MAX_LAG + 1;
    assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_EINVAL);
    ko.lag = 10;
    ko.q_psi = 0;
    assert_int_equal(vmm_kinfilt_init(&kf, &ko), VMM_EINVAL);
    assert_int_equal(vmm_kinfilt_init(&kf, NULL), VMM_OK);
    assert_int_equal(vmm_kinfilt_adapt_push(NULL, &kf, 0, z, &c), VMM_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_reference),
        cmocka_unit_test(test_batch_equivalence),
        cmocka_unit_test(test_split_batch_equivalence),
        cmocka_unit_test(test_split_errors),
        cmocka_unit_test(test_kinsplit_restarts),
        cmocka_unit_test(test_prior_check),
        cmocka_unit_test(test_errors_and_options),
        cmocka_unit_test(test_band_gate_resets),
        cmocka_unit_test(test_change_tracking),
        cmocka_unit_test(test_change_tracking_meas),
        cmocka_unit_test(test_change_tracking_gyro),
        cmocka_unit_test(test_change_tracking_gyro_split),
        cmocka_unit_test(test_change_tracking_gyro_bias),
        cmocka_unit_test(test_no_drift_1h),
        cmocka_unit_test(test_no_drift_1h_meas),
        cmocka_unit_test(test_no_drift_1h_gyro),
        cmocka_unit_test(test_no_drift_1h_gyro_split),
        cmocka_unit_test(test_faults),
        cmocka_unit_test(test_faults_meas),
        cmocka_unit_test(test_faults_gyro),
        cmocka_unit_test(test_faults_gyro_split),
        cmocka_unit_test(test_kinfilt_exact),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
