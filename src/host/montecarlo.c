/* src/host/montecarlo.c -- coefficient covariances beside parameter files, and Monte Carlo
 * draws from N(mean, covariance) with tied terms following N (method.md sec. 10). */
#include "vmm/host/montecarlo.h"
#include "vmm/host/num.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void free_terms(vmm_model_cov *mc, const vmm_model *model)
{
    int d;
    size_t k;
    mc->n = 0;
    for (d = 0; d < 3; d++) {
        const unsigned char *fl = vmm_model_flags_c(model, (vmm_dof)d);
        size_t n = vmm_model_nterms(model, (vmm_dof)d);
        mc->nfree[d] = 0;
        for (k = 0; k < n; k++)
            if (fl[k] == VMM_TERM_FREE) mc->free_idx[d][mc->nfree[d]++] = k;
        mc->n += mc->nfree[d];
    }
}

size_t vmm_model_cov_pos(const vmm_model_cov *mc, vmm_dof d, size_t i)
{
    size_t off = 0;
    int e;
    for (e = 0; e < (int)d; e++) off += mc->nfree[e];
    return off + i;
}

void vmm_model_cov_from_result(vmm_model_cov *mc, const vmm_identify_result *res)
{
    int d;
    size_t i, j, n;
    memset(mc, 0, sizeof *mc);
    free_terms(mc, &res->model);
    n = mc->n;
    if (res->refined) {
        if (res->oem.ncoef != n) return; /* cannot happen: the same free terms */
        memcpy(mc->cov, res->oem.cov, n * n * sizeof *mc->cov);
        return;
    }
    for (d = 0; d < 3; d++) {
        size_t p = res->reg[d].p, off = vmm_model_cov_pos(mc, (vmm_dof)d, 0);
        if (p != mc->nfree[d]) continue; /* cannot happen for a solved result */
        for (i = 0; i < p; i++)
            for (j = 0; j < p; j++) mc->cov[(off + i) * n + off + j] = (double)res->reg[d].cov[i * p + j];
    }
}

void vmm_model_cov_from_se(vmm_model_cov *mc, const vmm_model *model)
{
    int d;
    size_t i;
    memset(mc, 0, sizeof *mc);
    free_terms(mc, model);
    for (d = 0; d < 3; d++) {
        const vmm_real *se = vmm_model_se_c(model, (vmm_dof)d);
        for (i = 0; i < mc->nfree[d]; i++) {
            double s = (double)se[mc->free_idx[d][i]];
            size_t q = vmm_model_cov_pos(mc, (vmm_dof)d, i);
            mc->cov[q * mc->n + q] = s * s;
        }
    }
}

/* name of joint position q */
static void pos_name(char *buf, size_t size, const vmm_model_cov *mc, const vmm_model *model, size_t q)
{
    int d;
    for (d = 0; d < 3; d++) {
        if (q < mc->nfree[d]) {
            vmm_model_term_name(buf, size, model, (vmm_dof)d, mc->free_idx[d][q]);
            return;
        }
        q -= mc->nfree[d];
    }
    snprintf(buf, size, "?");
}

int vmm_model_cov_write(const vmm_model_cov *mc, const vmm_model *model, const char *path, vmm_err *err)
{
    FILE *f = fopen(path, "w");
    size_t i, j, n = mc->n;
    if (!f) return vmm_err_set(err, "%s: cannot write: %s", path, strerror(errno));
    fprintf(f, "# coefficient covariance of the %s (prime units) over its free terms; pairs not listed are 0\n"
               "# cov NAME1 NAME2 value\n", vmm_model_kind_name(model->kind));
    for (i = 0; i < n; i++)
        for (j = i; j < n; j++) {
            char a[VMM_NAME_MAX], b[VMM_NAME_MAX];
            if (j != i && mc->cov[i * n + j] == 0) continue;
            pos_name(a, sizeof a, mc, model, i);
            pos_name(b, sizeof b, mc, model, j);
            fprintf(f, "cov %s %s %.17g\n", a, b, mc->cov[i * n + j]);
        }
    if (fclose(f)) return vmm_err_set(err, "%s: write failed: %s", path, strerror(errno));
    return 0;
}

int vmm_model_cov_read(vmm_model_cov *mc, const vmm_model *model, const char *path, vmm_err *err)
{
    FILE *f = fopen(path, "r");
    char line[512];
    size_t lineno = 0;
    if (!f) return 1;
    memset(mc, 0, sizeof *mc);
    free_terms(mc, model);
    while (fgets(line, sizeof line, f)) {
        char kw[16], a[64], b[64], extra[8];
        double v;
        vmm_dof da, db;
        size_t ka, kb, i, ia = (size_t)-1, ib = (size_t)-1;
        char *h = strchr(line, '#');
        int n;
        lineno++;
        if (h) *h = '\0';
        n = sscanf(line, "%15s %63s %63s %lf %7s", kw, a, b, &v, extra);
        if (n <= 0) continue;
        if (n != 4 || strcmp(kw, "cov")) {
            fclose(f);
            return vmm_err_set(err, "%s:%zu: expected 'cov NAME1 NAME2 value'", path, lineno);
        }
        if (!isfinite(v)) {
            fclose(f);
            return vmm_err_set(err, "%s:%zu: field 'value': not a finite number", path, lineno);
        }
        if (vmm_model_find_term(model, a, &da, &ka) != VMM_OK || vmm_model_find_term(model, b, &db, &kb) != VMM_OK) {
            fclose(f);
            return vmm_err_set(err, "%s:%zu: '%s' '%s' are not two terms of the %s", path, lineno, a, b,
                               vmm_model_kind_name(model->kind));
        }
        for (i = 0; i < mc->nfree[da]; i++)
            if (mc->free_idx[da][i] == ka) ia = vmm_model_cov_pos(mc, da, i);
        for (i = 0; i < mc->nfree[db]; i++)
            if (mc->free_idx[db][i] == kb) ib = vmm_model_cov_pos(mc, db, i);
        if (ia == (size_t)-1 || ib == (size_t)-1) {
            fclose(f);
            return vmm_err_set(err, "%s:%zu: '%s' or '%s' is fixed or tied (no covariance)", path, lineno, a, b);
        }
        mc->cov[ia * mc->n + ib] = v;
        mc->cov[ib * mc->n + ia] = v;
    }
    fclose(f);
    return 0;
}

/* factors mc->cov (already in place) */
static int mc_factor(vmm_mc *mc, const vmm_model *mean, vmm_err *err)
{
    mc->mean = *mean;
    mc->jitter = 0;
    memset(mc->L, 0, sizeof mc->L);
    if (mc->cov.n && vmm_chol_psd_d(mc->L, mc->cov.cov, mc->cov.n, &mc->jitter))
        return vmm_err_set(err, "the coefficient covariance is not positive semidefinite");
    return 0;
}

int vmm_mc_init(vmm_mc *mc, const vmm_model *mean, const vmm_model_cov *cov, vmm_err *err)
{
    if (cov != &mc->cov) mc->cov = *cov;
    return mc_factor(mc, mean, err);
}

int vmm_mc_init_params(vmm_mc *mc, const vmm_model *mean, const char *params_path, int *from_se,
                       char *cov_path, size_t size, vmm_err *err)
{
    char cpath[4096];
    int st;
    snprintf(cpath, sizeof cpath, "%s.cov", params_path);
    if (cov_path && size) snprintf(cov_path, size, "%s", cpath);
    st = vmm_model_cov_read(&mc->cov, mean, cpath, err);
    if (st < 0) return -1;
    if (st == 1) vmm_model_cov_from_se(&mc->cov, mean);
    if (from_se) *from_se = st == 1;
    return mc_factor(mc, mean, err);
}

int vmm_mc_draw(vmm_model *out, const vmm_mc *mc, vmm_rng *rng)
{
    int d;
    size_t i, q = 0, n = mc->cov.n;
    double mean[VMM_COV_MAX], draw[VMM_COV_MAX];
    *out = mc->mean;
    if (!n) return vmm_model_apply_ties(out) == VMM_OK ? 0 : -1;
    for (d = 0; d < 3; d++) {
        const vmm_real *coef = vmm_model_coef_c(out, (vmm_dof)d);
        for (i = 0; i < mc->cov.nfree[d]; i++) mean[q++] = (double)coef[mc->cov.free_idx[d][i]];
    }
    vmm_rng_mvn(draw, mean, mc->L, n, rng);
    q = 0;
    for (d = 0; d < 3; d++) {
        vmm_real *coef = vmm_model_coef(out, (vmm_dof)d);
        for (i = 0; i < mc->cov.nfree[d]; i++) coef[mc->cov.free_idx[d][i]] = (vmm_real)draw[q++];
    }
    return vmm_model_apply_ties(out) == VMM_OK ? 0 : -1;
}

static double percentile(const double *sorted, size_t n, double p)
{
    double pos = p / 100.0 * (double)(n - 1);
    size_t i = (size_t)pos;
    double fr = pos - (double)i;
    if (i + 1 >= n) return sorted[n - 1];
    return sorted[i] * (1 - fr) + sorted[i + 1] * fr;
}

int vmm_predict_monte_carlo(FILE *f, const vmm_system *sys, const vmm_manoeuvre *man,
                            const vmm_sim_opts *opts, const char *params_path, int n,
                            uint64_t seed, vmm_err *err)
{
    static const char *const tnames[3] = {"advance", "transfer", "tactical_diameter"};
    static const char *const znames[2] = {"first_overshoot", "second_overshoot"};
    vmm_mc *m = malloc(sizeof *m);
    vmm_system *s = malloc(sizeof *s);
    double *vals[3] = {NULL, NULL, NULL};
    char cpath[4096];
    vmm_rng rng;
    int i, k, nm = man->kind == VMM_MAN_ZIGZAG ? 2 : 3, rc = -1, from_se = 0;
    size_t nok = 0, nfail = 0;
    if (!m || !s) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    if (n < 1) {
        vmm_err_set(err, "--monte-carlo %d: at least 1 draw", n);
        goto done;
    }
    for (k = 0; k < nm; k++)
        if (!(vals[k] = malloc((size_t)n * sizeof *vals[k]))) {
            vmm_err_set(err, "out of memory");
            goto done;
        }
    if (vmm_mc_init_params(m, &sys->model, params_path, &from_se, cpath, sizeof cpath, err)) goto done;
    if (from_se)
        fprintf(f, "# covariance: the standard errors of %s (no %s; correlations ignored)\n", params_path, cpath);
    else
        fprintf(f, "# covariance: %s\n", cpath);
    vmm_rng_seed(&rng, seed);
    for (i = 0; i < n; i++) {
        vmm_model draw;
        vmm_manoeuvre mi = *man;
        vmm_metrics met;
        vmm_err e2 = VMM_ERR_INIT;
        if (vmm_mc_draw(&draw, m, &rng) || vmm_system_init(s, &sys->ship, &draw, sys->thrust_source) != VMM_OK ||
            vmm_predict_manoeuvre(&met, s, &mi, opts, NULL, &e2)) {
            nfail++;
            continue;
        }
        if (nm == 3) {
            vals[0][nok] = met.advance;
            vals[1][nok] = met.transfer;
            vals[2][nok] = met.tactical_diameter;
        } else {
            vals[0][nok] = met.first_overshoot;
            vals[1][nok] = met.second_overshoot;
        }
        nok++;
    }
    if (nok == 0) {
        vmm_err_set(err, "Monte Carlo: none of the %d draws completed the manoeuvre", n);
        goto done;
    }
    fprintf(f, "draws %zu\n", nok);
    for (k = 0; k < nm; k++) {
        double mean = 0;
        size_t j;
        const char *name = nm == 3 ? tnames[k] : znames[k];
        for (j = 0; j < nok; j++) mean += vals[k][j];
        mean /= (double)nok;
        qsort(vals[k], nok, sizeof *vals[k], vmm_cmp_double);
        fprintf(f, "%s_mean %.6g\n%s_p2.5 %.6g\n%s_p97.5 %.6g\n", name, mean, name, percentile(vals[k], nok, 2.5),
                name, percentile(vals[k], nok, 97.5));
    }
    fprintf(f, "draws_failed %zu\n", nfail);
    rc = 0;
done:
    for (k = 0; k < 3; k++) free(vals[k]);
    free(m);
    free(s);
    return rc;
}
