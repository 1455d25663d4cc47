/* The output error's relative weights (vmm/host/oem.h psi_weight, run_weight, r_weight;
 * vmm/host/identify.h oem_psi_weight, oem_captive_weight, oem_run_weight, oem_r_weight): the
 * heading weight, the equal run weights and the yaw-rate residual against the objective's value
 * computed by hand, the yaw-rate residual's gradient (vmm_oem_sens_nz) against central
 * differences of the refinement's objective, the hybrid output error's captive weight against
 * the captive part of J recomputed from vmm_captive_predict, and the bad values of all four
 * (library and command line). */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/captive.h"
#include "vmm/host/hsva.h"
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"
#include "vmm/host/oem.h"
#include "vmm/host/num.h"
#include "vmm/host/oem_sens.h"
#include "vmm/host/sim.h"

#define DEG VMM_DEG_D

#include "wpcc_truth.h"

#include "oem_fixtures.h"

/* A copy of run tr with a constant a [rad] added to every measured heading. */
static void psi_offset(vmm_run *out, const vmm_run *tr, double a)
{
    size_t i;
    int jp = vmm_run_col(tr, "psi");
    vmm_run_init(out);
    for (i = 0; i < tr->ncol; i++) assert_true(vmm_run_add_col(out, tr->names[i]) == (int)i);
    for (i = 0; i < tr->n; i++) {
        assert_true(vmm_run_append(out, &tr->data[i * tr->ncol]) == 0);
        VMM_RUN_AT(out, i, jp) += a;
    }
}

/* J at the start (the truth, the span's own initial state) of the span over tr with its measured
 * heading offset by a [rad] at every sample, at heading weight w, every sample a residual. */
static double start_cost(const vmm_run *tr, double a, double w)
{
    vmm_run off;
    vmm_oem_span sp;
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_err err = VMM_ERR_INIT;
    double J;
    psi_offset(&off, tr, a);
    oem_span_of(&sp, tr, "zigzag 20/20, heading offset");
    sp.run = &off; /* the initial state stays the true one */
    vmm_oem_opts_default(&o);
    o.max_iter = 1;
    o.max_step = 0; /* every sample */
    o.psi_weight = w;
    vmm_oem_result_init(&res);
    if (vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err)) fail_msg("%s", err.msg);
    assert_int_equal(res.nobs, 3 * off.n);
    assert_true(res.cost <= res.cost_start);
    J = res.cost_start;
    vmm_oem_result_free(&res);
    vmm_run_free(&off);
    return J;
}

/* The heading weight on the objective, by hand. A noise-free 20/20 zigzag of the truth (CVODE,
 * 100 Hz) simulated from the truth and its true initial state: the simulation differs from the
 * measurement by the integrators' difference e_k (RK4 against CVODE, the rudder linear between
 * samples; ~1e-5 m, ~1e-7 rad), the same for every offset a of the measured heading. With the
 * heading weight w, J(a) = J_pos + w sum_k (a + e_psi,k)^2 / sigma_psi^2, so the second
 * difference J(a) + J(-a) - 2 J(0) = 2 w n a^2 / sigma_psi^2 exactly (n the samples; a = 0.01
 * rad): checked to 1e-9 relative for w = 1, 4 and 0.25, and J(a) itself within 1e-4 of
 * w n (a / sigma_psi)^2. The position part J_pos does not depend on w: J(0) at w = 4 minus J(0)
 * at w = 1 is 3 times the heading part of J(0) at w = 1, and at w = 0.25 -0.75 times it. */
static void test_psi_weight_objective(void **state)
{
    static const double wts[3] = {1, 4, 0.25};
    const double a = 0.01, spsi = 0.5 / 3 * VMM_PI_D / 180; /* vmm_oem_opts_default's sigma_psi */
    vmm_run tr;
    vmm_oem_opts o;
    double J0[3];
    size_t k;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    vmm_oem_opts_default(&o);
    assert_true(o.psi_weight == 1);
    assert_true(o.sigma_psi == spsi);
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    for (k = 0; k < 3; k++) {
        const double w = wts[k], Jp = start_cost(&tr, a, w), Jm = start_cost(&tr, -a, w);
        const double hand = w * (double)tr.n * (a / spsi) * (a / spsi);
        J0[k] = start_cost(&tr, 0, w);
        print_message(
            "heading weight %g: J(a) %.9e J(-a) %.9e J(0) %.6e; J(a) + J(-a) - 2 J(0) %.12e, by hand "
            "2 w n (a / sigma_psi)^2 %.12e (n %zu)\n",
            w, Jp, Jm, J0[k], Jp + Jm - 2 * J0[k], 2 * hand, tr.n);
        assert_close(Jp + Jm - 2 * J0[k], 2 * hand, 1e-9, 0);
        assert_close(Jp, hand, 1e-4, 0);
        assert_true(J0[k] < 1e-3 * hand);
    }
    /* J(0) = J_pos + w E_psi: E_psi from w = 1 and 4, then w = 0.25 predicted */
    {
        const double Epsi = (J0[1] - J0[0]) / 3, Jpos = J0[0] - Epsi;
        print_message("J(0): position part %.6e, heading part %.6e; at w = 0.25 %.9e, predicted %.9e\n", Jpos,
                      Epsi, J0[2], Jpos + 0.25 * Epsi);
        assert_true(Epsi > 0 && Jpos > 0);
        assert_close(J0[2], Jpos + 0.25 * Epsi, 1e-9, 0);
    }
    vmm_run_free(&tr);
}

/* The span of run (not copied) over its rows i0 .. i1, from the TRUE state of tr at row i0 (tr:
 * the run before its heading offset). */
static void rows_span(vmm_oem_span *s, const vmm_run *run, const vmm_run *tr, size_t i0, size_t i1,
                      const char *name)
{
    static const char *const st[6] = {"x0", "y0", "psi", "u", "v", "r"};
    int jt = vmm_run_col(run, "time"), j;
    memset(s, 0, sizeof *s);
    s->run = run;
    s->name = name;
    s->t0 = VMM_RUN_AT(run, i0, jt);
    s->t1 = VMM_RUN_AT(run, i1, jt);
    for (j = 0; j < 6; j++) s->x_init[j] = VMM_RUN_AT(tr, i0, vmm_run_col(tr, st[j]));
}

/* J at the start (the truth) over the spans, every sample a residual, with run weight rw; the
 * measured values into *nobs. */
static double spans_cost(const vmm_oem_span *sp, size_t n, int rw, size_t *nobs, vmm_model *refined)
{
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_err err = VMM_ERR_INIT;
    double J;
    vmm_oem_opts_default(&o);
    o.max_iter = 1;
    o.max_step = 0;
    o.run_weight = rw;
    vmm_oem_result_init(&res);
    if (vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, sp, n, &o, &err)) fail_msg("%s", err.msg);
    J = res.cost_start;
    if (nobs) *nobs = res.nobs;
    if (refined) *refined = res.model;
    vmm_oem_result_free(&res);
    return J;
}

/* Equal run weights on the objective, by hand. Run A: a noise-free 20/20 zigzag of the truth
 * (100 Hz) with its measured heading offset by a1 = 0.01 rad; run B: the same zigzag offset by
 * a2 = 0.03 rad, of which only the first 45 % of the rows are fitted, as two spans (two
 * segments of one run: one run for the weights). The integrators' difference is ~1e-5 m and
 * ~1e-7 rad, so each span's J is its heading offset's n (a / sigma_psi)^2 within 1e-4.
 * - samples weighting (the default): J = J_A + J_B1 + J_B2, the spans' J alone;
 * - equal: J = N / (2 N_A) J_A + N / (2 N_B) (J_B1 + J_B2) with N_A, N_B the runs' measured
 *   values (3 per sample) and N their sum: to 1e-12 from the spans' J alone (a span alone: one
 *   run, weight 1), and within 1e-4 of (N / 6) ((a1 / sigma_psi)^2 + (a2 / sigma_psi)^2) by hand;
 *   it differs from the samples one (B, the shorter run, weighs more);
 * - one run alone: equal weights are 1, the refinement the samples one bit for bit. */
static void test_run_weight_objective(void **state)
{
    const double a1 = 0.01, a2 = 0.03, spsi = 0.5 / 3 * VMM_PI_D / 180;
    vmm_run tr, A, B;
    vmm_oem_span sp[3];
    vmm_oem_opts o;
    vmm_model m_s, m_e;
    size_t nA, nB1, nB2, m, e, nall, nall2;
    double JA, JB1, JB2, Js, Je, NA, NB, N, ref, hand;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    vmm_oem_opts_default(&o);
    assert_int_equal(o.run_weight, VMM_OEM_RUN_WEIGHT_SAMPLES);
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    psi_offset(&A, &tr, a1);
    psi_offset(&B, &tr, a2);
    e = 45 * tr.n / 100;
    m = e / 2;
    rows_span(&sp[0], &A, &tr, 0, A.n - 1, "A");
    rows_span(&sp[1], &B, &tr, 0, m, "B [0]");
    rows_span(&sp[2], &B, &tr, m + 1, e, "B [1]");
    JA = spans_cost(&sp[0], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, &nA, NULL);
    JB1 = spans_cost(&sp[1], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, &nB1, NULL);
    JB2 = spans_cost(&sp[2], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, &nB2, NULL);
    assert_int_equal(nA, 3 * A.n);
    assert_int_equal(nB1 + nB2, 3 * (e + 1));
    Js = spans_cost(sp, 3, VMM_OEM_RUN_WEIGHT_SAMPLES, &nall, NULL);
    Je = spans_cost(sp, 3, VMM_OEM_RUN_WEIGHT_EQUAL, &nall2, NULL);
    NA = (double)nA;
    NB = (double)(nB1 + nB2);
    N = NA + NB;
    ref = N / (2 * NA) * JA + N / (2 * NB) * (JB1 + JB2);
    hand = N / 6 * ((a1 / spsi) * (a1 / spsi) + (a2 / spsi) * (a2 / spsi));
    print_message("spans' J: A %.9e (%zu values), B %.9e + %.9e (%zu + %zu); samples %.9e, equal %.12e, "
                  "from the spans %.12e, by hand %.9e\n",
                  JA, nA, JB1, JB2, nB1, nB2, Js, Je, ref, hand);
    assert_int_equal(nall, nA + nB1 + nB2);
    assert_int_equal(nall2, nall);
    assert_close(Js, JA + JB1 + JB2, 1e-12, 0);
    assert_close(Je, ref, 1e-12, 0);
    assert_close(Je, hand, 1e-4, 0);
    assert_true(Je > 1.2 * Js);
    /* one run: the same refinement */
    (void)spans_cost(&sp[0], 1, VMM_OEM_RUN_WEIGHT_SAMPLES, NULL, &m_s);
    (void)spans_cost(&sp[0], 1, VMM_OEM_RUN_WEIGHT_EQUAL, NULL, &m_e);
    {
        int d;
        for (d = 0; d < 3; d++)
            assert_memory_equal(vmm_model_coef_c(&m_s, (vmm_dof)d), vmm_model_coef_c(&m_e, (vmm_dof)d),
                                vmm_model_nterms(&m_s, (vmm_dof)d) * sizeof(vmm_real));
    }
    vmm_run_free(&A);
    vmm_run_free(&B);
    vmm_run_free(&tr);
}

/* The yaw rate of run tr at its rows plus b [rad/s] (r[tr->n]) and the times (t[tr->n]). */
static void rate_of(double *t, double *r, const vmm_run *tr, double b)
{
    const int jt = vmm_run_col(tr, "time"), jr = vmm_run_col(tr, "r");
    size_t i;
    for (i = 0; i < tr->n; i++) {
        t[i] = VMM_RUN_AT(tr, i, jt);
        r[i] = VMM_RUN_AT(tr, i, jr) + b;
    }
}

/* J at the start (the truth, the span's true initial state) over the rows i0 .. i1 of tr, every
 * sample a residual, with the yaw-rate weight F (sigma_r) and the measured yaw rate r[tr->n] at
 * t (r NULL: the span has none); the measured values into *nobs. */
static double rate_cost(const vmm_run *tr, size_t i0, size_t i1, const double *t, const double *r, double F,
                        double sigma_r, const vmm_model *start, const double *x_init, size_t *nobs)
{
    vmm_oem_span sp;
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_err err = VMM_ERR_INIT;
    double J;
    rows_span(&sp, tr, tr, i0, i1, "zigzag 20/20, yaw rate");
    if (x_init) memcpy(sp.x_init, x_init, sizeof sp.x_init);
    sp.r_t = t;
    sp.r_meas = r;
    sp.r_n = r ? tr->n : 0;
    vmm_oem_opts_default(&o);
    o.max_iter = 1;
    o.max_step = 0;
    o.r_weight = F;
    o.sigma_r = sigma_r;
    vmm_oem_result_init(&res);
    if (vmm_oem_refine(&res, &ship, start, VMM_THRUST_GIVEN, &sp, 1, &o, &err)) fail_msg("%s", err.msg);
    J = res.cost_start;
    if (nobs) *nobs = res.nobs;
    vmm_oem_result_free(&res);
    return J;
}

/* The yaw-rate residual on the objective, by hand. The noise-free 20/20 zigzag of the truth
 * (CVODE, 100 Hz) from its true initial state, its measured yaw rate the truth's r plus b at
 * every sample: J(b) = J_3 + F sum_k (b + e_r,k)^2 / sigma_r^2 with e_r the integrators'
 * difference (the same for every b), so J(b) + J(-b) - 2 J(0) = 2 F n (b / sigma_r)^2 exactly
 * (b = 1e-3 rad/s, sigma_r = 2e-3 rad/s): to 1e-9 relative for F = 1, 4 and 0.3, and J(b) within
 * 1e-4 of J_3 + F n (b / sigma_r)^2, J_3 the objective without the yaw rate. Four measured
 * values per sample. At F = 0, or with F > 0 and a span without a measured yaw rate, J is J_3
 * bit for bit, three values per sample. */
static void test_r_weight_objective(void **state)
{
    static const double wts[3] = {1, 4, 0.3};
    const double b = 1e-3, sr = 2e-3;
    vmm_run tr;
    double *t, *r, *rp, *rm, J3, J3b, J3c;
    size_t k, n, nobs;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    n = tr.n;
    t = malloc(n * sizeof *t);
    r = malloc(n * sizeof *r);
    rp = malloc(n * sizeof *rp);
    rm = malloc(n * sizeof *rm);
    assert_non_null(t);
    assert_non_null(r);
    assert_non_null(rp);
    assert_non_null(rm);
    rate_of(t, r, &tr, 0);
    rate_of(t, rp, &tr, b);
    rate_of(t, rm, &tr, -b);
    J3 = rate_cost(&tr, 0, n - 1, t, NULL, 0, sr, &truth, NULL, &nobs);
    assert_int_equal(nobs, 3 * n);
    J3b = rate_cost(&tr, 0, n - 1, t, rp, 0, sr, &truth, NULL, &nobs);
    assert_int_equal(nobs, 3 * n);
    J3c = rate_cost(&tr, 0, n - 1, t, NULL, 4, sr, &truth, NULL, &nobs);
    assert_int_equal(nobs, 3 * n);
    assert_true(J3b == J3);
    assert_true(J3c == J3);
    for (k = 0; k < 3; k++) {
        const double F = wts[k], hand = F * (double)n * (b / sr) * (b / sr);
        const double Jp = rate_cost(&tr, 0, n - 1, t, rp, F, sr, &truth, NULL, &nobs),
                     Jm = rate_cost(&tr, 0, n - 1, t, rm, F, sr, &truth, NULL, NULL),
                     J0 = rate_cost(&tr, 0, n - 1, t, r, F, sr, &truth, NULL, NULL);
        print_message("yaw-rate weight %g: J(b) %.9e J(-b) %.9e J(0) %.9e (J_3 %.6e); J(b) + J(-b) - 2 J(0) "
                      "%.12e, by hand 2 F n (b / sigma_r)^2 %.12e (n %zu)\n",
                      F, Jp, Jm, J0, J3, Jp + Jm - 2 * J0, 2 * hand, n);
        assert_int_equal(nobs, 4 * n);
        assert_close(Jp + Jm - 2 * J0, 2 * hand, 1e-9, 0);
        assert_close(Jp, J3 + hand, 1e-4, 0);
        assert_true(J0 > J3 && J0 - J3 < 1e-3 * hand);
    }
    vmm_run_free(&tr);
    free(t);
    free(r);
    free(rp);
    free(rm);
}

/* The weighted residuals res[4n] (x0, y0, psi, r) of the RK4 simulation of the truth from x_init
 * at the samples t[n], controls c[n]: the refinement's definition written out again. */
static void rate_residuals(double *res, const double *t, const double *z, const vmm_controls *c, size_t n,
                           const double *x_init, const double *w)
{
    vmm_system sys;
    double x[6];
    size_t i;
    int j;
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    memcpy(x, x_init, sizeof x);
    for (i = 0; i < n; i++) {
        for (j = 0; j < 4; j++) {
            const int s = j < 3 ? j : VMM_R;
            const double e = j == 2 ? vmm_wrap_pi(z[4 * i + 2] - x[2]) : z[4 * i + j] - x[s];
            res[4 * i + j] = e / w[j];
        }
        if (i + 1 < n) oem_log_rk4_step(x, &sys, t, c, i);
    }
}

/* Parameter j of the central differences: j < nc coefficient (d[j], k[j]) of the truth scaled by
 * 1 +- rel (ties applied), else the initial state x0[j - nc] +- rel 10 (x0, y0 [m]), rel 0.1
 * (psi), rel max(|x|, 1e-3) (u, v, r); the half step taken. */
static double rate_pair(vmm_model *mp, vmm_model *mm, double *xp, double *xm, const double *x0, const int *d,
                        const size_t *k, size_t nc, size_t j, double rel)
{
    double h;
    *mp = truth;
    *mm = truth;
    memcpy(xp, x0, 6 * sizeof *xp);
    memcpy(xm, x0, 6 * sizeof *xm);
    if (j < nc) {
        vmm_real *cp = vmm_model_coef(mp, (vmm_dof)d[j]), *cm = vmm_model_coef(mm, (vmm_dof)d[j]);
        const double v = (double)cp[k[j]];
        cp[k[j]] = (vmm_real)(v + rel * fabs(v));
        cm[k[j]] = (vmm_real)(v - rel * fabs(v));
        h = 0.5 * ((double)cp[k[j]] - (double)cm[k[j]]);
        vmm_model_apply_ties(mp);
        vmm_model_apply_ties(mm);
    } else {
        const size_t s = j - nc;
        h = s < 2 ? 10 * rel : s == 2 ? 0.1 * rel : rel * (fabs(x0[s]) > 1e-3 ? fabs(x0[s]) : 1e-3);
        xp[s] += h;
        xm[s] -= h;
        h = 0.5 * (xp[s] - xm[s]);
    }
    return h;
}

/* The yaw-rate residual's gradient. 3 s (301 samples at 100 Hz) of the 20/20 zigzag from t =
 * 10 s, the measured yaw rate the truth's plus 2e-3 sin(0.05 k) rad/s, at F = 4, sigma_r 2e-3
 * rad/s: the analytic gradient dJ/dp = 2 sum_i rb_i d rb_i / dp of the sensitivities with four
 * residuals per sample (vmm_oem_sens_nz: -2 g) against central differences of the refinement's
 * own J (vmm_oem_refine's cost_start, its start model or initial state perturbed by rate_pair's
 * steps at rel 1e-4 and 5e-5, Richardson-extrapolated) for all 16 coefficients and 6 initial
 * states: 1e-6 of the scale |dJ/dp_j| + 1e-3 sqrt(A_jj J) (measured 3e-8). The residuals rb written out again give the
 * refinement's J to 1e-12. The yaw rate matters: the gradient with nz = 3 differs by more than
 * 10 % in some component; and nz = 4 with the yaw rate's rows NaN gives nz = 3's A and g bit for
 * bit. A bad nz is VMM_EINVAL. */
static void test_r_weight_gradient(void **state)
{
    enum { R0 = 1000, NRS = 301 };
    const double F = 4, sr = 2e-3, spos = 0.05 / 3, spsi = 0.5 / 3 * VMM_PI_D / 180;
    const double w4[4] = {spos, spos, spsi, sr / sqrt(F)};
    vmm_run tr;
    double *tt, *rr, z4[4 * NRS], z3[3 * NRS], rb4[4 * NRS], rb3[3 * NRS], ts[NRS], x0[6], J,
        Jrb = 0, tf = 0, worst = 0, rdiff = 0;
    double *A4, *g4, *A3, *g3, *work;
    vmm_controls c[NRS];
    int d[3 * VMM_MAX_TERMS];
    size_t k[3 * VMM_MAX_TERMS], nc, nl, i, j;
    vmm_oem_coefs cf;
    vmm_oem_sens_run o;
    vmm_system sys;
    vmm_status st;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.01);
    assert_true(tr.n > R0 + NRS);
    tt = malloc(tr.n * sizeof *tt);
    rr = malloc(tr.n * sizeof *rr);
    assert_non_null(tt);
    assert_non_null(rr);
    rate_of(tt, rr, &tr, 0);
    for (i = 0; i < tr.n; i++) rr[i] += 2e-3 * sin(0.05 * (double)i);
    oem_log_rows(ts, z3, c, x0, &tr, R0, NRS, 0);
    for (i = 0; i < NRS; i++) {
        for (j = 0; j < 3; j++) z4[4 * i + j] = z3[3 * i + j];
        z4[4 * i + 3] = rr[R0 + i];
    }
    nc = oem_free_coefs(d, k);
    nl = nc + 6;
    cf.nc = nc;
    cf.d = d;
    cf.k = k;
    o.n = NRS;
    o.t = ts;
    o.z = z4;
    o.c = c;
    o.x_init = x0;
    o.w = w4;
    o.sw = NULL;
    A4 = malloc(nl * nl * sizeof *A4);
    A3 = malloc(nl * nl * sizeof *A3);
    g4 = malloc(nl * sizeof *g4);
    g3 = malloc(nl * sizeof *g3);
    work = malloc(vmm_oem_sens_work_size(nc) * sizeof *work);
    assert_non_null(A4);
    assert_non_null(A3);
    assert_non_null(g4);
    assert_non_null(g3);
    assert_non_null(work);
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    rate_residuals(rb4, ts, z4, c, NRS, x0, w4);
    for (i = 0; i < 4 * NRS; i++) Jrb += rb4[i] * rb4[i];
    J = rate_cost(&tr, R0, R0 + NRS - 1, tt, rr, F, sr, &truth, NULL, NULL);
    print_message("J: the refinement's %.12e, written out again %.12e\n", J, Jrb);
    assert_close(J, Jrb, 1e-12, 0);
    assert_int_equal(
        vmm_oem_sens_nz(A4, g4, NULL, NULL, NULL, &sys, &cf, &o, NULL, NRS, 4, rb4, work, &tf, &st), 0);
    for (j = 0; j < nl; j++) {
        double xp[6], xm[6], h, fd, fd2, an, scale;
        vmm_model mp, mm;
        h = rate_pair(&mp, &mm, xp, xm, x0, d, k, nc, j, 1e-4);
        fd = (rate_cost(&tr, R0, R0 + NRS - 1, tt, rr, F, sr, &mp, xp, NULL) -
              rate_cost(&tr, R0, R0 + NRS - 1, tt, rr, F, sr, &mm, xm, NULL)) /
             (2 * h);
        h = rate_pair(&mp, &mm, xp, xm, x0, d, k, nc, j, 0.5e-4);
        fd2 = (rate_cost(&tr, R0, R0 + NRS - 1, tt, rr, F, sr, &mp, xp, NULL) -
               rate_cost(&tr, R0, R0 + NRS - 1, tt, rr, F, sr, &mm, xm, NULL)) /
              (2 * h);
        an = -2 * g4[j];
        fd = (4 * fd2 - fd) / 3; /* Richardson: the h^2 truncation (1e-4 relative at 1e-4) out */
        scale = fabs(an) + 1e-3 * sqrt(A4[j * nl + j] * J);
        if (fabs(fd - an) / scale > worst) worst = fabs(fd - an) / scale;
        if (!(fabs(fd - an) < 1e-6 * scale))
            fail_msg("parameter %zu: dJ/dp %.9e, central difference %.9e", j, an, fd);
    }
    print_message("yaw-rate residual: worst gradient error against central differences %.2e of its scale\n",
                  worst);
    /* the same normal equations without the yaw rate: nz = 3 */
    for (i = 0; i < NRS; i++)
        for (j = 0; j < 3; j++) rb3[3 * i + j] = rb4[4 * i + j];
    o.z = z3;
    assert_int_equal(
        vmm_oem_sens_nz(A3, g3, NULL, NULL, NULL, &sys, &cf, &o, NULL, NRS, 3, rb3, work, &tf, &st), 0);
    for (j = 0; j < nl; j++) {
        const double e = fabs(g4[j] - g3[j]) / (fabs(g4[j]) + 1e-300);
        if (e > rdiff) rdiff = e;
    }
    print_message("the yaw rate's share of the gradient: largest relative change %.3f\n", rdiff);
    assert_true(rdiff > 0.1);
    /* nz = 4 with the yaw rate missing everywhere: nz = 3 bit for bit */
    for (i = 0; i < NRS; i++) {
        z4[4 * i + 3] = NAN;
        rb4[4 * i + 3] = 0;
    }
    o.z = z4;
    assert_int_equal(
        vmm_oem_sens_nz(A4, g4, NULL, NULL, NULL, &sys, &cf, &o, NULL, NRS, 4, rb4, work, &tf, &st), 0);
    assert_memory_equal(A4, A3, nl * nl * sizeof *A3);
    assert_memory_equal(g4, g3, nl * sizeof *g3);
    assert_int_equal(
        vmm_oem_sens_nz(A4, g4, NULL, NULL, NULL, &sys, &cf, &o, NULL, NRS, 5, rb4, work, &tf, &st), -1);
    assert_int_equal(st, VMM_EINVAL);
    vmm_run_free(&tr);
    free(tt);
    free(rr);
    free(A4);
    free(A3);
    free(g4);
    free(g3);
    free(work);
}

/* The hybrid output error's captive weight, separate from the regression's: a noise-free 20/20
 * zigzag of the truth and its 35 static captive tests, identified with the regression's captive
 * weight 10 and the output error's 1000 (3 iterations). The captive part of J that the
 * refinement reports equals sum over tests and dofs of 1000 / sigma2_free,d (F'_meas - F'_model)^2
 * recomputed from vmm_captive_predict with the refined model and the regression's residual
 * variances, and not the one at the regression's weight (100 times smaller). */
static void test_captive_weight(void **state)
{
    static const char *const name = "zigzag_20_20.csv";
    vmm_run tr;
    const vmm_run *rp = &tr;
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_captive *cap = malloc(sizeof *cap);
    vmm_err err = VMM_ERR_INIT;
    char *text = malloc(16384);
    double *pred, rel[3], J = 0, TX;
    size_t i;
    int d;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(res);
    assert_non_null(cap);
    assert_non_null(text);
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.1);
    TX = VMM_RUN_AT(&tr, 0, vmm_run_col(&tr, "thrust")) /
         (0.5 * (double)ship.rho * (double)ship.L * (double)ship.L *
          VMM_RUN_AT(&tr, 0, vmm_run_col(&tr, "u")) * VMM_RUN_AT(&tr, 0, vmm_run_col(&tr, "u")));
    {
        size_t len = (size_t)snprintf(text, 16384, "Run No.,beta(deg),delta(deg),Speed(m/s),X',Y',N',TX'\n");
        int b, dl;
        for (b = -12; b <= 12; b += 4)
            for (dl = -20; dl <= 20; dl += 10) {
                vmm_real F[3];
                double beta = b * DEG;
                assert_int_equal(vmm_model_forces(F, &truth, (vmm_real)cos(beta), (vmm_real)-sin(beta), 0,
                                                  (vmm_real)(dl * DEG), (vmm_real)TX),
                                 VMM_OK);
                len +=
                    (size_t)snprintf(text + len, 16384 - len, "%zu,%d,%d,%.6f,%.17g,%.17g,%.17g,%.17g\n", len,
                                     b, dl, (double)ship.speed, (double)F[0], (double)F[1], (double)F[2], TX);
            }
    }
    if (vmm_captive_parse(cap, text, strlen(text), "truth_captive.csv", &err)) fail_msg("%s", err.msg);
    vmm_identify_opts_default(&o);
    assert_true(isnan(o.oem_captive_weight));
    assert_true(o.oem_psi_weight == 1);
    o.captive = cap;
    o.captive_thrust = VMM_CAPTIVE_THRUST_MEASURED;
    o.captive_weight = 10;
    o.oem_captive_weight = 1000;
    o.output_error = 1;
    o.oem_max_iter = 3;
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, &rp, &name, 1, &o, &err)) fail_msg("%s", err.msg);
    assert_int_equal(res->ncaptive, 35);
    pred = malloc(3 * cap->n * sizeof *pred);
    assert_non_null(pred);
    if (vmm_captive_predict(pred, rel, cap, &ship, &res->model, VMM_CAPTIVE_THRUST_MEASURED, &err))
        fail_msg("%s", err.msg);
    for (i = 0; i < cap->n; i++) {
        const double meas[3] = {cap->row[i].X, cap->row[i].Y, cap->row[i].N};
        for (d = 0; d < 3; d++) {
            const double e = meas[d] - pred[3 * i + d];
            J += 1000 / res->captive_s2free[d] * e * e;
        }
    }
    print_message("captive weight 1000 (regression 10: weights %g %g %g): captive J %.9e, recomputed %.9e\n",
                  res->captive_w[0], res->captive_w[1], res->captive_w[2], res->oem.cost_captive, J);
    for (d = 0; d < 3; d++) assert_true(res->captive_w[d] == 10);
    assert_true(J > 0);
    assert_close(res->oem.cost_captive, J, 1e-9, 0);
    vmm_identify_result_free(res);
    vmm_run_free(&tr);
    free(pred);
    free(res);
    free(cap);
    free(text);
}

/* One usage error: vmm CMD --ship data/wpcc.ship OPTS RUN exits 2 with msg in its output. */
static void usage_error(char *out, const char *dir, const char *run, const char *cmd, const char *opts,
                        const char *msg)
{
    if (!strcmp(cmd, "identify"))
        assert_int_equal(vmm_test_run(out, 65536, "%s identify --ship data/wpcc.ship --out %s/p.params %s %s",
                                      vmm_test_prog(), dir, opts, run),
                         2);
    else
        assert_int_equal(
            vmm_test_run(out, 65536, "%s cv --ship data/wpcc.ship %s %s %s", vmm_test_prog(), opts, run, run),
            2);
    print_message("%s %s: %s", cmd, opts, out);
    assert_non_null(strstr(out, msg));
}

/* Bad values: a heading weight <= 0 or not finite is an error of vmm_oem_refine (the result
 * untouched); on the command line both options' bad values and missing companions exit 2, and
 * vmm identify reports a heading weight it was given (the default wide preset: e_pos 0.05 m,
 * e_psi 0.5 deg, so sigma_pos 0.01667 m and sigma_psi 0.1667 deg). */
static void test_bad_values(void **state)
{
    static const double bad[4] = {0, -1, NAN, INFINITY};
    vmm_run tr;
    vmm_oem_span sp;
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_err err = VMM_ERR_INIT;
    char *out = malloc(65536);
    const char *dir = vmm_test_tmpdir();
    char run[512];
    size_t k;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(out);
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.1);
    oem_span_of(&sp, &tr, "zigzag 20/20");
    vmm_oem_opts_default(&o);
    vmm_oem_result_init(&res);
    for (k = 0; k < 4; k++) {
        o.psi_weight = bad[k];
        assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "heading weight"));
        assert_null(res.rmse);
    }
    o.psi_weight = 1;
    for (k = 0; k < 3; k++) {
        o.r_weight = k == 0 ? -1 : k == 1 ? NAN : INFINITY;
        o.sigma_r = 1e-3;
        assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "yaw-rate weight"));
        assert_null(res.rmse);
    }
    for (k = 0; k < 2; k++) {
        o.r_weight = 1;
        o.sigma_r = k ? NAN : 0;
        assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "sigma_r"));
        assert_null(res.rmse);
    }
    o.r_weight = 0;
    for (k = 0; k < 2; k++) {
        o.run_weight = k ? 2 : -1;
        assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "run weight"));
        assert_null(res.rmse);
    }
    snprintf(run, sizeof run, "%s/z.csv", dir);
    if (vmm_run_write(&tr, run, &err)) fail_msg("%s", err.msg);
    usage_error(out, dir, run, "identify", "--output-error --oem-psi-weight 0", "--oem-psi-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-psi-weight nan",
                "--oem-psi-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-psi-weight x", "--oem-psi-weight: expected");
    usage_error(out, dir, run, "identify", "--oem-psi-weight 2", "--oem-psi-weight needs --output-error");
    usage_error(out, dir, run, "identify", "--output-error --oem-captive-weight -3",
                "--oem-captive-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-captive-weight 3",
                "--oem-captive-weight needs --output-error and --captive");
    usage_error(out, dir, run, "identify", "--output-error --oem-run-weight runs",
                "--oem-run-weight: expected samples|equal, got runs");
    usage_error(out, dir, run, "identify", "--oem-run-weight equal", "--oem-run-weight needs --output-error");
    usage_error(out, dir, run, "cv", "--output-error --oem-run-weight 1",
                "--oem-run-weight: expected samples|equal, got 1");
    usage_error(out, dir, run, "cv", "--oem-run-weight samples", "--oem-run-weight needs --output-error");
    usage_error(out, dir, run, "cv", "--output-error --oem-psi-weight -1", "--oem-psi-weight: expected");
    usage_error(out, dir, run, "cv", "--oem-psi-weight 2", "--oem-psi-weight needs --output-error");
    usage_error(out, dir, run, "identify", "--output-error --oem-r-weight -1", "--oem-r-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-r-weight nan", "--oem-r-weight: expected");
    usage_error(out, dir, run, "identify", "--output-error --oem-r-weight 2e6", "--oem-r-weight: expected");
    usage_error(out, dir, run, "identify", "--oem-r-weight 1", "--oem-r-weight needs --output-error");
    usage_error(out, dir, run, "cv", "--output-error --oem-r-weight x", "--oem-r-weight: expected");
    usage_error(out, dir, run, "cv", "--oem-r-weight 3", "--oem-r-weight needs --output-error");
    usage_error(out, dir, run, "cv", "--output-error --oem-captive-weight 0",
                "--oem-captive-weight: expected");
    usage_error(out, dir, run, "cv", "--output-error --oem-captive-weight 3",
                "--oem-captive-weight needs --output-error and --captive");
    /* the weights are reported: one # line with both, absent at the defaults */
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-iterations 1 "
                     "--oem-psi-weight 2.5 %s",
                     vmm_test_prog(), dir, run),
        0);
    assert_non_null(strstr(out,
                           "# output error: residual weights: sigma_pos 0.01667 m, sigma_psi 0.1667 deg, "
                           "heading weight 2.5 (--oem-psi-weight)\n"));
    assert_int_equal(
        vmm_test_run(
            out, 65536,
            "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-iterations 1 %s",
            vmm_test_prog(), dir, run),
        0);
    assert_null(strstr(out, "residual weights"));
    assert_null(strstr(out, "run weights"));
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-iterations 1 "
                     "--oem-run-weight equal %s",
                     vmm_test_prog(), dir, run),
        0);
    assert_non_null(strstr(out, "# output error: run weights equal (--oem-run-weight equal)"));
    /* the yaw-rate weight reported with its sigma_r = 0.02 U / L */
    assert_int_equal(
        vmm_test_run(out, 65536,
                     "%s identify --ship data/wpcc.ship --out %s/p.params --output-error --oem-iterations 1 "
                     "--oem-r-weight 3 %s",
                     vmm_test_prog(), dir, run),
        0);
    {
        char line[256];
        snprintf(line, sizeof line, ", yaw-rate weight 3 (--oem-r-weight; sigma_r %.4g deg/s = 0.02 U / L)\n",
                 0.02 * (double)ship.speed / (double)ship.L * 180 / VMM_PI_D);
        print_message("%s", out);
        assert_non_null(strstr(out, line));
    }
    vmm_run_free(&tr);
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_psi_weight_objective), cmocka_unit_test(test_run_weight_objective),
        cmocka_unit_test(test_r_weight_objective),   cmocka_unit_test(test_r_weight_gradient),
        cmocka_unit_test(test_captive_weight),       cmocka_unit_test(test_bad_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
