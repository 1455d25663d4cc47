/* tools/cmd_bridge.c -- `vmm bridge`: the live EKF over LCM (vmm/host/bridge.h). */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmds.h"
#include "vmm/host/bridge.h"
#include "vmm/host/io.h"

const char vmm_help_bridge[] =
    "vmm bridge --ship S --params P [--lcm-url URL] [--out-url URL] [--thrust-from-rev] [options]\n"
    "    subscribes to measurements (vmm.measurement_t), runs one EKF step per message (dt from\n"
    "    the utime difference), publishes a vmm.filtered_state_t per message and every K\n"
    "    messages a vmm.prediction_t (the state simulated T s ahead, controls held).\n"
    "    --lcm-url URL      input provider (default: LCM_DEFAULT_URL); a file:// URL for reading\n"
    "                       gets speed=0 unless it sets a speed; the bridge ends at its end\n"
    "    --out-url URL      output provider (default: the input's; required for file:// input),\n"
    "                       e.g. 'file:///out.log?mode=w'\n"
    "    --thrust-from-rev  thrust from the propeller model and the measured rev (else: thrust)\n"
    "    On SIGINT/SIGTERM or the end of an input log it prints a summary of counts.\n"
    VMM_BRIDGE_OPTIONS_HELP;

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

static int usage(const char *msg)
{
    fprintf(stderr, "vmm bridge: %s\nusage: %s", msg, vmm_help_bridge);
    return 2;
}

int vmm_cmd_bridge(int argc, char **argv)
{
    const char *ship_path = NULL, *params_path = NULL, *in_url = NULL, *out_url = NULL;
    char url[4096];
    vmm_bridge_options opt;
    vmm_ship ship;
    vmm_model model;
    vmm_system sys;
    vmm_err err;
    vmm_bridge *b;
    lcm_t *in, *out;
    int i, rc, use_rev = 0, file_in, status = 0;
    struct sigaction sa;

    vmm_bridge_options_default(&opt);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int r = vmm_bridge_option(&opt, argc, argv, &i, &err);
        if (r < 0) return usage(err.msg);
        if (r > 0) continue;
        if (!strcmp(a, "--ship") && i + 1 < argc) ship_path = argv[++i];
        else if (!strcmp(a, "--params") && i + 1 < argc) params_path = argv[++i];
        else if (!strcmp(a, "--lcm-url") && i + 1 < argc) in_url = argv[++i];
        else if (!strcmp(a, "--out-url") && i + 1 < argc) out_url = argv[++i];
        else if (!strcmp(a, "--thrust-from-rev")) use_rev = 1;
        else {
            snprintf(err.msg, sizeof err.msg, "unknown or incomplete option '%s'", a);
            return usage(err.msg);
        }
    }
    if (!ship_path || !params_path) return usage("--ship and --params are required");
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
    file_in = in_url && !strncmp(in_url, "file://", 7) && (!strstr(in_url, "mode=")
                                                           || strstr(in_url, "mode=r"));
    if (file_in && !out_url)
        return usage("a file:// input needs --out-url (a log being read cannot be published to)");
    if (in_url && vmm_bridge_input_url(url, sizeof url, in_url)) return usage("--lcm-url too long");
    in = lcm_create(in_url ? url : NULL);
    if (!in) {
        fprintf(stderr, "vmm bridge: cannot open the input provider '%s'\n", in_url ? url : "(default)");
        return 1;
    }
    out = in;
    if (out_url) {
        out = lcm_create(out_url);
        if (!out) {
            fprintf(stderr, "vmm bridge: cannot open the output provider '%s'\n", out_url);
            lcm_destroy(in);
            return 1;
        }
    }
    b = vmm_bridge_new(&sys, &opt, vmm_bridge_emit_lcm, out, &err);
    if (!b || vmm_bridge_subscribe(b, in, &err)) {
        fprintf(stderr, "vmm bridge: %s\n", err.msg);
        if (out != in) lcm_destroy(out);
        lcm_destroy(in);
        vmm_bridge_free(b);
        return 1;
    }
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    fprintf(stderr, "vmm bridge: subscribed to '%s' on %s, states on '%s', predictions on '%s'\n",
            opt.ch_meas, in_url ? url : "(default URL)", opt.ch_state, opt.ch_pred);

    while (!stop_flag) {
        rc = lcm_handle_timeout(in, 100);
        if (rc < 0) {
            if (stop_flag) break; /* the signal interrupted the wait */
            if (!file_in) {
                fprintf(stderr, "vmm bridge: lcm_handle failed\n");
                status = 1;
            }
            break; /* the end of the input log */
        }
    }
    if (stop_flag) fprintf(stderr, "vmm bridge: signal received, stopping\n");
    vmm_bridge_print_summary(stdout, b);
    fflush(stdout);
    if (out != in) lcm_destroy(out);
    lcm_destroy(in);
    vmm_bridge_free(b);
    return status;
}
