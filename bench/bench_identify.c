/* bench_identify: the whole identification of the wPCC MAVMM (vmm_identify, 2 passes) from the
 * data/wpcc_sim zigzags and pull-out (make data), per sample, split into the EKF forward pass,
 * the RTS smoother (+ accelerations) and the regression (inverse dynamics, normal equations,
 * solve, exact-residual pass), and the core's per-sample accumulation alone.
 * Filter vs smoother: each run's filtering is timed with forward_only (EKF only) and in full
 * (EKF + RTS + accelerations); the smoother is the difference. Prints `name value unit`.
 * The ratios of the acceptance, within this one run:
 *   identify_filter_run_us_per_sample   vmm_filter_run as bench_ekf's filter_run_us_per_sample (the
 *                          wPCC MAVMM, default settings, allocation included, the best of 10) on
 *                          the 20/20 zigzag here
 *   identify_total_over_filter_run      identify_total_per_sample (the mean of 5 identifications) / the above
 *                          (the denominator's 10 runs are taken two after each identification, so
 *                          that both sample the same stretch of the machine's time: on the shared
 *                          machine its speed changes between two modes for seconds at a time,
 *                          docs/benchmarks.md, Identification)
 *   identify_total_over_filter_run_paired_K  identification K over the best of the two denominator
 *                          runs right after it; _paired_median the median of the 5
 *   identify_total_per_sample_K, identify_page_faults_K  identification K of the 5 (K = 1..5) and its
 *                          minor page faults (first touches of fresh memory: the first ones pay
 *                          for the heap's growth, the later ones reuse it)
 *   identify_total_best_over_filter_run the best of the 5 / the above (the same statistic as the
 *                          denominator's: on a shared machine the best of several is the least
 *                          disturbed)
 *   identify_total_cpu_over_filter_run  the same two bests by this thread's CPU time instead of the
 *                          clock (time slices lost to other jobs not counted; their cache traffic is)
 *   identify_total_over_filter_run_keep_pred  identify_total_per_sample / vmm_filter_run with
 *                          keep_pred (as the identification filters: the predictions kept, not
 *                          recomputed; not the acceptance's denominator)
 *   identify_output_error_over_total    identify_output_error_per_sample / identify_total_per_sample
 *   identify_output_error_per_sample_1thread  the refinement on one thread (--threads 1)
 *   identify_output_error_thread_speedup      the one-thread time over the default threads' */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "vmm/host/filter.h"
#include "vmm/host/identify.h"
#include "vmm/host/io.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* this process's minor page faults so far */
static long minflt_now(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru)) return 0;
    return ru.ru_minflt;
}

/* this thread's CPU time [s]: what the other jobs on a loaded machine do not add to */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The denominator: vmm_filter_run with the default settings over the n samples t, z, c (the
 * 20/20 zigzag), timed per sample by the clock (*tw) and this thread's CPU time (*tc), then the
 * same with keep_pred (*tk). -1 with err on a failed run. */
static int filter_run_once(double *tw, double *tc, double *tk, const double *t, const double *z,
                           const vmm_controls *c, size_t n, const vmm_system *sys, vmm_err *err)
{
    vmm_filter_settings fs;
    vmm_filter_result fr;
    double t0, c0;
    vmm_filter_settings_default(&fs);
    vmm_filter_result_init(&fr);
    c0 = cpu_now();
    t0 = now();
    if (vmm_filter_run(&fr, t, z, c, n, vmm_system_f, sys, &fs, err)) return -1;
    *tw = (now() - t0) / (double)n;
    *tc = (cpu_now() - c0) / (double)n;
    vmm_filter_result_free(&fr);
    /* the same with keep_pred, as the identification filters (not the denominator) */
    fs.keep_pred = 1;
    t0 = now();
    if (vmm_filter_run(&fr, t, z, c, n, vmm_system_f, sys, &fs, err)) return -1;
    *tk = (now() - t0) / (double)n;
    vmm_filter_result_free(&fr);
    return 0;
}

int main(void)
{
    static const char *files[] = {"data/wpcc_sim/zigzag_10_10.csv", "data/wpcc_sim/zigzag_-10_10.csv",
                                  "data/wpcc_sim/zigzag_20_20.csv", "data/wpcc_sim/zigzag_-20_20.csv",
                                  "data/wpcc_sim/pullout_20.csv"};
    enum { NR = 5, NREP = 5 };
    vmm_run runs[NR];
    const vmm_run *rp[NR];
    vmm_ship ship;
    vmm_model brix;
    vmm_system *sys = malloc(sizeof *sys), *tsys = malloc(sizeof *tsys);
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_err err = VMM_ERR_INIT;
    size_t i, nsamp = 0;
    double t_ekf = 0, t_full = 0, t_id, t_idbest = 1e30, t0, t_reg = 0, t_acc, t_frun = 1e30, t_frunk = 1e30;
    double c_idbest = 1e30, c_frun = 1e30, t_idk[NREP], t_pair[NREP], pair[NREP];
    double *ft = NULL, *fz = NULL;
    vmm_controls *fc = NULL;
    size_t fn;
    long pf_id[NREP];
    int r, reps = NREP, k, j;
    if (!sys || !tsys || !res) return 1;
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
    /* the denominator's data: the truth MAVMM on the 20/20 zigzag (bench_ekf's filter_run) */
    {
        vmm_model truth;
        const vmm_run *ru = &runs[2];
        int jt = vmm_run_col(ru, "time"), jx = vmm_run_col(ru, "x0"), jy = vmm_run_col(ru, "y0"),
            jp = vmm_run_col(ru, "psi");
        fn = ru->n;
        ft = malloc(fn * sizeof *ft);
        fz = malloc(3 * fn * sizeof *fz);
        fc = malloc(fn * sizeof *fc);
        if (!ft || !fz || !fc || vmm_params_read(&truth, &ship, "data/wpcc_mavmm.params", &err) ||
            vmm_system_init(tsys, &ship, &truth, VMM_THRUST_GIVEN) != VMM_OK ||
            vmm_run_controls(fc, ru, files[2], 1, VMM_THRUST_GIVEN, &err))
            goto fail;
        for (i = 0; i < fn; i++) {
            ft[i] = VMM_RUN_AT(ru, i, jt);
            fz[3 * i] = VMM_RUN_AT(ru, i, jx);
            fz[3 * i + 1] = VMM_RUN_AT(ru, i, jy);
            fz[3 * i + 2] = VMM_RUN_AT(ru, i, jp);
        }
    }
    /* the whole procedure, each identification followed by two of the denominator's 10 runs */
    vmm_identify_result_init(res);
    t_id = 0;
    for (k = 0; k < reps; k++) {
        double t1, c0 = cpu_now();
        long f0 = minflt_now();
        t0 = now();
        if (vmm_identify(res, &ship, rp, files, NR, &o, &err)) goto fail;
        t1 = now() - t0;
        c0 = cpu_now() - c0;
        pf_id[k] = minflt_now() - f0;
        t_idk[k] = t1;
        t_id += t1;
        if (t1 < t_idbest) t_idbest = t1;
        if (c0 < c_idbest) c_idbest = c0;
        t_pair[k] = 1e30;
        for (j = 0; j < 2; j++) {
            double tw, tc, tk;
            if (filter_run_once(&tw, &tc, &tk, ft, fz, fc, fn, tsys, &err)) goto fail;
            if (tw < t_pair[k]) t_pair[k] = tw;
            if (tw < t_frun) t_frun = tw;
            if (tc < c_frun) c_frun = tc;
            if (tk < t_frunk) t_frunk = tk;
        }
    }
    t_id /= reps;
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
    /* each of the 5 identifications (the mean above is theirs) and its minor page faults (the
       first touches of freshly mapped memory) */
    for (k = 0; k < reps; k++) {
        printf("identify_total_per_sample_%d %.3f us\n", k + 1, 1e6 * t_idk[k] / (double)nsamp);
        printf("identify_page_faults_%d %ld faults\n", k + 1, pf_id[k]);
    }
    printf("identify_filter_ekf_per_sample_pass %.3f us\n", 1e6 * t_ekf / (double)nsamp);
    printf("identify_smoother_rts_per_sample_pass %.3f us\n", 1e6 * (t_full - t_ekf) / (double)nsamp);
    printf("identify_regression_per_sample %.3f us\n", 1e6 * t_reg / (double)nsamp);
    printf("identify_accumulate_core_per_sample %.1f ns\n", 1e9 * t_acc);
    printf("identify_passes %d passes\n", o.passes);
    printf("identify_filter_run_us_per_sample %.3f us\n", 1e6 * t_frun);
    printf("identify_total_over_filter_run %.2f x\n", t_id / (double)nsamp / t_frun);
    /* each identification over the denominator runs right after it (the same stretch of the
       machine's time), and their median */
    for (k = 0; k < reps; k++) {
        pair[k] = t_idk[k] / (double)nsamp / t_pair[k];
        printf("identify_total_over_filter_run_paired_%d %.2f x\n", k + 1, pair[k]);
    }
    for (k = 1; k < reps; k++) /* insertion sort of the 5 */
        for (j = k; j > 0 && pair[j - 1] > pair[j]; j--) {
            double w = pair[j];
            pair[j] = pair[j - 1];
            pair[j - 1] = w;
        }
    printf("identify_total_over_filter_run_paired_median %.2f x\n", pair[reps / 2]);
    printf("identify_total_best_per_sample %.3f us\n", 1e6 * t_idbest / (double)nsamp);
    printf("identify_total_best_over_filter_run %.2f x\n", t_idbest / (double)nsamp / t_frun);
    printf("identify_total_cpu_best_per_sample %.3f us\n", 1e6 * c_idbest / (double)nsamp);
    printf("identify_filter_run_cpu_us_per_sample %.3f us\n", 1e6 * c_frun);
    printf("identify_total_cpu_over_filter_run %.2f x\n", c_idbest / (double)nsamp / c_frun);
    printf("identify_filter_run_keep_pred_us_per_sample %.3f us\n", 1e6 * t_frunk);
    printf("identify_total_over_filter_run_keep_pred %.2f x\n", t_id / (double)nsamp / t_frunk);
    /* the same followed by the output-error refinement (--output-error), once on one thread, once
       on the default threads */
    {
        vmm_identify_opts oo = o;
        double t1;
        oo.output_error = 1;
        oo.oem_threads = 1;
        if (vmm_identify(res, &ship, rp, files, NR, &oo, &err)) goto fail;
        t1 = res->oem.seconds;
        oo.oem_threads = 0;
        if (vmm_identify(res, &ship, rp, files, NR, &oo, &err)) goto fail;
        printf("identify_output_error_per_sample_1thread %.3f us\n", 1e6 * t1 / (double)nsamp);
        printf("identify_output_error_per_sample %.3f us\n", 1e6 * res->oem.seconds / (double)nsamp);
        printf("identify_output_error_over_total %.2f x\n", res->oem.seconds / t_id);
        /* the threads' speed-up, 1 thread over the default (the sensitivity pass is split in
           chunks of about 500 samples, the trial simulations by runs) */
        printf("identify_output_error_thread_speedup %.2f x\n", t1 / res->oem.seconds);
        printf("identify_output_error_iterations %d iterations\n", res->oem.iterations);
        /* each iteration simulates every run once with its sensitivities, plus the trial steps:
           per sample and iteration */
        printf("identify_output_error_per_sample_iteration %.1f ns\n",
               1e9 * res->oem.seconds / ((double)res->oem.iterations + 1) / (double)nsamp);
        printf("identify_output_error_seconds %.2f s\n", res->oem.seconds);
    }
    vmm_identify_result_free(res);
    for (r = 0; r < NR; r++) vmm_run_free(&runs[r]);
    free(ft);
    free(fz);
    free(fc);
    free(res);
    free(tsys);
    free(sys);
    return 0;
fail:
    fprintf(stderr, "bench_identify: %s\n", err.msg);
    return 1;
}
