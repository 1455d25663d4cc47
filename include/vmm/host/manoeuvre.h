/*
 * vmm/host/manoeuvre.h -- the standard manoeuvres of method.md sec. 11 simulated on a
 * vmm_system: turning circle, zigzag, and replay of a run file's controls; the metrics and
 * the IMO verdict (vmm/host/metrics.h).
 *
 * Conventions: delta > 0 turns to port (psi decreasing). Angles in the vmm_manoeuvre are
 * radians, rates rad/s, speeds m/s, thrust N, rev 1/s.
 *
 * Turning circle (VMM_MAN_TURNING): at t = 0 the ship runs steady and straight at U0 on
 * heading psi0 = 0 from the origin (v = r = 0); the rudder moves from 0 at the rudder rate
 * to `rudder` and is held. Events: heading change 90 deg and 180 deg (the metrics), 360 deg
 * (end of the default run).
 * Zigzag a/b (VMM_MAN_ZIGZAG): rudder to a (= `rudder`, signed) at the rudder rate; when the
 * heading has changed by b (= `trigger` > 0) from psi0 towards the side the rudder turns the
 * ship, the rudder is reversed (at the rudder rate) to -a, and so on. Events: the heading
 * triggers (rudder reversals) and the yaw-rate zeros after each reversal (the overshoot
 * peaks). The default run ends at the third reversal, i.e. after the second overshoot.
 * Replay (VMM_MAN_REPLAY): the controls (delta and thrust, or rev) of a run file, linearly
 * interpolated in time; every sample time is a breakpoint. Starts from the run's first row:
 * x0 y0 psi from it and u v r from its columns when present, else from finite differences of
 * the first samples' positions (speed U0 ignored). Output at the run's own sample times.
 *
 * Approach thrust: with thrust_mode VMM_APPROACH_SOLVE the thrust (system thrust_source
 * VMM_THRUST_GIVEN) or the rev (VMM_THRUST_FROM_REV) that makes u_dot = 0 in the straight run
 * at U0 (v = r = delta = 0) is solved (secant/bisection on the X equation, |u_dot| < 1e-12
 * m/s^2 or relative step 1e-12); it is held constant during the manoeuvre.
 * Only X is balanced: a model with Y_u, Y_thrust, ... terms may drift slightly on the approach.
 *
 * Rudder with a finite rate: delta(t) is piecewise linear and continuous; its kinks are
 * breakpoints where the integrator stops and restarts. With the propeller model
 * (thrust_source VMM_THRUST_FROM_REV) the sign change of beta_p is an event too: the wake
 * coefficient set jumps there, and the integrator restarts at it (method.md sec. 5).
 */
#ifndef VMM_HOST_MANOEUVRE_H
#define VMM_HOST_MANOEUVRE_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/host/err.h"
#include "vmm/host/run.h"
#include "vmm/host/sim.h"
#include "vmm/host/metrics.h"

typedef enum vmm_manoeuvre_kind {
    VMM_MAN_TURNING = 0,
    VMM_MAN_ZIGZAG = 1,
    VMM_MAN_REPLAY = 2
} vmm_manoeuvre_kind;

typedef enum vmm_approach_mode {
    VMM_APPROACH_SOLVE = 0,  /* solve thrust (or rev) for u_dot = 0 at speed */
    VMM_APPROACH_THRUST = 1, /* thrust [N] given (system thrust_source must be GIVEN) */
    VMM_APPROACH_REV = 2     /* rev [1/s] given (system thrust_source must be FROM_REV) */
} vmm_approach_mode;

typedef struct vmm_manoeuvre {
    vmm_manoeuvre_kind kind;
    double rudder;      /* commanded rudder [rad], signed (> 0 to port); turning and zigzag */
    double trigger;     /* zigzag heading trigger b [rad], > 0 */
    double reaction;    /* zigzag: the rudder starts back this long [s] after the heading
                             reaches the trigger (the steering's reaction time; >= 0, default 0) */
    double rudder_rate; /* [rad/s] > 0 */
    double speed;       /* approach speed U0 [m/s] > 0 (turning, zigzag) */
    vmm_approach_mode approach;
    double thrust;           /* [N], approach THRUST; on return of vmm_manoeuvre_run the thrust used */
    double rev;              /* [1/s], approach REV; on return the rev used (SOLVE with FROM_REV) */
    double duration;         /* [s]; <= 0: the default end (see above), capped at max_duration */
    double max_duration;     /* [s] cap of the default end; <= 0: 200 L / U0 */
    double dt_out;           /* output interval [s] (turning, zigzag); <= 0: 0.01 */
    const vmm_run *replay;   /* replay: the run whose controls are replayed (not owned) */
    const char *replay_name; /* its file name, for messages */
} vmm_manoeuvre;

/* Sets defaults: turning 35 deg, trigger 0, rudder rate and speed from the ship (rudder_rate
 * deg/s converted), approach SOLVE, duration default, dt_out 0.01. */
void vmm_manoeuvre_default(vmm_manoeuvre *m, const vmm_ship *ship);

/* Parses "turning:A", "zigzag:A/B" (degrees) or "replay:FILE" (reads FILE into *replay_run,
 * which the caller frees with vmm_run_free). Sets kind, rudder, trigger and (replay) replay /
 * replay_name; the rest of m is untouched. Errors name the spec:
 * "manoeuvre 'zigzag:20': expected zigzag:RUDDER/TRIGGER in degrees". */
int vmm_manoeuvre_parse(vmm_manoeuvre *m, vmm_run *replay_run, const char *spec, vmm_err *err);

/* Solves the approach: the thrust [N] or rev [1/s] (per sys->thrust_source) with u_dot = 0
 * at u = speed, v = r = delta = 0. Returns 0, or -1 (no equilibrium found, bad speed ...). */
int vmm_approach_solve(double *thrust_or_rev, const vmm_system *sys, double speed, vmm_err *err);

/*
 * Simulates a manoeuvre. out (may be NULL) receives the metrics located by the events
 * (turning: advance, transfer, tactical diameter; zigzag: overshoots; NaN where the run ended
 * before the event) and the IMO limits/verdict. track (may be NULL; an initialised run,
 * cleared here) receives the samples with columns
 *   time x0 y0 psi u v r delta thrust [rev]   (rev when sys->thrust_source is FROM_REV;
 *   thrust is then the propeller model's thrust).
 * opts NULL: CVODE defaults with rtol 1e-8. m->thrust / m->rev are updated with the values used.
 * Returns 0, or -1 with err (bad manoeuvre fields, approach not solvable, speed fell below
 * minimum, integrator failure ...).
 */
int vmm_manoeuvre_run(vmm_metrics *out, vmm_run *track, const vmm_system *sys, vmm_manoeuvre *m,
                      const vmm_sim_opts *opts, vmm_sim_stats *stats, vmm_err *err);

/*
 * vmm_manoeuvre_run that also requires the manoeuvre's metrics: turning to 180 deg, zigzag to
 * the second overshoot; -1 with err ("heading change reached only 120.3 deg in 60 s") if not.
 * Not for replay.
 */
int vmm_predict_manoeuvre(vmm_metrics *out, const vmm_system *sys, vmm_manoeuvre *m, const vmm_sim_opts *opts,
                          vmm_run *track, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
