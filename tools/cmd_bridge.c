/* tools/cmd_bridge.c -- `vmm bridge`: the live EKF over LCM (vmm/host/bridge.h). */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/host/bridge.h"
#include "vmm/host/io.h"
#include "vmm/host/lcmlog.h"

const char vmm_help_bridge[] =
    "vmm bridge --ship S --params P [--lcm-url URL] [--out-url URL] [--thrust-from-rev] [options]\n"
    "    subscribes to measurements (vmm.measurement_t), runs one EKF step per message (dt from\n"
    "    the utime difference), publishes a vmm.filtered_state_t per message and every K\n"
    "    messages a vmm.prediction_t (the state simulated T s ahead, controls held).\n"
    "    --lcm-url URL      input provider (default: LCM_DEFAULT_URL); a file:// URL for reading\n"
    "                       is read by vmm's validating log reader, as fast as possible unless\n"
    "                       it sets speed=S (S times the speed at which the log was recorded,\n"
    "                       from its event times, as liblcm); the bridge ends at its end.\n"
    "                       Corrupt events are skipped up to the next valid one and counted\n"
    "    --out-url URL      output provider (default: the input's; required for file:// input),\n"
    "                       e.g. 'file:///out.log?mode=w' (written by vmm: each event checked)\n"
    "    --thrust-from-rev  thrust from the propeller model and the measured rev (else: thrust)\n"
    "    On SIGINT/SIGTERM or the end of an input log it prints a summary of counts. Exit 1\n"
    "    when a publish failed, or (unless --skip-corrupt) when corrupt log events were skipped\n"
    "    or implausible utimes rejected.\n"
    VMM_BRIDGE_OPTIONS_HELP
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

int vmm_cmd_bridge(int argc, char **argv)
{
    const char *ship_path = NULL, *params_path = NULL, *in_url = NULL, *out_url = NULL;
    char url[4096], in_path[4096], out_path[4096];
    const vmm_bridge_counts *n;
    vmm_lcmlog inlog, outlog;
    double in_speed = 0;
    int file_out = 0, out_append = 0;
    vmm_bridge_options opt;
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_err err;
    vmm_bridge *b = NULL;
    lcm_t *in = NULL, *out = NULL;
    int rc, use_rev = 0, file_in, status = 0, pass, quiet = 0, rk4 = 0, p0 = -1;
    const char *settings = NULL;
    struct sigaction sa;

    vmm_bridge_options_default(&opt);
    /* Two passes over one table: the first finds --settings; the settings file is read and the
       second pass lets the other options override it (as vmm filter). */
    for (pass = 0; pass < 2; pass++) {
        const opt_spec spec[] = {
            {"--ship", OPT_STR, &ship_path, NULL, 0, 0, NULL},
            {"--params", OPT_STR, &params_path, NULL, 0, 0, NULL},
            {"--lcm-url", OPT_STR, &in_url, NULL, 0, 0, NULL},
            {"--out-url", OPT_STR, &out_url, NULL, 0, 0, NULL},
            {"--thrust-from-rev", OPT_FLAG, &use_rev, NULL, 0, 0, NULL},
            {"--channel", OPT_STR, &opt.ch_meas, NULL, 0, 0, NULL},
            {"--state-channel", OPT_STR, &opt.ch_state, NULL, 0, 0, NULL},
            {"--pred-channel", OPT_STR, &opt.ch_pred, NULL, 0, 0, NULL},
            {"--pred-every", OPT_INT, &opt.pred_every, NULL, 0, 1000000000, NULL},
            {"--horizon", OPT_REAL, &opt.horizon, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--pred-step", OPT_REAL, &opt.pred_step, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--pred-h", OPT_REAL, &opt.pred_h, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--max-gap", OPT_REAL, &opt.max_gap, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--gap-factor", OPT_REAL, &opt.gap_factor, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--quiet", OPT_FLAG, &quiet, NULL, 0, 0, NULL},
            {"--settings", OPT_STR, &settings, NULL, 0, 0, NULL},
            {"--q-u", OPT_REAL, &opt.filter.q_u, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--q-v", OPT_REAL, &opt.filter.q_v, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--q-r", OPT_REAL, &opt.filter.q_r, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--e-pos", OPT_REAL, &opt.filter.e_pos, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--e-psi", OPT_REAL, &opt.filter.e_psi, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--h", OPT_REAL, &opt.filter.h, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--gate", OPT_REAL, &opt.filter.gate, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--rk4", OPT_FLAG, &rk4, NULL, 0, 0, NULL},
            {"--n-init", OPT_INT, &opt.filter.n_init, NULL, 0, 1000000000, NULL},
            {"--p0", OPT_CHOICE, &p0, NULL, 0, 0, "data|method"},
            {"--skip-corrupt", OPT_FLAG, &opt.skip_corrupt, NULL, 0, 0, NULL},
            {"--max-jump", OPT_REAL, &opt.max_jump, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--jump-confirm", OPT_INT, &opt.jump_confirm, NULL, 2, 1000000, NULL},
            OPT_END};
        const opt_spec *const tables[] = {spec, NULL};
        if (pass == 1) {
            if (!settings) break;
            vmm_bridge_options_default(&opt);
            if (vmm_filter_settings_read(&opt.filter, settings, &err)) {
                fprintf(stderr, "vmm bridge: %s\n", err.msg);
                return 1;
            }
        }
        rc = opts_parse("bridge", vmm_help_bridge, tables, argc, argv, 1, NULL, 0);
        if (rc) return rc == OPTS_HELP ? 0 : 2;
    }
    if (quiet) opt.verbose = 0;
    if (rk4) opt.filter.rk4 = 1;
    if (p0 >= 0) opt.filter.p0 = p0 == 1 ? VMM_P0_METHOD : VMM_P0_DATA;
    if (!ship_path || !params_path) return opts_usage("bridge", "--ship and --params are required");
    if (vmm_ship_read(&ship, ship_path, &err) || vmm_params_read(&model, &ship, params_path, &err)) {
        fprintf(stderr, "vmm bridge: %s\n", err.msg);
        return 1;
    }
    if (vmm_system_init(&sys, &ship, &model, use_rev ? VMM_THRUST_FROM_REV : VMM_THRUST_GIVEN)
        != VMM_OK) {
        fprintf(stderr, "vmm bridge: %s: %s: the mass matrix is singular\n", ship_path, params_path);
        return 1;
    }
    if (!in_url) in_url = getenv("LCM_DEFAULT_URL");
    {
        int w, app;
        double speed;
        file_in = vmm_lcmlog_url(in_path, sizeof in_path, &w, &app, &speed, in_url);
        if (file_in < 0) return opts_usage("bridge", "--lcm-url: bad or too long file:// URL");
        if (file_in && w) file_in = 0; /* a log being written: left to liblcm, as before */
        in_speed = speed;
        file_out = vmm_lcmlog_url(out_path, sizeof out_path, &w, &app, &speed, out_url);
        if (file_out < 0) return opts_usage("bridge", "--out-url: bad or too long file:// URL");
        if (file_out && !w) file_out = 0; /* a file:// URL for reading: liblcm refuses it */
        out_append = app;
    }
    if (file_in && !out_url)
        return opts_usage("bridge", "a file:// input needs --out-url (a log being read cannot be published to)");
    if (!file_in) {
        if (in_url && vmm_bridge_input_url(url, sizeof url, in_url))
            return opts_usage("bridge", "--lcm-url too long");
        in = lcm_create(in_url ? url : NULL);
        if (!in) {
            fprintf(stderr, "vmm bridge: cannot open the input provider '%s'\n",
                    in_url ? url : "(default)");
            return 1;
        }
    } else if (vmm_lcmlog_open(&inlog, in_path, &err)) {
        fprintf(stderr, "vmm bridge: %s\n", err.msg);
        return 1;
    }
    out = in;
    if (file_out) {
        if (vmm_lcmlog_create(&outlog, out_path, out_append ? "a" : "w", &err)) {
            fprintf(stderr, "vmm bridge: %s\n", err.msg);
            status = 1;
            goto close_in;
        }
    } else if (out_url) {
        out = lcm_create(out_url);
        if (!out) {
            fprintf(stderr, "vmm bridge: cannot open the output provider '%s'\n", out_url);
            status = 1;
            goto close_in;
        }
    }
    b = file_out ? vmm_bridge_new(&sys, &opt, vmm_lcmlog_emit, &outlog, &err)
                 : vmm_bridge_new(&sys, &opt, vmm_bridge_emit_lcm, out, &err);
    if (!b || (!file_in && vmm_bridge_subscribe(b, in, &err))) {
        fprintf(stderr, "vmm bridge: %s\n", err.msg);
        status = 1;
        goto close_out;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    fprintf(stderr, "vmm bridge: subscribed to '%s' on %s, states on '%s', predictions on '%s'\n",
            opt.ch_meas, file_in ? in_url : in_url ? url : "(default URL)", opt.ch_state,
            opt.ch_pred);

    if (file_in) {
        vmm_lcmlog_event ev;
        int64_t prev = 0;
        int have_prev = 0;
        rc = 0;
        while (!stop_flag && (rc = vmm_lcmlog_next(&inlog, &ev, &err)) > 0) {
            int64_t d;
            if (strcmp(ev.channel, opt.ch_meas)) continue;
            /* speed=S: the difference of the events' log times / S of real time (plausible
               differences only) */
            if (in_speed > 0 && have_prev && !vmm_utime_diff(&d, ev.utime, prev) && d > 0
                && d <= (int64_t)(opt.max_jump * 1e6)) {
                double sec = (double)d / 1e6 / in_speed;
                struct timespec ts;
                ts.tv_sec = (time_t)sec;
                ts.tv_nsec = (long)((sec - (double)ts.tv_sec) * 1e9);
                nanosleep(&ts, NULL);
            }
            prev = ev.utime;
            have_prev = 1;
            vmm_bridge_feed(b, ev.data, ev.datalen);
        }
        if (rc < 0) {
            fprintf(stderr, "vmm bridge: %s\n", err.msg);
            status = 1;
        }
    } else {
        while (!stop_flag) {
            rc = lcm_handle_timeout(in, 100);
            if (rc < 0) {
                if (stop_flag) break; /* the signal interrupted the wait */
                fprintf(stderr, "vmm bridge: lcm_handle failed\n");
                status = 1;
                break;
            }
        }
    }
    if (stop_flag) fprintf(stderr, "vmm bridge: signal received, stopping\n");
    if (file_out && vmm_lcmlog_close(&outlog, &err)) {
        fprintf(stderr, "vmm bridge: %s\n", err.msg);
        status = 1;
    }
    file_out = 0;
    n = vmm_bridge_counts_get(b);
    vmm_bridge_print_summary(stdout, b);
    if (file_in) printf("corrupt %lu\nskipped_bytes %lld\n", inlog.skipped_events,
                        inlog.skipped_bytes);
    if (fflush(stdout) || ferror(stdout)) {
        fprintf(stderr, "vmm bridge: cannot write the summary to stdout\n");
        status = 1;
    }
    if (n->publish_failed) {
        fprintf(stderr, "vmm bridge: %lu message(s) could not be published (states %lu, "
                "predictions %lu attempted)\n", n->publish_failed, n->states, n->predictions);
        status = 1;
    }
    if (file_in && inlog.skipped_events) {
        fprintf(stderr, "vmm bridge: %s: %lu corrupt stretch(es) of %lld bytes in all skipped, the "
                "first at byte %lld (%s)%s\n", in_path, inlog.skipped_events,
                inlog.skipped_bytes, inlog.first_skip, inlog.first_why,
                opt.skip_corrupt ? "" : "; --skip-corrupt accepts this");
        if (!opt.skip_corrupt) status = 1;
    }
    if (n->time_rejected) {
        fprintf(stderr, "vmm bridge: %lu message(s) with an implausible utime jump (over %g s) "
                "rejected%s\n", n->time_rejected, opt.max_jump,
                opt.skip_corrupt ? "" : "; --skip-corrupt accepts this");
        if (!opt.skip_corrupt) status = 1;
    }
close_out:
    if (file_out) vmm_lcmlog_close(&outlog, NULL);
    else if (out && out != in) lcm_destroy(out);
close_in:
    if (file_in) vmm_lcmlog_close(&inlog, NULL);
    else if (in) lcm_destroy(in);
    vmm_bridge_free(b);
    return status;
}
