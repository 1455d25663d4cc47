/*
 * oem.c -- output-error refinement (vmm/host/oem.h): Levenberg-Marquardt over the free
 * coefficients and the runs' initial states, the positions and heading simulated by RK4 with
 * the measured controls.
 */
#include "vmm/host/oem.h"
#include "vmm/host/num.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/clock.h"
#include "vmm/host/sim.h" /* vmm_sim_rk4_step */

#include "vmm/invdyn.h"
#include "vmm/host/identify.h" /* vmm_run_controls */

void vmm_oem_opts_default(vmm_oem_opts *o)
{
    memset(o, 0, sizeof *o);
    o->max_iter = 40;
    o->rtol = 1e-9;
    o->sigma_pos = 0.05 / 3;
    o->sigma_psi = 0.5 / 3 * VMM_PI_D / 180;
    o->progress = 0;
}

void vmm_oem_result_init(vmm_oem_result *r)
{
    memset(r, 0, sizeof *r);
}

void vmm_oem_result_free(vmm_oem_result *r)
{
    if (!r) return;
    free(r->rmse_start);
    free(r->rmse);
    free(r->x_init);
    r->rmse_start = r->rmse = r->x_init = NULL;
    r->nruns = 0;
}

/* one span: its rows copied out */
typedef struct orun {
    size_t n;
    double *t;          /* [n] */
    double *z;          /* [n*3] measured x0, y0, psi */
    vmm_controls *c;    /* [n] */
    const char *name;
    const vmm_run *run;
    size_t row0;        /* first row in run */
    size_t nmeas;       /* measured (non-NaN) elements of z */
} orun;

/* the free coefficients: parameter j < nc is coefficient k[j] of dof d[j] */
typedef struct pmap {
    vmm_model m;
    size_t nc;
    int d[3 * VMM_MAX_TERMS];
    size_t k[3 * VMM_MAX_TERMS];
} pmap;

static void pmap_put(vmm_model *m, const pmap *pm, const double *p)
{
    size_t j;
    *m = pm->m;
    for (j = 0; j < pm->nc; j++) vmm_model_coef(m, (vmm_dof)pm->d[j])[pm->k[j]] = (vmm_real)p[j];
    (void)vmm_model_apply_ties(m);
}

/* the measured controls of step i of a run, linearly interpolated: the samples at the ends, their
 * mean at the midpoint */
typedef struct step_controls {
    const orun *o;
    size_t i;
    vmm_controls cm;
} step_controls;

static int step_controls_at(void *u, vmm_controls *c, int stage, double t, const double *x, vmm_err *err)
{
    const step_controls *sc = u;
    (void)t; (void)x; (void)err;
    *c = stage == 0 ? sc->o->c[sc->i] : stage == 3 ? sc->o->c[sc->i + 1] : sc->cm;
    return 0;
}

/* Weighted residuals res[n*3] of run o simulated from x_init with sys. On failure -1 with
 * *t_fail and *st (the step that failed). */
static int residuals(double *res, const vmm_system *sys, const orun *o, const double *x_init,
                     const double *w, double *t_fail, vmm_status *st)
{
    double x[VMM_NX], k1[VMM_NX];
    step_controls sc;
    size_t i;
    int j;
    sc.o = o;
    for (j = 0; j < VMM_NX; j++) x[j] = x_init[j];
    for (i = 0; i < o->n; i++) {
        const double *z = o->z + i * 3;
        /* a missing measurement (NaN) has no residual */
        res[i * 3 + 0] = isnan(z[0]) ? 0 : (z[0] - x[VMM_X0]) / w[0];
        res[i * 3 + 1] = isnan(z[1]) ? 0 : (z[1] - x[VMM_Y0]) / w[1];
        res[i * 3 + 2] = isnan(z[2]) ? 0 : vmm_wrap_pi(z[2] - x[VMM_PSI]) / w[2];
        if (!isfinite(res[i * 3 + 0]) || !isfinite(res[i * 3 + 1]) || !isfinite(res[i * 3 + 2])) {
            *t_fail = o->t[i];
            *st = VMM_ENONFINITE;
            return -1;
        }
        if (i + 1 < o->n) {
            sc.i = i;
            sc.cm.delta = VMM_R(0.5) * (o->c[i].delta + o->c[i + 1].delta);
            sc.cm.thrust = VMM_R(0.5) * (o->c[i].thrust + o->c[i + 1].thrust);
            sc.cm.rev = VMM_R(0.5) * (o->c[i].rev + o->c[i + 1].rev);
            *t_fail = o->t[i];
            if (vmm_sim_rk4_step(x, k1, 0, vmm_system_f, sys, step_controls_at, &sc, o->t[i], x,
                                 (double)(vmm_real)(o->t[i + 1] - o->t[i]), st, NULL) != 0)
                return -1;
        }
    }
    return 0;
}

static double sumsq(const double *r, size_t n)
{
    double s = 0;
    size_t i;
    for (i = 0; i < n; i++) s += r[i] * r[i];
    return s;
}

/* Position RMSE [m] of a run from its weighted residuals res[n*3] (x0, y0 weighted by
 * sigma_pos) over its samples with both positions measured. */
static double position_rmse(const double *res, const orun *o, double sigma_pos)
{
    double s = 0;
    size_t i, k = 0;
    for (i = 0; i < o->n; i++)
        if (!isnan(o->z[i * 3]) && !isnan(o->z[i * 3 + 1])) {
            s += res[i * 3] * res[i * 3] + res[i * 3 + 1] * res[i * 3 + 1];
            k++;
        }
    return k ? sigma_pos * sqrt(s / (double)k) : NAN;
}

/* name of parameter j for messages */
static void param_name(char *buf, size_t size, const pmap *pm, const orun *runs, size_t j)
{
    static const char *const st[6] = {"x0", "y0", "psi", "u", "v", "r"};
    if (j < pm->nc) {
        if (vmm_model_term_name(buf, size, &pm->m, (vmm_dof)pm->d[j], pm->k[j]) != VMM_OK) snprintf(buf, size, "?");
    } else {
        size_t q = j - pm->nc;
        snprintf(buf, size, "initial %s of %s", st[q % 6], runs[q / 6].name);
    }
}

typedef struct work {
    const vmm_ship *ship;
    vmm_thrust_source src;
    const orun *runs;
    size_t nruns;
    const pmap *pm;
    double w[3];
    vmm_system *sys;
} work;

/* J = sum of squares over all runs at p, the residuals into R[r]. -1 when a simulation fails
 * (run index, time and status out). */
static int cost_at(double *J, double *const *R, const work *wk, const double *p, size_t *bad_run,
                   double *t_fail, vmm_status *st)
{
    vmm_model m;
    size_t r;
    pmap_put(&m, wk->pm, p);
    *t_fail = NAN;
    if ((*st = vmm_system_init(wk->sys, wk->ship, &m, wk->src)) != VMM_OK) {
        *bad_run = 0;
        return -1;
    }
    *J = 0;
    for (r = 0; r < wk->nruns; r++) {
        double *res = R[r];
        if (residuals(res, wk->sys, &wk->runs[r], p + wk->pm->nc + 6 * r, wk->w, t_fail, st)) {
            *bad_run = r;
            return -1;
        }
        *J += sumsq(res, 3 * wk->runs[r].n);
    }
    return 0;
}

/* finite-difference step of parameter j (value v) */
static double fd_step(const pmap *pm, size_t j, double v)
{
    /* relative 1e-6 for double (forward differences: ~sqrt(eps)); positions in metres */
    double rel = sizeof(vmm_real) == sizeof(double) ? 1e-6 : 3e-3;
    if (j >= pm->nc) {
        size_t q = (j - pm->nc) % 6;
        if (q < 2) return rel;                                  /* x0, y0 [m] */
        if (q == 2) return rel * 1e-2;                          /* psi [rad] */
    }
    return rel * (fabs(v) > 1e-3 ? fabs(v) : 1e-3);
}

/* Normal matrix A[np*np] = J^T J and g = -J^T res (J = d res / d p) at p, residuals Rb. */
static int normal_eq(double *A, double *g, double *cols, const work *wk, double *p, double *const *Rb,
                     size_t np, size_t *bad_run, double *t_fail, vmm_status *st)
{
    const pmap *pm = wk->pm;
    size_t r, j, a, b, i;
    memset(A, 0, np * np * sizeof *A);
    memset(g, 0, np * sizeof *g);
    for (r = 0; r < wk->nruns; r++) {
        const orun *o = &wk->runs[r];
        size_t nn = 3 * o->n, nl = pm->nc + 6, idx[3 * VMM_MAX_TERMS + 6];
        for (j = 0; j < nl; j++) {
            size_t q = j < pm->nc ? j : pm->nc + 6 * r + (j - pm->nc);
            double save = p[q], h = fd_step(pm, q, save);
            double *col = cols + j * nn;
            vmm_model m;
            int side, ok = 0;
            idx[j] = q;
            /* forward difference; backward when the forward point's simulation fails (a model at
               the edge of its stability, e.g. an AVMM extrapolated beyond its training runs) */
            for (side = 0; side < 2 && !ok; side++) {
                double hs = side ? -h : h;
                p[q] = save + hs;
                hs = p[q] - save; /* the step actually taken */
                pmap_put(&m, pm, p);
                *t_fail = NAN;
                if ((*st = vmm_system_init(wk->sys, wk->ship, &m, wk->src)) == VMM_OK &&
                    residuals(col, wk->sys, o, p + pm->nc + 6 * r, wk->w, t_fail, st) == 0) {
                    ok = 1;
                    h = hs;
                }
            }
            p[q] = save;
            if (!ok) {
                *bad_run = r;
                return -1;
            }
            for (i = 0; i < nn; i++) col[i] = (col[i] - Rb[r][i]) / h;
        }
        for (a = 0; a < nl; a++) {
            const double *ca = cols + a * nn;
            double s = 0;
            for (i = 0; i < nn; i++) s += ca[i] * Rb[r][i];
            g[idx[a]] -= s;
            for (b = 0; b <= a; b++) {
                const double *cb = cols + b * nn;
                double t = 0;
                for (i = 0; i < nn; i++) t += ca[i] * cb[i];
                A[idx[a] * np + idx[b]] += t;
                if (a != b) A[idx[b] * np + idx[a]] += t;
            }
        }
    }
    return 0;
}

static void sim_fail(vmm_err *err, const char *what, const char *run, double t_fail, vmm_status st)
{
    if (isnan(t_fail))
        vmm_err_set(err, "output-error refinement: %s: the model: %s", what, vmm_status_str(st));
    else
        vmm_err_set(err, "output-error refinement: %s: %s fails at t = %.3f s: %s", run, what, t_fail,
                    vmm_status_str(st));
}

static void free_runs(orun *runs, size_t n)
{
    size_t r;
    if (!runs) return;
    for (r = 0; r < n; r++) {
        free(runs[r].t);
        free(runs[r].z);
        free(runs[r].c);
    }
    free(runs);
}

/* copies the span's rows out of the run, checking them */
static int load_span(orun *o, const vmm_oem_span *s, int need_thrust, vmm_thrust_source src, vmm_err *err)
{
    static const char *const req[] = {"time", "x0", "y0", "psi", "delta", NULL};
    const vmm_run *run = s->run;
    const char *name = s->name ? s->name : "run";
    int jt, jx, jy, jp;
    size_t i, i0, i1;
    vmm_controls *call;
    memset(o, 0, sizeof *o);
    o->name = name;
    o->run = run;
    if (vmm_run_require(run, name, req, err)) return -1;
    jt = vmm_run_col(run, "time");
    jx = vmm_run_col(run, "x0");
    jy = vmm_run_col(run, "y0");
    jp = vmm_run_col(run, "psi");
    for (i0 = 0; i0 < run->n && VMM_RUN_AT(run, i0, jt) < s->t0 - 1e-9; i0++) {}
    for (i1 = i0; i1 < run->n && VMM_RUN_AT(run, i1, jt) <= s->t1 + 1e-9; i1++) {}
    if (i1 < i0 + 3)
        return vmm_err_set(err, "%s: %zu samples between t = %g s and %g s; at least 3 needed", name, i1 - i0,
                           s->t0, s->t1);
    call = malloc(run->n * sizeof *call);
    o->n = i1 - i0;
    o->row0 = i0;
    o->t = malloc(o->n * sizeof *o->t);
    o->z = malloc(o->n * 3 * sizeof *o->z);
    o->c = malloc(o->n * sizeof *o->c);
    if (!call || !o->t || !o->z || !o->c) {
        free(call);
        return vmm_err_set(err, "%s: out of memory", name);
    }
    if (vmm_run_controls(call, run, name, need_thrust, src, err)) {
        free(call);
        return -1;
    }
    for (i = 0; i < o->n; i++) {
        size_t row = i0 + i;
        double t = VMM_RUN_AT(run, row, jt);
        int j;
        const int cols[3] = {jx, jy, jp};
        static const char *const cn[3] = {"x0", "y0", "psi"};
        if (!isfinite(t)) {
            free(call);
            return vmm_err_set(err, "%s:%zu: column 'time': not a finite number", name, vmm_run_line(run, row));
        }
        if (i > 0 && !(t > o->t[i - 1])) {
            free(call);
            return vmm_err_set(err, "%s:%zu: column 'time': %.17g does not increase (previous %.17g)", name,
                               vmm_run_line(run, row), t, o->t[i - 1]);
        }
        o->t[i] = t;
        for (j = 0; j < 3; j++) {
            double v = VMM_RUN_AT(run, row, cols[j]);
            if (isinf(v)) {
                free(call);
                return vmm_err_set(err, "%s:%zu: column '%s': infinite (a missing measurement is empty or nan)",
                                   name, vmm_run_line(run, row), cn[j]);
            }
            o->z[i * 3 + j] = v; /* NaN: missing, no residual */
            if (!isnan(v)) o->nmeas++;
        }
        o->c[i] = call[row];
    }
    free(call);
    return 0;
}

int vmm_oem_refine(vmm_oem_result *res, const vmm_ship *ship, const vmm_model *start,
                   vmm_thrust_source src, const vmm_oem_span *spans, size_t nruns,
                   const vmm_oem_opts *o, vmm_err *err)
{
    orun *runs = NULL;
    pmap *pm = NULL;
    work wk;
    double *p = NULL, *pt = NULL, *A = NULL, *M = NULL, *g = NULL, *dl = NULL, *cols = NULL;
    double **Rb = NULL, **Rt = NULL;
    double J, Jt, lambda = 1e-3, t0 = vmm_wall_seconds(), t_fail = 0;
    size_t r, j, d, np = 0, nmax = 0, nobs = 0, bad_run = 0, piv;
    vmm_status st = VMM_OK;
    vmm_oem_result *out = NULL;
    int it, rc = -1, need_thrust;
    char name[96];
    memset(&wk, 0, sizeof wk);
    if (nruns == 0) return vmm_err_set(err, "output-error refinement: no runs");
    if (!(o->sigma_pos > 0) || !(o->sigma_psi > 0))
        return vmm_err_set(err, "output-error refinement: sigma_pos %g m, sigma_psi %g rad: must be > 0", o->sigma_pos,
                           o->sigma_psi);
    need_thrust = vmm_model_uses_thrust(start);
    runs = calloc(nruns, sizeof *runs);
    pm = malloc(sizeof *pm);
    out = malloc(sizeof *out);
    if (out) vmm_oem_result_init(out);
    wk.sys = malloc(sizeof *wk.sys);
    Rb = calloc(nruns, sizeof *Rb);
    Rt = calloc(nruns, sizeof *Rt);
    if (!runs || !pm || !out || !wk.sys || !Rb || !Rt) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    for (r = 0; r < nruns; r++) {
        if (load_span(&runs[r], &spans[r], need_thrust, src, err)) {
            vmm_err_prefix(err, "output-error refinement");
            goto done;
        }
        if (runs[r].n > nmax) nmax = runs[r].n;
        if (runs[r].nmeas < 6) {
            vmm_err_set(err, "output-error refinement: %s: %zu measured values of x0, y0, psi in the span; at least 6 "
                             "needed", runs[r].name, runs[r].nmeas);
            goto done;
        }
        nobs += runs[r].nmeas;
    }
    /* the free coefficients */
    pm->m = *start;
    pm->nc = 0;
    for (d = 0; d < 3; d++) {
        const unsigned char *fl = vmm_model_flags_c(&pm->m, (vmm_dof)d);
        size_t nt = vmm_model_nterms(&pm->m, (vmm_dof)d);
        out->nfree[d] = 0;
        for (j = 0; j < nt; j++)
            if (fl[j] == VMM_TERM_FREE) {
                pm->d[pm->nc] = (int)d;
                pm->k[pm->nc] = j;
                pm->nc++;
                out->free_idx[d][out->nfree[d]++] = j;
            }
    }
    np = pm->nc + 6 * nruns;
    if (nobs <= np) {
        vmm_err_set(err, "output-error refinement: %zu observations for %zu parameters", nobs, np);
        goto done;
    }
    p = malloc(np * sizeof *p);
    pt = malloc(np * sizeof *pt);
    A = malloc(np * np * sizeof *A);
    M = malloc(np * np * sizeof *M);
    g = malloc(np * sizeof *g);
    dl = malloc(np * sizeof *dl);
    cols = malloc((pm->nc + 6) * 3 * nmax * sizeof *cols);
    out->rmse_start = malloc(nruns * sizeof(double));
    out->rmse = malloc(nruns * sizeof(double));
    out->x_init = malloc(nruns * 6 * sizeof(double));
    if (!p || !pt || !A || !M || !g || !dl || !cols || !out->rmse_start || !out->rmse || !out->x_init) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    for (r = 0; r < nruns; r++) {
        Rb[r] = malloc(3 * runs[r].n * sizeof **Rb);
        Rt[r] = malloc(3 * runs[r].n * sizeof **Rt);
        if (!Rb[r] || !Rt[r]) {
            vmm_err_set(err, "out of memory");
            goto done;
        }
    }
    for (j = 0; j < pm->nc; j++) p[j] = (double)vmm_model_coef(&pm->m, (vmm_dof)pm->d[j])[pm->k[j]];
    for (r = 0; r < nruns; r++)
        for (j = 0; j < 6; j++) {
            p[pm->nc + 6 * r + j] = spans[r].x_init[j];
            if (!isfinite(spans[r].x_init[j])) {
                vmm_err_set(err, "output-error refinement: %s: initial state %zu is not finite", runs[r].name, j);
                goto done;
            }
        }
    wk.ship = ship;
    wk.src = src;
    wk.runs = runs;
    wk.nruns = nruns;
    wk.pm = pm;
    wk.w[0] = wk.w[1] = o->sigma_pos;
    wk.w[2] = o->sigma_psi;
    if (cost_at(&J, Rb, &wk, p, &bad_run, &t_fail, &st)) {
        sim_fail(err, "the start model's simulation", runs[bad_run].name, t_fail, st);
        goto done;
    }
    for (r = 0; r < nruns; r++) out->rmse_start[r] = position_rmse(Rb[r], &runs[r], o->sigma_pos);
    out->cost_start = J;
    out->converged = 0;
    for (it = 0; it < o->max_iter; it++) {
        int accepted = 0;
        if (normal_eq(A, g, cols, &wk, p, Rb, np, &bad_run, &t_fail, &st)) {
            sim_fail(err, "a sensitivity simulation", runs[bad_run].name, t_fail, st);
            goto done;
        }
        for (j = 0; j < np; j++)
            if (!(A[j * np + j] > 0)) {
                param_name(name, sizeof name, pm, runs, j);
                vmm_err_set(err, "output-error refinement: '%s' does not affect the simulated positions and heading "
                                 "of any run (not identifiable)", name);
                goto done;
            }
        while (lambda <= 1e12) {
            size_t i;
            memcpy(M, A, np * np * sizeof *M);
            for (i = 0; i < np; i++) M[i * np + i] *= 1 + lambda;
            if (vmm_chol_d(M, np)) {
                lambda *= 10;
                continue;
            }
            memcpy(dl, g, np * sizeof *dl);
            vmm_chol_solve_d(M, dl, np);
            for (i = 0; i < np; i++) pt[i] = p[i] + dl[i];
            if (cost_at(&Jt, Rt, &wk, pt, &bad_run, &t_fail, &st) || !(Jt < J)) {
                lambda *= 10;
                continue;
            }
            accepted = 1;
            break;
        }
        out->iterations = it + 1;
        if (!accepted) {
            /* no step lowers J: a minimum to working precision */
            out->converged = 1;
            break;
        }
        {
            double dJ = J - Jt;
            double **sw = Rb;
            memcpy(p, pt, np * sizeof *p);
            Rb = Rt;
            Rt = sw;
            if (o->progress)
                fprintf(stderr, "output-error iteration %d: J %.6g -> %.6g (%.4f per observation), lambda %.1e\n", it + 1,
                        J, Jt, Jt / (double)nobs, lambda);
            J = Jt;
            lambda = lambda / 10 > 1e-9 ? lambda / 10 : 1e-9;
            if (dJ < o->rtol * J) {
                out->converged = 1;
                break;
            }
        }
    }
    /* covariance at the minimum: sigma2 (J^T J)^-1, equilibrated */
    if (normal_eq(A, g, cols, &wk, p, Rb, np, &bad_run, &t_fail, &st)) {
        sim_fail(err, "a sensitivity simulation", runs[bad_run].name, t_fail, st);
        goto done;
    }
    for (j = 0; j < np; j++) {
        size_t k;
        double sj = A[j * np + j];
        if (!(sj > 0)) {
            param_name(name, sizeof name, pm, runs, j);
            vmm_err_set(err, "output-error refinement: '%s' does not affect the simulated positions and heading of "
                             "any run (not identifiable)", name);
            goto done;
        }
        dl[j] = 1 / sqrt(sj);
        for (k = 0; k < np; k++) M[j * np + k] = A[j * np + k];
    }
    for (j = 0; j < np; j++) {
        size_t k;
        for (k = 0; k < np; k++) M[j * np + k] *= dl[j] * dl[k];
    }
    if ((piv = vmm_chol_d(M, np)) != 0) {
        param_name(name, sizeof name, pm, runs, piv - 1);
        vmm_err_set(err, "output-error refinement: the Gauss-Newton matrix is not positive definite at '%s' "
                         "(the positions do not separate it from the parameters before it)", name);
        goto done;
    }
    out->nobs = nobs;
    out->nparam = np;
    out->cost = J;
    out->sigma2 = J / (double)(nobs - np);
    pmap_put(&out->model, pm, p);
    {
        /* the coefficient block of the inverse, column by column (the coefficients come first,
           X then Y then N) */
        size_t a;
        out->ncoef = pm->nc;
        for (j = 0; j < pm->nc; j++) {
            int dj = pm->d[j];
            vmm_real *se = vmm_model_se(&out->model, (vmm_dof)dj);
            for (a = 0; a < np; a++) pt[a] = a == j ? 1 : 0;
            vmm_chol_solve_d(M, pt, np);
            for (a = 0; a < pm->nc; a++) out->cov[a * pm->nc + j] = out->sigma2 * pt[a] * dl[a] * dl[j];
            se[pm->k[j]] = (vmm_real)sqrt(out->cov[j * pm->nc + j]);
        }
    }
    (void)vmm_model_apply_ties(&out->model);
    for (r = 0; r < nruns; r++) {
        out->rmse[r] = position_rmse(Rb[r], &runs[r], o->sigma_pos);
        for (j = 0; j < 6; j++) out->x_init[r * 6 + j] = p[pm->nc + 6 * r + j];
    }
    out->nruns = nruns;
    out->seconds = vmm_wall_seconds() - t0;
    vmm_oem_result_free(res);
    *res = *out;
    out->rmse_start = out->rmse = out->x_init = NULL;
    rc = 0;
done:
    if (out) vmm_oem_result_free(out);
    free(out);
    if (Rb)
        for (r = 0; r < nruns; r++) free(Rb[r]);
    if (Rt)
        for (r = 0; r < nruns; r++) free(Rt[r]);
    free(Rb);
    free(Rt);
    free_runs(runs, nruns);
    free(pm);
    free(wk.sys);
    free(p);
    free(pt);
    free(A);
    free(M);
    free(g);
    free(dl);
    free(cols);
    return rc;
}
