/* src/invdyn.c -- inverse dynamics and the per-dof regressions (vmm/invdyn.h). */
#include "vmm/invdyn.h"

vmm_status vmm_invdyn(vmm_real *forces, vmm_real *prime, const vmm_system *sys, const vmm_real *x,
                      const vmm_real *a, const vmm_controls *c)
{
    vmm_real u, v, r, V2, V, L, up, vp, rp, udp, vdp, rdp, T = VMM_R(0.0), Tp, m, xg;
    size_t i;
    vmm_status st;
    if (!forces || !sys || !x || !a || !c) return VMM_EINVAL;
    for (i = VMM_U; i < VMM_NX; i++)
        if (!VMM_ISFINITE(x[i])) return VMM_ENONFINITE;
    for (i = 0; i < 3; i++)
        if (!VMM_ISFINITE(a[i])) return VMM_ENONFINITE;
    if (!VMM_ISFINITE(c->delta)) return VMM_ENONFINITE;
    u = x[VMM_U];
    v = x[VMM_V];
    r = x[VMM_R];
    V2 = u * u + v * v;
    V = VMM_SQRT(V2);
    if (!(V >= VMM_MIN_SPEED)) return VMM_ESPEED;
    L = sys->ship.L;
    up = u / V;
    vp = v / V;
    rp = r * L / V;
    udp = a[0] * L / V2;
    vdp = a[1] * L / V2;
    rdp = a[2] * L * L / V2;
    if (sys->uses_thrust) { /* vmm_model_uses_thrust(&sys->model), from vmm_system_init */
        st = vmm_system_thrust(&T, sys, x, c);
        if (st != VMM_OK) return st;
        if (!VMM_ISFINITE(T)) return VMM_ENONFINITE;
    }
    Tp = T / (VMM_R(0.5) * sys->ship.rho * V2 * L * L);
    m = sys->m_p;
    xg = sys->xG_p;
    if (sys->model.linear_eom) {
        forces[0] = sys->Mu * udp;
        forces[1] = sys->Mvv * vdp + sys->Mvr * rdp + m * rp;
        forces[2] = sys->Mrr * rdp + sys->Mrv * vdp + m * xg * rp;
    } else {
        forces[0] = sys->Mu * udp - m * rp * vp - m * xg * rp * rp;
        forces[1] = sys->Mvv * vdp + sys->Mvr * rdp + m * up * rp;
        forces[2] = sys->Mrr * rdp + sys->Mrv * vdp + m * xg * up * rp;
    }
    for (i = 0; i < 3; i++)
        if (!VMM_ISFINITE(forces[i])) return VMM_ENONFINITE;
    if (prime) {
        prime[VMM_PU] = up;
        prime[VMM_PV] = vp;
        prime[VMM_PR] = rp;
        prime[VMM_PDELTA] = c->delta;
        prime[VMM_PT] = Tp;
        prime[VMM_PVSPEED] = V;
    }
    return VMM_OK;
}

vmm_status vmm_invdyn_layout(size_t nfree[3], size_t free_idx[3][VMM_MAX_TERMS], size_t *ntied,
                             size_t tied_idx[VMM_MAX_TERMS], const vmm_model *m)
{
    size_t k;
    int d;
    if (!nfree || !free_idx || !ntied || !tied_idx || !m) return VMM_EINVAL;
    if (m->nX > VMM_MAX_TERMS || m->nYN > VMM_MAX_TERMS) return VMM_ERANGE;
    *ntied = 0;
    for (d = 0; d < 3; d++) {
        const unsigned char *fl = vmm_model_flags_c(m, (vmm_dof)d);
        size_t n = vmm_model_nterms(m, (vmm_dof)d);
        nfree[d] = 0;
        for (k = 0; k < n; k++) {
            if (fl[k] == VMM_TERM_FREE) free_idx[d][nfree[d]++] = k;
            if (d == VMM_DOF_Y && fl[k] == VMM_TERM_TIED) tied_idx[(*ntied)++] = k;
        }
    }
    return VMM_OK;
}

vmm_status vmm_invdyn_reg_init(vmm_invdyn_reg *id, const vmm_system *sys)
{
    int d;
    vmm_status st;
    if (!id || !sys) return VMM_EINVAL;
    id->sys = *sys;
    id->nslow = 0;
    st = vmm_invdyn_layout(id->nfree, id->free_idx, &id->ntied, id->tied_idx, &id->sys.model);
    if (st != VMM_OK) return st;
    for (d = 0; d < 3; d++)
        if (id->nfree[d] == 0) return VMM_EINVAL;
    st = vmm_lsq_init(&id->acc[VMM_DOF_X], id->nfree[VMM_DOF_X], 1);
    if (st == VMM_OK) st = vmm_lsq_init(&id->acc[VMM_DOF_Y], id->nfree[VMM_DOF_Y], 1 + id->ntied);
    if (st == VMM_OK) st = vmm_lsq_init(&id->acc[VMM_DOF_N], id->nfree[VMM_DOF_N], 1);
    return st;
}

size_t vmm_invdyn_sample_size(const vmm_model *m)
{
    return m ? 3 + m->nX + m->nYN : 0;
}

/* The sample table s (vmm_invdyn_sample) with the forces of sys and the monomials of the terms
 * of m. */
static vmm_status sample_of(vmm_real *s, const vmm_system *sys, const vmm_model *m, const vmm_real *x,
                            const vmm_real *a, const vmm_controls *c)
{
    vmm_real prime[VMM_NPRIME];
    vmm_status st = vmm_invdyn(s, prime, sys, x, a, c);
    if (st != VMM_OK) return st;
    st = vmm_model_monomials(s + 3, m, VMM_DOF_X, prime);
    if (st == VMM_OK) st = vmm_model_monomials(s + 3 + m->nX, m, VMM_DOF_Y, prime);
    return st;
}

vmm_status vmm_invdyn_sample(vmm_real *s, const vmm_system *sys, const vmm_real *x, const vmm_real *a,
                             const vmm_controls *c)
{
    if (!s || !sys) return VMM_EINVAL;
    return sample_of(s, sys, &sys->model, x, a, c);
}

vmm_status vmm_invdyn_rows_sample(vmm_real *const feat[3], vmm_real *const lab[3], const vmm_model *m,
                                  const size_t nfree[3], const size_t free_idx[3][VMM_MAX_TERMS],
                                  size_t ntied, const size_t *tied_idx, const vmm_real *s)
{
    size_t k, j;
    int d;
    if (!feat || !lab || !m || !nfree || !free_idx || (ntied > 0 && !tied_idx) || !s) return VMM_EINVAL;
    /* the features; the labels: each force minus its fixed terms in term order (X, then Y and
       N in one loop over their shared monomials); Y's tied monomials */
    for (d = 0; d < 3; d++) {
        const vmm_real *v = s + 3 + (d == VMM_DOF_X ? 0 : m->nX);
        vmm_real *fd = feat[d];
        for (j = 0; j < nfree[d]; j++) fd[j] = v[free_idx[d][j]];
    }
    {
        const vmm_real *v = s + 3;
        vmm_real y = s[VMM_DOF_X];
        for (k = 0; k < m->nX; k++)
            if (m->flagX[k] == VMM_TERM_FIXED) y -= m->X[k] * v[k];
        lab[VMM_DOF_X][0] = y;
    }
    {
        const vmm_real *v = s + 3 + m->nX;
        vmm_real yy = s[VMM_DOF_Y], yn = s[VMM_DOF_N];
        for (k = 0; k < m->nYN; k++) {
            if (m->flagY[k] == VMM_TERM_FIXED) yy -= m->Y[k] * v[k];
            if (m->flagN[k] == VMM_TERM_FIXED) yn -= m->N[k] * v[k];
        }
        lab[VMM_DOF_Y][0] = yy;
        lab[VMM_DOF_N][0] = yn;
        for (j = 0; j < ntied; j++) lab[VMM_DOF_Y][1 + j] = v[tied_idx[j]];
    }
    return VMM_OK;
}

vmm_status vmm_invdyn_rows(vmm_real feat[3][VMM_MAX_TERMS], vmm_real lab[3][VMM_LSQ_MAX_LABELS],
                           const vmm_system *sys, const size_t nfree[3],
                           const size_t free_idx[3][VMM_MAX_TERMS], size_t ntied, const size_t *tied_idx,
                           const vmm_real *x, const vmm_real *a, const vmm_controls *c)
{
    vmm_real s[VMM_INVDYN_SAMPLE_MAX];
    vmm_status st;
    if (!feat || !lab || !sys || !nfree || !free_idx || (ntied > 0 && !tied_idx)) return VMM_EINVAL;
    st = sample_of(s, sys, &sys->model, x, a, c);
    if (st != VMM_OK) return st;
    {
        vmm_real *const fp[3] = {feat[0], feat[1], feat[2]}, *const lp[3] = {lab[0], lab[1], lab[2]};
        return vmm_invdyn_rows_sample(fp, lp, &sys->model, nfree, free_idx, ntied, tied_idx, s);
    }
}

vmm_status vmm_invdyn_reg_add(vmm_invdyn_reg *id, const vmm_real *x, const vmm_real *a, const vmm_controls *c)
{
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
    size_t i, j;
    int d;
    vmm_status st;
    if (!id || !x || !a || !c) return VMM_EINVAL;
    st = vmm_invdyn_rows(feat, lab, &id->sys, id->nfree, (const size_t(*)[VMM_MAX_TERMS])id->free_idx,
                         id->ntied, id->tied_idx, x, a, c);
    if (st == VMM_ESPEED) {
        id->nslow++;
        return st;
    }
    if (st != VMM_OK) return st;
    for (d = 0; d < 3; d++) {
        for (j = 0; j < id->nfree[d]; j++)
            if (!VMM_ISFINITE(feat[d][j])) return VMM_ENONFINITE;
        for (i = 0; i < id->acc[d].nl; i++)
            if (!VMM_ISFINITE(lab[d][i])) return VMM_ENONFINITE;
    }
    for (d = 0; d < 3; d++) {
        st = vmm_lsq_add(&id->acc[d], feat[d], lab[d]);
        if (st != VMM_OK) return st; /* cannot happen after the checks above */
    }
    return VMM_OK;
}

vmm_status vmm_invdyn_reg_merge(vmm_invdyn_reg *id, const vmm_invdyn_reg *other)
{
    int d;
    vmm_status st;
    if (!id || !other) return VMM_EINVAL;
    if (id->sys.model.kind != other->sys.model.kind || id->ntied != other->ntied) return VMM_EINVAL;
    for (d = 0; d < 3; d++)
        if (id->nfree[d] != other->nfree[d]) return VMM_EINVAL;
    for (d = 0; d < 3; d++) {
        st = vmm_lsq_merge(&id->acc[d], &other->acc[d]);
        if (st != VMM_OK) return st;
    }
    id->nslow += other->nslow;
    return VMM_OK;
}

vmm_status vmm_invdyn_reg_solve(vmm_model *model, vmm_lsq_result *res, vmm_dof *bad_dof,
                                const vmm_invdyn_reg *id, vmm_real rank_tol)
{
    static const int order[3] = {VMM_DOF_N, VMM_DOF_Y, VMM_DOF_X};
    vmm_real w[VMM_LSQ_MAX_LABELS], xr;
    vmm_real Nsol[VMM_MAX_TERMS];
    size_t j, oi;
    vmm_status st;
    if (!model || !res || !id) return VMM_EINVAL;
    xr = id->sys.model.x_r_prime;
    if (id->ntied > 0 && !(VMM_FABS(xr) > VMM_R(0.0))) return VMM_EINVAL;
    for (j = 0; j < VMM_MAX_TERMS; j++) Nsol[j] = id->sys.model.N[j];
    for (oi = 0; oi < 3; oi++) {
        int d = order[oi];
        const vmm_real *wp = NULL;
        if (d == VMM_DOF_Y) {
            /* the N coefficients as solved (free) or as given (fixed) */
            for (j = 0; j < id->nfree[VMM_DOF_N]; j++) Nsol[id->free_idx[VMM_DOF_N][j]] = res[VMM_DOF_N].b[j];
            w[0] = VMM_R(1.0);
            for (j = 0; j < id->ntied; j++)
                w[1 + j] = -vmm_model_tied_y(&id->sys.model, id->tied_idx[j], Nsol[id->tied_idx[j]]);
            wp = w;
        }
        st = vmm_lsq_solve(&res[d], &id->acc[d], wp, rank_tol);
        if (st != VMM_OK) {
            if (bad_dof) *bad_dof = (vmm_dof)d;
            return st;
        }
    }
    *model = id->sys.model;
    for (oi = 0; oi < 3; oi++) {
        int d = order[oi];
        vmm_real *coef = vmm_model_coef(model, (vmm_dof)d);
        vmm_real *se = vmm_model_se(model, (vmm_dof)d);
        for (j = 0; j < id->nfree[d]; j++) {
            coef[id->free_idx[d][j]] = res[d].b[j];
            se[id->free_idx[d][j]] = res[d].se[j];
        }
    }
    return vmm_model_apply_ties(model);
}

vmm_status vmm_invdyn_residual_sample(vmm_real *resid, vmm_real *label, const vmm_model *model,
                                      const vmm_real *s)
{
    vmm_real P[3], L[3];
    const vmm_real *v0, *v1;
    int d;
    size_t k;
    if (!resid || !model || !s) return VMM_EINVAL;
    if (model->nX > VMM_MAX_TERMS || model->nYN > VMM_MAX_TERMS) return VMM_ERANGE;
    v0 = s + 3;
    v1 = s + 3 + model->nX;
    /* the model's forces summed from the monomials in vmm_model_forces' order, and in the same
       loop the labels: the force minus the terms that are not free, in term order */
    P[0] = P[1] = P[2] = VMM_R(0.0);
    L[0] = s[0];
    L[1] = s[1];
    L[2] = s[2];
    for (k = 0; k < model->nX; k++) {
        const vmm_real t = model->X[k] * v0[k];
        P[0] += t;
        if (model->flagX[k] != VMM_TERM_FREE) L[0] -= t;
    }
    for (k = 0; k < model->nYN; k++) {
        const vmm_real ty = model->Y[k] * v1[k], tn = model->N[k] * v1[k];
        P[1] += ty;
        P[2] += tn;
        if (model->flagY[k] != VMM_TERM_FREE) L[1] -= ty;
        if (model->flagN[k] != VMM_TERM_FREE) L[2] -= tn;
    }
    if (!VMM_ISFINITE(P[0]) || !VMM_ISFINITE(P[1]) || !VMM_ISFINITE(P[2])) return VMM_ENONFINITE;
    for (d = 0; d < 3; d++) resid[d] = s[d] - P[d];
    if (label)
        for (d = 0; d < 3; d++) label[d] = L[d];
    return VMM_OK;
}

vmm_status vmm_invdyn_residual(vmm_real *resid, vmm_real *label, const vmm_system *sys,
                               const vmm_model *model, const vmm_real *x, const vmm_real *a,
                               const vmm_controls *c)
{
    vmm_real s[VMM_INVDYN_SAMPLE_MAX];
    vmm_status st;
    if (!resid || !sys || !model) return VMM_EINVAL;
    if (model->nX > VMM_MAX_TERMS || model->nYN > VMM_MAX_TERMS) return VMM_ERANGE;
    /* the monomials once (of model's terms); the residual from them */
    st = sample_of(s, sys, model, x, a, c);
    if (st != VMM_OK) return st;
    return vmm_invdyn_residual_sample(resid, label, model, s);
}
