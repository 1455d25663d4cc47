/*
 * vmm/kinfilt.h -- a model-independent kinematic estimator: the velocities and accelerations of
 * the ship from its measured positions and heading alone, with no hydrodynamic model, for the
 * online adaptation (vmm/adapt.h). A filter built on the model being adapted (the EKF) leans
 * towards that model and feeds its own bias back into the adaptation; this one cannot.
 *
 * Model. Three independent axes in the earth frame, a = x0 [m], y0 [m], psi [rad], each a
 * constant-acceleration (white-jerk) Kalman filter with the state s = (a, a_dot, a_ddot):
 *   s_k = F s_{k-1} + w,  F = [1 h h^2/2; 0 1 h; 0 0 1],  h = t_k - t_{k-1} [s]
 *   Q = q [h^5/20 h^4/8 h^3/6; h^4/8 h^3/3 h^2/2; h^3/6 h^2/2 h]   (q the jerk's spectral density,
 *       q_pos [m^2/s^5] for x0 and y0, q_psi [rad^2/s^5] for psi)
 *   z_k = a_k + e,  e ~ N(0, sigma^2)  (sigma_pos [m], sigma_psi [rad]); the heading innovation is
 *       wrapped to (-pi, pi] (vmm_ekf_wrap_angle), so the filter's psi is continuous (unwrapped).
 *   A measured yaw rate (a rate gyro, z[3] = r [rad/s]) is a second measurement of the heading
 *       axis, of its rate and the gyro's bias b_r: z_r = psi_dot + b_r + e_r, e_r ~ N(0, sigma_r^2),
 *       independent of the heading's noise, applied as a second scalar update after the
 *       heading's (the same gate). b_r is a fourth state of the heading axis, a random walk
 *       (b_r' = w_b, spectral density q_bias [rad^2/s^3]; F's row e_3, Q_33 = q_bias h), started
 *       at 0 with sd sigma_bias and kept over restarts; the heading makes it observable, so the
 *       smoothed r = psi_dot is the bias-corrected rate. q_bias 0: no bias state (z_r = psi_dot +
 *       e_r, the heading axis 3 states, every result as before bit for bit). Without a gyro the
 *       bias state is carried uncoupled (the outputs as without it). With the gyro the yaw rate is
 *       measured rather than differentiated from a noisy heading (the errors-in-variables
 *       attenuation of the adapted yaw derivatives, docs/adaptation.md).
 *   update (per axis, scalar, row H = e_0; the gyro's e_1 + e_3): nu = z - H s_pred,
 *       S = H P H^T + sigma^2, K = P H^T / S, s += K nu, P -= K (P H^T)^T (forced symmetric);
 *       nu^2 > gate^2 S: not updated (n_gated += 1); a missing (non-finite) component: predicted
 *       only (n_missing += 1).
 * Fixed-lag smoother. The last lag + 1 filtered states stay in a ring with the RTS gains
 *   C_k = P_{k|k} F_{k+1}^T P_{k+1|k}^-1 (Cholesky solve, formed when sample k+1 arrives),
 * and the smoothed state `lag` samples back is the RTS backward recursion over the ring:
 *   s_{k|n} = s_{k|k} + C_k (s_{k+1|n} - F_{k+1} s_{k|k}),  from s_{n|n} down to k = n - lag.
 * Its error does not depend on any hydrodynamic model: white measurement noise attenuated by the
 * smoother, and a small, time-symmetric bias where the jerk is large against q (docs/adaptation.md
 * gives the measured figures). The body-frame outputs:
 *   u = x0_dot cos psi + y0_dot sin psi,   v = -x0_dot sin psi + y0_dot cos psi,   r = psi_dot
 *   u_dot = x0_ddot cos psi + y0_ddot sin psi + r v,   v_dot = -x0_ddot sin psi + y0_ddot cos psi - r u,
 *   r_dot = psi_ddot.
 * The ring also carries the controls handed in with each measurement (held from its time on), so
 * the lagged state is paired with the controls that acted on it.
 * A time that is not finite or does not increase, a step above gap_max, or a first sample without
 * all three components restarts the estimator (the ring empties; n_restart += 1); the first usable
 * sample starts it with s = (z, 0, 0), P = diag(sigma^2, v0^2, a0^2) (v0 = 2 m/s, a0 = 0.5 m/s^2;
 * 0.5 rad/s, 0.1 rad/s^2 for psi).
 *
 * The gyro bias of the newest filtered state: vmm_kinfilt_gyro_bias.
 * Everything is caller-owned and fixed-size (no allocation, no globals, no stdio); float-clean.
 * vmm_kinfilt_step is transactional: on an error the estimator is exactly as before.
 */
#ifndef VMM_KINFILT_H
#define VMM_KINFILT_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"
#include "vmm/dynamics.h"
#include "vmm/adapt.h"

/* Longest smoothing lag [samples]. */
#define VMM_KINFILT_MAX_LAG 50

/* The measurement vector z[VMM_KINFILT_NZ] of vmm_kinfilt_step: x0 [m], y0 [m], psi [rad] and
 * the yaw rate r [rad/s] (NaN when there is no gyro, or its sample is missing). */
#define VMM_KINFILT_NZ  4
#define VMM_KINFILT_Z_R 3

/* The default spectral density of the gyro bias's random walk [rad^2/s^3] (vmm_kinfilt_opts.q_bias). */
#define VMM_KINFILT_Q_BIAS VMM_R(1e-11)

/* The states of the three axes in a row (x0, y0: 3 each; psi: 3, and the gyro bias), and their
 * n x n matrices (9, 9 and 16). */
#define VMM_KINFILT_NS 10
#define VMM_KINFILT_NC 34

typedef struct vmm_kinfilt_opts {
    vmm_real sigma_pos;  /* [m] position measurement standard deviation, > 0 (default 0.0167) */
    vmm_real sigma_psi;  /* [rad] heading measurement standard deviation, > 0 (default 0.167 deg) */
    vmm_real q_pos;      /* [m^2/s^5] jerk spectral density of x0, y0, > 0 (default 1e-3) */
    vmm_real q_psi;      /* [rad^2/s^5] jerk spectral density of psi, > 0 (default 1e-5) */
    vmm_real sigma_r;    /* [rad/s] yaw-rate (gyro) measurement standard deviation, > 0, used when z[3] is
                            finite (default 0.02 deg/s: a MEMS/FOG rate gyro at 10 Hz) */
    vmm_real q_bias;     /* [rad^2/s^3] spectral density of the gyro bias's random walk, >= 0; 0: no bias
                            state, the yaw rate taken as measured (default VMM_KINFILT_Q_BIAS 1e-11) */
    vmm_real sigma_bias; /* [rad/s] the bias's initial standard deviation, > 0 (default 0.5 deg/s) */
    size_t lag;          /* smoothing lag [samples], 0..VMM_KINFILT_MAX_LAG (default 30: 3 s at 10 Hz) */
    vmm_real gate;       /* innovation gate [sigma] per component; <= 0: off (default 5) */
    vmm_real gap_max;    /* [s] a larger step restarts the estimator, > 0 (default 1) */
} vmm_kinfilt_opts;

/* One filtered sample of the ring; per axis (x0, y0, psi) the state value, rate, acceleration
 * (and psi's gyro bias) from s[3 ax], the RTS gain to the next entry (n x n row-major) from C[9 ax]. */
typedef struct vmm_kinfilt_entry {
    vmm_real t;                 /* [s] */
    vmm_real s[VMM_KINFILT_NS]; /* filtered states */
    vmm_real C[VMM_KINFILT_NC]; /* RTS gains */
    vmm_controls c;             /* the controls handed in with this sample */
} vmm_kinfilt_entry;

typedef struct vmm_kinfilt {
    vmm_kinfilt_opts opts;
    vmm_kinfilt_entry ring[VMM_KINFILT_MAX_LAG + 1];
    size_t n;                   /* entries in the ring (<= lag + 1) */
    size_t head;                /* index of the newest entry */
    size_t n_psi;               /* the heading axis's states: 4 with the gyro bias (q_bias > 0), else 3 */
    vmm_real P[VMM_KINFILT_NC]; /* covariance of the newest filtered state, per axis as C */
    int ready;                  /* 1 when the ring holds lag + 1 samples: vmm_kinfilt_smoothed has one */
    int bias_set;               /* 1 once the bias state is started (it outlives restarts) */
    unsigned long n_meas;       /* samples taken */
    unsigned long n_gated;      /* components refused by the gate */
    unsigned long n_missing;    /* components x0, y0, psi missing (non-finite; a missing yaw rate is not
                                counted: most logs have no gyro) */
    unsigned long n_rate;       /* yaw-rate measurements used (not gated) */
    unsigned long n_restart;    /* restarts (time order, gap, no usable first sample) */
} vmm_kinfilt;

/* The defaults above into *opts. */
vmm_status vmm_kinfilt_default_opts(vmm_kinfilt_opts *opts);

/* Starts an empty estimator; opts NULL: the defaults. VMM_EINVAL for an option out of range. */
vmm_status vmm_kinfilt_init(vmm_kinfilt *kf, const vmm_kinfilt_opts *opts);

/* One measurement at time t [s]: z[VMM_KINFILT_NZ] = x0 [m], y0 [m], psi [rad], r [rad/s] (a
 * non-finite component is missing; z[3] NaN: no gyro), c the controls applied from t on (carried
 * to the lagged output). VMM_OK (also for
 * a restart, counted), VMM_EINVAL for NULL, VMM_ENOTPD/VMM_ENONFINITE when a covariance breaks
 * (the estimator is then unchanged). kf->ready tells whether a smoothed sample is available.
 * Inputs must not alias *kf. */
vmm_status vmm_kinfilt_step(vmm_kinfilt *kf, vmm_real t, const vmm_real *z, const vmm_controls *c);

/* The smoothed sample `lag` samples back: its time *t [s], state x[6] (x0, y0 [m], psi [rad,
 * continuous], u, v [m/s], r [rad/s]), accelerations a[3] (u_dot, v_dot [m/s^2], r_dot
 * [rad/s^2]; a may be NULL) and its controls *c (may be NULL). VMM_EINVAL for NULL t or x or
 * when kf->ready is 0. Outputs must not alias *kf. */
vmm_status vmm_kinfilt_smoothed(vmm_real *t, vmm_real *x, vmm_real *a, vmm_controls *c,
                                const vmm_kinfilt *kf);

/* The gyro bias of the newest filtered state: *b [rad/s] and its standard deviation *sd [rad/s]
 * (sd may be NULL). VMM_EINVAL for NULL b or kf, or without the bias state (q_bias 0) or before
 * the first sample. Outputs must not alias *kf. */
vmm_status vmm_kinfilt_gyro_bias(vmm_real *b, vmm_real *sd, const vmm_kinfilt *kf);

/* The measurement-driven adaptation: vmm_kinfilt_step(kf, t, z, c) (z[VMM_KINFILT_NZ]), then, when a smoothed sample
 * is ready, vmm_adapt_push(ad, its t, its x, its controls), whose status is returned
 * (ad->blk.formed tells whether a block closed); VMM_OK while the ring fills (ad->blk.formed = 0). The
 * adapted model thus lags the measurements by lag samples plus half a block. Use 5 s blocks
 * (vmm_adapt_opts.block 51 at 10 Hz); with a gyro also q_pos 3e-5 and lag 50 (the positions
 * smoothed more: the yaw-damping sum is then limited by u, v, not by the heading;
 * docs/adaptation.md). ad and kf must not alias each other or the inputs. */
vmm_status vmm_kinfilt_adapt_push(vmm_adapt *ad, vmm_kinfilt *kf, vmm_real t, const vmm_real *z,
                                  const vmm_controls *c);

#ifdef __cplusplus
}
#endif

#endif
