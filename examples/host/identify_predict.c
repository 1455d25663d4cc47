/* examples/host/identify_predict.c -- the host library from a program of one's own: read a ship
 * and runs, filter one run (EKF + RTS), identify a MAVMM from all runs (the method's passes:
 * filter and smooth, inverse dynamics, least squares), write it as a parameter file, and
 * predict the 35 deg turning circle with it.
 *
 *   make install PREFIX=$HOME/.local
 *   cc -std=c99 -o identify_predict examples/host/identify_predict.c \
 *       $(PKG_CONFIG_PATH=$HOME/.local/lib/pkgconfig pkg-config --cflags --libs vmm-host)
 *   LD_LIBRARY_PATH=$HOME/.local/lib ./identify_predict data/wpcc.ship out.params RUN.csv...
 * (the libraries after the source: the linker takes from a library only what the objects
 * before it need; or `make examples-host` in the source tree: build/examples/identify_predict). */
#include <stdio.h>
#include <stdlib.h>

#include "vmm/brix.h"
#include "vmm/config.h"
#include "vmm/dynamics.h"
#include "vmm/host/filter.h"
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/metrics.h"
#include "vmm/host/run.h"
#include "vmm/host/version.h"
#include "vmm/system.h"

static int fail(const vmm_err *err)
{
    fprintf(stderr, "identify_predict: %s\n", err->msg);
    return 1;
}

int main(int argc, char **argv)
{
    vmm_ship ship;
    vmm_model brix;
    vmm_system sys;
    vmm_err err = VMM_ERR_INIT;
    vmm_run *runs;
    const vmm_run **rp;
    const char *const *names;
    vmm_identify_opts o;
    vmm_identify_result *res;
    vmm_smoothed_run sm;
    vmm_filter_settings fs;
    vmm_manoeuvre man;
    vmm_metrics met;
    size_t nruns, r;
    int rc = 1;
    if (argc < 4) {
        fprintf(stderr, "usage: identify_predict SHIP OUT.params RUN.csv...\n");
        return 2;
    }
    printf("vmm %s\n", vmm_version());
    if (vmm_ship_read(&ship, argv[1], &err)) return fail(&err);
    nruns = (size_t)(argc - 3);
    names = (const char *const *)(argv + 3);
    runs = calloc(nruns, sizeof *runs);
    rp = calloc(nruns, sizeof *rp);
    res = calloc(1, sizeof *res); /* large: fixed-size regressions */
    if (!runs || !rp || !res) return 1;
    for (r = 0; r < nruns; r++) {
        if (vmm_run_read(&runs[r], names[r], &err)) goto done;
        rp[r] = &runs[r];
    }

    /* 1. filter the first run with the semi-empirical model (method sec. 6 and 7) */
    if (vmm_brix(&brix, &ship, VMM_XUDOT_PUBLISHED) != VMM_OK ||
        vmm_system_init(&sys, &ship, &brix, VMM_THRUST_GIVEN) != VMM_OK) {
        fprintf(stderr, "identify_predict: %s: not a usable ship\n", argv[1]);
        goto done;
    }
    vmm_filter_settings_default(&fs);
    if (vmm_smoothed_run_filter(&sm, &runs[0], names[0], &sys, &fs, 0.0, 0.1, 0, &err)) goto done;
    printf("%s: %zu smoothed samples, last u %.4f m/s\n", names[0], sm.n,
           (double)VMM_STATE_AT(sm.x, sm.n - 1)[VMM_U]);
    vmm_smoothed_run_free(&sm);

    /* 2. identify a MAVMM from all runs (vmm identify's procedure and defaults) */
    vmm_identify_opts_default(&o);
    o.kind = VMM_MAVMM;
    if (vmm_identify(res, &ship, rp, names, nruns, &o, &err)) goto done;
    printf("identified from %zu samples: R^2 X %.4f Y %.4f N %.4f\n", res->nsamples, res->r2[0], res->r2[1],
           res->r2[2]);
    {
        vmm_provenance prov = {argv[1], names, nruns, "examples/host/identify_predict (MAVMM, defaults)",
                               VMM_THRUST_GIVEN, vmm_version()};
        if (vmm_params_write_prov(&res->model, &prov, argv[2], &err)) goto done;
    }

    /* 3. predict the 35 deg turning circle with the identified model */
    if (vmm_system_init(&sys, &ship, &res->model, VMM_THRUST_GIVEN) != VMM_OK) goto done;
    vmm_manoeuvre_default(&man, &ship);
    if (vmm_manoeuvre_parse(&man, NULL, "turning:35", &err)) goto done;
    if (vmm_predict_manoeuvre(&met, &sys, &man, NULL, NULL, &err)) goto done;
    printf("turning circle 35 deg: advance %.3f m, tactical diameter %.3f m\n", met.advance,
           met.tactical_diameter);
    rc = 0;
done:
    if (rc && err.msg[0]) fail(&err);
    vmm_identify_result_free(res);
    for (r = 0; r < nruns; r++) vmm_run_free(&runs[r]);
    free(runs);
    free(rp);
    free(res);
    return rc;
}
