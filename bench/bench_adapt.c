/* bench/bench_adapt.c -- the online adaptation's costs with the wPCC MAVMM (data/wpcc.ship,
 * data/wpcc_mavmm.params) on a simulated 20/20 zigzag at 100 Hz, 50 s (tests/zigzag_sim.h).
 * Prints `name value unit` lines (the best of 20 passes over the run):
 *   adapt_push_ns         one vmm_adapt_push of a state (the block integration: the regression
 *                         rows of the state once or twice, plus one RLS step per closed block of
 *                         101 states, i.e. 1 s; the per-sample average)
 *   adapt_update_ns       one vmm_adapt_update (the rows of a state with its accelerations and
 *                         one directional-forgetting RLS step in X, Y and N)
 *   adapt_update_rows_ns  one vmm_adapt_update_rows (the RLS step alone, rows given)
 *   adapt_state_bytes     sizeof(vmm_adapt)
 *   kinfilt_step_ns       one vmm_kinfilt_step (three white-jerk Kalman filters, their RTS gains)
 *   kinfilt_step_gyro_ns  the same with a measured yaw rate (the heading axis's second update)
 *   kinfilt_smoothed_ns   one vmm_kinfilt_smoothed (the RTS backward pass over the 30-sample lag)
 *   kinfilt_adapt_push_ns one vmm_kinfilt_adapt_push (both and the adaptation's push, 51-sample blocks)
 *   kinfilt_adapt_push_gyro_ns  the same with a gyro's yaw rate and the settings used with one
 *                         (q_pos 3e-5, lag 50: a longer backward pass; the gyro's bias estimated)
 *   kinfilt_adapt_push_gyro_nobias_ns  the same without the gyro-bias state (q_bias 0)
 *   kinfilt_state_bytes   sizeof(vmm_kinfilt)
 *   kinsplit_adapt_push_gyro_ns  vmm_kinsplit_adapt_push with the gyro (the full-rate estimator, the
 *                         two half-rate ones, three blocks and the compensated update)
 *   kinsplit_over_kinfilt_gyro  its ratio to kinfilt_adapt_push_gyro_ns (the same run)
 *   kinsplit_state_bytes  sizeof(vmm_kinsplit) (on top of the estimator and the adaptation)
 * Instruction counts (callgrind) and the M4F estimates come from bench/cross_steps.c
 * (adapt_push_*, adapt_update_*: make bench via mk/cross.mk). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

#include "vmm/adapt.h"
#include "vmm/kinfilt.h"
#include "vmm/kinsplit.h"
#include "vmm/host/io.h"
#include "../tests/zigzag_sim.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static volatile double sink;
static vmm_adapt ad, ad0;
static vmm_kinfilt kf;
static vmm_kinsplit ks;
static vmm_real rows_feat[3][VMM_MAX_TERMS], rows_lab[3][VMM_LSQ_MAX_LABELS];

/* The measurements z[VMM_KINFILT_NZ] of sample k: the truth's positions and heading, and with a
 * gyro (gyro 1) its yaw rate, else NaN (no gyro). */
static void truth_meas(vmm_real *z, const zz_run *r, size_t k, int gyro)
{
    z[0] = (vmm_real)r->xt[VMM_NX * k + VMM_X0];
    z[1] = (vmm_real)r->xt[VMM_NX * k + VMM_Y0];
    z[2] = (vmm_real)r->xt[VMM_NX * k + VMM_PSI];
    z[VMM_KINFILT_Z_R] = gyro ? (vmm_real)r->xt[VMM_NX * k + VMM_R] : (vmm_real)NAN;
}

/* One pass of vmm_kinfilt_adapt_push (kf into ad, both initialised; split: vmm_kinsplit_adapt_push
 * with ks) over the run's truth measurements (truth_meas, gyro 0 or 1): the seconds per sample. */
static double chain_seconds(const zz_run *r, int gyro, int split)
{
    size_t k;
    double t0 = now();
    for (k = 0; k < r->n; k++) {
        vmm_real z[VMM_KINFILT_NZ];
        truth_meas(z, r, k, gyro);
        if (split) (void)vmm_kinsplit_adapt_push(&ad, &kf, &ks, (vmm_real)r->t[k], z, &r->c[k]);
        else (void)vmm_kinfilt_adapt_push(&ad, &kf, (vmm_real)r->t[k], z, &r->c[k]);
    }
    return (now() - t0) / (double)r->n;
}

/* The best of 20 chains (chain_seconds with the gyro; split as there) with the estimator's
 * settings for a gyro (q_pos 3e-5, lag 50) and q_bias (< 0: its default); -1 when an init fails. */
static double gyro_chain_best(const zz_run *r, const vmm_system *sys, const vmm_adapt_opts *om, double q_bias,
                              int split)
{
    double best = 1e30, t;
    int rep;
    for (rep = 0; rep < 20; rep++) {
        vmm_kinfilt_opts ko;
        vmm_kinfilt_default_opts(&ko);
        ko.q_pos = VMM_R(3e-5);
        ko.lag = 50;
        if (q_bias >= 0) ko.q_bias = (vmm_real)q_bias;
        if (vmm_adapt_init(&ad, sys, om) != VMM_OK || vmm_kinfilt_init(&kf, &ko) != VMM_OK ||
            vmm_kinsplit_init(&ks, &ko) != VMM_OK)
            return -1;
        t = chain_seconds(r, 1, split);
        if (t < best) best = t;
    }
    return best;
}

int main(void)
{
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_err err = VMM_ERR_INIT;
    vmm_adapt_opts o;
    zz_opts zo;
    zz_run r;
    size_t k, n;
    int rep;
    double t0, best;

    if (vmm_ship_read(&ship, "data/wpcc.ship", &err) ||
        vmm_params_read(&model, &ship, "data/wpcc_mavmm.params", &err)) {
        fprintf(stderr, "bench_adapt: %s\n", err.msg);
        return 1;
    }
    if (vmm_system_init(&sys, &ship, &model, VMM_THRUST_GIVEN) != VMM_OK) return 1;
    zz_default(&zo);
    if (zz_sim(&r, &sys, &zo)) return 1;
    n = r.n;
    vmm_adapt_default_opts(&o);
    o.block = 101;
    o.n_warm = 1;
    if (vmm_adapt_init(&ad0, &sys, &o) != VMM_OK) return 1;

    /* push: every truth state with its controls (held from it on) */
    best = 1e30;
    for (rep = 0; rep < 20; rep++) {
        ad = ad0;
        t0 = now();
        for (k = 0; k < n; k++) {
            vmm_real x[VMM_NX];
            int i;
            for (i = 0; i < VMM_NX; i++) x[i] = (vmm_real)r.xt[VMM_NX * k + (size_t)i];
            (void)vmm_adapt_push(&ad, (vmm_real)r.t[k], x, &r.c[k]);
        }
        t0 = (now() - t0) / (double)n;
        if (t0 < best) best = t0;
        sink = (double)ad.dof[2].theta[0];
    }
    printf("adapt_push_ns %.1f ns\n", best * 1e9);
    if (ad.n_used < 10) {
        fprintf(stderr, "bench_adapt: only %lu blocks used\n", ad.n_used);
        return 1;
    }
    for (k = 0; k < 3; k++) {
        memcpy(rows_feat[k], ad.blk.sfeat[k], sizeof rows_feat[k]);
        memcpy(rows_lab[k], ad.blk.slab[k], sizeof rows_lab[k]);
    }

    /* update: truth states with their true accelerations */
    best = 1e30;
    for (rep = 0; rep < 20; rep++) {
        ad = ad0;
        t0 = now();
        for (k = 0; k < n; k++) {
            vmm_real x[VMM_NX], a[3];
            int i;
            for (i = 0; i < VMM_NX; i++) x[i] = (vmm_real)r.xt[VMM_NX * k + (size_t)i];
            for (i = 0; i < 3; i++) a[i] = (vmm_real)r.acct[3 * k + (size_t)i];
            (void)vmm_adapt_update(&ad, x, a, &r.c[k], (vmm_real)zo.h);
        }
        t0 = (now() - t0) / (double)n;
        if (t0 < best) best = t0;
        sink = (double)ad.dof[2].theta[0];
    }
    printf("adapt_update_ns %.1f ns\n", best * 1e9);

    /* the RLS step alone on one block's rows */
    best = 1e30;
    for (rep = 0; rep < 20; rep++) {
        ad = ad0;
        t0 = now();
        for (k = 0; k < n; k++)
            (void)vmm_adapt_update_rows(&ad, (const vmm_real(*)[VMM_MAX_TERMS])rows_feat,
                                        (const vmm_real(*)[VMM_LSQ_MAX_LABELS])rows_lab, VMM_R(1.0));
        t0 = (now() - t0) / (double)n;
        if (t0 < best) best = t0;
        sink = (double)ad.dof[2].theta[0];
    }
    printf("adapt_update_rows_ns %.1f ns\n", best * 1e9);
    printf("adapt_state_bytes %zu bytes\n", sizeof(vmm_adapt));

    /* the kinematic estimator on the measured positions and heading (the truth's here) */
    {
        double bs = 1e30, bm = 1e30, bp = 1e30;
        vmm_adapt_opts om;
        vmm_adapt_default_opts(&om);
        om.block = 51;
        for (rep = 0; rep < 20; rep++) {
            double ts_sum = 0;
            vmm_kinfilt_init(&kf, NULL);
            for (k = 0; k < n; k++) {
                vmm_real z[VMM_KINFILT_NZ], ts, xs[VMM_NX];
                double t1;
                truth_meas(z, &r, k, 0);
                t0 = now();
                (void)vmm_kinfilt_step(&kf, (vmm_real)r.t[k], z, &r.c[k]);
                t1 = now();
                ts_sum += t1 - t0;
                if (kf.ready) {
                    (void)vmm_kinfilt_smoothed(&ts, xs, NULL, NULL, &kf);
                    t0 = now() - t1;
                    if (t0 < bm) bm = t0;
                    sink = (double)xs[VMM_U];
                }
            }
            ts_sum /= (double)n;
            if (ts_sum < bs) bs = ts_sum;
            if (vmm_adapt_init(&ad, &sys, &om) != VMM_OK) return 1;
            vmm_kinfilt_init(&kf, NULL);
            t0 = chain_seconds(&r, 0, 0);
            if (t0 < bp) bp = t0;
        }
        printf("kinfilt_step_ns %.1f ns\n", bs * 1e9);
        /* the same with a gyro's yaw rate (the truth's) among the measurements */
        bs = 1e30;
        for (rep = 0; rep < 20; rep++) {
            vmm_kinfilt_init(&kf, NULL);
            t0 = now();
            for (k = 0; k < n; k++) {
                vmm_real z[VMM_KINFILT_NZ];
                truth_meas(z, &r, k, 1);
                (void)vmm_kinfilt_step(&kf, (vmm_real)r.t[k], z, &r.c[k]);
            }
            t0 = (now() - t0) / (double)n;
            if (t0 < bs) bs = t0;
        }
        printf("kinfilt_step_gyro_ns %.1f ns\n", bs * 1e9);
        printf("kinfilt_smoothed_ns %.1f ns\n", bm * 1e9);
        printf("kinfilt_adapt_push_ns %.1f ns\n", bp * 1e9);
        /* the chain with the gyro and the settings used with one; then the same without the
           gyro-bias state (q_bias 0: the yaw rate taken as measured) */
        if ((bp = gyro_chain_best(&r, &sys, &om, -1, 0)) < 0) return 1;
        printf("kinfilt_adapt_push_gyro_ns %.1f ns\n", bp * 1e9);
        {
            const double bg = bp;
            if ((bp = gyro_chain_best(&r, &sys, &om, -1, 1)) < 0) return 1;
            printf("kinsplit_adapt_push_gyro_ns %.1f ns\n", bp * 1e9);
            printf("kinsplit_over_kinfilt_gyro %.2f\n", bp / bg);
        }
        if ((bp = gyro_chain_best(&r, &sys, &om, 0, 0)) < 0) return 1;
        printf("kinfilt_adapt_push_gyro_nobias_ns %.1f ns\n", bp * 1e9);
        printf("kinfilt_state_bytes %zu bytes\n", sizeof(vmm_kinfilt));
        printf("kinsplit_state_bytes %zu bytes\n", sizeof(vmm_kinsplit));
    }
    zz_free(&r);
    return 0;
}
