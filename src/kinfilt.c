/* src/kinfilt.c -- the model-independent kinematic estimator (vmm/kinfilt.h): three white-jerk
 * Kalman filters on x0, y0, psi (and the yaw rate, when a gyro measures it, with its bias as a
 * fourth state of the heading axis) with a fixed-lag RTS smoother over a ring of filtered states. */
#include "vmm/kinfilt.h"
#include "vmm/ekf.h"
#include "vmm/linalg.h"

/* The flat per-axis layout of vmm_kinfilt_entry.s, .C and vmm_kinfilt.P: axis ax's state at
   S_OFF(ax), its n x n row-major matrices at C_OFF(ax) (n 3, the heading's 4 with the bias). */
#define S_OFF(ax)    ((size_t)(ax)*3)
#define C_OFF(ax)    ((size_t)(ax)*9)
#define AX_N(kf, ax) ((ax) == 2 ? (kf)->n_psi : (size_t)3)

vmm_status vmm_kinfilt_default_opts(vmm_kinfilt_opts *opts)
{
    if (!opts) return VMM_EINVAL;
    opts->sigma_pos = VMM_R(0.0167);
    opts->sigma_psi = VMM_R(0.167) * VMM_PI / VMM_R(180.0);
    opts->q_pos = VMM_R(1e-3);
    opts->q_psi = VMM_R(1e-5);
    opts->sigma_r = VMM_R(0.02) * VMM_PI / VMM_R(180.0);
    opts->q_bias = VMM_KINFILT_Q_BIAS;
    opts->sigma_bias = VMM_R(0.5) * VMM_PI / VMM_R(180.0);
    opts->lag = 30;
    opts->gate = VMM_R(5.0);
    opts->gap_max = VMM_R(1.0);
    return VMM_OK;
}

static int fin_pos(vmm_real v)
{
    return VMM_ISFINITE(v) && v > VMM_R(0.0);
}

vmm_status vmm_kinfilt_init(vmm_kinfilt *kf, const vmm_kinfilt_opts *opts)
{
    if (!kf) return VMM_EINVAL;
    if (opts) {
        const vmm_real pos[] = {
            opts->sigma_pos, opts->sigma_psi, opts->sigma_r,    opts->q_pos,
            opts->q_psi,     opts->gap_max,   opts->sigma_bias, opts->q_bias + VMM_R(1.0)};
        size_t i;
        for (i = 0; i < sizeof pos / sizeof pos[0]; i++)
            if (!fin_pos(pos[i])) return VMM_EINVAL;
        if (opts->lag > VMM_KINFILT_MAX_LAG || !VMM_ISFINITE(opts->gate) || opts->q_bias < VMM_R(0.0))
            return VMM_EINVAL;
        kf->opts = *opts;
    } else {
        (void)vmm_kinfilt_default_opts(&kf->opts);
    }
    kf->n_psi = kf->opts.q_bias > VMM_R(0.0) ? 4 : 3;
    kf->n = 0;
    kf->head = 0;
    kf->ready = 0;
    kf->bias_set = 0;
    kf->n_meas = kf->n_gated = kf->n_missing = kf->n_restart = kf->n_rate = 0;
    return VMM_OK;
}

/* out = F(h) s, n 3 or 4 (the bias, s[3], constant) */
static void predict_mean(vmm_real *out, const vmm_real *s, vmm_real h, size_t n)
{
    out[0] = s[0] + h * s[1] + VMM_R(0.5) * h * h * s[2];
    out[1] = s[1] + h * s[2];
    out[2] = s[2];
    if (n > 3) out[3] = s[3];
}

/* F(h), n x n */
static void trans(vmm_real *F, vmm_real h, size_t n)
{
    size_t i;
    for (i = 0; i < n * n; i++) F[i] = VMM_R(0.0);
    for (i = 0; i < n; i++) F[i * n + i] = VMM_R(1.0);
    F[1] = F[n + 2] = h;
    F[2] = VMM_R(0.5) * h * h;
}

/* Pp = F P F^T + Q(h, q) (+ qb h on the bias), n x n */
static inline void predict_cov(vmm_real *Pp, const vmm_real *P, vmm_real h, vmm_real q, vmm_real qb, size_t n)
{
    const vmm_real h2 = h * h, h3 = h2 * h;
    const vmm_real Q[9] = {q * h3 * h2 / VMM_R(20.0), q * h2 * h2 / VMM_R(8.0), q * h3 / VMM_R(6.0),
                           q * h2 * h2 / VMM_R(8.0),  q * h3 / VMM_R(3.0),      q * h2 / VMM_R(2.0),
                           q * h3 / VMM_R(6.0),       q * h2 / VMM_R(2.0),      q * h};
    vmm_real F[16], FP[16];
    size_t i, j, k;
    trans(F, h, n);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            vmm_real acc = VMM_R(0.0);
            for (k = 0; k < n; k++) acc += F[i * n + k] * P[k * n + j];
            FP[i * n + j] = acc;
        }
    for (i = 0; i < n; i++)
        for (j = i; j < n; j++) {
            vmm_real acc = i < 3 && j < 3 ? Q[i * 3 + j] : i == 3 && j == 3 ? qb * h : VMM_R(0.0);
            for (k = 0; k < n; k++) acc += FP[i * n + k] * F[j * n + k];
            Pp[i * n + j] = acc;
            Pp[j * n + i] = acc;
        }
}

/* C = P F^T Pp^-1, i.e. Pp C^T = F P (Pp and P symmetric) column by column, n x n. */
static inline vmm_status rts_gain(vmm_real *C, const vmm_real *P, const vmm_real *Pp, vmm_real h, size_t n)
{
    vmm_real L[16], b[4], x[4];
    size_t i, j;
    vmm_status st = vmm_chol(L, Pp, n);
    if (st != VMM_OK) return st;
    for (j = 0; j < n; j++) { /* column j of F P = row j of C^T's right-hand side */
        b[0] = P[0 * n + j] + h * P[1 * n + j] + VMM_R(0.5) * h * h * P[2 * n + j];
        b[1] = P[1 * n + j] + h * P[2 * n + j];
        b[2] = P[2 * n + j];
        if (n > 3) b[3] = P[3 * n + j];
        st = vmm_chol_solve(x, L, b, n);
        if (st != VMM_OK) return st;
        for (i = 0; i < n; i++) C[j * n + i] = x[i]; /* C^T column j = C row j */
    }
    for (i = 0; i < n * n; i++)
        if (!VMM_ISFINITE(C[i])) return VMM_ENONFINITE;
    return VMM_OK;
}

/* An axis's prediction over h (state s, covariance P) and the RTS gain C from the previous
   state sp, Pc; called with a constant n, so that each size gets its own unrolled copy. */
static inline vmm_status axis_predict(vmm_real *s, vmm_real *P, vmm_real *C, const vmm_real *sp,
                                      const vmm_real *Pc, vmm_real h, vmm_real q, vmm_real qb, size_t n)
{
    predict_mean(s, sp, h, n);
    predict_cov(P, Pc, h, q, qb, n);
    return rts_gain(C, Pc, P, h, n);
}

/* One scalar update of an axis (n states) with the row H = e_i (+ e_3 when hb: the gyro's bias),
   innovation nu, noise variance R: 1 when gated (nothing changed), else s, P updated; VMM_ENOTPD
   for a diagonal that is no longer positive. */
static vmm_status scalar_update(int *gated, vmm_real *s, vmm_real *P, size_t n, size_t i, int hb, vmm_real nu,
                                vmm_real R, vmm_real gate)
{
    vmm_real pr[4], S;
    size_t r, cc;
    for (r = 0; r < n; r++) pr[r] = hb ? P[r * n + i] + P[r * n + 3] : P[r * n + i];
    S = (hb ? pr[i] + pr[3] : pr[i]) + R;
    *gated = gate > VMM_R(0.0) && nu * nu > gate * gate * S;
    if (*gated) return VMM_OK;
    for (r = 0; r < n; r++) s[r] += pr[r] / S * nu;
    for (r = 0; r < n; r++)
        for (cc = r; cc < n; cc++) {
            const vmm_real v = P[r * n + cc] - VMM_R(0.5) * (pr[r] / S * pr[cc] + pr[cc] / S * pr[r]);
            P[r * n + cc] = v;
            P[cc * n + r] = v;
        }
    for (r = 0; r < n; r++)
        if (!(P[r * n + r] > VMM_R(0.0))) return VMM_ENOTPD;
    return VMM_OK;
}

static void start(vmm_kinfilt *kf, vmm_real t, const vmm_real *z, const vmm_controls *c)
{
    static const vmm_real v0[3] = {VMM_R(2.0), VMM_R(2.0), VMM_R(0.5)};
    static const vmm_real a0[3] = {VMM_R(0.5), VMM_R(0.5), VMM_R(0.1)};
    vmm_kinfilt_entry *e = &kf->ring[0];
    /* the gyro's bias outlives a restart (a gap does not change it) */
    const vmm_real b = kf->bias_set ? kf->ring[kf->head].s[S_OFF(2) + 3] : VMM_R(0.0);
    const vmm_real pb = kf->bias_set ? kf->P[C_OFF(2) + 15] : kf->opts.sigma_bias * kf->opts.sigma_bias;
    size_t ax, i;
    kf->head = 0;
    kf->n = 1;
    e->t = t;
    e->c = *c;
    for (ax = 0; ax < 3; ax++) {
        const vmm_real sg = ax == 2 ? kf->opts.sigma_psi : kf->opts.sigma_pos;
        const size_t n = AX_N(kf, ax);
        vmm_real *s = e->s + S_OFF(ax), *P = kf->P + C_OFF(ax);
        s[0] = z[ax];
        s[1] = s[2] = VMM_R(0.0);
        for (i = 0; i < n * n; i++) P[i] = VMM_R(0.0);
        P[0] = sg * sg;
        P[n + 1] = v0[ax] * v0[ax];
        P[2 * n + 2] = a0[ax] * a0[ax];
        if (n > 3) {
            s[3] = b;
            P[15] = pb;
        }
    }
    kf->bias_set = kf->n_psi > 3;
}

vmm_status vmm_kinfilt_step(vmm_kinfilt *kf, vmm_real t, const vmm_real *z, const vmm_controls *c)
{
    const size_t cap = kf ? kf->opts.lag + 1 : 1;
    vmm_real Pn[VMM_KINFILT_NC], Cn[VMM_KINFILT_NC], sn[VMM_KINFILT_NS];
    unsigned long gated = 0, missing = 0, rate = 0;
    vmm_kinfilt_entry *prev;
    vmm_real h;
    size_t ax, i;
    int g;
    vmm_status st;
    if (!kf || !z || !c) return VMM_EINVAL;
    if (kf->n == 0 || !VMM_ISFINITE(t) || !(t > kf->ring[kf->head].t) ||
        t - kf->ring[kf->head].t > kf->opts.gap_max) {
        if (kf->n > 0) kf->n_restart++;
        kf->n = 0;
        kf->ready = 0;
        if (VMM_ISFINITE(t) && VMM_ISFINITE(z[0]) && VMM_ISFINITE(z[1]) && VMM_ISFINITE(z[2])) {
            start(kf, t, z, c);
            kf->n_meas++;
            kf->ready = kf->n >= cap;
        }
        return VMM_OK;
    }
    prev = &kf->ring[kf->head];
    h = t - prev->t;
    for (ax = 0; ax < 3; ax++) {
        const vmm_real q = ax == 2 ? kf->opts.q_psi : kf->opts.q_pos;
        const vmm_real sg = ax == 2 ? kf->opts.sigma_psi : kf->opts.sigma_pos;
        const size_t n = AX_N(kf, ax);
        vmm_real *s = sn + S_OFF(ax), *P = Pn + C_OFF(ax), nu;
        if (n == 3)
            st = axis_predict(s, P, Cn + C_OFF(ax), prev->s + S_OFF(ax), kf->P + C_OFF(ax), h, q,
                              kf->opts.q_bias, 3);
        else
            st = axis_predict(s, P, Cn + C_OFF(ax), prev->s + S_OFF(ax), kf->P + C_OFF(ax), h, q,
                              kf->opts.q_bias, 4);
        if (st != VMM_OK) return st;
        if (!VMM_ISFINITE(z[ax])) {
            missing++;
            continue;
        }
        nu = z[ax] - s[0];
        if (ax == 2) {
            st = vmm_ekf_wrap_angle(&nu, nu);
            if (st != VMM_OK) return st;
        }
        st = scalar_update(&g, s, P, n, 0, 0, nu, sg * sg, kf->opts.gate);
        if (st != VMM_OK) return st;
        gated += (unsigned long)g;
    }
    /* the yaw rate (a gyro), when measured: a second scalar update of the heading axis, of its
       rate plus the bias (row e_1 + e_3; e_1 without the bias state), on the heading's update
       (independent noises: sequential = joint) */
    if (VMM_ISFINITE(z[VMM_KINFILT_Z_R])) {
        vmm_real *s = sn + S_OFF(2);
        const int hb = kf->n_psi > 3;
        const vmm_real sr = kf->opts.sigma_r;
        st = scalar_update(&g, s, Pn + C_OFF(2), kf->n_psi, 1, hb,
                           z[VMM_KINFILT_Z_R] - (hb ? s[1] + s[3] : s[1]), sr * sr, kf->opts.gate);
        if (st != VMM_OK) return st;
        gated += (unsigned long)g;
        rate = (unsigned long)!g;
    }
    for (i = 0; i < S_OFF(2) + kf->n_psi; i++)
        if (!VMM_ISFINITE(sn[i])) return VMM_ENONFINITE;
    /* commit */
    for (i = 0; i < VMM_KINFILT_NC; i++) {
        prev->C[i] = Cn[i];
        kf->P[i] = Pn[i];
    }
    kf->head = (kf->head + 1) % cap;
    {
        vmm_kinfilt_entry *e = &kf->ring[kf->head];
        e->t = t;
        e->c = *c;
        for (i = 0; i < VMM_KINFILT_NS; i++) e->s[i] = sn[i];
    }
    if (kf->n < cap) kf->n++;
    kf->ready = kf->n >= cap;
    kf->n_meas++;
    kf->n_gated += gated;
    kf->n_missing += missing;
    kf->n_rate += rate;
    return VMM_OK;
}

/* One RTS backward step of an axis (n states): sa = es + C (sa - F(h) es). Called with a
   constant n, so that each size gets its own unrolled copy. */
static inline void rts_back(vmm_real *sa, const vmm_real *es, const vmm_real *C, vmm_real h, size_t n)
{
    vmm_real pr[4], d[4];
    size_t i, j;
    predict_mean(pr, es, h, n);
    for (i = 0; i < n; i++) d[i] = sa[i] - pr[i];
    for (i = 0; i < n; i++) {
        vmm_real acc = es[i];
        for (j = 0; j < n; j++) acc += C[i * n + j] * d[j];
        sa[i] = acc;
    }
}

vmm_status vmm_kinfilt_smoothed(vmm_real *t, vmm_real *x, vmm_real *a, vmm_controls *c, const vmm_kinfilt *kf)
{
    const size_t cap = kf ? kf->opts.lag + 1 : 1;
    vmm_real s[VMM_KINFILT_NS], cp, sp;
    size_t ax, i, idx, m;
    if (!t || !x || !kf || !kf->ready) return VMM_EINVAL;
    idx = kf->head;
    for (i = 0; i < VMM_KINFILT_NS; i++) s[i] = kf->ring[idx].s[i];
    for (m = 0; m < kf->opts.lag; m++) {
        const vmm_kinfilt_entry *nx = &kf->ring[idx];
        const vmm_kinfilt_entry *e;
        vmm_real h;
        idx = (idx + cap - 1) % cap;
        e = &kf->ring[idx];
        h = nx->t - e->t;
        for (ax = 0; ax < 3; ax++) {
            if (AX_N(kf, ax) == 3) rts_back(s + S_OFF(ax), e->s + S_OFF(ax), e->C + C_OFF(ax), h, 3);
            else rts_back(s + S_OFF(ax), e->s + S_OFF(ax), e->C + C_OFF(ax), h, 4);
        }
    }
    *t = kf->ring[idx].t;
    cp = VMM_COS(s[S_OFF(2)]);
    sp = VMM_SIN(s[S_OFF(2)]);
    x[VMM_X0] = s[S_OFF(0)];
    x[VMM_Y0] = s[S_OFF(1)];
    x[VMM_PSI] = s[S_OFF(2)];
    x[VMM_U] = s[S_OFF(0) + 1] * cp + s[S_OFF(1) + 1] * sp;
    x[VMM_V] = -s[S_OFF(0) + 1] * sp + s[S_OFF(1) + 1] * cp;
    x[VMM_R] = s[S_OFF(2) + 1];
    if (a) {
        a[0] = s[S_OFF(0) + 2] * cp + s[S_OFF(1) + 2] * sp + x[VMM_R] * x[VMM_V];
        a[1] = -s[S_OFF(0) + 2] * sp + s[S_OFF(1) + 2] * cp - x[VMM_R] * x[VMM_U];
        a[2] = s[S_OFF(2) + 2];
    }
    if (c) *c = kf->ring[idx].c;
    return VMM_OK;
}

vmm_status vmm_kinfilt_gyro_bias(vmm_real *b, vmm_real *sd, const vmm_kinfilt *kf)
{
    if (!b || !kf || !kf->bias_set) return VMM_EINVAL;
    *b = kf->ring[kf->head].s[S_OFF(2) + 3];
    if (sd) *sd = VMM_SQRT(kf->P[C_OFF(2) + 15]);
    return VMM_OK;
}

vmm_status vmm_kinfilt_adapt_push(vmm_adapt *ad, vmm_kinfilt *kf, vmm_real t, const vmm_real *z,
                                  const vmm_controls *c)
{
    vmm_real ts, x[VMM_NX];
    vmm_controls cs;
    vmm_status st;
    if (!ad || !kf || !z || !c) return VMM_EINVAL;
    ad->blk.formed = 0;
    st = vmm_kinfilt_step(kf, t, z, c);
    if (st != VMM_OK || !kf->ready) return st;
    st = vmm_kinfilt_smoothed(&ts, x, NULL, &cs, kf);
    if (st != VMM_OK) return st;
    return vmm_adapt_push(ad, ts, x, &cs);
}
