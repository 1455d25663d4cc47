/*
 * vmm/host/partial.h -- the identification's regression (vmm_identify_regress) split into a map
 * over runs and a reduce (src/host/partial.c), for running the runs of one pass on many
 * processes or machines. The normal equations of the inverse dynamics add up exactly across
 * runs (vmm/lsq.h), so one partial per run, merged in any order, gives the regression of the
 * joined runs; only the rounding of the additions differs.
 *
 * Per pass:
 *   setup    vmm_partial_setup_init: the template of the regressed model (structural
 *            reduction as vmm_identify_regress, the added masses of am_model); deterministic,
 *            so every process builds the same one from (ship, kind, am_model, src);
 *   map      vmm_partial_add_run: one smoothed run's samples into a vmm_partial;
 *   reduce   vmm_partial_merge;
 *   solve    vmm_partial_solve: the coefficients (with drop_collinear the failing features are
 *            fixed at 0 one by one: their rows and columns are removed from the merged normal
 *            equations, which gives exactly the accumulation without them);
 *   map      vmm_partial_add_residuals: one run's exact residual sums against the solved model;
 *   reduce   vmm_partial_resid_merge;
 *   finish   vmm_partial_finish: SSR, standard errors and R^2 from the exact residuals.
 * Every struct here is fixed-size and pointer-free except vmm_partial_setup (it holds a model):
 * a vmm_partial or vmm_partial_resid may be copied byte for byte between processes of the same
 * build.
 */
#ifndef VMM_HOST_PARTIAL_H
#define VMM_HOST_PARTIAL_H

#include <stddef.h>
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/lsq.h"
#include "vmm/invdyn.h"
#include "vmm/host/err.h"
#include "vmm/host/identify.h"

/* The template of one regression: the model with its structural and dropped terms fixed, and the
 * feature layout of its three accumulators (reg.acc are empty). */
typedef struct vmm_partial_setup {
    vmm_model tmpl;
    vmm_invdyn_reg reg;
    char dropped[256]; /* terms fixed at 0, space separated (structural, then data) */
} vmm_partial_setup;

/* The normal equations of some runs. */
typedef struct vmm_partial {
    vmm_lsq acc[3]; /* X, Y, N (layout of the setup's reg) */
    size_t nused;   /* samples accumulated */
    size_t nslow;   /* samples below the minimum speed, not used */
    size_t nruns;   /* runs added */
} vmm_partial;

/* Exact residual sums of some runs against one solved model. */
typedef struct vmm_partial_resid {
    double ssr[3];        /* sum of squared residuals per dof */
    double sl[3], sll[3]; /* sum of the labels and of their squares (for R^2) */
    size_t n;             /* samples */
} vmm_partial_resid;

/* Template of `kind` for ship with the added masses of am_model; -1 with err. s must not alias. */
int vmm_partial_setup_init(vmm_partial_setup *s, const vmm_ship *ship, vmm_model_kind kind,
                           const vmm_model *am_model, vmm_thrust_source src, vmm_err *err);
/* An empty partial for the setup. */
void vmm_partial_init(vmm_partial *p, const vmm_partial_setup *s);
/* Adds every sample of d (above the minimum speed) to p; -1 with err naming the run, sample and
 * time, p unchanged in that case. */
int vmm_partial_add_run(vmm_partial *p, const vmm_partial_setup *s, const vmm_smoothed_run *d, vmm_err *err);
/* p += q (same layout, else -1). p may equal q. */
int vmm_partial_merge(vmm_partial *p, const vmm_partial *q, vmm_err *err);
/* Solves N, Y, X (vmm_invdyn_reg_solve) into model (se from the normal equations) and reg[3].
 * drop_collinear as vmm_identify_regress: s->tmpl, s->reg, s->dropped and p are reduced in place.
 * -1 with err: "KIND regression: N: feature 'Nuu' is collinear with ...". */
int vmm_partial_solve(vmm_model *model, vmm_lsq_result *reg, vmm_partial_setup *s, vmm_partial *p,
                      double rank_tol, int drop_collinear, vmm_err *err);
/* Zeroes r. */
void vmm_partial_resid_init(vmm_partial_resid *r);
/* Adds the exact residuals of d's samples against model (solved on this setup); -1 with err. */
int vmm_partial_add_residuals(vmm_partial_resid *r, const vmm_partial_setup *s, const vmm_model *model,
                              const vmm_smoothed_run *d, vmm_err *err);
/* r += q. */
void vmm_partial_resid_merge(vmm_partial_resid *r, const vmm_partial_resid *q);
/* Replaces the SSR of reg[3] by the exact one, sets model's se and r2[3] (may be NULL), applies the
 * ties; p gives the sample count. -1 with err on a non-finite covariance. */
int vmm_partial_finish(vmm_model *model, vmm_lsq_result *reg, double *r2, const vmm_partial_setup *s,
                       const vmm_partial *p, const vmm_partial_resid *r, vmm_err *err);

#endif
