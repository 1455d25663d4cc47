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
#include "vmm/host/oem.h"

#ifdef __cplusplus
extern "C" {
#endif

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

/*
 * The output-error refinement (vmm/host/oem.h) as map and reduce over runs. Its Gauss-Newton
 * normal equations add up over the runs as the regression's do: the coefficient block is the
 * sum of every run's, a run's initial state couples only with the coefficients. Per
 * Levenberg-Marquardt evaluation:
 *   map      vmm_oem_partial_run: one span's cost, or its cost and normal equations, at the
 *            parameters the fit hands out for it (vmm_oem_fit_params);
 *   reduce   vmm_oem_fit_add, in run order, into the fit's dense normal matrix;
 *   step     vmm_oem_fit_next: accept or reject, lambda, convergence, exactly as
 *            vmm_oem_refine (its sums in the same order: the result is bit for bit
 *            vmm_oem_refine's on the same spans).
 * The client's matrices are dense, twice (nc + 6 nruns)^2 doubles (24 MB at 200 runs, 0.6 GB at
 * 1,000), and each step factors one (n^3/3 flops): the fit is meant for tens to hundreds of runs.
 * No priors (vmm_oem_opts.prior_cov, span x_sigma): -1.
 */
#define VMM_OEM_PARTIAL_NP (3 * VMM_MAX_TERMS + VMM_NX) /* most parameters of one span */

/* One span's part of the refinement at one parameter vector: fixed-size and pointer-free (the
 * first np*np values of A are used: a sender may send only those). */
typedef struct vmm_oem_partial {
    size_t np;                    /* nc + 6: the free coefficients (X, Y, N), then the span's initial state */
    int normal;                   /* 1: A and g set */
    int failed;                   /* 1: the simulation fails at t_fail [s] (NaN: the model) with status */
    int status;                   /* vmm_status of the failure */
    double t_fail;                /* [s] */
    double cost;                  /* sum of the squared weighted residuals */
    double rmse;                  /* [m] position RMSE */
    size_t nmeas, npos;           /* measured values; samples with both positions measured */
    size_t nsens_fail;            /* sensitivity columns whose simulation fails, left out (0) */
    double g[VMM_OEM_PARTIAL_NP]; /* [np] -J^T r */
    double A[VMM_OEM_PARTIAL_NP * VMM_OEM_PARTIAL_NP]; /* [np*np] J^T J (row-major, stride np) */
} vmm_oem_partial;

/* Evaluates span (x_sigma all 0) of start's refinement at p[nc + 6] (the free coefficients,
 * then the span's initial state; NULL: start's and span->x_init): the cost and, with normal,
 * the normal equations. A failing simulation is a result (out->failed), not an error. -1 with
 * err: a bad span (its file and line), a prior, out of memory. out must not alias. */
int vmm_oem_partial_run(vmm_oem_partial *out, const vmm_ship *ship, const vmm_model *start,
                        vmm_thrust_source src, const vmm_oem_span *span, const double *p, int normal,
                        const vmm_oem_opts *o, vmm_err *err);

/* What the fit needs next: every active span's partial of that kind at vmm_oem_fit_params. */
typedef enum {
    VMM_OEM_NEED_COST = 0,   /* the cost (vmm_oem_partial_run with normal 0) */
    VMM_OEM_NEED_NORMAL = 1, /* the cost and normal equations (normal 1) */
    VMM_OEM_NEED_DONE = 2    /* vmm_oem_fit_result */
} vmm_oem_need;

/* The client's side: the Levenberg-Marquardt state of vmm_oem_refine, the merged normal
 * equations (allocated: vmm_oem_fit_free). */
typedef struct vmm_oem_fit {
    vmm_model start;
    vmm_oem_opts o;
    const char *const *names; /* [nruns] */
    size_t nruns, nc, np;     /* np = nc + 6 nruns */
    int d[3 * VMM_MAX_TERMS]; /* parameter j < nc: coefficient k[j] of dof d[j] */
    size_t k[3 * VMM_MAX_TERMS];
    size_t nfree[3], free_idx[3][VMM_MAX_TERMS];
    double *p, *pt, *A, *M, *g, *dl;    /* [np], [np], [np*np], [np*np], [np], [np] */
    double *rmse_start, *rmse, *rmse_t; /* [nruns] */
    size_t *nmeas, *npos;               /* [nruns] */
    unsigned char *dropped;             /* [nruns] 1: its simulation with the start model fails */
    vmm_oem_need need;
    int stage; /* 0 start cost, 1 normal (iteration), 2 trial cost, 3 final normal */
    int it, iterations, converged;
    size_t nadded, nobs, ndropped, nsens_fail;
    double J, Jt, lambda, grad_rel, step_rel, cost_start;
    double *dprev;        /* [np] the last accepted Gauss-Newton step (vmm_oem_refine's rules) */
    int has_dprev, tried; /* dprev kept; the extrapolated trial of this iteration failed */
    double omega;         /* the trial step's extrapolation factor (1: none) */
    int tfailed;          /* a trial's simulation failed */
    size_t bad_run;       /* the first failing run of the evaluation */
    double t_fail;
    int bad_status;
    char dropped_names[256];
    char line[256]; /* after an accepted step: vmm_oem_refine's progress line */
} vmm_oem_fit;

/* A fit of start's free terms on nruns spans named names[nruns] (kept by pointer: they must
 * live as long as f) with the start initial states x_init[nruns*6]; o->prior_cov must be NULL.
 * Needs VMM_OEM_NEED_COST first. -1 with err (f then needs no free). */
int vmm_oem_fit_init(vmm_oem_fit *f, const vmm_model *start, size_t nruns, const char *const *names,
                     const double *x_init, const vmm_oem_opts *o, vmm_err *err);
void vmm_oem_fit_free(vmm_oem_fit *f);
/* 1 when span r takes part in the next evaluation (0: dropped). */
int vmm_oem_fit_active(const vmm_oem_fit *f, size_t r);
/* The parameters [nc + 6] at which span r is evaluated next. */
void vmm_oem_fit_params(double *p, const vmm_oem_fit *f, size_t r);
/* Adds span r's partial (of the kind f->need, at vmm_oem_fit_params); the active spans in
 * increasing r. -1 with err: out of order, wrong kind or size. */
int vmm_oem_fit_add(vmm_oem_fit *f, size_t r, const vmm_oem_partial *q, vmm_err *err);
/* After the evaluation's partials: one step of vmm_oem_refine; the next need into f->need
 * (f->line non-empty after an accepted step). -1 with err as
 * vmm_oem_refine's (the start model failing on every span, too few observations, a parameter
 * not identifiable). */
int vmm_oem_fit_next(vmm_oem_fit *f, vmm_err *err);
/* At VMM_OEM_NEED_DONE: the result as vmm_oem_refine's (res's previous arrays freed; nruns
 * spans; seconds 0). -1 with err: the Gauss-Newton matrix not positive definite. */
int vmm_oem_fit_result(vmm_oem_result *res, const vmm_oem_fit *f, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
