/*
 * filter.c -- the whole-run EKF + RTS pipeline of vmm/host/filter.h (method.md sec. 7, 8).
 */
#include "vmm/host/filter.h"
#include "vmm/host/num.h"
#include "vmm/host/series.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/fixlag.h"
#include "vmm/rts.h"

void vmm_filter_settings_default(vmm_filter_settings *s)
{
    s->q_u = 0.003;
    s->q_v = 0.003;
    s->q_r = 0.0019;
    s->e_pos = 0.05;
    s->e_psi = 0.5;
    s->h = 0.0;
    s->gate = 0.0;
    s->rk4 = 0;
    s->forward_only = 0;
    s->n_init = 5;
    s->p0 = VMM_P0_DATA;
    s->keep_cov = 0;
    s->keep_pred = 0;
    s->acc_span = 0.0;
}

int vmm_filter_settings_check(const vmm_filter_settings *s, vmm_err *err)
{
    if (!(s->q_u >= 0) || !isfinite(s->q_u))
        return vmm_err_set(err, "field 'q_u': must be a finite value >= 0");
    if (!(s->q_v >= 0) || !isfinite(s->q_v))
        return vmm_err_set(err, "field 'q_v': must be a finite value >= 0");
    if (!(s->q_r >= 0) || !isfinite(s->q_r))
        return vmm_err_set(err, "field 'q_r': must be a finite value >= 0");
    if (!(s->e_pos > 0) || !isfinite(s->e_pos))
        return vmm_err_set(err, "field 'e_pos': must be a finite value > 0");
    if (!(s->e_psi > 0) || !isfinite(s->e_psi))
        return vmm_err_set(err, "field 'e_psi': must be a finite value > 0");
    if (!isfinite(s->h)) return vmm_err_set(err, "field 'h': must be finite (<= 0: median dt)");
    if (!isfinite(s->gate)) return vmm_err_set(err, "field 'gate': must be finite (<= 0: off)");
    if (s->n_init < 1) return vmm_err_set(err, "field 'n_init': must be >= 1");
    if (!isfinite(s->acc_span))
        return vmm_err_set(err, "field 'acc_span': must be finite (<= 0: adjacent samples)");
    return 0;
}

/* The settings a file may name, in the order of the "known:" list of messages. */
static const char *const setting_names[] = {"q_u",  "q_v", "q_r",          "e_pos",  "e_psi", "h",
                                            "gate", "rk4", "forward_only", "n_init", "p0"};
#define NSETTING (sizeof setting_names / sizeof setting_names[0])
#define SQ       120 /* quoted token buffer */

static int set_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\v' || c == '\f';
}

/* Sets setting k of s from the token v[0..vn); -1 with err naming name:line:col. */
static int setting_apply(vmm_filter_settings *s, size_t k, const char *v, size_t vn, const char *name,
                         size_t line, size_t col, vmm_err *err)
{
    const char *field = setting_names[k], *why = "not a number";
    char q[SQ];
    double x;
    if (!strcmp(field, "p0")) {
        if (vn == 6 && !memcmp(v, "method", 6)) s->p0 = VMM_P0_METHOD;
        else if (vn == 4 && !memcmp(v, "data", 4)) s->p0 = VMM_P0_DATA;
        else {
            vmm_quote(q, sizeof q, v, vn);
            return vmm_err_set(err, "%s:%zu:%zu: field 'p0': '%s' is not 'method' or 'data'", name, line, col,
                               q);
        }
        return 0;
    }
    if (vmm_parse_number(&x, v, vn, 0, &why)) {
        vmm_quote(q, sizeof q, v, vn);
        return vmm_err_set(err, "%s:%zu:%zu: field '%s': %s: '%s' (a finite number is required)", name, line,
                           col, field, why, q);
    }
    switch (k) {
    case 0: s->q_u = x; break;
    case 1: s->q_v = x; break;
    case 2: s->q_r = x; break;
    case 3: s->e_pos = x; break;
    case 4: s->e_psi = x; break;
    case 5: s->h = x; break;
    case 6: s->gate = x; break;
    case 7: s->rk4 = x != 0; break;
    case 8: s->forward_only = x != 0; break;
    default:
        if (x != floor(x) || x < 1 || x > 1e6)
            return vmm_err_set(err, "%s:%zu:%zu: field 'n_init': must be a whole number from 1 to 1000000",
                               name, line, col);
        s->n_init = (int)x;
        break;
    }
    return 0;
}

int vmm_filter_settings_parse(vmm_filter_settings *s, const char *text, size_t len, const char *name,
                              vmm_err *err)
{
    vmm_filter_settings t;
    size_t seen[NSETTING], line = 0, k;
    const char *p = text, *end = text ? text + len : text;
    char q[SQ];
    if (!name) name = "<memory>";
    if (!s) return vmm_err_set(err, "%s: no settings given", name);
    t = *s;
    memset(seen, 0, sizeof seen);
    while (p < end) {
        /* a line ends at LF, CR LF or a lone CR */
        const char *ls = p, *le = p, *ce, *c;
        while (le < end && *le != '\n' && *le != '\r') le++;
        p = le;
        if (p < end && *p == '\r') p++;
        if (p < end && *p == '\n' && (p == le || p[-1] == '\r')) p++;
        line++;
        ce = memchr(ls, '#', (size_t)(le - ls));
        if (!ce) ce = le;
        if ((c = memchr(ls, '\0', (size_t)(ce - ls))) != NULL)
            return vmm_err_set(err, "%s:%zu:%zu: NUL byte in the text (binary file?)", name, line,
                               (size_t)(c - ls) + 1);
        c = ls;
        for (;;) {
            const char *nb, *vb;
            size_t nn, vn;
            while (c < ce && set_blank(*c)) c++;
            if (c >= ce) break;
            nb = c;
            while (c < ce && !set_blank(*c)) c++;
            nn = (size_t)(c - nb);
            for (k = 0; k < NSETTING; k++)
                if (strlen(setting_names[k]) == nn && !memcmp(setting_names[k], nb, nn)) break;
            if (k == NSETTING) {
                vmm_quote(q, sizeof q, nb, nn);
                return vmm_err_set(
                    err,
                    "%s:%zu:%zu: field '%s': unknown setting (known: q_u q_v q_r e_pos e_psi h "
                    "gate rk4 forward_only n_init p0)",
                    name, line, (size_t)(nb - ls) + 1, q);
            }
            if (seen[k])
                return vmm_err_set(err, "%s:%zu:%zu: field '%s': duplicate (first given on line %zu)", name,
                                   line, (size_t)(nb - ls) + 1, setting_names[k], seen[k]);
            while (c < ce && set_blank(*c)) c++;
            if (c >= ce)
                return vmm_err_set(err, "%s:%zu:%zu: field '%s': value missing (expected 'name value' pairs)",
                                   name, line, (size_t)(nb - ls) + 1, setting_names[k]);
            vb = c;
            while (c < ce && !set_blank(*c)) c++;
            vn = (size_t)(c - vb);
            if (setting_apply(&t, k, vb, vn, name, line, (size_t)(vb - ls) + 1, err)) return -1;
            seen[k] = line;
        }
    }
    if (vmm_filter_settings_check(&t, err)) {
        for (k = 0; k < NSETTING; k++)
            if (seen[k] && !strncmp(err->msg, "field '", 7) &&
                !strncmp(err->msg + 7, setting_names[k], strlen(setting_names[k])) &&
                err->msg[7 + strlen(setting_names[k])] == '\'')
                return vmm_err_prefix(err, "%s:%zu", name, seen[k]);
        return vmm_err_prefix(err, "%s", name);
    }
    *s = t;
    return 0;
}

int vmm_filter_settings_read(vmm_filter_settings *s, const char *path, vmm_err *err)
{
    char *text;
    size_t len;
    int rc;
    if (vmm_read_file(&text, &len, path, err)) return -1;
    rc = vmm_filter_settings_parse(s, text, len, path, err);
    free(text);
    return rc;
}

void vmm_filter_covariances(vmm_real *Q, vmm_real *R, vmm_real *P0, const vmm_filter_settings *s, double h)
{
    /* the core computes them (firmware uses the same function); invalid settings give zeros,
       which vmm_ekf_init then refuses as not positive definite */
    if (vmm_ekf_method_covariances(Q, R, P0, (vmm_real)s->q_u, (vmm_real)s->q_v, (vmm_real)s->q_r,
                                   (vmm_real)s->e_pos, (vmm_real)s->e_psi, (vmm_real)h) != VMM_OK) {
        int i;
        for (i = 0; i < 9; i++) Q[i] = R[i] = 0;
        for (i = 0; i < VMM_NX * VMM_NX; i++) P0[i] = 0;
    }
}

int vmm_filter_initial_state(vmm_real *x, double *cov, const double *t, const double *z, size_t n, int n_init,
                             const vmm_real *R, vmm_err *err)
{
    size_t i, m = 0, lim = n < (size_t)n_init ? n : (size_t)n_init;
    double tm = 0, xm = 0, ym = 0, pm = 0, stt = 0, sx = 0, sy = 0, sp = 0, psi0 = 0;
    double bx, by, br, d, cp, sn;
    if (lim < 2) lim = 2;
    /* pass 1: means over the first lim complete samples */
    for (i = 0; i < n && m < lim; i++) {
        const double *zi = z + 3 * i;
        if (!isfinite(zi[0]) || !isfinite(zi[1]) || !isfinite(zi[2])) continue;
        if (m == 0) psi0 = zi[2];
        tm += t[i];
        xm += zi[0];
        ym += zi[1];
        pm += psi0 + vmm_wrap_pi(zi[2] - psi0);
        m++;
    }
    if (m < 2) return vmm_err_set(err, "fewer than two samples with x0, y0 and psi: no initial state");
    tm /= (double)m;
    xm /= (double)m;
    ym /= (double)m;
    pm /= (double)m;
    /* pass 2: least-squares slopes over the same samples */
    {
        size_t j = 0;
        for (i = 0; i < n && j < m; i++) {
            const double *zi = z + 3 * i;
            double dt;
            if (!isfinite(zi[0]) || !isfinite(zi[1]) || !isfinite(zi[2])) continue;
            dt = t[i] - tm;
            stt += dt * dt;
            sx += dt * (zi[0] - xm);
            sy += dt * (zi[1] - ym);
            sp += dt * (psi0 + vmm_wrap_pi(zi[2] - psi0) - pm);
            j++;
        }
    }
    if (!(stt > 0)) return vmm_err_set(err, "initial samples have no time spread");
    bx = sx / stt;
    by = sy / stt;
    br = sp / stt;
    d = t[0] - tm;
    x[VMM_X0] = (vmm_real)(xm + bx * d);
    x[VMM_Y0] = (vmm_real)(ym + by * d);
    x[VMM_PSI] = (vmm_real)(pm + br * d);
    cp = cos((double)x[VMM_PSI]);
    sn = sin((double)x[VMM_PSI]);
    x[VMM_U] = (vmm_real)(bx * cp + by * sn);
    x[VMM_V] = (vmm_real)(-bx * sn + by * cp);
    x[VMM_R] = (vmm_real)br;
    if (cov) {
        /* per axis with variance s2: var(intercept at t0) = s2 (1/m + d^2/stt),
           var(slope) = s2/stt, cov(intercept, slope) = s2 d/stt; the earth velocity is
           rotated to body axes (the heading error's effect on the rotation neglected) */
        const double sx2 = (double)R[0], sy2 = (double)R[4], sp2 = (double)R[8];
        const double ai = 1.0 / (double)m + d * d / stt, as = 1.0 / stt, ac = d / stt;
        for (i = 0; i < VMM_NX * VMM_NX; i++) cov[i] = 0;
        cov[VMM_IJ(VMM_X0, VMM_X0)] = sx2 * ai;
        cov[VMM_IJ(VMM_Y0, VMM_Y0)] = sy2 * ai;
        cov[VMM_IJ(VMM_PSI, VMM_PSI)] = sp2 * ai;
        cov[VMM_IJ(VMM_U, VMM_U)] = as * (sx2 * cp * cp + sy2 * sn * sn);
        cov[VMM_IJ(VMM_V, VMM_V)] = as * (sx2 * sn * sn + sy2 * cp * cp);
        cov[VMM_IJ(VMM_R, VMM_R)] = sp2 * as;
        cov[VMM_IJ(VMM_U, VMM_V)] = cov[VMM_IJ(VMM_V, VMM_U)] = as * (sy2 - sx2) * cp * sn;
        /* x0 with u, v; y0 with u, v; psi with r */
        cov[VMM_IJ(VMM_X0, VMM_U)] = cov[VMM_IJ(VMM_U, VMM_X0)] = sx2 * ac * cp;
        cov[VMM_IJ(VMM_X0, VMM_V)] = cov[VMM_IJ(VMM_V, VMM_X0)] = -sx2 * ac * sn;
        cov[VMM_IJ(VMM_Y0, VMM_U)] = cov[VMM_IJ(VMM_U, VMM_Y0)] = sy2 * ac * sn;
        cov[VMM_IJ(VMM_Y0, VMM_V)] = cov[VMM_IJ(VMM_V, VMM_Y0)] = sy2 * ac * cp;
        cov[VMM_IJ(VMM_PSI, VMM_R)] = cov[VMM_IJ(VMM_R, VMM_PSI)] = sp2 * ac;
    }
    return 0;
}

int vmm_filter_start(vmm_ekf *ekf, const double *t, const double *z, size_t n, const vmm_filter_settings *s,
                     double h, vmm_err *err)
{
    vmm_real Q[VMM_NV * VMM_NV], R[VMM_NY * VMM_NY], P0[VMM_NX * VMM_NX], x0[VMM_NX];
    double cov0[VMM_NX * VMM_NX];
    vmm_status st;
    size_t i, j;
    vmm_filter_covariances(Q, R, P0, s, h);
    if (vmm_filter_initial_state(x0, cov0, t, z, n, s->n_init, R, err)) return -1;
    /* VMM_P0_DATA: the estimate's covariance plus Q on the velocity diagonal */
    if (s->p0 == VMM_P0_DATA)
        for (i = 0; i < VMM_NX; i++)
            for (j = 0; j < VMM_NX; j++)
                P0[VMM_IJ(i, j)] =
                    (vmm_real)cov0[VMM_IJ(i, j)] + (i == j && i >= VMM_U ? P0[VMM_IJ(i, j)] : 0);
    st = vmm_ekf_init(ekf, x0, P0, Q, R);
    if (st != VMM_OK)
        return vmm_err_set(err, "filter initialisation: %s (check the settings)", vmm_status_str(st));
    ekf->gate = (vmm_real)s->gate;
    ekf->prop = s->rk4 ? VMM_EKF_RK4 : VMM_EKF_EULER;
    return 0;
}

void vmm_filter_result_init(vmm_filter_result *res)
{
    memset(res, 0, sizeof *res);
    res->nis_mean = NAN;
    res->rows_mean = NAN;
}

void vmm_filter_result_free(vmm_filter_result *res)
{
    if (!res) return;
    free(res->t);
    free(res->x);
    free(res->Pdiag);
    free(res->Pup);
    free(res->acc);
    free(res->nis);
    free(res->status);
    vmm_filter_result_init(res);
}

static int alloc_result(vmm_filter_result *res, size_t n, int with_cov)
{
    res->n = n;
    res->t = malloc(n * sizeof *res->t);
    res->x = malloc(n * VMM_NX * sizeof *res->x);
    res->acc = malloc(n * VMM_NV * sizeof *res->acc);
    res->nis = malloc(n * sizeof *res->nis);
    res->status = calloc(n, 1);
    if (!res->t || !res->x || !res->acc || !res->nis || !res->status) return -1;
    if (with_cov) {
        res->Pdiag = malloc(n * VMM_NX * sizeof *res->Pdiag);
        res->Pup = malloc(n * VMM_NP * sizeof *res->Pup);
        if (!res->Pdiag || !res->Pup) return -1;
    }
    return 0;
}

/* Packing and unpacking run for every sample (twice each with keep_pred): unrolled into
 * straight copies (GCC and clang), a third of the instructions of the loops. */
static void pack6(vmm_real *u, const vmm_real *P)
{
    size_t i, j, q = 0;
#pragma GCC unroll 6
    for (i = 0; i < VMM_NX; i++)
#pragma GCC unroll 6
        for (j = i; j < VMM_NX; j++) u[q++] = P[VMM_IJ(i, j)];
}

static void unpack6(vmm_real *P, const vmm_real *u)
{
    size_t i, j, q = 0;
#pragma GCC unroll 6
    for (i = 0; i < VMM_NX; i++)
#pragma GCC unroll 6
        for (j = i; j < VMM_NX; j++) P[VMM_IJ(i, j)] = P[VMM_IJ(j, i)] = u[q++];
}

int vmm_filter_cov(vmm_real *P, const vmm_filter_result *res, size_t k)
{
    if (!res->Pup || k >= res->n) return -1;
    unpack6(P, VMM_PACKED_AT(res->Pup, k));
    return 0;
}

static void diag6(vmm_real *d, const vmm_real *P)
{
    size_t i;
    for (i = 0; i < VMM_NX; i++) d[i] = P[VMM_IJ(i, i)];
}

int vmm_filter_accelerations(vmm_filter_result *res, double span)
{
    size_t n = res->n, i, j;
    double *v = malloc(n * VMM_NV * sizeof *v);
    if (!v) return -1;
    for (i = 0; i < n; i++)
        for (j = 0; j < VMM_NV; j++) VMM_ACC_AT(v, i)[j] = (double)VMM_STATE_AT(res->x, i)[VMM_U + j];
    vmm_diff_span_m(res->acc, VMM_NV, v, VMM_NV, VMM_NV, res->t, n, span);
    free(v);
    return 0;
}

/* The divergence check of a whole run (vmm_ekf's max_speed): DIVERGED_FACTOR times the run's
 * largest measured speed, the position change over DIVERGED_SPAN s (or the whole run, if
 * shorter) divided by its time, so that a position noise of e_pos moves it by about
 * e_pos / DIVERGED_SPAN. A filter that tracks the run stays near its measured speed; a
 * diverging model's prediction leaves it within a few steps. 0 (off) when no two samples
 * have positions. */
#define DIVERGED_FACTOR 5.0
#define DIVERGED_SPAN   1.0

static double measured_speed_max(const double *t, const double *z, size_t n)
{
    size_t i, j = 0;
    double vmax = 0, span = DIVERGED_SPAN;
    if (n < 2) return 0;
    if (t[n - 1] - t[0] < span) span = t[n - 1] - t[0];
    for (i = 0; i < n; i++) {
        const double *zi = z + 3 * i, *zj;
        double dt, v;
        if (j <= i) j = i + 1;
        while (j < n && t[j] - t[i] < span) j++;
        if (j >= n) break;
        zj = z + 3 * j;
        dt = t[j] - t[i];
        if (!isfinite(zi[0]) || !isfinite(zi[1]) || !isfinite(zj[0]) || !isfinite(zj[1]) || !(dt > 0))
            continue;
        v = hypot(zj[0] - zi[0], zj[1] - zi[1]) / dt;
        if (v > vmax) vmax = v;
    }
    return vmax;
}

/* The error of a failed filter step at sample k: what failed, the state it failed on, and why
 * that usually happens. A filter step fails on good data when the model's prediction runs
 * away from the measurements (a diverging or wrongly identified model): the state grows
 * implausible and the covariance loses positive definiteness. */
static void step_failed(vmm_err *err, size_t k, double tk, const char *step, vmm_status st, const vmm_real *x,
                        double max_speed)
{
    char why[400];
    const char *cause =
        st == VMM_EDIVERGED ? why
        : st == VMM_ENOTPD || st == VMM_ENONFINITE || st == VMM_ESINGULAR
            ? "the filter model diverged: its prediction left the measured track and became implausible, so "
              "the "
              "covariance is no longer positive definite. Check the model (parameters identified from other "
              "runs, a model that is unstable here; identify again, e.g. with --drop-collinear) or give the "
              "filter more process noise (settings q_u q_v q_r)"
        : st == VMM_ESPEED ? "the estimated speed fell below the prime-system minimum: the filter model "
                             "diverged (it predicts "
                             "the ship stopping), or the run does not start at speed"
                           : "the filter could not continue with this model";
    snprintf(why, sizeof why,
             "the filter model diverged: its prediction from this state runs faster than %.3g m/s (%g times "
             "the run's largest measured speed). Check the model (parameters identified from other runs, a "
             "model that is unstable here; identify again, e.g. with --drop-collinear) or give the filter "
             "more process noise (settings q_u q_v q_r)",
             max_speed, DIVERGED_FACTOR);
    vmm_err_set_sample(err, k,
                       "sample %zu (t = %g): filter %s failed: %s; state x0 %.6g m, y0 %.6g m, psi %.6g "
                       "rad, u %.6g m/s, v %.6g m/s, r %.6g rad/s; %s",
                       k, tk, step, vmm_status_str(st), (double)x[VMM_X0], (double)x[VMM_Y0],
                       (double)x[VMM_PSI], (double)x[VMM_U], (double)x[VMM_V], (double)x[VMM_R], cause);
}

/* One forward step of sample k (shared by the whole-run and the streaming filter): the
 * prediction from k - 1 over dt = t[k] - t[k-1] (its time tk) with the controls c_prev (k > 0;
 * A_out[36] may be NULL; xp_out[6], Pp_out[36], may be NULL, receive the prediction), then the update with z[3] (NaN = missing element). Status, NIS and the accepted
 * updates' sums; -1 with err naming the sample on a failed step. */
static int forward_step(vmm_ekf *ekf, unsigned char *status, double *nis, double *nis_sum, double *rows_sum,
                        size_t k, double tk, vmm_real dt, const double *z, const vmm_controls *c_prev,
                        vmm_dynamics_fn f, const void *ctx, vmm_real *A_out, vmm_real *xp_out,
                        vmm_real *Pp_out, vmm_err *err)
{
    vmm_real zk[3];
    unsigned mask = 0;
    vmm_status st;
    size_t i;
    for (i = 0; i < 3; i++) {
        double v = z[i];
        zk[i] = (vmm_real)(isfinite(v) ? v : 0.0);
        if (isfinite(v)) mask |= 1u << i;
    }
    if (k) {
        /* prediction and update in one step (the same arithmetic as the two calls, without the
           copies between them); the filter is untouched by a step that fails */
        st = vmm_ekf_step_keep(ekf, f, ctx, c_prev, dt, zk, mask, A_out, xp_out, Pp_out);
        if (st != VMM_OK && st != VMM_EREJECTED) {
            /* which half failed: the prediction again, on a copy */
            vmm_ekf e = *ekf;
            vmm_status sp = vmm_ekf_predict(&e, f, ctx, c_prev, dt, NULL);
            if (sp != VMM_OK) step_failed(err, k, tk, "prediction", sp, ekf->x, (double)ekf->max_speed);
            else step_failed(err, k, tk, "measurement update", st, e.x, (double)e.max_speed);
            return -1;
        }
    } else {
        st = vmm_ekf_update(ekf, zk, mask);
    }
    *nis = NAN;
    if (st == VMM_OK && mask) {
        *status = 0;
        *nis = (double)ekf->nis;
        *nis_sum += (double)ekf->nis;
        *rows_sum += ekf->rows;
    } else if (st == VMM_OK) {
        *status = 2;
    } else if (st == VMM_EREJECTED) {
        *status = 1;
    } else {
        step_failed(err, k, tk, "measurement update", st, ekf->x, (double)ekf->max_speed);
        return -1;
    }
    return 0;
}

int vmm_filter_run(vmm_filter_result *res, const double *t, const double *z, const vmm_controls *c, size_t n,
                   vmm_dynamics_fn f, const void *ctx, const vmm_filter_settings *s, vmm_err *err)
{
    double h, nis_sum = 0, rows_sum = 0;
    vmm_ekf ekf;
    vmm_status st;
    size_t k, i;
    vmm_real *xp = NULL, *Ppk = NULL, *Ak = NULL;
    int keep;

    vmm_filter_result_init(res);
    if (vmm_filter_settings_check(s, err)) return -1;
    if (n < 2) return vmm_err_set(err, "need at least 2 samples, have %zu", n);
    if (vmm_check_times(t, n, err)) return -1;
    for (k = 0; k < n; k++)
        if (!isfinite(c[k].delta) || !isfinite(c[k].thrust) || !isfinite(c[k].rev))
            return vmm_err_set_sample(err, k, "sample %zu (t = %g): control %s is not finite", k, t[k],
                                      !isfinite(c[k].delta)    ? "delta"
                                      : !isfinite(c[k].thrust) ? "thrust"
                                                               : "rev");
    h = s->h > 0 ? s->h : vmm_median_dt(t, n);
    if (vmm_filter_start(&ekf, t, z, n, s, h, err)) return -1;
    ekf.max_speed = (vmm_real)(DIVERGED_FACTOR * measured_speed_max(t, z, n));

    if (alloc_result(res, n, 1)) goto nomem;
    res->h = h;
    memcpy(res->t, t, n * sizeof *t);
    keep = s->keep_pred && !s->forward_only;
    if (keep) {
        /* the prediction of each sample k >= 1 from k - 1 (the smoother's x-, P-, A) */
        xp = malloc(n * VMM_NX * sizeof *xp);
        Ppk = malloc(n * VMM_NP * sizeof *Ppk);
        Ak = malloc(n * VMM_NX * VMM_NX * sizeof *Ak);
        if (!xp || !Ppk || !Ak) goto nomem;
    }
    /* forward: x and the packed P of each filtered sample, all the smoother needs (and, with
       keep_pred, the predictions) */
    for (k = 0; k < n; k++) {
        vmm_real Pp[VMM_NX * VMM_NX];
        if (forward_step(&ekf, &res->status[k], &res->nis[k], &nis_sum, &rows_sum, k, t[k],
                         k ? (vmm_real)(t[k] - t[k - 1]) : 0, z + 3 * k, k ? &c[k - 1] : NULL, f, ctx,
                         keep && k ? Ak + k * VMM_NX * VMM_NX : NULL, keep && k ? VMM_STATE_AT(xp, k) : NULL,
                         keep && k ? Pp : NULL, err))
            goto fail;
        if (keep && k) pack6(VMM_PACKED_AT(Ppk, k), Pp);
        memcpy(VMM_STATE_AT(res->x, k), ekf.x, sizeof ekf.x);
        pack6(VMM_PACKED_AT(res->Pup, k), ekf.P);
        /* (the smoother writes the variances of every sample but the last) */
        if (s->forward_only || k == n - 1) diag6(VMM_STATE_AT(res->Pdiag, k), ekf.P);
    }
    res->n_accepted = ekf.n_accepted;
    res->n_rejected = ekf.n_rejected;
    res->n_predict_only = ekf.n_predict_only;
    if (ekf.n_accepted) {
        res->nis_mean = nis_sum / (double)ekf.n_accepted;
        res->rows_mean = rows_sum / (double)ekf.n_accepted;
    }
    if (!s->forward_only) {
        /* backward, in place: the prediction of k + 1 and its transition, kept by the forward
           pass (keep_pred) or recomputed from the filtered x, P of k with the same function and
           inputs as the forward pass (so the same bits), then one RTS step; the smoothed
           covariance of k + 1 is carried */
        vmm_real Ps1[VMM_NX * VMM_NX], Ps[VMM_NX * VMM_NX], Pf[VMM_NX * VMM_NX], A[VMM_NX * VMM_NX];
        vmm_real xs[VMM_NX];
        vmm_ekf e = ekf;
        unpack6(Ps1, VMM_PACKED_AT(res->Pup, n - 1));
        for (k = n - 1; k-- > 0;) {
            unpack6(Pf, VMM_PACKED_AT(res->Pup, k));
            if (keep) {
                unpack6(e.P, VMM_PACKED_AT(Ppk, k + 1));
                st = vmm_rts_step(xs, Ps, NULL, VMM_STATE_AT(res->x, k), Pf, VMM_STATE_AT(xp, k + 1), e.P,
                                  Ak + (k + 1) * VMM_NX * VMM_NX, VMM_STATE_AT(res->x, k + 1), Ps1);
            } else {
                for (i = 0; i < VMM_NX; i++) e.x[i] = VMM_STATE_AT(res->x, k)[i];
                for (i = 0; i < VMM_NX * VMM_NX; i++) e.P[i] = Pf[i];
                st = vmm_ekf_predict(&e, f, ctx, &c[k], (vmm_real)(t[k + 1] - t[k]), A);
                if (st == VMM_OK)
                    st = vmm_rts_step(xs, Ps, NULL, VMM_STATE_AT(res->x, k), Pf, e.x, e.P, A,
                                      VMM_STATE_AT(res->x, k + 1), Ps1);
            }
            if (st != VMM_OK) {
                vmm_err_set_sample(err, k, "sample %zu (t = %g): smoother step failed: %s", k, t[k],
                                   vmm_status_str(st));
                goto fail;
            }
            memcpy(VMM_STATE_AT(res->x, k), xs, sizeof xs);
            if (s->keep_cov) pack6(VMM_PACKED_AT(res->Pup, k), Ps); /* else nobody reads it again */
            diag6(VMM_STATE_AT(res->Pdiag, k), Ps);
            memcpy(Ps1, Ps, sizeof Ps);
        }
    }
    free(xp);
    free(Ppk);
    free(Ak);
    xp = Ppk = Ak = NULL;
    if (!s->keep_cov) {
        free(res->Pup);
        res->Pup = NULL;
    }
    if (vmm_filter_accelerations(res, s->acc_span > 0 ? s->acc_span : 0)) goto nomem;
    return 0;
nomem:
    vmm_err_set(err, "out of memory for %zu samples", n);
fail:
    free(xp);
    free(Ppk);
    free(Ak);
    vmm_filter_result_free(res);
    return -1;
}

int vmm_filter_output(vmm_run *out, const vmm_filter_result *res, const vmm_run *in, vmm_err *err)
{
    static const char *const names[] = {"time",  "x0",    "y0",    "psi",   "u",    "v",
                                        "r",     "u_dot", "v_dot", "r_dot", "P_x0", "P_y0",
                                        "P_psi", "P_u",   "P_v",   "P_r",   "nis"};
    static const char *const pass[] = {"delta", "thrust", "rev"};
    int pc[3] = {-1, -1, -1}, oc[3] = {-1, -1, -1};
    size_t i, j, nb = sizeof names / sizeof names[0];
    double *row;
    vmm_run_init(out);
    for (i = 0; i < nb; i++)
        if (vmm_run_add_col(out, names[i]) < 0) goto nomem;
    for (j = 0; j < 3; j++)
        if (in && (pc[j] = vmm_run_col(in, pass[j])) >= 0)
            if ((oc[j] = vmm_run_add_col(out, pass[j])) < 0) goto nomem;
    row = malloc(out->ncol * sizeof *row);
    if (!row) goto nomem;
    for (i = 0; i < res->n; i++) {
        row[0] = res->t[i];
        for (j = 0; j < VMM_NX; j++) row[1 + j] = (double)VMM_STATE_AT(res->x, i)[j];
        for (j = 0; j < VMM_NV; j++) row[1 + VMM_NX + j] = VMM_ACC_AT(res->acc, i)[j];
        for (j = 0; j < VMM_NX; j++)
            row[1 + VMM_NX + VMM_NV + j] = res->Pdiag ? (double)VMM_STATE_AT(res->Pdiag, i)[j] : NAN;
        row[1 + 2 * VMM_NX + VMM_NV] = res->nis ? res->nis[i] : NAN;
        for (j = 0; j < 3; j++)
            if (oc[j] >= 0) row[oc[j]] = i < in->n ? VMM_RUN_AT(in, i, pc[j]) : NAN;
        if (vmm_run_append(out, row)) {
            free(row);
            goto nomem;
        }
    }
    free(row);
    return 0;
nomem:
    vmm_run_free(out);
    return vmm_err_set(err, "out of memory building the output run");
}

/* ---- streaming: the fixed-lag smoother ---- */

/* What the output of a window sample needs besides its state (a ring parallel to the
 * fixed-lag window's slots, the same index). */
typedef struct stream_meta {
    size_t k;
    double t, nis, extra[3];
    unsigned char status;
} stream_meta;

struct vmm_filter_stream {
    vmm_filter_settings s;
    double lag, h;
    vmm_dynamics_fn f;
    const void *ctx;
    vmm_filter_emit_fn emit;
    void *user;
    int started, dead;
    /* the first samples, until the start (initial state and h) */
    size_t nbuf, nbuf_complete;
    double tb[VMM_FILTER_STREAM_START], zb[3 * VMM_FILTER_STREAM_START], xb[3 * VMM_FILTER_STREAM_START];
    vmm_controls cb[VMM_FILTER_STREAM_START];
    /* the filter */
    vmm_ekf ekf;
    size_t k;      /* samples filtered */
    double t_last; /* time of the last sample pushed */
    vmm_controls c_last;
    double nis_sum, rows_sum;
    /* the window */
    vmm_fixlag fl;
    vmm_fixlag_slot *slots;
    stream_meta *meta;
    size_t peak;
    /* the last three smoothed samples, for the central-difference accelerations */
    vmm_filter_out acc_q[3];
    size_t nsm; /* smoothed samples so far */
};

vmm_filter_stream *vmm_filter_stream_new(const vmm_filter_settings *s, double lag, vmm_dynamics_fn f,
                                         const void *ctx, vmm_filter_emit_fn emit, void *user, vmm_err *err)
{
    vmm_filter_stream *fs;
    if (!s || !f || !emit) {
        vmm_err_set(err, "filter stream: no settings, model or output given");
        return NULL;
    }
    if (vmm_filter_settings_check(s, err)) return NULL;
    if (!(lag >= 0) || !isfinite(lag)) {
        vmm_err_set(err, "field 'lag': must be a finite value >= 0 [s]");
        return NULL;
    }
    fs = calloc(1, sizeof *fs);
    if (!fs) {
        vmm_err_set(err, "out of memory");
        return NULL;
    }
    fs->s = *s;
    fs->lag = s->forward_only ? 0 : lag;
    fs->f = f;
    fs->ctx = ctx;
    fs->emit = emit;
    fs->user = user;
    fs->slots = malloc(64 * sizeof *fs->slots);
    fs->meta = malloc(64 * sizeof *fs->meta);
    if (!fs->slots || !fs->meta || vmm_fixlag_init(&fs->fl, fs->slots, 64) != VMM_OK) {
        vmm_filter_stream_free(fs);
        vmm_err_set(err, "out of memory");
        return NULL;
    }
    return fs;
}

void vmm_filter_stream_free(vmm_filter_stream *fs)
{
    if (!fs) return;
    free(fs->slots);
    free(fs->meta);
    free(fs);
}

/* The acceleration stage: smoothed sample o (in order) in, samples with their accelerations
 * out, one sample later (the central differences of vmm_filter_accelerations, computed by the
 * same vmm_diff_span over the three samples around each: the same bits). last: o is the final
 * sample (NULL: the end with no new sample). */
static int acc_emit(vmm_filter_stream *fs, const vmm_filter_out *o, vmm_err *err)
{
    double t3[3], v3[3 * VMM_NV], d3[3 * VMM_NV];
    size_t i, j, m;
    if (o) {
        if (fs->nsm >= 3) {
            fs->acc_q[0] = fs->acc_q[1];
            fs->acc_q[1] = fs->acc_q[2];
        }
        fs->acc_q[fs->nsm < 3 ? fs->nsm : 2] = *o;
        fs->nsm++;
        if (fs->nsm < 3) return 0;
    } else if (fs->nsm < 3) {
        /* the whole run has one or two samples */
        if (fs->nsm == 0) return 0;
        for (i = 0; i < fs->nsm; i++) {
            t3[i] = fs->acc_q[i].t;
            for (j = 0; j < VMM_NV; j++) v3[i * VMM_NV + j] = (double)fs->acc_q[i].x[VMM_U + j];
        }
        for (j = 0; j < VMM_NV; j++) vmm_diff_span(d3 + j, VMM_NV, v3 + j, VMM_NV, t3, fs->nsm, 0);
        for (i = 0; i < fs->nsm; i++) {
            for (j = 0; j < VMM_NV; j++) fs->acc_q[i].acc[j] = d3[i * VMM_NV + j];
            if (fs->emit(fs->user, &fs->acc_q[i], err)) return -1;
        }
        return 0;
    }
    for (i = 0; i < 3; i++) {
        t3[i] = fs->acc_q[i].t;
        for (j = 0; j < VMM_NV; j++) v3[i * VMM_NV + j] = (double)fs->acc_q[i].x[VMM_U + j];
    }
    for (j = 0; j < VMM_NV; j++) vmm_diff_span(d3 + j, VMM_NV, v3 + j, VMM_NV, t3, 3, 0);
    /* new sample: the first (once) and the middle one; the end: the last one */
    m = o ? 1 : 2;
    for (i = (o && fs->nsm == 3) ? 0 : m; i <= m; i++) {
        for (j = 0; j < VMM_NV; j++) fs->acc_q[i].acc[j] = d3[i * VMM_NV + j];
        if (fs->emit(fs->user, &fs->acc_q[i], err)) return -1;
    }
    return 0;
}

/* Window index i's output sample with the smoothed x, P. */
static int window_out(vmm_filter_stream *fs, size_t i, const vmm_real *xs, const vmm_real *Ps, vmm_err *err)
{
    const stream_meta *m = &fs->meta[(fs->fl.head + i) % fs->fl.cap];
    vmm_filter_out o;
    size_t j;
    o.k = m->k;
    o.t = m->t;
    for (j = 0; j < VMM_NX; j++) {
        o.x[j] = xs[j];
        o.Pdiag[j] = Ps[VMM_IJ(j, j)];
    }
    for (j = 0; j < VMM_NV; j++) o.acc[j] = 0;
    o.nis = m->nis;
    o.status = m->status;
    for (j = 0; j < 3; j++) o.extra[j] = m->extra[j];
    return acc_emit(fs, &o, err);
}

/* Doubles the window's capacity (slots and meta, in window order). */
static int window_grow(vmm_filter_stream *fs, vmm_err *err)
{
    size_t cap = 2 * fs->fl.cap, i;
    vmm_fixlag_slot *ns = malloc(cap * sizeof *ns);
    stream_meta *nm = malloc(cap * sizeof *nm);
    if (!ns || !nm) {
        free(ns);
        free(nm);
        return vmm_err_set(err, "out of memory for a window of %zu samples (lag %g s)", cap, fs->lag);
    }
    for (i = 0; i < fs->fl.n; i++) nm[i] = fs->meta[(fs->fl.head + i) % fs->fl.cap];
    (void)vmm_fixlag_move(&fs->fl, ns, cap);
    free(fs->slots);
    free(fs->meta);
    fs->slots = ns;
    fs->meta = nm;
    return 0;
}

/* Filters one sample (the EKF step, into the window), then writes every window sample that is
 * at least lag older than it. */
static int stream_step(vmm_filter_stream *fs, double t, const double *z, const vmm_controls *c,
                       const double *extra, vmm_err *err)
{
    vmm_real A[VMM_NX * VMM_NX], xp[VMM_NX], Pp[VMM_NX * VMM_NX];
    stream_meta *m;
    unsigned char status = 0;
    double nis = NAN;
    size_t k = fs->k, j;
    vmm_status st;
    if (fs->fl.n == fs->fl.cap && window_grow(fs, err)) return -1;
    if (forward_step(&fs->ekf, &status, &nis, &fs->nis_sum, &fs->rows_sum, k, t,
                     k ? (vmm_real)(t - fs->t_last) : 0, z, k ? &fs->c_last : NULL, fs->f, fs->ctx, A, xp, Pp,
                     err))
        return -1;
    st = vmm_fixlag_push(&fs->fl, fs->ekf.x, fs->ekf.P, k ? xp : NULL, k ? Pp : NULL, k ? A : NULL);
    if (st != VMM_OK)
        return vmm_err_set_sample(err, k, "sample %zu (t = %g): smoother step failed: %s", k, t,
                                  vmm_status_str(st));
    m = &fs->meta[(fs->fl.head + fs->fl.n - 1) % fs->fl.cap];
    m->k = k;
    m->t = t;
    m->nis = nis;
    m->status = status;
    for (j = 0; j < 3; j++) m->extra[j] = extra ? extra[j] : NAN;
    if (fs->fl.n > fs->peak) fs->peak = fs->fl.n;
    fs->k++;
    fs->t_last = t;
    fs->c_last = *c;
    /* the window's oldest samples that are lag old */
    while (fs->fl.n > 0 && t - fs->meta[fs->fl.head].t >= fs->lag) {
        vmm_real xs[VMM_NX], Ps[VMM_NX * VMM_NX];
        st = vmm_fixlag_smooth(&fs->fl, xs, Ps, 0);
        if (st != VMM_OK)
            return vmm_err_set_sample(err, fs->meta[fs->fl.head].k,
                                      "sample %zu (t = %g): smoother step failed: %s",
                                      fs->meta[fs->fl.head].k, fs->meta[fs->fl.head].t, vmm_status_str(st));
        if (window_out(fs, 0, xs, Ps, err)) return -1;
        (void)vmm_fixlag_pop(&fs->fl);
    }
    return 0;
}

/* The start: h and the initial state from the buffered first samples, then those samples
 * filtered. */
static int stream_start(vmm_filter_stream *fs, vmm_err *err)
{
    size_t i;
    fs->h = fs->s.h > 0 ? fs->s.h : vmm_median_dt(fs->tb, fs->nbuf);
    if (vmm_filter_start(&fs->ekf, fs->tb, fs->zb, fs->nbuf, &fs->s, fs->h, err)) return -1;
    fs->started = 1;
    for (i = 0; i < fs->nbuf; i++)
        if (stream_step(fs, fs->tb[i], fs->zb + 3 * i, &fs->cb[i], fs->xb + 3 * i, err)) return -1;
    return 0;
}

int vmm_filter_stream_push(vmm_filter_stream *fs, double t, const double *z, const vmm_controls *c,
                           const double *extra, vmm_err *err)
{
    size_t k, i, lim;
    if (!fs || fs->dead) return vmm_err_set(err, "filter stream: finished");
    k = fs->started ? fs->k : fs->nbuf;
    fs->dead = 1;
    if (!z || !c) return vmm_err_set_sample(err, k, "sample %zu: no measurement or controls given", k);
    if (!isfinite(t)) return vmm_err_set_sample(err, k, "sample %zu: time is not finite", k);
    if (k && !(t > (fs->started ? fs->t_last : fs->tb[k - 1])))
        return vmm_err_set_sample(err, k, "sample %zu: time %.17g is not after the previous %.17g", k, t,
                                  fs->started ? fs->t_last : fs->tb[k - 1]);
    if (!isfinite(c->delta) || !isfinite(c->thrust) || !isfinite(c->rev))
        return vmm_err_set_sample(err, k, "sample %zu (t = %g): control %s is not finite", k, t,
                                  !isfinite(c->delta)    ? "delta"
                                  : !isfinite(c->thrust) ? "thrust"
                                                         : "rev");
    if (fs->started) {
        if (stream_step(fs, t, z, c, extra, err)) return -1;
        fs->dead = 0;
        return 0;
    }
    fs->tb[k] = t;
    fs->cb[k] = *c;
    for (i = 0; i < 3; i++) {
        fs->zb[3 * k + i] = z[i];
        fs->xb[3 * k + i] = extra ? extra[i] : NAN;
    }
    fs->nbuf++;
    if (isfinite(z[0]) && isfinite(z[1]) && isfinite(z[2])) fs->nbuf_complete++;
    /* start when the buffer is full and holds the samples of the initial state (or when it is
       full with too few of them: vmm_filter_start then says so) */
    lim = fs->s.n_init < 2 ? 2 : (size_t)fs->s.n_init;
    if (fs->nbuf == VMM_FILTER_STREAM_START || (fs->s.h > 0 && fs->nbuf_complete >= lim))
        if (stream_start(fs, err)) return -1;
    fs->dead = 0;
    return 0;
}

int vmm_filter_stream_end(vmm_filter_stream *fs, vmm_err *err)
{
    size_t i, i_fail = 0;
    vmm_status st;
    if (!fs || fs->dead) return vmm_err_set(err, "filter stream: finished");
    fs->dead = 1;
    if (!fs->started) {
        if (fs->nbuf < 2) return vmm_err_set(err, "need at least 2 samples, have %zu", fs->nbuf);
        if (stream_start(fs, err)) return -1;
    }
    st = vmm_fixlag_finish(&fs->fl, &i_fail);
    if (st != VMM_OK) {
        const stream_meta *m = &fs->meta[(fs->fl.head + i_fail) % fs->fl.cap];
        return vmm_err_set_sample(err, m->k, "sample %zu (t = %g): smoother step failed: %s", m->k, m->t,
                                  vmm_status_str(st));
    }
    for (i = 0; i < fs->fl.n; i++) {
        const vmm_fixlag_slot *sl = vmm_fixlag_at(&fs->fl, i);
        if (window_out(fs, i, sl->xf, sl->Pf, err)) return -1;
    }
    while (fs->fl.n) (void)vmm_fixlag_pop(&fs->fl);
    return acc_emit(fs, NULL, err);
}

void vmm_filter_stream_summary(vmm_filter_result *res, const vmm_filter_stream *fs)
{
    vmm_filter_result_init(res);
    if (!fs) return;
    res->n = fs->started ? fs->k : fs->nbuf;
    res->h = fs->h;
    res->n_accepted = fs->ekf.n_accepted;
    res->n_rejected = fs->ekf.n_rejected;
    res->n_predict_only = fs->ekf.n_predict_only;
    if (fs->ekf.n_accepted) {
        res->nis_mean = fs->nis_sum / (double)fs->ekf.n_accepted;
        res->rows_mean = fs->rows_sum / (double)fs->ekf.n_accepted;
    }
}

size_t vmm_filter_stream_peak_window(const vmm_filter_stream *fs)
{
    return fs ? fs->peak : 0;
}
