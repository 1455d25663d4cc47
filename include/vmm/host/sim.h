/*
 * vmm/host/sim.h -- time integration of x' = f(x, c(t)) with events, by SUNDIALS CVODE or by
 * fixed-step RK4, behind one interface. Host layer (allocates, no stdio).
 *
 * A problem is the dynamics f (any vmm_dynamics_fn, e.g. vmm_system_f with a vmm_system), a
 * control law c(t, x), the control breakpoints (times where c has a kink or a jump; the
 * integrator stops exactly there and restarts, since f's derivatives are discontinuous there),
 * and optional event functions g_i(t, x) whose roots are located exactly (CVODE root finding;
 * for RK4 a cubic-Hermite interpolant of the step, refined by the Illinois method, then the
 * step is redone up to the root). At an event the problem's on_event is called; it may change
 * the control law (a zigzag rudder reversal) and ask for a restart, or stop the integration.
 *
 * State x = [x0, y0, psi, u, v, r] (SI, rad). Times in seconds.
 *
 * Integrators:
 *   VMM_SIM_CVODE: CVODE with the dense direct linear solver and the analytic Jacobian of f
 *     (f's dfdx output, CVodeSetJacFn). Default linear multistep method: Adams-Moulton
 *     (CV_ADAMS). The manoeuvring equations are not stiff (time constants of seconds, no fast
 *     modes), so the high-order Adams method takes fewer, cheaper steps than BDF at tight
 *     tolerances (bench/bench_sim.c measures both); BDF (VMM_SIM_BDF) is available.
 *     The analytic Jacobian matters for the propeller model: a finite-difference Jacobian that
 *     straddles the beta_p = 0 wake jump is wrong (method.md sec. 5).
 *   VMM_SIM_RK4: classical RK4 at a fixed step h (vmm_sim_rk4_step below: the core's
 *     vmm_rk4_step holds the controls over the step, this one takes them per stage), the last
 *     step before a breakpoint/event/end shortened to land on it.
 * Output samples at t0 + k*dt_out (k = 0, 1, ...; CVODE's interpolant, for RK4 the cubic
 * Hermite interpolant of the step, exact at step points), plus the final time. With
 * dt_out <= 0 (and next_break set) the samples are t0, every breakpoint and the final time
 * (used to replay a run at its own sample times).
 */
#ifndef VMM_HOST_SIM_H
#define VMM_HOST_SIM_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/dynamics.h"
#include "vmm/host/err.h"

#define VMM_SIM_MAX_EVENTS 8

typedef enum vmm_sim_integrator { VMM_SIM_CVODE = 0, VMM_SIM_RK4 = 1 } vmm_sim_integrator;
typedef enum vmm_sim_lmm { VMM_SIM_ADAMS = 0, VMM_SIM_BDF = 1 } vmm_sim_lmm;

/* on_event return values */
enum {
    VMM_SIM_CONTINUE = 0, /* nothing changed: integrate on (CVODE keeps its history) */
    VMM_SIM_RESTART = 1,  /* the controls or f changed at this time: restart the integrator */
    VMM_SIM_STOP = 2      /* end the integration here (the final sample is output) */
};

typedef struct vmm_sim_problem {
    vmm_dynamics_fn f; /* the dynamics; must fill dfdx when asked (CVODE's Jacobian) */
    const void *fctx;  /* f's context (const vmm_system * for the ship models) */
    void *uctx;        /* context of the callbacks below */
    /* Controls at (t, x). Continuous in t between breakpoints. Returns 0, or -1 with err set. */
    int (*controls)(void *uctx, vmm_controls *c, double t, const double *x, vmm_err *err);
    /* The first control breakpoint strictly after t, or INFINITY. NULL: none. */
    double (*next_break)(void *uctx, double t);
    int nevents;                       /* number of event functions, 0..VMM_SIM_MAX_EVENTS */
    int direction[VMM_SIM_MAX_EVENTS]; /* 0: any crossing, +1: g increasing only, -1: decreasing */
    /* g[nevents] at (t, x). Returns 0, or -1 with err set. */
    int (*events)(void *uctx, double *g, double t, const double *x, vmm_err *err);
    /* Called at located events; found[i] is +1/-1 (direction) for the events at this time,
     * 0 for the others. Returns VMM_SIM_CONTINUE/RESTART/STOP, or -1 with err set. */
    int (*on_event)(void *uctx, const int *found, double t, const double *x, vmm_err *err);
    /* Output of a sample (t, x, the controls at t). Returns 0, or -1 with err set. */
    int (*output)(void *octx, double t, const double *x, const vmm_controls *c, vmm_err *err);
    void *octx;
    /* 0 (default): CVODE restarts (CVodeReInit) at every breakpoint. 1: it only stops there
     * (no step straddles a breakpoint) and keeps its history -- for dense breakpoints such as
     * a replayed run's samples, where a restart per sample would cost more than it gains. */
    int keep_history_at_breaks;
} vmm_sim_problem;

typedef struct vmm_sim_opts {
    vmm_sim_integrator integrator;
    vmm_sim_lmm lmm; /* CVODE only */
    double rtol;     /* CVODE relative tolerance (default 1e-8) */
    double atol;     /* CVODE absolute tolerance, all components (default 1e-10) */
    double h;        /* RK4 step [s] (default 0.01) */
    double dt_out;   /* output interval [s]; <= 0: output at the breakpoints */
    long max_steps;  /* CVODE steps between outputs (default 100000) */
    /* The budget of one run, against a hang on an unstable model (each ends the run with an
     * error naming the time reached; a value <= 0 takes the default): */
    long max_total_steps;    /* integrator steps in all (CVODE: CV_ONE_STEP calls; default 1e6) */
    double max_seconds;      /* wall clock [s] (default 60) */
    double max_speed_factor; /* divergence: |u| or |v| beyond this times the initial speed
                              * sqrt(u^2 + v^2), at least 1 m/s (default 100) */
    double max_r;            /* divergence: |r| beyond this [rad/s] (default 10) */
} vmm_sim_opts;

/* Counters of one run. */
typedef struct vmm_sim_stats {
    long steps;    /* integrator steps */
    long fevals;   /* f evaluations (RK4: 4 per step; CVODE: RHS calls) */
    long jevals;   /* Jacobian evaluations (CVODE) */
    long restarts; /* restarts at breakpoints and events */
    long events;   /* located events */
} vmm_sim_stats;

/* Defaults above (CVODE, Adams, rtol 1e-8, atol 1e-10, h 0.01, dt_out 0.01; budget 1e6 steps,
 * 60 s, 100 x the initial speed, 10 rad/s). */
void vmm_sim_opts_default(vmm_sim_opts *o);

/*
 * Integrates from (t0, x[6]) to t_end (> t0) or an event that returns VMM_SIM_STOP.
 * On return x[6] and *t_final hold the final state and time. stats may be NULL.
 * Returns 0, or -1 with err naming the cause (f failed at t = ..., e.g. speed below minimum;
 * CVODE error text; a callback's message; the step or wall-clock budget spent at t = ...; the
 * state diverged at t = ...: non-finite, |u| or |v| or |r| beyond the bounds of the options).
 */
int vmm_sim_run(const vmm_sim_problem *p, const vmm_sim_opts *o, double t0, double t_end, double *x,
                double *t_final, vmm_sim_stats *stats, vmm_err *err);

/* Controls of RK4 stage `stage` (0: k1 at t, 1 and 2: k2 and k3 at t + h/2, 3: k4 at t + h) at
 * (t, x[6]). Returns 0, or -1 with err set. */
typedef int (*vmm_sim_stage_controls_fn)(void *uctx, vmm_controls *c, int stage, double t, const double *x,
                                         vmm_err *err);

/*
 * The host's one RK4 step (the simulation's and the output-error refinement's): from (t, x[6])
 * over h [s] with the controls of each stage from `controls`, f evaluated in vmm_real, the
 * state and the stages in double: x_next[6] = x + h/6 (k1 + 2 k2 + 2 k3 + k4). k1[6] is the
 * derivative at (t, x): given when have_k1, else computed into it. x_next may alias x.
 * Returns 0, or -1: *st is the error of f (VMM_ENONFINITE for a non-finite derivative) or
 * VMM_OK with err set by `controls`.
 */
int vmm_sim_rk4_step(double *x_next, double *k1, int have_k1, vmm_dynamics_fn f, const void *fctx,
                     vmm_sim_stage_controls_fn controls, void *uctx, double t, const double *x, double h,
                     vmm_status *st, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
