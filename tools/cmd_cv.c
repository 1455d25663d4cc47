/* tools/cmd_cv.c -- `vmm cv`: leave-one-run-out cross-validation of an identification procedure
 * (method.md sec. 9-11): train on every run but one, predict the held-out one. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmds.h"
#include "oem_opts.h"
#include "opts.h"
#include "term_opts.h"
#include "vmm/config.h"
#include "vmm/host/captive.h"
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/metrics.h"
#include "vmm/host/propeller_id.h"
#include "vmm/host/replay.h"
#include "vmm/host/ofile.h"
#include "vmm/host/run.h"

const char vmm_help_cv[] =
    "vmm cv --ship S RUN.csv... [identify options] [--out P]\n"
    "    leave-one-run-out cross-validation: for every run, identifies the model on the other\n"
    "    runs (as vmm identify with the same options) and predicts the held-out run:\n"
    "      rmse        position RMSE [m] of its replay (measured delta and rev/thrust, from its\n"
    "                  first row, as vmm predict --manoeuvre replay:RUN; see --replay-start)\n"
    "      zigzag run  first and second overshoot [deg], measured (from the run's track) and\n"
    "                  predicted by the closed-loop zigzag at the run's approach speed, rev and\n"
    "                  rudder rate (measured over the first reversal, plateau to plateau; a\n"
    "                  turn: the ship file's); also those of the replayed track\n"
    "      turn run    advance and tactical diameter [m], measured and predicted likewise\n"
    "    The manoeuvre of a run: a zigzag when the rudder changes side after execute, else a\n"
    "    turn; execute = the first sample with |delta| > 0.5 deg; measured: the rudder = the first\n"
    "    plateau's peak, the zigzag trigger = the heading change (smoothed over +-0.25 s) from\n"
    "    execute to where the rudder starts back; printed as '# RUN: ...' lines. A zigzag whose\n"
    "    file name says Z_<rudder>_<trigger> (HSVA) or zigzag_<rudder>_<trigger> (vmm simulate,\n"
    "    make data) uses the name's angles when the measured ones agree within 1 deg (rudder) and\n"
    "    1.5 deg (trigger), else the measured ones: the rudder rounded to 1 deg, the trigger to\n"
    "    0.1 deg. The zigzag line's manoeuvre field RUDDER/TRIGGER@RATE [deg, deg/s] has no blank.\n"
    "    Prints one line per run, then cv_overshoot_max_error_deg (closed-loop zigzags),\n"
    "    cv_overshoot_replay_max_error_deg, cv_position_rmse_median_m, cv_position_rmse_max_m,\n"
    "    cv_turn_max_error_m (turn runs only). A max is over the runs whose recorded track\n"
    "    reaches its metrics (a pull-out's never turns by 180 deg: said on stderr); a prediction\n"
    "    that does not reach one is an infinite error.\n"
    "    A fold whose identification fails (e.g. a filter that diverges) is a comment row\n"
    "    '# RUN failed: ERROR' (also on stderr) and the others go on; then cv_folds,\n"
    "    cv_folds_failed and the metrics over the folds that succeeded; exit status 1 when a\n"
    "    fold failed (after all of them). A held-out replay that fails (a model that diverges\n"
    "    on it) has rmse nan, its reason on stderr; the RMSE metrics are then over the other\n"
    "    runs, said in a comment line above them.\n"
    "      identify options: --model --terms --add-terms --initial --passes --filter-model\n"
    "      --covariances --first --later --thrust-from-rev --xudot --drop-collinear --output-error\n"
    "      --oem-iterations --captive --captive-weight --captive-open-water --trim T\n"
    "      --acc-span T --rudder-delay T\n"
    "      --oem-prior-weight W --oem-segment T --oem-step T --oem-captive yes|no\n"
    "      --oem-free-masses LIST --oem-psi-weight F --oem-r-weight F --oem-captive-weight W\n"
    "      --oem-run-weight samples|equal --run-weight samples|equal\n"
    "      --oem-stability-min C --oem-stability-sigma S --threads N\n"
    "      (vmm help identify; the rudder delay also acts in the held-out replay and zigzag)\n"
    "      --replay-start first-row|smoothed  the replay's initial state: the held-out run's\n"
    "                 first row as recorded (x0 y0 psi u v r; default), or its first state\n"
    "                 smoothed (EKF + RTS) from its own measurements with the model trained\n"
    "                 without it and the later-pass covariances (the smoother's start-up\n"
    "                 transient makes it the least accurate smoothed state; docs/kvlcc2-study.md)\n"
    "      --reaction measured|none   the closed-loop zigzag's rudder starts back after the\n"
    "                 heading trigger with the held-out run's own reaction time (measured at\n"
    "                 its first reversal: column react_s; default), or at the trigger (none)\n"
    "      --refit-wake  (with --thrust-from-rev) refit the ship's propeller wake in every fold on\n"
    "                 its training runs (as vmm propeller: runs smoothed with the semi-empirical\n"
    "                 LVMM, K_T of the ship), so that the held-out run is not in its wake fit;\n"
    "                 --out then uses the wake of all runs. Default: the ship's wake as given\n"
    "      --out P    also identify on all runs and write the parameter file P\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

/* the manoeuvre of a measured run */
typedef struct cv_man {
    int zigzag; /* 1 zigzag, 0 turn */
    double t_exec, rudder_deg, trigger_deg, speed, rev, thrust;
    double rudder_rate;               /* [rad/s] measured at the first reversal (zigzag), NaN: the ship's */
    double reaction;                  /* [s] zigzag: the rudder started back this long after the heading
                               reached the trigger, at the first reversal (>= 0) */
    double rudder_meas, trigger_meas; /* [deg] as measured from the run (first plateau's peak, signed;
                                         heading change when the rudder starts back) */
    int named; /* 1: rudder and trigger from the file name (agreeing with the measured ones) */
} cv_man;

/* The rudder/trigger agreement between a run's name and its measurement [deg] */
#define CV_NAME_TOL_RUDDER  1.0
#define CV_NAME_TOL_TRIGGER 1.5

/* R and T of a file name ..Z_R_T.. (HSVA) or ..zigzag_R_T.. (vmm simulate, make data; R signed):
 * 1 and |R|, T > 0, else 0 */
static int name_zigzag(double *rud, double *trig, const char *path)
{
    const char *base = strrchr(path, '/'), *z;
    int a, b;
    base = base ? base + 1 : path;
    z = strstr(base, "zigzag_");
    if (z && sscanf(z, "zigzag_%d_%d", &a, &b) == 2 && a != 0 && b > 0) goto found;
    z = strstr(base, "Z_");
    if (z && sscanf(z, "Z_%d_%d", &a, &b) == 2 && a != 0 && b > 0) goto found;
    return 0;
found:
    *rud = fabs((double)a);
    *trig = (double)b;
    return 1;
}

/* the heading [rad] at time t: the least-squares line through the samples within t +- 0.25 s (at
 * least 3 each side), which averages out the heading's measurement noise */
static double psi_at(const vmm_run *r, int ct, int cp, size_t i, double t)
{
    size_t n = r->n, a = i, b = i, k;
    double st = 0, sp = 0, stt = 0, stp = 0, m, d;
    while (a > 0 && (i - a < 3 || t - VMM_RUN_AT(r, a - 1, ct) <= 0.25)) a--;
    while (b + 1 < n && (b - i < 3 || VMM_RUN_AT(r, b + 1, ct) - t <= 0.25)) b++;
    for (k = a; k <= b; k++) {
        double x = VMM_RUN_AT(r, k, ct) - t, y = VMM_RUN_AT(r, k, cp);
        st += x;
        sp += y;
        stt += x * x;
        stp += x * y;
    }
    m = (double)(b - a + 1);
    d = m * stt - st * st;
    if (!(d > 0)) return VMM_RUN_AT(r, i, cp);
    return (sp * stt - st * stp) / d; /* the line's value at x = 0 */
}

static double round_to(double v, double step)
{
    return step * floor(v / step + 0.5);
}

static int detect(cv_man *m, const vmm_run *r, const char *path, vmm_err *err)
{
    int ct = vmm_run_col(r, "time"), cd = vmm_run_col(r, "delta"), cp = vmm_run_col(r, "psi");
    int cu = vmm_run_col(r, "u"), cv = vmm_run_col(r, "v"), cr = vmm_run_col(r, "rev"),
        cT = vmm_run_col(r, "thrust");
    size_t i, i0 = 0, n = r->n, k, nav = 0;
    double s, peak = 0, psi0, su = 0, srev = 0, sT = 0;
    memset(m, 0, sizeof *m);
    if (ct < 0 || cd < 0 || cp < 0)
        return vmm_err_set(err, "%s: cv needs the columns time, psi and delta", path);
    for (i = 0; i < n && fabs(VMM_RUN_AT(r, i, cd)) <= 0.5 * VMM_DEG_D; i++) {}
    if (i == n) return vmm_err_set(err, "%s: the rudder never leaves 0 (no manoeuvre to compare)", path);
    i0 = i;
    m->t_exec = VMM_RUN_AT(r, i0 > 0 ? i0 - 1 : 0, ct);
    s = VMM_RUN_AT(r, i0, cd) > 0 ? 1 : -1;
    psi0 = VMM_RUN_AT(r, i0 > 0 ? i0 - 1 : 0, cp);
    /* the first plateau: until the rudder starts back by 0.5 deg from its peak */
    for (i = i0; i < n; i++) {
        double d = s * VMM_RUN_AT(r, i, cd);
        if (d > peak) peak = d;
        if (d < peak - 0.5 * VMM_DEG_D) break;
    }
    m->rudder_meas = s * peak / VMM_DEG_D;
    m->rudder_deg = s * round_to(peak / VMM_DEG_D, 1);
    m->zigzag = 0;
    for (k = i; k < n; k++)
        if (s * VMM_RUN_AT(r, k, cd) < -0.5 * VMM_DEG_D) {
            m->zigzag = 1;
            break;
        }
    m->rudder_rate = NAN;
    if (m->zigzag) {
        double nr, nt;
        /* the rudder rate of the first reversal: from its plateau to the other side's */
        for (k = i; k < n && s * VMM_RUN_AT(r, k, cd) > -(peak - 0.5 * VMM_DEG_D); k++) {}
        if (k < n && i > 0) {
            double dd = s * (VMM_RUN_AT(r, i - 1, cd) - VMM_RUN_AT(r, k, cd));
            double dt = VMM_RUN_AT(r, k, ct) - VMM_RUN_AT(r, i - 1, ct);
            if (dt > 0 && dd > 0) m->rudder_rate = dd / dt;
        }
        /* the trigger as measured: the heading change from execute to where the rudder starts back
           (left the plateau by 0.5 deg, less 0.5 deg at the measured rate), both smoothed */
        {
            size_t j = i < n ? i : n - 1;
            double tback = VMM_RUN_AT(r, j, ct);
            if (isfinite(m->rudder_rate)) tback -= (peak - s * VMM_RUN_AT(r, j, cd)) / m->rudder_rate;
            size_t je = i0 > 0 ? i0 - 1 : 0;
            m->trigger_meas =
                fabs(psi_at(r, ct, cp, j, tback) - psi_at(r, ct, cp, je, VMM_RUN_AT(r, je, ct))) / VMM_DEG_D;
        }
        if (name_zigzag(&nr, &nt, path) && fabs(nr - peak / VMM_DEG_D) <= CV_NAME_TOL_RUDDER &&
            fabs(nt - m->trigger_meas) <= CV_NAME_TOL_TRIGGER) {
            m->named = 1;
            m->rudder_deg = s * nr;
            m->trigger_deg = nt;
        } else {
            m->trigger_deg = round_to(m->trigger_meas, 0.1);
            if (name_zigzag(&nr, &nt, path))
                fprintf(stderr,
                        "vmm cv: %s: the name says zigzag %g/%g but the run measures %.2f/%.2f deg (more "
                        "than %g/%g apart): the measured ones used\n",
                        path, nr, nt, peak / VMM_DEG_D, m->trigger_meas, CV_NAME_TOL_RUDDER,
                        CV_NAME_TOL_TRIGGER);
        }
        if (!(m->trigger_deg > 0)) m->trigger_deg = 0.1;
        /* the reaction: from the heading's trigger crossing (interpolated) to the rudder's start
           back (where it left the plateau by 0.5 deg, less 0.5 deg at the measured rate) */
        if (isfinite(m->rudder_rate) && i < n) {
            double trig = m->trigger_deg * VMM_DEG_D, tc = NAN;
            size_t j;
            for (j = i0 + 1; j <= i; j++) {
                double ha = -s * (VMM_RUN_AT(r, j - 1, cp) - psi0), hb = -s * (VMM_RUN_AT(r, j, cp) - psi0);
                if (ha < trig && hb >= trig) {
                    double ta = VMM_RUN_AT(r, j - 1, ct), tb = VMM_RUN_AT(r, j, ct);
                    tc = ta + (tb - ta) * (trig - ha) / (hb - ha);
                    break;
                }
            }
            if (isfinite(tc)) {
                double tback = VMM_RUN_AT(r, i, ct) - (peak - s * VMM_RUN_AT(r, i, cd)) / m->rudder_rate;
                m->reaction = tback > tc ? tback - tc : 0;
            }
        }
    }
    /* the approach: the samples before execute (at least the first second) */
    for (k = 0; k < n && (k < i0 || VMM_RUN_AT(r, k, ct) - VMM_RUN_AT(r, 0, ct) < 1.0); k++) {
        double u = cu >= 0 ? VMM_RUN_AT(r, k, cu) : NAN, v = cv >= 0 ? VMM_RUN_AT(r, k, cv) : 0;
        if (!isfinite(u)) break;
        su += sqrt(u * u + v * v);
        srev += cr >= 0 ? VMM_RUN_AT(r, k, cr) : NAN;
        sT += cT >= 0 ? VMM_RUN_AT(r, k, cT) : NAN;
        nav++;
    }
    if (nav == 0) return vmm_err_set(err, "%s: cv needs the columns u, v (approach speed)", path);
    m->speed = su / (double)nav;
    m->rev = srev / (double)nav;
    m->thrust = sT / (double)nav;
    return 0;
}

/* a number of the manoeuvre field: an integer as such, else one decimal */
static int man_num(char *buf, size_t len, double v)
{
    return v == floor(v) && fabs(v) < 1e6 ? snprintf(buf, len, "%.0f", v) : snprintf(buf, len, "%.1f", v);
}

/* The manoeuvre field of a zigzag line, one token (no blank): RUDDER/TRIGGER@RATE [deg, deg/s], the
 * rudder and trigger the predictions use; RATE nan when not measured */
static const char *man_field(char *buf, const cv_man *m)
{
    char a[24], b[24];
    (void)man_num(a, sizeof a, fabs(m->rudder_deg));
    (void)man_num(b, sizeof b, m->trigger_deg);
    snprintf(buf, 64, "%s/%s@%.1f", a, b, m->rudder_rate / VMM_DEG_D);
    return buf;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, size_t n)
{
    qsort(v, n, sizeof *v, cmp_d);
    return n == 0 ? NAN : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The held-out run's predictions with a model: replay RMSE, closed-loop and replay metrics. */
/* A table cell: the value, or not_reached (a metric the run or the prediction did not reach) */
static const char *cell(char *buf, double v)
{
    if (isfinite(v)) snprintf(buf, 16, "%9.2f", v);
    else snprintf(buf, 16, "%9s", "not_reached");
    return buf;
}

/* Why a cell says not_reached: on stderr, per run and per metric (zigzag: the run's kind, also
 * for a prediction that failed and left its metrics cleared) */
static void note_unreached(const char *name, int zigzag, const vmm_metrics *meas, const vmm_metrics *closed,
                           const vmm_metrics *rep, int replayed)
{
    static const char *const what[3] = {"measured", "predicted", "replayed"};
    static const char *const where[3] = {"in the recorded run", "in the closed-loop prediction",
                                         "in the replay of the run's rudder"};
    const vmm_metrics *ms[3];
    char who[600];
    int k;
    ms[0] = meas;
    ms[1] = closed;
    ms[2] = rep;
    for (k = 0; k < (replayed ? 3 : 2); k++) { /* a replay that failed: said as such */
        vmm_metrics m = *ms[k];
        m.is_zigzag = zigzag;
        snprintf(who, sizeof who, "vmm cv: %s: %s", name, what[k]);
        (void)vmm_metrics_fprint_unreached(stderr, who, &m, where[k], NULL);
    }
}

static int predict_run(double *rmse, vmm_metrics *closed, vmm_metrics *replayed, const vmm_ship *ship,
                       const vmm_model *model, vmm_thrust_source src, vmm_run *run, const char *path,
                       const cv_man *cm, int reaction, const double *x_start, vmm_err *err)
{
    static const char *const sc[VMM_NX] = {"x0", "y0", "psi", "u", "v", "r"};
    double saved[VMM_NX];
    int col[VMM_NX], j, rep_rc;
    vmm_system *sys = malloc(sizeof *sys);
    vmm_manoeuvre m;
    vmm_run tr;
    vmm_status st;
    int rc = -1;
    if (!sys) return vmm_err_set(err, "out of memory");
    vmm_run_init(&tr);
    vmm_metrics_clear(closed);
    vmm_metrics_clear(replayed);
    st = vmm_system_init(sys, ship, model, src);
    if (st != VMM_OK) {
        vmm_err_set(err, "%s: system: %s", path, vmm_status_str(st));
        goto done;
    }
    /* the replay from x_start: the first row's state columns replaced for the replay only (a
       replay that fails leaves the RMSE NaN and the replay's metrics cleared) */
    for (j = 0; j < VMM_NX; j++) {
        col[j] = vmm_run_col(run, sc[j]);
        if (x_start && col[j] >= 0) {
            saved[j] = VMM_RUN_AT(run, 0, col[j]);
            run->data[col[j]] = x_start[j];
        }
    }
    rep_rc = vmm_replay_rmse(rmse, &tr, sys, run, path, NULL, NULL, err);
    for (j = 0; j < VMM_NX; j++)
        if (x_start && col[j] >= 0) run->data[col[j]] = saved[j];
    /* its reason on stderr: the row's rmse is nan and the RMSE metrics leave the run out */
    if (rep_rc) fprintf(stderr, "vmm cv: %s: replay failed: %s\n", path, err->msg);
    if (rep_rc == 0) {
        if (cm->zigzag)
            (void)vmm_zigzag_metrics_track(replayed, &tr, cm->t_exec, cm->rudder_deg, cm->trigger_deg, err);
        else (void)vmm_turning_metrics_track(replayed, &tr, cm->t_exec, err);
    }
    vmm_manoeuvre_default(&m, ship);
    m.kind = cm->zigzag ? VMM_MAN_ZIGZAG : VMM_MAN_TURNING;
    m.rudder = cm->rudder_deg * VMM_DEG_D;
    m.trigger = cm->trigger_deg * VMM_DEG_D;
    m.speed = cm->speed;
    if (isfinite(cm->rudder_rate)) m.rudder_rate = cm->rudder_rate;
    if (cm->zigzag && reaction) m.reaction = cm->reaction;
    if (src == VMM_THRUST_FROM_REV && isfinite(cm->rev)) {
        m.approach = VMM_APPROACH_REV;
        m.rev = cm->rev;
    } else if (isfinite(cm->thrust) && vmm_model_uses_thrust(model)) {
        m.approach = VMM_APPROACH_THRUST;
        m.thrust = cm->thrust;
    }
    if (vmm_predict_manoeuvre(closed, sys, &m, NULL, NULL, err)) vmm_metrics_clear(closed);
    rc = 0;
done:
    vmm_run_free(&tr);
    free(sys);
    return rc;
}

/* The ship of a fold with --refit-wake: the propeller wake (vmm_wake_fit) refitted on the
 * smoothed runs sm[nruns] except sm[skip] (skip >= nruns: all), K_T and everything else as in
 * ship. -1 with err. */
static int fold_ship(vmm_ship *out, const vmm_ship *ship, const vmm_run *sm, const char *const *names,
                     size_t nruns, size_t skip, vmm_err *err)
{
    vmm_wake_fit *wf = malloc(sizeof *wf);
    vmm_wake_result wr;
    double kt[3];
    size_t k;
    int rc = -1;
    if (!wf || vmm_wake_fit_init(wf)) {
        free(wf);
        return vmm_err_set(err, "wake fit: out of memory");
    }
    for (k = 0; k < nruns; k++)
        if (k != skip && vmm_wake_fit_add_run(wf, ship, &sm[k], names[k], NULL, err)) goto done;
    if (vmm_wake_fit_solve(&wr, wf, err)) goto done;
    for (k = 0; k < 3; k++) kt[k] = (double)ship->kt[k];
    *out = *ship;
    vmm_ship_set_propeller(out, kt, &wr);
    rc = 0;
done:
    free(wf);
    return rc;
}

/* The first state of the held-out run smoothed (EKF + RTS) from its own measurements with the
 * model trained without it and the identification's later-pass covariances, into x[VMM_NX]. */
static int smoothed_start(double *x, const vmm_ship *ship, const vmm_model *trained,
                          const vmm_identify_opts *o, const vmm_run *run, const char *name, vmm_err *err)
{
    vmm_system *sys = malloc(sizeof *sys);
    vmm_smoothed_run d;
    vmm_status st;
    int j;
    if (!sys) return vmm_err_set(err, "out of memory");
    if ((st = vmm_system_init(sys, ship, trained, o->thrust_source)) != VMM_OK) {
        free(sys);
        return vmm_err_set(err, "%s: the replay's smoothed start: %s", name, vmm_status_str(st));
    }
    if (vmm_smoothed_run_filter(&d, run, name, sys, &o->later, 0, o->acc_span, 0, err)) {
        free(sys);
        return vmm_err_prefix(err, "the replay's smoothed start");
    }
    for (j = 0; j < VMM_NX; j++) x[j] = (double)VMM_STATE_AT(d.x, 0)[j];
    vmm_smoothed_run_free(&d);
    free(sys);
    return 0;
}

int vmm_cmd_cv(int argc, char **argv)
{
    const char *ship_path = NULL, *out = NULL, *initial = NULL, *first = NULL, *later = NULL;
    const char *preset = "wide", *captive = NULL, *cap_ow = NULL;
    int rc = 1, reaction_k = 0, start_k = 0, nw = 24; /* nw: the width of the run names */
    double *xs = NULL;  /* [nruns*VMM_NX] the held-out runs' smoothed first states */
    vmm_run *sm = NULL; /* [nruns] with --refit-wake: the runs smoothed for the wake fit */
    vmm_ship fship;     /* a fold's ship (its wake refitted) */
    int refit_wake = 0;
    size_t nruns = 0, r, k;
    vmm_identify_opts o;
    vmm_ship ship;
    vmm_model init;
    vmm_err err = VMM_ERR_INIT;
    vmm_run *runs = NULL;
    const vmm_run **rp = NULL;
    const char **names = NULL, **tn = NULL;
    vmm_identify_result *res = NULL;
    vmm_captive *cap = NULL;
    cv_man *cm = NULL;
    double *rm = NULL, os_max = 0, osr_max = 0, turn_max = 0;
    size_t nos = 0, nosr = 0, nturn = 0, nrm = 0, nfailed = 0, nrep_failed = 0;

    vmm_identify_opts_default(&o);
    {
        const char *model = NULL, *filter_model = NULL;
        static const char *const presets[] = {"wide", "refine", "wpcc", "kvlcc2"};
        int xudot = -1, thrust_from_rev = 0, drop = 0, preset_k = 0;
        oem_cli q;
        opt_spec oem[OEM_OPTS_NSPEC];
        term_lists tl;
        const opt_spec spec[] = {
            {"--ship", OPT_STR, &ship_path, NULL, 0, 0, NULL},
            {"--out", OPT_STR, &out, NULL, 0, 0, NULL},
            {"--initial", OPT_STR, &initial, NULL, 0, 0, NULL},
            {"--first", OPT_STR, &first, NULL, 0, 0, NULL},
            {"--later", OPT_STR, &later, NULL, 0, 0, NULL},
            {"--covariances", OPT_CHOICE, &preset_k, NULL, 0, 0, "wide|refine|wpcc|kvlcc2"},
            {"--model", OPT_STR, &model, NULL, 0, 0, NULL},
            {"--filter-model", OPT_STR, &filter_model, NULL, 0, 0, NULL},
            {"--passes", OPT_INT, &o.passes, NULL, 1, VMM_IDENTIFY_PASSES_MAX, NULL},
            {"--xudot", OPT_CHOICE, &xudot, NULL, 0, 0, "physical|published"},
            {"--thrust-from-rev", OPT_FLAG, &thrust_from_rev, NULL, 0, 0, NULL},
            {"--drop-collinear", OPT_FLAG, &drop, NULL, 0, 0, NULL},
            {"--trim", OPT_REAL, &o.trim, NULL, 0, VMM_IDENTIFY_TRIM_MAX, NULL},
            {"--acc-span", OPT_REAL, &o.acc_span, NULL, 0, VMM_IDENTIFY_ACC_SPAN_MAX, NULL},
            {"--rudder-delay", OPT_REAL, &o.rudder_delay, NULL, 0, VMM_IDENTIFY_RUDDER_DELAY_MAX, NULL},
            {"--reaction", OPT_CHOICE, &reaction_k, NULL, 0, 0, "measured|none"},
            {"--captive", OPT_STR, &captive, NULL, 0, 0, NULL},
            {"--captive-open-water", OPT_STR, &cap_ow, NULL, 0, 0, NULL},
            {"--captive-weight", OPT_REAL, &o.captive_weight, NULL, VMM_IDENTIFY_CAPTIVE_WEIGHT_MIN,
             VMM_IDENTIFY_CAPTIVE_WEIGHT_MAX, NULL},
            {"--terms", OPT_LIST, &tl.terms, NULL, 0, 0, NULL},
            {"--add-terms", OPT_LIST, &tl.add, NULL, 0, 0, NULL},
            {"--threads", OPT_INT, &o.oem_threads, NULL, 1, VMM_IDENTIFY_THREADS_MAX, NULL},
            {"--run-weight", OPT_CHOICE, &o.run_weight, NULL, 0, 0, "samples|equal"},
            {"--refit-wake", OPT_FLAG, &refit_wake, NULL, 0, 0, NULL},
            {"--replay-start", OPT_CHOICE, &start_k, NULL, 0, 0, "first-row|smoothed"},
            OPT_END};
        const opt_spec *const tables[] = {spec, oem, NULL};
        oem_opts_table(oem, &q, &o);
        if (term_lists_alloc(&tl, "cv", argc, argv)) return 1;
        names = tl.pos.v; /* freed at the end, with the term options' values */
        rc = opts_parse("cv", vmm_help_cv, tables, argc, argv, 1, &tl.pos, 0);
        nruns = (size_t)tl.pos.n;
        if (rc || (rc = term_lists_apply(&tl, "cv", &o)) >= 0) {
            free(names);
            return rc == OPTS_HELP ? 0 : 2;
        }
        rc = 1;
        if (model && vmm_model_kind_parse(&o.kind, model) != VMM_OK) {
            free(names);
            return opts_usage("cv", "option --model '%s': expected lvmm, avmm, mavmm or custom", model);
        }
        if (filter_model && vmm_model_kind_parse(&o.filter_kind, filter_model) != VMM_OK) {
            free(names);
            return opts_usage("cv", "option --filter-model '%s': expected lvmm, avmm, mavmm or custom",
                              filter_model);
        }
        if (o.kind == VMM_CUSTOM && !o.free_terms) { /* as vmm identify */
            free(names);
            return opts_usage("cv", "--model custom needs --terms NAME,NAME,...");
        }
        if (!captive && (o.captive_weight > 0 || cap_ow)) { /* each would do nothing (the weight: > 0) */
            free(names);
            return opts_usage("cv", "%s needs --captive",
                              o.captive_weight > 0 ? "--captive-weight" : "--captive-open-water");
        }
        if (o.filter_kind == VMM_CUSTOM && o.kind != VMM_CUSTOM) {
            free(names);
            return opts_usage("cv",
                              "--filter-model custom needs --model custom (its --terms are the filter's)");
        }
        preset = presets[preset_k];
        if (xudot >= 0) o.xudot_sign = xudot == 0 ? VMM_XUDOT_PHYSICAL : VMM_XUDOT_PUBLISHED;
        if (thrust_from_rev) o.thrust_source = VMM_THRUST_FROM_REV;
        if (drop) o.drop_collinear = 1;
        {
            const int orc = oem_opts_apply("cv", &o, &q, captive != NULL, &err);
            if (orc >= 0) {
                free(names);
                return orc;
            }
        }
        if (vmm_identify_opts_check(&o, &err)) { /* the library's, before any file (never hit) */
            free(names);
            return opts_usage("cv", "%s", err.msg);
        }
        if (refit_wake && !thrust_from_rev) {
            free(names);
            return opts_usage("cv", "--refit-wake needs --thrust-from-rev (the wake acts through the "
                                    "propeller model's thrust)");
        }
    }
    if (!ship_path) {
        free(names);
        return opts_usage("cv", "--ship is required");
    }
    if (nruns < 2) {
        free(names);
        return opts_usage("cv", "at least two run files are needed");
    }
    if (out) { /* --out is no input (exit 2, as vmm identify's) and writable (exit 1), before the folds */
        const char **in = calloc(nruns + 6, sizeof *in);
        int same;
        if (!in) {
            vmm_err_set(&err, "out of memory");
            goto fail;
        }
        in[0] = ship_path;
        in[1] = initial;
        in[2] = first;
        in[3] = later;
        in[4] = captive;
        in[5] = cap_ow;
        for (r = 0; r < nruns; r++) in[6 + r] = names[r];
        same = vmm_check_output_not_input(out, in, nruns + 6, &err);
        free(in);
        if (same) {
            fprintf(stderr, "vmm cv: %s\n", err.msg);
            free(names);
            return 2;
        }
        if (vmm_ofile_check(out, &err)) goto fail;
    }

    if (vmm_ship_read(&ship, ship_path, &err)) goto fail;
    if (term_opts_check("cv", &ship, &o) >= 0) { /* before the folds: one usage message */
        rc = 2;
        goto cleanup;
    }
    if (vmm_identify_opts_ship_preset(&o, preset, &err)) goto fail;
    if (first && vmm_filter_settings_read(&o.first, first, &err)) goto fail;
    if (later && vmm_filter_settings_read(&o.later, later, &err)) goto fail;
    if (vmm_filter_settings_check(&o.first, &err) || vmm_filter_settings_check(&o.later, &err)) goto fail;
    if (initial) {
        if (vmm_params_read(&init, &ship, initial, &err)) goto fail;
        o.initial = &init;
    }
    if (captive) {
        cap = malloc(sizeof *cap);
        if (!cap) {
            vmm_err_set(&err, "out of memory");
            goto fail;
        }
        if (vmm_captive_read(cap, captive, &err)) goto fail;
        if (cap_ow && vmm_captive_open_water(cap, cap_ow, &err)) goto fail;
        o.captive = cap;
    }
    runs = calloc(nruns, sizeof *runs);
    rp = calloc(nruns, sizeof *rp);
    tn = calloc(nruns, sizeof *tn);
    cm = calloc(nruns, sizeof *cm);
    rm = calloc(nruns, sizeof *rm);
    xs = calloc(nruns * VMM_NX, sizeof *xs);
    res = malloc(sizeof *res);
    if (!runs || !rp || !tn || !cm || !rm || !xs || !res) {
        vmm_err_set(&err, "out of memory");
        goto fail;
    }
    vmm_identify_result_init(res);
    for (r = 0; r < nruns; r++) vmm_run_init(&runs[r]);
    for (r = 0; r < nruns; r++) {
        if (vmm_run_read(&runs[r], names[r], &err) || detect(&cm[r], &runs[r], names[r], &err)) goto fail;
        if (cm[r].zigzag)
            printf("# %s: zigzag measured %.2f/%.2f deg (rudder/trigger)%s\n", names[r],
                   fabs(cm[r].rudder_meas), cm[r].trigger_meas, cm[r].named ? ", the name's used" : "");
    }
    if (refit_wake) {
        if (!ship.has_propeller) {
            vmm_err_set(&err, "%s: --refit-wake needs a ship with a propeller model (kt0.., wake_c1_pos..)",
                        ship_path);
            goto fail;
        }
        if (!(sm = calloc(nruns, sizeof *sm))) {
            vmm_err_set(&err, "out of memory");
            goto fail;
        }
        for (r = 0; r < nruns; r++) vmm_run_init(&sm[r]);
        /* smoothed once: the semi-empirical LVMM of the ship does not depend on the fold */
        for (r = 0; r < nruns; r++)
            if (vmm_propeller_smooth_run(&sm[r], &ship, &runs[r], names[r], &err)) goto fail;
        printf("# the propeller wake refitted in every fold on its training runs (vmm propeller's fit, "
               "K_T of %s)\n",
               ship_path);
    }
    for (r = 0; r < nruns; r++) /* the name column as wide as the longest name: the header lines up */
        if (strlen(names[r]) > (size_t)nw) nw = (int)strlen(names[r]);
    printf("# %-*s %8s %6s %-12s %9s %9s %9s %9s %9s %9s %9s\n", nw, "held-out run", "rmse_m", "kind",
           "manoeuvre", "meas_1", "pred_1", "meas_2", "pred_2", "replay_1", "replay_2", "react_s");
    for (r = 0; r < nruns; r++) {
        vmm_metrics meas, closed, rep;
        char b[6][16], mf[64];
        double rmse;
        size_t nt = 0;
        const vmm_ship *fs = &ship;
        for (k = 0; k < nruns; k++)
            if (k != r) {
                rp[nt] = &runs[k];
                tn[nt++] = names[k];
            }
        if (refit_wake) {
            if (fold_ship(&fship, &ship, sm, names, nruns, r, &err)) goto fail;
            fs = &fship;
        }
        /* a fold that fails (its identification or the held-out run's smoothed start) is a
           result: reported on its row and on stderr, the other folds go on */
        if (vmm_identify(res, fs, rp, tn, nt, &o, &err) ||
            (start_k == 1 &&
             smoothed_start(VMM_STATE_AT(xs, r), fs, &res->model, &o, &runs[r], names[r], &err))) {
            printf("# %-24s failed: %s\n", names[r], err.msg);
            fprintf(stderr, "vmm cv: fold without %s failed: %s\n", names[r], err.msg);
            fflush(stdout);
            nfailed++;
            continue;
        }
        vmm_metrics_clear(&meas);
        if (cm[r].zigzag) {
            if (vmm_zigzag_metrics_track(&meas, &runs[r], cm[r].t_exec, cm[r].rudder_deg, cm[r].trigger_deg,
                                         &err))
                goto fail;
        } else if (vmm_turning_metrics_track(&meas, &runs[r], cm[r].t_exec, &err)) {
            goto fail;
        }
        if (predict_run(&rmse, &closed, &rep, fs, &res->model, o.thrust_source, &runs[r], names[r], &cm[r],
                        reaction_k == 0, start_k == 1 ? VMM_STATE_AT(xs, r) : NULL, &err))
            goto fail;
        if (isfinite(rmse)) rm[nrm++] = rmse;
        else nrep_failed++;
        if (cm[r].zigzag) {
            double e1 = fabs(closed.first_overshoot - meas.first_overshoot);
            double e2 = fabs(closed.second_overshoot - meas.second_overshoot);
            double f1 = fabs(rep.first_overshoot - meas.first_overshoot);
            double f2 = fabs(rep.second_overshoot - meas.second_overshoot);
            double e = isfinite(e1) && isfinite(e2) ? fmax(e1, e2) : INFINITY;
            double f = isfinite(f1) && isfinite(f2) ? fmax(f1, f2) : INFINITY;
            if (isfinite(meas.first_overshoot) && isfinite(meas.second_overshoot)) {
                if (e > os_max) os_max = e;
                if (f > osr_max) osr_max = f;
                nos++;
                nosr++;
            }
            printf("  %-*s %8.3f %6s %-12s %s %s %s %s %s %s %9.2f\n", nw, names[r], rmse, "zigzag",
                   man_field(mf, &cm[r]), cell(b[0], meas.first_overshoot),
                   cell(b[1], closed.first_overshoot), cell(b[2], meas.second_overshoot),
                   cell(b[3], closed.second_overshoot), cell(b[4], rep.first_overshoot),
                   cell(b[5], rep.second_overshoot), reaction_k == 0 ? cm[r].reaction : 0.0);
            note_unreached(names[r], 1, &meas, &closed, &rep, isfinite(rmse));
        } else {
            double e1 = fabs(closed.advance - meas.advance),
                   e2 = fabs(closed.tactical_diameter - meas.tactical_diameter);
            double e = isfinite(e1) && isfinite(e2) ? fmax(e1, e2) : INFINITY;
            /* as for a zigzag: only a recorded run that reaches both metrics has something to
               compare (a pull-out never turns by 180 deg); a prediction that misses one is an
               infinite error */
            if (isfinite(meas.advance) && isfinite(meas.tactical_diameter)) {
                if (e > turn_max) turn_max = e;
                nturn++;
            }
            printf("  %-*s %8.3f %6s %-12.0f %s %s %s %s %s %s\n", nw, names[r], rmse, "turn",
                   cm[r].rudder_deg, cell(b[0], meas.advance), cell(b[1], closed.advance),
                   cell(b[2], meas.tactical_diameter), cell(b[3], closed.tactical_diameter),
                   cell(b[4], rep.advance), cell(b[5], rep.tactical_diameter));
            note_unreached(names[r], 0, &meas, &closed, &rep, isfinite(rmse));
        }
        fflush(stdout);
    }
    printf("cv_folds %zu\ncv_folds_failed %zu\n", nruns, nfailed);
    if (nfailed)
        printf("# the metrics below are over the %zu of %zu folds that succeeded\n", nruns - nfailed, nruns);
    if (nrep_failed) /* the RMSE metrics are over fewer runs than the folds that succeeded */
        printf("# the position RMSE metrics below are over the %zu of %zu held-out runs whose replay "
               "succeeded (%zu failed: said on stderr)\n",
               nrm, nrm + nrep_failed, nrep_failed);
    if (nrm) {
        double mx = 0;
        for (k = 0; k < nrm; k++) mx = fmax(mx, rm[k]);
        printf("cv_position_rmse_median_m %.4f\n", median(rm, nrm));
        printf("cv_position_rmse_max_m %.4f\n", mx);
    } else {
        printf("cv_position_rmse_median_m nan\n");
    }
    if (nos) printf("cv_overshoot_max_error_deg %.4f\n", os_max);
    if (nosr) printf("cv_overshoot_replay_max_error_deg %.4f\n", osr_max);
    if (nturn) printf("cv_turn_max_error_m %.4f\n", turn_max);
    if (out) {
        for (k = 0; k < nruns; k++) {
            rp[k] = &runs[k];
            tn[k] = names[k];
        }
        if (refit_wake && fold_ship(&fship, &ship, sm, names, nruns, nruns, &err)) goto fail;
        if (vmm_identify(res, refit_wake ? &fship : &ship, rp, tn, nruns, &o, &err)) goto fail;
        if (vmm_params_write(&res->model, out, &err)) goto fail;
    }
    if (nfailed) {
        fprintf(stderr, "vmm cv: %zu of %zu folds failed (their errors above); exit status 1\n", nfailed,
                nruns);
        rc = 1;
    } else {
        rc = 0;
    }
    goto cleanup;
fail:
    fprintf(stderr, "vmm cv: %s\n", err.msg);
    rc = 1;
cleanup:
    if (runs)
        for (r = 0; r < nruns; r++) vmm_run_free(&runs[r]);
    if (sm)
        for (r = 0; r < nruns; r++) vmm_run_free(&sm[r]);
    free(sm);
    if (res) vmm_identify_result_free(res);
    free(res);
    free(runs);
    free(rp);
    free(tn);
    free(cm);
    free(rm);
    free(xs);
    free(cap);
    free(names);
    return rc;
}
