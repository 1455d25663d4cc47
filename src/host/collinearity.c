/* src/host/collinearity.c -- multicollinearity report (method.md sec. 10) and the SuiteSparse
 * CHOLMOD cross-check of the dense Cholesky solution (vmm/host/identify.h). */
#include "vmm/host/collinearity.h"
#include "vmm/host/clock.h"
#include "vmm/host/ofile.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cholmod.h>

int vmm_cholmod_check(double *b_chol, int *status, size_t *minor, const vmm_lsq *acc, const vmm_real *w,
                      vmm_err *err)
{
    cholmod_common cc;
    cholmod_sparse *A = NULL;
    cholmod_dense *B = NULL, *X = NULL;
    cholmod_factor *L = NULL;
    size_t p = acc->p, nl = acc->nl, nc = p + nl, i, j, nz = 0;
    double scale[VMM_MAX_TERMS];
    int rc = -1;
    for (i = 0; i < p; i++) {
        double d = (double)acc->G[i * nc + i];
        if (!(d > 0)) return vmm_err_set(err, "CHOLMOD check: feature %zu is identically zero", i);
        scale[i] = sqrt(d);
    }
    cholmod_start(&cc);
    cc.print = 0;
    A = cholmod_allocate_sparse(p, p, p * (p + 1) / 2, 1, 1, -1, CHOLMOD_REAL, &cc);
    B = cholmod_allocate_dense(p, 1, p, CHOLMOD_REAL, &cc);
    if (!A || !B) {
        vmm_err_set(err, "CHOLMOD: allocation failed (status %d)", cc.status);
        goto done;
    }
    {
        int *Ap = A->p, *Ai = A->i;
        double *Ax = A->x, *Bx = B->x;
        for (j = 0; j < p; j++) {
            Ap[j] = (int)nz;
            for (i = j; i < p; i++) {
                Ai[nz] = (int)i;
                Ax[nz] = (double)acc->G[j * nc + i] / (scale[i] * scale[j]);
                nz++;
            }
        }
        Ap[p] = (int)nz;
        for (i = 0; i < p; i++) {
            double s = 0;
            if (w)
                for (j = 0; j < nl; j++) s += (double)w[j] * (double)acc->G[i * nc + p + j];
            else s = (double)acc->G[i * nc + p];
            Bx[i] = s / scale[i];
        }
    }
    L = cholmod_analyze(A, &cc);
    if (!L) {
        vmm_err_set(err, "CHOLMOD analyze failed (status %d)", cc.status);
        goto done;
    }
    cholmod_factorize(A, L, &cc);
    /* CHOLMOD returns TRUE for an indefinite matrix: the status (CHOLMOD_NOT_POSDEF) and
       L->minor < n are the only signs */
    *status = cc.status;
    *minor = L->minor;
    if (cc.status < CHOLMOD_OK) {
        vmm_err_set(err, "CHOLMOD factorize failed (status %d)", cc.status);
        goto done;
    }
    if (cc.status == CHOLMOD_OK && L->minor == p) {
        double *Xx;
        X = cholmod_solve(CHOLMOD_A, L, B, &cc);
        if (!X) {
            vmm_err_set(err, "CHOLMOD solve failed (status %d)", cc.status);
            goto done;
        }
        Xx = X->x;
        for (i = 0; i < p; i++) b_chol[i] = Xx[i] / scale[i];
    } else {
        for (i = 0; i < p; i++) b_chol[i] = 0;
    }
    rc = 0;
done:
    if (X) cholmod_free_dense(&X, &cc);
    if (B) cholmod_free_dense(&B, &cc);
    if (L) cholmod_free_factor(&L, &cc);
    if (A) cholmod_free_sparse(&A, &cc);
    cholmod_finish(&cc);
    return rc;
}

static const char *name_of(char *buf, size_t size, const vmm_model *m, int d, size_t k)
{
    if (vmm_model_term_name(buf, size, m, (vmm_dof)d, k) != VMM_OK) snprintf(buf, size, "?");
    return buf;
}

/* 1 when name is a blank-separated word of list. */
static int listed(const char *list, const char *name)
{
    size_t n = strlen(name);
    const char *p = list;
    while ((p = strstr(p, name)) != NULL) {
        if ((p == list || p[-1] == ' ') && (p[n] == '\0' || p[n] == ' ')) return 1;
        p += n;
    }
    return 0;
}

/* The per-term verdict (thresholds in vmm/host/collinearity.h). */
static const char *verdict(double vif, double t)
{
    if (!(fabs(t) >= VMM_IDENT_T_MIN)) return "not identified by these data (|value/se| < 3)";
    if (!(vif <= VMM_IDENT_VIF_WEAK)) return "weakly identified: severe collinearity (VIF > 1000)";
    if (!(vif <= VMM_IDENT_VIF_OK))
        return "identified, collinear (10 < VIF <= 1000: judge it with its correlates)";
    return "identified";
}

/* Per term of dof d: VIF, |value/se| and the verdict; fixed, tied and dropped terms named. */
static void term_verdicts(FILE *f, const vmm_identify_result *res, const vmm_invdyn_reg *id, int d,
                          const vmm_lsq_result *lr, const double *vif)
{
    const vmm_model *m = &res->model;
    const unsigned char *fl = vmm_model_flags_c(m, (vmm_dof)d);
    const vmm_lsq_result *rr = res->reg[d].p == id->nfree[d] ? &res->reg[d] : lr;
    size_t k, j;
    char a[VMM_NAME_MAX];
    for (k = 0; k < vmm_model_nterms(m, (vmm_dof)d); k++) {
        if (fl[k] == VMM_TERM_ABSENT) continue;
        name_of(a, sizeof a, m, d, k);
        if (fl[k] == VMM_TERM_FREE) {
            double t;
            for (j = 0; j < id->nfree[d] && id->free_idx[d][j] != k; j++) {}
            if (j == id->nfree[d]) continue;
            t = (double)rr->se[j] > 0 ? (double)rr->b[j] / (double)rr->se[j] : INFINITY;
            fprintf(f, "%c:   %-18s VIF %-10.4g |value/se| %-10.4g %s\n", "XYN"[d], a, vif[j], fabs(t),
                    verdict(vif[j], t));
        } else if (fl[k] == VMM_TERM_TIED) {
            fprintf(f, "%c:   %-18s tied to N / x_r' (identified with its N term)\n", "XYN"[d], a);
        } else if (listed(res->dropped, a)) {
            fprintf(f, "%c:   %-18s not identifiable: fixed at 0, inseparable from the other terms\n",
                    "XYN"[d], a);
        } else {
            fprintf(f, "%c:   %-18s fixed by the ship (not identified)\n", "XYN"[d], a);
        }
    }
}

int vmm_collinearity_report(FILE *f, const vmm_identify_result *res, const vmm_ship *ship,
                            vmm_thrust_source src, double rank_tol, vmm_err *err)
{
    vmm_model tmpl;
    vmm_system *sys = malloc(sizeof *sys);
    vmm_invdyn_reg *id = malloc(sizeof *id);
    vmm_lsq_result *lr = malloc(sizeof *lr);
    vmm_real *work = malloc(VMM_MAX_TERMS * VMM_MAX_TERMS * sizeof *work);
    vmm_real *As = malloc(VMM_MAX_TERMS * VMM_MAX_TERMS * sizeof *As);
    vmm_real w[VMM_LSQ_MAX_LABELS];
    size_t r, i, j;
    int d, rc = -1;
    if (rank_tol <= 0) rank_tol = (double)VMM_LSQ_RANK_TOL;
    if (!sys || !id || !lr || !work || !As) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    tmpl = res->model; /* terms, flags (structurally dropped terms fixed), added masses */
    if (vmm_system_init(sys, ship, &tmpl, src) != VMM_OK || vmm_invdyn_reg_init(id, sys) != VMM_OK) {
        vmm_err_set(err, "collinearity: system init failed");
        goto done;
    }
    for (r = 0; r < res->nruns; r++)
        for (i = 0; i < res->data[r].n; i++) {
            if (res->run_w && res->run_w[r] != 1.0) {
                /* the regression's run weight: the sample's rows scaled by sqrt(w) */
                vmm_real feat[3][VMM_MAX_TERMS], lab[3][VMM_LSQ_MAX_LABELS];
                vmm_real s = (vmm_real)sqrt(res->run_w[r]);
                size_t k;
                if (vmm_invdyn_rows(feat, lab, &id->sys, id->nfree,
                                    (const size_t(*)[VMM_MAX_TERMS])id->free_idx, id->ntied, id->tied_idx,
                                    VMM_STATE_AT(res->data[r].x, i), VMM_ACC_AT(res->data[r].acc, i),
                                    &res->data[r].c[i]) != VMM_OK)
                    continue;
                for (d = 0; d < 3; d++) {
                    for (k = 0; k < id->nfree[d]; k++) feat[d][k] *= s;
                    for (k = 0; k < id->acc[d].nl; k++) lab[d][k] *= s;
                    (void)vmm_lsq_add(&id->acc[d], feat[d], lab[d]);
                }
                continue;
            }
            (void)vmm_invdyn_reg_add(id, VMM_STATE_AT(res->data[r].x, i), VMM_ACC_AT(res->data[r].acc, i),
                                     &res->data[r].c[i]);
        }
    fprintf(f, "# multicollinearity (uncentred: the regressions have no intercept)\n");
    for (d = 0; d < 3; d++) {
        const vmm_lsq *acc = &id->acc[d];
        size_t p = acc->p, nc = acc->p + acc->nl, rank = 0;
        vmm_real ev[VMM_MAX_TERMS];
        double bch[VMM_MAX_TERMS], vifs[VMM_MAX_TERMS], maxdiff = 0;
        int status = 0;
        size_t minor = 0;
        const vmm_real *wp = NULL;
        char a[VMM_NAME_MAX], b[VMM_NAME_MAX];
        int any = 0;
        if (d == VMM_DOF_Y) {
            w[0] = 1;
            for (j = 0; j < id->ntied; j++)
                w[1 + j] = -vmm_model_tied_y(&res->model, id->tied_idx[j], res->model.N[id->tied_idx[j]]);
            wp = w;
        }
        if (vmm_lsq_solve(lr, acc, wp, (vmm_real)rank_tol) != VMM_OK) {
            fprintf(f, "%c: regression singular\n", "XYN"[d]);
            continue;
        }
        for (i = 0; i < p; i++)
            for (j = 0; j < p; j++) {
                size_t lo = i < j ? i : j, hi = i < j ? j : i;
                As[i * p + j] = acc->G[lo * nc + hi] / (lr->scale[i] * lr->scale[j]);
            }
        vmm_sym_eigenvalues(ev, As, p, work);
        for (i = 0; i < p; i++)
            if ((double)ev[i] > rank_tol * (double)ev[p - 1]) rank++;
        fprintf(f,
                "%c: %zu samples, %zu features, condition number %.4g (equilibrated X^T X; %.4g of the "
                "equilibrated design matrix), numerical rank %zu/%zu\n",
                "XYN"[d], acc -> n, p, (double)lr -> cond, sqrt((double)lr->cond), rank, p);
        fprintf(f, "%c:   VIF", "XYN"[d]);
        for (i = 0; i < p; i++) {
            /* VIF_j = (A_s^-1)_jj = cov_jj D_j^2 / sigma2 */
            double vif = vmm_collinearity_vif(lr, i);
            vifs[i] = vif;
            fprintf(f, " %s %.4g", name_of(a, sizeof a, &res->model, d, id->free_idx[d][i]), vif);
        }
        fprintf(f, "\n%c:   correlations |r| > 0.9:", "XYN"[d]);
        for (i = 0; i < p; i++)
            for (j = i + 1; j < p; j++)
                if (fabs((double)As[i * p + j]) > 0.9) {
                    fprintf(f, " %s~%s %.6f", name_of(a, sizeof a, &res->model, d, id->free_idx[d][i]),
                            name_of(b, sizeof b, &res->model, d, id->free_idx[d][j]), (double)As[i * p + j]);
                    any = 1;
                }
        if (!any) fprintf(f, " none");
        fprintf(f, "\n");
        if (vmm_cholmod_check(bch, &status, &minor, acc, wp, err)) goto done;
        for (i = 0; i < p; i++) {
            double den = fabs((double)lr->b[i]) > 0 ? fabs((double)lr->b[i]) : 1;
            double dd = fabs(bch[i] - (double)lr->b[i]) / den;
            if (dd > maxdiff) maxdiff = dd;
        }
        fprintf(f,
                "%c:   CHOLMOD: status %d, minor %zu of %zu (%s), max relative difference from the dense "
                "solve %.3g\n",
                "XYN"[d], status, minor, p, minor == p ? "positive definite" : "NOT positive definite",
                maxdiff);
        fprintf(
            f,
            "%c:   per term (identified: VIF <= %g and |value/se| >= %g; collinear: VIF > %g; weakly: VIF > "
            "%g)%s\n",
            "XYN"[d], VMM_IDENT_VIF_OK, VMM_IDENT_T_MIN, VMM_IDENT_VIF_OK, VMM_IDENT_VIF_WEAK,
            (double)lr -> cond > VMM_IDENT_COND_MAX
                              ? "; the equation is ill-conditioned (condition number of the "
                                "equilibrated X^T X above 1e8): its weak terms trade off"
                              : "");
        term_verdicts(f, res, id, d, lr, vifs);
    }
    rc = 0;
done:
    free(sys);
    free(id);
    free(lr);
    free(work);
    free(As);
    return rc;
}

int vmm_identify_dump_design(const char *prefix, const vmm_identify_result *res, const vmm_ship *ship,
                             vmm_thrust_source src, vmm_err *err)
{
    vmm_system *sys = malloc(sizeof *sys);
    vmm_lsq *acc = malloc(sizeof *acc);
    vmm_lsq_result *lr = malloc(sizeof *lr);
    vmm_model tmpl = res->model;
    int d, rc = -1;
    size_t r, i, j, k;
    (void)ship;
    if (!sys || !acc || !lr) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    if (vmm_system_init(sys, ship, &tmpl, src) != VMM_OK) {
        vmm_err_set(err, "design dump: system init failed");
        goto done;
    }
    for (d = 0; d < 3; d++) {
        char path[4096];
        FILE *f;
        vmm_ofile o;
        size_t p = res->nfree[d], nrow = 0;
        double t0, t_c;
        vmm_real *rows;
        size_t cap = 0;
        for (r = 0; r < res->nruns; r++) cap += res->data[r].n;
        rows = malloc(cap * (p + 1) * sizeof *rows);
        if (!rows) {
            vmm_err_set(err, "out of memory");
            goto done;
        }
        /* rows: the free features and the label (fixed and tied terms moved to it, tied with the
           identified N) */
        for (r = 0; r < res->nruns; r++)
            for (i = 0; i < res->data[r].n; i++) {
                vmm_real resid[3], lab[3], F[3], prime[VMM_NPRIME], vals[VMM_MAX_TERMS];
                const vmm_real *xi = VMM_STATE_AT(res->data[r].x, i), *ai = VMM_ACC_AT(res->data[r].acc, i);
                if (vmm_invdyn_residual(resid, lab, sys, &res->model, xi, ai, &res->data[r].c[i]) != VMM_OK)
                    continue;
                (void)vmm_invdyn(F, prime, sys, xi, ai, &res->data[r].c[i]);
                (void)vmm_model_monomials(vals, &res->model, (vmm_dof)d, prime);
                for (j = 0; j < p; j++) rows[nrow * (p + 1) + j] = vals[res->free_idx[d][j]];
                rows[nrow * (p + 1) + p] = lab[d];
                nrow++;
            }
        /* our accumulate + solve over exactly these rows, timed */
        t0 = vmm_wall_seconds();
        for (k = 0; k < 5; k++) {
            vmm_lsq_init(acc, p, 1);
            for (i = 0; i < nrow; i++) vmm_lsq_add(acc, rows + i * (p + 1), rows + i * (p + 1) + p);
            vmm_lsq_solve(lr, acc, NULL, 0);
        }
        t_c = (vmm_wall_seconds() - t0) / 5;
        snprintf(path, sizeof path, "%s_%c.csv", prefix, "XYN"[d]);
        if (vmm_ofile_open(&o, path, err)) {
            free(rows);
            goto done;
        }
        f = o.f;
        fprintf(f, "# vmm_time_s %.9g\n# vmm_b", t_c);
        for (j = 0; j < p; j++) fprintf(f, " %.17g", (double)lr->b[j]);
        fprintf(f, "\n# vmm_se");
        for (j = 0; j < p; j++) fprintf(f, " %.17g", (double)lr->se[j]);
        fprintf(f, "\n");
        for (j = 0; j < p; j++) {
            char name[VMM_NAME_MAX];
            vmm_model_term_name(name, sizeof name, &res->model, (vmm_dof)d, res->free_idx[d][j]);
            fprintf(f, "%s,", name);
        }
        fprintf(f, "label\n");
        for (i = 0; i < nrow; i++) {
            for (j = 0; j <= p; j++)
                fprintf(f, "%.17g%c", (double)rows[i * (p + 1) + j], j == p ? '\n' : ',');
        }
        free(rows);
        if (vmm_ofile_commit(&o, err)) goto done;
    }
    rc = 0;
done:
    free(sys);
    free(acc);
    free(lr);
    return rc;
}

double vmm_collinearity_vif(const vmm_lsq_result *lr, size_t i)
{
    size_t p = lr->p;
    if (i >= p || !(lr->sigma2 > 0)) return NAN;
    return (double)(lr->cov[i * p + i] * lr->scale[i] * lr->scale[i] / lr->sigma2);
}

int vmm_identify_warnings(FILE *f, const char *prefix, const vmm_identify_result *res, double vif_max)
{
    static const struct {
        const char *name;
        int sign; /* the expected sign */
        const char *why;
    } expect[] = {{"Yv", -1, "sway damping"},
                  {"Nr", -1, "yaw damping"},
                  {"Ydelta", 1, "rudder force"},
                  {"Ndelta", -1, "rudder aft of midship"}};
    int d, nw = 0;
    size_t i, k;
    char nm[VMM_NAME_MAX + 1];
    for (d = 0; d < 3; d++) {
        const vmm_lsq_result *lr = &res->reg[d];
        const vmm_real *c = vmm_model_coef_c(&res->model, (vmm_dof)d);
        for (i = 0; i < res->nfree[d] && i < lr->p; i++) {
            double vif = vmm_collinearity_vif(lr, i);
            size_t t = res->free_idx[d][i];
            if (vmm_model_term_name(nm, sizeof nm, &res->model, (vmm_dof)d, t) != VMM_OK) continue;
            if (isfinite(vif) && vif > vif_max) {
                fprintf(f,
                        "%swarning: %s has VIF %.4g (above %g): these runs hardly separate it from the other "
                        "terms, its value and sign are unreliable (--report lists the correlations)\n",
                        prefix, nm, vif, vif_max);
                nw++;
            }
            for (k = 0; k < sizeof expect / sizeof expect[0]; k++)
                if (!strcmp(nm, expect[k].name) && (double)c[t] * expect[k].sign < 0) {
                    fprintf(f, "%swarning: %s = %.6g: the method expects %s (%s)\n", prefix, nm, (double)c[t],
                            expect[k].sign < 0 ? "a negative value" : "a positive value", expect[k].why);
                    nw++;
                }
        }
    }
    return nw;
}
