/* tools/cmd_select.c -- `vmm select`: model development by holdout (method.md sec. 10). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/host/select.h"
#include "vmm/host/io.h"
#include "vmm/host/ofile.h"
#include "vmm/host/version.h"

const char vmm_help_select[] =
    "vmm select --ship S [--passes N] [--train N --validation N] [--out P] RUN.csv...\n"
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
    "      --out P                 write the selected model (retrained on training + validation)\n"
    "                              as a parameter file ('-': standard output)\n"
    "      --output-error          refine every candidate by the output-error method (vmm identify\n"
    "                              --output-error; the AVMM takes a while: ~60 parameters)\n"
    "      --covariances wide|refine|wpcc|kvlcc2, --thrust-from-rev, --xudot physical|published\n"
    "                              as vmm identify\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

int vmm_cmd_select(int argc, char **argv)
{
    const char *ship_path = NULL, *preset = "wide", *out_path = NULL;
    vmm_model best;
    const char **names = NULL;
    opt_list pos;
    vmm_run *runs = NULL;
    const vmm_run **rp = NULL;
    size_t nruns = 0, r;
    vmm_select_opts o;
    vmm_ship ship;
    vmm_err err = VMM_ERR_INIT;
    static const char *const presets[] = {"wide", "refine", "wpcc", "kvlcc2"};
    int rc = 1, xudot = -1, thrust_from_rev = 0, oe = 0, preset_k = 0;
    const opt_spec spec[] = {{"--ship", OPT_STR, &ship_path, NULL, 0, 0, NULL},
                             {"--out", OPT_STR, &out_path, NULL, 0, 0, NULL},
                             {"--covariances", OPT_CHOICE, &preset_k, NULL, 0, 0, "wide|refine|wpcc|kvlcc2"},
                             {"--passes", OPT_INT, &o.ident.passes, NULL, 1, VMM_IDENTIFY_PASSES_MAX, NULL},
                             {"--train", OPT_INT, &o.ntrain, NULL, 1, 100000, NULL},
                             {"--validation", OPT_INT, &o.nval, NULL, 1, 100000, NULL},
                             {"--thrust-from-rev", OPT_FLAG, &thrust_from_rev, NULL, 0, 0, NULL},
                             {"--output-error", OPT_FLAG, &oe, NULL, 0, 0, NULL},
                             {"--xudot", OPT_CHOICE, &xudot, NULL, 0, 0, "physical|published"},
                             OPT_END};
    const opt_spec *const tables[] = {spec, NULL};
    memset(&o, 0, sizeof o);
    vmm_identify_opts_default(&o.ident);
    o.ident.drop_collinear = 1; /* the AVMM cannot be trained otherwise (u' ~ 1 in every run) */
    if (opts_list_alloc(&pos, "select", argc)) return 1;
    names = pos.v;
    rc = opts_parse("select", vmm_help_select, tables, argc, argv, 1, &pos, 0);
    nruns = (size_t)pos.n;
    if (rc) {
        free(names);
        return rc == OPTS_HELP ? 0 : 2;
    }
    rc = 1;
    preset = presets[preset_k];
    if (thrust_from_rev) o.ident.thrust_source = VMM_THRUST_FROM_REV;
    if (oe) o.ident.output_error = 1;
    if (xudot == 0) o.ident.xudot_sign = VMM_XUDOT_PHYSICAL;
    if (!ship_path || nruns == 0) {
        free(names);
        return opts_usage("select", "--ship and run files are required");
    }
    if (o.ident.passes < 1 || o.ident.passes > 20) {
        free(names);
        return opts_usage("select", "--passes: expected 1..20");
    }
    if (out_path) { /* an output that is also an input, or cannot be written: before the work */
        const char **ins = calloc(nruns + 1, sizeof *ins);
        if (!ins) {
            vmm_err_set(&err, "out of memory");
            goto fail;
        }
        ins[0] = ship_path;
        for (r = 0; r < nruns; r++) ins[r + 1] = names[r];
        rc = vmm_check_output_not_input(out_path, ins, nruns + 1, &err) ? 2 : 1;
        free(ins);
        if (rc == 2 || vmm_ofile_check(out_path, &err)) goto fail;
    }
    o.ident.progress = isatty(2);
    o.out = stdout;
    o.best = out_path ? &best : NULL;
    if (vmm_ship_read(&ship, ship_path, &err) || vmm_identify_opts_ship_preset(&o.ident, preset, &err))
        goto fail;
    runs = calloc(nruns, sizeof *runs);
    rp = calloc(nruns, sizeof *rp);
    if (!runs || !rp) {
        vmm_err_set(&err, "out of memory");
        goto fail;
    }
    for (r = 0; r < nruns; r++) vmm_run_init(&runs[r]);
    for (r = 0; r < nruns; r++) {
        if (vmm_run_read(&runs[r], names[r], &err)) goto fail;
        rp[r] = &runs[r];
    }
    if (vmm_select(&ship, rp, names, nruns, &o, &err)) goto fail;
    if (out_path) {
        char proc[2048];
        size_t w = (size_t)snprintf(proc, sizeof proc, "vmm select");
        int i;
        vmm_provenance prov;
        for (i = 1; i < argc && w + 1 < sizeof proc; i++)
            w += (size_t)snprintf(proc + w, sizeof proc - w, " %s", argv[i]);
        prov.ship = ship_path;
        prov.runs = names;
        prov.nruns = nruns;
        prov.procedure = proc;
        prov.thrust = o.ident.thrust_source;
        prov.version = vmm_version();
        if (vmm_params_write_prov(&best, &prov, out_path, &err)) goto fail;
    }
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
