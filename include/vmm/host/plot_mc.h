/*
 * vmm/host/plot_mc.h -- the Monte Carlo picture of a prediction (`vmm predict --monte-carlo N
 * --plot FILE`): the nominal manoeuvre and N realisations with coefficient vectors drawn from
 * the coefficient covariance exactly as vmm_predict_monte_carlo draws them (same seed, same
 * draws), collected in the wide layout of vmm/host/plot.h and drawn as kind montecarlo.
 */
#ifndef VMM_HOST_PLOT_MC_H
#define VMM_HOST_PLOT_MC_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stdint.h>
#include "vmm/host/plot.h"
#include "vmm/host/manoeuvre.h"

/* Simulates the nominal manoeuvre of sys (default end), then every draw over the same duration
 * and output grid, and draws them into out. Draws whose simulation fails are left out and
 * counted in *nfailed (may be NULL). The wide run is written beside the picture as FILE.mc.csv
 * when keep_csv is nonzero. Beside it also the draws' metrics (located by the events, as
 * vmm_predict_monte_carlo's): their ECDF picture FILE.ecdf.svg (.png for a PNG picture) and the
 * draws file FILE.draws.csv (vmm/host/plot_fit.h). -1 with err when the nominal fails or no draw
 * completes. */
int vmm_plot_monte_carlo(const char *out, const vmm_system *sys, const vmm_manoeuvre *man,
                         const vmm_sim_opts *opts, const char *params_path, int n, uint64_t seed,
                         const char *label, const vmm_plot_opts *popts, int keep_csv, size_t *nfailed,
                         vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
