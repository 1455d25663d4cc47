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
#include "vmm/host/ofile.h"
#include "vmm/invdyn.h"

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
    "                       e.g. 'file:///out.log?mode=w' (written by vmm: each event checked;\n"
    "                       mode=w to a temporary renamed into place at the end or at\n"
    "                       SIGINT/SIGTERM, discarded when the run fails: an old log is kept;\n"
    "                       mode=a appends in place)\n"
    "    --thrust-from-rev  thrust from the propeller model and the measured rev (else: thrust)\n"
    "    With --adapt the model is re-identified online and published on the model channel\n"
    "    (vmm.model_t: the coefficients in use with their standard errors, the running\n"
    "    estimate); the filter and the predictions switch to a candidate only when its mean NIS\n"
    "    over a test window is not worse than the model's. SIGUSR1 writes the model in use to\n"
    "    --model-out (atomically: never a half-written file); so does the end.\n"
    "    On SIGINT/SIGTERM or the end of an input log it prints a summary of counts. Exit 1\n"
    "    when a publish failed, or (unless --skip-corrupt) when corrupt log events were skipped\n"
    "    or implausible utimes rejected.\n" VMM_BRIDGE_OPTIONS_HELP
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

static volatile sig_atomic_t stop_flag, write_flag;
static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}
static void on_usr1(int sig)
{
    (void)sig;
    write_flag = 1;
}

/* The command's state from the options to the summary. */
typedef struct bridge_cli {
    const char *ship_path, *params_path, *in_url, *out_url, *settings, *prior_path, *model_out;
    char url[4096], in_path[4096], out_path[4096];
    vmm_lcmlog inlog, outlog;
    double in_speed;
    int file_in, file_out, out_append, use_rev, quiet, rk4, p0, pred_inline, source, block;
    int in_is_file; /* --lcm-url is a file:// URL (read by vmm or left to liblcm) */
    vmm_bridge_options opt;
    vmm_ship ship;
    vmm_model model, prior;
    vmm_system sys;
    double forgetting;
    double sigma_r;                           /* --sigma-r [deg/s]; NaN: not given */
    double kin_q_pos, kin_q_psi, gyro_bias_q; /* --kin-q-pos, --kin-q-psi, --kin-q-bias; NaN: not given */
    int kin_lag;                              /* --kin-lag; -1: not given */
    unsigned long writes;                     /* parameter files written */
    vmm_err err;
    vmm_bridge *b;
    lcm_t *in, *out;
} bridge_cli;

/* The options of the online adaptation: each needs --adapt (their order in seen[]). */
static const char *const adapt_only[] = {
    "--forgetting",    "--prior",        "--model-channel", "--model-every",   "--adapt-window",
    "--adapt-margin",  "--adapt-source", "--adapt-block",   "--adapt-horizon", "--nis-clip",
    "--outlier-ratio", "--outlier-hold", "--model-out",     "--kin-q-pos",     "--kin-q-psi",
    "--kin-lag",       "--kin-q-bias",   "--kin-split"};
#define N_ADAPT_ONLY (sizeof adapt_only / sizeof adapt_only[0])

/* The largest --kin-q-pos, --kin-q-psi, --kin-q-bias: at least 1e9 times each default; far larger
 * ones overflow the smoother's covariances (from about 1e20 on, a 10 Hz wPCC log gave adapt_used 0
 * without a word). */
#define KIN_Q_MAX 1e6

/* The options (two passes over one table: the first finds --settings; the settings file is read
 * and the second pass lets the other options override it, as vmm filter). -1: go on; else the
 * exit status. */
static int parse_options(bridge_cli *c, int argc, char **argv)
{
    vmm_bridge_options *opt = &c->opt;
    int pass, rc, seen[N_ADAPT_ONLY] = {0};
    size_t i;
    vmm_bridge_options_default(opt);
    for (pass = 0; pass < 2; pass++) {
        const opt_spec spec[] = {
            {"--ship", OPT_STR, &c->ship_path, NULL, 0, 0, NULL},
            {"--params", OPT_STR, &c->params_path, NULL, 0, 0, NULL},
            {"--lcm-url", OPT_STR, &c->in_url, NULL, 0, 0, NULL},
            {"--out-url", OPT_STR, &c->out_url, NULL, 0, 0, NULL},
            {"--thrust-from-rev", OPT_FLAG, &c->use_rev, NULL, 0, 0, NULL},
            {"--channel", OPT_STR, &opt->ch_meas, NULL, 0, 0, NULL},
            {"--state-channel", OPT_STR, &opt->ch_state, NULL, 0, 0, NULL},
            {"--pred-channel", OPT_STR, &opt->ch_pred, NULL, 0, 0, NULL},
            {"--pred-every", OPT_INT, &opt->pred_every, NULL, 0, 1000000000, NULL},
            {"--horizon", OPT_REAL, &opt->horizon, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--pred-step", OPT_REAL, &opt->pred_step, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--pred-h", OPT_REAL, &opt->pred_h, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--max-gap", OPT_REAL, &opt->max_gap, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--gap-factor", OPT_REAL, &opt->gap_factor, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--quiet", OPT_FLAG, &c->quiet, NULL, 0, 0, NULL},
            {"--pred-inline", OPT_FLAG, &c->pred_inline, NULL, 0, 0, NULL},
            {"--settings", OPT_STR, &c->settings, NULL, 0, 0, NULL},
            {"--q-u", OPT_REAL, &opt->filter.q_u, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--q-v", OPT_REAL, &opt->filter.q_v, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--q-r", OPT_REAL, &opt->filter.q_r, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--e-pos", OPT_REAL, &opt->filter.e_pos, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--e-psi", OPT_REAL, &opt->filter.e_psi, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--sigma-r", OPT_REAL, &c->sigma_r, NULL, 0, 1e3, NULL},
            {"--h", OPT_REAL, &opt->filter.h, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--gate", OPT_REAL, &opt->filter.gate, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--rk4", OPT_FLAG, &c->rk4, NULL, 0, 0, NULL},
            {"--n-init", OPT_INT, &opt->filter.n_init, NULL, 0, 1000000000, NULL},
            {"--p0", OPT_CHOICE, &c->p0, NULL, 0, 0, "data|method"},
            {"--skip-corrupt", OPT_FLAG, &opt->skip_corrupt, NULL, 0, 0, NULL},
            {"--max-jump", OPT_REAL, &opt->max_jump, NULL, -HUGE_VAL, HUGE_VAL, NULL},
            {"--jump-confirm", OPT_INT, &opt->jump_confirm, NULL, 2, 1000000, NULL},
            {"--adapt", OPT_FLAG, &opt->adapt, NULL, 0, 0, NULL},
            {"--forgetting", OPT_REAL, &c->forgetting, &seen[0], 1e-3, 1e12, NULL},
            {"--prior", OPT_STR, &c->prior_path, &seen[1], 0, 0, NULL},
            {"--model-channel", OPT_STR, &opt->ch_model, &seen[2], 0, 0, NULL},
            {"--model-every", OPT_INT, &opt->model_every, &seen[3], 1, 1000000000, NULL},
            {"--adapt-window", OPT_INT, &opt->adapt_window, &seen[4], 10, 10000000, NULL},
            {"--adapt-margin", OPT_REAL, &opt->adapt_margin, &seen[5], 0, HUGE_VAL, NULL},
            {"--adapt-source", OPT_CHOICE, &c->source, &seen[6], 0, 0, "ekf|kinematic"},
            {"--adapt-block", OPT_INT, &c->block, &seen[7], 2, VMM_ADAPT_MAX_BLOCK, NULL},
            {"--adapt-horizon", OPT_REAL, &opt->adapt_horizon, &seen[8], 0, 1e6, NULL},
            {"--nis-clip", OPT_REAL, &opt->nis_clip, &seen[9], 1e-6, HUGE_VAL, NULL},
            {"--outlier-ratio", OPT_REAL, &opt->outlier_ratio, &seen[10], 1, HUGE_VAL, NULL},
            {"--outlier-hold", OPT_INT, &opt->outlier_hold, &seen[11], 0, 1000000, NULL},
            {"--model-out", OPT_STR, &c->model_out, &seen[12], 0, 0, NULL},
            /* the spectral densities at most KIN_Q_MAX (> 0 and >= 0: vmm_bridge_options_check) */
            {"--kin-q-pos", OPT_REAL, &c->kin_q_pos, &seen[13], -HUGE_VAL, KIN_Q_MAX, NULL},
            {"--kin-q-psi", OPT_REAL, &c->kin_q_psi, &seen[14], -HUGE_VAL, KIN_Q_MAX, NULL},
            {"--kin-lag", OPT_INT, &c->kin_lag, &seen[15], 0, VMM_KINFILT_MAX_LAG, NULL},
            {"--kin-q-bias", OPT_REAL, &c->gyro_bias_q, &seen[16], -HUGE_VAL, KIN_Q_MAX, NULL},
            {"--kin-split", OPT_FLAG, &opt->kin_split, &seen[17], 0, 0, NULL},
            OPT_END};
        const opt_spec *const tables[] = {spec, NULL};
        if (pass == 1) {
            if (!c->settings) break;
            vmm_bridge_options_default(opt);
            if (vmm_filter_settings_read(&opt->filter, c->settings, &c->err)) {
                fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
                return 1;
            }
        }
        rc = opts_parse("bridge", vmm_help_bridge, tables, argc, argv, 1, NULL, 0);
        if (rc) return rc == OPTS_HELP ? 0 : 2;
    }
    if (c->quiet) opt->verbose = 0;
    if (c->forgetting == c->forgetting) opt->adapt_opt.T_forget = (vmm_real)c->forgetting; /* given */
    if (c->sigma_r == c->sigma_r) opt->sigma_r = c->sigma_r * VMM_PI_D / 180.0;            /* given */
    for (i = 0; i < N_ADAPT_ONLY && !opt->adapt; i++)
        if (seen[i])
            return opts_usage("bridge", "%s needs --adapt (an option of the online adaptation)",
                              adapt_only[i]);
    opt->pred_async = !c->pred_inline;
    if (c->rk4) opt->filter.rk4 = 1;
    if (c->p0 >= 0) opt->filter.p0 = c->p0 == 1 ? VMM_P0_METHOD : VMM_P0_DATA;
    if (c->source >= 0)
        opt->adapt_source = c->source == 1 ? VMM_BRIDGE_ADAPT_KINEMATIC : VMM_BRIDGE_ADAPT_EKF;
    /* an option of the other sample source would do nothing: bad usage, as without --adapt */
    for (i = 0; i < N_ADAPT_ONLY; i++) {
        const int kin = !strncmp(adapt_only[i], "--kin-", 6);
        const int ekf = !strncmp(adapt_only[i], "--outlier-", 10);
        if (seen[i] && kin && opt->adapt_source != VMM_BRIDGE_ADAPT_KINEMATIC)
            return opts_usage(
                "bridge", "%s needs --adapt-source kinematic (the default; ekf takes the filter's states)",
                adapt_only[i]);
        if (seen[i] && ekf && opt->adapt_source != VMM_BRIDGE_ADAPT_EKF)
            return opts_usage("bridge",
                              "%s needs --adapt-source ekf (the default, kinematic, has its own gate)",
                              adapt_only[i]);
    }
    if (c->block > 0) opt->adapt_opt.block = (size_t)c->block;
    /* the kinematic smoother's options: for its settings with and without a gyro alike */
    if (c->kin_q_pos == c->kin_q_pos) opt->kin_opt.q_pos = opt->kin_opt_gyro.q_pos = (vmm_real)c->kin_q_pos;
    if (c->kin_q_psi == c->kin_q_psi) opt->kin_opt.q_psi = opt->kin_opt_gyro.q_psi = (vmm_real)c->kin_q_psi;
    if (c->gyro_bias_q == c->gyro_bias_q)
        opt->kin_opt.q_bias = opt->kin_opt_gyro.q_bias = (vmm_real)c->gyro_bias_q;
    if (c->kin_lag >= 0) opt->kin_opt.lag = opt->kin_opt_gyro.lag = (size_t)c->kin_lag;
    if (!c->ship_path || !c->params_path) return opts_usage("bridge", "--ship and --params are required");
    /* the options vmm_bridge_new would refuse are bad usage: checked before anything is opened */
    if (vmm_bridge_options_check(opt, &c->err)) return opts_usage("bridge", "%s", c->err.msg);
    return -1;
}

/* The ship, the model and their system. 0, or 1 with a message. */
static int read_model(bridge_cli *c)
{
    if (vmm_ship_read(&c->ship, c->ship_path, &c->err) ||
        vmm_params_read(&c->model, &c->ship, c->params_path, &c->err)) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        return 1;
    }
    if (vmm_system_init(&c->sys, &c->ship, &c->model, c->use_rev ? VMM_THRUST_FROM_REV : VMM_THRUST_GIVEN) !=
        VMM_OK) {
        fprintf(stderr, "vmm bridge: %s: %s: the mass matrix is singular\n", c->ship_path, c->params_path);
        return 1;
    }
    if (c->prior_path) {
        if (vmm_params_read(&c->prior, &c->ship, c->prior_path, &c->err)) {
            fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
            return 1;
        }
        c->opt.prior = &c->prior;
    }
    return 0;
}

/* Which URLs are file:// logs read or written by vmm. -1: go on; else the exit status. */
static int resolve_urls(bridge_cli *c)
{
    int w, app;
    double speed;
    if (!c->in_url) c->in_url = getenv("LCM_DEFAULT_URL");
    c->file_in = vmm_lcmlog_url(c->in_path, sizeof c->in_path, &w, &app, &speed, c->in_url);
    if (c->file_in < 0) return opts_usage("bridge", "--lcm-url: bad or too long file:// URL");
    c->in_is_file = c->file_in;
    if (c->file_in && w) c->file_in = 0; /* a log being written: left to liblcm, as before */
    c->in_speed = speed;
    c->file_out = vmm_lcmlog_url(c->out_path, sizeof c->out_path, &w, &app, &speed, c->out_url);
    if (c->file_out < 0) return opts_usage("bridge", "--out-url: bad or too long file:// URL");
    if (c->file_out && !w) c->file_out = 0; /* a file:// URL for reading: liblcm refuses it */
    c->out_append = app;
    if (c->file_in && !c->out_url)
        return opts_usage("bridge",
                          "a file:// input needs --out-url (a log being read cannot be published to)");
    return -1;
}

/* No output is also an input (the same file by any name: exit 2) and --model-out, written only
 * at SIGUSR1 and the end, can be created (checked now, not after hours: exit 1). -1: go on; else
 * the exit status. */
static int check_outputs(bridge_cli *c)
{
    const char *ins[5];
    ins[0] = c->ship_path;
    ins[1] = c->params_path;
    ins[2] = c->prior_path;
    ins[3] = c->settings;
    ins[4] = c->in_is_file ? c->in_path : NULL;
    if ((c->file_out && vmm_check_output_not_input(c->out_path, ins, 5, &c->err)) ||
        (c->model_out && vmm_check_output_not_input(c->model_out, ins, 5, &c->err))) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        return 2;
    }
    if (c->model_out && c->file_out && vmm_path_same_target(c->model_out, c->out_path))
        return opts_usage("bridge", "--model-out names the same file as the --out-url log %s", c->out_path);
    if (c->model_out && vmm_ofile_check(c->model_out, &c->err)) {
        fprintf(stderr, "vmm bridge: --model-out %s\n", c->err.msg);
        return 1;
    }
    return -1;
}

/* Why the adaptation cannot start from the prior m (path: its file) with the options o, after a
 * failed vmm_bridge_new: vmm_adapt_check_prior's reason, named. 0 with why[size] set, or -1 when
 * the prior is not the cause. */
static int adapt_why(char *why, size_t size, const vmm_model *m, const vmm_adapt_opts *o, const char *path)
{
    static const char *const eq[3] = {"X", "Y", "N"};
    vmm_adapt_prior_fault f;
    int d;
    size_t t;
    char name[64] = "?";
    if (vmm_adapt_check_prior(&f, &d, &t, m, o) == VMM_OK) return -1;
    if (d >= 0 && t != (size_t)-1 && vmm_model_term_name(name, sizeof name, m, (vmm_dof)d, t) != VMM_OK)
        strcpy(name, "?");
    switch (f) {
    case VMM_ADAPT_PRIOR_TERMS:
        snprintf(why, size, "%s: more than %d terms in an equation", path, VMM_MAX_TERMS);
        break;
    case VMM_ADAPT_PRIOR_TIED_XR:
        snprintf(why, size, "%s: tied Y/N terms with x_r' = 0 (the rudder at midship)", path);
        break;
    case VMM_ADAPT_PRIOR_NO_FREE:
        snprintf(why, size, "%s: the %s equation has no free term (all fixed or tied): nothing to adapt",
                 path, eq[d]);
        break;
    case VMM_ADAPT_PRIOR_NONFINITE: snprintf(why, size, "%s: %s is not finite", path, name); break;
    case VMM_ADAPT_PRIOR_NO_SPREAD:
        snprintf(why, size,
                 "%s: the free terms of the %s equation are all 0 with no standard errors: the "
                 "estimate has no prior spread (give standard errors or nonzero values; first: %s)",
                 path, eq[d], name);
        break;
    default: return -1;
    }
    return 0;
}

/* The input provider or log. -1: go on; else the exit status (nothing to close). */
static int open_input(bridge_cli *c)
{
    if (!c->file_in) {
        if (c->in_url && vmm_bridge_input_url(c->url, sizeof c->url, c->in_url))
            return opts_usage("bridge", "--lcm-url too long");
        c->in = lcm_create(c->in_url ? c->url : NULL);
        if (!c->in) {
            fprintf(stderr, "vmm bridge: cannot open the input provider '%s'\n",
                    c->in_url ? c->url : "(default)");
            return 1;
        }
    } else if (vmm_lcmlog_open(&c->inlog, c->in_path, &c->err)) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        return 1;
    }
    return -1;
}

/* The output provider or log, and the bridge subscribed. 0, or 1 with a message (close_io
 * closes what was opened). */
static int open_output(bridge_cli *c)
{
    c->out = c->in;
    if (!c->file_out && c->out_url) {
        c->out = lcm_create(c->out_url);
        if (!c->out) {
            fprintf(stderr, "vmm bridge: cannot open the output provider '%s'\n", c->out_url);
            return 1;
        }
    }
    /* the bridge before the output log (it emits nothing yet): a model the adaptation cannot
       start from leaves no empty log behind */
    c->b = c->file_out ? vmm_bridge_new(&c->sys, &c->opt, vmm_lcmlog_emit, &c->outlog, &c->err)
                       : vmm_bridge_new(&c->sys, &c->opt, vmm_bridge_emit_lcm, c->out, &c->err);
    if (!c->b) {
        char why[512];
        if (c->opt.adapt && adapt_why(why, sizeof why, c->prior_path ? &c->prior : &c->model,
                                      &c->opt.adapt_opt, c->prior_path ? c->prior_path : c->params_path) == 0)
            fprintf(stderr, "vmm bridge: --adapt: the adaptation cannot start from the model: %s\n", why);
        else fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        c->file_out = 0;
        return 1;
    }
    if (c->file_out && vmm_lcmlog_create(&c->outlog, c->out_path, c->out_append ? "a" : "w", &c->err)) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        c->file_out = 0;
        return 1;
    }
    if (!c->file_in && vmm_bridge_subscribe(c->b, c->in, &c->err)) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        return 1;
    }
    return 0;
}

/* The model in use written to --model-out (SIGUSR1, the end). 0, or 1 with a message. */
static int write_model(bridge_cli *c)
{
    vmm_provenance prov;
    memset(&prov, 0, sizeof prov);
    prov.ship = c->ship_path;
    prov.procedure = "vmm bridge --adapt (the model in use: the last candidate that passed the NIS test)";
    prov.thrust = c->use_rev ? VMM_THRUST_FROM_REV : VMM_THRUST_GIVEN;
    if (vmm_bridge_write_params(c->b, &prov, c->model_out, &c->err)) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        return 1;
    }
    c->writes++;
    return 0;
}

/* A SIGUSR1 received: the model file written (or a line saying why not). */
static void on_write_request(bridge_cli *c)
{
    write_flag = 0;
    if (!c->model_out) {
        fprintf(stderr, "vmm bridge: SIGUSR1: no --model-out given, nothing written\n");
        return;
    }
    if (!write_model(c)) fprintf(stderr, "vmm bridge: SIGUSR1: model written to %s\n", c->model_out);
}

static void close_io(bridge_cli *c)
{
    if (c->file_out) vmm_lcmlog_discard(&c->outlog); /* an error before the end: mode=w keeps an old log */
    else if (c->out && c->out != c->in) lcm_destroy(c->out);
    if (c->file_in) vmm_lcmlog_close(&c->inlog, NULL);
    else if (c->in) lcm_destroy(c->in);
    vmm_bridge_free(c->b);
}

/* Feeds the measurements of an input log (paced by its speed=S). 0, or 1 on a read error. */
static int run_log(bridge_cli *c)
{
    vmm_lcmlog_event ev;
    int64_t prev = 0;
    int have_prev = 0, rc = 0;
    while (!stop_flag && (rc = vmm_lcmlog_next(&c->inlog, &ev, &c->err)) > 0) {
        int64_t d;
        if (strcmp(ev.channel, c->opt.ch_meas)) continue;
        /* speed=S: the difference of the events' log times / S of real time (plausible
           differences only) */
        if (c->in_speed > 0 && have_prev && !vmm_utime_diff(&d, ev.utime, prev) && d > 0 &&
            d <= (int64_t)(c->opt.max_jump * 1e6)) {
            double sec = (double)d / 1e6 / c->in_speed;
            struct timespec ts;
            ts.tv_sec = (time_t)sec;
            ts.tv_nsec = (long)((sec - (double)ts.tv_sec) * 1e9);
            nanosleep(&ts, NULL);
        }
        prev = ev.utime;
        have_prev = 1;
        vmm_bridge_feed(c->b, ev.data, ev.datalen);
        if (write_flag) on_write_request(c);
    }
    if (rc < 0) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        return 1;
    }
    return 0;
}

/* Handles LCM messages until a signal. 0, or 1 when lcm_handle failed. */
static int run_lcm(bridge_cli *c)
{
    while (!stop_flag) {
        int rc = lcm_handle_timeout(c->in, 100);
        vmm_bridge_poll(c->b); /* a prediction finished after the last message */
        if (write_flag) {
            on_write_request(c);
            if (rc < 0) continue; /* SIGUSR1 interrupted the wait */
        }
        if (rc < 0) {
            if (stop_flag) break; /* the signal interrupted the wait */
            fprintf(stderr, "vmm bridge: lcm_handle failed\n");
            return 1;
        }
    }
    return 0;
}

/* The last prediction, the output log closed, the summary and the exit status of the counts. */
static int finish(bridge_cli *c, int status)
{
    const vmm_bridge_counts *n;
    int run_failed = status;
    if (stop_flag) fprintf(stderr, "vmm bridge: signal received, stopping\n");
    vmm_bridge_flush(c->b); /* the last prediction requested is published before the end */
    if (c->opt.adapt) {
        if (vmm_bridge_model_final(c->b)) status = 1; /* counted in publish_failed */
        if (c->model_out && write_model(c)) status = 1;
    }
    /* the end of the input or SIGINT/SIGTERM (a clean stop): the log so far is the result and is
       committed (mode=w renames it into place); a failed run or a lost event discards it */
    if (c->file_out && run_failed) {
        vmm_lcmlog_discard(&c->outlog);
        fprintf(stderr, "vmm bridge: %s: the output log was not written (the run failed)\n", c->out_path);
    } else if (c->file_out && vmm_lcmlog_close(&c->outlog, &c->err)) {
        fprintf(stderr, "vmm bridge: %s\n", c->err.msg);
        status = 1;
    }
    c->file_out = 0;
    n = vmm_bridge_counts_get(c->b);
    vmm_bridge_print_summary(stdout, c->b);
    if (c->file_in)
        printf("corrupt %lu\nskipped_bytes %lld\n", c->inlog.skipped_events, c->inlog.skipped_bytes);
    if (fflush(stdout) || ferror(stdout)) {
        fprintf(stderr, "vmm bridge: cannot write the summary to stdout\n");
        status = 1;
    }
    if (n->publish_failed) {
        fprintf(stderr,
                "vmm bridge: %lu message(s) could not be published (states %lu, "
                "predictions %lu attempted)\n",
                n->publish_failed, n->states, n->predictions);
        status = 1;
    }
    if (c->file_in && c->inlog.skipped_events) {
        fprintf(stderr,
                "vmm bridge: %s: %lu corrupt stretch(es) of %lld bytes in all skipped, the "
                "first at byte %lld (%s)%s\n",
                c->in_path, c->inlog.skipped_events, c->inlog.skipped_bytes, c->inlog.first_skip,
                c->inlog.first_why, c->opt.skip_corrupt ? "" : "; --skip-corrupt accepts this");
        if (!c->opt.skip_corrupt) status = 1;
    }
    if (n->time_rejected) {
        fprintf(stderr,
                "vmm bridge: %lu message(s) with an implausible utime jump (over %g s) "
                "rejected%s\n",
                n->time_rejected, c->opt.max_jump,
                c->opt.skip_corrupt ? "" : "; --skip-corrupt accepts this");
        if (!c->opt.skip_corrupt) status = 1;
    }
    return status;
}

int vmm_cmd_bridge(int argc, char **argv)
{
    bridge_cli *c = calloc(1, sizeof *c);
    struct sigaction sa;
    int rc;
    if (!c) {
        fprintf(stderr, "vmm bridge: out of memory\n");
        return 1;
    }
    c->p0 = -1;
    c->source = -1;
    c->forgetting = NAN; /* not given: the estimator's default */
    c->sigma_r = NAN;    /* not given: the bridge's default */
    c->kin_q_pos = c->kin_q_psi = c->gyro_bias_q = NAN;
    c->kin_lag = -1;
    if ((rc = parse_options(c, argc, argv)) >= 0 || (rc = read_model(c)) > 0 || (rc = resolve_urls(c)) >= 0 ||
        (rc = check_outputs(c)) >= 0 || (rc = open_input(c)) >= 0) {
        free(c);
        return rc;
    }
    if (open_output(c) == 0) {
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, NULL);
        sigaction(SIGTERM, &sa, NULL);
        sa.sa_handler = on_usr1;
        sigaction(SIGUSR1, &sa, NULL);
        fprintf(stderr, "vmm bridge: subscribed to '%s' on %s, states on '%s', predictions on '%s'\n",
                c->opt.ch_meas,
                c->file_in  ? c->in_url
                : c->in_url ? c->url
                            : "(default URL)",
                c->opt.ch_state, c->opt.ch_pred);
        rc = finish(c, c->file_in ? run_log(c) : run_lcm(c));
    } else {
        rc = 1;
    }
    close_io(c);
    free(c);
    return rc;
}
