/*
 * vmm/host/oem_sens.h -- the output-error refinement's forward sensitivities (host layer):
 * the discrete RK4 simulation of one run differentiated exactly, stage by stage, with respect
 * to the model's linear coefficients and the run's initial state, and the Gauss-Newton normal
 * equations accumulated from them; and the loop over runs on threads.
 *
 * The model is linear in its coefficients: f(x, c) = [kinematics; K M^-1 (Phi(x, c) theta +
 * rigid-body terms)], Phi the monomials of the terms (vmm/model.h), M the prime mass matrix, K
 * the SI scale factors V^2/L, V^2/L, V^2/L^2. So d f / d theta_j = K M^-1 (the column of Phi of
 * term j; a free N term with its Y partner tied to it, Y_k = N_k / x_r', moves both forces), and
 * d f / d x is the model's analytic Jacobian (vmm_system_f). One RK4 step
 *     x+ = x + h/6 (k1 + 2 k2 + 2 k3 + k4),  k_s = f(x + a_s h k_(s-1), c_s)
 * gives, with S = d x / d p (6 x nl),
 *     dk_s = A_s (S + a_s h dk_(s-1)) + B_s,   S+ = S + h/6 (dk1 + 2 dk2 + 2 dk3 + dk4),
 * A_s = d f / d x and B_s = d f / d p at stage s's point: the exact derivative of the simulation
 * actually run (not of the continuous trajectory), so the Gauss-Newton matrix is that of the
 * discrete cost. The initial-state columns of S start as identity columns, the coefficients'
 * as zero.
 *
 * The stages are those of the refinement's residuals (vmm/host/oem.h): RK4 from each of the
 * run's sample times to the next, the controls of sample i at stage 1, of sample i + 1 at stage
 * 4, at the midpoint stages their mean (in vmm_real) or, with the _mid variants, the given
 * midpoint controls (the refinement's step of several log samples: the samples here are every
 * K-th of the log's), the step h = (vmm_real)(t[i+1] - t[i]). f and its Jacobian are evaluated
 * in vmm_real, the state and the sensitivities in double.
 */
#ifndef VMM_HOST_OEM_SENS_H
#define VMM_HOST_OEM_SENS_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/system.h"

/* The linear coefficients p_j (j < nc) of a sensitivity run: term k[j] of dof d[j] (VMM_DOF_X,
 * _Y, _N) of the system's model; a FREE N term whose Y partner is TIED (tie_rudder) moves Y by
 * 1 / x_r' as well. nc <= 3 * VMM_MAX_TERMS. */
typedef struct vmm_oem_coefs {
    size_t nc;
    const int *d;    /* [nc] */
    const size_t *k; /* [nc] */
} vmm_oem_coefs;

/* One run of the refinement: n >= 1 samples at times t[n] [s], the measurements z[n*3]
 * (x0 [m], y0 [m], psi [rad]; NaN: missing, no residual), the controls c[n], the weights
 * w[3] (sigma_pos, sigma_pos, sigma_psi) and the initial state x_init[6] (SI). */
typedef struct vmm_oem_sens_run {
    size_t n;
    const double *t, *z;
    const vmm_controls *c;
    const double *x_init;
    const double *w;
    const double *sw; /* [n*3] each residual's weight (the square root of the measurements
                         averaged into z), or NULL: 1 */
} vmm_oem_sens_run;

/* Doubles of workspace vmm_oem_sens needs for nl = nc + 6 parameters. */
size_t vmm_oem_sens_work_size(size_t nc);

/*
 * Simulates run o with sys from its initial state carrying the sensitivities of the state to
 * the nl = cf->nc + 6 parameters (the coefficients of cf, then the initial state x0, y0, psi,
 * u, v, r), and with the weighted residual derivatives J_i = d res_i / d p of every sample
 * (res_i = (z_i - x_i) / w, psi wrapped; 0 for a missing measurement):
 *   - A[nl*nl] (row-major, full) = sum_i J_i^T J_i and g[nl] = -sum_i J_i^T rb_i, when A is not
 *     NULL (g and rb[n*3], the weighted residuals at this point, needed then), the sums taken
 *     in sample order;
 *   - cols[nl * 3n] (column j of parameter j at cols + j*3n, row i*3 + q) = J, when not NULL.
 * work[vmm_oem_sens_work_size(nc)] scratch. Returns 0, or -1 with *t_fail the sample time of
 * the step that failed and *st the error of f (VMM_ESPEED, VMM_ENONFINITE for a non-finite
 * derivative, Jacobian or sensitivity); A, g, cols are then partly written.
 */
int vmm_oem_sens(double *A, double *g, double *cols, const vmm_system *sys, const vmm_oem_coefs *cf,
                 const vmm_oem_sens_run *o, const double *rb, double *work, double *t_fail, vmm_status *st);

/* vmm_oem_sens with the controls cmid[i] at the midpoint stages of the step from sample i to
 * i + 1 (cmid[o->n - 1], not aliasing anything written; NULL: the mean of the step's ends, as
 * vmm_oem_sens). */
int vmm_oem_sens_mid(double *A, double *g, double *cols, const vmm_system *sys, const vmm_oem_coefs *cf,
                     const vmm_oem_sens_run *o, const vmm_controls *cmid, const double *rb, double *work,
                     double *t_fail, vmm_status *st);

/*
 * The sensitivities of a run in chunks, so that one run's sensitivity pass can be split over
 * threads: chunk c of a run of n samples holds the samples vmm_oem_sens_chunk_start(n, c) ..
 * vmm_oem_sens_chunk_start(n, c + 1) - 1, c < vmm_oem_sens_nchunks(n), about VMM_OEM_CHUNK
 * samples each (the split depends only on n). A chunk is simulated from its own first state
 * (the run's simulated state there) with its own initial-state parameters; the chunks'
 * normal equations are then chained in order into the run's (vmm_oem_sens_chain), exactly in
 * exact arithmetic: the discrete simulation is the same, and the chunk's sensitivities are the
 * run's by the chain rule, d x / d p = d x / d (p_coef, x_c) E with E = [I 0; d x_c / d p].
 */
#define VMM_OEM_CHUNK 500
size_t vmm_oem_sens_nchunks(size_t n);
size_t vmm_oem_sens_chunk_start(size_t n, size_t c);

/*
 * vmm_oem_sens's normal equations (A[nl*nl], g[nl], both written; rb[nres*3]) over the first nres
 * samples of o, o->x_init the state at its first sample. When S_end is not NULL o holds nres + 1
 * samples and the simulation goes on to the last: S_end[6*nl] (row-major, row q the state q) =
 * d x / d p there, x_end[6] the state there (the next chunk's first, bit for bit the state the
 * refinement's residual simulation reaches). Returns as vmm_oem_sens.
 */
int vmm_oem_sens_chunk(double *A, double *g, double *S_end, double *x_end, const vmm_system *sys,
                       const vmm_oem_coefs *cf, const vmm_oem_sens_run *o, size_t nres, const double *rb,
                       double *work, double *t_fail, vmm_status *st);
/* vmm_oem_sens_chunk with the midpoint controls cmid[nres] (NULL: the mean; vmm_oem_sens_mid) */
int vmm_oem_sens_chunk_mid(double *A, double *g, double *S_end, double *x_end, const vmm_system *sys,
                           const vmm_oem_coefs *cf, const vmm_oem_sens_run *o, const vmm_controls *cmid,
                           size_t nres, const double *rb, double *work, double *t_fail, vmm_status *st);

/*
 * The general form of the four above, with nz residuals per sample: nz = 3 (x0, y0, psi, as
 * they are) or 4, a fourth residual (z_r - r) / w[3] on the yaw rate (state VMM_R) [rad/s]; z,
 * sw and rb then hold [n*4] (q = 3 the yaw rate; a NaN z_r has no residual), o->w [4], cols
 * nl * 4n. S_end NULL: no continuation (then x_end is not written); cols NULL with A, or A
 * NULL with cols, as vmm_oem_sens. nz = 3 is vmm_oem_sens_chunk_mid (S_end set) or
 * vmm_oem_sens_mid (nres = o->n) bit for bit. Another nz: -1 with VMM_EINVAL.
 */
int vmm_oem_sens_nz(double *A, double *g, double *cols, double *S_end, double *x_end, const vmm_system *sys,
                    const vmm_oem_coefs *cf, const vmm_oem_sens_run *o, const vmm_controls *cmid, size_t nres,
                    size_t nz, const double *rb, double *work, double *t_fail, vmm_status *st);

/*
 * Adds a chunk's normal equations Ac[nl*nl], gc[nl] (its parameters: the nc coefficients, then
 * its first state) to the run's A[nl*nl] (full, symmetric), g[nl] (the coefficients, then the
 * run's initial state): A += E^T Ac E, g += E^T gc with E = [I 0; Sig], Sig[6*nl] = d x_c / d p
 * at the chunk's first sample (for the first chunk [0 I]); then Sig = S_end E (S_end[6*nl] of
 * vmm_oem_sens_chunk; NULL for the last chunk: Sig unchanged), the next chunk's.
 * work[nl*nl + 6*nl] scratch; no aliasing.
 */
void vmm_oem_sens_chain(double *A, double *g, double *Sig, const double *Ac, const double *gc,
                        const double *S_end, size_t nc, double *work);

/* The number of online processors (at least 1): the default thread count. */
int vmm_oem_default_threads(void);

/*
 * Calls fn(ctx, i, worker) for i = 0 .. n-1 on `threads` threads (<= 0: the default; never more
 * than n; 1: in the caller's thread, in order), worker in 0 .. threads-1 naming the calling
 * thread (for its own workspace). The items are taken in order by whichever thread is free:
 * fn must write only item i's results and worker's workspace, so that the results do not
 * depend on the thread count. Returns the number of threads used (>= 1); when a thread cannot
 * be created the remaining items run on the threads there are.
 */
int vmm_oem_parallel_for(size_t n, int threads, void (*fn)(void *ctx, size_t i, int worker), void *ctx);

#ifdef __cplusplus
}
#endif

#endif
