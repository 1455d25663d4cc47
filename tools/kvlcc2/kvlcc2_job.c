/* tools/kvlcc2/kvlcc2_job.c -- the driver of `make kvlcc2` (mk/kvlcc2.mk): the KVLCC2 model
 * development of method.md sec. 10 on the HSVA runs (tools/kvlcc2/kvlcc2.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kvlcc2.h"

static const char help[] =
    "kvlcc2_job [--data DIR] [--runs DIR] [--ship S] [--ref-params P] [--ref-ship S] [--out DIR]\n"
    "           [--passes N] [--ntrain N] [--speed U0] [--rev N] [--rudder-rate D]\n"
    "           [--integrator cvode|rk4]\n"
    "    the KVLCC2 model development (method sec. 10) on the 13 HSVA runs: propeller model,\n"
    "    MAVMM with predicted thrust (training = 12 runs, validation = Z_35_05, final = all 13),\n"
    "    validation RMSE, turning circles and zigzags; prints the report\n"
    "    --data DIR        the HSVA data (default data/kvlcc2/hsva)\n"
    "    --runs DIR        the runs converted by vmm convert, DIR/Z_05_01.csv ... (default: read\n"
    "                      the .dat files of --data directly)\n"
    "    --ship S          main particulars (default data/kvlcc2.ship)\n"
    "    --ref-params P    the published MAVMM for comparison (default data/kvlcc2_mavmm.params)\n"
    "    --ref-ship S      its ship with the published propeller model (default data/kvlcc2.ship)\n"
    "    --out DIR         writes DIR/mavmm.params, DIR/kvlcc2.ship, DIR/train_mavmm.params,\n"
    "                      DIR/train.ship, DIR/validation_sim.csv\n"
    "    --passes N        identification passes (default 2)\n"
    "    --ntrain N        use only the first N training runs (default 12)\n"
    "    the prediction conditions (printed with the predictions; make kvlcc2 and make report pass\n"
    "    the same ones, mk/kvlcc2.mk):\n"
    "    --speed U0        approach speed [m/s] (default 1.18)\n"
    "    --rev N           constant propeller rev [1/s] (default 10.3)\n"
    "    --rudder-rate D   rudder rate [deg/s] (default 16)\n"
    "    --integrator I    cvode (default) or rk4, default tolerances\n"
    "    exit status 0, 1 on an error, 3 when the data directory is absent";

/* One option A with its value V into o. 0, or 2 with a message. */
static int set_option(vmm_kvlcc2_opts *o, const char *a, const char *v)
{
    char *e;
    if (!strcmp(a, "--data")) o->data_dir = v;
    else if (!strcmp(a, "--runs")) o->run_dir = v;
    else if (!strcmp(a, "--ship")) o->ship_path = v;
    else if (!strcmp(a, "--ref-params")) o->ref_params = v;
    else if (!strcmp(a, "--ref-ship")) o->ref_ship = v;
    else if (!strcmp(a, "--out")) o->out_dir = v;
    else if (!strcmp(a, "--speed") || !strcmp(a, "--rev") || !strcmp(a, "--rudder-rate")) {
        double x = strtod(v, &e);
        if (e == v || *e || !(x > 0 && x < 1e6)) {
            fprintf(stderr, "kvlcc2_job: %s: expected a positive number, got '%s'\n", a, v);
            return 2;
        }
        if (!strcmp(a, "--speed")) o->approach_speed = x;
        else if (!strcmp(a, "--rev")) o->rev = x;
        else o->rudder_rate_deg = x;
    } else if (!strcmp(a, "--integrator")) {
        if (!strcmp(v, "cvode")) o->integrator = VMM_SIM_CVODE;
        else if (!strcmp(v, "rk4")) o->integrator = VMM_SIM_RK4;
        else {
            fprintf(stderr, "kvlcc2_job: --integrator: expected cvode or rk4, got '%s'\n", v);
            return 2;
        }
    } else if (!strcmp(a, "--passes") || !strcmp(a, "--ntrain")) {
        long n = strtol(v, &e, 10);
        if (*e || n < 1 || n > 12) {
            fprintf(stderr, "kvlcc2_job: %s: expected a whole number 1..12, got '%s'\n", a, v);
            return 2;
        }
        if (a[2] == 'p') o->passes = (int)n;
        else o->ntrain = (int)n;
    } else {
        fprintf(stderr, "kvlcc2_job: unknown option %s\n%s\n", a, help);
        return 2;
    }
    return 0;
}

/* -1: go on; else the exit status (--help: 0). */
static int parse_options(vmm_kvlcc2_opts *o, int argc, char **argv)
{
    int i;
    vmm_kvlcc2_opts_default(o);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            printf("%s\n", help);
            return 0;
        }
        if (!v) {
            fprintf(stderr, "kvlcc2_job: unknown option or missing value: %s\n%s\n", a, help);
            return 2;
        }
        if (set_option(o, a, v)) return 2;
        i++;
    }
    return -1;
}

int main(int argc, char **argv)
{
    vmm_kvlcc2_opts o;
    vmm_kvlcc2_result *res;
    vmm_err err;
    int rc = parse_options(&o, argc, argv);
    if (rc >= 0) return rc;
    res = malloc(sizeof *res);
    if (!res) {
        fprintf(stderr, "kvlcc2_job: out of memory\n");
        return 1;
    }
    if (vmm_kvlcc2_run(res, &o, stdout, &err)) {
        fprintf(stderr, "kvlcc2_job: %s\n", err.msg);
        free(res);
        return strstr(err.msg, "KVLCC2 data not found") ? 3 : 1;
    }
    if (o.out_dir)
        printf("wrote %s/mavmm.params %s/kvlcc2.ship %s/train_mavmm.params %s/train.ship\n", o.out_dir,
               o.out_dir, o.out_dir, o.out_dir);
    free(res);
    return 0;
}
