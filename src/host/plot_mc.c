/* src/host/plot_mc.c -- Monte Carlo realisations of a prediction drawn with vmm plot (plot_mc.h). */
#include "vmm/host/plot_mc.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "vmm/host/montecarlo.h"
#include "vmm/host/plot_fit.h"
#include "vmm/host/rng.h"

/* out with its extension replaced by suffix (".ecdf.svg", ".draws.csv") into dst. */
static int sibling(char *dst, size_t size, const char *out, const char *suffix, vmm_err *err)
{
    const char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - out) : strlen(out);
    int n = snprintf(dst, size, "%.*s%s", (int)stem, out, suffix);
    if (n < 0 || (size_t)n >= size) return vmm_err_set(err, "%s: path too long", out);
    return 0;
}

/* The metrics picture of the draws beside out: OUT.ecdf.EXT, and the draws OUT.draws.csv. */
static int draw_metrics(const char *out, const vmm_metrics *nominal, const vmm_metrics *draws, size_t n,
                        const char *label, const vmm_plot_opts *popts, vmm_err *err)
{
    vmm_plot_opts o;
    char pic[4096], csv[4096];
    const char *dot = strrchr(out, '.');
    vmm_plot_ecdf e;
    int rc = -1;
    vmm_plot_ecdf_init(&e);
    if (popts) o = *popts;
    else vmm_plot_opts_init(&o);
    if (!o.title) o.title = label; /* the manoeuvre */
    o.width = o.height = 0;        /* the picture's own size */
    if (sibling(pic, sizeof pic, out, dot && !strcasecmp(dot, ".png") ? ".ecdf.png" : ".ecdf.svg", err) ||
        sibling(csv, sizeof csv, out, ".draws.csv", err))
        return -1;
    if (vmm_plot_ecdf_set(&e, nominal, draws, n, err) == 0 && vmm_plot_ecdf_write(&e, csv, err) == 0 &&
        vmm_plot_ecdf_draw(&e, pic, &o, err) == 0)
        rc = 0;
    vmm_plot_ecdf_free(&e);
    return rc;
}

int vmm_plot_monte_carlo(const char *out, const vmm_system *sys, const vmm_manoeuvre *man,
                         const vmm_sim_opts *opts, const char *params_path, int n, uint64_t seed,
                         const char *label, const vmm_plot_opts *popts, int keep_csv, size_t *nfailed,
                         vmm_err *err)
{
    vmm_mc *m = malloc(sizeof *m);
    vmm_system *s = malloc(sizeof *s);
    vmm_run wide;
    vmm_metrics nominal, *met = n > 0 ? malloc((size_t)n * sizeof *met) : NULL;
    vmm_manoeuvre mi = *man;
    vmm_rng rng;
    size_t nok = 0, nfail = 0;
    int i, rc = -1, ct;
    double T;
    vmm_run_init(&wide);
    if (!m || !s || (n > 0 && !met)) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    if (n < 1) {
        vmm_err_set(err, "--monte-carlo %d: at least 1 draw", n);
        goto done;
    }
    if (vmm_manoeuvre_run(&nominal, &wide, sys, &mi, opts, NULL, err)) {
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
            vmm_manoeuvre_run(&met[nok], &r, s, &mi, opts, NULL, &e2) ||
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
    /* the metrics of the same draws (located by the events, as vmm_predict_monte_carlo's) */
    if (draw_metrics(out, &nominal, met, nok, label, popts, err)) goto done;
    rc = 0;
done:
    free(met);
    vmm_run_free(&wide);
    free(m);
    free(s);
    return rc;
}
