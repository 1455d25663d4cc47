/* bench/bench_ekf.c -- EKF and RTS costs with the wPCC MAVMM (data/wpcc.ship,
 * data/wpcc_mavmm.params) on a simulated 20/20 zigzag at 100 Hz, 50 s (5001 samples).
 * Prints `name value unit` lines:
 *   ekf_step_ns        one vmm_ekf_step (Euler predict + 3-row update) incl. the model f + Jacobian
 *   ekf_step_rk4_ns    the same with RK4 propagation (4 f + Jacobian evaluations)
 *   ekf_predict_ns     vmm_ekf_predict alone (Euler)
 *   ekf_update_ns      vmm_ekf_update alone (3 rows)
 *   model_f_jac_ns     vmm_system_f with the Jacobian (the part of a step that is the model's)
 *   rts_step_ns        one vmm_rts_step
 *   naive_ekf_step_ns, naive_rts_step_ns   the dense reference of bench/naive_kf.h (Joseph EKF
 *                      + RTS over 6x6 loops, -O2) on the same run, timed interleaved with the two
 *                      above (30 passes, each timed in chunks of 100 steps, the best of each chunk)
 *   ekf_step_kept_ns   one vmm_ekf_step_keep (predict + update) keeping x-, P-, A, x+, P+ for
 *                      the smoother (as the naive does)
 *   ekf_rts_over_naive (ekf_step_kept_ns + rts_step_ns) / (naive_ekf_step_ns + naive_rts_step_ns)
 *   naive_max_abs_diff_x, naive_max_abs_diff_xs  agreement of the filtered / smoothed states
 *   filter_run_us_per_sample   vmm_filter_run (EKF + RTS + accelerations, allocation included)
 *   lowpass_run_us_per_sample  vmm_lowpass_run at 2 Hz
 *   filter_stream_lag0_us_per_sample, filter_stream_lag1_us_per_sample   the streaming filter
 *                      (vmm_filter_stream_*, output discarded) at lag 0 and 1 s (a window of 100
 *                      samples)
 *   fixlag_ns_per_window_sample  (lag1 - lag0) / 100: one gain application per window sample
 *                      and output sample
 * Usage: bench_ekf [--write-run FILE]  (also writes the run used, for bench/peers) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

#include "vmm/ekf.h"
#include "vmm/rts.h"
#include "vmm/host/filter.h"
#include "vmm/host/lowpass.h"
#include "vmm/host/io.h"
#include "vmm/host/run.h"
#include "../tests/zigzag_sim.h"
#include "naive_kf.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static volatile double sink;

static int discard_out(void *user, const vmm_filter_out *o, vmm_err *err)
{
    (void)user;
    (void)err;
    sink = (double)o->x[0];
    return 0;
}

#define CH  100 /* steps per timed chunk */
#define NCH 64  /* chunks: runs up to NCH * CH + 1 samples */

int main(int argc, char **argv)
{
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_err err;
    zz_opts o;
    zz_run r;
    vmm_filter_settings s;
    vmm_filter_result res;
    vmm_real Q[9], R[9], P0[36], x0[6];
    vmm_ekf ekf, ekf0;
    size_t k, n;
    int rep;
    double t0, best;
    const char *write_path = argc > 2 && !strcmp(argv[1], "--write-run") ? argv[2] : NULL;

    if (vmm_ship_read(&ship, "data/wpcc.ship", &err) ||
        vmm_params_read(&model, &ship, "data/wpcc_mavmm.params", &err)) {
        fprintf(stderr, "bench_ekf: %s\n", err.msg);
        return 1;
    }
    if (vmm_system_init(&sys, &ship, &model, VMM_THRUST_GIVEN) != VMM_OK) return 1;
    zz_default(&o);
    if (zz_sim(&r, &sys, &o)) return 1;
    n = r.n;
    if (write_path) {
        vmm_run run;
        vmm_run_init(&run);
        vmm_run_add_col(&run, "time");
        vmm_run_add_col(&run, "x0");
        vmm_run_add_col(&run, "y0");
        vmm_run_add_col(&run, "psi");
        vmm_run_add_col(&run, "delta");
        vmm_run_add_col(&run, "thrust");
        for (k = 0; k < n; k++) {
            double row[6] = {r.t[k],         r.z[3 * k],           r.z[3 * k + 1],
                             r.z[3 * k + 2], (double)r.c[k].delta, (double)r.c[k].thrust};
            vmm_run_append(&run, row);
        }
        if (vmm_run_write(&run, write_path, &err)) {
            fprintf(stderr, "bench_ekf: %s\n", err.msg);
            return 1;
        }
        vmm_run_free(&run);
    }
    vmm_filter_settings_default(&s);
    vmm_filter_covariances(Q, R, P0, &s, 0.01);
    for (k = 0; k < 6; k++) x0[k] = (vmm_real)r.xt[k];
    vmm_ekf_init(&ekf0, x0, P0, Q, R);

    /* EKF step, Euler and RK4: the best of 20 passes over the run */
    {
        int mode;
        for (mode = 0; mode < 2; mode++) {
            best = 1e30;
            for (rep = 0; rep < 20; rep++) {
                ekf = ekf0;
                ekf.prop = mode ? VMM_EKF_RK4 : VMM_EKF_EULER;
                t0 = now();
                for (k = 1; k < n; k++) {
                    vmm_real z[3] = {(vmm_real)r.z[3 * k], (vmm_real)r.z[3 * k + 1],
                                     (vmm_real)r.z[3 * k + 2]};
                    vmm_ekf_step(&ekf, vmm_system_f, &sys, &r.c[k - 1], (vmm_real)0.01, z, 7, NULL);
                }
                t0 = (now() - t0) / (double)(n - 1);
                if (t0 < best) best = t0;
                sink = (double)ekf.x[0];
            }
            printf("%s %.1f ns\n", mode ? "ekf_step_rk4_ns" : "ekf_step_ns", best * 1e9);
        }
    }
    /* predict / update / model separately */
    {
        double bp = 1e30, bu = 1e30, bf = 1e30;
        vmm_real xd[6], J[36];
        for (rep = 0; rep < 20; rep++) {
            double tp = 0, tu = 0, tf;
            ekf = ekf0;
            for (k = 1; k < n; k++) {
                vmm_real z[3] = {(vmm_real)r.z[3 * k], (vmm_real)r.z[3 * k + 1], (vmm_real)r.z[3 * k + 2]};
                double a = now(), b, c;
                vmm_ekf_predict(&ekf, vmm_system_f, &sys, &r.c[k - 1], (vmm_real)0.01, NULL);
                b = now();
                vmm_ekf_update(&ekf, z, 7);
                c = now();
                tp += b - a;
                tu += c - b;
            }
            tf = now();
            for (k = 0; k < n; k++) {
                vmm_real xx[6];
                size_t i;
                for (i = 0; i < VMM_NX; i++) xx[i] = (vmm_real)VMM_STATE_AT(r.xt, k)[i];
                vmm_system_f(&sys, xd, J, xx, &r.c[k]);
                sink = (double)J[22];
            }
            tf = now() - tf;
            if (tp < bp) bp = tp;
            if (tu < bu) bu = tu;
            if (tf < bf) bf = tf;
        }
        /* the timer calls (~20 ns each) are inside tp, tu: reported as measured */
        printf("ekf_predict_ns %.1f ns\n", bp / (double)(n - 1) * 1e9);
        printf("ekf_update_ns %.1f ns\n", bu / (double)(n - 1) * 1e9);
        printf("model_f_jac_ns %.1f ns\n", bf / (double)n * 1e9);
    }
    /* RTS step over the filter's own arrays, and the naive reference, interleaved */
    s.n_init = 20;
    if (vmm_filter_run(&res, r.t, r.z, r.c, n, vmm_system_f, &sys, &s, &err)) {
        fprintf(stderr, "bench_ekf: %s\n", err.msg);
        return 1;
    }
    {
        const size_t n6 = n * VMM_NX, n36 = n * VMM_NX * VMM_NX;
        vmm_real *xf = malloc(n6 * sizeof *xf), *Pf = malloc(n36 * sizeof *Pf);
        vmm_real *xp = malloc(n6 * sizeof *xp), *Pp = malloc(n36 * sizeof *Pp), *A = malloc(n36 * sizeof *A);
        vmm_real *xs = malloc(n6 * sizeof *xs), *Ps = malloc(n36 * sizeof *Ps);
        double *nxf = malloc(n6 * sizeof *nxf), *nPf = malloc(n36 * sizeof *nPf);
        double *nxp = malloc(n6 * sizeof *nxp), *nPp = malloc(n36 * sizeof *nPp),
               *nA = malloc(n36 * sizeof *nA);
        double *nxs = malloc(n6 * sizeof *nxs), *nPs = malloc(n36 * sizeof *nPs);
        double nQ[9], nR[9], be = 0, br = 0, bne = 0, bnr = 0, dx = 0, dxs = 0;
        static double cmin[4 * NCH];
        if (n > NCH * CH + 1) return 1;
        if (!xf || !Pf || !xp || !Pp || !A || !xs || !Ps || !nxf || !nPf || !nxp || !nPp || !nA || !nxs ||
            !nPs)
            return 1;
        for (k = 0; k < 9; k++) {
            nQ[k] = (double)Q[k];
            nR[k] = (double)R[k];
        }
        /* each pass is timed in chunks of CH steps and every chunk keeps its best time over
           the passes: a time slice lost to another process spoils one chunk of one pass,
           not the figure */
        for (k = 0; k < 4 * NCH; k++) cmin[k] = 1e30;
        for (rep = 0; rep < 30; rep++) {
            size_t c0;
            /* vmm: EKF steps keeping what the smoother needs */
            ekf = ekf0;
            memcpy(xf, ekf.x, sizeof ekf.x);
            memcpy(Pf, ekf.P, sizeof ekf.P);
            for (c0 = 1; c0 < n; c0 += CH) {
                const size_t c1 = c0 + CH < n ? c0 + CH : n;
                t0 = now();
                for (k = c0; k < c1; k++) {
                    vmm_real z[3] = {(vmm_real)r.z[3 * k], (vmm_real)r.z[3 * k + 1],
                                     (vmm_real)r.z[3 * k + 2]};
                    vmm_ekf_step_keep(&ekf, vmm_system_f, &sys, &r.c[k - 1], (vmm_real)0.01, z, 7,
                                      VMM_COV_AT(A, k), VMM_STATE_AT(xp, k), VMM_COV_AT(Pp, k));
                    memcpy(VMM_STATE_AT(xf, k), ekf.x, sizeof ekf.x);
                    memcpy(VMM_COV_AT(Pf, k), ekf.P, sizeof ekf.P);
                }
                t0 = now() - t0;
                if (t0 < cmin[c0 / CH]) cmin[c0 / CH] = t0;
            }
            memcpy(VMM_STATE_AT(xs, n - 1), VMM_STATE_AT(xf, n - 1), VMM_NX * sizeof *xs);
            memcpy(VMM_COV_AT(Ps, n - 1), VMM_COV_AT(Pf, n - 1), VMM_NX * VMM_NX * sizeof *Ps);
            for (c0 = 1; c0 < n; c0 += CH) {
                const size_t c1 = c0 + CH < n ? c0 + CH : n;
                t0 = now();
                for (k = n - c0; k-- > n - c1;)
                    vmm_rts_step(VMM_STATE_AT(xs, k), VMM_COV_AT(Ps, k), NULL, VMM_STATE_AT(xf, k),
                                 VMM_COV_AT(Pf, k), VMM_STATE_AT(xp, k + 1), VMM_COV_AT(Pp, k + 1),
                                 VMM_COV_AT(A, k + 1), VMM_STATE_AT(xs, k + 1), VMM_COV_AT(Ps, k + 1));
                t0 = now() - t0;
                if (t0 < cmin[NCH + c0 / CH]) cmin[NCH + c0 / CH] = t0;
            }
            /* naive: the same run from the same start */
            for (k = 0; k < VMM_NX; k++) nxf[k] = (double)ekf0.x[k];
            for (k = 0; k < VMM_NX * VMM_NX; k++) nPf[k] = (double)ekf0.P[k];
            for (c0 = 1; c0 < n; c0 += CH) {
                const size_t c1 = c0 + CH < n ? c0 + CH : n;
                t0 = now();
                for (k = c0; k < c1; k++) {
                    double *xk = VMM_STATE_AT(nxf, k), *Pk = VMM_COV_AT(nPf, k);
                    memcpy(xk, VMM_STATE_AT(nxf, k - 1), VMM_NX * sizeof *xk);
                    memcpy(Pk, VMM_COV_AT(nPf, k - 1), VMM_NX * VMM_NX * sizeof *Pk);
                    nv_ekf_step(xk, Pk, VMM_COV_AT(nA, k), VMM_STATE_AT(nxp, k), VMM_COV_AT(nPp, k),
                                vmm_system_f, &sys, &r.c[k - 1], 0.01, nQ, nR, r.z + 3 * k);
                }
                t0 = now() - t0;
                if (t0 < cmin[2 * NCH + c0 / CH]) cmin[2 * NCH + c0 / CH] = t0;
            }
            memcpy(VMM_STATE_AT(nxs, n - 1), VMM_STATE_AT(nxf, n - 1), VMM_NX * sizeof *nxs);
            memcpy(VMM_COV_AT(nPs, n - 1), VMM_COV_AT(nPf, n - 1), VMM_NX * VMM_NX * sizeof *nPs);
            for (c0 = 1; c0 < n; c0 += CH) {
                const size_t c1 = c0 + CH < n ? c0 + CH : n;
                t0 = now();
                for (k = n - c0; k-- > n - c1;)
                    nv_rts_step(VMM_STATE_AT(nxs, k), VMM_COV_AT(nPs, k), VMM_STATE_AT(nxf, k),
                                VMM_COV_AT(nPf, k), VMM_STATE_AT(nxp, k + 1), VMM_COV_AT(nPp, k + 1),
                                VMM_COV_AT(nA, k + 1), VMM_STATE_AT(nxs, k + 1), VMM_COV_AT(nPs, k + 1));
                t0 = now() - t0;
                if (t0 < cmin[3 * NCH + c0 / CH]) cmin[3 * NCH + c0 / CH] = t0;
            }
            sink = (double)xs[0] + nxs[0];
        }
        for (k = 0; k < NCH && 1 + k * CH < n; k++) {
            be += cmin[k];
            br += cmin[NCH + k];
            bne += cmin[2 * NCH + k];
            bnr += cmin[3 * NCH + k];
        }
        be /= (double)(n - 1);
        br /= (double)(n - 1);
        bne /= (double)(n - 1);
        bnr /= (double)(n - 1);
        for (k = 0; k < n6; k++) {
            double a = fabs((double)xf[k] - nxf[k]), b = fabs((double)xs[k] - nxs[k]);
            if (a > dx) dx = a;
            if (b > dxs) dxs = b;
        }
        printf("rts_step_ns %.1f ns\n", br * 1e9);
        printf("ekf_step_kept_ns %.1f ns\n", be * 1e9);
        printf("naive_ekf_step_ns %.1f ns\n", bne * 1e9);
        printf("naive_rts_step_ns %.1f ns\n", bnr * 1e9);
        printf("ekf_rts_over_naive %.3f x\n", (be + br) / (bne + bnr));
        printf("naive_max_abs_diff_x %.3g -\n", dx);
        printf("naive_max_abs_diff_xs %.3g -\n", dxs);
        free(xf);
        free(Pf);
        free(xp);
        free(Pp);
        free(A);
        free(xs);
        free(Ps);
        free(nxf);
        free(nPf);
        free(nxp);
        free(nPp);
        free(nA);
        free(nxs);
        free(nPs);
    }
    vmm_filter_result_free(&res);
    /* whole runs */
    best = 1e30;
    for (rep = 0; rep < 20; rep++) {
        t0 = now();
        if (vmm_filter_run(&res, r.t, r.z, r.c, n, vmm_system_f, &sys, &s, &err)) return 1;
        t0 = (now() - t0) / (double)n;
        vmm_filter_result_free(&res);
        if (t0 < best) best = t0;
    }
    printf("filter_run_us_per_sample %.3f us\n", best * 1e6);
    best = 1e30;
    for (rep = 0; rep < 20; rep++) {
        t0 = now();
        if (vmm_lowpass_run(&res, r.t, r.z, n, 2.0, &err)) return 1;
        t0 = (now() - t0) / (double)n;
        vmm_filter_result_free(&res);
        if (t0 < best) best = t0;
    }
    printf("lowpass_run_us_per_sample %.3f us\n", best * 1e6);
    {
        double bl[2];
        int li;
        for (li = 0; li < 2; li++) {
            best = 1e30;
            for (rep = 0; rep < 5; rep++) {
                vmm_filter_stream *fs;
                t0 = now();
                fs = vmm_filter_stream_new(&s, li ? 1.0 : 0.0, vmm_system_f, &sys, discard_out, NULL, &err);
                if (!fs) return 1;
                for (k = 0; k < n; k++)
                    if (vmm_filter_stream_push(fs, r.t[k], r.z + 3 * k, &r.c[k], NULL, &err)) return 1;
                if (vmm_filter_stream_end(fs, &err)) return 1;
                vmm_filter_stream_free(fs);
                t0 = (now() - t0) / (double)n;
                if (t0 < best) best = t0;
            }
            bl[li] = best;
        }
        printf("filter_stream_lag0_us_per_sample %.3f us\n", bl[0] * 1e6);
        printf("filter_stream_lag1_us_per_sample %.3f us\n", bl[1] * 1e6);
        printf("fixlag_ns_per_window_sample %.1f ns\n", (bl[1] - bl[0]) / 100.0 * 1e9);
    }
    zz_free(&r);
    return 0;
}
