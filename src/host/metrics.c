/* Manoeuvre metrics, IMO criteria and position RMSE (method.md sec. 10-11). */
#include "vmm/host/metrics.h"

#include <math.h>
#include <string.h>

#include "vmm/config.h"
#define DEG VMM_DEG_D

void vmm_metrics_clear(vmm_metrics *m)
{
    memset(m, 0, sizeof *m);
    m->rudder_deg = m->trigger_deg = NAN;
    m->advance = m->transfer = m->tactical_diameter = m->t90 = m->t180 = NAN;
    m->first_overshoot = m->second_overshoot = NAN;
    m->L_over_V = NAN;
    m->advance_limit = m->tactical_diameter_limit = NAN;
    m->first_overshoot_limit = m->second_overshoot_limit = NAN;
    m->imo = VMM_IMO_NONE;
    m->speed = m->thrust = m->rev = NAN;
}

void vmm_turning_metrics(vmm_metrics *m, const double *p0, double psi0, const double *p90, const double *p180)
{
    double ex = cos(psi0), ey = sin(psi0);
    m->is_zigzag = 0;
    m->advance = m->transfer = m->tactical_diameter = NAN;
    if (p90) {
        double dx = p90[0] - p0[0], dy = p90[1] - p0[1];
        m->advance = dx * ex + dy * ey;
        m->transfer = fabs(-dx * ey + dy * ex);
    }
    if (p180) {
        double dx = p180[0] - p0[0], dy = p180[1] - p0[1];
        m->tactical_diameter = fabs(-dx * ey + dy * ex);
    }
}

/* columns time, x0, y0, psi (the last three may be requested as -1 to skip) */
static int track_cols(const vmm_run *tr, int *ct, int *cx, int *cy, int *cp, vmm_err *err)
{
    *ct = vmm_run_col(tr, "time");
    if (cx) *cx = vmm_run_col(tr, "x0");
    if (cy) *cy = vmm_run_col(tr, "y0");
    *cp = vmm_run_col(tr, "psi");
    if (*ct < 0) return vmm_err_set(err, "metrics: track has no column 'time'");
    if (cx && *cx < 0) return vmm_err_set(err, "metrics: track has no column 'x0'");
    if (cy && *cy < 0) return vmm_err_set(err, "metrics: track has no column 'y0'");
    if (*cp < 0) return vmm_err_set(err, "metrics: track has no column 'psi'");
    if (tr->n < 2) return vmm_err_set(err, "metrics: track has %zu samples (need >= 2)", tr->n);
    return 0;
}

/* value of column c at time t by linear interpolation (t inside the run) */
static double interp_col(const vmm_run *tr, int ct, int c, double t, size_t *hint)
{
    size_t i = hint ? *hint : 0;
    double ta, tb, w;
    if (i + 1 >= tr->n) i = 0;
    while (i + 2 < tr->n && VMM_RUN_AT(tr, i + 1, ct) < t) i++;
    while (i > 0 && VMM_RUN_AT(tr, i, ct) > t) i--;
    if (hint) *hint = i;
    ta = VMM_RUN_AT(tr, i, ct);
    tb = VMM_RUN_AT(tr, i + 1, ct);
    w = tb > ta ? (t - ta) / (tb - ta) : 0.0;
    return VMM_RUN_AT(tr, i, c) + w * (VMM_RUN_AT(tr, i + 1, c) - VMM_RUN_AT(tr, i, c));
}

static int exec_point(const vmm_run *tr, int ct, double t_exec, size_t *i0, vmm_err *err)
{
    size_t i;
    if (!(t_exec >= VMM_RUN_AT(tr, 0, ct) && t_exec <= VMM_RUN_AT(tr, tr->n - 1, ct)))
        return vmm_err_set(err, "metrics: rudder-execute time %g s is outside the track (%g .. %g s)", t_exec,
                           VMM_RUN_AT(tr, 0, ct), VMM_RUN_AT(tr, tr->n - 1, ct));
    for (i = 0; i + 1 < tr->n && VMM_RUN_AT(tr, i + 1, ct) <= t_exec; i++) {}
    *i0 = i;
    return 0;
}

int vmm_turning_metrics_track(vmm_metrics *m, const vmm_run *tr, double t_exec, vmm_err *err)
{
    int ct, cx, cy, cp, k;
    size_t i0, i, hint = 0;
    double p0[2], psi0, pk[2][2], targets[2] = {90 * DEG, 180 * DEG};
    int got[2] = {0, 0};
    if (track_cols(tr, &ct, &cx, &cy, &cp, err) != 0) return -1;
    if (exec_point(tr, ct, t_exec, &i0, err) != 0) return -1;
    p0[0] = interp_col(tr, ct, cx, t_exec, &hint);
    p0[1] = interp_col(tr, ct, cy, t_exec, &hint);
    psi0 = interp_col(tr, ct, cp, t_exec, &hint);
    m->t90 = m->t180 = NAN;
    for (k = 0; k < 2; k++) {
        double prev = fabs(psi0 - psi0), tprev = t_exec, xp = p0[0], yp = p0[1];
        for (i = i0 + 1; i < tr->n; i++) {
            double ti = VMM_RUN_AT(tr, i, ct), d = fabs(VMM_RUN_AT(tr, i, cp) - psi0);
            double xi = VMM_RUN_AT(tr, i, cx), yi = VMM_RUN_AT(tr, i, cy);
            if (ti <= t_exec) continue;
            if (d >= targets[k]) {
                double w = d > prev ? (targets[k] - prev) / (d - prev) : 1.0;
                pk[k][0] = xp + w * (xi - xp);
                pk[k][1] = yp + w * (yi - yp);
                if (k == 0) m->t90 = tprev + w * (ti - tprev);
                else m->t180 = tprev + w * (ti - tprev);
                got[k] = 1;
                break;
            }
            prev = d;
            tprev = ti;
            xp = xi;
            yp = yi;
        }
    }
    vmm_turning_metrics(m, p0, psi0, got[0] ? pk[0] : NULL, got[1] ? pk[1] : NULL);
    return 0;
}

int vmm_zigzag_metrics_track(vmm_metrics *m, const vmm_run *tr, double t_exec, double rudder_deg,
                             double trigger_deg, vmm_err *err)
{
    int ct, cp, k;
    size_t i0, i, hint = 0;
    double psi0, b = trigger_deg * DEG, s = rudder_deg > 0 ? -1.0 : 1.0; /* port rudder: psi falls */
    double over[2] = {NAN, NAN};
    if (track_cols(tr, &ct, NULL, NULL, &cp, err) != 0) return -1;
    if (!(trigger_deg > 0) || !(rudder_deg != 0) || !isfinite(rudder_deg))
        return vmm_err_set(err, "metrics: zigzag needs a nonzero rudder and a trigger > 0 (got %g/%g)",
                           rudder_deg, trigger_deg);
    if (exec_point(tr, ct, t_exec, &i0, err) != 0) return -1;
    psi0 = interp_col(tr, ct, cp, t_exec, &hint);
    i = i0 + 1;
    /* find the first reversal: s * (psi - psi0) >= b */
    for (; i < tr->n && s * (VMM_RUN_AT(tr, i, cp) - psi0) < b; i++) {}
    for (k = 0; k < 2 && i < tr->n; k++) {
        size_t jmax = i;
        double ymax = s * (VMM_RUN_AT(tr, i, cp) - psi0);
        /* extreme until the other side's trigger is crossed */
        for (; i < tr->n && s * (VMM_RUN_AT(tr, i, cp) - psi0) > -b; i++) {
            double y = s * (VMM_RUN_AT(tr, i, cp) - psi0);
            if (y > ymax) {
                ymax = y;
                jmax = i;
            }
        }
        if (jmax > 0 && jmax + 1 < tr->n) {
            double ya = s * (VMM_RUN_AT(tr, jmax - 1, cp) - psi0);
            double yb = s * (VMM_RUN_AT(tr, jmax + 1, cp) - psi0);
            double den = ya - 2 * ymax + yb, peak = ymax;
            /* the heading turned back inside the track (a flat top of equal samples counts) */
            if (yb < ymax || s * (VMM_RUN_AT(tr, tr->n - 1, cp) - psi0) < ymax || i < tr->n) {
                if (den < 0) {
                    double dl = 0.5 * (ya - yb) / den;
                    peak = ymax - 0.25 * (ya - yb) * dl;
                }
                over[k] = (peak - b) / DEG;
            }
        }
        s = -s;
    }
    m->is_zigzag = 1;
    m->rudder_deg = rudder_deg;
    m->trigger_deg = trigger_deg;
    m->first_overshoot = over[0];
    m->second_overshoot = over[1];
    return 0;
}

double vmm_imo_first_overshoot_10(double LV)
{
    if (LV < 10.0) return 10.0;
    if (LV >= 30.0) return 20.0;
    return 5.0 + 0.5 * LV;
}

double vmm_imo_second_overshoot_10(double LV)
{
    if (LV < 10.0) return 25.0;
    if (LV >= 30.0) return 40.0;
    return 17.5 + 0.75 * LV;
}

static int near(double a, double b)
{
    return fabs(a - b) <= 1e-9 * (1 + fabs(b));
}

void vmm_imo_assess(vmm_metrics *m, double L, double V, double lambda)
{
    m->L_over_V = (L / V) * sqrt(lambda > 0 ? lambda : 1.0);
    m->advance_limit = m->tactical_diameter_limit = NAN;
    m->first_overshoot_limit = m->second_overshoot_limit = NAN;
    m->imo = VMM_IMO_NONE;
    if (!m->is_zigzag) {
        m->advance_limit = 4.5 * L;
        m->tactical_diameter_limit = 5.0 * L;
        m->imo = (m->advance <= m->advance_limit && m->tactical_diameter <= m->tactical_diameter_limit)
                     ? VMM_IMO_PASS
                     : VMM_IMO_FAIL;
        return;
    }
    if (near(fabs(m->rudder_deg), 10) && near(m->trigger_deg, 10)) {
        m->first_overshoot_limit = vmm_imo_first_overshoot_10(m->L_over_V);
        m->second_overshoot_limit = vmm_imo_second_overshoot_10(m->L_over_V);
        m->imo = (m->first_overshoot <= m->first_overshoot_limit &&
                  m->second_overshoot <= m->second_overshoot_limit)
                     ? VMM_IMO_PASS
                     : VMM_IMO_FAIL;
    } else if (near(fabs(m->rudder_deg), 20) && near(m->trigger_deg, 20)) {
        m->first_overshoot_limit = 25.0;
        m->imo = m->first_overshoot <= m->first_overshoot_limit ? VMM_IMO_PASS : VMM_IMO_FAIL;
    }
}

int vmm_run_rmse(double *rmse, const vmm_run *meas, const vmm_run *sim, vmm_err *err)
{
    int mt = vmm_run_col(meas, "time"), mx = vmm_run_col(meas, "x0"), my = vmm_run_col(meas, "y0");
    int st = vmm_run_col(sim, "time"), sx = vmm_run_col(sim, "x0"), sy = vmm_run_col(sim, "y0");
    size_t i, n = 0, hint = 0;
    double sum = 0, t_lo, t_hi;
    if (mt < 0 || mx < 0 || my < 0) return vmm_err_set(err, "rmse: measured run needs columns time, x0, y0");
    if (st < 0 || sx < 0 || sy < 0) return vmm_err_set(err, "rmse: simulated run needs columns time, x0, y0");
    if (sim->n < 1 || meas->n < 1) return vmm_err_set(err, "rmse: empty run");
    t_lo = VMM_RUN_AT(sim, 0, st);
    t_hi = VMM_RUN_AT(sim, sim->n - 1, st);
    for (i = 0; i < meas->n; i++) {
        double t = VMM_RUN_AT(meas, i, mt), x = VMM_RUN_AT(meas, i, mx), y = VMM_RUN_AT(meas, i, my);
        double xs, ys;
        if (!(t >= t_lo - 1e-9 && t <= t_hi + 1e-9) || !isfinite(x) || !isfinite(y)) continue;
        if (sim->n == 1) {
            xs = VMM_RUN_AT(sim, 0, sx);
            ys = VMM_RUN_AT(sim, 0, sy);
        } else {
            double tc = t < t_lo ? t_lo : (t > t_hi ? t_hi : t);
            xs = interp_col(sim, st, sx, tc, &hint);
            ys = interp_col(sim, st, sy, tc, &hint);
        }
        if (!isfinite(xs) || !isfinite(ys)) continue;
        sum += (x - xs) * (x - xs) + (y - ys) * (y - ys);
        n++;
    }
    if (n == 0)
        return vmm_err_set(err,
                           "rmse: no sample of the measured run lies inside the simulated run's time span");
    *rmse = sqrt(sum / (double)n);
    if (!isfinite(*rmse))
        return vmm_err_set(err, "rmse: not finite (the deviations overflow: the simulation diverged or the "
                                "measured run is implausible)");
    return 0;
}

static void line(FILE *f, const char *name, double v)
{
    if (isfinite(v)) fprintf(f, "%s %.6g\n", name, v);
    else fprintf(f, "%s not_reached\n", name);
}

/* The verdict's word: "not_reached" when a metric with a limit was not reached and no reached
 * one exceeds its limit (the verdict is then undecided, not a failure). */
static const char *imo_word(const vmm_metrics *m)
{
    const double v[4] = {m->advance, m->tactical_diameter, m->first_overshoot, m->second_overshoot};
    const double lim[4] = {m->advance_limit, m->tactical_diameter_limit, m->first_overshoot_limit,
                           m->second_overshoot_limit};
    int k, missing = 0, exceeds = 0;
    if (m->imo == VMM_IMO_PASS) return "pass";
    if (m->imo == VMM_IMO_NONE) return "none";
    for (k = 0; k < 4; k++) {
        if (!isfinite(lim[k])) continue;
        if (!isfinite(v[k])) missing = 1;
        else if (fabs(v[k]) > lim[k]) exceeds = 1;
    }
    return missing && !exceeds ? "not_reached" : "fail";
}

void vmm_metrics_fprint(FILE *f, const vmm_metrics *m)
{
    if (!m->is_zigzag) {
        line(f, "advance", m->advance);
        line(f, "transfer", m->transfer);
        line(f, "tactical_diameter", m->tactical_diameter);
        line(f, "advance_limit", m->advance_limit);
        line(f, "tactical_diameter_limit", m->tactical_diameter_limit);
    } else {
        line(f, "first_overshoot", m->first_overshoot);
        line(f, "second_overshoot", m->second_overshoot);
        if (isfinite(m->first_overshoot_limit)) line(f, "first_overshoot_limit", m->first_overshoot_limit);
        if (isfinite(m->second_overshoot_limit)) line(f, "second_overshoot_limit", m->second_overshoot_limit);
    }
    fprintf(f, "imo %s\n", imo_word(m));
}

int vmm_metrics_fprint_unreached(FILE *f, const char *who, const vmm_metrics *m, const char *detail,
                                 const char *hint)
{
    static const char *const name[5] = {"advance", "transfer", "tactical diameter", "first overshoot",
                                        "second overshoot"};
    static const char *const generic[5] = {
        "the heading never changed by 90 deg", "the heading never changed by 90 deg",
        "the heading never changed by 180 deg", "no first rudder reversal followed by its overshoot peak",
        "no second rudder reversal followed by its overshoot peak"};
    double v[5];
    size_t k, k0 = m->is_zigzag ? 3 : 0, k1 = m->is_zigzag ? 5 : 3;
    int count = 0;
    v[0] = m->advance;
    v[1] = m->transfer;
    v[2] = m->tactical_diameter;
    v[3] = m->first_overshoot;
    v[4] = m->second_overshoot;
    for (k = k0; k < k1; k++) {
        if (isfinite(v[k])) continue;
        fprintf(f, "%s: %s not reached: %s%s%s%s%s\n", who, name[k], generic[k], detail && detail[0] ? " (" : "",
                detail && detail[0] ? detail : "", detail && detail[0] ? ")" : "", hint && hint[0] ? hint : "");
        count++;
    }
    return count;
}
