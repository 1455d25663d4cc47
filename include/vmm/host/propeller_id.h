/*
 * vmm/host/propeller_id.h -- identification of the propeller model of method.md sec. 5:
 * the open-water K_T polynomial and the wake-fraction polynomial C1..C4 (two sets, by the
 * sign of beta_p), from the measured thrust of smoothed runs. Host layer (allocates).
 *
 * K_T fit: ordinary least squares (vmm/lsq.h) of K_T on [1, J, J^2] over all points of the
 * open-water curve: kt0 + kt1 J + kt2 J^2.
 *
 * Wake fit, per sample (smoothed u, v [m/s], r [rad/s], the run's delta [rad], rev n [1/s] and
 * measured total thrust T [N]):
 *   T_p = T / n_prop, K_T,meas = T_p / (rho n^2 D^4),
 *   J = the physical root of kt2 J^2 + kt1 J + kt0 = K_T,meas: the root on the branch where K_T
 *       falls with J (dK_T/dJ < 0, the open-water side of the curve's vertex), required > 0,
 *   w_p = 1 - J n D / u,
 *   beta_p = -atan2(v, u) - x_p r / V (vmm_propeller_beta_p),
 * and w_p - w_p0 is regressed without intercept on [delta, delta^2, beta_p^2, u], separately
 * for beta_p > 0 (set "pos") and beta_p <= 0 (set "neg"). C4 is dimensional [s/m].
 * A sample is skipped (and counted by reason) when a value is not finite, rev <= 0, the
 * thrust <= 0, u < VMM_WAKE_MIN_U, or K_T,meas has no positive root on the falling branch
 * (K_T,meas > kt0 or beyond the vertex).
 */
#ifndef VMM_HOST_PROPELLER_ID_H
#define VMM_HOST_PROPELLER_ID_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include <stdio.h>
#include "vmm/ship.h"
#include "vmm/lsq.h"
#include "vmm/host/err.h"
#include "vmm/host/run.h"
#include "vmm/host/filter.h"

/* Samples slower than this surge speed [m/s] are not used in the wake fit (w_p = 1 - J n D / u
 * divides by u). */
#define VMM_WAKE_MIN_U 0.1

/* An open-water curve: n points J[i] [-], KT[i] [-] (malloc'd). */
typedef struct vmm_open_water {
    size_t n;
    double *J, *KT;
} vmm_open_water;

void vmm_open_water_init(vmm_open_water *ow);
void vmm_open_water_free(vmm_open_water *ow);
/* Reads a CSV open-water curve (a header row naming the columns, then one point per row, as
 * the data's open_water_characteristics.csv "J,Kt,10Kq,Eta"): the column "J" and the thrust
 * coefficient column "Kt" (also accepted: "KT", "K_T", "kt"). Other columns are ignored.
 * Errors name the file, line and column (missing column, non-number, non-finite value, fewer
 * than 3 points). */
int vmm_open_water_read(vmm_open_water *ow, const char *path, vmm_err *err);
/* vmm_open_water_read of text[0..len) held in memory (the fuzz target); path names it in
 * messages. On error *ow is empty (nothing to free). */
int vmm_open_water_parse(vmm_open_water *ow, const char *text, size_t len, const char *path, vmm_err *err);

/* The K_T fit: kt[3] = {kt0, kt1, kt2}, se[3] their standard errors (may be NULL), rms (may be
 * NULL) the root-mean-square residual of K_T. -1 with err for fewer than 3 points, non-finite
 * values or a singular fit (all J equal). */
int vmm_kt_fit(double *kt, double *se, double *rms, const double *J, const double *KT, size_t n,
               vmm_err *err);

/* The physical root J > 0 of kt2 J^2 + kt1 J + kt0 = KT (see above). Returns 0, or -1 when
 * there is none (then *J is NaN). kt2 == 0 is the linear case (kt1 < 0 required). */
int vmm_kt_invert(double *J, const double *kt, double KT);

/* Why a sample was skipped. */
enum {
    VMM_WAKE_USED = 0,
    VMM_WAKE_SKIP_NONFINITE = 1,
    VMM_WAKE_SKIP_REV = 2,   /* rev <= 0 or thrust <= 0 */
    VMM_WAKE_SKIP_SPEED = 3, /* u < VMM_WAKE_MIN_U */
    VMM_WAKE_SKIP_ROOT = 4,  /* no physical J for the measured K_T */
    VMM_WAKE_NREASON = 5
};

/* The measured wake of one sample: *w_p [-] and *beta_p [rad] from u, v [m/s], r [rad/s],
 * rev [1/s], total thrust [N] with the ship's kt (ship->kt), D, rho, n_prop, x_p (the wake
 * coefficients of the ship are not used). Returns VMM_WAKE_USED (0) or a skip reason; then
 * *w_p and *beta_p are NaN. */
int vmm_wake_measured(double *w_p, double *beta_p, const vmm_ship *ship, double u, double v, double r,
                      double rev, double thrust);

/* The accumulating wake regression: set 0 is beta_p > 0, set 1 beta_p <= 0. */
typedef struct vmm_wake_fit {
    vmm_lsq acc[2];
    size_t nskip[VMM_WAKE_NREASON]; /* [0]: samples used; others by reason */
} vmm_wake_fit;

typedef struct vmm_wake_result {
    double c_pos[4], se_pos[4]; /* C1..C4 and se for beta_p > 0 */
    double c_neg[4], se_neg[4]; /* for beta_p <= 0 */
    size_t n_pos, n_neg;        /* samples in each regression */
    double rms_pos, rms_neg;    /* rms residual of w_p */
    double r2_pos, r2_neg;      /* uncentred R^2 of w_p - w_p0 */
    size_t nskip[VMM_WAKE_NREASON];
} vmm_wake_result;

int vmm_wake_fit_init(vmm_wake_fit *wf);
/* Adds one sample (see vmm_wake_measured); ship->w_p0 is subtracted. Returns the reason code
 * (0 used); a skipped sample is counted, not an error. */
int vmm_wake_fit_add(vmm_wake_fit *wf, const vmm_ship *ship, double u, double v, double r, double delta,
                     double rev, double thrust);
/* Adds every row of a run with columns u v r delta rev thrust (a smoothed run of `vmm filter`,
 * or any run carrying velocity estimates). -1 with err naming the file and the missing column.
 * *nused (may be NULL) receives the rows used. */
int vmm_wake_fit_add_run(vmm_wake_fit *wf, const vmm_ship *ship, const vmm_run *run, const char *name,
                         size_t *nused, vmm_err *err);
/* Reads a run file and adds it. A run with a u_dot column is a smoothed run (vmm filter): its
 * u v r are used. Any other run is smoothed first by vmm_propeller_smooth_run(), unless as_is,
 * which uses the run's u v r columns as they are. *nused (may be NULL): rows used. */
int vmm_wake_fit_add_file(vmm_wake_fit *wf, const vmm_ship *ship, const char *path, int as_is, size_t *nused,
                          vmm_err *err);
/* Smooths a raw run (time x0 y0 psi delta, rev, thrust) for the wake fit: EKF + RTS
 * (vmm/host/filter.h) with the semi-empirical LVMM of the ship (vmm_brix, published X_udot
 * sign; no thrust term, so no propeller model is needed) and the KVLCC2 first-pass
 * covariances of method.md sec. 7 (q 0.03 0.03 0.19, e_pos 0.1 m, e_psi 1 deg, h 0.05 s).
 * out (initialised here) receives the filter's output run (time x0 y0 psi u v r u_dot v_dot
 * r_dot, covariances, delta thrust rev). -1 with err naming the run. */
int vmm_propeller_smooth_run(vmm_run *out, const vmm_ship *ship, const vmm_run *raw, const char *name,
                             vmm_err *err);
/* The KVLCC2 covariances of method.md sec. 7 (later = 0: first pass q 0.03 0.03 0.19; 1: later
 * passes 0.003 0.003 0.0019; e_pos 0.1 m, e_psi 1 deg, h 0.05 s) on the filter defaults. */
void vmm_kvlcc2_filter_settings(vmm_filter_settings *s, int later);
/* Solves both sets. -1 with err when a set has too few samples or is singular. */
int vmm_wake_fit_solve(vmm_wake_result *res, const vmm_wake_fit *wf, vmm_err *err);

/* Stores kt[3] and the two wake sets into the ship and sets has_propeller. */
void vmm_ship_set_propeller(vmm_ship *ship, const double *kt, const vmm_wake_result *wake);

/* The published KVLCC2 values of method.md sec. 5 (for tables and tests). */
extern const double vmm_kvlcc2_kt_published[3];
extern const double vmm_kvlcc2_wake_pos_published[4];
extern const double vmm_kvlcc2_wake_neg_published[4];

/* Prints the identified K_T and wake coefficients with se, next to the published KVLCC2 values
 * when published != 0. kt_se may be NULL. */
void vmm_propeller_fprint(FILE *f, const double *kt, const double *kt_se, const vmm_wake_result *wake,
                          int published);

#ifdef __cplusplus
}
#endif

#endif
