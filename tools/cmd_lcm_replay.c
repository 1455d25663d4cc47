/* tools/cmd_lcm_replay.c -- `vmm lcm-replay RUN.csv --lcm-url URL`: a run file as measurements. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/lcm_codec.h"
#include "vmm/host/bridge.h"
#include "vmm/host/lcmlog.h"
#include "vmm/host/run.h"

const char vmm_help_lcm_replay[] =
    "vmm lcm-replay RUN.csv [--lcm-url URL] [--channel C] [--utime0 US]\n"
    "    publishes every row of a run file as a vmm.measurement_t (utime = round(time * 1e6)\n"
    "    + US), as fast as the provider takes them, e.g. into 'file:///PATH?mode=w'. Columns\n"
    "    x0 y0 psi delta thrust rev: a missing column or an empty/NaN value clears the field's\n"
    "    valid bit. Channel default VMM_MEASUREMENT; URL default LCM_DEFAULT_URL. A file://\n"
    "    log (mode=w or mode=a) is written by vmm, each event checked; exit 1 when any\n"
    "    message could not be published or written.\n"
    "    --utime0 US  a whole number of microseconds, |US| <= 1e17 (about 3170 years)\n"
    "    RUN.csv '-': standard input. The counts (published, failed) go to standard error.\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

/* the range of --utime0: with |time * 1e6| < 9e18 the sum cannot overflow int64 */
#define VMM_UTIME0_MAX 1e17

int vmm_cmd_lcm_replay(int argc, char **argv)
{
    static const char *cols[6] = {"x0", "y0", "psi", "delta", "thrust", "rev"};
    const char *path = NULL, *url = NULL, *channel = VMM_BRIDGE_CH_MEAS;
    static const char *const req[] = {"time", NULL};
    long long utime0 = 0;
    vmm_run run;
    vmm_err err;
    lcm_t *lcm = NULL;
    vmm_lcmlog log;
    char log_path[4096];
    int i, ci[6], ct, file_out, w = 0, app = 0;
    double speed;
    size_t k, nfail = 0;

    {
        const opt_spec spec[] = {
            {"--lcm-url", OPT_STR, &url, NULL, 0, 0, NULL},
            {"--channel", OPT_STR, &channel, NULL, 0, 0, NULL},
            {"--utime0", OPT_I64, &utime0, NULL, -VMM_UTIME0_MAX, VMM_UTIME0_MAX, NULL},
            OPT_END};
        const opt_spec *const tables[] = {spec, NULL};
        const char *files[1];
        opt_list pos;
        int rc;
        pos.v = files;
        pos.n = 0;
        rc = opts_parse("lcm-replay", vmm_help_lcm_replay, tables, argc, argv, 1, &pos, 1);
        if (rc) return rc == OPTS_HELP ? 0 : 2;
        if (!pos.n) return opts_usage("lcm-replay", "a run file is required ('-': standard input)");
        path = pos.v[0];
    }
    vmm_run_init(&run);
    if (vmm_run_read(&run, opts_in_path(path), &err) || vmm_run_require(&run, path, req, &err)
        || vmm_run_require_finite(&run, path, "time", &err)) {
        fprintf(stderr, "vmm lcm-replay: %s\n", err.msg);
        vmm_run_free(&run);
        return 1;
    }
    ct = vmm_run_col(&run, "time");
    for (i = 0; i < 6; i++) ci[i] = vmm_run_col(&run, cols[i]);
    file_out = vmm_lcmlog_url(log_path, sizeof log_path, &w, &app, &speed, url);
    if (file_out < 0 || (file_out && !w)) {
        fprintf(stderr, "vmm lcm-replay: option --lcm-url: '%s': a file:// URL needs mode=w or "
                "mode=a and a path\n", url);
        vmm_run_free(&run);
        return 2;
    }
    if (file_out) {
        if (vmm_lcmlog_create(&log, log_path, app ? "a" : "w", &err)) {
            fprintf(stderr, "vmm lcm-replay: %s\n", err.msg);
            vmm_run_free(&run);
            return 1;
        }
    } else if (!(lcm = lcm_create(url))) {
        fprintf(stderr, "vmm lcm-replay: cannot open the provider '%s'\n", url ? url : "(default)");
        vmm_run_free(&run);
        return 1;
    }
    for (k = 0; k < run.n; k++) {
        vmm_lcm_measurement m;
        unsigned char buf[VMM_LCM_MEASUREMENT_SIZE];
        double v[6];
        size_t len;
        double t = VMM_RUN_AT(&run, k, ct) * 1e6;
        long long ut;
        memset(&m, 0, sizeof m);
        ut = fabs(t) < 9e18 ? llround(t) : 0;
        if (!(fabs(t) < 9e18) || (utime0 > 0 && ut > INT64_MAX - utime0)
            || (utime0 < 0 && ut < INT64_MIN - utime0)) {
            fprintf(stderr, "vmm lcm-replay: %s:%zu: column 'time': utime out of range%s\n", path,
                    vmm_run_line(&run, k), fabs(t) < 9e18 ? " with --utime0" : "");
            if (file_out) vmm_lcmlog_close(&log, NULL);
            else lcm_destroy(lcm);
            vmm_run_free(&run);
            return 1;
        }
        m.utime = (int64_t)(ut + utime0);
        for (i = 0; i < 6; i++) {
            v[i] = ci[i] >= 0 ? VMM_RUN_AT(&run, k, ci[i]) : NAN;
            if (isfinite(v[i])) m.valid = (int8_t)(m.valid | (1 << i));
        }
        m.x0 = v[0];
        m.y0 = v[1];
        m.psi = v[2];
        m.delta = v[3];
        m.thrust = v[4];
        m.rev = v[5];
        if (vmm_lcm_measurement_encode(buf, sizeof buf, &len, &m) != VMM_OK) nfail++;
        else if (file_out ? vmm_lcmlog_emit(&log, channel, buf, len) != 0
                          : lcm_publish(lcm, channel, buf, (unsigned)len) < 0)
            nfail++;
    }
    if (file_out) {
        if (vmm_lcmlog_close(&log, &err)) {
            fprintf(stderr, "vmm lcm-replay: %s\n", err.msg);
            if (!nfail) nfail = run.n; /* the final flush lost what was buffered */
        }
    } else {
        lcm_destroy(lcm);
    }
    fprintf(stderr, "published %zu\nfailed %zu\n", run.n - nfail, nfail);
    if (nfail) fprintf(stderr, "vmm lcm-replay: %zu of %zu messages could not be published\n",
                       nfail, run.n);
    vmm_run_free(&run);
    return nfail ? 1 : 0;
}
