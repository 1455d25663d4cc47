/* Turning circle, zigzag and replay manoeuvres on a vmm_system (method.md sec. 11). */
#include "vmm/host/manoeuvre.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/propeller.h"

#define DEG VMM_DEG_D

void vmm_manoeuvre_default(vmm_manoeuvre *m, const vmm_ship *ship)
{
    memset(m, 0, sizeof *m);
    m->kind = VMM_MAN_TURNING;
    m->rudder = 35 * DEG;
    m->trigger = 0;
    m->rudder_rate = ship ? (double)ship->rudder_rate * DEG : NAN;
    m->speed = ship ? (double)ship->speed : NAN;
    m->approach = VMM_APPROACH_SOLVE;
    m->thrust = NAN;
    m->rev = NAN;
    m->duration = 0;
    m->max_duration = 0;
    m->dt_out = 0.01;
    m->replay = NULL;
    m->replay_name = NULL;
}

/* a whole-string finite number */
static int parse_num(double *v, const char *s, const char *end)
{
    char *e;
    if (s == end) return -1;
    errno = 0;
    *v = strtod(s, &e);
    if (e != end || errno || !isfinite(*v)) return -1;
    return 0;
}

int vmm_manoeuvre_parse(vmm_manoeuvre *m, vmm_run *replay_run, const char *spec, vmm_err *err)
{
    const char *colon;
    if (!spec || !*spec)
        return vmm_err_set(
            err, "manoeuvre: empty (expected turning:RUDDER, zigzag:RUDDER/TRIGGER or replay:RUN.csv)");
    colon = strchr(spec, ':');
    if (colon && (size_t)(colon - spec) == 7 && !strncmp(spec, "turning", 7)) {
        double a;
        if (parse_num(&a, colon + 1, colon + strlen(colon)) != 0)
            return vmm_err_set(
                err,
                "manoeuvre '%s': expected turning:RUDDER with the rudder angle in degrees (e.g. turning:35)",
                spec);
        if (a == 0 || fabs(a) >= 90)
            return vmm_err_set(
                err, "manoeuvre '%s': the rudder angle must be nonzero and within (-90, 90) degrees", spec);
        m->kind = VMM_MAN_TURNING;
        m->rudder = a * DEG;
        m->trigger = 0;
        return 0;
    }
    if (colon && (size_t)(colon - spec) == 6 && !strncmp(spec, "zigzag", 6)) {
        const char *slash = strchr(colon + 1, '/');
        double a, b;
        if (!slash || parse_num(&a, colon + 1, slash) != 0 ||
            parse_num(&b, slash + 1, slash + strlen(slash)) != 0)
            return vmm_err_set(
                err, "manoeuvre '%s': expected zigzag:RUDDER/TRIGGER in degrees (e.g. zigzag:20/20)", spec);
        if (a == 0 || fabs(a) >= 90)
            return vmm_err_set(
                err, "manoeuvre '%s': the rudder angle must be nonzero and within (-90, 90) degrees", spec);
        if (!(b > 0) || b >= 180)
            return vmm_err_set(err, "manoeuvre '%s': the heading trigger must be in (0, 180) degrees", spec);
        m->kind = VMM_MAN_ZIGZAG;
        m->rudder = a * DEG;
        m->trigger = b * DEG;
        return 0;
    }
    if (colon && (size_t)(colon - spec) == 6 && !strncmp(spec, "replay", 6)) {
        static const char *const need[] = {"time", "x0", "y0", "psi", "delta", NULL};
        const char *path = colon + 1;
        if (!*path) return vmm_err_set(err, "manoeuvre '%s': expected replay:RUN.csv", spec);
        if (!replay_run) return vmm_err_set(err, "manoeuvre '%s': no run to read into", spec);
        vmm_run_free(replay_run);
        vmm_run_init(replay_run);
        if (vmm_run_read(replay_run, path, err) != 0) return -1;
        if (vmm_run_require(replay_run, path, need, err) != 0) return -1;
        if (replay_run->n < 2) return vmm_err_set(err, "%s: replay needs at least 2 samples", path);
        m->kind = VMM_MAN_REPLAY;
        m->replay = replay_run;
        m->replay_name = path;
        return 0;
    }
    return vmm_err_set(
        err, "manoeuvre '%s': unknown (expected turning:RUDDER, zigzag:RUDDER/TRIGGER or replay:RUN.csv)",
        spec);
}

/* ---------------- approach ---------------- */

static int approach_f(double *udot, const vmm_system *sys, double U, double q)
{
    vmm_real x[VMM_NX] = {0, 0, 0, 0, 0, 0}, f[VMM_NX];
    vmm_controls c;
    x[VMM_U] = (vmm_real)U;
    c.delta = 0;
    c.thrust = sys->thrust_source == VMM_THRUST_GIVEN ? (vmm_real)q : 0;
    c.rev = sys->thrust_source == VMM_THRUST_FROM_REV ? (vmm_real)q : 0;
    if (vmm_system_f(sys, f, NULL, x, &c) != VMM_OK) return -1;
    *udot = (double)f[VMM_U];
    return isfinite(*udot) ? 0 : -1;
}

int vmm_approach_solve(double *out, const vmm_system *sys, double U, vmm_err *err)
{
    int rev = sys->thrust_source == VMM_THRUST_FROM_REV;
    const char *what = rev ? "rev" : "thrust";
    double a, b, fa, fb, scale;
    int it;
    if (!(U > (double)VMM_MIN_SPEED) || !isfinite(U))
        return vmm_err_set(err,
                           "approach speed %g m/s: must be finite and > %g m/s (the prime system is "
                           "undefined at zero speed)",
                           U, (double)VMM_MIN_SPEED);
    if (rev && !sys->ship.has_propeller)
        return vmm_err_set(
            err, "approach: rev given but the ship has no propeller model (kt0 kt1 kt2, wake coefficients)");
    scale = rev ? U / (double)sys->ship.D
                : 0.5 * (double)sys->ship.rho * U * U * (double)sys->ship.L * (double)sys->ship.L * 1e-3;
    a = rev ? 1e-6 * scale : 0.0;
    if (approach_f(&fa, sys, U, a) != 0)
        return vmm_err_set(err, "approach: the model cannot be evaluated at u = %g m/s", U);
    if (fa >= 0)
        return vmm_err_set(
            err,
            "approach: the model does not decelerate at u = %g m/s without %s (u_dot = %g m/s^2): "
            "no %s >= 0 holds the speed",
            U, what, fa, what);
    b = scale;
    for (it = 0; it < 80; it++) {
        if (approach_f(&fb, sys, U, b) != 0)
            return vmm_err_set(err, "approach: the model cannot be evaluated at %s %g", what, b);
        if (fb > 0) break;
        a = b;
        fa = fb;
        b *= 2;
    }
    if (!(fb > 0)) return vmm_err_set(err, "approach: no %s up to %g holds u = %g m/s", what, b, U);
    /* Illinois on the bracket [a, b] */
    {
        int side = 0;
        double c = b, fc = fb;
        for (it = 0; it < 200; it++) {
            c = (a * fb - b * fa) / (fb - fa);
            if (!(c > a && c < b)) c = 0.5 * (a + b);
            if (approach_f(&fc, sys, U, c) != 0)
                return vmm_err_set(err, "approach: the model cannot be evaluated at %s %g", what, c);
            if (fabs(fc) < 1e-13 || (b - a) < 1e-13 * fabs(c)) break;
            if (fc < 0) {
                a = c;
                fa = fc;
                if (side == -1) fb *= 0.5;
                side = -1;
            } else {
                b = c;
                fb = fc;
                if (side == 1) fa *= 0.5;
                side = 1;
            }
        }
        *out = c;
    }
    return 0;
}

/* ---------------- the manoeuvre as a vmm_sim_problem ---------------- */

enum { EV_H90, EV_H180, EV_END, EV_TRIG, EV_PEAK, EV_BETA, EV_MAX };

/* the commanded rudder's segments so far, for the delayed rudder delta_cmd(t - T): the oldest
   are dropped when full (a zigzag of T <= 5 s needs only the last few) */
#define MAN_MAX_SEG 64
typedef struct man_seg {
    double t0, d0, target;
} man_seg;

typedef struct man_ctx {
    const vmm_system *sys;
    const vmm_manoeuvre *m;
    int from_rev;
    double thrust, rev;
    double seg_t0, seg_d0, seg_target, rate; /* rudder segment */
    double delay;                            /* [s] rudder delay T (sys->model.rudder_delay) */
    int hist_path;                           /* delay or reaction > 0: the rudder from the segment history */
    man_seg hist[MAN_MAX_SEG];
    int nseg;
    double psi0, p0[2];
    double sgn;        /* sign of the current rudder command (+1 port) */
    int nrev;          /* zigzag reversals so far */
    int stop_at_end;   /* default duration: stop at 360 deg / third reversal */
    int evmap[EV_MAX]; /* event kind -> index, -1 if not used */
    int evkind[VMM_SIM_MAX_EVENTS];
    int nev;
    /* results */
    int got90, got180;
    double p90[2], p180[2], t90, t180;
    double over[2];
    double dpsi_max; /* largest heading change in the turning direction [rad] */
    /* replay */
    const vmm_run *rp;
    int rt, rdelta, rthrust, rrev;
    size_t hint;
    /* output */
    vmm_run *track;
    double row[10];
} man_ctx;

static double seg_delta(const man_ctx *c, double t)
{
    double d = c->seg_target - c->seg_d0, tk = c->seg_t0 + fabs(d) / c->rate;
    if (t >= tk) return c->seg_target;
    if (t <= c->seg_t0) return c->seg_d0;
    return c->seg_d0 + (d > 0 ? 1 : -1) * c->rate * (t - c->seg_t0);
}

static double hist_seg_delta(const man_ctx *c, const man_seg *g, double t)
{
    double d = g->target - g->d0, tk = g->t0 + fabs(d) / c->rate;
    if (t >= tk) return g->target;
    if (t <= g->t0) return g->d0;
    return g->d0 + (d > 0 ? 1 : -1) * c->rate * (t - g->t0);
}

/* the commanded rudder at any past time t (before the first segment: its start value) */
static double cmd_delta(const man_ctx *c, double t)
{
    int j = c->nseg - 1;
    while (j > 0 && c->hist[j].t0 > t) j--;
    return hist_seg_delta(c, &c->hist[j], t);
}

/* the current segment (seg_*) becomes the newest of the history */
static void push_seg(man_ctx *c)
{
    if (c->nseg == MAN_MAX_SEG) {
        memmove(c->hist, c->hist + 1, (MAN_MAX_SEG - 1) * sizeof c->hist[0]);
        c->nseg--;
    }
    c->hist[c->nseg].t0 = c->seg_t0;
    c->hist[c->nseg].d0 = c->seg_d0;
    c->hist[c->nseg].target = c->seg_target;
    c->nseg++;
}

static double replay_interp(man_ctx *c, int col, double t)
{
    const vmm_run *r = c->rp;
    size_t i = c->hint;
    double ta, tb, w;
    if (col < 0) return 0;
    if (i + 1 >= r->n) i = 0;
    while (i + 2 < r->n && VMM_RUN_AT(r, i + 1, c->rt) <= t) i++;
    while (i > 0 && VMM_RUN_AT(r, i, c->rt) > t) i--;
    c->hint = i;
    ta = VMM_RUN_AT(r, i, c->rt);
    tb = VMM_RUN_AT(r, i + 1, c->rt);
    w = (t - ta) / (tb - ta);
    if (w < 0) w = 0;
    if (w > 1) w = 1;
    return VMM_RUN_AT(r, i, col) + w * (VMM_RUN_AT(r, i + 1, col) - VMM_RUN_AT(r, i, col));
}

static int man_controls(void *u, vmm_controls *c, double t, const double *x, vmm_err *err)
{
    man_ctx *mc = u;
    (void)x;
    (void)err;
    if (mc->rp) {
        c->delta = (vmm_real)replay_interp(mc, mc->rdelta, t - mc->delay);
        c->thrust = (vmm_real)(mc->from_rev ? 0 : replay_interp(mc, mc->rthrust, t));
        c->rev = (vmm_real)(mc->from_rev ? replay_interp(mc, mc->rrev, t) : 0);
        return 0;
    }
    c->delta = (vmm_real)(mc->hist_path ? cmd_delta(mc, t - mc->delay) : seg_delta(mc, t));
    c->thrust = (vmm_real)(mc->from_rev ? 0 : mc->thrust);
    c->rev = (vmm_real)(mc->from_rev ? mc->rev : 0);
    return 0;
}

static double man_next_break(void *u, double t)
{
    man_ctx *mc = u;
    double eps = 1e-12 * (1 + fabs(t));
    if (mc->rp) {
        const vmm_run *r = mc->rp;
        size_t lo = 0, hi = r->n; /* first sample time > t + eps */
        while (lo < hi) {
            size_t mid = (lo + hi) / 2;
            if (VMM_RUN_AT(r, mid, mc->rt) > t + eps) hi = mid;
            else lo = mid + 1;
        }
        {
            double tb = lo < r->n ? VMM_RUN_AT(r, lo, mc->rt) : INFINITY;
            if (mc->delay > 0) { /* and the delayed rudder's kinks at the sample times + T */
                double td = t - mc->delay;
                lo = 0;
                hi = r->n;
                while (lo < hi) {
                    size_t mid = (lo + hi) / 2;
                    if (VMM_RUN_AT(r, mid, mc->rt) > td + eps) hi = mid;
                    else lo = mid + 1;
                }
                if (lo < r->n && VMM_RUN_AT(r, lo, mc->rt) + mc->delay < tb)
                    tb = VMM_RUN_AT(r, lo, mc->rt) + mc->delay;
            }
            return tb;
        }
    } else if (mc->hist_path) {
        /* the (delayed) rudder's kinks: every segment's start and end + T */
        double tb = INFINITY;
        int j;
        for (j = 0; j < mc->nseg; j++) {
            const man_seg *g = &mc->hist[j];
            double ts = g->t0 + mc->delay, te = g->t0 + fabs(g->target - g->d0) / mc->rate + mc->delay;
            if (ts > t + eps && ts < tb) tb = ts;
            if (te > t + eps && te < tb) tb = te;
        }
        return tb;
    } else {
        double tk = mc->seg_t0 + fabs(mc->seg_target - mc->seg_d0) / mc->rate;
        return tk > t + eps ? tk : INFINITY;
    }
}

/* heading change towards the side the current (turning) or given rudder sign turns the ship */
static double dpsi(const man_ctx *mc, const double *x, double sgn)
{
    return -(x[VMM_PSI] - mc->psi0) * sgn;
}

static int man_events(void *u, double *g, double t, const double *x, vmm_err *err)
{
    man_ctx *mc = u;
    int i;
    (void)t;
    for (i = 0; i < mc->nev; i++) {
        switch (mc->evkind[i]) {
        case EV_H90: g[i] = dpsi(mc, x, mc->sgn) - 90 * DEG; break;
        case EV_H180: g[i] = dpsi(mc, x, mc->sgn) - 180 * DEG; break;
        case EV_END: g[i] = dpsi(mc, x, mc->sgn) - 360 * DEG; break;
        case EV_TRIG: g[i] = dpsi(mc, x, mc->sgn) - mc->m->trigger; break;
        case EV_PEAK: g[i] = x[VMM_R]; break;
        case EV_BETA: {
            vmm_real bp;
            vmm_status st = vmm_propeller_beta_p(&bp, &mc->sys->ship, (vmm_real)x[VMM_U], (vmm_real)x[VMM_V],
                                                 (vmm_real)x[VMM_R]);
            if (st != VMM_OK)
                return vmm_err_set(err, "simulation: beta_p at t = %g s: %s", t, vmm_status_str(st));
            g[i] = (double)bp;
            break;
        }
        default: g[i] = 1;
        }
    }
    return 0;
}

static int man_on_event(void *u, const int *found, double t, const double *x, vmm_err *err)
{
    man_ctx *mc = u;
    int i, rc = VMM_SIM_CONTINUE;
    (void)err;
    for (i = 0; i < mc->nev; i++) {
        if (!found[i]) continue;
        switch (mc->evkind[i]) {
        case EV_H90:
            if (!mc->got90) {
                mc->got90 = 1;
                mc->p90[0] = x[VMM_X0];
                mc->p90[1] = x[VMM_Y0];
                mc->t90 = t;
            }
            break;
        case EV_H180:
            if (!mc->got180) {
                mc->got180 = 1;
                mc->p180[0] = x[VMM_X0];
                mc->p180[1] = x[VMM_Y0];
                mc->t180 = t;
            }
            break;
        case EV_END:
            if (mc->stop_at_end) return VMM_SIM_STOP;
            break;
        case EV_TRIG:
            mc->nrev++;
            if (mc->stop_at_end && mc->nrev >= 3) return VMM_SIM_STOP;
            /* the command starts back `reaction` after the trigger, from where it is then */
            mc->seg_d0 = seg_delta(mc, t + mc->m->reaction);
            mc->seg_t0 = t + mc->m->reaction;
            mc->sgn = -mc->sgn;
            mc->seg_target = mc->sgn * fabs(mc->m->rudder);
            push_seg(mc);
            rc = VMM_SIM_RESTART;
            break;
        case EV_PEAK:
            /* the first yaw-rate zero after reversal k: the heading change on the side the
               ship was turning before the reversal (-sgn now) beyond the trigger */
            if (mc->nrev >= 1 && mc->nrev <= 2 && isnan(mc->over[mc->nrev - 1]))
                mc->over[mc->nrev - 1] = (dpsi(mc, x, -mc->sgn) - mc->m->trigger) / DEG;
            break;
        case EV_BETA:
            rc = VMM_SIM_RESTART; /* the wake coefficient set changes here */
            break;
        }
    }
    return rc;
}

static int man_output(void *u, double t, const double *x, const vmm_controls *c, vmm_err *err)
{
    man_ctx *mc = u;
    double d = dpsi(mc, x, mc->m->kind == VMM_MAN_TURNING ? mc->sgn : (mc->m->rudder > 0 ? 1 : -1));
    if (d > mc->dpsi_max) mc->dpsi_max = d;
    if (!mc->track) return 0;
    mc->row[0] = t;
    memcpy(mc->row + 1, x, VMM_NX * sizeof(double));
    /* the commanded (recorded) rudder; the force used delta_cmd(t - T) */
    mc->row[7] =
        mc->delay > 0 ? (mc->rp ? replay_interp(mc, mc->rdelta, t) : cmd_delta(mc, t)) : (double)c->delta;
    if (mc->from_rev) {
        vmm_real T, xr[VMM_NX];
        int i;
        vmm_status st;
        for (i = 0; i < VMM_NX; i++) xr[i] = (vmm_real)x[i];
        st = vmm_system_thrust(&T, mc->sys, xr, c);
        if (st != VMM_OK)
            return vmm_err_set(err, "simulation: thrust at t = %g s: %s", t, vmm_status_str(st));
        mc->row[8] = (double)T;
        mc->row[9] = (double)c->rev;
    } else {
        mc->row[8] = (double)c->thrust;
    }
    if (vmm_run_append(mc->track, mc->row) != 0)
        return vmm_err_set(err, "simulation: out of memory for the track");
    return 0;
}

static void add_event(man_ctx *mc, int kind, int dir)
{
    mc->evmap[kind] = mc->nev;
    mc->evkind[mc->nev] = kind;
    (void)dir;
    mc->nev++;
}

static int check_system_mode(const vmm_system *sys, const vmm_manoeuvre *m, vmm_err *err)
{
    if (m->approach == VMM_APPROACH_THRUST && sys->thrust_source != VMM_THRUST_GIVEN)
        return vmm_err_set(
            err, "manoeuvre: --thrust given but the system takes its thrust from the propeller model (rev)");
    if (m->approach == VMM_APPROACH_REV && sys->thrust_source != VMM_THRUST_FROM_REV)
        return vmm_err_set(err, "manoeuvre: --rev given but the system does not use the propeller model");
    if (sys->thrust_source == VMM_THRUST_FROM_REV && !sys->ship.has_propeller)
        return vmm_err_set(err, "manoeuvre: rev needs the ship's propeller model (kt0 kt1 kt2 and wake "
                                "coefficients in the ship file)");
    return 0;
}

/* initial velocities of a replay: columns u v r of the first row, else finite differences */
static int replay_initial(double *x, const vmm_run *r, const char *name, vmm_err *err)
{
    int ct = vmm_run_col(r, "time"), cx = vmm_run_col(r, "x0"), cy = vmm_run_col(r, "y0");
    int cp = vmm_run_col(r, "psi"), cu = vmm_run_col(r, "u"), cv = vmm_run_col(r, "v"),
        cr = vmm_run_col(r, "r");
    x[VMM_X0] = VMM_RUN_AT(r, 0, cx);
    x[VMM_Y0] = VMM_RUN_AT(r, 0, cy);
    x[VMM_PSI] = VMM_RUN_AT(r, 0, cp);
    if (cu >= 0 && cv >= 0 && cr >= 0 && isfinite(VMM_RUN_AT(r, 0, cu)) && isfinite(VMM_RUN_AT(r, 0, cv)) &&
        isfinite(VMM_RUN_AT(r, 0, cr))) {
        x[VMM_U] = VMM_RUN_AT(r, 0, cu);
        x[VMM_V] = VMM_RUN_AT(r, 0, cv);
        x[VMM_R] = VMM_RUN_AT(r, 0, cr);
    } else {
        /* forward differences over up to 5 samples, rotated into the body frame */
        size_t k = r->n > 5 ? 5 : r->n - 1;
        double dt = VMM_RUN_AT(r, k, ct) - VMM_RUN_AT(r, 0, ct);
        double dx = (VMM_RUN_AT(r, k, cx) - x[VMM_X0]) / dt, dy = (VMM_RUN_AT(r, k, cy) - x[VMM_Y0]) / dt;
        double dp = (VMM_RUN_AT(r, k, cp) - x[VMM_PSI]) / dt, ps = x[VMM_PSI];
        x[VMM_U] = dx * cos(ps) + dy * sin(ps);
        x[VMM_V] = -dx * sin(ps) + dy * cos(ps);
        x[VMM_R] = dp;
    }
    {
        int i;
        for (i = 0; i < VMM_NX; i++)
            if (!isfinite(x[i]))
                return vmm_err_set(err, "%s: the initial state (first rows) is not finite", name);
    }
    return 0;
}

int vmm_manoeuvre_run(vmm_metrics *out, vmm_run *track, const vmm_system *sys, vmm_manoeuvre *m,
                      const vmm_sim_opts *opts, vmm_sim_stats *stats, vmm_err *err)
{
    static const char *const cols[] = {"time", "x0", "y0", "psi", "u", "v", "r", "delta", "thrust", "rev"};
    man_ctx mc;
    vmm_sim_problem p;
    vmm_sim_opts o;
    vmm_metrics met;
    double x[VMM_NX] = {0, 0, 0, 0, 0, 0}, t0 = 0, t_end, tf, L = (double)sys->ship.L;
    int i, ncol;

    memset(&mc, 0, sizeof mc);
    mc.sys = sys;
    mc.m = m;
    mc.from_rev = sys->thrust_source == VMM_THRUST_FROM_REV;
    mc.delay = (double)sys->model.rudder_delay;
    if (!(mc.delay >= 0) || !isfinite(mc.delay))
        return vmm_err_set(err, "manoeuvre: rudder delay %g s must be finite and >= 0", mc.delay);
    mc.over[0] = mc.over[1] = NAN;
    for (i = 0; i < EV_MAX; i++) mc.evmap[i] = -1;
    vmm_metrics_clear(&met);
    if (check_system_mode(sys, m, err) != 0) return -1;
    if (opts) o = *opts;
    else vmm_sim_opts_default(&o);

    if (m->kind == VMM_MAN_REPLAY) {
        const vmm_run *r = m->replay;
        const char *name = m->replay_name ? m->replay_name : "replay run";
        if (!r) return vmm_err_set(err, "manoeuvre: replay without a run");
        mc.rp = r;
        mc.rt = vmm_run_col(r, "time");
        mc.rdelta = vmm_run_col(r, "delta");
        mc.rthrust = vmm_run_col(r, "thrust");
        mc.rrev = vmm_run_col(r, "rev");
        if (mc.rt < 0 || mc.rdelta < 0 || vmm_run_col(r, "x0") < 0 || vmm_run_col(r, "y0") < 0 ||
            vmm_run_col(r, "psi") < 0)
            return vmm_err_set(err, "%s: replay needs the columns time x0 y0 psi delta", name);
        if (r->n < 2) return vmm_err_set(err, "%s: replay needs at least 2 samples", name);
        if (mc.from_rev && mc.rrev < 0)
            return vmm_err_set(err, "%s: no column 'rev' (the propeller model needs it)", name);
        if (!mc.from_rev && mc.rthrust < 0) {
            size_t k;
            int uses = 0;
            for (k = 0; k < sys->model.nX; k++)
                if (sys->model.tX[k].e.thrust || vmm_monomial_is_rudder(&sys->model.tX[k].e)) uses = 1;
            for (k = 0; k < sys->model.nYN; k++)
                if (sys->model.tYN[k].e.thrust || vmm_monomial_is_rudder(&sys->model.tYN[k].e)) uses = 1;
            if (uses) return vmm_err_set(err, "%s: no column 'thrust' (the model has thrust terms)", name);
        }
        if (vmm_run_require_finite(r, name, "time", err) != 0 ||
            vmm_run_require_finite(r, name, "delta", err) != 0)
            return -1;
        if (mc.from_rev && vmm_run_require_finite(r, name, "rev", err) != 0) return -1;
        if (!mc.from_rev && mc.rthrust >= 0 && vmm_run_require_finite(r, name, "thrust", err) != 0) return -1;
        if (replay_initial(x, r, name, err) != 0) return -1;
        t0 = VMM_RUN_AT(r, 0, mc.rt);
        t_end = VMM_RUN_AT(r, r->n - 1, mc.rt);
        if (m->duration > 0 && t0 + m->duration < t_end) t_end = t0 + m->duration;
        o.dt_out = 0; /* at the run's sample times */
        mc.psi0 = x[VMM_PSI];
        mc.sgn = 1;
        if (mc.from_rev) add_event(&mc, EV_BETA, 0);
    } else {
        if (!(m->speed > (double)VMM_MIN_SPEED) || !isfinite(m->speed))
            return vmm_err_set(err, "manoeuvre: approach speed %g m/s must be finite and > %g m/s", m->speed,
                               (double)VMM_MIN_SPEED);
        if (!(m->rudder_rate > 0) || !isfinite(m->rudder_rate))
            return vmm_err_set(err, "manoeuvre: rudder rate %g deg/s must be finite and > 0",
                               m->rudder_rate / DEG);
        if (!(m->rudder != 0) || !isfinite(m->rudder) || fabs(m->rudder) >= 90 * DEG)
            return vmm_err_set(err, "manoeuvre: rudder angle %g deg must be nonzero, within (-90, 90)",
                               m->rudder / DEG);
        if (m->kind == VMM_MAN_ZIGZAG && !(m->trigger > 0 && m->trigger < 180 * DEG))
            return vmm_err_set(err, "manoeuvre: zigzag heading trigger %g deg must be in (0, 180)",
                               m->trigger / DEG);
        if (m->kind == VMM_MAN_ZIGZAG && !(m->reaction >= 0 && m->reaction < 60))
            return vmm_err_set(err, "manoeuvre: zigzag reaction time %g s must be within 0..60 s",
                               m->reaction);
        mc.hist_path = mc.delay > 0 || (m->kind == VMM_MAN_ZIGZAG && m->reaction > 0);
        if (!isfinite(m->duration) || m->duration < 0)
            return vmm_err_set(err, "manoeuvre: duration %g s must be finite and >= 0", m->duration);
        if (!(m->dt_out > 0) || !isfinite(m->dt_out)) o.dt_out = 0.01;
        else o.dt_out = m->dt_out;
        /* approach */
        if (m->approach == VMM_APPROACH_SOLVE) {
            double q;
            if (vmm_approach_solve(&q, sys, m->speed, err) != 0) return -1;
            if (mc.from_rev) m->rev = q;
            else m->thrust = q;
        } else if (m->approach == VMM_APPROACH_THRUST) {
            if (!isfinite(m->thrust))
                return vmm_err_set(err, "manoeuvre: thrust %g N is not finite", m->thrust);
        } else {
            if (!(m->rev > 0) || !isfinite(m->rev))
                return vmm_err_set(err, "manoeuvre: rev %g 1/s must be finite and > 0", m->rev);
        }
        mc.thrust = m->thrust;
        mc.rev = m->rev;
        x[VMM_U] = m->speed;
        mc.rate = m->rudder_rate;
        mc.seg_t0 = 0;
        mc.seg_d0 = 0;
        mc.seg_target = m->rudder;
        mc.sgn = m->rudder > 0 ? 1 : -1;
        push_seg(&mc);
        mc.stop_at_end = !(m->duration > 0);
        t_end = m->duration > 0 ? m->duration : (m->max_duration > 0 ? m->max_duration : 200 * L / m->speed);
        if (m->kind == VMM_MAN_TURNING) {
            add_event(&mc, EV_H90, 1);
            add_event(&mc, EV_H180, 1);
            if (mc.stop_at_end) add_event(&mc, EV_END, 1);
        } else {
            add_event(&mc, EV_TRIG, 1);
            add_event(&mc, EV_PEAK, 0);
        }
        if (mc.from_rev) add_event(&mc, EV_BETA, 0);
    }
    mc.p0[0] = x[VMM_X0];
    mc.p0[1] = x[VMM_Y0];
    if (m->kind != VMM_MAN_REPLAY) mc.psi0 = x[VMM_PSI];

    if (track) {
        vmm_run_free(track);
        vmm_run_init(track);
        ncol = mc.from_rev ? 10 : 9;
        for (i = 0; i < ncol; i++)
            if (vmm_run_add_col(track, cols[i]) < 0) return vmm_err_set(err, "simulation: out of memory");
        mc.track = track;
    }

    memset(&p, 0, sizeof p);
    p.f = vmm_system_f;
    p.fctx = sys;
    p.uctx = &mc;
    p.controls = man_controls;
    p.next_break = man_next_break;
    p.nevents = mc.nev;
    for (i = 0; i < mc.nev; i++) {
        int k = mc.evkind[i];
        p.direction[i] = (k == EV_PEAK || k == EV_BETA) ? 0 : 1;
    }
    p.events = man_events;
    p.on_event = man_on_event;
    p.output = man_output;
    p.octx = &mc;
    p.keep_history_at_breaks = m->kind == VMM_MAN_REPLAY;
    if (vmm_sim_run(&p, &o, t0, t_end, x, &tf, stats, err) != 0) {
        if (m->kind == VMM_MAN_REPLAY && m->replay_name)
            return vmm_err_prefix(err, "%s (replayed from its first row)", m->replay_name);
        return -1;
    }

    if (out) {
        met.speed = m->kind == VMM_MAN_REPLAY ? NAN : m->speed;
        met.thrust = mc.from_rev ? NAN : m->thrust;
        met.rev = mc.from_rev ? m->rev : NAN;
        if (m->kind == VMM_MAN_TURNING) {
            met.is_zigzag = 0;
            met.rudder_deg = m->rudder / DEG;
            vmm_turning_metrics(&met, mc.p0, mc.psi0, mc.got90 ? mc.p90 : NULL, mc.got180 ? mc.p180 : NULL);
            met.t90 = mc.got90 ? mc.t90 : NAN;
            met.t180 = mc.got180 ? mc.t180 : NAN;
            vmm_imo_assess(&met, L, m->speed, (double)sys->ship.lambda);
        } else if (m->kind == VMM_MAN_ZIGZAG) {
            met.is_zigzag = 1;
            met.rudder_deg = m->rudder / DEG;
            met.trigger_deg = m->trigger / DEG;
            met.first_overshoot = mc.over[0];
            met.second_overshoot = mc.over[1];
            vmm_imo_assess(&met, L, m->speed, (double)sys->ship.lambda);
        }
        *out = met;
    }
    /* a message for vmm_predict_manoeuvre when the manoeuvre did not complete (rc stays 0) */
    if (out && m->kind == VMM_MAN_TURNING && !mc.got180)
        vmm_err_set(err,
                    "turning circle: the heading changed by only %.1f deg in %.6g s (no 180 deg crossing)",
                    mc.dpsi_max / DEG, tf - t0);
    if (out && m->kind == VMM_MAN_ZIGZAG && isnan(mc.over[1]))
        vmm_err_set(err, "zigzag: %d rudder reversal(s) in %.6g s, the second overshoot was not reached",
                    mc.nrev, tf - t0);
    return 0;
}

int vmm_predict_manoeuvre(vmm_metrics *out, const vmm_system *sys, vmm_manoeuvre *m, const vmm_sim_opts *opts,
                          vmm_run *track, vmm_err *err)
{
    vmm_metrics met;
    vmm_err e2;
    e2.msg[0] = '\0';
    if (m->kind == VMM_MAN_REPLAY) return vmm_err_set(err, "predict: a replay has no manoeuvre metrics");
    if (vmm_manoeuvre_run(&met, track, sys, m, opts, NULL, &e2) != 0) {
        if (err) *err = e2;
        return -1;
    }
    if ((!met.is_zigzag && !isfinite(met.tactical_diameter)) ||
        (met.is_zigzag && !(isfinite(met.first_overshoot) && isfinite(met.second_overshoot)))) {
        if (err) *err = e2;
        return -1;
    }
    if (out) *out = met;
    return 0;
}
