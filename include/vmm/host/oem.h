/*
 * vmm/host/oem.h -- output-error refinement of an identified model (host layer; allocates).
 *
 * The regression of method.md sec. 8 is an equation-error method: its regressors (the smoothed
 * u, v, r and their numerical derivatives) carry the smoother's errors, which bias weakly
 * determined terms (on the wPCC zigzags X_vr by -29 %, N_v by -20 %). The output-error method
 * (maximum likelihood when the measurements carry white noise and the model is deterministic;
 * Jategaonkar, Flight Vehicle System Identification, ch. 4) takes the regression's model as its
 * start and minimises, over the model's free coefficients and every run's initial state,
 *
 *     J = sum over runs j, samples k of  w_j [ ((x0_k - x0_sim,k)/sigma_pos)^2 + ((y0_k - y0_sim,k)/sigma_pos)^2
 *                                    + psi_weight (wrap(psi_k - psi_sim,k)/sigma_psi)^2
 *                                    + r_weight ((r_k - r_sim,k)/sigma_r)^2 ]   (r: optional)
 *
 *       + prior_weight (p - p_start)^T C^-1 (p - p_start)        (optional MAP prior, C given)
 *       + sum over spans, states s of ((x_s - x_init,s)/x_sigma_s)^2  (optional, per span)
 *       + sum over captive tests i, dofs d of captive_info[d] (F_d,i - F_d(model))^2
 *                                                    (optional: hybrid output error, prime forces)
 *       + (min(0, C - C_min) / sigma_C)^2      (optional: course stability, vmm_course_stability)
 *
 * where w_j is the run weight (run_weight: 1, or N / (R N_j) for equal run weights) and the
 * simulation starts from the run's (estimated) initial state and is driven by the
 * run's measured controls: classical RK4 from sample to sample of every K-th of the run's own
 * samples (max_step; K = 1 on logs slower than 60 Hz), the controls linear between samples
 * (the midpoint stages see the log's control at the step's midpoint: the sample there, or the
 * mean of the two around it); the sums over samples k run over those samples. Levenberg-Marquardt (Marquardt's
 * diagonal scaling) on the Gauss-Newton normal matrix. The sensitivities are analytic: the
 * discrete RK4 step differentiated exactly with respect to the coefficients (the model is
 * linear in them) and the initial state (vmm/host/oem_sens.h), the runs on threads; forward
 * differences for a parameter that is neither (and all with fd_sensitivities).
 * Tied terms follow their N counterparts; fixed terms stay fixed.
 * On request (free_masses) the added masses are parameters too (forward differences), with the
 * mass matrix held positive definite: a step that makes m' - Xudot', m' - Yvdot', I_z' - Nrdot'
 * or the sway-yaw determinant non-positive is rejected as a failed simulation is.
 *
 * Covariance of the result: sigma2 H^-1 (H = J^T J plus the priors' information) with sigma2 =
 * the data's part of J_min / (n_obs - n_param) (1 when
 * sigma_pos and sigma_psi are the true noise), i.e. the Cramer-Rao bound of the estimate (with
 * equal run weights the weighted estimate's, not the bound); its
 * coefficient block goes beside the parameter file (P.cov) for the Monte Carlo.
 *
 * Use it when the runs are short enough that the model, started right, follows them (model
 * tests in a basin, the synthetic campaign); on long runs with disturbances (waves, current,
 * carriage effects) the simulation drifts and the filter-based regression alone is the safer
 * estimate.
 */
#ifndef VMM_HOST_OEM_H
#define VMM_HOST_OEM_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/host/err.h"
#include "vmm/host/run.h"

struct vmm_captive;

typedef struct vmm_oem_opts {
    int max_iter;      /* Levenberg-Marquardt iterations (default 40) */
    double rtol;       /* converged when an accepted step lowers J by less than rtol * J
                            (default 1e-9) */
    double gtol;       /* converged when, after an accepted step, the relative gradient
                            max_j |g_j| / sqrt(H_jj J) (the largest cosine between the weighted
                            residual vector and a sensitivity column; 0 at a minimum) is below
                            gtol (default 1e-3) ... */
    double xtol;       /* ... and the relative step of the coefficients max_j |dp_j| /
                            max(|p_j|, 1e-3) is below xtol (default 1e-4) */
    double sigma_pos;  /* [m] weight of the x0, y0 residuals (default 0.05/3: the filter's e_pos/3) */
    double sigma_psi;  /* [rad] weight of the psi residuals (default 0.5/3 deg) */
    double psi_weight; /* relative weight of the heading residuals: J's psi part is psi_weight *
                            sum (wrap(psi_k - psi_sim,k) / sigma_psi)^2 (> 0 and finite; default
                            1: the weights of sigma_pos and sigma_psi alone, bit for bit) */
    double r_weight;   /* relative weight of a fourth residual per sample, the yaw rate: J += r_weight
                            sum (r_k - r_sim,k)^2 / sigma_r^2, r_k the span's r_meas (vmm_oem_span;
                            a span without: none). >= 0 and finite; default 0: no yaw-rate
                            residual, three per sample, the objective of before bit for bit */
    double sigma_r;    /* [rad/s] the yaw rate's standard deviation (> 0 when r_weight > 0; e.g.
                            the smoother's; identify: 0.02 U / L, the initial-state prior's) */
    int run_weight;    /* how the runs weigh against each other (vmm_oem_run_weight):
                            VMM_OEM_RUN_WEIGHT_SAMPLES (0, the default): every measured value
                            alike, so a run weighs by its length; VMM_OEM_RUN_WEIGHT_EQUAL:
                            every run alike: the residuals of run j weigh w_j = N / (R N_j),
                            N_j the run's measured values (over all its spans: the spans with the
                            same `run` pointer are one run; at max_step > 0 each grid value
                            counts the log samples averaged into it), N their sum over the R
                            runs. The weights sum to N, so the data's total weight, and with it
                            the captive rows' and the priors' weight relative to it, is that of
                            samples weighting; with one run (or runs of equal length) both are
                            the same. A span's position RMSE is unweighted either way. The
                            distributed refinement (vmm/host/partial.h, one span per call)
                            sees one run at a time: samples weighting there. */
    /* MAP prior on the free coefficients: J += prior_weight (p - p_start)^T C^-1 (p - p_start),
       C = prior_cov[ncoef*ncoef] (row-major, the free terms in the order of the result's
       free_idx: X, then Y, then N; e.g. the regression's covariance), prior_weight >= 0
       (1: C as given; 0: no prior). prior_cov NULL: no prior (default). */
    const double *prior_cov;
    double prior_weight;  /* default 1 */
    int progress;         /* 1: one line per iteration on stderr */
    int threads;          /* threads of the sensitivity pass, over the runs (<= 0, the default:
                            the online processors); the result is the same for any number */
    int fd_sensitivities; /* 1: every sensitivity by forward differences (one simulation per
                             parameter), as a cross-check of the analytic ones (default 0) */
    /* Hybrid output error: every static captive test of `captive` (vmm/host/captive.h, not
       owned; NULL: none, the default) is one more residual per dof, measured minus model prime
       force (r = 0, the test's delta and thrust from captive_thrust, a vmm_captive_thrust),
       squared and weighted by captive_info[d] (> 0, per dof X, Y, N; identify sets it to W /
       sigma2_free,d: a test weighs as W free-running samples of the regression whose residual
       variance is the unit). The captive forces do not depend on the added masses or the
       initial states, only on the coefficients. */
    const struct vmm_captive *captive;
    int captive_thrust;
    double captive_info[3];
    /* Added masses freed as parameters: bit i set = added mass i of vmm_added_mass_name
       (Xudot Yvdot Yrdot Nvdot Nrdot) is estimated (default 0: all held at the start model's).
       No prior holds them; the mass matrix stays positive definite. With the bit
       VMM_OEM_TIE_YRDOT_NVDOT too (and both bits of Yrdot and Nvdot) the two are one parameter,
       Y_rdot' = N_vdot' (potential flow's symmetric added-mass matrix; both prime over
       1/2 rho L^4): its start value the mean of the start model's two, its sensitivity the sum
       of the two masses' (forward differences moving both), both set equal in the result. */
    unsigned free_masses;
    /* Course stability: with stability_min finite, one more residual min(0, C - stability_min)
       / stability_sigma, C the linear criterion of vmm_course_stability (prime): a one-sided
       soft constraint C >= stability_min (|stability_min| < 1; stability_sigma > 0, default
       1e-8: a shortfall of 1e-6 costs 1e4 in J). Default NaN: off. */
    double stability_min;
    double stability_sigma;
    /* [s] the largest simulation step: each span is simulated, and its residuals taken, at every
       K-th of its log samples from its first, K the largest odd number with K dt <= max_step (dt
       the span's mean sample interval; at least 1; a span's last sample is kept, so its last
       step may be shorter), the midpoint stages' controls the log's interpolated linearly to the
       step's midpoint (the sample there, or the mean of the two around it). Each grid residual
       compares the grid state with the mean of the log's measurements in its window of K samples
       centred on it, weighted by their number, so the objective keeps every sample's
       information. 0: every sample (K = 1, the code without a step bit for bit). Default 0.05:
       logs slower than 60 Hz unchanged (the 10 Hz KVLCC2 runs), 100 Hz logs every 5th sample
       (docs/oem.md, Simulation step). Finite and >= 0. */
    double max_step;
} vmm_oem_opts;

/* vmm_oem_opts.run_weight */
typedef enum { VMM_OEM_RUN_WEIGHT_SAMPLES = 0, VMM_OEM_RUN_WEIGHT_EQUAL = 1 } vmm_oem_run_weight;

void vmm_oem_opts_default(vmm_oem_opts *o);

/*
 * The linear course-stability criterion of sys's model in prime units, at u' = 1 and v' = r' =
 * delta = T' = 0 (the straight course at the approach speed):
 *     C = Y_v (N_r - m' x_G') - N_v (Y_r - m')
 * with Y_v = dY_D'/dv', Y_r = dY_D'/dr', N_v, N_r likewise: the sum over the model's terms of
 * coefficient times the monomial's derivative there (Yv + Yuv + Yuuv, Yr + Yur + Yuur, ...;
 * the catalogue has no term coupling v' or r' with T'), m' = sys->m_p, x_G' = sys->xG_p. C is
 * the determinant of the linearised sway-yaw damping matrix [[Y_v, Y_r - m'], [N_v, N_r - m'
 * x_G']] of method.md sec. 3's equations; with the mass matrix positive definite the straight
 * course is stable when C > 0 (and the trace condition holds, as for every ship with Y_v < 0
 * and N_r - m' x_G' < 0), and the added masses do not change its sign. deriv (NULL or [4])
 * receives Y_v Y_r N_v N_r.
 */
double vmm_course_stability(double *deriv, const vmm_system *sys);

/* vmm_oem_opts.free_masses: Y_rdot and N_vdot estimated as one parameter (bit after the masses';
 * valid with both masses' bits, VMM_OEM_MASSES_YRDOT_NVDOT: added masses 2 and 3) */
#define VMM_OEM_TIE_YRDOT_NVDOT    (1u << VMM_N_ADDED_MASS)
#define VMM_OEM_MASSES_YRDOT_NVDOT ((1u << 2) | (1u << 3))

/* Parses a list of added-mass names (blanks or commas between them; "all": the five;
 * "Yrdot=Nvdot" or "Nvdot=Yrdot": the two tied, one parameter) into bits of
 * vmm_oem_opts.free_masses (VMM_OEM_TIE_YRDOT_NVDOT with a tie). -1 with err naming an unknown
 * or duplicate name, a tie of a mass with itself or of any other pair, or an empty list. */
int vmm_oem_parse_masses(unsigned *bits, const char *list, vmm_err *err);

/* The part of one run the refinement fits: rows with t0 <= time <= t1, the initial state
 * estimate x_init at the first of them (e.g. the smoothed state there). Several spans may
 * cover one run (segments: multiple shooting), each with its own initial state. */
typedef struct vmm_oem_span {
    const vmm_run *run;
    const char *name;  /* for messages */
    double t0, t1;     /* [s] */
    double x_init[6];  /* SI state at the first row of the span */
    double x_sigma[6]; /* [m, m, rad, m/s, m/s, rad/s] prior standard deviations of the
                             initial state around x_init: J += sum ((x - x_init)/x_sigma)^2;
                             0: no prior on that state (free, as without) */
    /* the measured yaw rate for vmm_oem_opts.r_weight > 0 (e.g. the smoother's): r_meas[r_n]
       [rad/s] at the times r_t[r_n] [s] (increasing; a span row whose time is not among them
       has no yaw-rate residual, nor has a NaN); r_meas NULL: none (not owned) */
    const double *r_t, *r_meas;
    size_t r_n;
} vmm_oem_span;

typedef struct vmm_oem_result {
    vmm_model model;                                   /* refined; se = sqrt(diag of the covariance) */
    size_t nfree[3];                                   /* free terms per dof and their indices: the */
    size_t free_idx[3][VMM_MAX_TERMS];                 /* order of cov (X, then Y, then N) */
    size_t ncoef;                                      /* nfree[0] + nfree[1] + nfree[2] */
    double cov[3 * VMM_MAX_TERMS * 3 * VMM_MAX_TERMS]; /* ncoef x ncoef: the coefficient block
                                             of the joint covariance (initial states
                                             marginalised) */
    double cost_start, cost;                           /* J at the start and at the minimum */
    double sigma2;                     /* (cost - cost_prior - cost_captive - cost_stability) /
                                             (n_obs - n_param) */
    size_t step_min, step_max;         /* log samples per simulation step (K of max_step), the
                                             smallest and largest over the spans */
    size_t nobs, nparam;               /* measured values (3 per fully measured sample kept by
                                             the step: every K-th; 4 with the yaw rate);
                                             free coefficients + 6 per run */
    int iterations;                    /* Levenberg-Marquardt iterations done */
    int converged;                     /* 1: gtol and xtol met, or rtol met, or no step
                                             lowers J; 0: max_iter reached (a warning) */
    double grad_rel, step_rel;         /* the criterion's values at the last iteration */
    double cost_prior;                 /* the priors' part of cost */
    double cost_captive;               /* the captive rows' part of cost (0 without) */
    double captive_rel[3];             /* RMS captive error over RMS measured per
                                             dof of the refined model (NaN without captive rows) */
    double cost_stability;             /* the course-stability row's part of cost (0 without) */
    double stability_start, stability; /* the course-stability criterion C of the start
                                             and of the refined model (vmm_course_stability) */
    unsigned free_masses;              /* as in the options (VMM_OEM_TIE_YRDOT_NVDOT included) */
    double mass_se[5];                 /* standard errors of the freed added masses
                                             (Xudot Yvdot Yrdot Nvdot Nrdot; 0 when held) */
    size_t ndropped;                   /* spans whose simulation with the start model fails:
                                             left out (rmse NaN), named in dropped */
    char dropped[256];
    size_t nsign; /* physically signed quantities whose sign differs
                                             from the start model's (the regression's), named
                                             with both values in sign_changes */
    char sign_changes[512];
    size_t nruns;
    double *rmse_start, *rmse; /* [nruns] position RMSE [m] of the simulation with the
                                             start and the refined model (allocated) */
    double *x_init;            /* [nruns*6] refined initial states (allocated) */
    size_t *npos;              /* [nruns] samples with both positions measured */
    double seconds;            /* wall-clock time */
} vmm_oem_result;

void vmm_oem_result_init(vmm_oem_result *r);
void vmm_oem_result_free(vmm_oem_result *r);

/*
 * Refines start (free terms; ties and fixed terms as flagged) on nruns spans (the result's
 * arrays are per span). The spans need the
 * columns time, x0, y0, psi, delta and, when the model uses thrust, thrust (VMM_THRUST_GIVEN) or
 * rev (VMM_THRUST_FROM_REV); time and controls finite, time increasing; at least 3 rows and 6
 * measured values each. A NaN x0, y0 or psi is a missing measurement: it has no residual (the
 * simulation runs through it); an infinite one is an error. Returns 0, or -1 with
 * err (res initialised by vmm_oem_result_init; its previous arrays are freed on success): a
 * bad column or row (file and line), a simulation of the start model that fails on every span
 * ("... the start model's simulation fails at t = 12.3 s: speed below minimum"; a span that
 * fails while others do not is dropped and named in res->dropped), a coefficient the
 * positions do not determine (named), a prior covariance that is not positive definite. res
 * is untouched on error.
 *
 * Physically signed quantities checked against start: Xu+Xuu, Xdeltadelta, Yv, Yr+Yur, Ydelta,
 * Yvvdelta, Nv, Nr, Nr+Nur, Ndelta, Nvvdelta (those the model has with a free member; a term
 * the model lacks counts 0, so Yr+Yur is Yr in the LVMM). A sign change is never silent: it is counted and named in the result.
 */
int vmm_oem_refine(vmm_oem_result *res, const vmm_ship *ship, const vmm_model *start, vmm_thrust_source src,
                   const vmm_oem_span *spans, size_t nruns, const vmm_oem_opts *o, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
