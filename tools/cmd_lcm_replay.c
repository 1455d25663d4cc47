/* tools/cmd_lcm_replay.c -- `vmm lcm-replay RUN.csv --lcm-url URL`: a run file as measurements. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/lcm.h>

#include "cmds.h"
#include "vmm/lcm_codec.h"
#include "vmm/host/bridge.h"
#include "vmm/host/run.h"

const char vmm_help_lcm_replay[] =
    "vmm lcm-replay RUN.csv [--lcm-url URL] [--channel C] [--utime0 US]\n"
    "    publishes every row of a run file as a vmm.measurement_t (utime = round(time * 1e6)\n"
    "    + US), as fast as the provider takes them, e.g. into 'file:///PATH?mode=w'. Columns\n"
    "    x0 y0 psi delta thrust rev: a missing column or an empty/NaN value clears the field's\n"
    "    valid bit. Channel default VMM_MEASUREMENT; URL default LCM_DEFAULT_URL.\n";

int vmm_cmd_lcm_replay(int argc, char **argv)
{
    static const char *cols[6] = {"x0", "y0", "psi", "delta", "thrust", "rev"};
    const char *path = NULL, *url = NULL, *channel = VMM_BRIDGE_CH_MEAS;
    static const char *const req[] = {"time", NULL};
    long long utime0 = 0;
    vmm_run run;
    vmm_err err;
    lcm_t *lcm;
    int i, ci[6], ct;
    size_t k, nfail = 0;

    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--lcm-url") && i + 1 < argc) url = argv[++i];
        else if (!strcmp(argv[i], "--channel") && i + 1 < argc) channel = argv[++i];
        else if (!strcmp(argv[i], "--utime0") && i + 1 < argc) {
            char *end;
            utime0 = strtoll(argv[++i], &end, 10);
            if (*end || end == argv[i]) {
                fprintf(stderr, "vmm lcm-replay: option --utime0: '%s' is not an integer\n", argv[i]);
                return 2;
            }
        } else if (argv[i][0] != '-' && !path) path = argv[i];
        else {
            fprintf(stderr, "vmm lcm-replay: unknown or incomplete option '%s'\nusage: %s", argv[i],
                    vmm_help_lcm_replay);
            return 2;
        }
    }
    if (!path) {
        fprintf(stderr, "vmm lcm-replay: a run file is required\nusage: %s", vmm_help_lcm_replay);
        return 2;
    }
    vmm_run_init(&run);
    if (vmm_run_read(&run, path, &err) || vmm_run_require(&run, path, req, &err)
        || vmm_run_require_finite(&run, path, "time", &err)) {
        fprintf(stderr, "vmm lcm-replay: %s\n", err.msg);
        vmm_run_free(&run);
        return 1;
    }
    ct = vmm_run_col(&run, "time");
    for (i = 0; i < 6; i++) ci[i] = vmm_run_col(&run, cols[i]);
    lcm = lcm_create(url);
    if (!lcm) {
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
        memset(&m, 0, sizeof m);
        if (!(fabs(t) < 9e18)) {
            fprintf(stderr, "vmm lcm-replay: %s:%zu: column 'time': out of range\n", path,
                    vmm_run_line(&run, k));
            lcm_destroy(lcm);
            vmm_run_free(&run);
            return 1;
        }
        m.utime = (int64_t)llround(t) + utime0;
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
        vmm_lcm_measurement_encode(buf, sizeof buf, &len, &m);
        if (lcm_publish(lcm, channel, buf, (unsigned)len) < 0) nfail++;
    }
    lcm_destroy(lcm);
    printf("published %zu\nfailed %zu\n", run.n - nfail, nfail);
    vmm_run_free(&run);
    return nfail ? 1 : 0;
}
