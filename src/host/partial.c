/* The identification's regression as map and reduce over runs (vmm/host/partial.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/partial.h"
#include "vmm/host/num.h"
#include "oem_internal.h"

int vmm_partial_setup_init(vmm_partial_setup *s, const vmm_ship *ship, vmm_model_kind kind,
                           const vmm_model *am_model, vmm_thrust_source src, vmm_err *err)
{
    vmm_status st = vmm_model_init(&s->tmpl, kind, ship);
    vmm_system *sys;
    if (st != VMM_OK) return vmm_err_set(err, "model init: %s", vmm_status_str(st));
    vmm_model_copy_added_masses(&s->tmpl, am_model);
    if (vmm_identify_structural_reduce(&s->tmpl, s->dropped, sizeof s->dropped))
        return vmm_err_set(err, "out of memory");
    sys = malloc(sizeof *sys);
    if (!sys) return vmm_err_set(err, "out of memory");
    st = vmm_system_init(sys, ship, &s->tmpl, src);
    if (st == VMM_OK) st = vmm_invdyn_reg_init(&s->reg, sys);
    free(sys);
    if (st != VMM_OK) return vmm_err_set(err, "identification init: %s", vmm_status_str(st));
    return 0;
}

void vmm_partial_init(vmm_partial *p, const vmm_partial_setup *s)
{
    memset(p, 0, sizeof *p);
    memcpy(p->acc, s->reg.acc, sizeof p->acc);
}

int vmm_partial_add_run(vmm_partial *p, const vmm_partial_setup *s, const vmm_smoothed_run *d, vmm_err *err)
{
    vmm_invdyn_reg *id = malloc(sizeof *id);
    size_t i, nused = 0;
    vmm_status st;
    if (!id) return vmm_err_set(err, "out of memory");
    *id = s->reg;
    memcpy(id->acc, p->acc, sizeof id->acc);
    id->nslow = 0;
    for (i = 0; i < d->n; i++) {
        st = vmm_invdyn_reg_add(id, VMM_STATE_AT(d->x, i), VMM_ACC_AT(d->acc, i), &d->c[i]);
        if (st == VMM_ESPEED) continue;
        if (st != VMM_OK) {
            vmm_err_set(err, "%s: sample %zu (t = %g s): inverse dynamics: %s", d->name ? d->name : "run", i,
                        d->t[i], vmm_status_str(st));
            free(id);
            return -1;
        }
        nused++;
    }
    memcpy(p->acc, id->acc, sizeof p->acc);
    p->nused += nused;
    p->nslow += id->nslow;
    p->nruns++;
    free(id);
    return 0;
}

int vmm_partial_merge(vmm_partial *p, const vmm_partial *q, vmm_err *err)
{
    int d;
    for (d = 0; d < 3; d++)
        if (p->acc[d].p != q->acc[d].p || p->acc[d].nl != q->acc[d].nl)
            return vmm_err_set(err, "partials of different models: %c has %zu+%zu and %zu+%zu columns",
                               "XYN"[d], p -> acc[d].p, p->acc[d].nl, q->acc[d].p, q->acc[d].nl);
    for (d = 0; d < 3; d++)
        if (vmm_lsq_merge(&p->acc[d], &q->acc[d]) != VMM_OK)
            return vmm_err_set(err, "merge %c failed", "XYN"[d]);
    p->nused += q->nused;
    p->nslow += q->nslow;
    p->nruns += q->nruns;
    return 0;
}

/* Removes feature j from an accumulator: the accumulation without that feature, exactly. */
static int lsq_drop(vmm_lsq *acc, size_t j)
{
    vmm_lsq *t = malloc(sizeof *t);
    size_t c = acc->p + acc->nl, a, b;
    if (!t) return -1;
    if (vmm_lsq_init(t, acc->p - 1, acc->nl) != VMM_OK) {
        free(t);
        return -1;
    }
    for (a = 0; a < c; a++)
        for (b = a; b < c; b++) {
            if (a == j || b == j) continue;
            t->G[(a - (a > j)) * (c - 1) + (b - (b > j))] = acc->G[a * c + b];
        }
    t->n = acc->n;
    *acc = *t;
    free(t);
    return 0;
}

int vmm_partial_solve(vmm_model *model, vmm_lsq_result *reg, vmm_partial_setup *s, vmm_partial *p,
                      double rank_tol, int drop_collinear, vmm_err *err)
{
    vmm_invdyn_reg *id = malloc(sizeof *id);
    vmm_system *sys = malloc(sizeof *sys);
    vmm_dof bad = VMM_DOF_X;
    vmm_status st;
    int attempt, rc = -1;
    if (!id || !sys) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    if (p->nused == 0) {
        vmm_err_set(err, "no sample above the minimum speed");
        goto done;
    }
    for (attempt = 0;; attempt++) {
        *id = s->reg;
        memcpy(id->acc, p->acc, sizeof id->acc);
        id->nslow = p->nslow;
        st = vmm_invdyn_reg_solve(model, reg, &bad, id, (vmm_real)rank_tol);
        if (st == VMM_ESINGULAR && drop_collinear && attempt < 3 * VMM_MAX_TERMS && id->nfree[bad] > 1) {
            size_t jf = reg[bad].bad, k = id->free_idx[bad][jf], len = strlen(s->dropped);
            char name[VMM_NAME_MAX];
            vmm_model_flags(&s->tmpl, bad)[k] = VMM_TERM_FIXED;
            vmm_model_coef(&s->tmpl, bad)[k] = 0;
            vmm_model_term_name(name, sizeof name, &s->tmpl, bad, k);
            snprintf(s->dropped + len, sizeof s->dropped - len, "%s%s", len ? " " : "", name);
            st = vmm_system_init(sys, &s->reg.sys.ship, &s->tmpl, s->reg.sys.thrust_source);
            if (st == VMM_OK) st = vmm_invdyn_reg_init(&s->reg, sys);
            if (st != VMM_OK || lsq_drop(&p->acc[bad], jf)) {
                vmm_err_set(err, "identification init: %s", vmm_status_str(st));
                goto done;
            }
            continue;
        }
        break;
    }
    if (st == VMM_ESINGULAR) {
        char msg[900];
        vmm_singular_message(msg, sizeof msg, &s->tmpl, bad, &reg[bad], id->free_idx[bad]);
        vmm_err_set(err, "%s regression: %s", vmm_model_kind_name(s->tmpl.kind), msg);
        goto done;
    }
    if (st != VMM_OK) {
        vmm_err_set(err, "%s regression: %s", vmm_model_kind_name(s->tmpl.kind), vmm_status_str(st));
        goto done;
    }
    rc = 0;
done:
    free(id);
    free(sys);
    return rc;
}

void vmm_partial_resid_init(vmm_partial_resid *r)
{
    memset(r, 0, sizeof *r);
}

int vmm_partial_add_residuals(vmm_partial_resid *r, const vmm_partial_setup *s, const vmm_model *model,
                              const vmm_smoothed_run *d, vmm_err *err)
{
    vmm_partial_resid q;
    size_t i;
    int k;
    vmm_partial_resid_init(&q);
    for (i = 0; i < d->n; i++) {
        vmm_real res3[3], lab[3];
        vmm_status st = vmm_invdyn_residual(res3, lab, &s->reg.sys, model, VMM_STATE_AT(d->x, i),
                                            VMM_ACC_AT(d->acc, i), &d->c[i]);
        if (st == VMM_ESPEED) continue;
        if (st != VMM_OK)
            return vmm_err_set(err, "%s: sample %zu: residual: %s", d->name ? d->name : "run", i,
                               vmm_status_str(st));
        for (k = 0; k < 3; k++) {
            q.ssr[k] += (double)res3[k] * (double)res3[k];
            q.sl[k] += (double)lab[k];
            q.sll[k] += (double)lab[k] * (double)lab[k];
        }
        q.n++;
    }
    vmm_partial_resid_merge(r, &q);
    return 0;
}

void vmm_partial_resid_merge(vmm_partial_resid *r, const vmm_partial_resid *q)
{
    int k;
    for (k = 0; k < 3; k++) {
        r->ssr[k] += q->ssr[k];
        r->sl[k] += q->sl[k];
        r->sll[k] += q->sll[k];
    }
    r->n += q->n;
}

int vmm_partial_finish(vmm_model *model, vmm_lsq_result *reg, double *r2, const vmm_partial_setup *s,
                       const vmm_partial *p, const vmm_partial_resid *r, vmm_err *err)
{
    int d;
    size_t i;
    for (d = 0; d < 3; d++) {
        double sst = r->sll[d] - r->sl[d] * r->sl[d] / (double)p->nused;
        vmm_real *se = vmm_model_se(model, (vmm_dof)d);
        if (vmm_lsq_set_ssr(&reg[d], (vmm_real)r->ssr[d]) != VMM_OK)
            return vmm_err_set(err, "regression %c: covariance not finite", "XYN"[d]);
        for (i = 0; i < s->reg.nfree[d]; i++) se[s->reg.free_idx[d][i]] = reg[d].se[i];
        if (r2) r2[d] = sst > 0 ? 1.0 - r->ssr[d] / sst : 1.0;
    }
    vmm_model_apply_ties(model);
    return 0;
}

/* ---- the output-error refinement as map and reduce ---- */

static int oem_no_priors(const vmm_oem_opts *o, const double *x_sigma, const char *name, vmm_err *err)
{
    int j;
    if (!(o->sigma_pos > 0) || !(o->sigma_psi > 0))
        return vmm_err_set(err, "output-error refinement: sigma_pos %g m, sigma_psi %g rad: must be > 0",
                           o->sigma_pos, o->sigma_psi);
    if (o->prior_cov && o->prior_weight > 0)
        return vmm_err_set(err, "output-error refinement: a coefficient prior is not supported by the "
                                "distributed refinement");
    if (x_sigma)
        for (j = 0; j < VMM_NX; j++)
            if (x_sigma[j] != 0)
                return vmm_err_set(
                    err,
                    "output-error refinement: %s: x_sigma[%d] %g: initial-state priors are not "
                    "supported by the distributed refinement",
                    name, j, x_sigma[j]);
    return 0;
}

int vmm_oem_partial_run(vmm_oem_partial *out, const vmm_ship *ship, const vmm_model *start,
                        vmm_thrust_source src, const vmm_oem_span *span, const double *p, int normal,
                        const vmm_oem_opts *o, vmm_err *err)
{
    struct oem_problem *P;
    const double *A, *g;
    double t_fail = NAN;
    vmm_status st = VMM_OK;
    size_t np;
    memset(out, 0, offsetof(vmm_oem_partial, A));
    if (oem_no_priors(o, span->x_sigma, span->name ? span->name : "run", err)) return -1;
    if (!(P = vmm_oem_problem_load(ship, start, src, span, o, err))) return -1;
    np = vmm_oem_problem_np(P);
    if (np > VMM_OEM_PARTIAL_NP) {
        vmm_oem_problem_free(P);
        return vmm_err_set(err, "output-error refinement: %zu parameters for one span", np);
    }
    out->np = np;
    out->nmeas = vmm_oem_problem_nmeas(P);
    if (p) memcpy(vmm_oem_problem_params(P), p, np * sizeof *p);
    if (vmm_oem_problem_cost(&out->cost, P, &t_fail, &st) == 0) {
        vmm_oem_problem_rmse(&out->rmse, &out->npos, P, o->sigma_pos);
        if (normal) {
            if (vmm_oem_problem_normal_eq(&A, &g, P, &t_fail, &st) == 0) {
                memcpy(out->A, A, np * np * sizeof *A);
                memcpy(out->g, g, np * sizeof *g);
                out->normal = 1;
                out->nsens_fail = vmm_oem_problem_nsens_fail(P);
            } else {
                out->failed = 1;
            }
        }
    } else {
        out->failed = 1;
    }
    if (out->failed) {
        out->t_fail = t_fail;
        out->status = (int)st;
    }
    vmm_oem_problem_free(P);
    return 0;
}

/* the message of a failing simulation, as vmm_oem_refine's */
static int oem_sim_fail(vmm_err *err, const char *what, const char *run, double t_fail, int st)
{
    if (isnan(t_fail))
        return vmm_err_set(err, "output-error refinement: %s: the model: %s", what,
                           vmm_status_str((vmm_status)st));
    return vmm_err_set(err, "output-error refinement: %s: %s fails at t = %.3f s: %s", run, what, t_fail,
                       vmm_status_str((vmm_status)st));
}

/* name of parameter j, as vmm_oem_refine's messages */
static void oem_param_name(char *buf, size_t size, const vmm_oem_fit *f, size_t j)
{
    static const char *const st[VMM_NX] = {"x0", "y0", "psi", "u", "v", "r"};
    if (j < f->nc) {
        if (vmm_model_term_name(buf, size, &f->start, (vmm_dof)f->d[j], f->k[j]) != VMM_OK)
            snprintf(buf, size, "?");
    } else {
        size_t q = j - f->nc;
        snprintf(buf, size, "initial %s of %s", st[q % VMM_NX], f->names[q / VMM_NX]);
    }
}

void vmm_oem_fit_free(vmm_oem_fit *f)
{
    if (!f) return;
    free(f->p);
    free(f->pt);
    free(f->A);
    free(f->M);
    free(f->g);
    free(f->dl);
    free(f->dprev);
    free(f->rmse_start);
    free(f->rmse);
    free(f->rmse_t);
    free(f->nmeas);
    free(f->npos);
    free(f->dropped);
    memset(f, 0, sizeof *f);
}

int vmm_oem_fit_init(vmm_oem_fit *f, const vmm_model *start, size_t nruns, const char *const *names,
                     const double *x_init, const vmm_oem_opts *o, vmm_err *err)
{
    size_t r, j, d, np;
    memset(f, 0, sizeof *f);
    if (nruns == 0) return vmm_err_set(err, "output-error refinement: no runs");
    if (oem_no_priors(o, NULL, NULL, err)) return -1;
    f->start = *start;
    f->o = *o;
    f->names = names;
    f->nruns = nruns;
    for (d = 0; d < 3; d++) {
        const unsigned char *fl = vmm_model_flags_c(&f->start, (vmm_dof)d);
        size_t nt = vmm_model_nterms(&f->start, (vmm_dof)d);
        for (j = 0; j < nt; j++)
            if (fl[j] == VMM_TERM_FREE) {
                f->d[f->nc] = (int)d;
                f->k[f->nc] = j;
                f->nc++;
                f->free_idx[d][f->nfree[d]++] = j;
            }
    }
    np = f->np = f->nc + VMM_NX * nruns;
    f->p = calloc(np, sizeof(double));
    f->pt = calloc(np, sizeof(double));
    f->g = calloc(np, sizeof(double));
    f->dl = calloc(np, sizeof(double));
    f->dprev = calloc(np, sizeof(double));
    f->A = calloc(np * np, sizeof(double));
    f->M = calloc(np * np, sizeof(double));
    f->rmse_start = calloc(nruns, sizeof(double));
    f->rmse = calloc(nruns, sizeof(double));
    f->rmse_t = calloc(nruns, sizeof(double));
    f->nmeas = calloc(nruns, sizeof(size_t));
    f->npos = calloc(nruns, sizeof(size_t));
    f->dropped = calloc(nruns, 1);
    if (!f->p || !f->pt || !f->g || !f->dl || !f->dprev || !f->A || !f->M || !f->rmse_start || !f->rmse ||
        !f->rmse_t || !f->nmeas || !f->npos || !f->dropped) {
        vmm_oem_fit_free(f);
        return vmm_err_set(err, "out of memory");
    }
    for (j = 0; j < f->nc; j++) f->p[j] = (double)vmm_model_coef_c(&f->start, (vmm_dof)f->d[j])[f->k[j]];
    for (r = 0; r < nruns; r++)
        for (j = 0; j < VMM_NX; j++) {
            if (!isfinite(VMM_STATE_AT(x_init, r)[j])) {
                vmm_err_set(err, "output-error refinement: %s: initial state %zu is not finite", names[r], j);
                vmm_oem_fit_free(f);
                return -1;
            }
            VMM_STATE_AT(f->p + f->nc, r)[j] = VMM_STATE_AT(x_init, r)[j];
        }
    f->lambda = 1e-3;
    f->has_dprev = f->tried = 0;
    f->omega = 1;
    f->need = VMM_OEM_NEED_COST;
    f->stage = 0;
    f->J = 0;
    f->bad_run = (size_t)-1;
    f->t_fail = NAN;
    return 0;
}

int vmm_oem_fit_active(const vmm_oem_fit *f, size_t r)
{
    return r < f->nruns && !f->dropped[r];
}

void vmm_oem_fit_params(double *p, const vmm_oem_fit *f, size_t r)
{
    const double *q = f->stage == 2 ? f->pt : f->p;
    memcpy(p, q, f->nc * sizeof *p);
    memcpy(p + f->nc, VMM_STATE_AT(q + f->nc, r), VMM_NX * sizeof *p);
}

int vmm_oem_fit_add(vmm_oem_fit *f, size_t r, const vmm_oem_partial *q, vmm_err *err)
{
    size_t a, b, nl = f->nc + VMM_NX, np = f->np;
    if (f->need == VMM_OEM_NEED_DONE) return vmm_err_set(err, "output-error refinement: the fit is done");
    if (!vmm_oem_fit_active(f, r) || r < f->nadded)
        return vmm_err_set(err, "output-error refinement: span %zu added out of order or dropped", r);
    if (q->np != nl)
        return vmm_err_set(err,
                           "output-error refinement: span %zu: a partial of %zu parameters, the fit has %zu",
                           r, q->np, nl);
    if (!q->failed && (q->normal != 0) != (f->need == VMM_OEM_NEED_NORMAL))
        return vmm_err_set(err, "output-error refinement: span %zu: a partial of the wrong kind", r);
    f->nadded = r + 1;
    if (q->failed && f->bad_run == (size_t)-1) {
        f->bad_run = r;
        f->t_fail = q->t_fail;
        f->bad_status = q->status;
    }
    switch (f->stage) {
    case 0:
        f->nmeas[r] = q->nmeas;
        f->npos[r] = q->npos;
        f->nobs += q->nmeas;
        if (q->failed) {
            size_t len = strlen(f->dropped_names);
            if (len + 1 < sizeof f->dropped_names)
                snprintf(f->dropped_names + len, sizeof f->dropped_names - len, "%s%s (t = %.2f s: %s)",
                         len ? ", " : "", f->names[r], q->t_fail, vmm_status_str((vmm_status)q->status));
            f->dropped[r] = 1;
            f->ndropped++;
            f->bad_run = r; /* the last failing span names the error when every span fails */
            f->t_fail = q->t_fail;
            f->bad_status = q->status;
        } else {
            f->J += q->cost;
            f->rmse_start[r] = q->rmse;
        }
        break;
    case 1:
    case 3:
        if (q->failed) break;
        for (a = 0; a < nl; a++) {
            size_t ia = a < f->nc ? a : f->nc + VMM_NX * r + (a - f->nc);
            f->g[ia] += q->g[a];
            for (b = 0; b < nl; b++) {
                size_t ib = b < f->nc ? b : f->nc + VMM_NX * r + (b - f->nc);
                f->A[ia * np + ib] += q->A[a * nl + b];
            }
        }
        f->nsens_fail += q->nsens_fail;
        break;
    default:
        if (q->failed) f->tfailed = 1;
        else if (!f->tfailed) {
            f->Jt += q->cost;
            f->rmse_t[r] = q->rmse;
        }
        break;
    }
    return 0;
}

/* the next evaluation: the normal equations at p (stage 1 or 3) or the cost at pt (stage 2) */
static void oem_begin(vmm_oem_fit *f, int stage)
{
    size_t r, j, np = f->np;
    f->stage = stage;
    f->nadded = 0;
    f->bad_run = (size_t)-1;
    f->t_fail = NAN;
    f->bad_status = 0;
    if (stage == 2) {
        f->need = VMM_OEM_NEED_COST;
        f->Jt = 0;
        f->tfailed = 0;
    } else {
        f->need = VMM_OEM_NEED_NORMAL;
        memset(f->A, 0, np * np * sizeof *f->A);
        memset(f->g, 0, np * sizeof *f->g);
        for (r = 0; r < f->nruns; r++)
            if (f->dropped[r])
                for (j = 0; j < VMM_NX; j++) f->A[(f->nc + VMM_NX * r + j) * (np + 1)] = 1;
    }
}

/* the checks after the normal equations: a failing sensitivity of a single span, a parameter
 * that moves nothing */
static int oem_normal_checks(vmm_oem_fit *f, vmm_err *err)
{
    size_t j;
    char name[96];
    if (f->bad_run != (size_t)-1 || (f->nruns == 1 && f->nsens_fail > 0)) {
        size_t r = f->bad_run != (size_t)-1 ? f->bad_run : 0;
        return oem_sim_fail(err, "a sensitivity simulation", f->names[r], f->t_fail, f->bad_status);
    }
    for (j = 0; j < f->np; j++)
        if (!(f->A[j * f->np + j] > 0)) {
            oem_param_name(name, sizeof name, f, j);
            return vmm_err_set(err,
                               "output-error refinement: '%s' does not affect the simulated positions and "
                               "heading of any run (not identifiable)",
                               name);
        }
    return 0;
}

/* the next damped step from p with lambda raised until its matrix factors, extrapolated as
 * vmm_oem_refine's (vmm_oem_lm_omega); 0 when lambda passes 1e12 (no step) */
static int oem_trial(vmm_oem_fit *f)
{
    size_t i, np = f->np;
    while (f->lambda <= 1e12) {
        memcpy(f->M, f->A, np * np * sizeof *f->M);
        for (i = 0; i < np; i++) f->M[i * np + i] *= 1 + f->lambda;
        if (vmm_chol_d(f->M, np)) {
            f->lambda *= 10;
            continue;
        }
        memcpy(f->dl, f->g, np * sizeof *f->dl);
        vmm_chol_solve_d(f->M, f->dl, np);
        f->omega = vmm_oem_lm_omega(f->dl, !f->tried && f->has_dprev ? f->dprev : NULL, f->A, np, f->lambda);
        for (i = 0; i < np; i++) f->dl[i] *= f->omega;
        for (i = 0; i < np; i++) f->pt[i] = f->p[i] + f->dl[i];
        oem_begin(f, 2);
        return 1;
    }
    return 0;
}

int vmm_oem_fit_next(vmm_oem_fit *f, vmm_err *err)
{
    size_t i, r, np = f->np;
    f->line[0] = '\0';
    switch (f->stage) {
    case 0:
        if (f->nobs <= np)
            return vmm_err_set(err, "output-error refinement: %zu observations for %zu parameters", f->nobs,
                               np);
        if (f->ndropped == f->nruns)
            return oem_sim_fail(err, "the start model's simulation", f->names[f->bad_run], f->t_fail,
                                f->bad_status);
        for (r = 0; r < f->nruns; r++)
            if (f->dropped[r]) {
                f->nobs -= f->nmeas[r];
                f->rmse_start[r] = NAN;
            }
        if (f->nobs <= np - VMM_NX * f->ndropped)
            return vmm_err_set(err, "output-error refinement: %zu observations for %zu parameters", f->nobs,
                               np - VMM_NX * f->ndropped);
        memcpy(f->rmse, f->rmse_start, f->nruns * sizeof *f->rmse);
        f->cost_start = f->J;
        f->converged = 0;
        f->it = 0;
        oem_begin(f, f->o.max_iter > 0 ? 1 : 3);
        return 0;
    case 1:
        if (oem_normal_checks(f, err)) return -1;
        f->grad_rel = f->step_rel = 0;
        f->tried = 0;
        for (i = 0; i < np; i++) {
            double c = f->J > 0 ? fabs(f->g[i]) / sqrt(f->A[i * np + i] * f->J) : 0;
            if (c > f->grad_rel) f->grad_rel = c;
        }
        break;
    case 2:
        if (!f->tfailed && f->Jt < f->J) {
            double J0 = f->J, dJ, rho = vmm_oem_lm_gain(f->A, f->g, f->dl, np, f->J - f->Jt);
            vmm_oem_lm_keep(f->dprev, f->A, f->dl, f->omega, np);
            f->has_dprev = 1;
            for (i = 0; i < f->nc; i++) {
                double q = fabs(f->dl[i]) / (fabs(f->p[i]) > 1e-3 ? fabs(f->p[i]) : 1e-3);
                if (q > f->step_rel) f->step_rel = q;
            }
            memcpy(f->p, f->pt, np * sizeof *f->p);
            for (r = 0; r < f->nruns; r++)
                if (!f->dropped[r]) f->rmse[r] = f->rmse_t[r];
            dJ = f->J - f->Jt;
            f->J = f->Jt;
            f->iterations = f->it + 1;
            snprintf(
                f->line, sizeof f->line,
                "output-error iteration %d: J %.6g -> %.6g (%.4f per observation), lambda %.1e, relative "
                "gradient %.2e, relative step %.2e",
                f->it + 1, J0, f->J, f->J / (double)f->nobs, f->lambda, f->grad_rel, f->step_rel);
            f->lambda = vmm_oem_lm_lower(f->lambda, rho);
            if (dJ < f->o.rtol * f->J || (f->grad_rel < f->o.gtol && f->step_rel < f->o.xtol)) {
                f->converged = 1;
                oem_begin(f, 3);
            } else if (++f->it < f->o.max_iter) {
                oem_begin(f, 1);
            } else {
                oem_begin(f, 3);
            }
            return 0;
        }
        if (f->omega != 1) f->tried = 1; /* the extrapolated step failed: the plain one */
        else f->lambda *= 10;
        break;
    case 3:
        if (oem_normal_checks(f, err)) return -1;
        f->need = VMM_OEM_NEED_DONE;
        f->stage = 4;
        return 0;
    default: return vmm_err_set(err, "output-error refinement: the fit is done");
    }
    /* stages 1 and 2 (rejected): the next trial step, or none: a minimum to working precision
       (the normal equations at p stand for the covariance) */
    if (!oem_trial(f)) {
        f->iterations = f->it + 1;
        f->converged = 1;
        f->need = VMM_OEM_NEED_DONE;
        f->stage = 4;
    }
    return 0;
}

int vmm_oem_fit_result(vmm_oem_result *res, const vmm_oem_fit *f, vmm_err *err)
{
    size_t np = f->np, nc = f->nc, j, k, a, r, piv;
    double *M = NULL, *sc = NULL, *e = NULL;
    vmm_oem_result *out = NULL;
    char name[96];
    int rc = -1;
    if (f->need != VMM_OEM_NEED_DONE) return vmm_err_set(err, "output-error refinement: the fit is not done");
    M = malloc(np * np * sizeof *M);
    sc = malloc(np * sizeof *sc);
    e = malloc(np * sizeof *e);
    out = malloc(sizeof *out);
    if (!M || !sc || !e || !out) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    vmm_oem_result_init(out);
    /* the covariance as vmm_oem_refine's: the equilibrated normal matrix at the minimum */
    for (j = 0; j < np; j++) {
        sc[j] = 1 / sqrt(f->A[j * np + j]);
        for (k = 0; k < np; k++) M[j * np + k] = f->A[j * np + k];
    }
    for (j = 0; j < np; j++)
        for (k = 0; k < np; k++) M[j * np + k] *= sc[j] * sc[k];
    if ((piv = vmm_chol_d(M, np)) != 0) {
        oem_param_name(name, sizeof name, f, piv - 1);
        vmm_err_set(err,
                    "output-error refinement: the Gauss-Newton matrix is not positive definite at '%s' "
                    "(the positions do not separate it from the parameters before it)",
                    name);
        goto done;
    }
    out->nobs = f->nobs;
    out->nparam = np - VMM_NX * f->ndropped;
    out->cost = f->J;
    out->cost_prior = 0;
    out->sigma2 = (f->J - out->cost_prior) / (double)(f->nobs - out->nparam);
    out->model = f->start;
    for (j = 0; j < nc; j++) vmm_model_coef(&out->model, (vmm_dof)f->d[j])[f->k[j]] = (vmm_real)f->p[j];
    (void)vmm_model_apply_ties(&out->model);
    out->ncoef = nc;
    for (j = 0; j < nc; j++) {
        vmm_real *se = vmm_model_se(&out->model, (vmm_dof)f->d[j]);
        for (a = 0; a < np; a++) e[a] = a == j ? 1 : 0;
        vmm_chol_solve_d(M, e, np);
        for (a = 0; a < nc; a++) out->cov[a * nc + j] = out->sigma2 * e[a] * sc[a] * sc[j];
        se[f->k[j]] = (vmm_real)sqrt(out->cov[j * nc + j]);
    }
    (void)vmm_model_apply_ties(&out->model);
    memcpy(out->nfree, f->nfree, sizeof out->nfree);
    memcpy(out->free_idx, f->free_idx, sizeof out->free_idx);
    out->cost_start = f->cost_start;
    out->iterations = f->iterations;
    out->converged = f->converged;
    out->grad_rel = f->grad_rel;
    out->step_rel = f->step_rel;
    out->ndropped = f->ndropped;
    snprintf(out->dropped, sizeof out->dropped, "%s", f->dropped_names);
    out->rmse_start = malloc(f->nruns * sizeof(double));
    out->rmse = malloc(f->nruns * sizeof(double));
    out->x_init = malloc(f->nruns * VMM_NX * sizeof(double));
    out->npos = malloc(f->nruns * sizeof(size_t));
    if (!out->rmse_start || !out->rmse || !out->x_init || !out->npos) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    for (r = 0; r < f->nruns; r++) {
        out->rmse_start[r] = f->dropped[r] ? NAN : f->rmse_start[r];
        out->rmse[r] = f->dropped[r] ? NAN : f->rmse[r];
        out->npos[r] = f->dropped[r] ? 0 : f->npos[r];
        for (j = 0; j < VMM_NX; j++) VMM_STATE_AT(out->x_init, r)[j] = VMM_STATE_AT(f->p + nc, r)[j];
    }
    vmm_oem_sign_check(out, &f->start);
    out->nruns = f->nruns;
    out->seconds = 0;
    vmm_oem_result_free(res);
    *res = *out;
    out->rmse_start = out->rmse = out->x_init = NULL;
    out->npos = NULL;
    rc = 0;
done:
    if (out) vmm_oem_result_free(out);
    free(out);
    free(M);
    free(sc);
    free(e);
    return rc;
}
