/*
 * vmm/adapt.h -- online adaptation: the model's free coefficients re-identified sample by
 * sample while the ship sails (recursive least squares with directional forgetting, a trust
 * region around the prior model, outlier gating and a covariance reset policy).
 *
 * Regression (the batch regression of vmm/invdyn.h, one sample at a time). Per dof d (X, Y, N)
 * the features phi[p_d] are the monomials of the model's FREE terms and the label y_d the prime
 * force of the inverse dynamics minus the fixed terms (vmm_invdyn_rows, the same code as
 * vmm_invdyn_reg_add). Y's tied terms (tie_rudder) are moved to its label with the N
 * coefficients as they stand before the sample (y_Y = l_0 - sum_k (N_k / x_r') m_k): N, then Y,
 * then X, as the batch solve. Each dof is a linear Gaussian model y = phi^T theta + e,
 * e ~ N(0, sigma2_d), theta the free coefficients (prime), P their covariance (prime^2):
 *
 *   a-priori residual  eps = y - phi^T theta,   r = phi^T P phi,   s = r + sigma2
 *   gate               eps^2 > gate^2 s in any dof: the sample is not used (n_gated += 1)
 *   forgetting         mu = exp(-dt / T_forget) (dt the sample's time step, T_forget [s])
 *   directional forgetting (Kulhavy-Karny / Bittanti form, in the information R = P^-1):
 *                      R+ = R - (1 - mu) w w^T / (w^T P w) + w w^T,   w = phi / sqrt(sigma2)
 *                      i.e. a fraction (1 - mu) of the information along the excited direction
 *                      is forgotten and the sample's information added; directions the sample
 *                      does not excite keep theirs (straight sailing does not wind P up). On one
 *                      repeated direction this is exponential forgetting with a memory of
 *                      T_forget. In P form, with rho = w^T P w and g = P w:
 *                        beta = 1 - (1 - mu) / rho   (beta = 1, no forgetting, when
 *                                                     rho < excite (1 - mu): the excitation test)
 *                        P+ = P - beta / (1 + beta rho) g g^T  (forced symmetric)
 *                        theta+ = theta + g eps / (sqrt(sigma2) (1 + beta rho))
 *   quiet-sample test  (info_min > 0) a dof whose sample has rho < info_min (1 - mu) is not
 *                      updated at all (theta, P and sigma2 stay; n_quiet += 1): on a straight
 *                      leg the yaw-rate feature is noise only, and such samples, informative as
 *                      they look, pull the yaw-damping derivatives towards zero (errors in the
 *                      variables; default 0: off; the tests use 1, docs/adaptation.md)
 *   trust region       theta_j clamped to [prior_j - w_j, prior_j + w_j],
 *                      w_j = trust_rel |prior_j| + trust_sd sd0_j  (n_clamped += 1 per clamp)
 *   residual variance  sigma2 <- sigma2 (1 + alpha (min(eps^2 / s, gate^2) - 1)),
 *                      alpha = 1 - exp(-dt / T_sigma), floored at 1e-6 of its initial value; the
 *                      initial value is the mean eps^2 of the prior model over the first n_warm
 *                      usable samples (no update then).
 *   covariance reset   P = P0 = diag(sd0^2) when a diagonal leaves (0, p_max sd0_j^2] or an
 *                      element is not finite, after an update or found so at the start of one
 *                      (that reset stands even if the update then fails; n_reset += 1).
 *   change test        the running mean (weight 1/change_run) of max_d min(eps_d^2 / s_d, gate^2)
 *                      over all samples, gated or not, exceeds change_level: the model no longer
 *                      explains the data (isolated outliers cannot cause it: each adds at most
 *                      gate^2 / change_run). The estimator is re-opened (P = P0 in every dof),
 *                      the mean restarts at 1 and the sample is used (n_change += 1).
 * The prior standard deviations sd0_j are the prior model's standard errors where they are > 0,
 * else prior_rel |prior_j| + 0.01 max_k |prior_k| (k over the dof's free terms).
 *
 * The samples. vmm_adapt_update takes one state x[6] with its accelerations a[3] (as the batch
 * identification: derivatives of smoothed velocities, not the model's own f, which would return
 * the model). vmm_adapt_push builds samples online from the EKF's filtered (forward) states
 * without differentiating them: the regression equation integrated over a block of `block`
 * consecutive pushed states t_0 .. t_n (the integral form of the same equations):
 *   phi_bar = int q phi dt / int q dt,   y_bar = (int q l(x, 0) dt + q (l(x, a_m) - l(x, 0)) T) / int q dt
 * with q = 1/2 rho L^2 V^2 (the prime force scale of each state), l(x, a) the label of
 * vmm_invdyn_rows (every label column), T = t_n - t_0 and a_m = (velocity(t_n) - velocity(t_0)) / T:
 * the inertial part of q l is linear in the acceleration with a constant coefficient (the prime
 * scaling cancels), so its integral is exactly that of the mean acceleration, and only the
 * velocity difference over the block enters (no fit, no smoothing bias). The integrals are
 * trapezoidal over the pushed states, each interval under the controls of the state that starts
 * it (zero-order hold: push(t, x, c) takes the controls applied from t on). The sample (sfeat,
 * slab, dt = T) goes to vmm_adapt_update_rows at the block's end; the next block starts with that
 * last state. The adapted sample therefore lags the filter by T / 2 and carries the filter's own
 * error: with the filter's model right and RK4 propagation (VMM_EKF_RK4; Euler's discretisation
 * biases the samples by a few %) the EKF's states give nearly unbiased samples, but its states
 * lean towards its model when the model is wrong, so a large change is not tracked from them
 * (docs/adaptation.md). Model-independent states from the measurements alone: vmm/kinfilt.h
 * (vmm_kinfilt_adapt_push feeds its fixed-lag smoothed samples here; use 5 s blocks with it).
 * Push only states that followed an accepted measurement update (a state predicted through a
 * dropout is the model's own); a step larger than gap_max, a time that does not increase, a
 * non-finite state or one below VMM_MIN_SPEED restarts the block (blk.n_restart += 1).
 *
 * Everything is caller-owned and fixed-size (no allocation, no globals, no stdio). All
 * functions are transactional: on any error (including VMM_EREJECTED) the estimate (theta, P,
 * sigma2) is exactly as before; only the counters say what happened. Stack: the deepest frame
 * 1344 B on the Cortex-M7 (double, vmm_adapt_push), 704 B on the M4F (float).
 */
#ifndef VMM_ADAPT_H
#define VMM_ADAPT_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"
#include "vmm/dynamics.h"
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/lsq.h"

/* Longest integration block of vmm_adapt_push [samples]. */
#define VMM_ADAPT_MAX_BLOCK 1000

/* Settings (vmm_adapt_default_opts gives the defaults named here). */
typedef struct vmm_adapt_opts {
    vmm_real T_forget;     /* [s] memory of the directional forgetting, > 0 (default 300) */
    vmm_real excite;       /* excitation test: a sample forgets only when rho >= excite (1 - mu), i.e. when
                           it adds at least excite times the information it would forget
                           (default 0.1; 0: classical directional forgetting) */
    vmm_real info_min;     /* quiet-sample test: a dof whose sample adds less than info_min (1 - mu) of
                           information (rho) is not updated at all (n_quiet); 0: off (default 0) */
    vmm_real gate;         /* a-priori residual gate [sigma]; <= 0: off (default 5) */
    size_t change_run;     /* samples in the change test's running mean (EWMA weight 1/change_run); 0: no
                           change test (default 30) */
    vmm_real change_level; /* a change when that mean of the normalised residual exceeds this (default 4) */
    vmm_real trust_rel;    /* trust band half-width relative to |prior| (default 0.5) */
    vmm_real trust_sd;     /* plus this many prior standard deviations (default 3) */
    vmm_real prior_rel;    /* prior sd relative to |prior| where the prior has no se (default 0.2) */
    vmm_real p_max;        /* reset when P_jj > p_max sd0_j^2, >= 1 (default 100) */
    size_t n_warm;         /* samples that set the initial residual variance, >= 1 (default 50) */
    vmm_real T_sigma;      /* [s] memory of the residual variance, > 0 (default 600) */
    size_t block;     /* states per vmm_adapt_push block, 2..VMM_ADAPT_MAX_BLOCK (default 11: 1 s at 10 Hz) */
    vmm_real gap_max; /* [s] a larger step between pushed states restarts the block (default 1) */
} vmm_adapt_opts;

/* The running trapezoidal integrals of one block of vmm_adapt_push (one state stream): vmm_adapt
 * holds one; the split-sample chain (vmm/kinsplit.h) two more, for its half-rate estimators. */
typedef struct vmm_adapt_block {
    size_t bn;         /* states in the current block */
    vmm_real bt0, bt1; /* times of its first and latest state [s] */
    vmm_real bvel0[3]; /* u, v, r of its first state */
    vmm_real bq;       /* int q dt so far */
    vmm_real bq1;      /* q of the latest state */
    vmm_real bfeat[3][VMM_MAX_TERMS], blab[3][VMM_LSQ_MAX_LABELS]; /* int q phi dt, int q l(x, 0) dt */
    vmm_real pfeat[3][VMM_MAX_TERMS], plab[3][VMM_LSQ_MAX_LABELS]; /* q phi, q l(x, 0) of the latest state */
    vmm_real bx1[VMM_NX];                                          /* the latest state */
    vmm_controls bc1;                                              /* and its controls */
    int formed; /* 1 when the last vmm_adapt_block_push closed the block (and, in vmm_adapt's
                   own block, vmm_adapt_push tried its sample) */
    vmm_real sfeat[3][VMM_MAX_TERMS], slab[3][VMM_LSQ_MAX_LABELS]; /* that block's sample */
    vmm_real sdt;                                                  /* and its T [s] */
    unsigned long n_restart; /* restarts (gap, time order, non-finite or slow state) */
} vmm_adapt_block;

/* The recursive estimate of one dof. */
typedef struct vmm_adapt_dof {
    vmm_real theta[VMM_MAX_TERMS];             /* current coefficients (prime) */
    vmm_real prior[VMM_MAX_TERMS];             /* the prior model's */
    vmm_real sd0[VMM_MAX_TERMS];               /* prior standard deviations */
    vmm_real P[VMM_MAX_TERMS * VMM_MAX_TERMS]; /* covariance of theta, p x p, row-major, stride p */
    vmm_real sigma2;                           /* residual (label noise) variance, prime^2 */
    vmm_real sigma2_0;                         /* its value at the end of the warm-up */
    vmm_real eps;                              /* a-priori residual of the last used or gated sample */
} vmm_adapt_dof;

typedef struct vmm_adapt {
    vmm_adapt_opts opts;
    vmm_system sys;  /* ship, prior model (fixed terms, ties, added masses), thrust source */
    size_t nfree[3]; /* free terms per dof (X, Y, N): the estimate's sizes p_d */
    size_t free_idx[3][VMM_MAX_TERMS]; /* their term indices in the model (vmm_invdyn_layout) */
    size_t ntied;                      /* tied Y terms */
    size_t tied_idx[VMM_MAX_TERMS];
    size_t tied_pos[VMM_MAX_TERMS]; /* position of each tie's N partner among N's free terms,
                                       VMM_MAX_TERMS when that N term is fixed */
    vmm_adapt_dof dof[3];           /* X, Y, N */
    size_t nwarm_done;              /* samples averaged into the initial sigma2 so far */
    vmm_real nis_avg;               /* the change test's running mean of max_d min(eps_d^2 / s_d, gate^2) */
    vmm_adapt_block blk;            /* the vmm_adapt_push block; blk.formed: the last push closed it (and
                            tried its sample blk.sfeat/slab/sdt: phi_bar, y_bar columns, for a batch
                            regression over the same samples) */
    /* counters */
    unsigned long n_used;       /* samples that updated the estimate */
    unsigned long n_warm;       /* samples used for the initial sigma2 */
    unsigned long n_gated;      /* samples refused by the residual gate */
    unsigned long n_nonfinite;  /* samples refused as non-finite */
    unsigned long n_slow;       /* samples refused below VMM_MIN_SPEED */
    unsigned long n_quiet;      /* dof updates skipped by the quiet-sample test (opts.info_min) */
    unsigned long n_clamped;    /* coefficient clamps at the trust band */
    unsigned long n_reset;      /* covariance resets (health) */
    unsigned long n_change;     /* covariance resets on a persistent change */
    unsigned long n_split;      /* dof updates with a split-sample noise compensation
                                  (vmm_adapt_update_rows_split) */
    unsigned long n_split_skip; /* compensations left out: the half-difference's information rho_d >= 1/2 */
} vmm_adapt;

/* The defaults above into *opts. */
vmm_status vmm_adapt_default_opts(vmm_adapt_opts *opts);

/* What makes a prior model unusable for vmm_adapt_init (vmm_adapt_check_prior). */
typedef enum vmm_adapt_prior_fault {
    VMM_ADAPT_PRIOR_OK = 0,
    VMM_ADAPT_PRIOR_TERMS,     /* more than VMM_MAX_TERMS terms in an equation (VMM_ERANGE) */
    VMM_ADAPT_PRIOR_TIED_XR,   /* tied Y/N terms with x_r' = 0 */
    VMM_ADAPT_PRIOR_NO_FREE,   /* an equation without free terms: nothing to adapt */
    VMM_ADAPT_PRIOR_NONFINITE, /* a free coefficient not finite */
    VMM_ADAPT_PRIOR_NO_SPREAD  /* a free term with no prior spread: no standard error and the
                                  equation's free coefficients all 0 */
} vmm_adapt_prior_fault;

/* The conditions vmm_adapt_init puts on the prior model m with the options opts (NULL: the
 * defaults): VMM_OK, or the status vmm_adapt_init returns with *fault the reason, *dof the
 * equation (VMM_DOF_X..N; -1 when none) and *term the index of the term in it (m's order;
 * (size_t)-1 when none). fault, dof, term may be NULL. */
vmm_status vmm_adapt_check_prior(vmm_adapt_prior_fault *fault, int *dof, size_t *term, const vmm_model *m,
                                 const vmm_adapt_opts *opts);

/* Starts an adaptation from the prior in sys (ship, model, thrust source as vmm_system_init;
 * the prior's standard errors, where > 0, set sd0). opts NULL: the defaults. VMM_EINVAL for an
 * option out of its range (above) or a prior vmm_adapt_check_prior refuses (VMM_ERANGE for too
 * many terms).
 * On error *ad is unspecified. ad must not alias sys or opts. */
vmm_status vmm_adapt_init(vmm_adapt *ad, const vmm_system *sys, const vmm_adapt_opts *opts);

/* One sample: state x[6] (SI; only u, v, r are used), accelerations a[3] = u_dot, v_dot, r_dot
 * (m/s^2, m/s^2, rad/s^2), the controls held over it, dt [s] (> 0) its time step (for the
 * forgetting). Returns VMM_OK (used, or used for the warm-up), VMM_EREJECTED (gated, counted),
 * VMM_ESPEED (below VMM_MIN_SPEED, counted), VMM_ENONFINITE (a non-finite input, counted),
 * VMM_EINVAL (NULL, dt <= 0). Transactional (see above). Inputs must not alias *ad. */
vmm_status vmm_adapt_update(vmm_adapt *ad, const vmm_real *x, const vmm_real *a, const vmm_controls *c,
                            vmm_real dt);

/* The same with the regression rows given: feat[d][0..p_d-1] (the free terms' features of dof d,
 * the order of vmm_invdyn_layout) and the label columns lab[d][0] (force minus fixed terms) and,
 * for Y, lab[Y][1 + j] (the tied monomials), as vmm_invdyn_rows writes them; dt [s] > 0. Returns
 * and counts as vmm_adapt_update (no VMM_ESPEED). Inputs must not alias *ad. */
vmm_status vmm_adapt_update_rows(vmm_adapt *ad, const vmm_real feat[3][VMM_MAX_TERMS],
                                 const vmm_real lab[3][VMM_LSQ_MAX_LABELS], vmm_real dt);

/* The same with a split-sample noise compensation (vmm/kinsplit.h): (feat, lab) the sample (the
 * mean, or a full-rate estimator's), (dfeat, dlab) in the same layout the half-difference d of
 * two estimates of it whose errors are independent. After each dof's update (not for a dof the
 * quiet-sample test skips), the half-difference's outer product is taken out of the information:
 *   R -= w_d w_d^T, r -= w_d y_d / sigma   (w_d = d / sigma, y_d d's label, Y's with its ties),
 * so that over the samples R = sum (w w^T - w_d w_d^T): E[d d^T] is the Gram matrix of the
 * sample's noise, which errors in the variables would otherwise add (the attenuation of the
 * coefficients). In P form, with g = P w_d, rho_d = w_d^T P w_d and e_d = (y_d - d^T theta) / sigma:
 *   theta -= g e_d / (1 - rho_d),   P += g g^T / (1 - rho_d);
 * left out when rho_d >= 1/2 or is not finite (n_split_skip; a d that large is not noise). A
 * zero row of dfeat changes nothing (g = 0): the caller compensates the dofs it chooses. n_split
 * counts the dof updates compensated. dfeat, dlab both NULL: vmm_adapt_update_rows; one of them
 * NULL: VMM_EINVAL. Returns and counts as vmm_adapt_update_rows (the gate and the change test see
 * (feat, lab) only; a non-finite dfeat or dlab entry in use is VMM_ENONFINITE, counted). Inputs
 * must not alias *ad. */
vmm_status vmm_adapt_update_rows_split(vmm_adapt *ad, const vmm_real feat[3][VMM_MAX_TERMS],
                                       const vmm_real lab[3][VMM_LSQ_MAX_LABELS],
                                       const vmm_real dfeat[3][VMM_MAX_TERMS],
                                       const vmm_real dlab[3][VMM_LSQ_MAX_LABELS], vmm_real dt);

/* A block of vmm_adapt_push on its own: one state x[6] at time t [s] with its controls into *b,
 * with ad's rows, block length and gap (ad is not changed). When the block has `block` states,
 * b->formed = 1 and its sample is in b->sfeat/slab/sdt (the state starts the next block); else
 * b->formed = 0. Restarts as vmm_adapt_push (b->n_restart += 1), and returns VMM_OK or, for NULL,
 * VMM_EINVAL. vmm_adapt_block_init empties a block. */
vmm_status vmm_adapt_block_init(vmm_adapt_block *b);
vmm_status vmm_adapt_block_push(vmm_adapt_block *b, const vmm_adapt *ad, vmm_real t, const vmm_real *x,
                                const vmm_controls *c);

/* vmm_adapt_push with the half-difference rows of vmm_adapt_update_rows_split for the sample its
 * block closes (both NULL: vmm_adapt_push; one of them NULL: VMM_EINVAL, the block unchanged). */
vmm_status vmm_adapt_push_split(vmm_adapt *ad, vmm_real t, const vmm_real *x, const vmm_controls *c,
                                const vmm_real dfeat[3][VMM_MAX_TERMS],
                                const vmm_real dlab[3][VMM_LSQ_MAX_LABELS]);

/* One filtered state x[6] at time t [s] with its controls into the current block; when the block
 * has `block` states, its integrated sample is formed (ad->blk.formed = 1, blk.sfeat/slab/sdt) and passed
 * to vmm_adapt_update_rows, whose status is returned; the state also starts the next block.
 * Otherwise VMM_OK, ad->blk.formed = 0. A non-finite or non-increasing t, a step above gap_max, a
 * non-finite state or controls or a speed below VMM_MIN_SPEED restart the block (with this state
 * when it is usable, else empty) and return VMM_OK (blk.n_restart += 1). VMM_EINVAL for NULL. */
vmm_status vmm_adapt_push(vmm_adapt *ad, vmm_real t, const vmm_real *x, const vmm_controls *c);

/* The current model: the prior with every free coefficient replaced by its estimate, its
 * standard error by sqrt(P_jj), the ties applied (vmm_model_apply_ties). model must not alias
 * *ad. */
vmm_status vmm_adapt_model(vmm_model *model, const vmm_adapt *ad);

/* Resets every covariance to P0 (a manual re-opening; theta and sigma2 are kept). */
vmm_status vmm_adapt_reset(vmm_adapt *ad);

#ifdef __cplusplus
}
#endif

#endif
