/* Integration of x' = f(x, c(t, x)) with breakpoints and events: CVODE and fixed-step RK4. */
#include "vmm/host/sim.h"
#include "vmm/host/clock.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sundials/sundials_context.h>

#define NX VMM_NX

void vmm_sim_opts_default(vmm_sim_opts *o)
{
    o->integrator = VMM_SIM_CVODE;
    o->lmm = VMM_SIM_ADAMS;
    o->rtol = 1e-8;
    o->atol = 1e-10;
    o->h = 0.01;
    o->dt_out = 0.01;
    o->max_steps = 100000;
    o->max_total_steps = 1000000;
    o->max_seconds = 60;
    o->max_speed_factor = 100;
    o->max_r = 10;
}

/* The budget of one run: steps, wall clock and the divergence bounds on the state. */
typedef struct budget {
    long max_steps;
    double t_wall_end, max_seconds, speed_ref, max_speed, max_r, t_end;
} budget;

static void budget_init(budget *b, const vmm_sim_opts *o, double t_end, const double *x)
{
    double v0 = sqrt(x[VMM_U] * x[VMM_U] + x[VMM_V] * x[VMM_V]);
    b->max_steps = o->max_total_steps > 0 ? o->max_total_steps : 1000000;
    b->max_seconds = o->max_seconds > 0 ? o->max_seconds : 60;
    b->t_wall_end = vmm_wall_seconds() + b->max_seconds;
    b->speed_ref = v0 > 1 ? v0 : 1;
    b->max_speed = (o->max_speed_factor > 0 ? o->max_speed_factor : 100) * b->speed_ref;
    b->max_r = o->max_r > 0 ? o->max_r : 10;
    b->t_end = t_end;
}

/* After a step to (t, x), steps taken so far: 0 while within the budget, else -1 with err
 * naming the bound and the time reached. */
static int budget_check(const budget *b, long steps, double t, const double *x, vmm_err *err)
{
    int i;
    for (i = 0; i < NX; i++)
        if (!isfinite(x[i]))
            return vmm_err_set(err,
                               "simulation: the state diverged at t = %.6g s of %.6g s: component %d is "
                               "not finite",
                               t, b->t_end, i);
    if (fabs(x[VMM_U]) > b->max_speed || fabs(x[VMM_V]) > b->max_speed)
        return vmm_err_set(err,
                           "simulation: the state diverged at t = %.6g s of %.6g s: u = %.6g m/s, "
                           "v = %.6g m/s beyond %g m/s (%g x the initial speed %.6g m/s, taken as at least "
                           "1 m/s)",
                           t, b->t_end, x[VMM_U], x[VMM_V], b->max_speed, b->max_speed / b->speed_ref,
                           b->speed_ref);
    if (fabs(x[VMM_R]) > b->max_r)
        return vmm_err_set(err,
                           "simulation: the state diverged at t = %.6g s of %.6g s: r = %.6g rad/s "
                           "beyond %g rad/s",
                           t, b->t_end, x[VMM_R], b->max_r);
    if (steps > b->max_steps)
        return vmm_err_set(err,
                           "simulation: step budget of %ld steps spent at t = %.6g s of %.6g s "
                           "(the model is probably unstable or stiff there)",
                           b->max_steps, t, b->t_end);
    if ((steps & 63) == 0 && vmm_wall_seconds() > b->t_wall_end)
        return vmm_err_set(err,
                           "simulation: wall-clock budget of %g s spent at t = %.6g s of %.6g s "
                           "after %ld steps",
                           b->max_seconds, t, b->t_end, steps);
    return 0;
}

/* Evaluates f at (x, c): xdot[6], optionally J[36]; -1 with *st on an error of f or a
 * non-finite derivative. */
static int eval_fc(vmm_dynamics_fn f, const void *fctx, double *xdot, double *J, const double *x,
                   const vmm_controls *c, vmm_status *st)
{
    vmm_real xr[NX], fr[NX], Jr[NX * NX];
    int i;
    for (i = 0; i < NX; i++) xr[i] = (vmm_real)x[i];
    *st = f(fctx, fr, J ? Jr : NULL, xr, c);
    if (*st != VMM_OK) return -1;
    for (i = 0; i < NX; i++) {
        if (!isfinite((double)fr[i])) {
            *st = VMM_ENONFINITE;
            return -1;
        }
        xdot[i] = (double)fr[i];
    }
    if (J)
        for (i = 0; i < NX * NX; i++) J[i] = (double)Jr[i];
    return 0;
}

/* Evaluates controls and f at (t, x): xdot[6], optionally J[36]. */
static int eval_f(const vmm_sim_problem *p, double *xdot, double *J, double t, const double *x,
                  vmm_controls *c_out, vmm_status *st, vmm_err *err)
{
    vmm_controls c;
    if (p->controls(p->uctx, &c, t, x, err) != 0) return -1;
    if (eval_fc(p->f, p->fctx, xdot, J, x, &c, st) != 0) return -1;
    if (c_out) *c_out = c;
    return 0;
}

int vmm_sim_rk4_step(double *x_next, double *k1, int have_k1, vmm_dynamics_fn f, const void *fctx,
                     vmm_sim_stage_controls_fn controls, void *uctx, double t, const double *x, double h,
                     vmm_status *st, vmm_err *err)
{
    double k2[NX], k3[NX], k4[NX], xs[NX];
    vmm_controls c;
    int i;
    *st = VMM_OK;
    if (!have_k1)
        if (controls(uctx, &c, 0, t, x, err) != 0 || eval_fc(f, fctx, k1, NULL, x, &c, st) != 0) return -1;
    for (i = 0; i < NX; i++) xs[i] = x[i] + 0.5 * h * k1[i];
    if (controls(uctx, &c, 1, t + 0.5 * h, xs, err) != 0 || eval_fc(f, fctx, k2, NULL, xs, &c, st) != 0)
        return -1;
    for (i = 0; i < NX; i++) xs[i] = x[i] + 0.5 * h * k2[i];
    if (controls(uctx, &c, 2, t + 0.5 * h, xs, err) != 0 || eval_fc(f, fctx, k3, NULL, xs, &c, st) != 0)
        return -1;
    for (i = 0; i < NX; i++) xs[i] = x[i] + h * k3[i];
    if (controls(uctx, &c, 3, t + h, xs, err) != 0 || eval_fc(f, fctx, k4, NULL, xs, &c, st) != 0) return -1;
    for (i = 0; i < NX; i++) x_next[i] = x[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    return 0;
}

static int f_error(vmm_err *err, vmm_status st, double t, const double *x)
{
    if (st == VMM_ESPEED)
        return vmm_err_set(err,
                           "simulation: total speed fell below the minimum %g m/s at t = %.6g s "
                           "(u = %.6g m/s, v = %.6g m/s)",
                           (double)VMM_MIN_SPEED, t, x[VMM_U], x[VMM_V]);
    return vmm_err_set(err,
                       "simulation: the model failed at t = %.6g s: %s "
                       "(u = %.6g m/s, v = %.6g m/s, r = %.6g rad/s)",
                       t, vmm_status_str(st), x[VMM_U], x[VMM_V], x[VMM_R]);
}

static int emit(const vmm_sim_problem *p, double t, const double *x, vmm_err *err)
{
    vmm_controls c;
    if (!p->output) return 0;
    if (p->controls(p->uctx, &c, t, x, err) != 0) return -1;
    return p->output(p->octx, t, x, &c, err);
}

static double next_break(const vmm_sim_problem *p, double t)
{
    return p->next_break ? p->next_break(p->uctx, t) : INFINITY;
}

static int check_args(const vmm_sim_problem *p, const vmm_sim_opts *o, double t0, double t_end,
                      const double *x, vmm_err *err)
{
    int i;
    if (!p || !o || !p->f || !p->controls || !x)
        return vmm_err_set(err, "simulation: missing problem, options or state");
    if (!(t_end > t0) || !isfinite(t0) || !isfinite(t_end))
        return vmm_err_set(err, "simulation: end time %g must be finite and after the start %g", t_end, t0);
    if (isnan(o->dt_out) || isinf(o->dt_out))
        return vmm_err_set(err, "simulation: output interval %g must be finite", o->dt_out);
    if (!(o->dt_out > 0) && !p->next_break)
        return vmm_err_set(err, "simulation: output interval %g must be > 0", o->dt_out);
    if (p->nevents < 0 || p->nevents > VMM_SIM_MAX_EVENTS)
        return vmm_err_set(err, "simulation: %d events (max %d)", p->nevents, VMM_SIM_MAX_EVENTS);
    if (p->nevents > 0 && (!p->events || !p->on_event))
        return vmm_err_set(err, "simulation: events without callbacks");
    for (i = 0; i < NX; i++)
        if (!isfinite(x[i]))
            return vmm_err_set(err, "simulation: initial state component %d is not finite", i);
    if (o->integrator == VMM_SIM_RK4 && !(o->h > 0 && isfinite(o->h)))
        return vmm_err_set(err, "simulation: RK4 step %g must be > 0", o->h);
    if (o->integrator == VMM_SIM_CVODE && !(o->rtol > 0 && o->atol > 0))
        return vmm_err_set(err, "simulation: CVODE tolerances must be > 0");
    return 0;
}

/* ================================ RK4 ================================ */

/* cubic Hermite on a step: x(s), s in [0, 1] */
static void hermite(double *xs, double s, double h, const double *x0, const double *f0, const double *x1,
                    const double *f1)
{
    double s2 = s * s, s3 = s2 * s;
    double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    int i;
    for (i = 0; i < NX; i++) xs[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
}

/* the problem's controls c(t, x) at every stage */
static int problem_controls(void *u, vmm_controls *c, int stage, double t, const double *x, vmm_err *err)
{
    const vmm_sim_problem *p = u;
    (void)stage;
    return p->controls(p->uctx, c, t, x, err);
}

static int rk4_step(const vmm_sim_problem *p, double *xn, double *k1_io, int have_k1, double t,
                    const double *x, double h, vmm_status *st, vmm_err *err, vmm_sim_stats *s)
{
    if (vmm_sim_rk4_step(xn, k1_io, have_k1, p->f, p->fctx, problem_controls, (void *)p, t, x, h, st, err) !=
        0)
        return -1;
    s->fevals += have_k1 ? 3 : 4;
    s->steps++;
    return 0;
}

static int crossed(double ga, double gb, int dir)
{
    if (ga < 0 && gb >= 0 && dir >= 0) return 1;
    if (ga > 0 && gb <= 0 && dir <= 0) return -1;
    return 0;
}

static int run_rk4(const vmm_sim_problem *p, const vmm_sim_opts *o, double t0, double t_end, double *x,
                   double *t_final, vmm_sim_stats *s, vmm_err *err)
{
    double t = t0, k1[NX], xn[NX], fn[NX], xs[NX];
    double g0[VMM_SIM_MAX_EVENTS], g1[VMM_SIM_MAX_EVENTS], gs[VMM_SIM_MAX_EVENTS];
    double last_out;
    long kout = 1;
    int have_k1 = 0, ne = p->nevents, i, done = 0, grid = o->dt_out > 0;
    vmm_status st = VMM_OK;
    budget bud;

    budget_init(&bud, o, t_end, x);
    if (emit(p, t, x, err) != 0) return -1;
    last_out = t;
    if (ne > 0 && p->events(p->uctx, g0, t, x, err) != 0) return -1;

    while (!done && t < t_end) {
        double tb = next_break(p, t), hs, t1, tstar;
        int found[VMM_SIM_MAX_EVENTS], any = 0, have_fn = 0;
        if (tb > t_end) tb = t_end;
        hs = o->h;
        if (tb - t <= hs * (1 + 1e-9)) hs = tb - t;
        if (!(hs > 0)) { /* breakpoint at t itself (shouldn't happen): step on */
            hs = o->h < t_end - t ? o->h : t_end - t;
        }
        if (rk4_step(p, xn, k1, have_k1, t, x, hs, &st, err, s) != 0)
            return st != VMM_OK ? f_error(err, st, t, x) : -1;
        t1 = (hs == tb - t) ? tb : t + hs;
        if (budget_check(&bud, s->steps, t1, xn, err) != 0) return -1;
        tstar = t1;
        memset(found, 0, sizeof found);
        if (ne > 0) {
            double sbest = 2.0, sroot[VMM_SIM_MAX_EVENTS];
            int dir[VMM_SIM_MAX_EVENTS];
            if (p->events(p->uctx, g1, t1, xn, err) != 0) return -1;
            for (i = 0; i < ne; i++) {
                dir[i] = crossed(g0[i], g1[i], p->direction[i]);
                sroot[i] = 2.0;
                if (dir[i]) {
                    /* Illinois on the Hermite interpolant */
                    double a = 0, b = 1, ga = g0[i], gb = g1[i], sm = 1, gm;
                    int side = 0, it;
                    if (!have_fn) {
                        if (eval_f(p, fn, NULL, t1, xn, NULL, &st, err) != 0)
                            return st != VMM_OK ? f_error(err, st, t1, xn) : -1;
                        s->fevals++;
                        have_fn = 1;
                    }
                    for (it = 0; it < 100 && b - a > 1e-14; it++) {
                        sm = (a * gb - b * ga) / (gb - ga);
                        if (!(sm > a && sm < b)) sm = 0.5 * (a + b);
                        hermite(xs, sm, hs, x, k1, xn, fn);
                        if (p->events(p->uctx, gs, t + sm * hs, xs, err) != 0) return -1;
                        gm = gs[i];
                        if (gm == 0) {
                            a = b = sm;
                            break;
                        }
                        if ((gm < 0) == (ga < 0)) {
                            a = sm;
                            ga = gm;
                            if (side == -1) gb *= 0.5;
                            side = -1;
                        } else {
                            b = sm;
                            gb = gm;
                            if (side == 1) ga *= 0.5;
                            side = 1;
                        }
                    }
                    sroot[i] = b; /* the first point on the far side */
                    if (sroot[i] < sbest) sbest = sroot[i];
                    any = 1;
                }
            }
            if (any) {
                for (i = 0; i < ne; i++)
                    if (dir[i] && sroot[i] <= sbest + 1e-10) found[i] = dir[i];
                tstar = t + sbest * hs;
                if (tstar > t1) tstar = t1;
            }
        }
        /* outputs inside (t, tstar] */
        for (;;) {
            double to = grid ? t0 + (double)kout * o->dt_out : (t1 == tb && !any ? tb : INFINITY);
            if (to > tstar + 1e-9 * o->h) break;
            if (!grid && to <= last_out) break;
            if (fabs(to - t1) <= 1e-9 * o->h && !any) {
                memcpy(xs, xn, sizeof xs);
            } else {
                if (!have_fn) {
                    if (eval_f(p, fn, NULL, t1, xn, NULL, &st, err) != 0)
                        return st != VMM_OK ? f_error(err, st, t1, xn) : -1;
                    s->fevals++;
                    have_fn = 1;
                }
                hermite(xs, (to - t) / hs, hs, x, k1, xn, fn);
            }
            if (to > t_end) to = t_end;
            if (emit(p, to, xs, err) != 0) return -1;
            last_out = to;
            kout++;
        }
        if (any) {
            int rc;
            double hstar = tstar - t;
            if (hstar > 0 && tstar < t1) {
                if (rk4_step(p, xs, k1, 1, t, x, hstar, &st, err, s) != 0)
                    return st != VMM_OK ? f_error(err, st, t, x) : -1;
                memcpy(x, xs, sizeof xs);
            } else {
                memcpy(x, xn, sizeof xn);
            }
            t = tstar;
            s->events++;
            rc = p->on_event(p->uctx, found, t, x, err);
            if (rc < 0) return -1;
            if (p->events(p->uctx, g0, t, x, err) != 0) return -1;
            for (i = 0; i < ne; i++)
                if (found[i] && (g0[i] * found[i] <= 0 || fabs(g0[i]) < 1e-12)) g0[i] = 0;
            have_k1 = 0;
            if (rc == VMM_SIM_RESTART) s->restarts++;
            if (rc == VMM_SIM_STOP) done = 1;
        } else {
            memcpy(x, xn, sizeof xn);
            t = t1;
            if (ne > 0) memcpy(g0, g1, sizeof g0);
            if (have_fn) {
                memcpy(k1, fn, sizeof k1);
                have_k1 = 1;
            } else have_k1 = 0;
            if (t == tb && tb < t_end) {
                s->restarts++;
                have_k1 = 0;
            }
        }
    }
    if (t > last_out + 1e-9 * o->h)
        if (emit(p, t, x, err) != 0) return -1;
    *t_final = t;
    return 0;
}

/* ================================ CVODE ================================ */

typedef struct cv_ud {
    const vmm_sim_problem *p;
    vmm_err *err;
    vmm_err cberr;
    int cbfail;    /* a callback (controls/events) failed: message in cberr */
    vmm_status st; /* last f failure */
    double tfail, xfail[NX];
    long nf, nj;
    char cvmsg[512];
} cv_ud;

static int cv_rhs(realtype t, N_Vector y, N_Vector ydot, void *ud_)
{
    cv_ud *ud = ud_;
    double *yv = N_VGetArrayPointer(y), *fv = N_VGetArrayPointer(ydot);
    vmm_status st = VMM_OK;
    ud->nf++;
    if (eval_f(ud->p, fv, NULL, t, yv, NULL, &st, &ud->cberr) != 0) {
        if (st == VMM_OK) {
            ud->cbfail = 1;
            return -1;
        }
        ud->st = st;
        ud->tfail = t;
        memcpy(ud->xfail, yv, sizeof ud->xfail);
        return st == VMM_ENONFINITE ? 1 : -1; /* non-finite: let CVODE retry a smaller step */
    }
    ud->st = VMM_OK;
    return 0;
}

static int cv_jac(realtype t, N_Vector y, N_Vector fy, SUNMatrix Jm, void *ud_, N_Vector t1, N_Vector t2,
                  N_Vector t3)
{
    cv_ud *ud = ud_;
    double *yv = N_VGetArrayPointer(y), f[NX], J[NX * NX];
    vmm_status st = VMM_OK;
    int i, j;
    (void)fy;
    (void)t1;
    (void)t2;
    (void)t3;
    ud->nj++;
    if (eval_f(ud->p, f, J, t, yv, NULL, &st, &ud->cberr) != 0) {
        if (st == VMM_OK) {
            ud->cbfail = 1;
            return -1;
        }
        ud->st = st;
        ud->tfail = t;
        memcpy(ud->xfail, yv, sizeof ud->xfail);
        return st == VMM_ENONFINITE ? 1 : -1;
    }
    for (i = 0; i < NX; i++)
        for (j = 0; j < NX; j++) SM_ELEMENT_D(Jm, i, j) = J[i * NX + j];
    return 0;
}

static int cv_root(realtype t, N_Vector y, realtype *g, void *ud_)
{
    cv_ud *ud = ud_;
    if (ud->p->events(ud->p->uctx, g, t, N_VGetArrayPointer(y), &ud->cberr) != 0) {
        ud->cbfail = 1;
        return -1;
    }
    return 0;
}

static void cv_errh(int code, const char *module, const char *function, char *msg, void *ud_)
{
    cv_ud *ud = ud_;
    if (code >= 0) return; /* warnings are not errors */
    snprintf(ud->cvmsg, sizeof ud->cvmsg, "%s %s: %s", module, function, msg);
}

static int cv_fail(cv_ud *ud, int flag, double t)
{
    if (ud->cbfail) {
        if (ud->err) memcpy(ud->err->msg, ud->cberr.msg, sizeof ud->cberr.msg);
        return -1;
    }
    if (ud->st != VMM_OK) return f_error(ud->err, ud->st, ud->tfail, ud->xfail);
    return vmm_err_set(ud->err, "simulation: CVODE failed at t = %.6g s (flag %d): %s", t, flag,
                       ud->cvmsg[0] ? ud->cvmsg : "no message");
}

static int run_cvode(const vmm_sim_problem *p, const vmm_sim_opts *o, double t0, double t_end, double *x,
                     double *t_final, vmm_sim_stats *s, vmm_err *err)
{
    SUNContext ctx = NULL;
    N_Vector y = NULL, yo = NULL;
    SUNMatrix A = NULL;
    SUNLinearSolver LS = NULL;
    void *mem = NULL;
    cv_ud ud;
    double t = t0, last_out = t0;
    long kout = 1, nst = 0, nfe = 0, ncalls = 0;
    int grid = o->dt_out > 0;
    budget bud;
    int rc = -1, flag, ne = p->nevents, dirs[VMM_SIM_MAX_EVENTS], found[VMM_SIM_MAX_EVENTS], i;

    budget_init(&bud, o, t_end, x);
    memset(&ud, 0, sizeof ud);
    ud.p = p;
    ud.err = err;
    if (SUNContext_Create(NULL, &ctx) != 0) return vmm_err_set(err, "simulation: SUNContext_Create failed");
    y = N_VNew_Serial(NX, ctx);
    yo = N_VNew_Serial(NX, ctx);
    A = SUNDenseMatrix(NX, NX, ctx);
    if (!y || !yo || !A) {
        vmm_err_set(err, "simulation: out of memory");
        goto done;
    }
    LS = SUNLinSol_Dense(y, A, ctx);
    mem = CVodeCreate(o->lmm == VMM_SIM_BDF ? CV_BDF : CV_ADAMS, ctx);
    if (!LS || !mem) {
        vmm_err_set(err, "simulation: CVODE setup failed");
        goto done;
    }
    memcpy(N_VGetArrayPointer(y), x, NX * sizeof(double));
    CVodeSetErrHandlerFn(mem, cv_errh, &ud);
    if (CVodeInit(mem, cv_rhs, t0, y) != CV_SUCCESS ||
        CVodeSStolerances(mem, o->rtol, o->atol) != CV_SUCCESS || CVodeSetUserData(mem, &ud) != CV_SUCCESS ||
        CVodeSetLinearSolver(mem, LS, A) != CV_SUCCESS || CVodeSetJacFn(mem, cv_jac) != CV_SUCCESS ||
        CVodeSetMaxNumSteps(mem, o->max_steps > 0 ? o->max_steps : 100000) != CV_SUCCESS ||
        CVodeSetMaxHnilWarns(mem, -1) != CV_SUCCESS) {
        cv_fail(&ud, -1, t0);
        goto done;
    }
    if (ne > 0) {
        for (i = 0; i < ne; i++) dirs[i] = p->direction[i];
        if (CVodeRootInit(mem, ne, cv_root) != CV_SUCCESS || CVodeSetRootDirection(mem, dirs) != CV_SUCCESS) {
            cv_fail(&ud, -1, t0);
            goto done;
        }
    }
    if (emit(p, t, x, err) != 0) goto done;

    /* One internal step per call (CV_ONE_STEP): the grid samples inside each step come from
       CVODE's interpolant (CVodeGetDky), so dense output costs no extra CVode calls. */
    while (t < t_end) {
        double tb = next_break(p, t), tret = t;
        if (tb > t_end) tb = t_end;
        if (tb > t && CVodeSetStopTime(mem, tb) != CV_SUCCESS) {
            cv_fail(&ud, -1, t);
            goto done;
        }
        flag = CVode(mem, tb, y, &tret, CV_ONE_STEP);
        if (flag < 0) {
            cv_fail(&ud, flag, tret);
            goto done;
        }
        if (budget_check(&bud, ++ncalls, tret, N_VGetArrayPointer(y), err) != 0) goto done;
        if (grid) {
            for (;;) {
                double to = t0 + (double)kout * o->dt_out, xo[NX];
                if (to > tret + 1e-12 * (1 + fabs(tret))) break;
                if (fabs(to - tret) <= 1e-12 * (1 + fabs(tret))) {
                    memcpy(xo, N_VGetArrayPointer(y), sizeof xo);
                } else {
                    int dk = CVodeGetDky(mem, to, 0, yo);
                    if (dk != CV_SUCCESS) {
                        cv_fail(&ud, dk, to);
                        goto done;
                    }
                    memcpy(xo, N_VGetArrayPointer(yo), sizeof xo);
                }
                if (emit(p, to, xo, err) != 0) goto done;
                last_out = to;
                kout++;
            }
        }
        t = tret;
        memcpy(x, N_VGetArrayPointer(y), NX * sizeof(double));
        if (flag == CV_ROOT_RETURN) {
            int r;
            CVodeGetRootInfo(mem, found);
            s->events++;
            r = p->on_event(p->uctx, found, t, x, err);
            if (r < 0) goto done;
            if (r == VMM_SIM_STOP) break;
            if (r == VMM_SIM_RESTART) {
                s->restarts++;
                if (CVodeReInit(mem, t, y) != CV_SUCCESS) {
                    cv_fail(&ud, -1, t);
                    goto done;
                }
            }
            continue;
        }
        if (flag == CV_TSTOP_RETURN || t >= tb) {
            if (!grid) {
                if (emit(p, t, x, err) != 0) goto done;
                last_out = t;
            }
            if (t >= t_end) break;
            if (!p->keep_history_at_breaks) {
                s->restarts++;
                if (CVodeReInit(mem, t, y) != CV_SUCCESS) {
                    cv_fail(&ud, -1, t);
                    goto done;
                }
            }
        }
    }
    if (t > last_out + 1e-12 * (1 + fabs(t)))
        if (emit(p, t, x, err) != 0) goto done;
    *t_final = t;
    rc = 0;
done:
    if (mem) {
        CVodeGetNumSteps(mem, &nst);
        CVodeGetNumRhsEvals(mem, &nfe);
    }
    /* CVodeReInit resets CVODE's counters; ours (ud.nf, ud.nj) count everything */
    s->steps += nst;
    s->fevals += ud.nf;
    s->jevals += ud.nj;
    (void)nfe;
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (yo) N_VDestroy(yo);
    SUNContext_Free(&ctx);
    return rc;
}

int vmm_sim_run(const vmm_sim_problem *p, const vmm_sim_opts *o, double t0, double t_end, double *x,
                double *t_final, vmm_sim_stats *stats, vmm_err *err)
{
    vmm_sim_stats local;
    double tf = t0;
    int rc;
    if (check_args(p, o, t0, t_end, x, err) != 0) return -1;
    memset(&local, 0, sizeof local);
    if (o->integrator == VMM_SIM_RK4) rc = run_rk4(p, o, t0, t_end, x, &tf, &local, err);
    else rc = run_cvode(p, o, t0, t_end, x, &tf, &local, err);
    if (t_final) *t_final = tf;
    if (stats) *stats = local;
    return rc;
}
