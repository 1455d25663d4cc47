/* The hybrid output error (captive rows in the output-error objective) and the added masses as
 * output-error parameters (vmm/host/oem.h), against the truth model that generated the data:
 * the static captive forces of the wPCC truth (data/wpcc_mavmm.params) and its zigzags,
 * integrated by CVODE (not by the refinement's RK4). Also the bad input of the new options. */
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
#include "vmm/host/rng.h"

#define DEG VMM_DEG_D

#include "wpcc_truth.h"

#include "oem_fixtures.h"

/* The static captive tests of a model as a table (text): drift -12..12 deg by 4, rudder -20..20
 * deg by 10, at the ship's speed, prime thrust TX (the X' column includes X_thrust T'), the
 * forces from vmm_model_forces at u' = cos beta, v' = -sin beta, r' = 0. */
static void captive_text(char *buf, size_t size, const vmm_model *m, double TX)
{
    size_t len;
    int b, dl;
    len = (size_t)snprintf(buf, size, "Run No.,beta(deg),delta(deg),Speed(m/s),X',Y',N',TX'\n");
    for (b = -12; b <= 12; b += 4)
        for (dl = -20; dl <= 20; dl += 10) {
            vmm_real F[3];
            double beta = b * DEG;
            assert_int_equal(vmm_model_forces(F, m, (vmm_real)cos(beta), (vmm_real)-sin(beta), 0,
                                              (vmm_real)(dl * DEG), (vmm_real)TX),
                             VMM_OK);
            len += (size_t)snprintf(buf + len, size - len, "%zu,%d,%d,%.6f,%.17g,%.17g,%.17g,%.17g\n", len, b,
                                    dl, (double)ship.speed, (double)F[0], (double)F[1], (double)F[2], TX);
        }
}

/* the approach's prime thrust of a simulated run: thrust / (1/2 rho L^2 U^2) at its first row */
static double prime_thrust(const vmm_run *r)
{
    double T = VMM_RUN_AT(r, 0, vmm_run_col(r, "thrust")), U = VMM_RUN_AT(r, 0, vmm_run_col(r, "u"));
    return T / (0.5 * (double)ship.rho * (double)ship.L * (double)ship.L * U * U);
}

static void add_noise(vmm_run *noisy, const vmm_run *tr, double sp, double spsi, unsigned long seed)
{
    vmm_rng rng;
    size_t i;
    int jx = vmm_run_col(tr, "x0"), jy = vmm_run_col(tr, "y0"), jp = vmm_run_col(tr, "psi");
    vmm_rng_seed(&rng, seed);
    vmm_run_init(noisy);
    for (i = 0; i < tr->ncol; i++) assert_true(vmm_run_add_col(noisy, tr->names[i]) == (int)i);
    for (i = 0; i < tr->n; i++) {
        assert_true(vmm_run_append(noisy, &tr->data[i * tr->ncol]) == 0);
        VMM_RUN_AT(noisy, i, jx) += sp * vmm_rng_gauss(&rng);
        VMM_RUN_AT(noisy, i, jy) += sp * vmm_rng_gauss(&rng);
        VMM_RUN_AT(noisy, i, jp) += spsi * vmm_rng_gauss(&rng);
    }
}

/* The static terms (no r in the monomial) and their worst error over the truth in units of the
 * estimate's standard error; the worst over every term into *all. */
static double static_error_se(const vmm_model *est, double *all, char *worst, size_t size)
{
    int d;
    size_t k;
    double w = 0;
    *all = 0;
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(est, (vmm_dof)d), *t = vmm_model_coef_c(&truth, (vmm_dof)d);
        const vmm_real *se = vmm_model_se_c(est, (vmm_dof)d);
        const unsigned char *fl = vmm_model_flags_c(est, (vmm_dof)d);
        const vmm_term *tm = vmm_model_terms(est, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(est, (vmm_dof)d); k++) {
            double e;
            if (fl[k] != VMM_TERM_FREE || !(se[k] > 0)) continue;
            e = fabs((double)(c[k] - t[k])) / (double)se[k];
            if (e > *all) *all = e;
            if (tm[k].e.r == 0 && e > w) {
                w = e;
                vmm_model_term_name(worst, size, est, (vmm_dof)d, k);
            }
        }
    }
    return w;
}

/* Hybrid output error on one noisy zigzag (the campaign's noise, sigma_pos 0.0167 m) and the 35
 * exact static captive tests of the truth, weight 1e12 per squared prime force: the refined
 * model reproduces the captive forces (RMS error over RMS measured < 1e-3 per dof and below 1 % of
 * the trajectory-only fit's, which is 6e-3..9e-2), every coefficient stays within 4 of its standard errors of
 * the truth, the static terms' standard errors shrink (the captive rows add information), and
 * the captive part of J equals sum_d info_d sum_i (F_meas - F_model)^2 recomputed by
 * vmm_captive_predict (an independent path: the table's rows, its thrust, the model's ties). */
static void test_hybrid_recovers_truth(void **state)
{
    vmm_run tr, noisy;
    vmm_oem_span sp;
    vmm_oem_opts o;
    vmm_oem_result plain, hyb;
    vmm_model start;
    vmm_captive *cap = malloc(sizeof *cap);
    vmm_err err = VMM_ERR_INIT;
    char *text = malloc(16384), worst[VMM_NAME_MAX] = "";
    double *pred, rel[3], rel_plain[3], all_p, all_h, ws_p, ws_h, J = 0;
    size_t i;
    int d, shrink = 0, nstatic = 0;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(cap);
    assert_non_null(text);
    load_truth();
    oem_zigzag(&tr, &truth, 20, 20, 0.1);
    add_noise(&noisy, &tr, 0.05 / 3, 0.5 / 3 * DEG, 20261217);
    captive_text(text, 16384, &truth, prime_thrust(&tr));
    if (vmm_captive_parse(cap, text, strlen(text), "truth_captive.csv", &err)) fail_msg("%s", err.msg);
    assert_int_equal(cap->n, 35);
    oem_span_of(&sp, &tr, "zigzag 20/20");
    sp.run = &noisy;
    oem_perturbed(&start);
    vmm_oem_opts_default(&o);
    vmm_oem_result_init(&plain);
    vmm_oem_result_init(&hyb);
    if (vmm_oem_refine(&plain, &ship, &start, VMM_THRUST_GIVEN, &sp, 1, &o, &err)) fail_msg("%s", err.msg);
    o.captive = cap;
    o.captive_thrust = VMM_CAPTIVE_THRUST_MEASURED;
    o.captive_info[0] = o.captive_info[1] = o.captive_info[2] = 1e12;
    if (vmm_oem_refine(&hyb, &ship, &start, VMM_THRUST_GIVEN, &sp, 1, &o, &err)) fail_msg("%s", err.msg);
    pred = malloc(3 * cap->n * sizeof *pred);
    assert_non_null(pred);
    if (vmm_captive_predict(pred, rel, cap, &ship, &plain.model, VMM_CAPTIVE_THRUST_MEASURED, &err))
        fail_msg("%s", err.msg);
    print_message("trajectory only: captive rel. error X %.2e Y %.2e N %.2e\n", rel[0], rel[1], rel[2]);
    memcpy(rel_plain, rel, sizeof rel);
    assert_true(isnan(plain.captive_rel[0]));
    assert_true(plain.cost_captive == 0);
    assert_true(rel[1] > 1e-3 && rel[2] > 1e-3);
    if (vmm_captive_predict(pred, rel, cap, &ship, &hyb.model, VMM_CAPTIVE_THRUST_MEASURED, &err))
        fail_msg("%s", err.msg);
    for (i = 0; i < cap->n; i++) {
        const double meas[3] = {cap->row[i].X, cap->row[i].Y, cap->row[i].N};
        for (d = 0; d < 3; d++)
            J += o.captive_info[d] * (meas[d] - pred[3 * i + d]) * (meas[d] - pred[3 * i + d]);
    }
    print_message(
        "hybrid: %d iterations, captive rel. error X %.2e Y %.2e N %.2e, J captive %.6e (recomputed "
        "%.6e)\n",
        hyb.iterations, rel[0], rel[1], rel[2], hyb.cost_captive, J);
    assert_true(hyb.converged);
    for (d = 0; d < 3; d++) {
        assert_true(rel[d] < 1e-3 && rel[d] < 0.01 * rel_plain[d]);
        assert_close(hyb.captive_rel[d], rel[d], 1e-12, 1e-6);
    }
    assert_close(hyb.cost_captive, J, 1e-12, 1e-6);
    ws_p = static_error_se(&plain.model, &all_p, worst, sizeof worst);
    ws_h = static_error_se(&hyb.model, &all_h, worst, sizeof worst);
    print_message(
        "worst |error|/se: trajectory only static %.2f all %.2f; hybrid static %.2f (%s) all %.2f\n", ws_p,
        all_p, ws_h, worst, all_h);
    assert_true(all_h < 4);
    for (d = 0; d < 3; d++) {
        const vmm_term *tm = vmm_model_terms(&hyb.model, (vmm_dof)d);
        const unsigned char *fl = vmm_model_flags_c(&hyb.model, (vmm_dof)d);
        size_t k;
        for (k = 0; k < vmm_model_nterms(&hyb.model, (vmm_dof)d); k++)
            if (fl[k] == VMM_TERM_FREE && tm[k].e.r == 0) {
                nstatic++;
                shrink += vmm_model_se_c(&hyb.model, (vmm_dof)d)[k] <
                          0.5 * vmm_model_se_c(&plain.model, (vmm_dof)d)[k];
            }
    }
    print_message("static terms whose se halves with the captive rows: %d of %d\n", shrink, nstatic);
    assert_true(shrink >= nstatic / 2);
    vmm_oem_result_free(&plain);
    vmm_oem_result_free(&hyb);
    vmm_run_free(&tr);
    vmm_run_free(&noisy);
    free(pred);
    free(cap);
    free(text);
}

/* The added masses as output-error parameters: noise-free zigzags 20/20 and -10/10 of the truth
 * (100 Hz), the start 5 % off in every coefficient and Nrdot 20 % off. Freed, Nrdot and every
 * coefficient return to the truth within 1e-3 relative; held at the wrong value, the fit stays
 * poor (J 1e3 times larger). Its standard error is reported, 0 for the held masses. */
static void test_masses_recovered(void **state)
{
    vmm_run tr[2];
    vmm_oem_span sp[2];
    vmm_oem_opts o;
    vmm_oem_result held, freed;
    vmm_model start;
    vmm_err err = VMM_ERR_INIT;
    int d;
    size_t k;
    double wc = 0;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    oem_zigzag(&tr[0], &truth, 20, 20, 0.01);
    oem_zigzag(&tr[1], &truth, -10, 10, 0.01);
    oem_span_of(&sp[0], &tr[0], "zigzag 20/20");
    oem_span_of(&sp[1], &tr[1], "zigzag -10/10");
    oem_perturbed(&start);
    start.Nrdot = (vmm_real)(0.8 * (double)truth.Nrdot);
    vmm_oem_opts_default(&o);
    vmm_oem_result_init(&held);
    vmm_oem_result_init(&freed);
    /* Under the sanitizers (VMM_TEST_SAN) the freed masses only: the refinement with the masses
       held is the default one, which test_oem runs under the sanitizers (test_exact_recovery on
       the same kind of zigzags); the plain suite compares the two fits. */
    if (!VMM_TEST_SAN && vmm_oem_refine(&held, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err))
        fail_msg("%s", err.msg);
    assert_int_equal(vmm_oem_parse_masses(&o.free_masses, " Nrdot", &err), 0);
    assert_int_equal(o.free_masses, 1u << 4);
    if (vmm_oem_refine(&freed, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err)) fail_msg("%s", err.msg);
    for (d = 0; d < 3; d++) {
        const vmm_real *c = vmm_model_coef_c(&freed.model, (vmm_dof)d),
                       *t = vmm_model_coef_c(&truth, (vmm_dof)d);
        for (k = 0; k < vmm_model_nterms(&truth, (vmm_dof)d); k++)
            if (t[k] != 0) wc = fmax(wc, fabs((double)c[k] / (double)t[k] - 1));
    }
    print_message(
        "masses freed: %d iterations, J %.3e (held: %.3e), Yvdot %.6f (truth %.6f, se %.2e), Nrdot %.6f "
        "(truth %.6f, se %.2e) x1000, worst coefficient rel. error %.2e\n",
        freed.iterations, freed.cost, held.cost, 1000 * (double)freed.model.Yvdot, 1000 * (double)truth.Yvdot,
        1000 * freed.mass_se[1], 1000 * (double)freed.model.Nrdot, 1000 * (double)truth.Nrdot,
        1000 * freed.mass_se[4], wc);
    assert_true(freed.converged);
    assert_close((double)freed.model.Yvdot, (double)truth.Yvdot, 0, 1e-3);
    assert_close((double)freed.model.Nrdot, (double)truth.Nrdot, 0, 1e-3);
    assert_true(wc < 2.5e-3); /* 1.6e-3 at the default step (K = 5 on these 100 Hz zigzags: RK4 and
                                 the window offset; test_oem_step bounds K = 5 at 2.5e-3) */
    if (!VMM_TEST_SAN) assert_true(held.cost > 1e3 * freed.cost);
    assert_int_equal(freed.free_masses, o.free_masses);
    if (!VMM_TEST_SAN) assert_int_equal(freed.nparam, held.nparam + 1);
    assert_true(freed.mass_se[4] > 0);
    assert_true(freed.mass_se[0] == 0 && freed.mass_se[1] == 0 && freed.mass_se[2] == 0 &&
                freed.mass_se[3] == 0);
    if (!VMM_TEST_SAN) assert_true(held.model.Nrdot == start.Nrdot && held.model.Yvdot == start.Yvdot);
    vmm_oem_result_free(&held);
    vmm_oem_result_free(&freed);
    vmm_run_free(&tr[0]);
    vmm_run_free(&tr[1]);
}

/* The output error's J at a model, every span from its x_init (no iteration: cost_start) */
static double cost_of(const vmm_model *m, vmm_oem_span *sp, size_t n, const vmm_oem_opts *o0)
{
    vmm_oem_opts o = *o0;
    vmm_oem_result r;
    vmm_err err = VMM_ERR_INIT;
    double J;
    o.max_iter = 0;
    vmm_oem_result_init(&r);
    if (vmm_oem_refine(&r, &ship, m, VMM_THRUST_GIVEN, sp, n, &o, &err)) fail_msg("%s", err.msg);
    J = r.cost_start;
    vmm_oem_result_free(&r);
    return J;
}

/* The tie Y_rdot = N_vdot (--oem-free-masses Yrdot=Nvdot): a truth whose Y_rdot' and N_vdot'
 * are equal (the wPCC truth's, both set to -0.0012), recovered from its zigzags from a start
 * with the two apart (-0.0006 and -0.0020: the tied start is their mean -0.0013), N_rdot'
 * held at the truth's; one parameter for the two (nparam one less than with the two free), both written
 * equal with one standard error (freed apart the two are not determined by these zigzags). The
 * tied parameter's gradient: at the refined minimum (on the zigzags of a truth whose two
 * differ) the central difference of J moving Y_rdot' and N_vdot' together vanishes against J's
 * second difference (the Newton step to the minimum below 1e-3 of the mass). */
static void test_mass_tie(void **state)
{
    vmm_run tr[2];
    vmm_oem_span sp[2];
    vmm_oem_opts o;
    vmm_oem_result tied, two;
    vmm_model truth_s, start, mp, mm;
    vmm_err err = VMM_ERR_INIT;
    const double tie = -1.2e-3, h = 2e-5;
    double Jp, Jm, J0, gY, gN, gT, curv;
    size_t r, j;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    truth_s = truth;
    truth_s.Yrdot = truth_s.Nvdot = (vmm_real)tie;
    oem_zigzag(&tr[0], &truth_s, 20, 20, 0.01);
    oem_zigzag(&tr[1], &truth_s, -10, 10, 0.01);
    oem_span_of(&sp[0], &tr[0], "zigzag 20/20");
    oem_span_of(&sp[1], &tr[1], "zigzag -10/10");
    oem_perturbed(&start);
    start.Yrdot = (vmm_real)-0.6e-3;
    start.Nvdot = (vmm_real)-2.0e-3;
    vmm_oem_opts_default(&o);
    vmm_oem_result_init(&tied);
    vmm_oem_result_init(&two);
    assert_int_equal(vmm_oem_parse_masses(&o.free_masses, " Yrdot=Nvdot", &err), 0);
    assert_int_equal(o.free_masses, (1u << 2) | (1u << 3) | VMM_OEM_TIE_YRDOT_NVDOT);
    if (vmm_oem_refine(&tied, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err)) fail_msg("%s", err.msg);
    print_message("tie Yrdot=Nvdot: %d iterations, J %.3e, Yrdot %.6f Nvdot %.6f (truth %.6f, se %.2e), "
                  "x1000\n",
                  tied.iterations, tied.cost, 1000 * (double)tied.model.Yrdot,
                  1000 * (double)tied.model.Nvdot, 1000 * tie, 1000 * tied.mass_se[2]);
    assert_true(tied.converged);
    assert_true(tied.model.Yrdot == tied.model.Nvdot);
    assert_close((double)tied.model.Yrdot, tie, 0, 2e-3);
    assert_int_equal(tied.free_masses, o.free_masses);
    assert_true(tied.mass_se[2] > 0 && tied.mass_se[2] == tied.mass_se[3]);
    assert_true(tied.mass_se[0] == 0 && tied.mass_se[1] == 0 && tied.mass_se[4] == 0);
    if (!VMM_TEST_SAN) {
        /* the masses held: one parameter less; the two free apart: these zigzags do not
           separate them (the Gauss-Newton matrix singular at the second) */
        o.free_masses = 0;
        if (vmm_oem_refine(&two, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err)) fail_msg("%s", err.msg);
        assert_int_equal(tied.nparam, two.nparam + 1);
        assert_true(two.cost > 1e3 * tied.cost);
        assert_int_equal(vmm_oem_parse_masses(&o.free_masses, "Yrdot,Nvdot", &err), 0);
        assert_int_equal(vmm_oem_refine(&two, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err), -1);
        assert_non_null(strstr(err.msg, "not positive definite at 'Nvdot'"));
    }
    /* the gradient at the tied minimum on the zigzags of a truth whose two differ (Y_rdot'
       -0.0006, N_vdot' -0.0020; the free coefficients absorb most of the difference) */
    vmm_run_free(&tr[0]);
    vmm_run_free(&tr[1]);
    truth_s = truth;
    truth_s.Yrdot = (vmm_real)-0.6e-3;
    truth_s.Nvdot = (vmm_real)-2.0e-3;
    oem_zigzag(&tr[0], &truth_s, 20, 20, 0.01);
    oem_zigzag(&tr[1], &truth_s, -10, 10, 0.01);
    oem_span_of(&sp[0], &tr[0], "zigzag 20/20");
    oem_span_of(&sp[1], &tr[1], "zigzag -10/10");
    assert_int_equal(vmm_oem_parse_masses(&o.free_masses, "Yrdot=Nvdot", &err), 0);
    vmm_oem_result_free(&tied);
    vmm_oem_result_init(&tied);
    if (vmm_oem_refine(&tied, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err)) fail_msg("%s", err.msg);
    assert_true(tied.converged);
    for (r = 0; r < 2; r++)
        for (j = 0; j < 6; j++) sp[r].x_init[j] = tied.x_init[6 * r + j];
    o.free_masses = 0;
    J0 = cost_of(&tied.model, sp, 2, &o);
    mp = mm = tied.model;
    mp.Yrdot = (vmm_real)((double)mp.Yrdot + h);
    mm.Yrdot = (vmm_real)((double)mm.Yrdot - h);
    gY = (cost_of(&mp, sp, 2, &o) - cost_of(&mm, sp, 2, &o)) / (2 * h);
    mp = mm = tied.model;
    mp.Nvdot = (vmm_real)((double)mp.Nvdot + h);
    mm.Nvdot = (vmm_real)((double)mm.Nvdot - h);
    gN = (cost_of(&mp, sp, 2, &o) - cost_of(&mm, sp, 2, &o)) / (2 * h);
    mp = mm = tied.model;
    mp.Yrdot = mp.Nvdot = (vmm_real)((double)tied.model.Yrdot + h);
    mm.Yrdot = mm.Nvdot = (vmm_real)((double)tied.model.Yrdot - h);
    Jp = cost_of(&mp, sp, 2, &o);
    Jm = cost_of(&mm, sp, 2, &o);
    gT = (Jp - Jm) / (2 * h);
    curv = (Jp - 2 * J0 + Jm) / (h * h); /* d2J/dp2 of the tied parameter */
    print_message("tie gradient at the minimum (Yrdot = Nvdot %.6f x1000, J %.4e): dJ/dYrdot %.4e, dJ/dNvdot "
                  "%.4e, dJ/dp (both moved) %.4e; d2J/dp2 %.4e: offsets to the minimum dJ/d. / d2J/dp2: "
                  "tied %.2e, Yrdot's %.2e\n",
                  1000 * (double)tied.model.Yrdot, J0, gY, gN, gT, curv, gT / curv, gY / curv);
    assert_true(curv > 0);
    /* the tied parameter at its minimum: the Newton step to it 3.4e-8, below 1e-3 of the mass */
    assert_true(fabs(gT / curv) < 1e-3 * fabs((double)tied.model.Yrdot));
    vmm_oem_result_free(&tied);
    vmm_oem_result_free(&two);
    vmm_run_free(&tr[0]);
    vmm_run_free(&tr[1]);
}

/* A coefficient by name (0 when the model lacks the term) */
static double coef(const vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    if (vmm_model_find_term(m, name, &d, &k) != VMM_OK) return 0;
    return (double)vmm_model_coef_c(m, d)[k];
}

/* The course-stability criterion written out from the named coefficients of the wPCC MAVMM and
 * the ship's particulars (independent of the library's monomial derivatives); and its meaning:
 * the eigenvalues of the linearised sway-yaw system M^-1 A (method.md sec. 3, u' = 1) have
 * negative real parts when it is > 0, one is positive when it is < 0. */
static double hand_criterion(const vmm_model *m, int *stable)
{
    double mp = (double)ship.m / (0.5 * (double)ship.rho * pow((double)ship.L, 3.0));
    double Iz = (double)ship.I_z / (0.5 * (double)ship.rho * pow((double)ship.L, 5.0));
    double xg = (double)ship.x_G / (double)ship.L;
    double Yv = coef(m, "Yv") + coef(m, "Yuv") + coef(m, "Yuuv");
    double Yr = coef(m, "Yr") + coef(m, "Yur") + coef(m, "Yuur");
    double Nv = coef(m, "Nv") + coef(m, "Nuv") + coef(m, "Nuuv");
    double Nr = coef(m, "Nr") + coef(m, "Nur") + coef(m, "Nuur");
    double M[4], A[4], Mi[4], B[4], det, tr, dt, disc;
    M[0] = mp - (double)m->Yvdot;
    M[1] = mp * xg - (double)m->Yrdot;
    M[2] = mp * xg - (double)m->Nvdot;
    M[3] = Iz - (double)m->Nrdot;
    A[0] = Yv;
    A[1] = Yr - mp;
    A[2] = Nv;
    A[3] = Nr - mp * xg;
    det = M[0] * M[3] - M[1] * M[2];
    Mi[0] = M[3] / det;
    Mi[1] = -M[1] / det;
    Mi[2] = -M[2] / det;
    Mi[3] = M[0] / det;
    B[0] = Mi[0] * A[0] + Mi[1] * A[2];
    B[1] = Mi[0] * A[1] + Mi[1] * A[3];
    B[2] = Mi[2] * A[0] + Mi[3] * A[2];
    B[3] = Mi[2] * A[1] + Mi[3] * A[3];
    tr = B[0] + B[3];
    dt = B[0] * B[3] - B[1] * B[2];
    disc = tr * tr / 4 - dt;
    /* the largest real part of the two eigenvalues */
    *stable = (disc >= 0 ? tr / 2 + sqrt(disc) : tr / 2) < 0;
    return A[0] * A[3] - A[2] * A[1];
}

static void test_stability_criterion(void **state)
{
    vmm_system sys;
    vmm_model m;
    double C, Ch, dv[4];
    int stable;
    (void)state;
    load_truth();
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    C = vmm_course_stability(dv, &sys);
    Ch = hand_criterion(&truth, &stable);
    print_message("wPCC truth: C' %.6e (by hand %.6e), Y_v %.5f Y_r %.5f N_v %.5f N_r %.5f\n", C, Ch, dv[0],
                  dv[1], dv[2], dv[3]);
    assert_close(C, Ch, VMM_TOL(1e-9, 1e-5), 0);
    assert_true(C > 0);
    assert_true(stable);
    assert_close(dv[0], coef(&truth, "Yv"), VMM_TOL(1e-12, 1e-6), 0);
    assert_close(dv[3], coef(&truth, "Nr") + coef(&truth, "Nur"), VMM_TOL(1e-12, 1e-6), 0);
    /* N_r weakened until the criterion is negative: the linearised system is unstable */
    m = truth;
    {
        vmm_dof d;
        size_t k;
        assert_int_equal(vmm_model_find_term(&m, "Nr", &d, &k), VMM_OK);
        vmm_model_coef(&m, d)[k] += (vmm_real)(1.5 * C / -dv[0]);
    }
    assert_int_equal(vmm_system_init(&sys, &ship, &m, VMM_THRUST_GIVEN), VMM_OK);
    C = vmm_course_stability(NULL, &sys);
    Ch = hand_criterion(&m, &stable);
    print_message("N_r weakened: C' %.6e (by hand %.6e), stable %d\n", C, Ch, stable);
    assert_close(C, Ch, VMM_TOL(1e-9, 1e-5), 0);
    assert_true(C < 0);
    assert_false(stable);
}

/* The course-stability constraint of the output error on noise-free zigzags of the wPCC truth
 * (course-stable, C' = 3.65e-5), from the start 5 % off: a constraint the truth satisfies
 * leaves the refinement bit for bit as without it and recovers the truth; one above the
 * truth's criterion holds the estimate on its boundary (C' within 1 % of the minimum, the
 * criterion recomputed by hand) at a higher trajectory misfit. */
static void test_stability_constraint(void **state)
{
    vmm_run tr[2];
    vmm_oem_span sp[2];
    vmm_oem_opts o;
    vmm_oem_result free_fit, inactive, binding;
    vmm_model start;
    vmm_system sys;
    vmm_err err = VMM_ERR_INIT;
    double Ct, Ch, wc = 0;
    int d, stable;
    size_t k;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    assert_int_equal(vmm_system_init(&sys, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
    Ct = vmm_course_stability(NULL, &sys);
    oem_zigzag(&tr[0], &truth, 20, 20, 0.02);
    oem_zigzag(&tr[1], &truth, -10, 10, 0.02);
    oem_span_of(&sp[0], &tr[0], "zigzag 20/20");
    oem_span_of(&sp[1], &tr[1], "zigzag -10/10");
    oem_perturbed(&start);
    vmm_oem_opts_default(&o);
    vmm_oem_result_init(&free_fit);
    vmm_oem_result_init(&inactive);
    vmm_oem_result_init(&binding);
    if (!VMM_TEST_SAN && vmm_oem_refine(&free_fit, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err))
        fail_msg("%s", err.msg);
    o.stability_min = 0.5 * Ct;
    if (!VMM_TEST_SAN && vmm_oem_refine(&inactive, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err))
        fail_msg("%s", err.msg);
    o.stability_min = 1.5 * Ct;
    if (vmm_oem_refine(&binding, &ship, &start, VMM_THRUST_GIVEN, sp, 2, &o, &err)) fail_msg("%s", err.msg);
    Ch = hand_criterion(&binding.model, &stable);
    print_message("constraint C' >= %.4e (truth %.4e): refined C' %.6e (by hand %.6e), J %.4e, stability "
                  "part %.3e; free fit J %.4e, C' %.6e\n",
                  o.stability_min, Ct, binding.stability, Ch, binding.cost, binding.cost_stability,
                  free_fit.cost, free_fit.stability);
    assert_close(binding.stability, Ch, 1e-9, 0);
    assert_close(binding.stability, o.stability_min, 0.01, 0);
    assert_true(stable);
    assert_true(binding.cost_stability > 0);
    assert_close(binding.stability_start, Ct, 0.2, 0);
    if (!VMM_TEST_SAN) {
        assert_true(binding.cost > 10 * free_fit.cost);
        assert_true(free_fit.converged && inactive.converged);
        assert_int_equal(inactive.iterations, free_fit.iterations);
        assert_true(inactive.cost == free_fit.cost);
        assert_true(inactive.cost_stability == 0);
        assert_memory_equal(&inactive.model, &free_fit.model, sizeof inactive.model);
        assert_close(free_fit.stability, Ct, 1e-3, 0);
        for (d = 0; d < 3; d++) {
            const vmm_real *c = vmm_model_coef_c(&inactive.model, (vmm_dof)d),
                           *t = vmm_model_coef_c(&truth, (vmm_dof)d);
            for (k = 0; k < vmm_model_nterms(&truth, (vmm_dof)d); k++)
                if (t[k] != 0) wc = fmax(wc, fabs((double)c[k] / (double)t[k] - 1));
        }
        print_message("inactive constraint: %d iterations, worst coefficient rel. error %.2e\n",
                      inactive.iterations, wc);
        assert_true(wc < 1e-3);
    }
    vmm_oem_result_free(&free_fit);
    vmm_oem_result_free(&inactive);
    vmm_oem_result_free(&binding);
    vmm_run_free(&tr[0]);
    vmm_run_free(&tr[1]);
}

/* Bad input of the masses and the captive rows; the result is untouched on error. */
static void test_bad_input(void **state)
{
    vmm_run tr;
    vmm_oem_span sp;
    vmm_oem_opts o;
    vmm_oem_result res;
    vmm_model start;
    vmm_captive *cap = malloc(sizeof *cap);
    vmm_err err = VMM_ERR_INIT;
    char *text = malloc(16384);
    unsigned bits = 0;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(cap);
    assert_non_null(text);
    load_truth();
    /* the mass list */
    assert_int_equal(vmm_oem_parse_masses(&bits, "Nrdot,Xmass", &err), -1);
    assert_non_null(strstr(err.msg, "unknown name 'Xmass'"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Nrdot Nrdot", &err), -1);
    assert_non_null(strstr(err.msg, "duplicate name 'Nrdot'"));
    assert_int_equal(vmm_oem_parse_masses(&bits, " , ", &err), -1);
    assert_non_null(strstr(err.msg, "empty"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "all,Nrdot", &err), -1);
    assert_int_equal(vmm_oem_parse_masses(&bits, "all", &err), 0);
    assert_int_equal(bits, 31u);
    /* the tie Yrdot=Nvdot, either way round */
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yvdot,Nvdot=Yrdot", &err), 0);
    assert_int_equal(bits, (1u << 1) | (1u << 2) | (1u << 3) | VMM_OEM_TIE_YRDOT_NVDOT);
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yrdot=Nvdot,Nvdot", &err), -1);
    assert_non_null(strstr(err.msg, "duplicate name 'Nvdot'"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yrdot Yrdot=Nvdot", &err), -1);
    assert_non_null(strstr(err.msg, "duplicate name 'Yrdot'"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Nrdot,Yrdot=Yrdot", &err), -1);
    assert_non_null(strstr(err.msg, "tie 'Yrdot=Yrdot': a mass tied to itself"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yrdot=Nvdt", &err), -1);
    assert_non_null(strstr(err.msg, "tie 'Yrdot=Nvdt': unknown name 'Nvdt'"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yrdot=", &err), -1);
    assert_non_null(strstr(err.msg, "unknown name ''"));
    /* blanks around '=' make it an item of its own: said so (it was "unknown name ''" alone) */
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yvdot,Yrdot = Nvdot", &err), -1);
    assert_non_null(strstr(err.msg,
                           "added-mass list: item 3 '=': unknown name '' before '=' (the tie is written "
                           "Yrdot=Nvdot, without blanks)"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yrdot= Nvdot", &err), -1);
    assert_non_null(strstr(err.msg, "item 1 'Yrdot=': unknown name '' after '='"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yrdt=Nvdot", &err), -1);
    assert_non_null(strstr(err.msg, "unknown name 'Yrdt'"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "Yvdot=Nrdot", &err), -1);
    assert_non_null(strstr(err.msg, "only Yrdot=Nvdot"));
    assert_int_equal(vmm_oem_parse_masses(&bits, "all,Yrdot=Nvdot", &err), -1);
    oem_zigzag(&tr, &truth, 20, 20, 0.1);
    oem_span_of(&sp, &tr, "zigzag 20/20");
    vmm_oem_opts_default(&o);
    vmm_oem_result_init(&res);
    /* a bit beyond the five masses and the tie */
    o.free_masses = 1u << 6;
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "free_masses"));
    /* the tie without its two masses */
    o.free_masses = VMM_OEM_TIE_YRDOT_NVDOT | (1u << 2);
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "the tie Yrdot=Nvdot without both masses freed"));
    /* a start whose yaw inertia I_z' - Nrdot' is not positive */
    o.free_masses = 1u << 4;
    start = truth;
    start.Nrdot = (vmm_real)(2 * (double)ship.I_z / (0.5 * (double)ship.rho * pow((double)ship.L, 5.0)) + 1);
    assert_int_equal(vmm_oem_refine(&res, &ship, &start, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "not positive definite"));
    /* a captive weight that is not positive */
    o.free_masses = 0;
    captive_text(text, 16384, &truth, prime_thrust(&tr));
    if (vmm_captive_parse(cap, text, strlen(text), "c.csv", &err)) fail_msg("%s", err.msg);
    o.captive = cap;
    o.captive_thrust = VMM_CAPTIVE_THRUST_MEASURED;
    o.captive_info[1] = 0;
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "captive weight 0 of dof Y"));
    /* captive thrust from the propeller model: this ship has none */
    o.captive_info[1] = 1;
    o.captive_thrust = VMM_CAPTIVE_THRUST_MODEL;
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "c.csv:"));
    /* the course-stability constraint: a minimum that is no prime criterion, a sigma <= 0 */
    o.captive = NULL;
    o.stability_min = 1.5;
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "course-stability minimum 1.5"));
    o.stability_min = INFINITY;
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    assert_non_null(strstr(err.msg, "course-stability minimum"));
    o.stability_min = 0;
    o.stability_sigma = 0;
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "course-stability sigma 0"));
    o.stability_sigma = NAN;
    assert_int_equal(vmm_oem_refine(&res, &ship, &truth, VMM_THRUST_GIVEN, &sp, 1, &o, &err), -1);
    assert_non_null(strstr(err.msg, "course-stability sigma"));
    assert_null(res.rmse);
    vmm_run_free(&tr);
    free(cap);
    free(text);
}

/* One usage error: vmm CMD --ship data/wpcc.ship OPTS RUNS (vmm identify with --out dir/p.params
 * before OPTS) exits 2, with msg in its output out[65536] (msg NULL: the output not checked). */
static void usage_error(char *out, const char *dir, const char *runs, const char *cmd, const char *opts,
                        const char *msg)
{
    if (!strcmp(cmd, "identify"))
        assert_int_equal(vmm_test_run(out, 65536, "%s identify --ship data/wpcc.ship --out %s/p.params %s %s",
                                      vmm_test_prog(), dir, opts, runs),
                         2);
    else
        assert_int_equal(
            vmm_test_run(out, 65536, "%s %s --ship data/wpcc.ship %s %s", vmm_test_prog(), cmd, opts, runs),
            2);
    if (msg) assert_non_null(strstr(out, msg));
}

/* The command line: the new options' usage errors (exit 2) in vmm identify and vmm cv; an
 * output-error option without --output-error is one. */
static void test_cli_usage(void **state)
{
    char *out = malloc(65536);
    const char *runs = "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/zigzag_10_10.csv";
    const char *dir = vmm_test_tmpdir();
    (void)state;
    assert_non_null(out);
    usage_error(out, dir, runs, "identify", "--output-error --oem-free-masses Nrdot,Foo",
                "unknown name 'Foo'");
    usage_error(out, dir, runs, "identify", "--oem-free-masses Nrdot",
                "--oem-free-masses needs --output-error");
    usage_error(out, dir, runs, "identify", "--output-error --oem-captive no",
                "--oem-captive needs --captive");
    usage_error(out, dir, runs, "identify", "--output-error --oem-captive maybe", NULL);
    usage_error(out, dir, runs, "cv", "--oem-free-masses Nrdot Nrdot", NULL);
    usage_error(out, dir, runs, "cv", "--output-error --oem-free-masses Nrdot,Nrdot",
                "duplicate name 'Nrdot'");
    usage_error(out, dir, runs, "cv", "--replay-start middle", NULL);
    /* the tie Yrdot=Nvdot */
    usage_error(
        out, dir, runs, "identify", "--output-error --oem-free-masses Nvdot=Nvdot",
        "option --oem-free-masses 'Nvdot=Nvdot': added-mass list: tie 'Nvdot=Nvdot': a mass tied to itself");
    usage_error(out, dir, runs, "cv", "--output-error --oem-free-masses Yvdot=Yrdot", "only Yrdot=Nvdot");
    /* the course-stability constraint: without --output-error, out of range, sigma <= 0 */
    usage_error(out, dir, runs, "identify", "--oem-stability-min 0",
                "--oem-stability-min needs --output-error");
    usage_error(out, dir, runs, "cv", "--oem-stability-min 1e-5", "--oem-stability-min needs --output-error");
    usage_error(out, dir, runs, "identify", "--output-error --oem-stability-min 1.5", "--oem-stability-min");
    usage_error(out, dir, runs, "cv", "--output-error --oem-stability-min 0 --oem-stability-sigma 0",
                "--oem-stability-sigma");
    usage_error(out, dir, runs, "identify", "--output-error --oem-stability-min nan", NULL);
    /* every output-error option needs --output-error (these five once did nothing without it),
       and the constraint's sigma its constraint */
    {
        static const char *const lone[] = {"--oem-iterations 3", "--oem-prior-weight 1", "--oem-segment 20",
                                           "--oem-step 0", "--oem-stability-sigma 1e-3"};
        char want[64];
        size_t i;
        for (i = 0; i < sizeof lone / sizeof lone[0]; i++) {
            snprintf(want, sizeof want, "%.*s needs --output-error", (int)strcspn(lone[i], " "), lone[i]);
            usage_error(out, dir, runs, i % 2 ? "cv" : "identify", lone[i], want);
        }
    }
    usage_error(out, dir, runs, "cv", "--output-error --oem-stability-sigma 1e-3",
                "--oem-stability-sigma needs --oem-stability-min");
    /* the captive tests' weight and open-water curve without the tests did nothing (a missing
       open-water file was not even opened) */
    usage_error(out, dir, runs, "identify", "--captive-weight 30", "--captive-weight needs --captive");
    usage_error(out, dir, runs, "cv", "--captive-weight=30", "--captive-weight needs --captive");
    usage_error(out, dir, runs, "identify", "--captive-open-water no_such_ow.csv",
                "--captive-open-water needs --captive");
    usage_error(out, dir, runs, "cv", "--captive-open-water no_such_ow.csv",
                "--captive-open-water needs --captive");
    /* a long bad list is cut in the message (it was echoed whole) */
    {
        char a[700], want[128];
        snprintf(a, sizeof a, "--output-error --oem-free-masses %0600d", 0);
        snprintf(want, sizeof want, "option --oem-free-masses '%060d...': added-mass list", 0);
        usage_error(out, dir, runs, "identify", a, want);
        assert_null(
            strstr(out, "0000000000000000000000000000000000000000000000000000000000000000000000000000000"));
    }
    free(out);
}

/* The vendored KVLCC2 data: four HSVA zigzags (measured thrust) and the 81 static captive tests.
 * The cross-flow MAVMM identified hybrid (W 30), then refined by the hybrid output error (prior
 * weight 1, 20 s segments): it converges by the stated criterion with no sign change, keeps
 * the captive target (rms error over rms measured Y', N' <= 0.10, as vmm_captive_predict
 * recomputes them) and fits every run better than the regression. */
static void test_kvlcc2_hybrid(void **state)
{
    const char *const *files = oem_kvlcc2_files;
    enum { NR = OEM_KVLCC2_NR };
    vmm_run runs[NR];
    const vmm_run *rp[NR];
    vmm_ship ks;
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_captive *cap = malloc(sizeof *cap);
    vmm_err err = VMM_ERR_INIT;
    double *pred, rel[3];
    size_t r;
    (void)state;
    NEED_DOUBLE();
    assert_non_null(res);
    assert_non_null(cap);
    oem_kvlcc2_read(&ks, runs, rp);
    if (vmm_captive_read(cap, "data/kvlcc2/captive/captive.csv", &err) ||
        vmm_captive_open_water(cap, "data/kvlcc2/captive/open_water_characteristics_captive.csv", &err))
        fail_msg("%s", err.msg);
    vmm_identify_opts_default(&o);
    if (vmm_identify_opts_ship_preset(&o, "kvlcc2", &err)) fail_msg("%s", err.msg);
    o.kind = VMM_AVMM;
    o.free_terms = "Xu Xuu Xrr Xvr Xdeltadelta Yv Yr Yu Yur Ythrust Nv Nr Nu Nur Ndelta Nthrustdelta Nthrust "
                   "Nvvdelta Yvvv Nvvv Xvv";
    o.captive = cap;
    o.captive_weight = 30;
    o.output_error = 1;
    o.oem_segment = 20;
    o.oem_prior_weight = 1;
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ks, rp, files, NR, &o, &err)) fail_msg("%s", err.msg);
    pred = malloc(3 * cap->n * sizeof *pred);
    assert_non_null(pred);
    if (vmm_captive_predict(pred, rel, cap, &ks, &res->model, VMM_CAPTIVE_THRUST_AUTO, &err))
        fail_msg("%s", err.msg);
    print_message(
        "kvlcc2 hybrid output error: %zu spans, %d iterations, converged %d, relative gradient %.2e, "
        "sign changes %zu, captive J %.4g, captive rel. error X %.3f Y %.3f N %.3f (recomputed %.3f "
        "%.3f %.3f), %.2f s\n",
        res->oem.nruns, res->oem.iterations, res->oem.converged, res->oem.grad_rel, res->oem.nsign,
        res->oem.cost_captive, res->oem.captive_rel[0], res->oem.captive_rel[1], res->oem.captive_rel[2],
        rel[0], rel[1], rel[2], res->oem.seconds);
    assert_true(res->oem.converged);
    assert_true(res->oem.iterations < o.oem_max_iter);
    assert_int_equal(res->oem.nsign, 0);
    assert_true(res->oem.cost_captive > 0);
    assert_true(rel[1] <= 0.10 && rel[2] <= 0.10);
    for (r = 0; r < 3; r++) assert_close(res->oem.captive_rel[r], rel[r], 1e-9, 1e-6);
    for (r = 0; r < NR; r++) assert_true(res->oem_rmse[r] < res->oem_rmse_start[r]);
    vmm_identify_result_free(res);
    for (r = 0; r < NR; r++) vmm_run_free(&runs[r]);
    free(pred);
    free(res);
    free(cap);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hybrid_recovers_truth),
        cmocka_unit_test(test_masses_recovered),
        cmocka_unit_test(test_mass_tie),
        cmocka_unit_test(test_stability_criterion),
        cmocka_unit_test(test_stability_constraint),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_cli_usage),
        cmocka_unit_test(test_kvlcc2_hybrid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
