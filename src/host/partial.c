/* The identification's regression as map and reduce over runs (vmm/host/partial.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/partial.h"

int vmm_partial_setup_init(vmm_partial_setup *s, const vmm_ship *ship, vmm_model_kind kind,
                           const vmm_model *am_model, vmm_thrust_source src, vmm_err *err)
{
    vmm_status st = vmm_model_init(&s->tmpl, kind, ship);
    vmm_system *sys;
    if (st != VMM_OK) return vmm_err_set(err, "model init: %s", vmm_status_str(st));
    s->tmpl.Xudot = am_model->Xudot;
    s->tmpl.Yvdot = am_model->Yvdot;
    s->tmpl.Yrdot = am_model->Yrdot;
    s->tmpl.Nvdot = am_model->Nvdot;
    s->tmpl.Nrdot = am_model->Nrdot;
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
