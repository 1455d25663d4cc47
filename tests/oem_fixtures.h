/* tests/oem_fixtures.h -- the fixture of the output-error tests (test_oem.c, test_oem_hybrid.c,
 * test_oem_step.c): the worst coefficient errors against the truth,
 * CVODE zigzags of a model on the synthetic wPCC ship, a span over a whole run from its exact
 * first state, the truth with every free coefficient off by +-5 %, and four of the vendored
 * KVLCC2 zigzags. Include after testutil.h and wpcc_truth.h (uses its ship and truth). */
#ifndef OEM_FIXTURES_H
#define OEM_FIXTURES_H

#include <math.h>
#include <string.h>
#include "vmm/host/hsva.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/num.h"
#include "vmm/host/oem.h"
#include "vmm/host/sim.h"

/* the largest relative coefficient error against the truth (its name into worst) */
static inline double oem_worst_rel(const vmm_model *est, char *worst, size_t size)
{
    int d;
    size_t k;
    double w = 0;
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(est, (vmm_dof)d), *t = vmm_model_coef_c(&truth, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(&truth, (vmm_dof)d); k++) {
            double e = t[k] != 0 ? fabs((double)c[k] / (double)t[k] - 1) : fabs((double)c[k]);
            if (e > w) {
                w = e;
                vmm_model_term_name(worst, size, &truth, (vmm_dof)d, k);
            }
        }
    }
    return w;
}

/* the largest coefficient error in units of its standard error at the campaign's noise (the se
 * divided by sqrt(sigma2), as if the misfit were the weights' noise) */
static inline double oem_worst_se(const vmm_oem_result *res)
{
    int d;
    size_t j;
    double ws = 0;
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(&res->model, (vmm_dof)d),
                       *t = vmm_model_coef_c(&truth, (vmm_dof)d),
                       *se = vmm_model_se_c(&res->model, (vmm_dof)d);
        for (j = 0; j < vmm_model_nterms(&truth, (vmm_dof)d); j++) {
            double s1 = (double)se[j] / sqrt(res->sigma2);
            if (se[j] > 0 && fabs((double)(c[j] - t[j])) / s1 > ws) ws = fabs((double)(c[j] - t[j])) / s1;
        }
    }
    return ws;
}

/* The free coefficients of the truth model: dof d[n] and index k[n]; returns n. */
static inline size_t oem_free_coefs(int *d, size_t *k)
{
    size_t n = 0, j;
    int dd;
    for (dd = 0; dd < 3; dd++)
        for (j = 0; j < vmm_model_nterms(&truth, (vmm_dof)dd); j++)
            if (vmm_model_flags_c(&truth, (vmm_dof)dd)[j] == VMM_TERM_FREE) {
                d[n] = dd;
                k[n++] = j;
            }
    return n;
}

/* Parameter j of a central-difference check of the output error's sensitivities: j < nc the
 * free coefficient (d[j], k[j]) of base, relative step 1e-4 (ties applied), else the initial
 * state x0[j - nc] (1e-3 m for x0, y0, 1e-5 rad for psi, 1e-4 relative for u, v, r). The
 * models mp, mm and states xp, xm get the + and - perturbations; returns the half step taken. */
static inline double oem_cdiff_pair(vmm_model *mp, vmm_model *mm, double *xp, double *xm, const vmm_model *base,
                                    const double *x0, const int *d, const size_t *k, size_t nc, size_t j)
{
    double h;
    *mp = *base;
    *mm = *base;
    memcpy(xp, x0, 6 * sizeof *xp);
    memcpy(xm, x0, 6 * sizeof *xm);
    if (j < nc) {
        vmm_real *cp = vmm_model_coef(mp, (vmm_dof)d[j]), *cm = vmm_model_coef(mm, (vmm_dof)d[j]);
        double v = (double)cp[k[j]];
        h = 1e-4 * fabs(v);
        cp[k[j]] = (vmm_real)(v + h);
        cm[k[j]] = (vmm_real)(v - h);
        h = 0.5 * ((double)cp[k[j]] - (double)cm[k[j]]);
        vmm_model_apply_ties(mp);
        vmm_model_apply_ties(mm);
    } else {
        size_t s = j - nc;
        h = s < 2 ? 1e-3 : s == 2 ? 1e-5 : 1e-4 * (fabs(x0[s]) > 1e-3 ? fabs(x0[s]) : 1e-3);
        xp[s] += h;
        xm[s] -= h;
        h = 0.5 * (xp[s] - xm[s]);
    }
    return h;
}

/* A zigzag (rudder, trigger [deg]) of model on the wPCC ship, CVODE (rtol 1e-10, atol 1e-12),
 * sampled every dt seconds, exact positions, into track. */
static inline void oem_zigzag(vmm_run *track, const vmm_model *model, double rudder, double trigger,
                              double dt)
{
    vmm_system sys;
    vmm_manoeuvre m;
    vmm_sim_opts so;
    vmm_err err = VMM_ERR_INIT;
    assert_int_equal(vmm_system_init(&sys, &ship, model, VMM_THRUST_GIVEN), VMM_OK);
    vmm_manoeuvre_default(&m, &ship);
    m.kind = VMM_MAN_ZIGZAG;
    m.rudder = rudder * VMM_DEG_D;
    m.trigger = trigger * VMM_DEG_D;
    m.dt_out = dt;
    vmm_sim_opts_default(&so);
    so.rtol = 1e-10;
    so.atol = 1e-12;
    vmm_run_init(track);
    if (vmm_manoeuvre_run(NULL, track, &sys, &m, &so, NULL, &err)) fail_msg("%s", err.msg);
}

/* Rows row0 .. row0 + n - 1 of a simulated track as the refinement's log: times t[n], the
 * measurements z[3n] (x0, y0, psi; with perturb != 0 plus a fixed pattern, 0.01 sin(0.7 i) m,
 * -0.01 cos(0.3 i) m, 1e-3 sin(0.5 i) rad, so that the fit has residuals), the controls c[n]
 * (delta, thrust; rev 0) and the track's state at row0 into x0[6]. */
static inline void oem_log_rows(double *t, double *z, vmm_controls *c, double *x0, const vmm_run *tr,
                                size_t row0, size_t n, int perturb)
{
    static const char *const st[6] = {"x0", "y0", "psi", "u", "v", "r"};
    const int jt = vmm_run_col(tr, "time"), jx = vmm_run_col(tr, "x0"), jy = vmm_run_col(tr, "y0"),
              jp = vmm_run_col(tr, "psi"), jd = vmm_run_col(tr, "delta"), jT = vmm_run_col(tr, "thrust");
    size_t i;
    int j;
    assert_true(tr->n >= row0 + n);
    for (i = 0; i < n; i++) {
        const size_t row = row0 + i;
        t[i] = VMM_RUN_AT(tr, row, jt);
        z[3 * i] = VMM_RUN_AT(tr, row, jx);
        z[3 * i + 1] = VMM_RUN_AT(tr, row, jy);
        z[3 * i + 2] = VMM_RUN_AT(tr, row, jp);
        if (perturb) {
            z[3 * i] = VMM_RUN_AT(tr, row, jx) + 0.01 * sin(0.7 * (double)i);
            z[3 * i + 1] = VMM_RUN_AT(tr, row, jy) - 0.01 * cos(0.3 * (double)i);
            z[3 * i + 2] = VMM_RUN_AT(tr, row, jp) + 1e-3 * sin(0.5 * (double)i);
        }
        c[i].delta = (vmm_real)VMM_RUN_AT(tr, row, jd);
        c[i].thrust = (vmm_real)VMM_RUN_AT(tr, row, jT);
        c[i].rev = 0;
    }
    for (j = 0; j < 6; j++) x0[j] = VMM_RUN_AT(tr, row0, vmm_run_col(tr, st[j]));
}

/* The span over all of run (not copied; name is its name in messages), from the run's first
 * x0 y0 psi u v r. */
static inline void oem_span_of(vmm_oem_span *s, const vmm_run *run, const char *name)
{
    int jt = vmm_run_col(run, "time"), j;
    static const char *const st[6] = {"x0", "y0", "psi", "u", "v", "r"};
    memset(s, 0, sizeof *s);
    s->run = run;
    s->name = name;
    s->t0 = VMM_RUN_AT(run, 0, jt);
    s->t1 = VMM_RUN_AT(run, run->n - 1, jt);
    for (j = 0; j < 6; j++) s->x_init[j] = VMM_RUN_AT(run, 0, vmm_run_col(run, st[j]));
}

/* The truth with every free coefficient off by +-5 % (alternating, in term order X, Y, N),
 * the ties applied. */
static inline void oem_perturbed(vmm_model *m)
{
    int d;
    size_t k, i = 0;
    *m = truth;
    for (d = 0; d < 3; d++) {
        vmm_real *c = vmm_model_coef(m, (vmm_dof)d);
        const unsigned char *fl = vmm_model_flags_c(m, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(m, (vmm_dof)d); k++)
            if (fl[k] == VMM_TERM_FREE) c[k] *= (vmm_real)(i++ % 2 ? 0.95 : 1.05);
    }
    vmm_model_apply_ties(m);
}

/* Four of the vendored HSVA KVLCC2 zigzags (measured thrust), the real runs of the refinement. */
#define OEM_KVLCC2_NR 4
static const char *const oem_kvlcc2_files[OEM_KVLCC2_NR] = {
    "data/kvlcc2/hsva/HSVA_CPMC_KVLCC2_Z_10_10_P.dat", "data/kvlcc2/hsva/HSVA_CPMC_KVLCC2_Z_10_10_S.dat",
    "data/kvlcc2/hsva/HSVA_CPMC_KVLCC2_Z_20_10_P.dat", "data/kvlcc2/hsva/HSVA_CPMC_KVLCC2_Z_35_05.dat"};

/* The ship data/kvlcc2.ship into ks and the runs of oem_kvlcc2_files into runs[OEM_KVLCC2_NR],
 * rp[r] = &runs[r] (the caller frees the runs). */
static inline void oem_kvlcc2_read(vmm_ship *ks, vmm_run *runs, const vmm_run **rp)
{
    vmm_err err = VMM_ERR_INIT;
    size_t r;
    if (vmm_ship_read(ks, "data/kvlcc2.ship", &err)) fail_msg("%s", err.msg);
    for (r = 0; r < OEM_KVLCC2_NR; r++) {
        if (vmm_hsva_read(&runs[r], oem_kvlcc2_files[r], &err)) fail_msg("%s", err.msg);
        rp[r] = &runs[r];
    }
}

/* ---- the refinement's simulation written out again, for the tests' independent references ----
 * One RK4 step of sys (vmm_sim_rk4_step) from sample i to i + 1 of a log t[], c[]: the stage
 * controls c[i] (stage 0), their midpoint mean (stages 1 and 2), c[i + 1] (stage 3); the step in
 * vmm_real as the refinement takes it; x[6] in place. */
typedef struct oem_stage_c {
    const vmm_controls *c;
    size_t i;
    vmm_controls cm;
} oem_stage_c;

static inline int oem_stage_controls(void *u, vmm_controls *c, int stage, double t, const double *x,
                                     vmm_err *err)
{
    const oem_stage_c *s = u;
    (void)t;
    (void)x;
    (void)err;
    *c = stage == 0 ? s->c[s->i] : stage == 3 ? s->c[s->i + 1] : s->cm;
    return 0;
}

static inline void oem_log_rk4_step(double *x, const vmm_system *sys, const double *t, const vmm_controls *c,
                                    size_t i)
{
    double k1[6];
    vmm_status st;
    oem_stage_c sc;
    sc.c = c;
    sc.i = i;
    sc.cm.delta = VMM_R(0.5) * (c[i].delta + c[i + 1].delta);
    sc.cm.thrust = VMM_R(0.5) * (c[i].thrust + c[i + 1].thrust);
    sc.cm.rev = VMM_R(0.5) * (c[i].rev + c[i + 1].rev);
    assert_int_equal(vmm_sim_rk4_step(x, k1, 0, vmm_system_f, sys, oem_stage_controls, &sc, t[i], x,
                                      (double)(vmm_real)(t[i + 1] - t[i]), &st, NULL),
                     0);
}

/* The weighted residuals res[3n] of the RK4 simulation of model m on the wPCC ship from x_init
 * against a log t[n], z[3n] (x0 y0 psi), c[n], weights w[3]: the refinement's definition written
 * out again (a NaN measurement has no residual: 0). */
static inline void oem_log_residuals(double *res, const vmm_model *m, const double *t, const double *z,
                                     const vmm_controls *c, size_t n, const double *x_init, const double *w)
{
    vmm_system sys;
    double x[6];
    size_t i;
    int j;
    assert_int_equal(vmm_system_init(&sys, &ship, m, VMM_THRUST_GIVEN), VMM_OK);
    for (j = 0; j < 6; j++) x[j] = x_init[j];
    for (i = 0; i < n; i++) {
        for (j = 0; j < 3; j++) {
            const double e = j == 2 ? vmm_wrap_pi(z[3 * i + 2] - x[2]) : z[3 * i + j] - x[j];
            res[3 * i + j] = isnan(z[3 * i + j]) ? 0 : e / w[j];
        }
        if (i + 1 < n) oem_log_rk4_step(x, &sys, t, c, i);
    }
}

#endif
