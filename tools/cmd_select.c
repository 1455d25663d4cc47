/* tools/cmd_select.c -- `vmm select`: model development by holdout (method.md sec. 10). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmds.h"
#include "vmm/host/select.h"
#include "vmm/host/io.h"

const char vmm_help_select[] =
    "vmm select --ship S [--passes N] [--train N --validation N] RUN.csv...\n"
    "    model development (method sec. 10): sorts the runs by the size of their rudder angles,\n"
    "    yaw rates and drift angles (each normalised by its largest value, summed): the smallest\n"
    "    train, the medium validate, the largest test (default thirds). Trains LVMM, AVMM and\n"
    "    MAVMM on the training runs (vmm identify's procedure), scores each on the validation\n"
    "    runs by simulation RMSE (controls replayed from the first smoothed state) and\n"
    "    force-prediction R^2, prints the table, retrains the best (lowest RMSE) on training +\n"
    "    validation and prints its test-set RMSE, R^2 and coefficients. Features the training\n"
    "    runs cannot separate are fixed at 0 (vmm identify --drop-collinear).\n"
    "      --passes N              identification passes per candidate (default 2, 1..20)\n"
    "      --train N --validation N  runs in the training and validation sets (default: thirds,\n"
    "                              the training set gets the remainder; the rest is the test set)\n"
    "      --output-error          refine every candidate by the output-error method (vmm identify\n"
    "                              --output-error; the AVMM takes a while: ~60 parameters)\n"
    "      --covariances wide|refine|wpcc|kvlcc2, --thrust-from-rev, --xudot physical|published as vmm identify";

int vmm_cmd_select(int argc, char **argv)
{
    const char *ship_path = NULL, *preset = "wide";
    const char **names = calloc((size_t)argc + 1, sizeof *names);
    vmm_run *runs = NULL;
    const vmm_run **rp = NULL;
    size_t nruns = 0, r;
    vmm_select_opts o;
    vmm_ship ship;
    vmm_err err = VMM_ERR_INIT;
    int i, rc = 1;
    if (!names) return 1;
    memset(&o, 0, sizeof o);
    vmm_identify_opts_default(&o.ident);
    o.ident.drop_collinear = 1; /* the AVMM cannot be trained otherwise (u' ~ 1 in every run) */
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int has = i + 1 < argc;
        if (!strcmp(a, "--ship") && has) ship_path = argv[++i];
        else if (!strcmp(a, "--covariances") && has) preset = argv[++i];
        else if ((!strcmp(a, "--passes") || !strcmp(a, "--train") || !strcmp(a, "--validation")) && has) {
            char *end;
            long v = strtol(argv[++i], &end, 10);
            int maxv = !strcmp(a, "--passes") ? 20 : 100000;
            if (end == argv[i] || *end || v < 1 || v > maxv) {
                fprintf(stderr, "vmm select: %s: expected a whole number 1..%d, got '%s'\n", a, maxv, argv[i]);
                free(names);
                return 2;
            }
            if (!strcmp(a, "--passes")) o.ident.passes = (int)v;
            else if (!strcmp(a, "--train")) o.ntrain = (int)v;
            else o.nval = (int)v;
        }
        else if (!strcmp(a, "--thrust-from-rev")) o.ident.thrust_source = VMM_THRUST_FROM_REV;
        else if (!strcmp(a, "--output-error")) o.ident.output_error = 1;
        else if (!strcmp(a, "--xudot") && has) {
            const char *v = argv[++i];
            if (!strcmp(v, "physical")) o.ident.xudot_sign = VMM_XUDOT_PHYSICAL;
            else if (strcmp(v, "published")) {
                fprintf(stderr, "vmm select: --xudot: expected physical or published, got %s\n", v);
                free(names);
                return 2;
            }
        } else if (a[0] == '-' && a[1] == '-') {
            fprintf(stderr, "vmm select: unknown option or missing value: %s (see vmm help select)\n", a);
            free(names);
            return 2;
        } else names[nruns++] = a;
    }
    if (!ship_path || nruns == 0) {
        fprintf(stderr, "vmm select: --ship and run files are required (see vmm help select)\n");
        free(names);
        return 2;
    }
    if (o.ident.passes < 1 || o.ident.passes > 20) {
        fprintf(stderr, "vmm select: --passes: expected 1..20\n");
        free(names);
        return 2;
    }
    o.ident.progress = isatty(2);
    o.out = stdout;
    if (vmm_ship_read(&ship, ship_path, &err) || vmm_identify_opts_ship_preset(&o.ident, preset, &err)) goto fail;
    runs = calloc(nruns, sizeof *runs);
    rp = calloc(nruns, sizeof *rp);
    if (!runs || !rp) { vmm_err_set(&err, "out of memory"); goto fail; }
    for (r = 0; r < nruns; r++) vmm_run_init(&runs[r]);
    for (r = 0; r < nruns; r++) {
        if (vmm_run_read(&runs[r], names[r], &err)) goto fail;
        rp[r] = &runs[r];
    }
    if (vmm_select(&ship, rp, names, nruns, &o, &err)) goto fail;
    rc = 0;
    goto cleanup;
fail:
    fprintf(stderr, "vmm select: %s\n", err.msg);
cleanup:
    if (runs)
        for (r = 0; r < nruns; r++) vmm_run_free(&runs[r]);
    free(runs);
    free(rp);
    free(names);
    return rc;
}
