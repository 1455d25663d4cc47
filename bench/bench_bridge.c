/* bench_bridge.c -- the LCM bridge: messages per second log to log (file:// in and out, the
 * default settings with a prediction every 10 messages on the worker thread, as `vmm bridge`
 * runs them; through liblcm's file provider, and through vmm's validating reader and checked
 * writer as `vmm bridge` does), per-message latency over memq (publish -> filtered state
 * received, one process), the time of one 60 s prediction, and the ratios
 *   bridge_throughput_ratio       log to log with / without predictions (feeding thread's CPU)
 *   bridge_throughput_ratio_wall  the same by wall clock
 * with the predictions published and dropped (superseded by newer requests) of the run, and the
 * per-message cost in process without and with --adapt (bridge_feed_msg_per_s,
 * bridge_adapt_msg_per_s, their ratio and the extra microseconds per message; the same with
 * RK4 propagation, *_rk4_*).
 * Prints `name value unit` lines. Run from the project root (reads data/wpcc.*). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "vmm/host/bridge.h"
#include "vmm/host/io.h"
#include "vmm/host/lcmlog.h"

static double clock_s(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
/* wall clock for the short latencies; for the long loops the CPU time of the feeding thread
 * (the measurement path; the prediction worker's time is not in it), so that other processes
 * sharing the cores do not count, and the wall clock beside it */
static double now(void)
{
    return clock_s(CLOCK_MONOTONIC);
}
static double cpu(void)
{
    return clock_s(CLOCK_THREAD_CPUTIME_ID);
}
static double proc_cpu(void)
{
    return clock_s(CLOCK_PROCESS_CPUTIME_ID);
}

static void meas(vmm_lcm_measurement *m, long k)
{
    double t = k * 0.1, psi = 0.3 + 0.2 * sin(0.05 * t);
    memset(m, 0, sizeof *m);
    m->utime = 1000000 + (int64_t)k * 100000;
    m->x0 = 0.96 * t * cos(0.3) + 0.01 * sin(7.0 * k);
    m->y0 = 0.96 * t * sin(0.3) + 0.01 * cos(5.0 * k);
    m->psi = psi;
    m->delta = 0.1 * sin(0.05 * t);
    m->thrust = 10.85;
    m->valid = VMM_LCM_VALID_ALL;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int null_emit(void *u, const char *ch, const unsigned char *buf, size_t len)
{
    (void)u;
    (void)ch;
    (void)buf;
    (void)len;
    return 0;
}

static volatile int got;
static void on_state(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)rb;
    (void)ch;
    (void)u;
    got = 1;
}

int main(void)
{
    enum { NLOG = 20000, NLAT = 20000, NPACED = 2000 };
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_err err;
    vmm_bridge_options opt;
    vmm_bridge *b;
    char in_path[] = "/tmp/vmm-bench-bridge-XXXXXX", url[512], out_url[512];
    static double lat[NLAT];
    static vmm_lcm_prediction pred;
    lcm_t *lcm, *out;
    double t0, t1, w0, w1;
    long k;
    int fd, reps, pass;

    if (vmm_ship_read(&ship, "data/wpcc.ship", &err) ||
        vmm_params_read(&model, &ship, "data/wpcc_mavmm.params", &err) ||
        vmm_system_init(&sys, &ship, &model, VMM_THRUST_GIVEN) != VMM_OK) {
        fprintf(stderr, "bench_bridge: %s\n", err.msg);
        return 1;
    }
    double tp[2], wp[2], pc0 = 0, pc1 = 0;
    vmm_bridge_options_default(&opt);
    opt.verbose = 0;
    opt.pred_async = 1;

    /* ---- log to log ---- */
    fd = mkstemp(in_path);
    if (fd < 0) return 1;
    close(fd);
    snprintf(url, sizeof url, "file://%s?mode=w", in_path);
    lcm = lcm_create(url);
    for (k = 0; k < NLOG; k++) {
        vmm_lcm_measurement m;
        unsigned char buf[VMM_LCM_MEASUREMENT_SIZE];
        meas(&m, k);
        vmm_lcm_measurement_encode(buf, sizeof buf, NULL, &m);
        lcm_publish(lcm, VMM_BRIDGE_CH_MEAS, buf, sizeof buf);
    }
    lcm_destroy(lcm);
    for (pass = 0; pass < 2; pass++) {
        opt.pred_every = pass ? 0 : 10;
        snprintf(url, sizeof url, "file://%s?mode=r&speed=0", in_path);
        snprintf(out_url, sizeof out_url, "file://%s.out?mode=w", in_path);
        t0 = cpu();
        w0 = now();
        pc0 = proc_cpu();
        lcm = lcm_create(url);
        out = lcm_create(out_url);
        b = vmm_bridge_new(&sys, &opt, vmm_bridge_emit_lcm, out, &err);
        if (!lcm || !out || !b || vmm_bridge_subscribe(b, lcm, &err)) return 1;
        while (lcm_handle(lcm) == 0) {}
        vmm_bridge_flush(b);
        pc1 = proc_cpu();
        lcm_destroy(out);
        lcm_destroy(lcm);
        t1 = cpu();
        w1 = now();
        if (vmm_bridge_counts_get(b)->states != NLOG) {
            fprintf(stderr, "bench_bridge: %lu states of %d\n", vmm_bridge_counts_get(b)->states, NLOG);
            return 1;
        }
        printf("bridge_log_to_log%s %.0f msg/s\n", pass ? "_nopred" : "", NLOG / (t1 - t0));
        printf("bridge_log_to_log%s_wall %.0f msg/s\n", pass ? "_nopred" : "", NLOG / (w1 - w0));
        tp[pass] = NLOG / (t1 - t0);
        wp[pass] = NLOG / (w1 - w0);
        if (!pass) {
            printf("bridge_log_to_log_process_cpu %.0f msg/s\n", NLOG / (pc1 - pc0));
            printf("bridge_predictions_published %lu predictions\n", vmm_bridge_counts_get(b)->predictions);
            printf("bridge_predictions_dropped %lu predictions\n", vmm_bridge_counts_get(b)->pred_dropped);
            vmm_bridge_free(b);
        }
    }
    printf("bridge_throughput_ratio %.3f x\n", tp[0] / tp[1]);
    printf("bridge_throughput_ratio_wall %.3f x\n", wp[0] / wp[1]);
    opt.pred_every = 10;
    vmm_bridge_free(b);
    /* the same through vmm/host/lcmlog.h (what `vmm bridge` does with file:// URLs) */
    for (pass = 0; pass < 2; pass++) {
        vmm_lcmlog li, lo;
        vmm_lcmlog_event ev;
        opt.pred_every = pass ? 0 : 10;
        snprintf(out_url, sizeof out_url, "%s.out", in_path);
        t0 = cpu();
        w0 = now();
        if (vmm_lcmlog_open(&li, in_path, &err) || vmm_lcmlog_create(&lo, out_url, "w", &err)) return 1;
        b = vmm_bridge_new(&sys, &opt, vmm_lcmlog_emit, &lo, &err);
        if (!b) return 1;
        while (vmm_lcmlog_next(&li, &ev, &err) > 0)
            if (!strcmp(ev.channel, VMM_BRIDGE_CH_MEAS)) vmm_bridge_feed(b, ev.data, ev.datalen);
        vmm_bridge_flush(b);
        if (vmm_lcmlog_close(&lo, &err)) return 1;
        vmm_lcmlog_close(&li, NULL);
        t1 = cpu();
        w1 = now();
        if (vmm_bridge_counts_get(b)->states != NLOG || vmm_bridge_counts_get(b)->publish_failed) {
            fprintf(stderr, "bench_bridge: lcmlog: %lu states of %d\n", vmm_bridge_counts_get(b)->states,
                    NLOG);
            return 1;
        }
        printf("bridge_lcmlog_to_log%s %.0f msg/s\n", pass ? "_nopred" : "", NLOG / (t1 - t0));
        printf("bridge_lcmlog_to_log%s_wall %.0f msg/s\n", pass ? "_nopred" : "", NLOG / (w1 - w0));
        vmm_bridge_free(b);
    }
    opt.pred_every = 10;
    unlink(in_path);
    snprintf(url, sizeof url, "%s.out", in_path);
    unlink(url);

    /* ---- latency over memq: with the default prediction every 10 messages (on the worker:
       the handler only hands the state over, and publishes a finished prediction after the
       state), and without predictions ---- */
    for (pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            vmm_bridge_free(b);
            lcm_destroy(lcm);
            opt.pred_every = 0;
        }
        lcm = lcm_create("memq://");
        b = vmm_bridge_new(&sys, &opt, vmm_bridge_emit_lcm, lcm, &err);
        if (!lcm || !b || vmm_bridge_subscribe(b, lcm, &err)) return 1;
        lcm_subscribe(lcm, VMM_BRIDGE_CH_STATE, on_state, NULL);
        for (k = 0; k < NLAT + 5; k++) {
            vmm_lcm_measurement m;
            unsigned char buf[VMM_LCM_MEASUREMENT_SIZE];
            meas(&m, k);
            vmm_lcm_measurement_encode(buf, sizeof buf, NULL, &m);
            got = 0;
            t0 = now();
            lcm_publish(lcm, VMM_BRIDGE_CH_MEAS, buf, sizeof buf);
            while (lcm_handle_timeout(lcm, 0) > 0 && !got) {}
            t1 = now();
            while (lcm_handle_timeout(lcm, 0) > 0) {} /* the prediction, if any */
            if (k >= 5) lat[k - 5] = (t1 - t0) * 1e6; /* the first 5 are buffered for the init */
        }
        vmm_bridge_flush(b);
        if (!pass)
            printf("bridge_latency_predictions_published %lu predictions\n",
                   vmm_bridge_counts_get(b)->predictions);
        qsort(lat, NLAT, sizeof lat[0], cmp);
        printf("bridge_latency%s_p50 %.2f us\n", pass ? "_nopred" : "", lat[NLAT / 2]);
        printf("bridge_latency%s_p99 %.2f us\n", pass ? "_nopred" : "", lat[NLAT * 99 / 100]);
    }

    /* ---- the same at 1 kHz (ten times the bridge's 100 Hz design rate: a live stream, in
       which the worker has the time for every prediction) ---- */
    for (pass = 0; pass < 2; pass++) {
        const char *sfx = pass ? "_nopred" : "";
        vmm_bridge_free(b);
        lcm_destroy(lcm);
        opt.pred_every = pass ? 0 : 10;
        lcm = lcm_create("memq://");
        b = vmm_bridge_new(&sys, &opt, vmm_bridge_emit_lcm, lcm, &err);
        if (!lcm || !b || vmm_bridge_subscribe(b, lcm, &err)) return 1;
        lcm_subscribe(lcm, VMM_BRIDGE_CH_STATE, on_state, NULL);
        for (k = 0; k < NPACED + 5; k++) {
            vmm_lcm_measurement m;
            unsigned char buf[VMM_LCM_MEASUREMENT_SIZE];
            struct timespec ts = {0, 1000000};
            meas(&m, k);
            vmm_lcm_measurement_encode(buf, sizeof buf, NULL, &m);
            got = 0;
            t0 = now();
            lcm_publish(lcm, VMM_BRIDGE_CH_MEAS, buf, sizeof buf);
            while (lcm_handle_timeout(lcm, 0) > 0 && !got) {}
            t1 = now();
            while (lcm_handle_timeout(lcm, 0) > 0) {}
            if (k >= 5) lat[k - 5] = (t1 - t0) * 1e6;
            nanosleep(&ts, NULL);
            vmm_bridge_poll(b);
        }
        vmm_bridge_flush(b);
        qsort(lat, NPACED, sizeof lat[0], cmp);
        printf("bridge_latency_1khz%s_p50 %.2f us\n", sfx, lat[NPACED / 2]);
        printf("bridge_latency_1khz%s_p99 %.2f us\n", sfx, lat[NPACED * 99 / 100]);
        if (!pass) {
            printf("bridge_latency_1khz_predictions_published %lu predictions\n",
                   vmm_bridge_counts_get(b)->predictions);
            printf("bridge_latency_1khz_predictions_dropped %lu predictions\n",
                   vmm_bridge_counts_get(b)->pred_dropped);
        }
    }

    /* ---- the per-message cost of --adapt: in process (vmm_bridge_feed_msg, output encoded and
       dropped, no predictions), the same messages without and with the adaptation (the estimate's
       update, the shadow filter of the consistency test, a vmm.model_t every 10 messages) ---- */
    for (pass = 0; pass < 4; pass++) {
        static double rate[4];
        static const char *const name[4] = {"bridge_feed_msg_per_s", "bridge_adapt_msg_per_s",
                                            "bridge_feed_rk4_msg_per_s", "bridge_adapt_rk4_msg_per_s"};
        vmm_bridge *ba;
        vmm_bridge_options oa = opt;
        oa.pred_every = 0;
        oa.pred_async = 0;
        oa.adapt = pass & 1;
        oa.filter.rk4 = pass >> 1; /* RK4 propagation, as docs/adaptation.md advises with --adapt */
        ba = vmm_bridge_new(&sys, &oa, null_emit, NULL, &err);
        if (!ba) return 1;
        t0 = cpu();
        for (k = 0; k < NLOG; k++) {
            vmm_lcm_measurement m;
            meas(&m, k);
            vmm_bridge_feed_msg(ba, &m);
        }
        t1 = cpu();
        if (vmm_bridge_counts_get(ba)->states != NLOG ||
            ((pass & 1) && !vmm_bridge_counts_get(ba)->adapt_used)) {
            fprintf(stderr, "bench_bridge: adapt pass %d: %lu states of %d\n", pass,
                    vmm_bridge_counts_get(ba)->states, NLOG);
            return 1;
        }
        rate[pass] = NLOG / (t1 - t0);
        printf("%s %.0f msg/s\n", name[pass], rate[pass]);
        if (pass == 3) printf("bridge_adapt_rk4_msg_us %.2f us\n", 1e6 / rate[3]);
        if (pass == 1) {
            printf("bridge_adapt_msg_us %.2f us\n", 1e6 / rate[1]);
            printf("bridge_adapt_extra_us %.2f us\n", 1e6 / rate[1] - 1e6 / rate[0]);
            printf("bridge_adapt_cost_ratio %.2f x\n", rate[0] / rate[1]);
            printf("bridge_adapt_tests %lu tests\n", vmm_bridge_counts_get(ba)->tests);
        }
        vmm_bridge_free(ba);
    }

    /* ---- one 60 s prediction (121 points, RK4 step 0.05 s) ---- */
    reps = 0;
    t0 = cpu();
    do {
        if (vmm_bridge_predict(b, &pred) != 0 || pred.n != 121) return 1;
        reps++;
        t1 = cpu();
    } while (t1 - t0 < 0.3);
    printf("bridge_prediction_60s %.3f ms\n", (t1 - t0) / reps * 1e3);
    vmm_bridge_free(b);
    lcm_destroy(lcm);
    return 0;
}
