/*
 * oem.c -- output-error refinement (vmm/host/oem.h): Levenberg-Marquardt over the free
 * coefficients and the runs' initial states, the positions and heading simulated by RK4 with
 * the measured controls.
 */
#include "vmm/host/oem.h"
#include "vmm/host/io.h"
#include "vmm/host/num.h"
#include "oem_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/captive.h"
#include "vmm/host/clock.h"
#include "vmm/host/oem_sens.h"
#include "vmm/host/sim.h" /* vmm_sim_rk4_step */

#include "vmm/invdyn.h"

void vmm_oem_opts_default(vmm_oem_opts *o)
{
    memset(o, 0, sizeof *o);
    o->max_iter = 40;
    o->rtol = 1e-9;
    o->gtol = 1e-3;
    o->xtol = 1e-4;
    o->prior_cov = NULL;
    o->prior_weight = 1;
    o->sigma_pos = 0.05 / 3;
    o->sigma_psi = 0.5 / 3 * VMM_PI_D / 180;
    o->psi_weight = 1;
    o->r_weight = 0;
    o->sigma_r = 0;
    o->run_weight = VMM_OEM_RUN_WEIGHT_SAMPLES;
    o->progress = 0;
    o->threads = 0;
    o->fd_sensitivities = 0;
    o->captive = NULL;
    o->captive_thrust = 0;
    o->captive_info[0] = o->captive_info[1] = o->captive_info[2] = 1;
    o->free_masses = 0;
    o->stability_min = NAN;
    o->stability_sigma = 1e-8;
    o->max_step = 0.05;
}

/* C and the four linear derivatives (Y_v Y_r N_v N_r) of a model at u' = 1, v' = r' = delta = T'
 * = 0: each term's monomial derivative there (vmm_model_term_eval: the rudder feature's too),
 * times its coefficient */
static double stability_of(double *deriv, const vmm_model *m, double m_p, double xG_p)
{
    double D[4] = {0, 0, 0, 0};
    int dof;
    for (dof = VMM_DOF_Y; dof <= VMM_DOF_N; dof++) {
        const vmm_term *t = vmm_model_terms(m, (vmm_dof)dof);
        const vmm_real *c = vmm_model_coef_c(m, (vmm_dof)dof);
        const unsigned char *fl = vmm_model_flags_c(m, (vmm_dof)dof);
        size_t k, n = vmm_model_nterms(m, (vmm_dof)dof);
        for (k = 0; k < n; k++) {
            vmm_real d[5];
            if (fl[k] == VMM_TERM_ABSENT || c[k] == 0) continue;
            (void)vmm_model_term_eval(m, (vmm_dof)dof, &t[k].e, 1, 0, 0, 0, 0, d);
            D[2 * (dof - VMM_DOF_Y)] += (double)c[k] * (double)d[1];
            D[2 * (dof - VMM_DOF_Y) + 1] += (double)c[k] * (double)d[2];
        }
    }
    if (deriv) memcpy(deriv, D, sizeof D);
    return D[0] * (D[3] - m_p * xG_p) - D[2] * (D[1] - m_p);
}

double vmm_course_stability(double *deriv, const vmm_system *sys)
{
    return stability_of(deriv, &sys->model, (double)sys->m_p, (double)sys->xG_p);
}

/* the two masses the one tie joins, in vmm_added_mass_name order */
enum { MASS_YRDOT = 2, MASS_NVDOT = 3 };

/* index of the added mass named b[0..n-1], or VMM_N_ADDED_MASS */
static size_t mass_index(const char *b, size_t n)
{
    size_t i;
    for (i = 0; i < VMM_N_ADDED_MASS; i++)
        if (strlen(vmm_added_mass_name(i)) == n && !strncmp(b, vmm_added_mass_name(i), n)) break;
    return i;
}

int vmm_oem_parse_masses(unsigned *bits, const char *list, vmm_err *err)
{
    const char *p = list ? list : "";
    size_t item = 0;
    *bits = 0;
    for (;;) {
        const char *b, *eq;
        const size_t n = vmm_list_next(&p, &b);
        size_t i, i2, n1;
        if (!n) break;
        if (n == 3 && !strncmp(b, "all", 3)) {
            if (*bits) return vmm_err_set(err, "added-mass list: 'all' together with names");
            *bits = (1u << VMM_N_ADDED_MASS) - 1;
            continue;
        }
        eq = memchr(b, '=', n);
        n1 = eq ? (size_t)(eq - b) : n;
        item++;
        if (eq && (n1 == 0 || n1 + 1 == n)) /* "Yrdot = Nvdot" is three items: "=" names nothing */
            return vmm_err_set(err,
                               "added-mass list: item %zu '%.*s': unknown name '' %s '=' (the tie is "
                               "written Yrdot=Nvdot, without blanks)",
                               item, (int)(n < 40 ? n : 40), b, n1 == 0 ? "before" : "after");
        i = mass_index(b, n1);
        if (i == VMM_N_ADDED_MASS)
            return vmm_err_set(err,
                               "added-mass list: unknown name '%.*s' (expected Xudot Yvdot Yrdot Nvdot "
                               "Nrdot, Yrdot=Nvdot or all)",
                               (int)(n1 < 40 ? n1 : 40), b);
        if (*bits & (1u << i)) return vmm_err_set(err, "added-mass list: duplicate name '%.*s'", (int)n1, b);
        *bits |= 1u << i;
        if (!eq) continue;
        i2 = mass_index(eq + 1, n - n1 - 1);
        if (i2 == VMM_N_ADDED_MASS)
            return vmm_err_set(err,
                               "added-mass list: tie '%.*s': unknown name '%.*s' (the one tie: Yrdot=Nvdot)",
                               (int)(n < 40 ? n : 40), b, (int)(n - n1 - 1 < 40 ? n - n1 - 1 : 40), eq + 1);
        if (i2 == i)
            return vmm_err_set(err, "added-mass list: tie '%.*s': a mass tied to itself",
                               (int)(n < 40 ? n : 40), b);
        if (!((i == MASS_YRDOT && i2 == MASS_NVDOT) || (i == MASS_NVDOT && i2 == MASS_YRDOT)))
            return vmm_err_set(err,
                               "added-mass list: tie '%.*s': only Yrdot=Nvdot (the added-mass matrix's "
                               "symmetry, both over 1/2 rho L^4) can be tied",
                               (int)(n < 40 ? n : 40), b);
        if (*bits & (1u << i2))
            return vmm_err_set(err, "added-mass list: duplicate name '%.*s'", (int)(n - n1 - 1), eq + 1);
        *bits |= (1u << i2) | VMM_OEM_TIE_YRDOT_NVDOT;
    }
    if (!*bits)
        return vmm_err_set(err, "added-mass list: empty (expected Xudot Yvdot Yrdot Nvdot Nrdot, Yrdot=Nvdot "
                                "or all)");
    return 0;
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
    free(r->npos);
    r->rmse_start = r->rmse = r->x_init = NULL;
    r->npos = NULL;
    r->nruns = 0;
}

/* residuals per sample at most: x0, y0, psi and, with vmm_oem_opts.r_weight > 0, r */
#define NZ_MAX 4

/* one span: its samples on the simulation's grid (every K-th row from the first, and the
 * last) copied out (into the problem's workspace), each measurement the mean of those of its
 * window (load_span) */
typedef struct orun {
    size_t n;         /* samples on the grid */
    size_t nrow, K;   /* the span's rows, rows per step (max_step) */
    double *t;        /* [n] */
    size_t nz;        /* residuals per sample: 3 (x0, y0, psi), or 4 (and r) with r_weight > 0 */
    double *z;        /* [n*nz] measured x0, y0, psi (and r): the means of the grid samples' windows */
    double *sw;       /* [n*nz] the square roots of the measurements averaged into z (the
                         residual's weight; 1 at K = 1) */
    vmm_controls *c;  /* [n] */
    vmm_controls *cm; /* [n] the controls at the midpoint of the step from sample i to i + 1 */
    const char *name;
    const vmm_run *run;
    size_t row0;           /* first row in run */
    size_t nmeas;          /* measured (non-NaN) elements of z */
    size_t roff;           /* offset of its residuals [n*nz] in the problem's residual arrays */
    int dropped;           /* 1: its simulation with the start model fails: no residuals, its
                           initial state held */
    size_t chunk0, nchunk; /* its sensitivity chunks (vmm_oem_sens_nchunks): the problem's
                              chunks chunk0 .. chunk0 + nchunk - 1 */
} orun;

/* The model parameters (before the initial states): parameter j < ncoef is coefficient k[j]
 * of dof d[j]; ncoef <= j < nc is added mass k[j] (vmm_added_mass_name order, d[j] = PM_MASS)
 * and mass k2[j] too (the tie Yrdot = Nvdot; k2[j] = k[j] untied). */
enum { PM_MASS = 3, PM_MAX = 3 * VMM_MAX_TERMS + VMM_N_ADDED_MASS };
typedef struct pmap {
    vmm_model m;
    size_t nc;    /* coefficients and masses */
    size_t ncoef; /* coefficients */
    int d[PM_MAX];
    size_t k[PM_MAX];
    size_t k2[PM_MAX];
} pmap;

/* the model's added mass i (0..4) */
static vmm_real *mass_of(vmm_model *m, size_t i)
{
    vmm_real *q = NULL;
    (void)vmm_model_added_mass(&q, m, vmm_added_mass_name(i));
    return q;
}

static void pmap_put(vmm_model *m, const pmap *pm, const double *p)
{
    size_t j;
    *m = pm->m;
    for (j = 0; j < pm->nc; j++) {
        if (pm->d[j] == PM_MASS) {
            *mass_of(m, pm->k[j]) = (vmm_real)p[j];
            *mass_of(m, pm->k2[j]) = (vmm_real)p[j];
        } else vmm_model_coef(m, (vmm_dof)pm->d[j])[pm->k[j]] = (vmm_real)p[j];
    }
    (void)vmm_model_apply_ties(m);
}

/* the measured controls of step i of a run, linearly interpolated: the samples at the ends, the
 * log's at the midpoint (o->cm) */
typedef struct step_controls {
    const orun *o;
    size_t i;
    vmm_controls cm;
} step_controls;

static int step_controls_at(void *u, vmm_controls *c, int stage, double t, const double *x, vmm_err *err)
{
    const step_controls *sc = u;
    (void)t;
    (void)x;
    (void)err;
    *c = stage == 0 ? sc->o->c[sc->i] : stage == 3 ? sc->o->c[sc->i + 1] : sc->cm;
    return 0;
}

/* Weighted residuals res[n*o->nz] of run o simulated from x_init with sys; xc (when not NULL)
 * [VMM_NX * o->nchunk] the simulated state at the first sample of each sensitivity chunk. On
 * failure -1 with *t_fail and *st (the step that failed). */
static int residuals(double *res, double *xc, const vmm_system *sys, const orun *o, const double *x_init,
                     const double *w, double *t_fail, vmm_status *st)
{
    double x[VMM_NX], k1[VMM_NX];
    step_controls sc;
    size_t i, c = 0;
    int j;
    sc.o = o;
    for (j = 0; j < VMM_NX; j++) x[j] = x_init[j];
    for (i = 0; i < o->n; i++) {
        const double *z = o->z + i * o->nz;
        if (xc && c < o->nchunk && i == vmm_oem_sens_chunk_start(o->n, c)) {
            for (j = 0; j < VMM_NX; j++) VMM_STATE_AT(xc, c)[j] = x[j];
            c++;
        }
        /* a missing measurement (NaN) has no residual */
        const double *sw = o->sw + i * o->nz;
        double *e = res + i * o->nz;
        e[0] = isnan(z[0]) ? 0 : sw[0] * ((z[0] - x[VMM_X0]) / w[0]);
        e[1] = isnan(z[1]) ? 0 : sw[1] * ((z[1] - x[VMM_Y0]) / w[1]);
        e[2] = isnan(z[2]) ? 0 : sw[2] * (vmm_wrap_pi(z[2] - x[VMM_PSI]) / w[2]);
        if (o->nz > 3) e[3] = isnan(z[3]) ? 0 : sw[3] * ((z[3] - x[VMM_R]) / w[3]);
        if (!isfinite(e[0]) || !isfinite(e[1]) || !isfinite(e[2]) || (o->nz > 3 && !isfinite(e[3]))) {
            *t_fail = o->t[i];
            *st = VMM_ENONFINITE;
            return -1;
        }
        if (i + 1 < o->n) {
            sc.i = i;
            sc.cm = o->cm[i];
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

/* Position RMSE [m] of a run from its weighted residuals res[n*nz] (x0, y0 weighted by
 * sigma_pos and sw) over its samples with both positions measured: at K > 1 against the
 * windows' means. */
static double position_rmse(const double *res, const orun *o, double sigma_pos)
{
    double s = 0;
    size_t i, k = 0;
    for (i = 0; i < o->n; i++)
        if (!isnan(o->z[i * o->nz + VMM_X0]) && !isnan(o->z[i * o->nz + VMM_Y0])) {
            const double *e = res + i * o->nz, *sw = o->sw + i * o->nz;
            const double ex = e[VMM_X0] / sw[VMM_X0], ey = e[VMM_Y0] / sw[VMM_Y0];
            s += ex * ex + ey * ey;
            k++;
        }
    return k ? sigma_pos * sqrt(s / (double)k) : NAN;
}

/* name of parameter j for messages */
static void param_name(char *buf, size_t size, const pmap *pm, const orun *runs, size_t j)
{
    static const char *const st[VMM_NX] = {"x0", "y0", "psi", "u", "v", "r"};
    if (j < pm->nc && pm->d[j] == PM_MASS) {
        if (pm->k2[j] != pm->k[j])
            snprintf(buf, size, "%s=%s", vmm_added_mass_name(pm->k[j]), vmm_added_mass_name(pm->k2[j]));
        else snprintf(buf, size, "%s", vmm_added_mass_name(pm->k[j]));
    } else if (j < pm->nc) {
        if (vmm_model_term_name(buf, size, &pm->m, (vmm_dof)pm->d[j], pm->k[j]) != VMM_OK)
            snprintf(buf, size, "?");
    } else {
        size_t q = j - pm->nc;
        snprintf(buf, size, "initial %s of %s", st[q % VMM_NX], runs[q / VMM_NX].name);
    }
}

/* The problem: the runs, the free coefficients, the weights and one workspace (a single
 * allocation holding the runs' rows, the parameter vectors, the normal matrices, the
 * sensitivity columns and the residuals). */
typedef struct oem_problem {
    const vmm_ship *ship;
    vmm_thrust_source src;
    orun *runs; /* [nruns] */
    size_t nruns;
    pmap *pm;
    vmm_system *sys;
    size_t nz;        /* residuals per sample (orun.nz) */
    double w[NZ_MAX]; /* sigma_pos, sigma_pos, sigma_psi, sigma_r (each over sqrt(its weight)) */
    size_t np;        /* pm->nc + VMM_NX * nruns parameters */
    size_t nobs;      /* measured values */
    size_t nmax;      /* samples of the longest run */
    double *p, *pt;   /* [np] the parameters, the trial point */
    double *A, *M;    /* [np*np] J^T J, its damped or equilibrated copy (factored) */
    double *g, *dl;   /* [np] -J^T res, the step (or the equilibration scales) */
    double *dprev;    /* [np] the last accepted Gauss-Newton step, scaled by sqrt(A_jj) */
    int has_dprev;
    double *Rb, *Rt;       /* [xoff + VMM_NX * nchunks] residuals at p and at pt (run r's at
                              runs[r].roff), then the simulated states at the chunks' starts */
    size_t xoff, nchunks;  /* nz * sum n; the sensitivity chunks of all runs */
    vmm_controls *call;    /* [the longest run's rows] scratch of the loading */
    double *t_all, *z_all; /* [sum n], [nz * sum n] the runs' times and measurements */
    double *sw_all;        /* [nz * sum n] their weights (orun.sw) */
    vmm_controls *c_all;   /* [sum n] the runs' controls */
    vmm_controls *cm_all;  /* [sum n] the runs' controls at each step's midpoint */
    int has_prior;         /* Pinfo set or some xinfo > 0 */
    double *Pinfo;         /* [ncoef*ncoef] prior_weight C^-1 of the coefficient prior, or NULL */
    double *xinfo;         /* [VMM_NX * nruns] 1/x_sigma^2 of the initial-state priors (0: none) */
    double *p0;            /* [np] the priors' means: the start coefficients and x_init */
    size_t nsens_fail;     /* sensitivity columns whose simulation failed both ways (left 0) */
    int threads;           /* threads of the sensitivity pass (<= 0: the online processors) */
    int fd_sens;           /* 1: every sensitivity by forward differences */
    int one_of_many;       /* 1: one span of a fit over several (vmm_oem_partial_run): a run whose
                              sensitivity simulation fails is left out as in a fit of several */
    void *block;           /* the workspace */
    /* hybrid output error: the captive tests (ncap 0: none) */
    size_t ncap;
    double *cap_prime; /* [ncap*VMM_NPRIME] primed conditions, the thrust fixed at loading */
    double *cap_meas;  /* [ncap*3] measured X' Y' N' */
    double *cap_r;     /* [ncap*3] weighted residuals at the point of the last captive_res */
    double *cap_cols;  /* [ncoef*ncap*3] their sensitivities to the coefficients */
    double cap_sw[3];  /* sqrt(captive_info) per dof */
    void *cap_block;
    int check_mass; /* 1: added masses are parameters: a model whose mass matrix is not positive
                       definite fails like a simulation */
    /* the course-stability row (has_stab 0: none): min(0, C - stab_min) / stab_sigma */
    int has_stab;
    double stab_min, stab_sigma, stab_mp, stab_xgp;
    double stab_col[3 * VMM_MAX_TERMS]; /* its sensitivities to the coefficients */
} oem_problem;

/* The weighted residual of the course-stability row of model m: 0 while the criterion C >=
 * stab_min, else (C - stab_min) / stab_sigma */
static double stab_res(const oem_problem *P, const vmm_model *m)
{
    double C = stability_of(NULL, m, P->stab_mp, P->stab_xgp);
    return C < P->stab_min ? (C - P->stab_min) / P->stab_sigma : 0;
}

/* Weighted captive residuals r[ncap*3] = sqrt(info_d) (measured - model force) of model m;
 * 0, or -1 with *st. */
static int captive_res(double *r, const oem_problem *P, const vmm_model *m, vmm_status *st)
{
    size_t i;
    int d;
    for (i = 0; i < P->ncap; i++) {
        const double *pr = P->cap_prime + i * VMM_NPRIME;
        vmm_real F[3];
        *st = vmm_model_forces(F, m, (vmm_real)pr[VMM_PU], (vmm_real)pr[VMM_PV], 0, (vmm_real)pr[VMM_PDELTA],
                               (vmm_real)pr[VMM_PT]);
        if (*st != VMM_OK) return -1;
        for (d = 0; d < 3; d++) r[3 * i + d] = P->cap_sw[d] * (P->cap_meas[3 * i + d] - (double)F[d]);
    }
    return 0;
}

/* 1 when the system's mass matrix is positive definite (as vmm_params_read requires) */
static int mass_pd(const vmm_system *sys)
{
    return (double)sys->Mu > 0 && (double)sys->Mvv > 0 && (double)sys->Mrr > 0 && (double)sys->S > 0;
}

/* the initial state of run r in a parameter vector */
static double *x_init_of(const oem_problem *P, double *p, size_t r)
{
    return VMM_STATE_AT(p + P->pm->nc, r);
}

/* The priors' part of J at p: W (p - p0)^T C^-1 (p - p0) over the coefficients plus
 * sum ((x - x_init)/x_sigma)^2 over the initial states that have a prior. */
static double prior_cost(const oem_problem *P, const double *p)
{
    size_t a, b, nc = P->pm->ncoef, q, nm = P->pm->nc;
    double s = 0;
    if (P->Pinfo)
        for (a = 0; a < nc; a++)
            for (b = 0; b < nc; b++) s += (p[a] - P->p0[a]) * P->Pinfo[a * nc + b] * (p[b] - P->p0[b]);
    for (q = 0; q < VMM_NX * P->nruns; q++)
        if (P->xinfo[q] > 0) s += P->xinfo[q] * (p[nm + q] - P->p0[nm + q]) * (p[nm + q] - P->p0[nm + q]);
    return s;
}

/* cost_at's simulations, one per run, on threads: run r's residuals into R + roff, their sum
 * of squares ss[r], or fail[r] with its time and status */
typedef struct cost_pass {
    const oem_problem *P;
    double *R, *ss, *tf;
    const double *p;
    int *fail;
    vmm_status *stv;
} cost_pass;

static void cost_one(void *ctx, size_t r, int worker)
{
    const cost_pass *cp = ctx;
    const oem_problem *P = cp->P;
    double *res = cp->R + P->runs[r].roff;
    (void)worker;
    cp->fail[r] = 0;
    cp->ss[r] = 0;
    cp->tf[r] = NAN;
    if (P->runs[r].dropped) {
        memset(res, 0, P->nz * P->runs[r].n * sizeof *res);
        return;
    }
    if (residuals(res, VMM_STATE_AT(cp->R + P->xoff, P->runs[r].chunk0), P->sys, &P->runs[r],
                  x_init_of(P, (double *)cp->p, r), P->w, &cp->tf[r], &cp->stv[r]))
        cp->fail[r] = 1;
    else cp->ss[r] = sumsq(res, P->nz * P->runs[r].n);
}

/* J = sum of squares over all runs at p (plus the priors'), the residuals into R (run r at
 * runs[r].roff; a dropped run's are 0). -1 when a simulation fails (run index, time and
 * status out). */
static int cost_at(double *J, double *R, const oem_problem *P, double *p, size_t *bad_run, double *t_fail,
                   vmm_status *st)
{
    vmm_model m;
    size_t r;
    cost_pass cp;
    void *blk;
    int rc = -1;
    pmap_put(&m, P->pm, p);
    *t_fail = NAN;
    *st = vmm_system_init(P->sys, P->ship, &m, P->src);
    if (*st == VMM_OK && P->check_mass && !mass_pd(P->sys))
        *st = VMM_EINVAL; /* freed masses: a mass matrix that is not positive definite */
    if (*st != VMM_OK) {
        *bad_run = 0;
        return -1;
    }
    /* the runs' simulations on threads; the first failing run as the serial loop would name it,
       the sum in run order */
    if (!(blk = malloc(P->nruns * (2 * sizeof(double) + sizeof(int) + sizeof(vmm_status))))) {
        *bad_run = 0;
        *st = VMM_EBUFFER;
        return -1;
    }
    cp.P = P;
    cp.R = R;
    cp.p = p;
    cp.ss = blk;
    cp.tf = cp.ss + P->nruns;
    cp.stv = (vmm_status *)(void *)(cp.tf + P->nruns);
    cp.fail = (int *)(void *)(cp.stv + P->nruns);
    (void)vmm_oem_parallel_for(P->nruns, P->threads, cost_one, &cp);
    *J = 0;
    for (r = 0; r < P->nruns; r++) {
        if (cp.fail[r]) {
            *bad_run = r;
            *t_fail = cp.tf[r];
            *st = cp.stv[r];
            goto done;
        }
        *J += cp.ss[r];
    }
    if (P->has_prior) *J += prior_cost(P, p);
    if (P->ncap) {
        if (captive_res(P->cap_r, P, &m, st)) {
            *bad_run = 0;
            goto done;
        }
        *J += sumsq(P->cap_r, 3 * P->ncap);
    }
    if (P->has_stab) {
        double rs = stab_res(P, &m);
        *J += rs * rs;
    }
    rc = 0;
done:
    free(blk);
    return rc;
}

/* finite-difference step of parameter j (value v) */
static double fd_step(const pmap *pm, size_t j, double v)
{
    /* relative 1e-6 for double (forward differences: ~sqrt(eps)); positions in metres */
    double rel = sizeof(vmm_real) == sizeof(double) ? 1e-6 : 3e-3;
    if (j >= pm->nc) {
        size_t q = (j - pm->nc) % VMM_NX;
        if (q < VMM_PSI) return rel;         /* x0, y0 [m] */
        if (q == VMM_PSI) return rel * 1e-2; /* psi [rad] */
    }
    return rel * (fabs(v) > 1e-3 ? fabs(v) : 1e-3);
}

/* The objective's terms beyond the trajectories, added to A[np*np] and g[np] at p: the
 * coefficient prior W C^-1, the initial-state priors, the captive rows (their sensitivities
 * by forward differences over the coefficients: the forces are linear in them, ties included)
 * and the course-stability row.
 * 0, or -1 with *st when the model's forces fail. */
static int objective_terms(double *A, double *g, oem_problem *P, double *p, vmm_status *st)
{
    const pmap *pm = P->pm;
    size_t a, b, i, j, np = P->np, nc = pm->ncoef, nn = 3 * P->ncap;
    if (P->Pinfo)
        for (a = 0; a < nc; a++)
            for (b = 0; b < nc; b++) {
                A[a * np + b] += P->Pinfo[a * nc + b];
                g[a] -= P->Pinfo[a * nc + b] * (p[b] - P->p0[b]);
            }
    for (j = 0; j < VMM_NX * P->nruns; j++)
        if (P->xinfo[j] > 0) {
            a = pm->nc + j;
            A[a * np + a] += P->xinfo[j];
            g[a] -= P->xinfo[j] * (p[a] - P->p0[a]);
        }
    if (P->ncap) {
        vmm_model m;
        pmap_put(&m, pm, p);
        if (captive_res(P->cap_r, P, &m, st)) return -1;
        for (j = 0; j < nc; j++) {
            double save = p[j], h = fd_step(pm, j, save), *col = P->cap_cols + j * nn;
            p[j] = save + h;
            h = p[j] - save;
            pmap_put(&m, pm, p);
            p[j] = save;
            if (captive_res(col, P, &m, st)) return -1;
            for (i = 0; i < nn; i++) col[i] = (col[i] - P->cap_r[i]) / h;
        }
        pmap_put(&m, pm, p);
        if (captive_res(P->cap_r, P, &m, st)) return -1;
        for (a = 0; a < nc; a++) {
            const double *ca = P->cap_cols + a * nn;
            double s = 0;
            for (i = 0; i < nn; i++) s += ca[i] * P->cap_r[i];
            g[a] -= s;
            for (b = 0; b <= a; b++) {
                const double *cb = P->cap_cols + b * nn;
                double t = 0;
                for (i = 0; i < nn; i++) t += ca[i] * cb[i];
                A[a * np + b] += t;
                if (a != b) A[b * np + a] += t;
            }
        }
    }
    if (P->has_stab) {
        /* the course-stability row: its column by forward differences (C is bilinear in the
           coefficients); inactive (C >= stab_min) it adds nothing */
        vmm_model m;
        double r0;
        pmap_put(&m, pm, p);
        r0 = stab_res(P, &m);
        if (r0 != 0) {
            for (j = 0; j < nc; j++) {
                double save = p[j], h = fd_step(pm, j, save);
                p[j] = save + h;
                h = p[j] - save;
                pmap_put(&m, pm, p);
                p[j] = save;
                P->stab_col[j] = (stab_res(P, &m) - r0) / h;
            }
            for (a = 0; a < nc; a++) {
                g[a] -= P->stab_col[a] * r0;
                for (b = 0; b < nc; b++) A[a * np + b] += P->stab_col[a] * P->stab_col[b];
            }
        }
    }
    return 0;
}

/* 1 when parameter q enters f linearly (a model coefficient) or is an initial state: its
 * sensitivity is analytic (vmm/host/oem_sens.h); any other parameter (a freed added mass)
 * takes forward differences */
static int param_analytic(const oem_problem *P, size_t q)
{
    return !P->fd_sens && (q < P->pm->ncoef || q >= P->np - VMM_NX * P->nruns);
}

/* The sensitivity pass of normal_eq over the runs, on threads: run r's normal equations into
 * Ar + r*nl*nl and gr + r*nl (its local parameters: the coefficients, then its initial
 * state), worker w's scratch at work + w*wsize. */
typedef struct sens_pass {
    oem_problem *P;
    const vmm_system *sys; /* at p */
    const double *p, *Rb;
    size_t nl, wsize;
    double *Ar, *gr, *work;
    int *fail;       /* [nruns] 1: a sensitivity simulation failed */
    size_t *nfail;   /* [nruns] columns left 0 */
    double *tf;      /* [nruns] its time */
    vmm_status *stv; /* [nruns] its status */
    /* the chunked pass (every column analytic): per chunk k its normal equations Ac + k*nl*nl,
       gc + k*nl, its end sensitivity Se + k*6*nl and state xe + 6k, its run, failure, time and
       status */
    double *Ac, *gc, *Se, *xe, *ctf;
    size_t *crun;
    int *cfail;
    vmm_status *cst;
} sens_pass;

/* chunk k of the chunked sensitivity pass (vmm_oem_sens_chunk), from the run's simulated state
   at its first sample (kept by the residual simulation at p) */
static void sens_chunk_one(void *ctx, size_t k, int worker)
{
    sens_pass *sp = ctx;
    const oem_problem *P = sp->P;
    const size_t r = sp->crun[k], nl = sp->nl;
    const orun *o = &P->runs[r];
    const size_t c = k - o->chunk0, s0 = vmm_oem_sens_chunk_start(o->n, c),
                 s1 = c + 1 < o->nchunk ? vmm_oem_sens_chunk_start(o->n, c + 1) : o->n;
    vmm_oem_coefs cf;
    vmm_oem_sens_run sr;
    sp->cfail[k] = 0;
    if (o->dropped) return;
    cf.nc = P->pm->ncoef;
    cf.d = P->pm->d;
    cf.k = P->pm->k;
    sr.n = c + 1 < o->nchunk ? s1 - s0 + 1 : s1 - s0;
    sr.t = o->t + s0;
    sr.z = o->z + P->nz * s0;
    sr.sw = o->sw + P->nz * s0;
    sr.c = o->c + s0;
    sr.x_init = c == 0 ? x_init_of(P, (double *)sp->p, r) : VMM_STATE_AT(sp->Rb + P->xoff, k);
    sr.w = P->w;
    if (vmm_oem_sens_nz(sp->Ac + k * nl * nl, sp->gc + k * nl, NULL,
                        c + 1 < o->nchunk ? sp->Se + k * VMM_NX * nl : NULL, VMM_STATE_AT(sp->xe, k), sp->sys,
                        &cf, &sr, o->cm + s0, s1 - s0, P->nz, sp->Rb + o->roff + P->nz * s0,
                        sp->work + (size_t)worker * sp->wsize, &sp->ctf[k], &sp->cst[k]))
        sp->cfail[k] = 1;
}

/* finite-difference column col[nn] of parameter q of run o (forward, backward when the forward
 * point's simulation fails: a model at the edge of its stability); pw[np] a copy of p, sysw a
 * scratch system. -1 when both sides fail. */
static int fd_column(double *col, const oem_problem *P, vmm_system *sysw, double *pw, const orun *o, size_t r,
                     size_t q, const double *rb, double *t_fail, vmm_status *st)
{
    double save = pw[q], h = fd_step(P->pm, q, save);
    size_t i, nn = P->nz * o->n;
    vmm_model m;
    int side, ok = 0;
    for (side = 0; side < 2 && !ok; side++) {
        double hs = side ? -h : h;
        pw[q] = save + hs;
        hs = pw[q] - save; /* the step actually taken */
        pmap_put(&m, P->pm, pw);
        *t_fail = NAN;
        if ((*st = vmm_system_init(sysw, P->ship, &m, P->src)) == VMM_OK &&
            residuals(col, NULL, sysw, o, x_init_of(P, pw, r), P->w, t_fail, st) == 0) {
            ok = 1;
            h = hs;
        }
    }
    pw[q] = save;
    if (!ok) return -1;
    for (i = 0; i < nn; i++) col[i] = (col[i] - rb[i]) / h;
    return 0;
}

static void sens_one(void *ctx, size_t r, int worker)
{
    sens_pass *sp = ctx;
    oem_problem *P = sp->P;
    const orun *o = &P->runs[r];
    const pmap *pm = P->pm;
    const size_t nl = sp->nl, nn = P->nz * o->n, nc = pm->nc;
    double *Ar = sp->Ar + r * nl * nl, *gr = sp->gr + r * nl, *wk = sp->work + (size_t)worker * sp->wsize;
    const double *rb = sp->Rb + o->roff;
    vmm_oem_coefs cf;
    vmm_oem_sens_run sr;
    size_t j, a, b, i;
    int all = 1;
    sp->fail[r] = 0;
    sp->nfail[r] = 0;
    if (o->dropped) return;
    cf.nc = pm->ncoef; /* the analytic columns: the coefficients (then the initial state) */
    cf.d = pm->d;
    cf.k = pm->k;
    sr.n = o->n;
    sr.t = o->t;
    sr.z = o->z;
    sr.sw = o->sw;
    sr.c = o->c;
    sr.x_init = x_init_of(P, (double *)sp->p, r);
    sr.w = P->w;
    for (j = 0; j < nl; j++)
        if (!param_analytic(P, j < nc ? j : nc + VMM_NX * r + (j - nc))) all = 0;
    if (all) {
        /* every column analytic: the normal equations accumulated sample by sample */
        if (vmm_oem_sens_nz(Ar, gr, NULL, NULL, NULL, sp->sys, &cf, &sr, o->cm, o->n, P->nz, rb, wk,
                            &sp->tf[r], &sp->stv[r])) {
            sp->fail[r] = 1;
            sp->nfail[r] = nl;
        }
        return;
    } else {
        /* some columns by finite differences: all columns first, then their products */
        double *cols = wk, *pw = cols + nl * P->nz * P->nmax, *sw = pw + P->np;
        vmm_system *sysw = (vmm_system *)(void *)(sw + vmm_oem_sens_work_size(nc));
        memcpy(pw, sp->p, P->np * sizeof *pw);
        if (!P->fd_sens && vmm_oem_sens_nz(NULL, NULL, cols, NULL, NULL, sp->sys, &cf, &sr, o->cm, o->n,
                                           P->nz, NULL, sw, &sp->tf[r], &sp->stv[r])) {
            sp->fail[r] = 1;
            sp->nfail[r] = nl;
            return;
        }
        if (!P->fd_sens && nc > pm->ncoef) /* the initial state's columns after the masses' */
            for (j = VMM_NX; j-- > 0;)
                memmove(cols + (nc + j) * nn, cols + (pm->ncoef + j) * nn, nn * sizeof *cols);
        for (j = 0; j < nl; j++) {
            size_t q = j < nc ? j : nc + VMM_NX * r + (j - nc);
            double *col = cols + j * nn;
            if (param_analytic(P, q)) continue;
            if (fd_column(col, P, sysw, pw, o, r, q, rb, &sp->tf[r], &sp->stv[r])) {
                /* this span's simulation fails at both neighbours: no information from it */
                memset(col, 0, nn * sizeof *col);
                sp->fail[r] = 1;
                sp->nfail[r]++;
            }
        }
        for (a = 0; a < nl; a++) {
            const double *ca = cols + a * nn;
            double s = 0;
            for (i = 0; i < nn; i++) s += ca[i] * rb[i];
            gr[a] = -s;
            for (b = 0; b <= a; b++) {
                const double *cb = cols + b * nn;
                double t = 0;
                for (i = 0; i < nn; i++) t += ca[i] * cb[i];
                Ar[a * nl + b] = Ar[b * nl + a] = t;
            }
        }
    }
}

/* Normal matrix A[np*np] = J^T J and g = -J^T res (J = d res / d p) at p, residuals Rb, the
 * priors' information and gradient added. The sensitivities: analytic (the discrete RK4 step
 * differentiated, vmm/host/oem_sens.h) for the coefficients and initial states, forward
 * differences for any other parameter (or all with fd_sens); the runs on P->threads threads,
 * each run's sums on its own and added in run order (the result does not depend on the thread
 * count). A dropped run's initial state gets A_jj = 1 (held). A run whose sensitivity
 * simulation fails is left out (its columns counted in nsens_fail) when several runs share the
 * fit, else -1. */
static int normal_eq(double *A, double *g, oem_problem *P, double *p, const double *Rb, size_t *bad_run,
                     double *t_fail, vmm_status *st)
{
    const pmap *pm = P->pm;
    size_t r, j, a, b, np = P->np, nl = pm->nc + VMM_NX, nth;
    sens_pass sp;
    vmm_model m;
    int threads = P->threads > 0 ? P->threads : vmm_oem_default_threads(), rc = -1;
    /* every column analytic: the runs' chunks on the threads, else the runs */
    const int chunked = !P->fd_sens && pm->nc == pm->ncoef;
    const size_t nitem = chunked ? P->nchunks : P->nruns, nk = chunked ? P->nchunks : 0;
    void *blk;
    memset(A, 0, np * np * sizeof *A);
    memset(g, 0, np * sizeof *g);
    nth = (size_t)threads < nitem ? (size_t)threads : nitem;
    if (nth < 1) nth = 1;
    memset(&sp, 0, sizeof sp);
    sp.P = P;
    sp.p = p;
    sp.Rb = Rb;
    sp.nl = nl;
    /* worker scratch: the sensitivity workspace, or the columns, a parameter copy and a system
       for the finite differences */
    sp.wsize = chunked ? vmm_oem_sens_work_size(pm->nc) + VMM_NX * nl + nl * nl + VMM_NX * nl
                       : nl * P->nz * P->nmax + np + vmm_oem_sens_work_size(pm->nc) +
                             (sizeof(vmm_system) + sizeof(double) - 1) / sizeof(double) + 1;
    blk = malloc(P->nruns * (nl * nl + nl + 2) * sizeof(double) + nth * sp.wsize * sizeof(double) +
                 P->nruns * (sizeof(int) + sizeof(size_t) + sizeof(vmm_status)) + sizeof(vmm_system) + 64 +
                 nk * ((nl * nl + nl + VMM_NX * nl + VMM_NX + 1) * sizeof(double) + sizeof(size_t) +
                       sizeof(int) + sizeof(vmm_status)) +
                 64);
    if (!blk) {
        *bad_run = 0;
        *t_fail = NAN;
        *st = VMM_EBUFFER;
        return -1;
    }
    {
        char *c = blk;
        sp.Ar = (double *)(void *)c;
        sp.gr = sp.Ar + P->nruns * nl * nl;
        sp.tf = sp.gr + P->nruns * nl;
        sp.work = sp.tf + P->nruns;
        c = (char *)(sp.work + nth * sp.wsize);
        sp.sys = (vmm_system *)(void *)c;
        c += (sizeof(vmm_system) + 15) / 16 * 16;
        sp.nfail = (size_t *)(void *)c;
        c += P->nruns * sizeof(size_t);
        sp.stv = (vmm_status *)(void *)c;
        c += P->nruns * sizeof(vmm_status);
        sp.fail = (int *)(void *)c;
        c += P->nruns * sizeof(int);
        c = (char *)blk + ((size_t)(c - (char *)blk) + 15) / 16 * 16; /* the doubles below: 16-byte aligned */
        sp.Ac = (double *)(void *)c;
        sp.gc = sp.Ac + nk * nl * nl;
        sp.Se = sp.gc + nk * nl;
        sp.xe = sp.Se + nk * VMM_NX * nl;
        sp.ctf = sp.xe + nk * VMM_NX;
        c = (char *)(sp.ctf + nk);
        sp.crun = (size_t *)(void *)c;
        c += nk * sizeof(size_t);
        sp.cst = (vmm_status *)(void *)c;
        c += nk * sizeof(vmm_status);
        sp.cfail = (int *)(void *)c;
    }
    pmap_put(&m, pm, p);
    *t_fail = NAN;
    if ((*st = vmm_system_init((vmm_system *)sp.sys, P->ship, &m, P->src)) != VMM_OK) {
        *bad_run = 0;
        goto done;
    }
    if (chunked) {
        /* the chunks on the threads, then each run's chained in order (its columns all 0 when one
           of its chunks fails: the first failing chunk's time and status) */
        size_t k;
        for (r = 0; r < P->nruns; r++)
            for (k = 0; k < P->runs[r].nchunk; k++) sp.crun[P->runs[r].chunk0 + k] = r;
        (void)vmm_oem_parallel_for(P->nchunks, (int)nth, sens_chunk_one, &sp);
        for (r = 0; r < P->nruns; r++) {
            const orun *o = &P->runs[r];
            double *Ar = sp.Ar + r * nl * nl, *gr = sp.gr + r * nl, *Sig = sp.work, *wk = Sig + VMM_NX * nl;
            sp.fail[r] = 0;
            sp.nfail[r] = 0;
            if (o->dropped) continue;
            for (k = o->chunk0; k < o->chunk0 + o->nchunk; k++)
                if (sp.cfail[k]) {
                    sp.fail[r] = 1;
                    sp.nfail[r] = nl;
                    sp.tf[r] = sp.ctf[k];
                    sp.stv[r] = sp.cst[k];
                    break;
                }
            if (sp.fail[r]) continue;
            memset(Ar, 0, nl * nl * sizeof *Ar);
            memset(gr, 0, nl * sizeof *gr);
            memset(Sig, 0, VMM_NX * nl * sizeof *Sig);
            for (j = 0; j < VMM_NX; j++) Sig[j * nl + pm->nc + j] = 1;
            for (k = o->chunk0; k < o->chunk0 + o->nchunk; k++)
                vmm_oem_sens_chain(Ar, gr, Sig, sp.Ac + k * nl * nl, sp.gc + k * nl,
                                   k + 1 < o->chunk0 + o->nchunk ? sp.Se + k * VMM_NX * nl : NULL, pm->nc,
                                   wk);
        }
    } else {
        (void)vmm_oem_parallel_for(P->nruns, (int)nth, sens_one, &sp);
    }
    for (r = 0; r < P->nruns; r++) {
        const double *Ar = sp.Ar + r * nl * nl, *gr = sp.gr + r * nl;
        size_t idx[PM_MAX + VMM_NX];
        if (P->runs[r].dropped) {
            for (j = 0; j < VMM_NX; j++) A[(pm->nc + VMM_NX * r + j) * (np + 1)] = 1;
            continue;
        }
        if (sp.fail[r] && P->nruns == 1 && !P->one_of_many) {
            *bad_run = r;
            *t_fail = sp.tf[r];
            *st = sp.stv[r];
            goto done;
        }
        P->nsens_fail += sp.nfail[r];
        if (sp.nfail[r] == nl) continue; /* nothing from this run */
        for (j = 0; j < nl; j++) idx[j] = j < pm->nc ? j : pm->nc + VMM_NX * r + (j - pm->nc);
        for (a = 0; a < nl; a++) {
            g[idx[a]] += gr[a];
            for (b = 0; b < nl; b++) A[idx[a] * np + idx[b]] += Ar[a * nl + b];
        }
    }
    *bad_run = 0;
    *t_fail = NAN;
    rc = objective_terms(A, g, P, p, st);
done:
    free(blk);
    return rc;
}

static void sim_fail(vmm_err *err, const char *what, const char *run, double t_fail, vmm_status st)
{
    if (isnan(t_fail))
        vmm_err_set(err, "output-error refinement: %s: the model: %s", what, vmm_status_str(st));
    else
        vmm_err_set(err, "output-error refinement: %s: %s fails at t = %.3f s: %s", run, what, t_fail,
                    vmm_status_str(st));
}

/* The rows [*i0, *i0 + *n) of span s (its t0 .. t1), checking the columns and that there are
 * at least 3. */
static int span_rows(size_t *i0, size_t *n, const vmm_oem_span *s, vmm_err *err)
{
    static const char *const req[] = {"time", "x0", "y0", "psi", "delta", NULL};
    const vmm_run *run = s->run;
    const char *name = s->name ? s->name : "run";
    size_t a, b;
    int jt;
    if (vmm_run_require(run, name, req, err)) return -1;
    jt = vmm_run_col(run, "time");
    for (a = 0; a < run->n && VMM_RUN_AT(run, a, jt) < s->t0 - 1e-9; a++) {}
    for (b = a; b < run->n && VMM_RUN_AT(run, b, jt) <= s->t1 + 1e-9; b++) {}
    if (b < a + 3)
        return vmm_err_set(err, "%s: %zu samples between t = %g s and %g s; at least 3 needed", name, b - a,
                           s->t0, s->t1);
    *i0 = a;
    *n = b - a;
    return 0;
}

/* the rows per simulation step of a span of n rows from row i0 of run (time column jt): the
 * largest odd K with K dt <= max_step (dt the span's mean sample interval), at least 1 (odd: the
 * K samples of a window are centred on its grid sample); *m the samples on its grid (every K-th
 * row from the first, and the last) */
static size_t span_step(size_t *m, const vmm_run *run, int jt, size_t i0, size_t n, double max_step)
{
    const double dt = (VMM_RUN_AT(run, i0 + n - 1, jt) - VMM_RUN_AT(run, i0, jt)) / (double)(n - 1);
    size_t K = 1;
    if (max_step > 0 && dt > 0 && isfinite(dt)) {
        const double q = floor(max_step / dt + 1e-6);
        K = q >= (double)n ? n : q >= 1 ? (size_t)q : 1;
        if (K % 2 == 0) K--;
    }
    *m = (n - 1) / K + 1 + ((n - 1) % K ? 1 : 0);
    return K;
}

/* the log's controls at the midpoint of rows a < b of call: the row there, or the mean of the two
 * around it (for b = a + 1 the simulation's mean of a step's ends) */
static vmm_controls mid_controls(const vmm_controls *call, size_t a, size_t b)
{
    vmm_controls c;
    size_t m = a + (b - a) / 2;
    if ((b - a) % 2 == 0) return call[m];
    c.delta = VMM_R(0.5) * (call[m].delta + call[m + 1].delta);
    c.thrust = VMM_R(0.5) * (call[m].thrust + call[m + 1].thrust);
    c.rev = VMM_R(0.5) * (call[m].rev + call[m + 1].rev);
    return c;
}

/* The measurements of grid sample k of o (its row g, o->z, o->sw, o->nmeas): per x0, y0, psi the
 * mean of the log's over the window of rows g - h .. g + h, h = (K - 1) / 2 (the span's first and
 * last sample: h = 0; the one before the last: at most up to the row before it), so the windows
 * do not overlap and the mean is centred on g (the grid state matches it to second order: an
 * offset x'' (h (h + 1) / 3) dt^2 / 2, below 1e-5 m on ship dynamics at 100 Hz). A missing
 * (NaN) value is left out with its mirror about g, so the mean stays centred; sw the square root
 * of the number averaged (the mean's variance is sigma^2 / that number); none: NaN (no
 * residual). psi is averaged as its differences, wrapped, from the first value taken. K = 1:
 * the sample's own values, weight 1. With o->nz = 4 the yaw rate likewise from rm[o->nrow] (the
 * measured r at the span's rows; NULL otherwise). */
static void window_mean(orun *o, size_t k, const int *cols, const double *rm)
{
    const size_t g = k + 1 == o->n ? o->nrow - 1 : k * o->K, h0 = (o->K - 1) / 2;
    size_t h = k == 0 || k + 1 == o->n ? 0 : h0, d;
    int j;
    if (k + 2 == o->n && h + g + 1 >= o->nrow - 1) h = o->nrow - 2 - g;
    for (j = 0; j < VMM_NY; j++) {
        const double vc = VMM_RUN_AT(o->run, o->row0 + g, cols[j]);
        double ref = vc, s = 0;
        size_t m = isnan(vc) ? 0 : 1;
        for (d = 1; d <= h; d++) {
            const double a = VMM_RUN_AT(o->run, o->row0 + g - d, cols[j]),
                         b = VMM_RUN_AT(o->run, o->row0 + g + d, cols[j]);
            double da, db;
            if (isnan(a) || isnan(b)) continue;
            if (m == 0) ref = a;
            da = a - ref;
            db = b - ref;
            if (j == VMM_PSI) {
                da = vmm_wrap_pi(da);
                db = vmm_wrap_pi(db);
            }
            s += da + db;
            m += 2;
        }
        o->z[k * o->nz + (size_t)j] = m == 0 ? NAN : m == 1 ? ref : ref + s / (double)m;
        o->sw[k * o->nz + (size_t)j] = m == 0 ? 1 : sqrt((double)m);
        if (m) o->nmeas++;
    }
    if (o->nz > 3) { /* the yaw rate the same way, from rm[nrow] (the span's rows) */
        double ref = rm[g], s = 0;
        size_t m = isnan(ref) ? 0 : 1;
        for (d = 1; d <= h; d++) {
            const double a = rm[g - d], b = rm[g + d];
            if (isnan(a) || isnan(b)) continue;
            if (m == 0) ref = a;
            s += (a - ref) + (b - ref);
            m += 2;
        }
        o->z[k * o->nz + 3] = m == 0 ? NAN : m == 1 ? ref : ref + s / (double)m;
        o->sw[k * o->nz + 3] = m == 0 ? 1 : sqrt((double)m);
        if (m) o->nmeas++;
    }
}

/* copies the span's samples on its grid out of the run into o (t, z, c, cm already pointing into
 * the workspace, o->n, o->nrow, o->K and o->row0 set), checking every row; call[run->n] is
 * scratch */
static int load_span(orun *o, vmm_controls *call, const vmm_oem_span *s, int need_thrust,
                     vmm_thrust_source src, double rudder_delay, vmm_err *err)
{
    const vmm_run *run = s->run;
    const char *name = o->name;
    const int jt = vmm_run_col(run, "time");
    const int cols[VMM_NY] = {vmm_run_col(run, "x0"), vmm_run_col(run, "y0"), vmm_run_col(run, "psi")};
    static const char *const cn[VMM_NY] = {"x0", "y0", "psi"};
    size_t i, k = 0;
    double tprev = 0;
    if (vmm_run_controls(call, run, name, need_thrust, src, err) ||
        vmm_run_delay_rudder(call, run, name, rudder_delay, err))
        return -1;
    for (i = 0; i < o->nrow; i++) {
        size_t row = o->row0 + i;
        double t = VMM_RUN_AT(run, row, jt);
        const int on_grid = i % o->K == 0 || i + 1 == o->nrow;
        int j;
        if (!isfinite(t))
            return vmm_err_set(err, "%s:%zu: column 'time': not a finite number", name,
                               vmm_run_line(run, row));
        if (i > 0 && !(t > tprev))
            return vmm_err_set(err, "%s:%zu: column 'time': %.17g does not increase (previous %.17g)", name,
                               vmm_run_line(run, row), t, tprev);
        tprev = t;
        for (j = 0; j < VMM_NY; j++) {
            double v = VMM_RUN_AT(run, row, cols[j]);
            if (isinf(v))
                return vmm_err_set(err,
                                   "%s:%zu: column '%s': infinite (a missing measurement is empty or nan)",
                                   name, vmm_run_line(run, row), cn[j]);
        }
        if (!on_grid) continue;
        o->t[k] = t;
        o->c[k] = call[row];
        if (k > 0) {
            const size_t a = o->row0 + (k - 1) * o->K;
            o->cm[k - 1] = mid_controls(call, a, row);
        }
        k++;
    }
    o->cm[o->n - 1] = o->c[o->n - 1]; /* no step after the last sample */
    if (o->nz > 3) {
        /* the measured yaw rate at the span's rows: s->r_meas at the row of the same time (the
           smoothed samples are rows of the run), NaN where there is none */
        double *rm = malloc(o->nrow * sizeof *rm);
        size_t q = 0;
        if (!rm) return vmm_err_set(err, "out of memory");
        for (i = 0; i < o->nrow; i++) {
            const double t = VMM_RUN_AT(run, o->row0 + i, jt);
            rm[i] = NAN;
            if (!s->r_meas) continue;
            while (q < s->r_n && s->r_t[q] < t) q++;
            if (q < s->r_n && s->r_t[q] == t) {
                if (isinf(s->r_meas[q])) {
                    free(rm);
                    return vmm_err_set(err, "%s:%zu: the measured yaw rate: infinite", name,
                                       vmm_run_line(run, o->row0 + i));
                }
                rm[i] = s->r_meas[q];
            }
        }
        for (k = 0; k < o->n; k++) window_mean(o, k, cols, rm);
        free(rm);
        return 0;
    }
    for (k = 0; k < o->n; k++) window_mean(o, k, cols, NULL);
    return 0;
}

/* The measured values of span o, each counted with the log samples averaged into it (sw^2). */
static double span_count(const orun *o)
{
    double s = 0;
    size_t i;
    for (i = 0; i < o->nz * o->n; i++)
        if (!isnan(o->z[i])) s += o->sw[i] * o->sw[i];
    return s;
}

/* Equal run weights (vmm_oem_opts.run_weight): the spans of one run (the same vmm_run) share
 * the weight w_j = N / (R N_j), N_j the run's measured values (span_count over its spans), N
 * their sum over the R runs; each residual's weight sw is multiplied by sqrt(w_j). -1 when out of
 * memory. */
static int equal_run_weights(oem_problem *P)
{
    size_t r, q, R = 0;
    double N = 0, *cnt = malloc(P->nruns * sizeof *cnt);
    if (!cnt) return -1;
    for (r = 0; r < P->nruns; r++) {
        cnt[r] = span_count(&P->runs[r]);
        N += cnt[r];
        for (q = 0; q < r && P->runs[q].run != P->runs[r].run; q++) {}
        if (q == r) R++;
    }
    for (r = 0; r < P->nruns; r++) {
        orun *ru = &P->runs[r];
        double Nj = 0, s;
        size_t i;
        for (q = 0; q < P->nruns; q++)
            if (P->runs[q].run == ru->run) Nj += cnt[q];
        s = sqrt(N / ((double)R * Nj));
        for (i = 0; i < ru->nz * ru->n; i++) ru->sw[i] *= s;
    }
    free(cnt);
    return 0;
}

/* carves n bytes (rounded up to a multiple of 16) off the workspace at *off; base NULL: sizing */
static void *carve(char *base, size_t *off, size_t n)
{
    void *q = base ? base + *off : NULL;
    *off += (n + 15) / 16 * 16;
    return q;
}

/* lays the workspace out at base (NULL: only its size into *size); P->np, P->nruns, P->nmax set;
 * ntot rows in all, the longest run nrun_max rows */
static void oem_layout(oem_problem *P, char *base, size_t *size, size_t nrun_max, size_t ntot)
{
    size_t off = 0, np = P->np, nc = P->np - VMM_NX * P->nruns;
    P->runs = carve(base, &off, P->nruns * sizeof *P->runs);
    P->pm = carve(base, &off, sizeof *P->pm);
    P->sys = carve(base, &off, sizeof(vmm_system));
    P->p = carve(base, &off, np * sizeof(double));
    P->pt = carve(base, &off, np * sizeof(double));
    P->g = carve(base, &off, np * sizeof(double));
    P->dl = carve(base, &off, np * sizeof(double));
    P->dprev = carve(base, &off, np * sizeof(double));
    P->A = carve(base, &off, np * np * sizeof(double));
    P->M = carve(base, &off, np * np * sizeof(double));
    P->xoff = P->nz * ntot;
    P->Rb = carve(base, &off, (P->xoff + VMM_NX * P->nchunks) * sizeof(double));
    P->Rt = carve(base, &off, (P->xoff + VMM_NX * P->nchunks) * sizeof(double));
    P->call = carve(base, &off, nrun_max * sizeof(vmm_controls));
    P->t_all = carve(base, &off, ntot * sizeof(double));
    P->z_all = carve(base, &off, P->nz * ntot * sizeof(double));
    P->sw_all = carve(base, &off, P->nz * ntot * sizeof(double));
    P->c_all = carve(base, &off, ntot * sizeof(vmm_controls));
    P->cm_all = carve(base, &off, ntot * sizeof(vmm_controls));
    P->Pinfo = carve(base, &off, nc * nc * sizeof(double));
    P->xinfo = carve(base, &off, VMM_NX * P->nruns * sizeof(double));
    P->p0 = carve(base, &off, np * sizeof(double));
    P->block = base;
    *size = off;
}

static void oem_free(oem_problem *P)
{
    free(P->block);
    free(P->cap_block);
    memset(P, 0, sizeof *P);
}

/* Pinfo[nc*nc] = W C^-1 of the coefficient prior C[nc*nc] (equilibrated Cholesky; scratch
 * P->M, P->dl). -1 with err naming the first term where C is not positive definite. */
static int prior_information(double *Pinfo, oem_problem *P, const double *C, double W, vmm_err *err)
{
    size_t nc = P->pm->ncoef, a, b, piv;
    double *M = P->M, *sc = P->dl, *e = P->pt;
    char name[96];
    for (a = 0; a < nc; a++) {
        if (!(C[a * nc + a] > 0) || !isfinite(C[a * nc + a])) {
            param_name(name, sizeof name, P->pm, P->runs, a);
            return vmm_err_set(err,
                               "output-error refinement: prior covariance of '%s': variance %g, must be > 0",
                               name, C[a * nc + a]);
        }
        sc[a] = 1 / sqrt(C[a * nc + a]);
    }
    for (a = 0; a < nc; a++)
        for (b = 0; b < nc; b++) M[a * nc + b] = C[a * nc + b] * sc[a] * sc[b];
    if ((piv = vmm_chol_d(M, nc)) != 0) {
        param_name(name, sizeof name, P->pm, P->runs, piv - 1);
        return vmm_err_set(
            err, "output-error refinement: the prior covariance is not positive definite at '%s'", name);
    }
    for (b = 0; b < nc; b++) {
        for (a = 0; a < nc; a++) e[a] = a == b ? 1 : 0;
        vmm_chol_solve_d(M, e, nc);
        for (a = 0; a < nc; a++) Pinfo[a * nc + b] = W * e[a] * sc[a] * sc[b];
    }
    return 0;
}

/* The problem of vmm_oem_refine: checks the spans, finds the free coefficients (into
 * out->nfree, out->free_idx), makes the one workspace allocation and copies the runs and the
 * start parameters in. */
static int oem_load(oem_problem *P, const vmm_ship *ship, const vmm_model *start, vmm_thrust_source src,
                    const vmm_oem_span *spans, size_t nruns, const vmm_oem_opts *o, vmm_oem_result *out,
                    vmm_err *err)
{
    size_t r, j, d, nc = 0, ntot = 0, nrun_max = 0, size = 0, i0, n, m;
    pmap pm0;
    char *base;
    int need_thrust = vmm_model_uses_thrust(start);
    memset(P, 0, sizeof *P);
    if (!(o->psi_weight > 0) || !isfinite(o->psi_weight))
        return vmm_err_set(err, "output-error refinement: heading weight %g: must be > 0 and finite",
                           o->psi_weight);
    if (!(o->r_weight >= 0) || !isfinite(o->r_weight))
        return vmm_err_set(err, "output-error refinement: yaw-rate weight %g: must be >= 0 and finite",
                           o->r_weight);
    if (o->r_weight > 0 && (!(o->sigma_r > 0) || !isfinite(o->sigma_r)))
        return vmm_err_set(err, "output-error refinement: sigma_r %g rad/s: must be > 0 and finite",
                           o->sigma_r);
    if (o->run_weight != VMM_OEM_RUN_WEIGHT_SAMPLES && o->run_weight != VMM_OEM_RUN_WEIGHT_EQUAL)
        return vmm_err_set(err, "output-error refinement: run weight %d: expected %d (samples) or %d (equal)",
                           o->run_weight, VMM_OEM_RUN_WEIGHT_SAMPLES, VMM_OEM_RUN_WEIGHT_EQUAL);
    P->ship = ship;
    P->src = src;
    P->nruns = nruns;
    P->w[VMM_X0] = P->w[VMM_Y0] = o->sigma_pos;
    /* the heading residuals weigh psi_weight times (psi / sigma_psi)^2: sigma_psi / sqrt(w) */
    P->w[VMM_PSI] = o->psi_weight == 1 ? o->sigma_psi : o->sigma_psi / sqrt(o->psi_weight);
    /* the yaw-rate residuals (r_weight > 0) weigh r_weight (r / sigma_r)^2: a fourth per sample */
    P->nz = o->r_weight > 0 ? 4 : 3;
    P->w[3] = o->r_weight > 0 ? o->sigma_r / sqrt(o->r_weight) : 1;
    /* the free coefficients */
    memset(&pm0, 0, sizeof pm0);
    pm0.m = *start;
    for (d = 0; d < 3; d++) {
        const unsigned char *fl = vmm_model_flags_c(&pm0.m, (vmm_dof)d);
        size_t nt = vmm_model_nterms(&pm0.m, (vmm_dof)d);
        out->nfree[d] = 0;
        for (j = 0; j < nt; j++)
            if (fl[j] == VMM_TERM_FREE) {
                pm0.d[nc] = (int)d;
                pm0.k[nc] = j;
                nc++;
                out->free_idx[d][out->nfree[d]++] = j;
            }
    }
    pm0.ncoef = nc;
    /* the freed added masses after the coefficients */
    if (o->free_masses >> (VMM_N_ADDED_MASS + 1))
        return vmm_err_set(err,
                           "output-error refinement: free_masses 0x%x: only bits 0..%d (the %d added masses) "
                           "and VMM_OEM_TIE_YRDOT_NVDOT",
                           o->free_masses, VMM_N_ADDED_MASS - 1, VMM_N_ADDED_MASS);
    if ((o->free_masses & VMM_OEM_TIE_YRDOT_NVDOT) && (~o->free_masses & VMM_OEM_MASSES_YRDOT_NVDOT))
        return vmm_err_set(err,
                           "output-error refinement: free_masses 0x%x: the tie Yrdot=Nvdot without both "
                           "masses freed",
                           o->free_masses);
    for (j = 0; j < VMM_N_ADDED_MASS; j++)
        if (o->free_masses & (1u << j)) {
            if (j == MASS_NVDOT && (o->free_masses & VMM_OEM_TIE_YRDOT_NVDOT)) continue; /* with Yrdot */
            pm0.d[nc] = PM_MASS;
            pm0.k[nc] = j;
            pm0.k2[nc] = j == MASS_YRDOT && (o->free_masses & VMM_OEM_TIE_YRDOT_NVDOT) ? MASS_NVDOT : j;
            nc++;
        }
    pm0.nc = nc;
    P->check_mass = o->free_masses != 0;
    P->np = nc + VMM_NX * nruns;
    /* the spans' rows: their sizes, the one allocation, then the rows */
    if (!(o->max_step >= 0) || isinf(o->max_step))
        return vmm_err_set(err,
                           "output-error refinement: largest step %g s: must be finite and >= 0 (0: every "
                           "sample)",
                           o->max_step);
    for (r = 0; r < nruns; r++) {
        if (span_rows(&i0, &n, &spans[r], err)) {
            vmm_err_prefix(err, "output-error refinement");
            return -1;
        }
        (void)span_step(&m, spans[r].run, vmm_run_col(spans[r].run, "time"), i0, n, o->max_step);
        ntot += m;
        P->nchunks += vmm_oem_sens_nchunks(m);
        if (m > P->nmax) P->nmax = m;
        if (spans[r].run->n > nrun_max) nrun_max = spans[r].run->n;
    }
    oem_layout(P, NULL, &size, nrun_max, ntot);
    if (!(base = malloc(size))) return vmm_err_set(err, "out of memory");
    oem_layout(P, base, &size, nrun_max, ntot);
    *P->pm = pm0;
    ntot = 0;
    for (r = 0; r < nruns; r++) {
        orun *ru = &P->runs[r];
        memset(ru, 0, sizeof *ru);
        ru->name = spans[r].name ? spans[r].name : "run";
        ru->run = spans[r].run;
        (void)span_rows(&ru->row0, &ru->nrow, &spans[r], err);
        ru->K = span_step(&ru->n, ru->run, vmm_run_col(ru->run, "time"), ru->row0, ru->nrow, o->max_step);
        if (r == 0 || ru->K < out->step_min) out->step_min = ru->K;
        if (r == 0 || ru->K > out->step_max) out->step_max = ru->K;
        ru->t = P->t_all + ntot;
        ru->nz = P->nz;
        ru->z = P->z_all + P->nz * ntot;
        ru->sw = P->sw_all + P->nz * ntot;
        ru->c = P->c_all + ntot;
        ru->cm = P->cm_all + ntot;
        ru->roff = P->nz * ntot;
        ru->nchunk = vmm_oem_sens_nchunks(ru->n);
        ru->chunk0 = r > 0 ? P->runs[r - 1].chunk0 + P->runs[r - 1].nchunk : 0;
        ntot += ru->n;
    }
    for (r = 0; r < nruns; r++) {
        orun *ru = &P->runs[r];
        if (load_span(ru, P->call, &spans[r], need_thrust, src, (double)start->rudder_delay, err)) {
            vmm_err_prefix(err, "output-error refinement");
            return -1;
        }
        if (ru->nmeas < 6)
            return vmm_err_set(err,
                               "output-error refinement: %s: %zu measured values of x0, y0, psi in the span; "
                               "at least 6 needed",
                               ru->name, ru->nmeas);
        P->nobs += ru->nmeas;
    }
    if (o->run_weight == VMM_OEM_RUN_WEIGHT_EQUAL && equal_run_weights(P))
        return vmm_err_set(err, "out of memory");
    if (P->nobs <= P->np)
        return vmm_err_set(err, "output-error refinement: %zu observations for %zu parameters", P->nobs,
                           P->np);
    for (j = 0; j < nc; j++)
        P->p[j] =
            P->pm->d[j] == PM_MASS /* a tie: the mean of its two */
                ? 0.5 * ((double)*mass_of(&P->pm->m, P->pm->k[j]) + (double)*mass_of(&P->pm->m, P->pm->k2[j]))
                : (double)vmm_model_coef(&P->pm->m, (vmm_dof)P->pm->d[j])[P->pm->k[j]];
    if (P->check_mass) {
        vmm_status st = vmm_system_init(P->sys, ship, start, src);
        if (st != VMM_OK || !mass_pd(P->sys))
            return vmm_err_set(
                err, "output-error refinement: the start model's mass matrix is not positive definite "
                     "(m' - Xudot', m' - Yvdot', I_z' - Nrdot' and the sway-yaw determinant must be > 0)");
    }
    for (r = 0; r < nruns; r++)
        for (j = 0; j < VMM_NX; j++) {
            double sg = spans[r].x_sigma[j];
            x_init_of(P, P->p, r)[j] = spans[r].x_init[j];
            if (!isfinite(spans[r].x_init[j]))
                return vmm_err_set(err, "output-error refinement: %s: initial state %zu is not finite",
                                   P->runs[r].name, j);
            if (!(sg >= 0) || isinf(sg))
                return vmm_err_set(err,
                                   "output-error refinement: %s: x_sigma[%zu] %g: must be finite and >= 0 "
                                   "(0: no prior)",
                                   P->runs[r].name, j, sg);
            P->xinfo[VMM_NX * r + j] = sg > 0 ? 1 / (sg * sg) : 0;
            if (sg > 0) P->has_prior = 1;
        }
    memcpy(P->p0, P->p, P->np * sizeof *P->p0);
    if (!isnan(o->stability_min)) {
        vmm_status st;
        if (!(fabs(o->stability_min) < 1))
            return vmm_err_set(err,
                               "output-error refinement: course-stability minimum %g: must be a finite prime "
                               "criterion, |C_min| < 1",
                               o->stability_min);
        if (!(o->stability_sigma > 0) || isinf(o->stability_sigma))
            return vmm_err_set(
                err, "output-error refinement: course-stability sigma %g: must be a positive number",
                o->stability_sigma);
        if ((st = vmm_system_init(P->sys, ship, start, src)) != VMM_OK)
            return vmm_err_set(err, "output-error refinement: course stability: %s", vmm_status_str(st));
        P->has_stab = 1;
        P->stab_min = o->stability_min;
        P->stab_sigma = o->stability_sigma;
        P->stab_mp = (double)P->sys->m_p;
        P->stab_xgp = (double)P->sys->xG_p;
    }
    if (!(o->prior_weight >= 0) || isinf(o->prior_weight))
        return vmm_err_set(err, "output-error refinement: prior weight %g: must be finite and >= 0",
                           o->prior_weight);
    if (o->prior_cov && o->prior_weight > 0 && P->pm->ncoef > 0) {
        if (prior_information(P->Pinfo, P, o->prior_cov, o->prior_weight, err)) return -1;
        P->has_prior = 1;
    } else {
        P->Pinfo = NULL;
    }
    if (o->captive && o->captive->n > 0) {
        const vmm_captive *c = o->captive;
        size_t nn = 3 * c->n, nct = P->pm->ncoef;
        vmm_status st;
        for (d = 0; d < 3; d++) {
            if (!(o->captive_info[d] > 0) || isinf(o->captive_info[d]))
                return vmm_err_set(
                    err, "output-error refinement: captive weight %g of dof %c: must be a positive number",
                    o->captive_info[d], "XYN"[d]);
            P->cap_sw[d] = sqrt(o->captive_info[d]);
        }
        P->cap_block = malloc((c->n * VMM_NPRIME + 2 * nn + nct * nn) * sizeof(double));
        if (!P->cap_block) return vmm_err_set(err, "out of memory");
        P->cap_prime = P->cap_block;
        P->cap_meas = P->cap_prime + c->n * VMM_NPRIME;
        P->cap_r = P->cap_meas + nn;
        P->cap_cols = P->cap_r + nn;
        if ((st = vmm_system_init(P->sys, ship, start, src)) != VMM_OK)
            return vmm_err_set(err, "output-error refinement: captive rows: %s", vmm_status_str(st));
        for (j = 0; j < c->n; j++) {
            if (vmm_captive_prime(P->cap_prime + j * VMM_NPRIME, c, j, P->sys,
                                  (vmm_captive_thrust)o->captive_thrust, err))
                return vmm_err_prefix(err, "output-error refinement: captive rows");
            P->cap_meas[3 * j + 0] = c->row[j].X;
            P->cap_meas[3 * j + 1] = c->row[j].Y;
            P->cap_meas[3 * j + 2] = c->row[j].N;
        }
        P->ncap = c->n;
    }
    return 0;
}

/* 0 when every parameter moves the simulated positions or heading (A's diagonal > 0), else -1
 * with err naming the first that does not */
static int check_identifiable(const oem_problem *P, vmm_err *err)
{
    size_t j;
    char name[96];
    for (j = 0; j < P->np; j++)
        if (!(P->A[j * P->np + j] > 0)) {
            param_name(name, sizeof name, P->pm, P->runs, j);
            return vmm_err_set(err,
                               "output-error refinement: '%s' does not affect the simulated positions and "
                               "heading of any run (not identifiable)",
                               name);
        }
    return 0;
}

/* ---- the Levenberg-Marquardt step's rules, shared with the distributed refinement
 * (src/host/partial.c, declared in oem_internal.h) ---- */

double vmm_oem_lm_omega(const double *dl, const double *dprev, const double *A, size_t np, double lambda)
{
    double dd = 0, dp = 0, pp = 0;
    size_t i;
    if (!dprev || lambda > 1e-6) return 1;
    for (i = 0; i < np; i++) {
        const double a = dl[i] * sqrt(A[i * np + i]), b = dprev[i];
        dd += a * a;
        dp += a * b;
        pp += b * b;
    }
    if (pp > 0 && dd > 0 && dp / sqrt(dd * pp) > 0.99 && dp / pp > 0 && dp / pp < 0.95)
        return 1 / (1 - dp / pp);
    return 1;
}

double vmm_oem_lm_gain(const double *A, const double *g, const double *dl, size_t np, double dJ)
{
    double pred = 0;
    size_t i, k;
    for (i = 0; i < np; i++) {
        double Ad = 0;
        for (k = 0; k < np; k++) Ad += A[i * np + k] * dl[k];
        pred += dl[i] * (2 * g[i] - Ad);
    }
    return pred > 0 ? dJ / pred : 0;
}

void vmm_oem_lm_keep(double *dprev, const double *A, const double *dl, double omega, size_t np)
{
    size_t i;
    for (i = 0; i < np; i++) dprev[i] = dl[i] / omega * sqrt(A[i * np + i]);
}

double vmm_oem_lm_lower(double lambda, double rho)
{
    lambda /= rho > 0.9 ? 1000 : 10;
    return lambda < 1e-9 ? 1e-9 : lambda;
}

/* One Levenberg-Marquardt iteration from P->p (cost *J, residuals P->Rb): the normal
 * equations, then lambda raised tenfold until a step lowers J. An undamped step (lambda <=
 * 1e-6) parallel to the last accepted one and shorter is first tried extrapolated (the
 * geometric series of a linearly converging Gauss-Newton iteration summed), then, if that does
 * not lower J, as it is. On an accepted step p, Rb and J
 * are the new point's, *dJ is the decrease and *rho the gain ratio, *dJ over the decrease the
 * Gauss-Newton model predicts for the step, dl^T (2 g - A dl) (the caller lowers lambda by
 * it); *accepted 0 when no lambda up to 1e12 lowers J. *grad_rel: max_j |g_j| / sqrt(A_jj J)
 * at the start point; *step_rel: max over the coefficients of |dp_j| / max(|p_j|, 1e-3) of the
 * accepted step (0 when none). Returns 0, or -1 with err set. */
static int oem_lm_step(oem_problem *P, double *J, double *lambda, int *accepted, double *dJ, double *rho,
                       double *grad_rel, double *step_rel, vmm_err *err)
{
    size_t bad_run = 0, i, np = P->np;
    double Jt = 0, t_fail = 0, omega = 1;
    int tried = 0; /* 1: the extrapolated step was tried and did not lower J */
    vmm_status st = VMM_OK;
    *accepted = 0;
    *grad_rel = *step_rel = 0;
    if (normal_eq(P->A, P->g, P, P->p, P->Rb, &bad_run, &t_fail, &st)) {
        sim_fail(err, "a sensitivity simulation", P->runs[bad_run].name, t_fail, st);
        return -1;
    }
    if (check_identifiable(P, err)) return -1;
    for (i = 0; i < np; i++) {
        double c = *J > 0 ? fabs(P->g[i]) / sqrt(P->A[i * np + i] * *J) : 0;
        if (c > *grad_rel) *grad_rel = c;
    }
    while (*lambda <= 1e12) {
        memcpy(P->M, P->A, np * np * sizeof *P->M);
        for (i = 0; i < np; i++) P->M[i * np + i] *= 1 + *lambda;
        if (vmm_chol_d(P->M, np)) {
            *lambda *= 10;
            continue;
        }
        memcpy(P->dl, P->g, np * sizeof *P->dl);
        vmm_chol_solve_d(P->M, P->dl, np);
        omega = vmm_oem_lm_omega(P->dl, !tried && P->has_dprev ? P->dprev : NULL, P->A, np, *lambda);
        for (i = 0; i < np; i++) P->dl[i] *= omega;
        for (i = 0; i < np; i++) P->pt[i] = P->p[i] + P->dl[i];
        if (cost_at(&Jt, P->Rt, P, P->pt, &bad_run, &t_fail, &st) || !(Jt < *J)) {
            if (omega != 1) { /* the extrapolated step failed: the plain one */
                tried = 1;
                continue;
            }
            *lambda *= 10;
            continue;
        }
        *accepted = 1;
        break;
    }
    if (*accepted) {
        double *sw = P->Rb;
        *rho = vmm_oem_lm_gain(P->A, P->g, P->dl, np, *J - Jt);
        vmm_oem_lm_keep(P->dprev, P->A, P->dl, omega, np);
        P->has_dprev = 1;
        for (i = 0; i < P->pm->nc; i++) {
            double q = fabs(P->dl[i]) / (fabs(P->p[i]) > 1e-3 ? fabs(P->p[i]) : 1e-3);
            if (q > *step_rel) *step_rel = q;
        }
        memcpy(P->p, P->pt, np * sizeof *P->p);
        P->Rb = P->Rt;
        P->Rt = sw;
        *dJ = *J - Jt;
        *J = Jt;
    }
    return 0;
}

/* The covariance at the minimum P->p: sigma2 (J^T J)^-1 of the coefficients, equilibrated,
 * into out (cov, the standard errors of out->model, sigma2 from the data's part of J; with
 * priors, J^T J includes their information). Returns 0, or -1 with err set. */
static int oem_covariance(oem_problem *P, vmm_oem_result *out, double J, vmm_err *err)
{
    size_t bad_run = 0, piv, j, k, a, np = P->np;
    double t_fail = 0, *M = P->M, *sc = P->dl, *e = P->pt;
    const pmap *pm = P->pm;
    vmm_status st = VMM_OK;
    char name[96];
    if (normal_eq(P->A, P->g, P, P->p, P->Rb, &bad_run, &t_fail, &st)) {
        sim_fail(err, "a sensitivity simulation", P->runs[bad_run].name, t_fail, st);
        return -1;
    }
    if (check_identifiable(P, err)) return -1;
    for (j = 0; j < np; j++) {
        sc[j] = 1 / sqrt(P->A[j * np + j]);
        for (k = 0; k < np; k++) M[j * np + k] = P->A[j * np + k];
    }
    for (j = 0; j < np; j++)
        for (k = 0; k < np; k++) M[j * np + k] *= sc[j] * sc[k];
    if ((piv = vmm_chol_d(M, np)) != 0) {
        param_name(name, sizeof name, pm, P->runs, piv - 1);
        return vmm_err_set(
            err,
            "output-error refinement: the Gauss-Newton matrix is not positive definite at '%s' "
            "(the positions do not separate it from the parameters before it)",
            name);
    }
    out->nobs = P->nobs;
    out->nparam = np - VMM_NX * out->ndropped; /* a dropped span's initial state is held */
    out->cost = J;
    out->cost_prior = P->has_prior ? prior_cost(P, P->p) : 0;
    out->cost_captive = P->ncap ? sumsq(P->cap_r, 3 * P->ncap) : 0; /* cap_r is at P->p (normal_eq) */
    pmap_put(&out->model, pm, P->p);
    if (P->has_stab) {
        double rs = stab_res(P, &out->model);
        out->cost_stability = rs * rs;
    }
    out->sigma2 =
        (J - out->cost_prior - out->cost_captive - out->cost_stability) / (double)(P->nobs - out->nparam);
    /* the coefficient block of the inverse, column by column (the coefficients come first,
       X then Y then N), then the freed masses' variances */
    out->ncoef = pm->ncoef;
    out->free_masses = 0;
    for (j = 0; j < VMM_N_ADDED_MASS; j++) out->mass_se[j] = 0;
    for (j = 0; j < pm->nc; j++) {
        for (a = 0; a < np; a++) e[a] = a == j ? 1 : 0;
        vmm_chol_solve_d(M, e, np);
        if (pm->d[j] == PM_MASS) {
            out->mass_se[pm->k[j]] = out->mass_se[pm->k2[j]] = sqrt(out->sigma2 * e[j]) * sc[j];
            out->free_masses |= (1u << pm->k[j]) | (1u << pm->k2[j]);
            if (pm->k2[j] != pm->k[j]) out->free_masses |= VMM_OEM_TIE_YRDOT_NVDOT;
            continue;
        }
        for (a = 0; a < pm->ncoef; a++) out->cov[a * pm->ncoef + j] = out->sigma2 * e[a] * sc[a] * sc[j];
        vmm_model_se(&out->model, (vmm_dof)pm->d[j])[pm->k[j]] = (vmm_real)sqrt(out->cov[j * pm->ncoef + j]);
    }
    (void)vmm_model_apply_ties(&out->model);
    return 0;
}

/* The physically signed quantities: sums of terms (a term the model lacks counts 0) */
static const char *const signed_sums[][2] = {
    {"Xu", "Xuu"},    {"Xdeltadelta", NULL}, {"Yv", NULL},       {"Yr", "Yur"},
    {"Ydelta", NULL}, {"Yvvdelta", NULL},    {"Nv", NULL},       {"Nr", NULL},
    {"Nr", "Nur"},    {"Ndelta", NULL},      {"Nvvdelta", NULL},
};

/* the value of signed_sums[q] in m; *has 0 when the model has none of its terms, *anyfree 1
 * when one of them is free */
static double signed_value(const vmm_model *m, size_t q, int *has, int *anyfree)
{
    double v = 0;
    int k;
    *has = *anyfree = 0;
    for (k = 0; k < 2; k++) {
        vmm_dof d;
        size_t j;
        if (!signed_sums[q][k] || vmm_model_find_term(m, signed_sums[q][k], &d, &j) != VMM_OK) continue;
        *has = 1;
        if (vmm_model_flags_c(m, d)[j] != VMM_TERM_FIXED) *anyfree = 1;
        v += (double)vmm_model_coef_c(m, d)[j];
    }
    return v;
}

/* counts and names the signed quantities of out->model whose sign differs from start's */
static void sign_check(vmm_oem_result *out, const vmm_model *start)
{
    size_t q, len = 0;
    out->nsign = 0;
    out->sign_changes[0] = '\0';
    for (q = 0; q < sizeof signed_sums / sizeof signed_sums[0]; q++) {
        int h0, f0, h1, f1;
        double a = signed_value(start, q, &h0, &f0), b = signed_value(&out->model, q, &h1, &f1);
        if (!h0 || !f0 || a == 0 || !((a > 0 && b <= 0) || (a < 0 && b >= 0))) continue;
        out->nsign++;
        if (len < sizeof out->sign_changes) {
            int w = snprintf(out->sign_changes + len, sizeof out->sign_changes - len,
                             "%s%s%s%s %.4g -> %.4g (x1000)", len ? ", " : "", signed_sums[q][0],
                             signed_sums[q][1] ? "+" : "", signed_sums[q][1] ? signed_sums[q][1] : "",
                             1000 * a, 1000 * b);
            if (w > 0) len += (size_t)w;
        }
    }
}

int vmm_oem_refine(vmm_oem_result *res, const vmm_ship *ship, const vmm_model *start, vmm_thrust_source src,
                   const vmm_oem_span *spans, size_t nruns, const vmm_oem_opts *o, vmm_err *err)
{
    oem_problem P;
    vmm_oem_result *out = NULL;
    double J = 0, lambda = 1e-3, t0 = vmm_wall_seconds(), t_fail = 0;
    size_t r, j, bad_run = 0, active;
    vmm_status st = VMM_OK;
    int it, rc = -1;
    memset(&P, 0, sizeof P);
    if (nruns == 0) return vmm_err_set(err, "output-error refinement: no runs");
    if (!(o->sigma_pos > 0) || !(o->sigma_psi > 0))
        return vmm_err_set(err, "output-error refinement: sigma_pos %g m, sigma_psi %g rad: must be > 0",
                           o->sigma_pos, o->sigma_psi);
    out = malloc(sizeof *out);
    if (!out) return vmm_err_set(err, "out of memory");
    vmm_oem_result_init(out);
    if (oem_load(&P, ship, start, src, spans, nruns, o, out, err)) goto done;
    P.threads = o->threads;
    P.fd_sens = o->fd_sensitivities;
    out->rmse_start = malloc(nruns * sizeof(double));
    out->rmse = malloc(nruns * sizeof(double));
    out->x_init = malloc(nruns * VMM_NX * sizeof(double));
    out->npos = malloc(nruns * sizeof(size_t));
    if (!out->rmse_start || !out->rmse || !out->x_init || !out->npos) {
        vmm_err_set(err, "out of memory");
        goto done;
    }
    /* a span whose simulation with the start model fails is dropped, unless it is the last */
    active = nruns;
    while (cost_at(&J, P.Rb, &P, P.p, &bad_run, &t_fail, &st)) {
        size_t len = strlen(out->dropped);
        if (active == 1) {
            sim_fail(err, "the start model's simulation", P.runs[bad_run].name, t_fail, st);
            goto done;
        }
        P.runs[bad_run].dropped = 1;
        P.nobs -= P.runs[bad_run].nmeas;
        active--;
        out->ndropped++;
        if (len + 1 < sizeof out->dropped)
            snprintf(out->dropped + len, sizeof out->dropped - len, "%s%s (t = %.2f s: %s)", len ? ", " : "",
                     P.runs[bad_run].name, t_fail, vmm_status_str(st));
    }
    if (P.nobs <= P.np - VMM_NX * out->ndropped) {
        vmm_err_set(err, "output-error refinement: %zu observations for %zu parameters", P.nobs,
                    P.np - VMM_NX * out->ndropped);
        goto done;
    }
    for (r = 0; r < nruns; r++)
        out->rmse_start[r] =
            P.runs[r].dropped ? NAN : position_rmse(P.Rb + P.runs[r].roff, &P.runs[r], o->sigma_pos);
    out->cost_start = J;
    out->converged = 0;
    for (it = 0; it < o->max_iter; it++) {
        int accepted;
        double J0 = J, dJ = 0, rho = 0;
        if (oem_lm_step(&P, &J, &lambda, &accepted, &dJ, &rho, &out->grad_rel, &out->step_rel, err))
            goto done;
        out->iterations = it + 1;
        if (!accepted) {
            /* no step lowers J: a minimum to working precision */
            out->converged = 1;
            break;
        }
        if (o->progress)
            fprintf(stderr,
                    "output-error iteration %d: J %.6g -> %.6g (%.4f per observation), lambda %.1e, relative "
                    "gradient %.2e, relative step %.2e\n",
                    it + 1, J0, J, J / (double)P.nobs, lambda, out->grad_rel, out->step_rel);
        lambda = vmm_oem_lm_lower(lambda, rho);
        if (dJ < o->rtol * J || (out->grad_rel < o->gtol && out->step_rel < o->xtol)) {
            out->converged = 1;
            break;
        }
    }
    if (oem_covariance(&P, out, J, err)) goto done;
    for (r = 0; r < nruns; r++) {
        const orun *ru = &P.runs[r];
        out->rmse[r] = ru->dropped ? NAN : position_rmse(P.Rb + ru->roff, ru, o->sigma_pos);
        out->npos[r] = 0;
        for (j = 0; j < ru->n; j++)
            if (!ru->dropped && !isnan(ru->z[j * ru->nz + VMM_X0]) && !isnan(ru->z[j * ru->nz + VMM_Y0]))
                out->npos[r]++;
        for (j = 0; j < VMM_NX; j++) VMM_STATE_AT(out->x_init, r)[j] = x_init_of(&P, P.p, r)[j];
    }
    sign_check(out, start);
    out->stability_start = stability_of(NULL, start, (double)P.sys->m_p, (double)P.sys->xG_p);
    out->stability = stability_of(NULL, &out->model, (double)P.sys->m_p, (double)P.sys->xG_p);
    for (j = 0; j < 3; j++) {
        double se = 0, sm = 0;
        size_t i;
        for (i = 0; i < P.ncap; i++) {
            double e = P.cap_r[3 * i + j] / P.cap_sw[j], f = P.cap_meas[3 * i + j];
            se += e * e;
            sm += f * f;
        }
        out->captive_rel[j] = P.ncap && sm > 0 ? sqrt(se / sm) : NAN;
    }
    out->nruns = nruns;
    out->seconds = vmm_wall_seconds() - t0;
    vmm_oem_result_free(res);
    *res = *out;
    out->rmse_start = out->rmse = out->x_init = NULL;
    out->npos = NULL;
    rc = 0;
done:
    vmm_oem_result_free(out);
    free(out);
    oem_free(&P);
    return rc;
}

/* ---- for the distributed refinement (vmm/host/partial.h, declared in oem_internal.h): the
 * problem of one span and its cost and normal equations, as vmm_oem_refine computes them ---- */

struct oem_problem *vmm_oem_problem_load(const vmm_ship *ship, const vmm_model *start, vmm_thrust_source src,
                                         const vmm_oem_span *span, const vmm_oem_opts *o, vmm_err *err)
{
    oem_problem *P = malloc(sizeof *P);
    vmm_oem_result *out = malloc(sizeof *out);
    int rc = -1;
    if (!P || !out) {
        vmm_err_set(err, "out of memory");
    } else {
        vmm_oem_result_init(out);
        rc = oem_load(P, ship, start, src, span, 1, o, out, err);
        P->one_of_many = 1;
        if (rc) oem_free(P);
    }
    free(out);
    if (rc) {
        free(P);
        return NULL;
    }
    return P;
}

void vmm_oem_problem_free(struct oem_problem *P)
{
    if (!P) return;
    oem_free(P);
    free(P);
}

size_t vmm_oem_problem_np(const struct oem_problem *P)
{
    return P->np;
}

double *vmm_oem_problem_params(struct oem_problem *P)
{
    return P->p;
}

size_t vmm_oem_problem_nmeas(const struct oem_problem *P)
{
    return P->runs[0].nmeas;
}

size_t vmm_oem_problem_nsens_fail(const struct oem_problem *P)
{
    return P->nsens_fail;
}

int vmm_oem_problem_cost(double *J, struct oem_problem *P, double *t_fail, vmm_status *st)
{
    size_t bad_run = 0;
    return cost_at(J, P->Rb, P, P->p, &bad_run, t_fail, st);
}

int vmm_oem_problem_normal_eq(const double **A, const double **g, struct oem_problem *P, double *t_fail,
                              vmm_status *st)
{
    size_t bad_run = 0;
    *A = P->A;
    *g = P->g;
    return normal_eq(P->A, P->g, P, P->p, P->Rb, &bad_run, t_fail, st);
}

void vmm_oem_problem_rmse(double *rmse, size_t *npos, const struct oem_problem *P, double sigma_pos)
{
    const orun *ru = &P->runs[0];
    size_t j;
    *rmse = position_rmse(P->Rb + ru->roff, ru, sigma_pos);
    *npos = 0;
    for (j = 0; j < ru->n; j++)
        if (!isnan(ru->z[j * ru->nz + VMM_X0]) && !isnan(ru->z[j * ru->nz + VMM_Y0])) (*npos)++;
}

void vmm_oem_sign_check(vmm_oem_result *out, const vmm_model *start)
{
    sign_check(out, start);
}
