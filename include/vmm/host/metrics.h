/*
 * vmm/host/metrics.h -- manoeuvre metrics (method.md sec. 11), the IMO criteria (MSC.137(76)),
 * and the position RMSE between two runs (sec. 10). SI units; overshoots in degrees.
 *
 * Turning circle: with p0 the position and psi0 the heading at rudder execute, e the unit
 * vector of the original course (cos psi0, sin psi0) and n = (-sin psi0, cos psi0):
 *   advance = (p90 - p0) . e,  transfer = |(p90 - p0) . n|,  tactical diameter = |(p180 - p0) . n|
 * where p90, p180 are the positions where the heading change |psi - psi0| first reaches 90 and
 * 180 degrees (exact crossings: from the simulator's root finding, or interpolated in a track).
 * Zigzag a/b: overshoot k = the peak heading change beyond b after the k-th rudder reversal,
 * measured on the side the ship was turning before the reversal.
 *
 * IMO limits. L/V is taken at full scale: (L/V)_full = (L/V)_model sqrt(lambda) [s].
 *   turning circle (any rudder angle; the criterion is for the maximum, 35 deg):
 *     advance <= 4.5 L, tactical diameter <= 5 L
 *   10/10 zigzag: first overshoot <= 10 deg if L/V < 10 s, <= 20 deg if L/V >= 30 s, else
 *     5 + (L/V)/2 deg; second overshoot <= 25 deg, <= 40 deg, else 17.5 + 0.75 L/V deg
 *   20/20 zigzag: first overshoot <= 25 deg (no second-overshoot criterion)
 *   other zigzags: no criterion (verdict VMM_IMO_NONE).
 */
#ifndef VMM_HOST_METRICS_H
#define VMM_HOST_METRICS_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include "vmm/host/err.h"
#include "vmm/host/run.h"

typedef enum vmm_imo_verdict { VMM_IMO_NONE = 0, VMM_IMO_PASS = 1, VMM_IMO_FAIL = 2 } vmm_imo_verdict;

typedef struct vmm_metrics {
    int is_zigzag;      /* 0 turning circle, 1 zigzag */
    double rudder_deg;  /* commanded rudder [deg], signed */
    double trigger_deg; /* zigzag trigger [deg] */
    /* turning circle [m]; times [s] of the 90 / 180 deg crossings; NaN if not reached */
    double advance, transfer, tactical_diameter, t90, t180;
    /* zigzag [deg], NaN if not reached */
    double first_overshoot, second_overshoot;
    /* IMO limits (NaN where no criterion applies) and the verdict */
    double L_over_V;                                      /* full scale [s] */
    double advance_limit, tactical_diameter_limit;        /* [m] */
    double first_overshoot_limit, second_overshoot_limit; /* [deg] */
    vmm_imo_verdict imo;
    /* the approach: speed [m/s], thrust [N] and rev [1/s] (NaN when not used) */
    double speed, thrust, rev;
} vmm_metrics;

/* All numbers NaN, imo NONE. */
void vmm_metrics_clear(vmm_metrics *m);

/* Turning metrics from exact points: p0[2] and psi0 at execute, p90[2], p180[2] (either may
 * hold NaN: that metric is NaN). */
void vmm_turning_metrics(vmm_metrics *m, const double *p0, double psi0, const double *p90,
                         const double *p180);

/*
 * Turning metrics from a sampled track (time, x0, y0, psi columns; psi continuous, not wrapped).
 * t_exec: the rudder-execute time (p0 and psi0 interpolated there). The crossings are located
 * by linear interpolation in psi between samples, positions interpolated likewise. Returns 0,
 * or -1 (missing column, t_exec outside the run, fewer than 2 samples).
 */
int vmm_turning_metrics_track(vmm_metrics *m, const vmm_run *track, double t_exec, vmm_err *err);

/*
 * Zigzag overshoots from a sampled track (time, psi columns). psi0 is the heading at t_exec;
 * rudder_deg (signed) and trigger_deg > 0 define the manoeuvre. The k-th reversal is the k-th
 * crossing of the trigger heading; the overshoot is the extreme of the heading change between
 * it and the next trigger crossing on the other side (or the track's end, if the heading has
 * turned back by then), refined by a parabola through the three samples around the extreme.
 */
int vmm_zigzag_metrics_track(vmm_metrics *m, const vmm_run *track, double t_exec, double rudder_deg,
                             double trigger_deg, vmm_err *err);

/* Fills the limits and verdict of m from its metrics: L [m], speed V [m/s] and scale lambda of
 * the model (lambda 1: full scale). */
void vmm_imo_assess(vmm_metrics *m, double L, double V, double lambda);

/* The 10/10 zigzag overshoot limits [deg] at a full-scale L/V [s]. */
double vmm_imo_first_overshoot_10(double L_over_V);
double vmm_imo_second_overshoot_10(double L_over_V);

/*
 * Position RMSE (sec. 10): sqrt(sum d_n^2 / N), d_n the distance between the positions of
 * `meas` and `sim` at each sample time of `meas` (sim linearly interpolated in time; samples
 * of meas outside sim's time span or with a NaN position are skipped; N counts the rest).
 * Both need time, x0, y0. -1 with err when no sample is usable.
 */
int vmm_run_rmse(double *rmse, const vmm_run *meas, const vmm_run *sim, vmm_err *err);

/* Prints the metrics as `name value` lines (interfaces.md), ending with `imo pass|fail|none`.
 * A metric the manoeuvre did not reach (NaN: the run ended before the heading crossing or the
 * rudder reversal) prints as `name not_reached` (e.g. `tactical_diameter not_reached`), never as
 * a bare nan, and the verdict as `imo not_reached` unless a reached metric already exceeds its
 * limit (then `imo fail`); vmm_metrics_fprint_unreached says why on stderr. */
#include <stdio.h>
void vmm_metrics_fprint(FILE *f, const vmm_metrics *m);

/* For each metric of m that was not reached (turning: advance, transfer, tactical diameter;
 * zigzag: first and second overshoot) one line on f (stderr for the commands):
 *   "WHO: NAME not reached: REASON (DETAIL)HINT"
 * REASON names the missing heading change or rudder reversal; detail (NULL or "": left out) e.g.
 * vmm_manoeuvre_run's message on the incomplete manoeuvre; hint (NULL or "": none) is appended
 * as given, e.g. "; increase --duration". Returns the number of lines (0: every metric reached). */
int vmm_metrics_fprint_unreached(FILE *f, const char *who, const vmm_metrics *m, const char *detail,
                                 const char *hint);

#ifdef __cplusplus
}
#endif

#endif
