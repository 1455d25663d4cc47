/*
 * src/host/propeller_id.c -- propeller model identification (method.md sec. 5), see
 * include/vmm/host/propeller_id.h.
 */
#include "vmm/host/propeller_id.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/propeller.h"
#include "vmm/brix.h"
#include "vmm/model.h"
#include "vmm/system.h"

const double vmm_kvlcc2_kt_published[3] = {0.32419, -0.22091, -0.14905};
const double vmm_kvlcc2_wake_pos_published[4] = {-0.1735, 0.4589, -1.8865, 0.0515};
const double vmm_kvlcc2_wake_neg_published[4] = {-0.1066, 0.0771, 1.2958, 0.0514};

void vmm_open_water_init(vmm_open_water *ow)
{
    if (ow) memset(ow, 0, sizeof *ow);
}

void vmm_open_water_free(vmm_open_water *ow)
{
    if (!ow) return;
    free(ow->J);
    free(ow->KT);
    vmm_open_water_init(ow);
}

int vmm_open_water_parse(vmm_open_water *ow, const char *text, size_t len, const char *path, vmm_err *err)
{
    static const char *const kt_names[] = {"Kt", "KT", "K_T", "kt", "k_t", NULL};
    vmm_run run;
    int cj, ck = -1;
    size_t i, k;
    if (!path) path = "<memory>";
    if (!ow) return vmm_err_set(err, "%s: no open-water curve given", path);
    vmm_open_water_init(ow);
    if (vmm_run_parse(&run, text, len, path, err)) return -1;
    cj = vmm_run_col(&run, "J");
    for (k = 0; kt_names[k] && ck < 0; k++) ck = vmm_run_col(&run, kt_names[k]);
    if (cj < 0 || ck < 0) {
        vmm_err_set(err, "%s:1: column '%s' missing (an open-water curve needs J and Kt)", path,
                    cj < 0 ? "J" : "Kt");
        vmm_run_free(&run);
        return -1;
    }
    if (run.n < 3) {
        vmm_err_set(err, "%s: %zu points; the quadratic K_T fit needs at least 3", path, run.n);
        vmm_run_free(&run);
        return -1;
    }
    ow->J = malloc(run.n * sizeof *ow->J);
    ow->KT = malloc(run.n * sizeof *ow->KT);
    if (!ow->J || !ow->KT) {
        vmm_run_free(&run);
        vmm_open_water_free(ow);
        return vmm_err_set(err, "%s: out of memory", path);
    }
    for (i = 0; i < run.n; i++) {
        double j = VMM_RUN_AT(&run, i, cj), kt = VMM_RUN_AT(&run, i, ck);
        if (!isfinite(j) || !isfinite(kt)) {
            vmm_err_set(err, "%s:%zu: column '%s': value is not a finite number", path, vmm_run_line(&run, i),
                        run.names[isfinite(j) ? ck : cj]);
            vmm_run_free(&run);
            vmm_open_water_free(ow);
            return -1;
        }
        ow->J[i] = j;
        ow->KT[i] = kt;
    }
    ow->n = run.n;
    vmm_run_free(&run);
    return 0;
}

int vmm_open_water_read(vmm_open_water *ow, const char *path, vmm_err *err)
{
    char *text;
    size_t len;
    int rc;
    if (ow) vmm_open_water_init(ow);
    if (!ow || !path) return vmm_err_set(err, "open-water curve: no file given");
    if (vmm_read_file(&text, &len, path, err)) return -1;
    rc = vmm_open_water_parse(ow, text, len, path, err);
    free(text);
    return rc;
}

int vmm_kt_fit(double *kt, double *se, double *rms, const double *J, const double *KT, size_t n, vmm_err *err)
{
    vmm_lsq acc;
    vmm_lsq_result res;
    vmm_status st;
    size_t i, k;
    if (!kt || !J || !KT) return vmm_err_set(err, "K_T fit: no data");
    if (n < 3) return vmm_err_set(err, "K_T fit: %zu points, at least 3 needed", n);
    if (vmm_lsq_init(&acc, 3, 1) != VMM_OK) return vmm_err_set(err, "K_T fit: init failed");
    for (i = 0; i < n; i++) {
        vmm_real x[3], l[1];
        x[0] = VMM_R(1.0);
        x[1] = (vmm_real)J[i];
        x[2] = (vmm_real)(J[i] * J[i]);
        l[0] = (vmm_real)KT[i];
        if (vmm_lsq_add(&acc, x, l) != VMM_OK)
            return vmm_err_set(err, "K_T fit: point %zu (J %g, K_T %g) is not finite", i + 1, J[i], KT[i]);
    }
    st = vmm_lsq_solve(&res, &acc, NULL, 0);
    if (st != VMM_OK) return vmm_err_set(err, "K_T fit: %s (are all J equal?)", vmm_status_str(st));
    /* exact residuals (the normal equations' SSR loses digits) */
    {
        double ssr = 0;
        for (i = 0; i < n; i++) {
            double e = KT[i] - ((double)res.b[2] * J[i] + (double)res.b[1]) * J[i] - (double)res.b[0];
            ssr += e * e;
        }
        vmm_lsq_set_ssr(&res, (vmm_real)ssr);
        if (rms) *rms = sqrt(ssr / (double)n);
    }
    for (k = 0; k < 3; k++) {
        kt[k] = (double)res.b[k];
        if (se) se[k] = (double)res.se[k];
    }
    return 0;
}

int vmm_kt_invert(double *J, const double *kt, double KT)
{
    double a, b, c, disc, j;
    if (!J) return -1;
    *J = NAN;
    if (!kt || !isfinite(KT)) return -1;
    a = kt[2];
    b = kt[1];
    c = kt[0] - KT;
    if (a == 0.0) {
        if (!(b < 0)) return -1;
        j = -c / b;
    } else {
        disc = b * b - 4.0 * a * c;
        if (!(disc >= 0)) return -1;
        /* the root with dK_T/dJ = 2 a J + b = -sqrt(disc) < 0 (falling branch) */
        j = (-b - sqrt(disc)) / (2.0 * a);
        /* the stable form for the same root when it cancels: j = 2c / (-b + sqrt(disc)) */
        if (-b + sqrt(disc) != 0.0) {
            double j2 = 2.0 * c / (-b + sqrt(disc));
            if (isfinite(j2)) j = j2;
        }
    }
    if (!(j > 0) || !isfinite(j)) return -1;
    *J = j;
    return 0;
}

int vmm_wake_measured(double *w_p, double *beta_p, const vmm_ship *ship, double u, double v, double r,
                      double rev, double thrust)
{
    double nD4, KT, J;
    vmm_real bp;
    *w_p = NAN;
    *beta_p = NAN;
    if (!isfinite(u) || !isfinite(v) || !isfinite(r) || !isfinite(rev) || !isfinite(thrust))
        return VMM_WAKE_SKIP_NONFINITE;
    if (!(rev > 0) || !(thrust > 0)) return VMM_WAKE_SKIP_REV;
    if (!(u >= VMM_WAKE_MIN_U)) return VMM_WAKE_SKIP_SPEED;
    if (vmm_propeller_beta_p(&bp, ship, (vmm_real)u, (vmm_real)v, (vmm_real)r) != VMM_OK)
        return VMM_WAKE_SKIP_SPEED;
    nD4 = (double)ship->rho * rev * rev * pow((double)ship->D, 4.0);
    KT = thrust / (double)(ship->n_prop > 0 ? ship->n_prop : 1) / nD4;
    {
        double kt[3] = {(double)ship->kt[0], (double)ship->kt[1], (double)ship->kt[2]};
        if (vmm_kt_invert(&J, kt, KT)) return VMM_WAKE_SKIP_ROOT;
    }
    *w_p = 1.0 - J * rev * (double)ship->D / u;
    *beta_p = (double)bp;
    return VMM_WAKE_USED;
}

int vmm_wake_fit_init(vmm_wake_fit *wf)
{
    if (!wf) return -1;
    memset(wf->nskip, 0, sizeof wf->nskip);
    if (vmm_lsq_init(&wf->acc[0], 4, 1) != VMM_OK || vmm_lsq_init(&wf->acc[1], 4, 1) != VMM_OK) return -1;
    return 0;
}

int vmm_wake_fit_add(vmm_wake_fit *wf, const vmm_ship *ship, double u, double v, double r, double delta,
                     double rev, double thrust)
{
    double w, bp;
    vmm_real x[4], l[1];
    int why;
    if (!isfinite(delta)) {
        wf->nskip[VMM_WAKE_SKIP_NONFINITE]++;
        return VMM_WAKE_SKIP_NONFINITE;
    }
    why = vmm_wake_measured(&w, &bp, ship, u, v, r, rev, thrust);
    if (why != VMM_WAKE_USED) {
        wf->nskip[why]++;
        return why;
    }
    x[0] = (vmm_real)delta;
    x[1] = (vmm_real)(delta * delta);
    x[2] = (vmm_real)(bp * bp);
    x[3] = (vmm_real)u;
    l[0] = (vmm_real)(w - (double)ship->w_p0);
    if (vmm_lsq_add(&wf->acc[bp > 0 ? 0 : 1], x, l) != VMM_OK) {
        wf->nskip[VMM_WAKE_SKIP_NONFINITE]++;
        return VMM_WAKE_SKIP_NONFINITE;
    }
    wf->nskip[VMM_WAKE_USED]++;
    return VMM_WAKE_USED;
}

int vmm_wake_fit_add_run(vmm_wake_fit *wf, const vmm_ship *ship, const vmm_run *run, const char *name,
                         size_t *nused, vmm_err *err)
{
    static const char *const need[] = {"u", "v", "r", "delta", "rev", "thrust", NULL};
    int c[6];
    size_t i, k, used = 0;
    if (!name) name = "<run>";
    if (vmm_run_require(run, name, need, err)) return -1;
    for (k = 0; k < 6; k++) c[k] = vmm_run_col(run, need[k]);
    for (i = 0; i < run->n; i++) {
        if (vmm_wake_fit_add(wf, ship, VMM_RUN_AT(run, i, c[0]), VMM_RUN_AT(run, i, c[1]),
                             VMM_RUN_AT(run, i, c[2]), VMM_RUN_AT(run, i, c[3]), VMM_RUN_AT(run, i, c[4]),
                             VMM_RUN_AT(run, i, c[5])) == VMM_WAKE_USED)
            used++;
    }
    if (nused) *nused = used;
    return 0;
}

int vmm_wake_fit_solve(vmm_wake_result *res, const vmm_wake_fit *wf, vmm_err *err)
{
    static const char *const setname[2] = {"beta_p > 0", "beta_p <= 0"};
    vmm_lsq_result lr;
    int s;
    size_t k;
    memset(res, 0, sizeof *res);
    memcpy(res->nskip, wf->nskip, sizeof res->nskip);
    for (s = 0; s < 2; s++) {
        vmm_status st;
        double *c = s ? res->c_neg : res->c_pos, *se = s ? res->se_neg : res->se_pos;
        if (wf->acc[s].n < 8)
            return vmm_err_set(err, "wake fit (%s): %zu usable samples, too few", setname[s], wf->acc[s].n);
        st = vmm_lsq_solve(&lr, &wf->acc[s], NULL, 0);
        if (st != VMM_OK)
            return vmm_err_set(err,
                               "wake fit (%s): %s (the samples do not vary delta, beta_p "
                               "and u independently)",
                               setname[s], vmm_status_str(st));
        for (k = 0; k < 4; k++) {
            c[k] = (double)lr.b[k];
            se[k] = (double)lr.se[k];
        }
        if (s) {
            res->n_neg = lr.n;
            res->rms_neg = sqrt((double)lr.ssr / (double)lr.n);
            res->r2_neg = lr.yty > 0 ? 1.0 - (double)lr.ssr / (double)lr.yty : 0;
        } else {
            res->n_pos = lr.n;
            res->rms_pos = sqrt((double)lr.ssr / (double)lr.n);
            res->r2_pos = lr.yty > 0 ? 1.0 - (double)lr.ssr / (double)lr.yty : 0;
        }
    }
    return 0;
}

void vmm_ship_set_propeller(vmm_ship *ship, const double *kt, const vmm_wake_result *wake)
{
    size_t k;
    for (k = 0; k < 3; k++) ship->kt[k] = (vmm_real)kt[k];
    for (k = 0; k < 4; k++) {
        ship->wake_pos[k] = (vmm_real)wake->c_pos[k];
        ship->wake_neg[k] = (vmm_real)wake->c_neg[k];
    }
    ship->has_propeller = 1;
}

void vmm_propeller_fprint(FILE *f, const double *kt, const double *kt_se, const vmm_wake_result *wake,
                          int published)
{
    static const char *const cn[4] = {"C1", "C2", "C3", "C4"};
    size_t k;
    fprintf(f, "K_T = kt0 + kt1 J + kt2 J^2 (open-water least squares)\n");
    fprintf(f, "  %-6s %12s %10s%s\n", "", "identified", "se", published ? "   published" : "");
    for (k = 0; k < 3; k++) {
        fprintf(f, "  kt%-4zu %12.5f %10.2g", k, kt[k], kt_se ? kt_se[k] : NAN);
        if (published) fprintf(f, " %11.5f", vmm_kvlcc2_kt_published[k]);
        fprintf(f, "\n");
    }
    if (!wake) return;
    fprintf(f,
            "wake w_p = w_p0 + C1 delta + C2 delta^2 + C3 beta_p^2 + C4 u "
            "(%zu samples used; skipped: %zu non-finite, %zu rev/thrust <= 0, %zu slow, %zu no root)\n",
            wake->nskip[0], wake->nskip[1], wake->nskip[2], wake->nskip[3], wake->nskip[4]);
    fprintf(f, "  %-4s %10s %8s%s %10s %8s%s\n", "", "beta_p>0", "se", published ? " published" : "",
            "beta_p<=0", "se", published ? " published" : "");
    for (k = 0; k < 4; k++) {
        fprintf(f, "  %-4s %10.4f %8.4f", cn[k], wake->c_pos[k], wake->se_pos[k]);
        if (published) fprintf(f, " %10.4f", vmm_kvlcc2_wake_pos_published[k]);
        fprintf(f, " %10.4f %8.4f", wake->c_neg[k], wake->se_neg[k]);
        if (published) fprintf(f, " %10.4f", vmm_kvlcc2_wake_neg_published[k]);
        fprintf(f, "\n");
    }
    fprintf(f, "  %-4s %10zu %8s%s %10zu\n", "n", wake->n_pos, "", published ? "           " : "",
            wake->n_neg);
    fprintf(f, "  %-4s %10.4f %8s%s %10.4f\n", "rms", wake->rms_pos, "", published ? "           " : "",
            wake->rms_neg);
}

int vmm_wake_fit_add_file(vmm_wake_fit *wf, const vmm_ship *ship, const char *path, int as_is, size_t *nused,
                          vmm_err *err)
{
    vmm_run run;
    int rc;
    if (vmm_run_read(&run, path, err)) return -1;
    if (!as_is && vmm_run_col(&run, "u_dot") < 0) {
        vmm_run sm;
        if (vmm_propeller_smooth_run(&sm, ship, &run, path, err)) {
            vmm_run_free(&run);
            return -1;
        }
        vmm_run_free(&run);
        run = sm;
    }
    rc = vmm_wake_fit_add_run(wf, ship, &run, path, nused, err);
    vmm_run_free(&run);
    return rc;
}

void vmm_kvlcc2_filter_settings(vmm_filter_settings *s, int later)
{
    vmm_filter_settings_default(s);
    s->q_u = later ? 0.003 : 0.03;
    s->q_v = later ? 0.003 : 0.03;
    s->q_r = later ? 0.0019 : 0.19;
    s->e_pos = 0.1;
    s->e_psi = 1.0;
    s->h = 0.05;
}

int vmm_propeller_smooth_run(vmm_run *out, const vmm_ship *ship, const vmm_run *raw, const char *name,
                             vmm_err *err)
{
    static const char *const req[] = {"time", "x0", "y0", "psi", "delta", NULL};
    vmm_model lvmm;
    vmm_system sys;
    vmm_filter_settings fs;
    vmm_filter_result res;
    vmm_status st;
    double *t = NULL, *z = NULL;
    vmm_controls *c = NULL;
    size_t k, n = raw->n;
    int ct, cx, cy, cp, cd, rc = -1;
    vmm_run_init(out);
    vmm_filter_result_init(&res);
    if (!name) name = "<run>";
    if (vmm_run_require(raw, name, req, err) || vmm_run_require_finite(raw, name, "time", err) ||
        vmm_run_require_finite(raw, name, "delta", err))
        return -1;
    st = vmm_brix(&lvmm, ship, VMM_XUDOT_PUBLISHED);
    if (st == VMM_OK) st = vmm_system_init(&sys, ship, &lvmm, VMM_THRUST_GIVEN);
    if (st != VMM_OK)
        return vmm_err_set(err, "%s: semi-empirical filter model: %s", name, vmm_status_str(st));
    vmm_kvlcc2_filter_settings(&fs, 0);
    t = malloc(n * sizeof *t);
    z = malloc(3 * n * sizeof *z);
    c = malloc(n * sizeof *c);
    if (!t || !z || !c) {
        vmm_err_set(err, "%s: out of memory", name);
        goto done;
    }
    ct = vmm_run_col(raw, "time");
    cx = vmm_run_col(raw, "x0");
    cy = vmm_run_col(raw, "y0");
    cp = vmm_run_col(raw, "psi");
    cd = vmm_run_col(raw, "delta");
    for (k = 0; k < n; k++) {
        t[k] = VMM_RUN_AT(raw, k, ct);
        z[3 * k] = VMM_RUN_AT(raw, k, cx);
        z[3 * k + 1] = VMM_RUN_AT(raw, k, cy);
        z[3 * k + 2] = VMM_RUN_AT(raw, k, cp);
        c[k].delta = (vmm_real)VMM_RUN_AT(raw, k, cd);
        c[k].thrust = 0; /* the LVMM has no thrust term */
        c[k].rev = 0;
    }
    if (vmm_filter_run(&res, t, z, c, n, vmm_system_f, &sys, &fs, err)) {
        vmm_err_prefix_run(err, name, raw);
        goto done;
    }
    if (vmm_filter_output(out, &res, raw, err)) goto done;
    rc = 0;
done:
    free(t);
    free(z);
    free(c);
    vmm_filter_result_free(&res);
    return rc;
}
