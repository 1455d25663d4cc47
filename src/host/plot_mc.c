/* src/host/plot_mc.c -- Monte Carlo realisations of a prediction drawn with vmm plot (plot_mc.h). */
#include "vmm/host/plot_mc.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/montecarlo.h"
#include "vmm/host/rng.h"

int vmm_plot_monte_carlo(const char *out, const vmm_system *sys, const vmm_manoeuvre *man,
                         const vmm_sim_opts *opts, const char *params_path, int n, uint64_t seed,
                         const char *label, const vmm_plot_opts *popts, int keep_csv, size_t *nfailed,
                         vmm_err *err)
{
    vmm_mc *m = malloc(sizeof *m);
    vmm_system *s = malloc(sizeof *s);
    vmm_run wide;
    vmm_manoeuvre mi = *man;
    vmm_rng rng;
    size_t nok = 0, nfail = 0;
    int i, rc = -1, ct;
    double T;
    vmm_run_init(&wide);
    if (!m || !s) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    if (n < 1) {
        vmm_err_set(err, "--monte-carlo %d: at least 1 draw", n);
        goto done;
    }
    if (vmm_manoeuvre_run(NULL, &wide, sys, &mi, opts, NULL, err)) {
        vmm_err_prefix(err, "Monte Carlo plot: the nominal prediction");
        goto done;
    }
    ct = vmm_run_col(&wide, "time");
    if (ct < 0 || wide.n < 2) {
        vmm_err_set(err, "Monte Carlo plot: the nominal prediction has no time column or fewer than 2 rows");
        goto done;
    }
    T = VMM_RUN_AT(&wide, wide.n - 1, ct);
    if (vmm_mc_init_params(m, &sys->model, params_path, NULL, NULL, 0, err)) goto done;
    vmm_rng_seed(&rng, seed);
    for (i = 0; i < n; i++) {
        vmm_model draw;
        vmm_run r;
        vmm_err e2 = VMM_ERR_INIT;
        char name[64];
        vmm_run_init(&r);
        mi = *man;
        mi.duration = T; /* the nominal's duration: the same output grid */
        snprintf(name, sizeof name, "draw %d", i + 1);
        if (vmm_mc_draw(&draw, m, &rng) ||
            vmm_system_init(s, &sys->ship, &draw, sys->thrust_source) != VMM_OK ||
            vmm_manoeuvre_run(NULL, &r, s, &mi, opts, NULL, &e2) ||
            vmm_plot_mc_append(&wide, &r, nok + 1, name, &e2)) {
            nfail++;
        } else {
            nok++;
        }
        vmm_run_free(&r);
    }
    if (nfailed) *nfailed = nfail;
    if (nok == 0) {
        vmm_err_set(err, "Monte Carlo plot: none of the %d draws completed", n);
        goto done;
    }
    if (keep_csv) {
        char csv[4096];
        const char *dot = strrchr(out, '.');
        size_t stem = dot ? (size_t)(dot - out) : strlen(out);
        snprintf(csv, sizeof csv, "%.*s.mc.csv", (int)stem, out);
        if (vmm_run_write(&wide, csv, err)) goto done;
    }
    if (vmm_plot_prediction(&wide, label, out, popts, err)) goto done;
    rc = 0;
done:
    vmm_run_free(&wide);
    free(m);
    free(s);
    return rc;
}
