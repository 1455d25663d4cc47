/* bench_memory.c -- peak resident size of `vmm filter` (EKF + RTS, wPCC MAVMM) on a run of
 * 10^6 samples (10^5 s at 10 Hz, a slow weave at 0.96 m/s with 1 cm noise), written to a
 * temporary directory and filtered by the vmm binary beside this one's directory (or $VMM);
 * the peak from wait4's rusage (ru_maxrss) of the child. Prints `name value unit` lines:
 *   filter_rss_samples           samples of the run (VMM_BENCH_MEM_N overrides 10^6)
 *   filter_peak_rss              peak resident size of the vmm filter process [MiB]
 *   filter_peak_rss_per_sample   the same per sample [B] (the whole process: the input run
 *                                and the output table included)
 *   filter_rss_run_seconds       wall time of the command (reading, filter, writing)
 *   filter_lag_peak_rss          the same with the streaming fixed-lag smoother, --lag 5 (50
 *                                samples) [MiB]: independent of the run's length ...
 *   filter_lag_peak_rss_short    ... as the same on the first tenth of the run shows [MiB]
 *   filter_lag_peak_rss_per_sample, filter_lag_run_seconds
 * Run from the project root (reads data/wpcc.*). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The run: a slow weave at 0.96 m/s, 10 Hz, 1 cm noise. */
static void write_run(FILE *f, long n)
{
    long k;
    fprintf(f, "time,x0,y0,psi,delta,thrust\n");
    for (k = 0; k < n; k++) {
        const double t = (double)k * 0.1, psi = 0.3 + 0.2 * sin(0.05 * t);
        fprintf(f, "%.3f,%.6f,%.6f,%.6f,%.6f,10.85\n", t, 0.96 * t * cos(0.3) + 0.01 * sin(7.0 * (double)k),
                0.96 * t * sin(0.3) + 0.01 * cos(5.0 * (double)k), psi, 0.1 * sin(0.05 * t));
    }
}

/* *rss [KiB] = the peak resident size of `vmm filter` on run (with --lag lag unless NULL). */
static int filter_rss(long *rss, const char *vmm, const char *run, const char *out, const char *lag)
{
    struct rusage ru;
    int status;
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stderr)) _exit(127);
        if (lag)
            execl(vmm, vmm, "filter", "--ship", "data/wpcc.ship", "--params", "data/wpcc_mavmm.params",
                  "--out", out, run, "--lag", lag, (char *)NULL);
        else
            execl(vmm, vmm, "filter", "--ship", "data/wpcc.ship", "--params", "data/wpcc_mavmm.params",
                  "--out", out, run, (char *)NULL);
        _exit(127);
    }
    if (wait4(pid, &status, 0, &ru) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
    *rss = ru.ru_maxrss;
    return 0;
}

int main(int argc, char **argv)
{
    char dir[] = "/tmp/vmm-bench-mem-XXXXXX", run[256], out[256], vmm[4096];
    const char *env = getenv("VMM"), *nenv = getenv("VMM_BENCH_MEM_N");
    long n = nenv ? atol(nenv) : 1000000L, rss = 0, rss_lag = 0, rss_short = 0;
    double t0, t1, t2, t3;
    FILE *f;
    (void)argc;
    if (n < 100) n = 100;
    if (env) {
        snprintf(vmm, sizeof vmm, "%s", env);
    } else { /* build/bench/bench_memory -> build/vmm */
        const char *slash = strrchr(argv[0], '/');
        snprintf(vmm, sizeof vmm, "%.*s/../vmm", slash ? (int)(slash - argv[0]) : 1, slash ? argv[0] : ".");
    }
    if (!mkdtemp(dir)) return 1;
    snprintf(run, sizeof run, "%s/run.csv", dir);
    snprintf(out, sizeof out, "%s/out.csv", dir);
    f = fopen(run, "w");
    if (!f) return 1;
    write_run(f, n);
    if (fclose(f)) return 1;
    t0 = now();
    if (filter_rss(&rss, vmm, run, out, NULL)) goto fail;
    t1 = now();
    t2 = now();
    if (filter_rss(&rss_lag, vmm, run, out, "5")) goto fail;
    t3 = now();
    /* the first tenth of the run: the same peak with --lag */
    f = fopen(run, "w");
    if (!f) goto fail;
    write_run(f, n / 10);
    if (fclose(f)) goto fail;
    if (filter_rss(&rss_short, vmm, run, out, "5")) goto fail;
    unlink(run);
    unlink(out);
    rmdir(dir);
    printf("filter_rss_samples %ld samples\n", n);
    printf("filter_peak_rss %.1f MiB\n", (double)rss / 1024.0);
    printf("filter_peak_rss_per_sample %.0f B\n", (double)rss * 1024.0 / (double)n);
    printf("filter_rss_run_seconds %.1f s\n", t1 - t0);
    printf("filter_lag_peak_rss %.1f MiB\n", (double)rss_lag / 1024.0);
    printf("filter_lag_peak_rss_short %.1f MiB\n", (double)rss_short / 1024.0);
    printf("filter_lag_peak_rss_per_sample %.1f B\n", (double)rss_lag * 1024.0 / (double)n);
    printf("filter_lag_run_seconds %.1f s\n", t3 - t2);
    return 0;
fail:
    fprintf(stderr, "bench_memory: %s filter failed\n", vmm);
    unlink(run);
    unlink(out);
    rmdir(dir);
    return 1;
}
