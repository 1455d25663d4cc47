/*
 * oem_sens.c -- forward sensitivities of the output-error refinement's RK4 simulation, the
 * normal equations from them, and the loop over runs on threads (vmm/host/oem_sens.h).
 */
#include "vmm/host/oem_sens.h"

#include <math.h>
#include <pthread.h>
#include <string.h>
#include <unistd.h>

#define NX   VMM_NX
#define MAXC (3 * VMM_MAX_TERMS)
#define MAXE 4 /* the largest exponent of a term (vmm_system_init refuses more) */

/* The rows of the sensitivity matrices are padded to a multiple of 4 (zero columns), so that the
 * loops below run over whole blocks of 4 (which the compiler turns into vector operations). */
static size_t padded(size_t n)
{
    return (n + 3) / 4 * 4;
}

/* Only the columns of the coefficients and of the initial u, v, r are propagated: f does not
 * depend on x0, y0, and psi enters only the kinematics by a rotation, so the columns of the
 * initial x0, y0, psi are exactly e_x0, e_y0 and (-(y0 - y0_init), x0 - x0_init, 1, 0, 0, 0)
 * at every sample of the discrete simulation as well. */
size_t vmm_oem_sens_work_size(size_t nc)
{
    const size_t lp = padded(nc + 3), ld = padded(nc + NX);
    return 5 * NX * lp + 4 * ld + ld * ld;
}

/* d f / d p of the coefficients: f_U += kv fu[j] m_j, f_V += kv fv[j] m_j, f_R += kr fr[j] m_j
 * (kv = V^2/L, kr = V^2/L^2, m_j the monomial of coefficient j at the stage's point) */
typedef struct coef_info {
    size_t nc;
    unsigned char e[MAXC][5];   /* exponents of u', v', r', delta, T' */
    unsigned char rudder[MAXC]; /* 0 a monomial; 1 the rudder feature phi_YN, 2 phi_X */
    int any_rudder;
    double fu[MAXC], fv[MAXC], fr[MAXC];
    size_t nrow[3], row[3][MAXC]; /* per row U, V, R: the coefficients with a non-zero factor */
} coef_info;

static void coef_info_init(coef_info *ci, const vmm_system *sys, const vmm_oem_coefs *cf)
{
    const vmm_model *m = &sys->model;
    size_t j;
    ci->nc = cf->nc;
    ci->any_rudder = 0;
    for (j = 0; j < cf->nc; j++) {
        size_t k = cf->k[j];
        const vmm_monomial *e = cf->d[j] == VMM_DOF_X ? &m->tX[k].e : &m->tYN[k].e;
        double tie = 0;
        ci->e[j][0] = e->u;
        ci->e[j][1] = e->v;
        ci->e[j][2] = e->r;
        ci->e[j][3] = e->delta;
        ci->e[j][4] = e->thrust;
        ci->rudder[j] = 0;
        if (vmm_monomial_is_rudder(e)) { /* no powers: the feature (the exponents read 0) */
            ci->rudder[j] = cf->d[j] == VMM_DOF_X ? 2 : 1;
            ci->any_rudder = 1;
            memset(ci->e[j], 0, sizeof ci->e[j]);
        }
        ci->fu[j] = ci->fv[j] = ci->fr[j] = 0;
        if (cf->d[j] == VMM_DOF_X) {
            ci->fu[j] = (double)sys->iMu;
        } else if (cf->d[j] == VMM_DOF_Y) {
            ci->fv[j] = (double)sys->Minv[0];
            ci->fr[j] = (double)sys->Minv[2];
        } else {
            if (m->tie_rudder && m->flagY[k] == VMM_TERM_TIED)
                tie = vmm_monomial_is_rudder(e) ? (double)m->flow.tie : 1 / (double)m->x_r_prime;
            ci->fv[j] = (double)sys->Minv[0] * tie + (double)sys->Minv[1];
            ci->fr[j] = (double)sys->Minv[2] * tie + (double)sys->Minv[3];
        }
    }
    ci->nrow[0] = ci->nrow[1] = ci->nrow[2] = 0;
    for (j = 0; j < cf->nc; j++) {
        if (ci->fu[j] != 0) ci->row[0][ci->nrow[0]++] = j;
        if (ci->fv[j] != 0) ci->row[1][ci->nrow[1]++] = j;
        if (ci->fr[j] != 0) ci->row[2][ci->nrow[2]++] = j;
    }
}

static void powers(double *p, double x)
{
    p[0] = 1;
    p[1] = x;
    p[2] = x * x;
    p[3] = p[2] * x;
    p[4] = p[2] * p[2];
}

/* One stage at xs with the stage's sensitivity Sin[6*lp] (lp propagated columns): k[6] = f(xs, c),
 * dk = A Sin + B (A = d f / d x at xs, B = d f / d p), folded row by row into the step:
 * acc = dk (first stage) or acc += wgt dk; Sout = S + a dk when Sout is not NULL (the next
 * stage's sensitivity); S += h6 (acc + dk) at the last stage (last != 0). -1 with *st on an
 * error of f or a non-finite derivative. A non-finite Jacobian shows in the sensitivities,
 * which the caller checks. */
/* 1 when A = d f / d x (f not depending on x0, y0) has no entry beyond the structural ones of the
 * kinematics (x0', y0' on psi, u, v; psi' = r) and the velocities (on u, v, r) */
static int structured(const vmm_real *Jr)
{
    return Jr[VMM_IJ(VMM_X0, VMM_R)] == 0 && Jr[VMM_IJ(VMM_Y0, VMM_R)] == 0 &&
           Jr[VMM_IJ(VMM_PSI, VMM_PSI)] == 0 && Jr[VMM_IJ(VMM_PSI, VMM_U)] == 0 &&
           Jr[VMM_IJ(VMM_PSI, VMM_V)] == 0 && Jr[VMM_IJ(VMM_U, VMM_PSI)] == 0 &&
           Jr[VMM_IJ(VMM_V, VMM_PSI)] == 0 && Jr[VMM_IJ(VMM_R, VMM_PSI)] == 0;
}

/* The folds of one row of one stage into the RK4 step, dk = a0 s0 + a1 s1 + a2 s2 + b (A's row
 * over its structural entries times Sin's rows, plus B's row), j < lp (a multiple of 4): the
 * first stage acc = dk, a middle one acc += wgt dk, each with the next stage's row out = S + a dk
 * (out NULL: not needed); the last S += h6 (acc + dk). */
static void fold_first(double *restrict acc, double *restrict out, const double *restrict S,
                       const double *restrict s0, const double *restrict s1, const double *restrict s2,
                       const double *restrict b, double a0, double a1, double a2, double a, size_t lp)
{
    size_t j;
    const size_t n = lp / 4 * 4;
    for (j = 0; j < n; j++) acc[j] = a0 * s0[j] + a1 * s1[j] + a2 * s2[j] + b[j];
    if (out)
        for (j = 0; j < n; j++) out[j] = S[j] + a * acc[j];
}

static void fold_mid(double *restrict acc, double *restrict out, const double *restrict S,
                     const double *restrict s0, const double *restrict s1, const double *restrict s2,
                     const double *restrict b, double a0, double a1, double a2, double wgt, double a,
                     size_t lp)
{
    size_t j;
    const size_t n = lp / 4 * 4;
    if (out)
        for (j = 0; j < n; j++) {
            const double d = a0 * s0[j] + a1 * s1[j] + a2 * s2[j] + b[j];
            acc[j] += wgt * d;
            out[j] = S[j] + a * d;
        }
    else
        for (j = 0; j < n; j++) acc[j] += wgt * (a0 * s0[j] + a1 * s1[j] + a2 * s2[j] + b[j]);
}

static void fold_last(double *restrict S, const double *restrict acc, const double *restrict s0,
                      const double *restrict s1, const double *restrict s2, const double *restrict b,
                      double a0, double a1, double a2, double h6, size_t lp)
{
    size_t j;
    const size_t n = lp / 4 * 4;
    for (j = 0; j < n; j++) S[j] += h6 * (acc[j] + (a0 * s0[j] + a1 * s1[j] + a2 * s2[j] + b[j]));
}

static int stage(double *k, double *restrict acc, double *restrict Sout, double *S, const double *Sin,
                 size_t lp, int first_stage, double wgt, double a, int last, double h6, const vmm_system *sys,
                 const coef_info *ci, const double *xs, const vmm_controls *c, vmm_status *st)
{
    vmm_real xr[NX], fr[NX], Jr[NX * NX];
    double pw[5][MAXE + 1], V2, iV, kv, kr, T = 0, q, mono[MAXC];
    double di[MAXC + 4], bv[4 * (MAXC + 4)];
    size_t i, m, j;
    for (i = 0; i < NX; i++) xr[i] = (vmm_real)xs[i];
    if ((*st = vmm_system_f(sys, fr, Jr, xr, c)) != VMM_OK) return -1;
    for (i = 0; i < NX; i++) {
        k[i] = (double)fr[i];
        if (!isfinite(k[i])) {
            *st = VMM_ENONFINITE;
            return -1;
        }
    }
    kv = kr = 0;
    if (ci->nc > 0) {
        /* B: the monomials at the primed point (as vmm_system_f primes it) */
        V2 = (double)xr[VMM_U] * (double)xr[VMM_U] + (double)xr[VMM_V] * (double)xr[VMM_V];
        iV = 1 / sqrt(V2);
        q = (double)sys->half_rho_L2 * V2;
        if (sys->uses_thrust) {
            vmm_real Tr;
            if ((*st = vmm_system_thrust(&Tr, sys, xr, c)) != VMM_OK) return -1;
            T = (double)Tr;
        }
        powers(pw[0], (double)xr[VMM_U] * iV);
        powers(pw[1], (double)xr[VMM_V] * iV);
        powers(pw[2], (double)xr[VMM_R] * (double)sys->ship.L * iV);
        powers(pw[3], (double)c->delta);
        powers(pw[4], T / q);
        kv = V2 * (double)sys->iL;
        kr = V2 * (double)sys->iL2;
        for (j = 0; j < ci->nc; j++) {
            const unsigned char *e = ci->e[j];
            mono[j] = pw[0][e[0]] * pw[1][e[1]] * pw[2][e[2]] * pw[3][e[3]] * pw[4][e[4]];
        }
        if (ci->any_rudder) {
            /* the rudder features at the same primed point (the core's, in vmm_real) */
            vmm_real phi[2];
            if ((*st = vmm_rudder_features(phi, NULL, &sys->model.flow, (vmm_real)pw[0][1],
                                           (vmm_real)pw[1][1], (vmm_real)pw[2][1], (vmm_real)pw[3][1],
                                           (vmm_real)pw[4][1])) != VMM_OK)
                return -1;
            for (j = 0; j < ci->nc; j++)
                if (ci->rudder[j]) mono[j] = (double)phi[ci->rudder[j] == 2 ? 1 : 0];
        }
    }
    /* B row by row (0 outside the row's coefficients), then a row of 0 (the kinematics') */
    for (j = 0; j < lp; j++) bv[3 * lp + j] = 0;
    for (i = 0; i < 3; i++) {
        const double *f = i == 0 ? ci->fu : i == 1 ? ci->fv : ci->fr;
        const double kk = i == 2 ? kr : kv;
        const size_t *rw = ci->row[i], nr = ci->nrow[i];
        double *bi = bv + i * lp;
        for (j = 0; j < lp; j++) bi[j] = 0;
        for (m = 0; m < nr; m++) {
            j = rw[m];
            bi[j] = kk * f[j] * mono[j];
        }
    }
    if (structured(Jr)) {
        /* dk_i = sum over A's structural entries of row i (the kinematics: x0', y0' on psi, u, v;
           psi' = r; the velocities on u, v, r) times Sin's rows, + B; folded into the step in the
           same loop. The sums in the order of the general loop below (an entry that happens to
           be 0 adds 0). */
        const double *sp = Sin + VMM_PSI * lp, *su = Sin + VMM_U * lp, *sv = Sin + VMM_V * lp,
                     *sr = Sin + VMM_R * lp;
        for (i = 0; i < NX; i++) {
            const double *s0 = i < VMM_PSI    ? sp
                               : i == VMM_PSI ? sr
                                              : su,
                         *s1 = i < VMM_PSI    ? su
                               : i == VMM_PSI ? sr
                                              : sv,
                         *s2 = i < VMM_PSI ? sv : sr, *bi = i >= VMM_U ? bv + (i - VMM_U) * lp : bv + 3 * lp;
            const double a0 = (double)Jr[VMM_IJ(i, i < VMM_PSI    ? VMM_PSI
                                                   : i == VMM_PSI ? VMM_R
                                                                  : VMM_U)],
                         a1 = i == VMM_PSI ? 0 : (double)Jr[VMM_IJ(i, i < VMM_PSI ? VMM_U : VMM_V)],
                         a2 = i == VMM_PSI ? 0 : (double)Jr[VMM_IJ(i, i < VMM_PSI ? VMM_V : VMM_R)];
            /* the next stage needs the rows psi, u, v, r only (f does not depend on x0, y0) */
            double *oi = Sout && i >= VMM_PSI ? Sout + i * lp : NULL;
            if (first_stage) fold_first(acc + i * lp, oi, S + i * lp, s0, s1, s2, bi, a0, a1, a2, a, lp);
            else if (!last) fold_mid(acc + i * lp, oi, S + i * lp, s0, s1, s2, bi, a0, a1, a2, wgt, a, lp);
            else fold_last(S + i * lp, acc + i * lp, s0, s1, s2, bi, a0, a1, a2, h6, lp);
        }
        return 0;
    }
    /* the general loop: dk row by row over A's non-zero entries (f does not depend on x0, y0),
       then folded into the step */
    for (i = 0; i < NX; i++) {
        double *restrict ai = acc + i * lp, *si = S + i * lp;
        int first = 1;
        for (m = VMM_PSI; m < NX; m++) {
            const double aj = (double)Jr[VMM_IJ(i, m)];
            const double *sm = Sin + m * lp;
            if (aj == 0) continue;
            if (first)
                for (j = 0; j < lp; j++) di[j] = aj * sm[j];
            else
                for (j = 0; j < lp; j++) di[j] += aj * sm[j];
            first = 0;
        }
        if (first)
            for (j = 0; j < lp; j++) di[j] = 0;
        if (i >= VMM_U)
            for (j = 0; j < lp; j++) di[j] += bv[(i - VMM_U) * lp + j];
        if (first_stage)
            for (j = 0; j < lp; j++) ai[j] = di[j];
        else if (!last)
            for (j = 0; j < lp; j++) ai[j] += wgt * di[j];
        if (Sout && i >= VMM_PSI)
            for (j = 0; j < lp; j++) Sout[i * lp + j] = si[j] + a * di[j];
        if (last)
            for (j = 0; j < lp; j++) si[j] += h6 * (ai[j] + di[j]);
    }
    return 0;
}

/* the lower triangle of T[ld*ld] (stride ld, rounded up to blocks of 4 into the upper part,
 * which is never read) += sum over q < nq of r_q^T r_q */
static void syrk_rows(double *restrict T, double *const *r, int nq, size_t nl, size_t ld)
{
    size_t a, b;
    if (nq == 3) {
        const double *restrict r0 = r[0], *restrict r1 = r[1], *restrict r2 = r[2];
        for (a = 0; a < nl; a++) {
            const double p0 = r0[a], p1 = r1[a], p2 = r2[a];
            double *restrict Ta = T + a * ld;
            for (b = 0; b <= a; b += 4) {
                Ta[b] += p0 * r0[b] + p1 * r1[b] + p2 * r2[b];
                Ta[b + 1] += p0 * r0[b + 1] + p1 * r1[b + 1] + p2 * r2[b + 1];
                Ta[b + 2] += p0 * r0[b + 2] + p1 * r1[b + 2] + p2 * r2[b + 2];
                Ta[b + 3] += p0 * r0[b + 3] + p1 * r1[b + 3] + p2 * r2[b + 3];
            }
        }
    } else {
        int q;
        for (q = 0; q < nq; q++) {
            const double *restrict rq = r[q];
            for (a = 0; a < nl; a++) {
                const double p0 = rq[a];
                double *restrict Ta = T + a * ld;
                for (b = 0; b <= a; b += 4) {
                    Ta[b] += p0 * rq[b];
                    Ta[b + 1] += p0 * rq[b + 1];
                    Ta[b + 2] += p0 * rq[b + 2];
                    Ta[b + 3] += p0 * rq[b + 3];
                }
            }
        }
    }
}

/* vmm_oem_sens over the first nres samples of o, nz (3 or 4) residuals per sample; with S_end
 * (then o has nres + 1 samples) the simulation goes on to sample nres: S_end[6*nl] (row-major,
 * stride nl) = d x / d p there and x_end[6] the state */
static int sens_core(double *A, double *g, double *cols, double *S_end, double *x_end, const vmm_system *sys,
                     const vmm_oem_coefs *cf, const vmm_oem_sens_run *o, const vmm_controls *cmid,
                     size_t nres, size_t nz, const double *rb, double *work, double *t_fail, vmm_status *st)
{
    coef_info ci;
    /* propagated columns: the coefficients, then the initial u, v, r (lp of them, padded); the
       residual rows: the coefficients, then the initial x0, y0, psi, u, v, r (ld, padded) */
    const size_t nc = cf->nc, nl = nc + NX, lp = padded(nc + 3), ld = padded(nl), len = NX * lp,
                 nn = nz * nres, n = S_end ? nres + 1 : nres;
    double *S = work, *Sa = S + len, *Sb = Sa + len, *acc = Sb + len, *rr = acc + 2 * len, *T = rr + 4 * ld;
    double x[NX], xs[NX], k1[NX], k2[NX], k3[NX], k4[NX];
    size_t i, j, a, b;
    int q;
    *st = VMM_OK;
    coef_info_init(&ci, sys, cf);
    memset(S, 0, len * sizeof *S);
    memset(rr, 0, 4 * ld * sizeof *rr);
    for (j = 0; j < 3; j++) S[(VMM_U + j) * lp + nc + j] = 1;
    for (j = 0; j < NX; j++) x[j] = o->x_init[j];
    if (A) {
        memset(T, 0, ld * ld * sizeof *T);
        memset(g, 0, nl * sizeof *g);
    }
    for (i = 0; i < n; i++) {
        const double *z = o->z + nz * i;
        /* d (x0, y0, psi, r) / d psi_init */
        const double dpsi[4] = {-(x[VMM_Y0] - o->x_init[VMM_Y0]), x[VMM_X0] - o->x_init[VMM_X0], 1, 0};
        double *r[4];
        int nq = 0;
        if (i == nres) { /* the continuation's last sample: no residuals */
            for (j = 0; j < 3 * lp; j++)
                if (!isfinite(S[j])) {
                    *t_fail = o->t[i];
                    *st = VMM_ENONFINITE;
                    return -1;
                }
            break;
        }
        /* the residuals' derivatives at sample i: -(d x_s / d p) / w[q] for the measured q (x0,
           y0, psi are the state's first rows; the fourth residual, r, is the state VMM_R) */
        for (q = 0; q < (int)nz; q++) {
            const int s = q < 3 ? q : VMM_R;
            double *restrict rq = rr + (size_t)nq * ld;
            const double *restrict sq = S + (size_t)s * lp;
            const double iw = o->sw ? -o->sw[nz * i + (size_t)q] / o->w[q] : -1 / o->w[q];
            if (isnan(z[q])) {
                if (cols)
                    for (j = 0; j < nl; j++) cols[j * nn + nz * i + (size_t)q] = 0;
                continue;
            }
            for (j = 0; j < nc; j++) rq[j] = iw * sq[j];
            rq[nc + VMM_X0] = s == VMM_X0 ? iw : 0;
            rq[nc + VMM_Y0] = s == VMM_Y0 ? iw : 0;
            rq[nc + VMM_PSI] = iw * dpsi[q];
            for (j = 0; j < 3; j++) rq[nc + VMM_U + j] = iw * sq[nc + j];
            if (cols)
                for (j = 0; j < nl; j++) cols[j * nn + nz * i + (size_t)q] = rq[j];
            if (A) {
                const double e = rb[nz * i + (size_t)q];
                for (j = 0; j < nl; j++) g[j] -= rq[j] * e;
            }
            r[nq++] = rq;
        }
        if (A) syrk_rows(T, r, nq, nl, ld);
        if (cols || i + 1 == nres)
            for (j = 0; j < 3 * lp; j++)
                if (!isfinite(S[j])) {
                    *t_fail = o->t[i];
                    *st = VMM_ENONFINITE;
                    return -1;
                }
        if (i + 1 < n) {
            const double h = (double)(vmm_real)(o->t[i + 1] - o->t[i]), h6 = h / 6.0;
            vmm_controls cm;
            if (cmid) {
                cm = cmid[i];
            } else {
                cm.delta = VMM_R(0.5) * (o->c[i].delta + o->c[i + 1].delta);
                cm.thrust = VMM_R(0.5) * (o->c[i].thrust + o->c[i + 1].thrust);
                cm.rev = VMM_R(0.5) * (o->c[i].rev + o->c[i + 1].rev);
            }
            *t_fail = o->t[i];
            /* the stages as vmm_sim_rk4_step takes them, each with its sensitivity */
            if (stage(k1, acc, Sa, S, S, lp, 1, 1, 0.5 * h, 0, h6, sys, &ci, x, &o->c[i], st)) return -1;
            for (j = 0; j < NX; j++) xs[j] = x[j] + 0.5 * h * k1[j];
            if (stage(k2, acc, Sb, S, Sa, lp, 0, 2, 0.5 * h, 0, h6, sys, &ci, xs, &cm, st)) return -1;
            for (j = 0; j < NX; j++) xs[j] = x[j] + 0.5 * h * k2[j];
            if (stage(k3, acc, Sa, S, Sb, lp, 0, 2, h, 0, h6, sys, &ci, xs, &cm, st)) return -1;
            for (j = 0; j < NX; j++) xs[j] = x[j] + h * k3[j];
            if (stage(k4, acc, NULL, S, Sa, lp, 0, 1, 0, 1, h6, sys, &ci, xs, &o->c[i + 1], st)) return -1;
            for (j = 0; j < NX; j++) x[j] = x[j] + h / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
        }
    }
    if (A) {
        for (a = 0; a < nl; a++)
            for (b = 0; b <= a; b++) A[a * nl + b] = A[b * nl + a] = T[a * ld + b];
        /* a non-finite sensitivity anywhere reaches A's diagonal or g */
        for (a = 0; a < nl; a++)
            if (!isfinite(A[a * nl + a]) || !isfinite(g[a])) {
                *t_fail = o->t[nres - 1];
                *st = VMM_ENONFINITE;
                return -1;
            }
    }
    if (S_end) {
        /* d x / d p at sample nres: the propagated columns, and the exact x0, y0, psi ones */
        const double dpsi[2] = {-(x[VMM_Y0] - o->x_init[VMM_Y0]), x[VMM_X0] - o->x_init[VMM_X0]};
        for (q = 0; q < NX; q++) {
            double *sq = S_end + (size_t)q * nl;
            for (j = 0; j < nc; j++) sq[j] = S[(size_t)q * lp + j];
            sq[nc + VMM_X0] = q == VMM_X0 ? 1 : 0;
            sq[nc + VMM_Y0] = q == VMM_Y0 ? 1 : 0;
            sq[nc + VMM_PSI] = q < VMM_PSI ? dpsi[q] : q == VMM_PSI ? 1 : 0;
            for (j = 0; j < 3; j++) sq[nc + VMM_U + j] = S[(size_t)q * lp + nc + j];
        }
        for (j = 0; j < NX; j++) x_end[j] = x[j];
    }
    return 0;
}

int vmm_oem_sens(double *A, double *g, double *cols, const vmm_system *sys, const vmm_oem_coefs *cf,
                 const vmm_oem_sens_run *o, const double *rb, double *work, double *t_fail, vmm_status *st)
{
    return sens_core(A, g, cols, NULL, NULL, sys, cf, o, NULL, o->n, 3, rb, work, t_fail, st);
}

int vmm_oem_sens_mid(double *A, double *g, double *cols, const vmm_system *sys, const vmm_oem_coefs *cf,
                     const vmm_oem_sens_run *o, const vmm_controls *cmid, const double *rb, double *work,
                     double *t_fail, vmm_status *st)
{
    return sens_core(A, g, cols, NULL, NULL, sys, cf, o, cmid, o->n, 3, rb, work, t_fail, st);
}

int vmm_oem_sens_nz(double *A, double *g, double *cols, double *S_end, double *x_end, const vmm_system *sys,
                    const vmm_oem_coefs *cf, const vmm_oem_sens_run *o, const vmm_controls *cmid, size_t nres,
                    size_t nz, const double *rb, double *work, double *t_fail, vmm_status *st)
{
    if (nz != 3 && nz != 4) {
        *t_fail = o->t[0];
        *st = VMM_EINVAL;
        return -1;
    }
    return sens_core(A, g, cols, S_end, x_end, sys, cf, o, cmid, nres, nz, rb, work, t_fail, st);
}

size_t vmm_oem_sens_nchunks(size_t n)
{
    return n > VMM_OEM_CHUNK ? (n + VMM_OEM_CHUNK - 1) / VMM_OEM_CHUNK : 1;
}

size_t vmm_oem_sens_chunk_start(size_t n, size_t c)
{
    return c * n / vmm_oem_sens_nchunks(n);
}

int vmm_oem_sens_chunk(double *A, double *g, double *S_end, double *x_end, const vmm_system *sys,
                       const vmm_oem_coefs *cf, const vmm_oem_sens_run *o, size_t nres, const double *rb,
                       double *work, double *t_fail, vmm_status *st)
{
    return sens_core(A, g, NULL, S_end, x_end, sys, cf, o, NULL, nres, 3, rb, work, t_fail, st);
}

int vmm_oem_sens_chunk_mid(double *A, double *g, double *S_end, double *x_end, const vmm_system *sys,
                           const vmm_oem_coefs *cf, const vmm_oem_sens_run *o, const vmm_controls *cmid,
                           size_t nres, const double *rb, double *work, double *t_fail, vmm_status *st)
{
    return sens_core(A, g, NULL, S_end, x_end, sys, cf, o, cmid, nres, 3, rb, work, t_fail, st);
}

void vmm_oem_sens_chain(double *A, double *g, double *Sig, const double *Ac, const double *gc,
                        const double *S_end, size_t nc, double *work)
{
    const size_t nl = nc + NX;
    double *B = work, *Sn = B + nl * nl;
    size_t a, b, m;
    /* B = Ac E, E = [I 0; Sig] */
    for (a = 0; a < nl; a++)
        for (b = 0; b < nl; b++) {
            double s = b < nc ? Ac[a * nl + b] : 0;
            for (m = 0; m < NX; m++) s += Ac[a * nl + nc + m] * Sig[m * nl + b];
            B[a * nl + b] = s;
        }
    /* A += E^T B (the lower triangle, mirrored), g += E^T gc */
    for (a = 0; a < nl; a++) {
        double s = a < nc ? gc[a] : 0;
        for (m = 0; m < NX; m++) s += Sig[m * nl + a] * gc[nc + m];
        g[a] += s;
        for (b = 0; b <= a; b++) {
            double t = a < nc ? B[a * nl + b] : 0;
            for (m = 0; m < NX; m++) t += Sig[m * nl + a] * B[(nc + m) * nl + b];
            A[a * nl + b] += t;
            if (b != a) A[b * nl + a] = A[a * nl + b];
        }
    }
    /* the next chunk's start: S_end E */
    if (!S_end) return;
    for (a = 0; a < NX; a++)
        for (b = 0; b < nl; b++) {
            double s = b < nc ? S_end[a * nl + b] : 0;
            for (m = 0; m < NX; m++) s += S_end[a * nl + nc + m] * Sig[m * nl + b];
            Sn[a * nl + b] = s;
        }
    memcpy(Sig, Sn, NX * nl * sizeof *Sig);
}

int vmm_oem_default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 ? (n > 256 ? 256 : (int)n) : 1;
}

typedef struct pfor {
    size_t n, next;
    pthread_mutex_t mu;
    void (*fn)(void *ctx, size_t i, int worker);
    void *ctx;
} pfor;

typedef struct pfor_worker {
    pfor *pf;
    int id;
} pfor_worker;

static void *pfor_run(void *arg)
{
    const pfor_worker *w = arg;
    pfor *pf = w->pf;
    for (;;) {
        size_t i;
        pthread_mutex_lock(&pf->mu);
        i = pf->next++;
        pthread_mutex_unlock(&pf->mu);
        if (i >= pf->n) break;
        pf->fn(pf->ctx, i, w->id);
    }
    return NULL;
}

int vmm_oem_parallel_for(size_t n, int threads, void (*fn)(void *ctx, size_t i, int worker), void *ctx)
{
    enum { MAXT = 256 };
    pthread_t th[MAXT];
    pfor_worker wk[MAXT];
    pfor pf;
    int t, started = 0;
    size_t i;
    if (threads <= 0) threads = vmm_oem_default_threads();
    if (threads > MAXT) threads = MAXT;
    if ((size_t)threads > n) threads = n > 0 ? (int)n : 1;
    if (threads == 1) {
        for (i = 0; i < n; i++) fn(ctx, i, 0);
        return 1;
    }
    pf.n = n;
    pf.next = 0;
    pf.fn = fn;
    pf.ctx = ctx;
    if (pthread_mutex_init(&pf.mu, NULL) != 0) {
        for (i = 0; i < n; i++) fn(ctx, i, 0);
        return 1;
    }
    for (t = 1; t < threads; t++) {
        wk[t].pf = &pf;
        wk[t].id = t;
        if (pthread_create(&th[t], NULL, pfor_run, &wk[t]) != 0) break;
        started++;
    }
    wk[0].pf = &pf;
    wk[0].id = 0;
    (void)pfor_run(&wk[0]);
    for (t = 1; t <= started; t++) pthread_join(th[t], NULL);
    pthread_mutex_destroy(&pf.mu);
    return started + 1;
}
