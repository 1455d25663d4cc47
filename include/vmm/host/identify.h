/*
 * vmm/host/identify.h -- the identification procedure of method.md sec. 9 over a set of runs
 * (src/host/identify.c). The multicollinearity report is vmm/host/collinearity.h, the Monte
 * Carlo draws vmm/host/montecarlo.h, model selection vmm/host/select.h.
 *
 * Procedure (passes = N, default 2):
 *   pass 1: every run is filtered and smoothed (EKF + RTS, vmm/host/filter.h) with the initial
 *           model (default: the semi-empirical LVMM of sec. 6, vmm_brix) and the first-pass
 *           covariances; accelerations by central differences of the smoothed velocities
 *           over +-acc_span/2 (vmm_diff_span, vmm/host/series.h);
 *   then:   inverse dynamics of every sample of every run joined into ONE regression per dof
 *           (vmm/invdyn.h) for the target model and, when it differs, the filter model;
 *   pass k: every run is filtered again with the filter model identified in pass k-1 (AVMM by
 *           default) and the later-pass covariances; regress again.
 * The added masses of the initial model (sec. 6) are kept in every identified model.
 * The thrust entering the model is either the run's `thrust` column or, with thrust_source
 * VMM_THRUST_FROM_REV, the ship's propeller model evaluated from the run's `rev`
 * (vmm_system_thrust), in filtering and in regression alike.
 * After the solve a second pass over the samples computes the exact residuals, so SSR, sigma2,
 * the standard errors and the force R^2 do not suffer the normal equations' cancellation.
 */
#ifndef VMM_HOST_IDENTIFY_H
#define VMM_HOST_IDENTIFY_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include <stdio.h>
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/brix.h"
#include "vmm/lsq.h"
#include "vmm/invdyn.h"
#include "vmm/host/err.h"
#include "vmm/host/run.h"
#include "vmm/host/filter.h"
#include "vmm/host/montecarlo.h"
#include "vmm/host/oem.h"

struct vmm_captive;

typedef struct vmm_identify_opts {
    vmm_model_kind kind;        /* the model to identify (default MAVMM) */
    const char *add_terms;      /* catalogue terms added to the kind's ("Yvvv,Nvvv"; NULL: none):
                                     the kind's fixed and tied rules apply to them too */
    vmm_model_kind filter_kind; /* the model identified for filtering passes >= 2 (AVMM) */
    int passes;                 /* >= 1 (default 2) */
    const vmm_model *initial;   /* first-pass filter model; NULL: vmm_brix LVMM */
    vmm_xudot_sign xudot_sign;  /* for vmm_brix (default published) */
    vmm_thrust_source thrust_source;
    vmm_filter_settings first; /* first-pass covariances (default: preset "wide") */
    vmm_filter_settings later; /* later-pass covariances (default: preset "wide") */
    double rank_tol;           /* <= 0: VMM_LSQ_RANK_TOL */
    double trim;               /* [s] samples this close to either end of a run are left out
                                     of the regression: the smoother's start-up transient (the
                                     initial velocity from five noisy samples) gives accelerations
                                     of m/s^2 there (default 1 s) */
    double acc_span;           /* [s] the accelerations are central differences of the smoothed
                                     u, v, r over +-acc_span/2 (default 0.1 s: 10 samples at
                                     100 Hz, which averages the smoother's sample-to-sample
                                     jitter; <= 0: adjacent samples, the filter's own) */
    double rudder_delay;       /* [s] the rudder delay T of the identified model: the controls
                                     of sample k (filter and regression) use delta(t_k - T),
                                     interpolated in the run (vmm_run_delay_rudder); written to
                                     the model (default 0) */
    int progress;              /* 1: progress lines on stderr */
    int drop_collinear;        /* 1: the target model's features that the data cannot separate
                                     are fixed at 0 one by one (named in result.dropped) instead
                                     of an error (default 0; the filter model always drops) */
    int output_error;          /* 1: after the last pass, refine the target model by the
                                     output-error method (vmm/host/oem.h) on every run, from the
                                     last pass's smoothed initial states over the same trimmed
                                     spans, residuals weighted by the later-pass e_pos/3, e_psi/3
                                     (default 0: the method's procedure alone) */
    int oem_max_iter;          /* its Levenberg-Marquardt iterations (default 40) */
    /* hybrid identification and term selection (src/host/captive.c, vmm_identify_regress_x) */
    const struct vmm_captive *captive; /* static captive tests whose rows join the target model's
                                     normal equations (NULL: none, the default) */
    double captive_weight;             /* > 0: the weight of each captive row relative to one
                                     free-running sample, every dof; <= 0 (default): per dof
                                     sigma2_free / sigma2_captive, the residual variances of the
                                     two sources in the previous pass (pass 1: of a preliminary
                                     solve with weight 1) */
    int captive_thrust;                /* vmm_captive_thrust of the captive rows (default 0: auto) */
    const char *free_terms;            /* NULL (default): every term of `kind`; else the names of the
                                     terms left free, separated by blanks or commas, every other
                                     term of `kind` fixed at 0 (e.g. kind avmm with the MAVMM's
                                     terms and Yvvv Nvvv: a cross-flow MAVMM). Unknown and
                                     duplicate names are errors. With kind VMM_CUSTOM: the custom
                                     model's catalogue terms, in evaluation order (required),
                                     every one free (fixed or tied as the model's rules say:
                                     a tied Y rudder term brings its N partner free) */
    double oem_prior_weight;           /* W >= 0: the regression's estimate and covariance C as a MAP
                                     prior, information W C^-1, and each span's initial state
                                     held to the smoothed state by a prior (sigma: the later-pass
                                     e_pos, e_psi; 0.02 U for u, v; 0.02 U/L for r; U the ship's
                                     speed) (default 0: no priors, the plain refinement; 1 for real
                                     data, docs/oem.md) */
    double oem_segment;                /* [s] > 0: every run split into segments of this length (the
                                     last one up to 1.5 times as long), each simulated from its
                                     own initial state (multiple shooting); 0: whole runs
                                     (default 0); 0 < T < 1 s is an error */
    int oem_captive;                   /* 1 (default): with captive tests and output_error, the
                                     captive rows are also residuals of the output-error
                                     objective (hybrid output error), test i of dof d weighted by
                                     captive_w[d] / sigma2_free,d of the last regression, i.e. as
                                     W free-running samples as in the regression; 0: the
                                     refinement sees the trajectories only */
    unsigned oem_free_masses;          /* the output error also estimates these added masses (bits
                                     of vmm_oem_opts.free_masses, the tie VMM_OEM_TIE_YRDOT_NVDOT
                                     included; vmm_oem_parse_masses; default 0) */
    int oem_threads;                   /* threads of the refinement's sensitivity pass (<= 0, the
                                     default: the online processors; the result is the same for
                                     any number) */
    double oem_stability_min;          /* the output error's course-stability constraint C >=
                                     this (vmm_oem_opts.stability_min; default NaN: none) */
    double oem_stability_sigma;        /* its sigma (vmm_oem_opts.stability_sigma, default 1e-8) */
    double oem_step;                   /* [s] the refinement's largest simulation step: every K-th
                                     log sample (K odd), K dt <= oem_step, each residual against
                                     the mean of its K measurements (vmm_oem_opts.max_step;
                                     default 0.05: 10 Hz logs unchanged, 100 Hz ones every 5th
                                     sample; 0: every sample) */
    double oem_psi_weight;             /* the output error's relative heading weight
                                     (vmm_oem_opts.psi_weight; > 0, default 1) */
    double oem_r_weight;               /* the output error's yaw-rate weight (vmm_oem_opts.r_weight:
                                     the smoothed r against the simulated, sigma_r 0.02 U / L;
                                     >= 0, default 0: none) */
    int oem_run_weight;                /* the output error's run weights (vmm_oem_opts.run_weight:
                                     VMM_OEM_RUN_WEIGHT_SAMPLES, the default, or _EQUAL; a run's
                                     segments are one run) */
    double oem_captive_weight;         /* the hybrid output error's captive weight W: test i of dof
                                     d weighted by W / sigma2_free,d (> 0); default NaN: the
                                     regression's captive_w[d] (see oem_captive) */
    int run_weight;                    /* how the runs weigh in the regressions (the target's and
                                     the filter model's, every pass; vmm_oem_run_weight values):
                                     VMM_OEM_RUN_WEIGHT_SAMPLES (default) every sample 1, a run
                                     by its length; VMM_OEM_RUN_WEIGHT_EQUAL every run alike:
                                     the samples of run j weigh N / (R N_j) (N_j its samples
                                     after the trim, N their total over the R runs: the weights
                                     sum to N, so the captive rows' share and the residual
                                     variances' scale stay) */
    const double *run_weights;         /* NULL (default): as run_weight; else [nruns] the weight
                                     of each sample of run j (> 0, finite), used as given */
} vmm_identify_opts;

/* The ranges of the options (inclusive; the command line's option tables use the same). A field
 * with a sentinel (rank_tol <= 0, captive_weight <= 0, oem_threads <= 0, oem_stability_min and
 * oem_captive_weight NaN) takes it besides its range. */
#define VMM_IDENTIFY_PASSES_MAX              20    /* passes 1..20 */
#define VMM_IDENTIFY_TRIM_MAX                1e6   /* [s] trim 0..1e6 */
#define VMM_IDENTIFY_ACC_SPAN_MAX            1e6   /* [s] acc_span 0..1e6 (0: adjacent samples) */
#define VMM_IDENTIFY_RUDDER_DELAY_MAX        5.0   /* [s] rudder_delay 0..5 */
#define VMM_IDENTIFY_CAPTIVE_WEIGHT_MIN      1e-12 /* captive_weight 1e-12..1e12 (<= 0: auto) */
#define VMM_IDENTIFY_CAPTIVE_WEIGHT_MAX      1e12
#define VMM_IDENTIFY_THREADS_MAX             256  /* oem_threads ..256 (<= 0: the processors) */
#define VMM_IDENTIFY_OEM_ITER_MAX            1000 /* oem_max_iter 1..1000 */
#define VMM_IDENTIFY_OEM_PRIOR_WEIGHT_MAX    1e12 /* oem_prior_weight 0..1e12 */
#define VMM_IDENTIFY_OEM_SEGMENT_MIN         1.0  /* [s] oem_segment 0, or 1..1e6 */
#define VMM_IDENTIFY_OEM_SEGMENT_MAX         1e6
#define VMM_IDENTIFY_OEM_STEP_MAX            1e6  /* [s] oem_step 0..1e6 */
#define VMM_IDENTIFY_OEM_PSI_WEIGHT_MIN      1e-6 /* oem_psi_weight 1e-6..1e6 */
#define VMM_IDENTIFY_OEM_PSI_WEIGHT_MAX      1e6
#define VMM_IDENTIFY_OEM_R_WEIGHT_MAX        1e6   /* oem_r_weight 0..1e6 */
#define VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MIN  1e-12 /* oem_captive_weight 1e-12..1e12 (NaN: default) */
#define VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MAX  1e12
#define VMM_IDENTIFY_OEM_STABILITY_ABS       1.0   /* |oem_stability_min| < 1 (NaN: none) */
#define VMM_IDENTIFY_OEM_STABILITY_SIGMA_MIN 1e-30 /* oem_stability_sigma 1e-30..1 */
#define VMM_IDENTIFY_OEM_STABILITY_SIGMA_MAX 1.0

/* Defaults above, covariances "wide", P0 from the initial-velocity error (VMM_P0_DATA),
 * n_init 50, trim 1 s, acc_span 0.1 s. */
void vmm_identify_opts_default(vmm_identify_opts *o);
/* Checks every field of o against its range (the limits above; kind and filter_kind a
 * vmm_model_kind, kind custom with free_terms, filter_kind custom only with kind custom;
 * xudot_sign, thrust_source, captive_thrust, run_weight, oem_run_weight one of their values; the
 * flags progress, drop_collinear, output_error, oem_captive 0 or 1; oem_free_masses bits of the
 * VMM_N_ADDED_MASS masses and the tie; first and later vmm_filter_settings_check and p0 a vmm_p0_mode; a NaN
 * or an infinity out of range wherever a number is). The pointers' targets (initial, captive,
 * the term lists, run_weights) are checked where they are used. Returns 0, or -1 with err naming
 * the field ("field 'trim': nan: must be a number 0..1e+06 [s]"; the settings' as "field
 * 'later.q_u': ..."). vmm_identify and vmm_select call it first; vmm_identify_opts_default's
 * options and the presets' pass. */
int vmm_identify_opts_check(const vmm_identify_opts *o, vmm_err *err);
/* Covariance presets into first/later (h: median dt): "wpcc" and "kvlcc2" are the method's
 * sec. 7 tables; "wide" (default) has q_u 0.3, q_v 0.3, q_r 1.9, e_pos 0.05 m, e_psi 0.5 deg in
 * both passes (the reasons: docs/research-notes.md); "refine" is "wide" in pass 1 and q_u 0.003,
 * q_v 0.003, q_r 0.019 in later passes, for many passes with the target model as the filter
 * model (filter_kind = kind, passes 8). */
int vmm_identify_opts_ship_preset(vmm_identify_opts *o, const char *name, vmm_err *err);

/* The smoothed samples of one run as used in the regression. */
typedef struct vmm_smoothed_run {
    size_t n;
    double *t;        /* [n] */
    vmm_real *x;      /* [n*VMM_NX] smoothed states */
    vmm_real *acc;    /* [n*VMM_NV] accelerations */
    vmm_controls *c;  /* [n] controls of the run */
    const char *name; /* run name (not owned) */
} vmm_smoothed_run;

typedef struct vmm_identify_result {
    vmm_model model;        /* the identified target model, se set */
    vmm_model filter_model; /* the filter model of the last pass's input */
    vmm_lsq_result reg[3];  /* final regressions X, Y, N (feature j = term free_idx[d][j]) */
    size_t free_idx[3][VMM_MAX_TERMS];
    size_t nfree[3];
    double r2[3];    /* force-prediction R^2 of the labels per dof */
    size_t nsamples; /* samples in the regression */
    size_t nslow;    /* samples below the minimum speed, not used */
    size_t nruns;
    vmm_smoothed_run *data;            /* [nruns] the last pass's smoothed runs (freed by _free) */
    double t_filter, t_regress;        /* wall-clock seconds spent filtering+smoothing, regressing */
    char warning[256];                 /* non-fatal notes (e.g. filter model fell back) */
    char dropped[256];                 /* terms fixed at 0 as collinear (structural, or with
                                     drop_collinear the data's; see _regress) */
    char filter_dropped[256];          /* terms of the filter model fixed at 0 (structural or data) */
    int refined;                       /* 1: model is the output-error refinement of regressed */
    vmm_model regressed;               /* the last pass's regression (= model when not refined) */
    size_t ncaptive;                   /* captive rows in the last regression */
    double captive_w[3];               /* their weights per dof (X, Y, N) */
    double captive_s2free[3];          /* the free-running residual variance per dof of the last
                                     regression (the unit of the captive weights) */
    vmm_oem_result oem;                /* the refinement (cost, iterations, per-span RMSE, covariance) */
    double *oem_rmse_start, *oem_rmse; /* [nruns] simulated position RMSE [m] per run, over its
                                     spans (segments), with the regression's model and refined */
    double *run_w;                     /* [nruns] the regressions' weight of each sample of run j
                                     (vmm_identify_opts.run_weight); NULL: 1 each (the default) */
} vmm_identify_result;

void vmm_identify_result_init(vmm_identify_result *r);
void vmm_identify_result_free(vmm_identify_result *r);

/* Filters and smooths one run with a system and settings into data (allocated; names the run
 * in errors), keeping the samples more than trim [s] from both ends. The thrust control (the
 * `thrust` column, or `rev` with VMM_THRUST_FROM_REV) is required when the system's model has
 * thrust terms or need_thrust is set (the model to be regressed has). The accelerations are over
 * +-acc_span/2 (<= 0: adjacent samples). The filter runs with keep_pred (vmm/host/filter.h: its
 * predictions kept for the smoother, not recomputed; the same bits, 504 B per sample of this
 * run more while it is smoothed, freed before returning). */
int vmm_smoothed_run_filter(vmm_smoothed_run *data, const vmm_run *run, const char *name,
                            const vmm_system *sys, const vmm_filter_settings *s, double trim, double acc_span,
                            int need_thrust, vmm_err *err);
void vmm_smoothed_run_free(vmm_smoothed_run *d);

/*
 * One regression of `kind` over already smoothed data: result model (with se) and regressions;
 * added masses from am_model. On a rank-deficient system -1 with err naming the dof and the
 * collinear features ("N: feature 'Nuu' is collinear with 'N0', 'Nu'"). r2 may be NULL.
 * Terms that no data can separate, because u'^2 + v'^2 = 1 makes their monomials linear
 * combinations of other terms' (AVMM: u'^2 v' = v' - v'^3, u'^2 r' = r' - v'^2 r',
 * u' v'^2 = u' - u'^3, u'^2 delta = delta - v'^2 delta), are found on synthetic samples
 * first, fixed at 0 and their names written to note[note_size] (may be NULL), space separated.
 * drop_collinear = 1 (used for the filter model of later passes) also fixes at 0, one by one,
 * the features the data cannot separate (each failing pivot) instead of failing; they are
 * appended to note.
 * Cost: one pass over the samples builds each sample's forces and monomials
 * (vmm_invdyn_sample, kept in a table of 8 (3 + nX + nYN) B per sample for the call, up to
 * vmm_regress_extra.table_max) and its rows, accumulated 64 rows at a time (vmm_lsq_add_rows);
 * the exact residuals and the drop_collinear solves read the table instead of recomputing it.
 */
int vmm_identify_regress(vmm_model *model, vmm_lsq_result *reg, double *r2, size_t *nsamples, size_t *nslow,
                         const vmm_ship *ship, vmm_model_kind kind, const vmm_model *am_model,
                         vmm_thrust_source src, const vmm_smoothed_run *data, size_t nruns, double rank_tol,
                         int drop_collinear, char *note, size_t note_size, vmm_err *err);

/* vmm_identify_regress with captive rows and a term selection (extra may be NULL: the same).
 * extra->captive rows enter every dof's normal equations (vmm_captive_ident_add) with weight
 * extra->weight (> 0), else extra->w_prev[3] (> 0), else the weights of a preliminary solve
 * with weight 1; the weights used go to w_used, and w_next receives sigma2_free / sigma2_captive
 * of this solve's residuals per dof (the next pass's weights). SSR and the standard errors
 * include the weighted captive residuals; r2 is over the free-running samples only. */
typedef struct vmm_regress_extra {
    const struct vmm_captive *captive;
    int captive_thrust; /* vmm_captive_thrust */
    double weight;
    double w_prev[3], w_used[3], w_next[3];
    double s2_free[3];       /* out: the free-running samples' residual variance per dof */
    const char *free_terms;  /* as vmm_identify_opts.free_terms, applied to the template */
    const vmm_model *target; /* NULL: the model of `kind`; else the template to regress (its
                                      terms, flags and fixed values, e.g. a custom model from
                                      vmm_identify_target; coefficients and added masses unused),
                                      kind then ignored */
    size_t table_max;        /* the largest sample table the regression keeps [bytes] (8 (3 + nX
                                      + nYN) per sample); 0: 128 MiB. Past it each sample's
                                      forces and monomials are computed again where needed
                                      (the same bits, more time) */
    const double *run_w;     /* NULL: every sample weight 1; else [nruns] the weight w_j > 0 of
                                      each sample of data[j]: its rows scaled by sqrt(w_j), so
                                      the normal equations, SSR, r2 and s2_free (sums over w_j
                                      res^2 divided by sum w_j) are those of each sample given
                                      w_j times (the standard errors' degrees of freedom stay
                                      the row count) */
} vmm_regress_extra;
int vmm_identify_regress_x(vmm_model *model, vmm_lsq_result *reg, double *r2, size_t *nsamples, size_t *nslow,
                           const vmm_ship *ship, vmm_model_kind kind, const vmm_model *am_model,
                           vmm_thrust_source src, const vmm_smoothed_run *data, size_t nruns, double rank_tol,
                           int drop_collinear, char *note, size_t note_size, vmm_regress_extra *extra,
                           vmm_err *err);
/* The target model's template of the options: kind; with kind VMM_CUSTOM the catalogue terms
 * of free_terms; then add_terms. -1 with err ("option --terms: item 2: field 'Yfoo': unknown
 * term ..."). */
int vmm_identify_target(vmm_model *target, const vmm_ship *ship, const vmm_identify_opts *o, vmm_err *err);
/* The terms of model that a selection list names (free_terms of a kind that is not custom:
 * names separated by blanks, tabs or commas): keep[d][k] = 1 for each, 0 for the others. what
 * names the list in messages ("option --terms"), of (may be NULL) the model ("mavmm with
 * --add-terms"; NULL: the kind's name). Errors "WHAT: item I: field 'NAME': not a term of the
 * OF ..." (also for a name too long for any term), "WHAT: item I: field 'NAME': duplicate term",
 * "WHAT: no term named" and "WHAT: no free X term of the OF named (every equation needs one)".
 * vmm_identify fixes at 0 the free terms not kept; vmm identify and vmm cv check the option with
 * it before reading any run. -1 with err. */
int vmm_identify_term_selection(unsigned char keep[3][VMM_MAX_TERMS], const vmm_model *model, const char *list,
                                const char *what, const char *of, vmm_err *err);
/* Fixes at 0 (flag VMM_TERM_FIXED) the terms of tmpl that no data can separate (see
 * vmm_identify_regress), their names space separated into note[nsize] (may be NULL). -1 when out
 * of memory. Deterministic: the same template always gives the same result. */
int vmm_identify_structural_reduce(vmm_model *tmpl, char *note, size_t nsize);

/* The whole procedure over nruns runs (names for messages). -1 with err. The regressions of one
 * pass share one sample table (vmm_identify_regress), and where the filter model's terms include
 * the target's (the AVMM's the MAVMM's) the target's samples are taken from the filter model's:
 * the same results as separate vmm_identify_regress_x calls, bit for bit. */
int vmm_identify(vmm_identify_result *res, const vmm_ship *ship, const vmm_run *const *runs,
                 const char *const *names, size_t nruns, const vmm_identify_opts *o, vmm_err *err);

/* The text of a rank deficiency of dof d of a model template: "Y: feature 'Yuu' is collinear
 * with 'Y0', 'Yu'" or "... is identically zero". */
void vmm_singular_message(char *buf, size_t size, const vmm_model *model, vmm_dof d,
                          const vmm_lsq_result *reg, const size_t *free_idx);

/* Prints the coefficient table: name, value, se, value x 1000 (and tied / fixed marks). */
void vmm_identify_fprint_table(FILE *f, const vmm_model *model);

/* The covariance of res's coefficients (vmm/host/montecarlo.h): the regressions', or with
 * output_error the refinement's. */
void vmm_model_cov_from_result(vmm_model_cov *mc, const vmm_identify_result *res);

#ifdef __cplusplus
}
#endif

#endif
