/* bench_identify: the whole identification of the wPCC MAVMM (vmm_identify, 2 passes) from the
 * data/wpcc_sim zigzags and pull-out (make data), per sample, split into the EKF forward pass,
 * the RTS smoother (+ accelerations) and the regression (inverse dynamics, normal equations,
 * solve, exact-residual pass), and the core's per-sample accumulation alone.
 * Filter vs smoother: each run's filtering is timed with forward_only (EKF only) and in full
 * (EKF + RTS + accelerations); the smoother is the difference. Prints `name value unit`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "vmm/host/identify.h"
#include "vmm/host/io.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(void)
{
    static const char *files[] = {"data/wpcc_sim/zigzag_10_10.csv", "data/wpcc_sim/zigzag_-10_10.csv",
                                  "data/wpcc_sim/zigzag_20_20.csv", "data/wpcc_sim/zigzag_-20_20.csv",
                                  "data/wpcc_sim/pullout_20.csv"};
    enum { NR = 5 };
    vmm_run runs[NR];
    const vmm_run *rp[NR];
    vmm_ship ship;
    vmm_model brix;
    vmm_system *sys = malloc(sizeof *sys);
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_err err = VMM_ERR_INIT;
    size_t i, nsamp = 0;
    double t_ekf = 0, t_full = 0, t_id, t0, t_reg = 0, t_acc;
    int r, reps = 3, k;
    if (!sys || !res) return 1;
    if (vmm_ship_read(&ship, "data/wpcc.ship", &err)) {
        fprintf(stderr, "bench_identify: %s\n", err.msg);
        return 1;
    }
    for (r = 0; r < NR; r++) {
        vmm_run_init(&runs[r]);
        if (vmm_run_read(&runs[r], files[r], &err)) {
            fprintf(stderr, "bench_identify: %s (run make data)\n", err.msg);
            return 1;
        }
        rp[r] = &runs[r];
        nsamp += runs[r].n;
    }
    vmm_identify_opts_default(&o);
    vmm_brix(&brix, &ship, VMM_XUDOT_PUBLISHED);
    vmm_system_init(sys, &ship, &brix, VMM_THRUST_GIVEN);
    /* filter alone and filter + smoother, the first pass's settings */
    for (k = 0; k < reps; k++)
        for (r = 0; r < NR; r++) {
            vmm_smoothed_run d;
            vmm_filter_settings s = o.first;
            s.forward_only = 1;
            t0 = now();
            if (vmm_smoothed_run_filter(&d, &runs[r], files[r], sys, &s, o.trim, o.acc_span, 1, &err))
                goto fail;
            t_ekf += now() - t0;
            vmm_smoothed_run_free(&d);
            s.forward_only = 0;
            t0 = now();
            if (vmm_smoothed_run_filter(&d, &runs[r], files[r], sys, &s, o.trim, o.acc_span, 1, &err))
                goto fail;
            t_full += now() - t0;
            vmm_smoothed_run_free(&d);
        }
    t_ekf /= reps;
    t_full /= reps;
    /* the whole procedure */
    vmm_identify_result_init(res);
    t0 = now();
    for (k = 0; k < reps; k++)
        if (vmm_identify(res, &ship, rp, files, NR, &o, &err)) goto fail;
    t_id = (now() - t0) / reps;
    t_reg = res->t_regress;
    /* the core accumulation alone: vmm_invdyn_reg_add over the smoothed samples */
    {
        vmm_invdyn_reg *id = malloc(sizeof *id);
        size_t n = 0;
        if (!id || vmm_system_init(sys, &ship, &res->model, VMM_THRUST_GIVEN) != VMM_OK ||
            vmm_invdyn_reg_init(id, sys) != VMM_OK)
            return 1;
        t0 = now();
        for (k = 0; k < 10; k++)
            for (r = 0; r < NR; r++)
                for (i = 0; i < res->data[r].n; i++, n++)
                    (void)vmm_invdyn_reg_add(id, VMM_STATE_AT(res->data[r].x, i),
                                             VMM_ACC_AT(res->data[r].acc, i), &res->data[r].c[i]);
        t_acc = (now() - t0) / (double)n;
        free(id);
    }
    printf("identify_samples %zu samples\n", nsamp);
    printf("identify_total_per_sample %.3f us\n", 1e6 * t_id / (double)nsamp);
    printf("identify_filter_ekf_per_sample_pass %.3f us\n", 1e6 * t_ekf / (double)nsamp);
    printf("identify_smoother_rts_per_sample_pass %.3f us\n", 1e6 * (t_full - t_ekf) / (double)nsamp);
    printf("identify_regression_per_sample %.3f us\n", 1e6 * t_reg / (double)nsamp);
    printf("identify_accumulate_core_per_sample %.1f ns\n", 1e9 * t_acc);
    printf("identify_passes %d passes\n", o.passes);
    /* the same followed by the output-error refinement (--output-error), once */
    {
        vmm_identify_opts oo = o;
        oo.output_error = 1;
        if (vmm_identify(res, &ship, rp, files, NR, &oo, &err)) goto fail;
        printf("identify_output_error_per_sample %.3f us\n", 1e6 * res->oem.seconds / (double)nsamp);
        printf("identify_output_error_iterations %d iterations\n", res->oem.iterations);
        /* each iteration simulates every run once per free coefficient and per own initial state,
           plus the trial steps: per simulated sample */
        printf("identify_output_error_per_simulated_sample %.1f ns\n",
               1e9 * res->oem.seconds / ((double)res->oem.iterations + 1) /
                   ((double)(res->oem.nparam - VMM_NX * NR) + 7) / (double)nsamp);
        printf("identify_output_error_seconds %.2f s\n", res->oem.seconds);
    }
    vmm_identify_result_free(res);
    for (r = 0; r < NR; r++) vmm_run_free(&runs[r]);
    free(res);
    free(sys);
    return 0;
fail:
    fprintf(stderr, "bench_identify: %s\n", err.msg);
    return 1;
}
