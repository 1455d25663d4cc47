/* src/adapt.c -- online adaptation of a model's free coefficients (vmm/adapt.h): a directional-
 * forgetting recursive least squares per dof over the batch regression's rows (vmm_invdyn_rows),
 * with a residual gate, a trust band around the prior, covariance resets and a fixed-lag
 * differentiating window over the filter's states. */
#include "vmm/adapt.h"
#include "vmm/invdyn.h"
#include "vmm/linalg.h"

#define SIGMA2_FLOOR VMM_R(1e-6) /* sigma2 never below this fraction of its warm-up value */

vmm_status vmm_adapt_default_opts(vmm_adapt_opts *opts)
{
    if (!opts) return VMM_EINVAL;
    opts->T_forget = VMM_R(300.0);
    opts->excite = VMM_R(0.1);
    opts->info_min = VMM_R(0.0);
    opts->gate = VMM_R(5.0);
    opts->change_run = 30;
    opts->change_level = VMM_R(9.0);
    opts->trust_rel = VMM_R(0.5);
    opts->trust_sd = VMM_R(3.0);
    opts->prior_rel = VMM_R(0.2);
    opts->p_max = VMM_R(100.0);
    opts->n_warm = 50;
    opts->T_sigma = VMM_R(300.0);
    opts->block = 11;
    opts->gap_max = VMM_R(1.0);
    return VMM_OK;
}

static int fin_pos(vmm_real v)
{
    return VMM_ISFINITE(v) && v > VMM_R(0.0);
}

static int fin_nonneg(vmm_real v)
{
    return VMM_ISFINITE(v) && v >= VMM_R(0.0);
}

static vmm_status check_opts(const vmm_adapt_opts *o)
{
    if (!fin_pos(o->T_forget) || !fin_nonneg(o->excite) || !fin_nonneg(o->info_min) ||
        !VMM_ISFINITE(o->gate) || !fin_nonneg(o->trust_rel) || !fin_nonneg(o->trust_sd) ||
        !fin_nonneg(o->prior_rel) || !VMM_ISFINITE(o->p_max) || !(o->p_max >= VMM_R(1.0)) || o->n_warm < 1 ||
        !fin_pos(o->T_sigma) || !fin_pos(o->gap_max) || !VMM_ISFINITE(o->change_level) ||
        !(o->change_level > VMM_R(1.0)))
        return VMM_EINVAL;
    if (o->block < 2 || o->block > VMM_ADAPT_MAX_BLOCK) return VMM_EINVAL;
    return VMM_OK;
}

/* P = diag(sd0^2) for one dof of p terms. */
static void cov_reset(vmm_adapt_dof *e, size_t p)
{
    size_t i, j;
    for (i = 0; i < p; i++)
        for (j = 0; j < p; j++) e->P[i * p + j] = i == j ? e->sd0[i] * e->sd0[i] : VMM_R(0.0);
}

static vmm_status prior_fault(vmm_adapt_prior_fault *fault, int *dof, size_t *term, vmm_adapt_prior_fault f,
                              int d, size_t t, vmm_status st)
{
    if (fault) *fault = f;
    if (dof) *dof = d;
    if (term) *term = t;
    return st;
}

/* The prior spread of a free term (sd0): its standard error where > 0, else prior_rel |c| + 1 %
   of the equation's largest |c|. */
static vmm_real prior_sd(vmm_real se, vmm_real c, vmm_real cmax, const vmm_adapt_opts *o)
{
    return fin_pos(se) ? se : o->prior_rel * VMM_FABS(c) + VMM_R(0.01) * cmax;
}

vmm_status vmm_adapt_check_prior(vmm_adapt_prior_fault *fault, int *dof, size_t *term, const vmm_model *m,
                                 const vmm_adapt_opts *opts)
{
    size_t nfree[3], free_idx[3][VMM_MAX_TERMS], ntied, tied_idx[VMM_MAX_TERMS], j;
    vmm_adapt_opts def;
    vmm_status st;
    int d;
    if (!m) return VMM_EINVAL;
    if (!opts) {
        (void)vmm_adapt_default_opts(&def);
        opts = &def;
    }
    st = vmm_invdyn_layout(nfree, free_idx, &ntied, tied_idx, m);
    if (st != VMM_OK) return prior_fault(fault, dof, term, VMM_ADAPT_PRIOR_TERMS, -1, (size_t)-1, st);
    if (ntied > 0 && !(VMM_FABS(m->x_r_prime) > VMM_R(0.0)))
        return prior_fault(fault, dof, term, VMM_ADAPT_PRIOR_TIED_XR, -1, (size_t)-1, VMM_EINVAL);
    for (d = 0; d < 3; d++) {
        const vmm_real *coef = vmm_model_coef_c(m, (vmm_dof)d);
        const vmm_real *se = vmm_model_se_c(m, (vmm_dof)d);
        vmm_real cmax = VMM_R(0.0);
        if (nfree[d] == 0)
            return prior_fault(fault, dof, term, VMM_ADAPT_PRIOR_NO_FREE, d, (size_t)-1, VMM_EINVAL);
        for (j = 0; j < nfree[d]; j++) {
            const vmm_real cj = coef[free_idx[d][j]];
            if (!VMM_ISFINITE(cj))
                return prior_fault(fault, dof, term, VMM_ADAPT_PRIOR_NONFINITE, d, free_idx[d][j],
                                   VMM_EINVAL);
            if (VMM_FABS(cj) > cmax) cmax = VMM_FABS(cj);
        }
        for (j = 0; j < nfree[d]; j++) {
            const size_t t = free_idx[d][j];
            if (!fin_pos(prior_sd(se[t], coef[t], cmax, opts)))
                return prior_fault(fault, dof, term, VMM_ADAPT_PRIOR_NO_SPREAD, d, t, VMM_EINVAL);
        }
    }
    return prior_fault(fault, dof, term, VMM_ADAPT_PRIOR_OK, -1, (size_t)-1, VMM_OK);
}

vmm_status vmm_adapt_init(vmm_adapt *ad, const vmm_system *sys, const vmm_adapt_opts *opts)
{
    const vmm_model *m;
    size_t j, k;
    int d;
    vmm_status st;
    if (!ad || !sys) return VMM_EINVAL;
    if (opts) {
        st = check_opts(opts);
        if (st != VMM_OK) return st;
        ad->opts = *opts;
    } else {
        (void)vmm_adapt_default_opts(&ad->opts);
    }
    ad->sys = *sys;
    m = &ad->sys.model;
    st = vmm_adapt_check_prior(NULL, NULL, NULL, m, &ad->opts);
    if (st != VMM_OK) return st;
    (void)vmm_invdyn_layout(ad->nfree, ad->free_idx, &ad->ntied, ad->tied_idx, m); /* checked above */
    for (j = 0; j < ad->ntied; j++) {
        ad->tied_pos[j] = VMM_MAX_TERMS;
        for (k = 0; k < ad->nfree[VMM_DOF_N]; k++)
            if (ad->free_idx[VMM_DOF_N][k] == ad->tied_idx[j]) ad->tied_pos[j] = k;
    }
    for (d = 0; d < 3; d++) {
        vmm_adapt_dof *e = &ad->dof[d];
        const vmm_real *coef = vmm_model_coef_c(m, (vmm_dof)d);
        const vmm_real *se = vmm_model_se_c(m, (vmm_dof)d);
        const size_t p = ad->nfree[d];
        vmm_real cmax = VMM_R(0.0);
        for (j = 0; j < p; j++)
            if (VMM_FABS(coef[ad->free_idx[d][j]]) > cmax) cmax = VMM_FABS(coef[ad->free_idx[d][j]]);
        for (j = 0; j < p; j++) {
            const size_t t = ad->free_idx[d][j];
            e->prior[j] = e->theta[j] = coef[t];
            e->sd0[j] = prior_sd(se[t], coef[t], cmax, &ad->opts);
        }
        cov_reset(e, p);
        e->sigma2 = e->sigma2_0 = VMM_R(0.0);
        e->eps = VMM_R(0.0);
    }
    ad->nwarm_done = 0;
    ad->nis_avg = VMM_R(1.0);
    (void)vmm_adapt_block_init(&ad->blk);
    ad->n_used = ad->n_warm = ad->n_gated = ad->n_nonfinite = ad->n_slow = ad->n_quiet = 0;
    ad->n_clamped = ad->n_reset = ad->n_change = ad->n_split = ad->n_split_skip = 0;
    return VMM_OK;
}

/* phi^T P phi for p features. */
static vmm_real quad(const vmm_real *P, const vmm_real *phi, size_t p)
{
    vmm_real q = VMM_R(0.0);
    size_t i, j;
    for (i = 0; i < p; i++) {
        vmm_real row = VMM_R(0.0);
        for (j = 0; j < p; j++) row += P[i * p + j] * phi[j];
        q += phi[i] * row;
    }
    return q;
}

/* Whether a dof's covariance is finite with its diagonal within (0, p_max sd0_j^2]. */
static int cov_healthy(const vmm_adapt *ad, const vmm_adapt_dof *e, size_t p)
{
    size_t i;
    for (i = 0; i < p * p; i++)
        if (!VMM_ISFINITE(e->P[i])) return 0;
    for (i = 0; i < p; i++) {
        const vmm_real dii = e->P[i * p + i];
        if (!VMM_ISFINITE(dii) || !(dii > VMM_R(0.0)) || dii > ad->opts.p_max * e->sd0[i] * e->sd0[i])
            return 0;
    }
    return 1;
}

/* g = P w with w = v / sig: the gain direction of a row v (P p x p). */
static void p_times(vmm_real *g, const vmm_real *P, const vmm_real *v, size_t p, vmm_real sig)
{
    size_t i, j;
    for (i = 0; i < p; i++) {
        vmm_real acc = VMM_R(0.0);
        for (j = 0; j < p; j++) acc += P[i * p + j] * v[j];
        g[i] = acc / sig;
    }
}

/* The split-sample down-date of one dof (vmm_adapt_update_rows_split): R -= w_d w_d^T,
 * r -= w_d y_d / sigma with w_d = dphi / sigma, in P form; left out (n_split_skip) when
 * rho_d = w_d^T P w_d >= 1/2 or not finite. A zero dphi changes nothing. */
static void dof_downdate(vmm_adapt *ad, vmm_adapt_dof *e, size_t p, const vmm_real *dphi, vmm_real yd)
{
    vmm_real g[VMM_MAX_TERMS], pred = VMM_R(0.0), rho = VMM_R(0.0), ed, k;
    const vmm_real sig = VMM_SQRT(e->sigma2);
    size_t i, j;
    p_times(g, e->P, dphi, p, sig);
    for (i = 0; i < p; i++) {
        rho += g[i] * dphi[i];
        pred += dphi[i] * e->theta[i];
    }
    rho /= sig;
    if (rho == VMM_R(0.0)) return;                 /* a zero row */
    if (!(rho > VMM_R(0.0) && rho < VMM_R(0.5))) { /* also not finite (an overflow) */
        ad->n_split_skip++;
        return;
    }
    ed = (yd - pred) / sig;
    k = VMM_R(1.0) / (VMM_R(1.0) - rho);
    for (i = 0; i < p; i++) e->theta[i] -= g[i] * ed * k;
    for (i = 0; i < p; i++)
        for (j = i; j < p; j++) {
            const vmm_real v = e->P[i * p + j] + k * g[i] * g[j];
            e->P[i * p + j] = v;
            e->P[j * p + i] = v;
        }
    ad->n_split++;
}

/* The directional-forgetting update of one dof with features phi[p], a-priori residual eps,
 * rho-part r = phi^T P phi, forgetting mu, the excitation ratio; with dphi (not NULL) the
 * split-sample down-date with the half-difference row dphi and its label yd; then the health
 * check, the trust band and sigma2. Inputs are finite (checked by the caller). */
static void dof_commit(vmm_adapt *ad, vmm_adapt_dof *e, size_t p, const vmm_real *phi, vmm_real eps,
                       vmm_real r, vmm_real mu, vmm_real alpha, const vmm_real *dphi, vmm_real yd)
{
    const vmm_adapt_opts *o = &ad->opts;
    vmm_real g[VMM_MAX_TERMS];
    const vmm_real s2 = e->sigma2, sig = VMM_SQRT(s2);
    const vmm_real rho = r / s2, s = r + s2;
    vmm_real beta = VMM_R(1.0), c, gain, z2;
    size_t i, j;
    if (o->info_min > VMM_R(0.0) && !(rho >= o->info_min * (VMM_R(1.0) - mu))) {
        ad->n_quiet++;
        return;
    }
    if (rho > VMM_R(0.0) && rho >= o->excite * (VMM_R(1.0) - mu)) beta = VMM_R(1.0) - (VMM_R(1.0) - mu) / rho;
    p_times(g, e->P, phi, p, sig); /* g = P w, w = phi / sigma */
    c = beta / (VMM_R(1.0) + beta * rho);
    gain = eps / (sig * (VMM_R(1.0) + beta * rho));
    for (i = 0; i < p; i++) e->theta[i] += g[i] * gain;
    for (i = 0; i < p; i++)
        for (j = i; j < p; j++) {
            const vmm_real v = e->P[i * p + j] - c * g[i] * g[j];
            e->P[i * p + j] = v;
            e->P[j * p + i] = v;
        }
    if (dphi) dof_downdate(ad, e, p, dphi, yd);
    if (!cov_healthy(ad, e, p)) {
        cov_reset(e, p);
        ad->n_reset++;
    }
    for (i = 0; i < p; i++) {
        const vmm_real w = o->trust_rel * VMM_FABS(e->prior[i]) + o->trust_sd * e->sd0[i];
        if (!VMM_ISFINITE(e->theta[i])) {
            e->theta[i] = e->prior[i];
            ad->n_clamped++;
        } else if (e->theta[i] > e->prior[i] + w) {
            e->theta[i] = e->prior[i] + w;
            ad->n_clamped++;
        } else if (e->theta[i] < e->prior[i] - w) {
            e->theta[i] = e->prior[i] - w;
            ad->n_clamped++;
        }
    }
    z2 = eps * eps / s;
    if (o->gate > VMM_R(0.0) && z2 > o->gate * o->gate) z2 = o->gate * o->gate;
    e->sigma2 = s2 * (VMM_R(1.0) + alpha * (z2 - VMM_R(1.0)));
    if (!(e->sigma2 >= SIGMA2_FLOOR * e->sigma2_0)) e->sigma2 = SIGMA2_FLOOR * e->sigma2_0;
    e->eps = eps;
}

/* The label of dof d's row lab[d] (Y's tied monomials moved over with N's current theta). */
static vmm_real row_label(const vmm_adapt *ad, int d, const vmm_real *lab)
{
    vmm_real y = lab[0];
    size_t j;
    if (d == VMM_DOF_Y)
        for (j = 0; j < ad->ntied; j++) {
            const size_t k = ad->tied_pos[j];
            const vmm_real nk =
                k < VMM_MAX_TERMS ? ad->dof[VMM_DOF_N].theta[k] : ad->sys.model.N[ad->tied_idx[j]];
            y -= vmm_model_tied_y(&ad->sys.model, ad->tied_idx[j], nk) * lab[1 + j];
        }
    return y;
}

vmm_status vmm_adapt_update_rows(vmm_adapt *ad, const vmm_real feat[3][VMM_MAX_TERMS],
                                 const vmm_real lab[3][VMM_LSQ_MAX_LABELS], vmm_real dt)
{
    return vmm_adapt_update_rows_split(ad, feat, lab, NULL, NULL, dt);
}

vmm_status vmm_adapt_update_rows_split(vmm_adapt *ad, const vmm_real feat[3][VMM_MAX_TERMS],
                                       const vmm_real lab[3][VMM_LSQ_MAX_LABELS],
                                       const vmm_real dfeat[3][VMM_MAX_TERMS],
                                       const vmm_real dlab[3][VMM_LSQ_MAX_LABELS], vmm_real dt)
{
    static const int order[3] = {VMM_DOF_N, VMM_DOF_Y, VMM_DOF_X};
    vmm_real eps[3], r[3], yd[3] = {VMM_R(0.0), VMM_R(0.0), VMM_R(0.0)}, mu, alpha;
    size_t i, oi;
    int gated = 0;
    if (!ad || !feat || !lab || !dfeat != !dlab) return VMM_EINVAL;
    if (!VMM_ISFINITE(dt) || !(dt > VMM_R(0.0))) return VMM_EINVAL;
    /* a broken covariance (it cannot become one through the recursion) is reset first */
    for (i = 0; i < 3; i++)
        if (!cov_healthy(ad, &ad->dof[i], ad->nfree[i])) {
            cov_reset(&ad->dof[i], ad->nfree[i]);
            ad->n_reset++;
        }
    /* the labels (Y with its ties on the current N) and the a-priori residuals */
    for (oi = 0; oi < 3; oi++) {
        const int d = order[oi];
        const vmm_adapt_dof *e = &ad->dof[d];
        const size_t p = ad->nfree[d];
        const vmm_real y = row_label(ad, d, lab[d]);
        vmm_real pred = VMM_R(0.0);
        int fin = 1;
        for (i = 0; i < p; i++) pred += feat[d][i] * e->theta[i];
        eps[d] = y - pred;
        r[d] = quad(e->P, feat[d], p);
        if (dfeat) {
            yd[d] = row_label(ad, d, dlab[d]);
            fin = VMM_ISFINITE(yd[d]);
            for (i = 0; i < p; i++) fin = fin && VMM_ISFINITE(dfeat[d][i]);
        }
        if (!VMM_ISFINITE(eps[d]) || !VMM_ISFINITE(r[d]) || !fin) {
            ad->n_nonfinite++;
            return VMM_ENONFINITE;
        }
    }
    /* the warm-up: the prior model's mean squared residual */
    if (ad->nwarm_done < ad->opts.n_warm) {
        const vmm_real n1 = (vmm_real)(ad->nwarm_done + 1);
        for (i = 0; i < 3; i++) {
            vmm_adapt_dof *e = &ad->dof[i];
            e->sigma2 += (eps[i] * eps[i] - e->sigma2) / n1;
            e->eps = eps[i];
        }
        ad->nwarm_done++;
        ad->n_warm++;
        if (ad->nwarm_done == ad->opts.n_warm)
            for (i = 0; i < 3; i++) {
                vmm_adapt_dof *e = &ad->dof[i];
                if (!(e->sigma2 > VMM_R(0.0))) e->sigma2 = VMM_R(1e-30);
                e->sigma2_0 = e->sigma2;
            }
        return VMM_OK;
    }
    {
        /* the gate and the change test */
        const vmm_real g2 = ad->opts.gate > VMM_R(0.0) ? ad->opts.gate * ad->opts.gate : VMM_REAL_MAX;
        vmm_real zmax = VMM_R(0.0), avg = ad->nis_avg;
        for (i = 0; i < 3; i++) {
            const vmm_real z2 = eps[i] * eps[i] / (r[i] + ad->dof[i].sigma2);
            if (z2 > g2) gated = 1;
            if (z2 > zmax) zmax = z2;
        }
        if (zmax > g2) zmax = g2;
        if (ad->opts.change_run > 0) avg += (zmax - avg) / (vmm_real)ad->opts.change_run;
        if (ad->opts.change_run > 0 && avg > ad->opts.change_level) {
            /* a change: re-open the estimator and use the sample */
            for (i = 0; i < 3; i++) {
                cov_reset(&ad->dof[i], ad->nfree[i]);
                r[i] = quad(ad->dof[i].P, feat[i], ad->nfree[i]);
            }
            ad->n_change++;
            ad->nis_avg = VMM_R(1.0);
            gated = 0;
        } else if (gated) {
            for (i = 0; i < 3; i++) ad->dof[i].eps = eps[i];
            ad->nis_avg = avg;
            ad->n_gated++;
            return VMM_EREJECTED;
        } else {
            ad->nis_avg = avg;
        }
    }
    mu = VMM_EXP(-dt / ad->opts.T_forget);
    alpha = VMM_R(1.0) - VMM_EXP(-dt / ad->opts.T_sigma);
    for (oi = 0; oi < 3; oi++) {
        const int d = order[oi];
        dof_commit(ad, &ad->dof[d], ad->nfree[d], feat[d], eps[d], r[d], mu, alpha, dfeat ? dfeat[d] : NULL,
                   yd[d]);
    }
    ad->n_used++;
    return VMM_OK;
}

/* The rows of one state; non-finite entries are VMM_ENONFINITE. */
static vmm_status rows_of(const vmm_adapt *ad, vmm_real feat[3][VMM_MAX_TERMS],
                          vmm_real lab[3][VMM_LSQ_MAX_LABELS], const vmm_real *x, const vmm_real *a,
                          const vmm_controls *c)
{
    size_t i;
    int d;
    vmm_status st =
        vmm_invdyn_rows(feat, lab, &ad->sys, ad->nfree, (const size_t(*)[VMM_MAX_TERMS])ad->free_idx,
                        ad->ntied, ad->tied_idx, x, a, c);
    if (st != VMM_OK) return st;
    for (d = 0; d < 3; d++) {
        const size_t nl = d == VMM_DOF_Y ? 1 + ad->ntied : 1;
        for (i = 0; i < ad->nfree[d]; i++)
            if (!VMM_ISFINITE(feat[d][i])) return VMM_ENONFINITE;
        for (i = 0; i < nl; i++)
            if (!VMM_ISFINITE(lab[d][i])) return VMM_ENONFINITE;
    }
    return VMM_OK;
}

vmm_status vmm_adapt_update(vmm_adapt *ad, const vmm_real *x, const vmm_real *a, const vmm_controls *c,
                            vmm_real dt)
{
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
    vmm_status st;
    if (!ad || !x || !a || !c) return VMM_EINVAL;
    if (!VMM_ISFINITE(dt) || !(dt > VMM_R(0.0))) return VMM_EINVAL;
    st = rows_of(ad, feat, lab, x, a, c);
    if (st == VMM_ESPEED) {
        ad->n_slow++;
        return st;
    }
    if (st == VMM_ENONFINITE) {
        ad->n_nonfinite++;
        return st;
    }
    if (st != VMM_OK) return st;
    return vmm_adapt_update_rows(ad, (const vmm_real(*)[VMM_MAX_TERMS])feat,
                                 (const vmm_real(*)[VMM_LSQ_MAX_LABELS])lab, dt);
}

/* Number of label columns of dof d. */
static size_t nlab(const vmm_adapt *ad, int d)
{
    return d == VMM_DOF_Y ? 1 + ad->ntied : 1;
}

/* Starts block b with state x (its q-weighted rows in b->pfeat/plab already). */
static void block_start(vmm_adapt_block *b, const vmm_adapt *ad, vmm_real t, const vmm_real *x,
                        const vmm_controls *c, vmm_real q)
{
    size_t i, j;
    int d;
    b->bn = 1;
    b->bt0 = b->bt1 = t;
    for (i = 0; i < 3; i++) b->bvel0[i] = x[VMM_U + i];
    for (i = 0; i < VMM_NX; i++) b->bx1[i] = x[i];
    b->bc1 = *c;
    b->bq = VMM_R(0.0);
    b->bq1 = q;
    for (d = 0; d < 3; d++) {
        for (j = 0; j < ad->nfree[d]; j++) b->bfeat[d][j] = VMM_R(0.0);
        for (j = 0; j < nlab(ad, d); j++) b->blab[d][j] = VMM_R(0.0);
    }
}

/* q-weighted rows of state x under controls c: feat, lab *= q = 1/2 rho L^2 V^2. */
static vmm_status qrows(const vmm_adapt *ad, vmm_real feat[3][VMM_MAX_TERMS],
                        vmm_real lab[3][VMM_LSQ_MAX_LABELS], const vmm_real *x, const vmm_controls *c,
                        vmm_real *q_out)
{
    static const vmm_real zero3[3] = {VMM_R(0.0), VMM_R(0.0), VMM_R(0.0)};
    const vmm_real q = ad->sys.half_rho_L2 * (x[VMM_U] * x[VMM_U] + x[VMM_V] * x[VMM_V]);
    size_t j;
    int d;
    vmm_status st = rows_of(ad, feat, lab, x, zero3, c);
    if (st != VMM_OK) return st;
    for (d = 0; d < 3; d++) {
        for (j = 0; j < ad->nfree[d]; j++) feat[d][j] *= q;
        for (j = 0; j < nlab(ad, d); j++) lab[d][j] *= q;
    }
    *q_out = q;
    return VMM_OK;
}

static int same_controls(const vmm_controls *a, const vmm_controls *b)
{
    return a->delta == b->delta && a->thrust == b->thrust && a->rev == b->rev;
}

/* Block b restarts; with (t, x, c) when they are usable. */
static vmm_status block_restart(vmm_adapt_block *b, const vmm_adapt *ad, vmm_real t, const vmm_real *x,
                                const vmm_controls *c)
{
    vmm_real q;
    vmm_status st;
    if (b->bn > 0) b->n_restart++;
    b->bn = 0;
    if (!VMM_ISFINITE(t)) return VMM_OK;
    st = qrows(ad, b->pfeat, b->plab, x, c, &q);
    if (st == VMM_OK) block_start(b, ad, t, x, c, q);
    return st == VMM_OK || st == VMM_ESPEED || st == VMM_ENONFINITE ? VMM_OK : st;
}

vmm_status vmm_adapt_block_init(vmm_adapt_block *b)
{
    if (!b) return VMM_EINVAL;
    b->bn = 0;
    b->formed = 0;
    b->n_restart = 0;
    return VMM_OK;
}

vmm_status vmm_adapt_block_push(vmm_adapt_block *b, const vmm_adapt *ad, vmm_real t, const vmm_real *x,
                                const vmm_controls *c)
{
    static const vmm_real zero3[3] = {VMM_R(0.0), VMM_R(0.0), VMM_R(0.0)};
    vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS], q, half;
    size_t i, j;
    int d;
    vmm_status st;
    if (!b || !ad || !x || !c) return VMM_EINVAL;
    b->formed = 0;
    if (b->bn == 0 || !VMM_ISFINITE(t) || !(t > b->bt1) || t - b->bt1 > ad->opts.gap_max)
        return block_restart(b, ad, t, x, c);
    /* the segment from the latest state to this one, under the latest state's controls (held) */
    st = qrows(ad, feat, lab, x, &b->bc1, &q);
    if (st != VMM_OK) return block_restart(b, ad, t, x, c);
    half = VMM_R(0.5) * (t - b->bt1);
    for (d = 0; d < 3; d++) {
        for (j = 0; j < ad->nfree[d]; j++) b->bfeat[d][j] += half * (b->pfeat[d][j] + feat[d][j]);
        for (j = 0; j < nlab(ad, d); j++) b->blab[d][j] += half * (b->plab[d][j] + lab[d][j]);
    }
    b->bq += half * (b->bq1 + q);
    /* this state under its own controls starts the next segment */
    if (!same_controls(c, &b->bc1)) {
        st = qrows(ad, feat, lab, x, c, &q);
        if (st != VMM_OK) return block_restart(b, ad, t, x, c);
    }
    for (d = 0; d < 3; d++) {
        for (j = 0; j < ad->nfree[d]; j++) b->pfeat[d][j] = feat[d][j];
        for (j = 0; j < nlab(ad, d); j++) b->plab[d][j] = lab[d][j];
    }
    b->bq1 = q;
    b->bt1 = t;
    for (i = 0; i < VMM_NX; i++) b->bx1[i] = x[i];
    b->bc1 = *c;
    b->bn++;
    if (b->bn < ad->opts.block) return VMM_OK;
    {
        /* the block's sample: the inertial part from the velocity difference */
        const vmm_real T = t - b->bt0;
        vmm_real am[3], F0[3], Fa[3];
        for (i = 0; i < 3; i++) am[i] = (x[VMM_U + i] - b->bvel0[i]) / T;
        st = vmm_invdyn(F0, NULL, &ad->sys, x, zero3, c);
        if (st == VMM_OK) st = vmm_invdyn(Fa, NULL, &ad->sys, x, am, c);
        if (st == VMM_OK && !(b->bq > VMM_R(0.0))) st = VMM_ENONFINITE;
        if (st != VMM_OK) return block_restart(b, ad, t, x, c);
        for (d = 0; d < 3; d++) {
            for (j = 0; j < ad->nfree[d]; j++) b->sfeat[d][j] = b->bfeat[d][j] / b->bq;
            b->slab[d][0] = (b->blab[d][0] + q * (Fa[d] - F0[d]) * T) / b->bq;
            for (j = 1; j < nlab(ad, d); j++) b->slab[d][j] = b->blab[d][j] / b->bq;
        }
        b->sdt = T;
        b->formed = 1;
        /* this state starts the next block (its rows are in pfeat/plab) */
        block_start(b, ad, t, x, c, q);
        return VMM_OK;
    }
}

vmm_status vmm_adapt_push_split(vmm_adapt *ad, vmm_real t, const vmm_real *x, const vmm_controls *c,
                                const vmm_real dfeat[3][VMM_MAX_TERMS],
                                const vmm_real dlab[3][VMM_LSQ_MAX_LABELS])
{
    vmm_adapt_block *b;
    vmm_status st;
    if (!ad || !x || !c || !dfeat != !dlab) return VMM_EINVAL;
    b = &ad->blk;
    st = vmm_adapt_block_push(b, ad, t, x, c);
    if (st != VMM_OK || !b->formed) return st;
    return vmm_adapt_update_rows_split(ad, (const vmm_real(*)[VMM_MAX_TERMS])b->sfeat,
                                       (const vmm_real(*)[VMM_LSQ_MAX_LABELS])b->slab, dfeat, dlab, b->sdt);
}

vmm_status vmm_adapt_push(vmm_adapt *ad, vmm_real t, const vmm_real *x, const vmm_controls *c)
{
    return vmm_adapt_push_split(ad, t, x, c, NULL, NULL);
}

vmm_status vmm_adapt_model(vmm_model *model, const vmm_adapt *ad)
{
    size_t j;
    int d;
    if (!model || !ad) return VMM_EINVAL;
    *model = ad->sys.model;
    for (d = 0; d < 3; d++) {
        vmm_real *coef = vmm_model_coef(model, (vmm_dof)d);
        vmm_real *se = vmm_model_se(model, (vmm_dof)d);
        const size_t p = ad->nfree[d];
        for (j = 0; j < p; j++) {
            coef[ad->free_idx[d][j]] = ad->dof[d].theta[j];
            se[ad->free_idx[d][j]] = VMM_SQRT(ad->dof[d].P[j * p + j]);
        }
    }
    return vmm_model_apply_ties(model);
}

vmm_status vmm_adapt_reset(vmm_adapt *ad)
{
    int d;
    if (!ad) return VMM_EINVAL;
    for (d = 0; d < 3; d++) cov_reset(&ad->dof[d], ad->nfree[d]);
    return VMM_OK;
}
