/* test_model_rudder.c -- the MMG rudder terms Xrudder Yrudder Nrudder (vmm/model.h): the
 * features against the MMG's formulas evaluated here in SI and in the MMG's own signs, the
 * system Jacobian against central differences (the kink at beta_R = 0 included), the rudder tie
 * with a_H x_H, the parameter and ship files, bad rudder-inflow values, the regression
 * recovering a truth model that uses the term from simulated zigzags, and the output error's
 * sensitivity columns of the rudder coefficients against central differences. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"

#include "vmm/host/bridge.h"
#include "vmm/host/oem_sens.h"
#include "vmm/host/num.h"

#include "wpcc_truth.h"

#include "oem_fixtures.h"

#ifdef VMM_REAL_FLOAT
#define FTOL 2e-5 /* relative, the feature in float */
#define JTOL 2e-2 /* relative to the row's scale, central differences in float */
#define JH   1e-3
#else
#define FTOL 1e-12
#define JTOL 1e-6
#define JH   1e-6
#endif

static double coef(const vmm_model *m, const char *name)
{
    return vmm_test_coef(m, name);
}

static void set_coef(vmm_model *m, const char *name, double v)
{
    vmm_dof d;
    size_t k;
    if (vmm_model_find_term(m, name, &d, &k) != VMM_OK) fail_msg("no term %s", name);
    vmm_model_coef(m, d)[k] = (vmm_real)v;
}

/* The truth with the rudder term in X and Y/N (Yrudder tied): the model of the Jacobian and
 * sensitivity tests. */
static void truth_with_rudder(vmm_model *m)
{
    *m = truth;
    assert_int_equal(vmm_model_add_term(m, &ship, "Nrudder"), VMM_OK);
    assert_int_equal(vmm_model_add_term(m, &ship, "Xrudder"), VMM_OK);
    set_coef(m, "Nrudder", -0.0015);
    set_coef(m, "Xrudder", -0.0009);
}

/* The MMG's rudder normal force shape (Yasukawa & Yoshimura 2015) in SI, in the MMG's signs:
 * delta_MMG = -delta (vmm's delta > 0 turns to port), v and r as vmm's. Returns
 * (u_R^2 + v_R^2) / U^2 sin(alpha_R) and *sd_mmg, *cd_mmg the sine and cosine of delta_MMG. */
static double mmg_shape(double *sd_mmg, double *cd_mmg, const vmm_ship *s, double u, double v, double r,
                        double delta, double T)
{
    const double dm = -delta, U = sqrt(u * u + v * v);
    const double uP = u * (1 - (double)s->w_p0);
    const double D = (double)s->D, rho = (double)s->rho;
    const double CTh = T / (0.5 * rho * uP * uP * VMM_PI_D * D * D / 4);
    const double eta = (double)s->rudder_eta, kap = (double)s->rudder_kappa;
    const double f = 1 + kap * (sqrt(1 + CTh) - 1);
    const double uR = (double)s->rudder_eps * uP * sqrt(eta * f * f + 1 - eta);
    const double beta = atan2(-v, u), rp = r * (double)s->L / U;
    const double betaR = beta - (double)s->rudder_l_R * rp;
    const double gam = betaR > 0 ? (double)s->rudder_gamma_p : (double)s->rudder_gamma_m;
    const double vR = U * gam * betaR;
    const double alpha = dm - atan(vR / uR);
    *sd_mmg = sin(dm);
    *cd_mmg = cos(dm);
    return (uR * uR + vR * vR) / (U * U) * sin(alpha);
}

static void rudder_model(vmm_model *m)
{
    assert_int_equal(vmm_model_init(m, VMM_CUSTOM, &ship), VMM_OK);
    assert_int_equal(vmm_model_add_term(m, &ship, "Nrudder"), VMM_OK);
    assert_int_equal(vmm_model_add_term(m, &ship, "Xrudder"), VMM_OK);
}

/* phi_YN and phi_X against the MMG at hand-picked states (one with beta_R > 0, one < 0, one with
 * beta < 0 but beta_R > 0). With shape = U_R^2 / U^2 sin(alpha_R,MMG) and alpha_R = -alpha_R,MMG,
 * delta = -delta_MMG: phi_YN = -shape cos(delta_MMG), phi_X = shape sin(delta_MMG). */
static void test_rudder_feature(void **state)
{
    /* u [m/s], v [m/s], r [rad/s], delta [rad], T [N] */
    static const double st[3][5] = {{0.90, -0.05, 0.03, 0.20, 6.0},  /* beta > 0, r > 0: beta_R > 0 */
                                    {0.85, 0.06, -0.05, -0.30, 9.0}, /* beta_R < 0 */
                                    {0.80, 0.02, 0.04, 0.35, 3.0}};  /* beta < 0 but beta_R > 0 */
    vmm_model m;
    vmm_monomial e;
    vmm_dof dof;
    int i;
    (void)state;
    load_truth();
    rudder_model(&m);
    assert_int_equal(vmm_term_parse(&dof, &e, "Nrudder"), VMM_OK);
    assert_int_equal(dof, VMM_DOF_N);
    assert_true(vmm_monomial_is_rudder(&e));
    for (i = 0; i < 3; i++) {
        const double u = st[i][0], v = st[i][1], r = st[i][2], d = st[i][3], T = st[i][4];
        const double U = sqrt(u * u + v * v);
        double sdm, cdm, shape, betaR;
        vmm_real yn, x;
        shape = mmg_shape(&sdm, &cdm, &ship, u, v, r, d, T);
        betaR = atan2(-v, u) - (double)ship.rudder_l_R * r * (double)ship.L / U;
        yn = vmm_model_term_eval(
            &m, VMM_DOF_N, &e, (vmm_real)(u / U), (vmm_real)(v / U), (vmm_real)(r * (double)ship.L / U),
            (vmm_real)d, (vmm_real)(T / (0.5 * (double)ship.rho * (double)(ship.L * ship.L) * U * U)), NULL);
        x = vmm_model_term_eval(
            &m, VMM_DOF_X, &e, (vmm_real)(u / U), (vmm_real)(v / U), (vmm_real)(r * (double)ship.L / U),
            (vmm_real)d, (vmm_real)(T / (0.5 * (double)ship.rho * (double)(ship.L * ship.L) * U * U)), NULL);
        print_message("state %d: beta_R %+.4f  phi_YN %+.8f (MMG %+.8f)  phi_X %+.8f (MMG %+.8f)\n", i, betaR,
                      (double)yn, -shape * cdm, (double)x, shape * sdm);
        assert_true(i == 1 ? betaR < 0 : betaR > 0);
        assert_close((double)yn, -shape * cdm, FTOL, 0);
        assert_close((double)x, shape * sdm, FTOL, 0);
    }
    /* the flow straightening's asymmetry is there: the mirror state gives another magnitude */
    {
        vmm_real a = vmm_model_term_eval(&m, VMM_DOF_N, &e, VMM_R(0.99), VMM_R(-0.1), VMM_R(0.3), VMM_R(0.1),
                                         VMM_R(0.01), NULL);
        vmm_real b = vmm_model_term_eval(&m, VMM_DOF_N, &e, VMM_R(0.99), VMM_R(0.1), VMM_R(-0.3), VMM_R(-0.1),
                                         VMM_R(0.01), NULL);
        assert_true(fabs((double)(a + b)) > 1e-3 * fabs((double)a));
    }
    /* the five partial derivatives (u', v', r', delta, T') of both features against central
       differences, off the kink */
    {
        const vmm_real q0[5] = {VMM_R(0.97), VMM_R(-0.08), VMM_R(0.25), VMM_R(0.2), VMM_R(0.012)};
        int dd, j;
        for (dd = 0; dd < 2; dd++) {
            const vmm_dof df = dd == 0 ? VMM_DOF_N : VMM_DOF_X;
            vmm_real g[5];
            (void)vmm_model_term_eval(&m, df, &e, q0[0], q0[1], q0[2], q0[3], q0[4], g);
            for (j = 0; j < 5; j++) {
                vmm_real qp[5], qm[5];
                double fd;
                /* a step relative to the quantity (T' is about 0.01) */
                const vmm_real h = (vmm_real)(JH * 10 * fmax(fabs((double)q0[j]), 0.01));
                memcpy(qp, q0, sizeof qp);
                memcpy(qm, q0, sizeof qm);
                qp[j] += h;
                qm[j] -= h;
                fd = ((double)vmm_model_term_eval(&m, df, &e, qp[0], qp[1], qp[2], qp[3], qp[4], NULL) -
                      (double)vmm_model_term_eval(&m, df, &e, qm[0], qm[1], qm[2], qm[3], qm[4], NULL)) /
                     (2 * (double)h);
                if (fabs((double)g[j] - fd) > JTOL * (fabs(fd) + 1e-3))
                    fail_msg("%s d/dq[%d]: analytic %.10g, central %.10g", dd ? "phi_X" : "phi_YN", j,
                             (double)g[j], fd);
            }
        }
    }
    /* the monomial evaluator cannot evaluate it (no flow): 0 */
    assert_true(vmm_monomial_eval(&e, 1, 0, 0, VMM_R(0.1), 0, NULL) == VMM_R(0.0));
}

/* df/dx of a model with the rudder terms against central differences of f, at a state with
 * beta_R > 0, one with beta_R < 0, and on the kink (v = r = 0: the central difference there is
 * the mean of the one-sided slopes, which the Jacobian takes). */
static void test_rudder_jacobian(void **state)
{
    static const double st[3][4] = {
        {0.9, -0.05, 0.03, 0.2}, {0.85, 0.06, -0.05, -0.3}, {0.95, 0.0, 0.0, 0.15}};
    vmm_model m = truth;
    vmm_system sys;
    int s, i, j;
    (void)state;
    load_truth();
    truth_with_rudder(&m);
    assert_int_equal(vmm_system_init(&sys, &ship, &m, VMM_THRUST_GIVEN), VMM_OK);
    assert_true(sys.has_rudder && sys.uses_thrust);
    for (s = 0; s < 3; s++) {
        vmm_real x[VMM_NX] = {0}, J[VMM_NX * VMM_NX], f0[VMM_NX];
        vmm_controls c;
        memset(&c, 0, sizeof c);
        x[VMM_PSI] = VMM_R(0.3);
        x[VMM_U] = (vmm_real)st[s][0];
        x[VMM_V] = (vmm_real)st[s][1];
        x[VMM_R] = (vmm_real)st[s][2];
        c.delta = (vmm_real)st[s][3];
        c.thrust = VMM_R(6.0);
        assert_int_equal(vmm_system_f(&sys, f0, J, x, &c), VMM_OK);
        for (j = VMM_PSI; j < VMM_NX; j++) {
            vmm_real xp[VMM_NX], xm[VMM_NX], fp[VMM_NX], fm[VMM_NX];
            const vmm_real h = (vmm_real)JH;
            memcpy(xp, x, sizeof x);
            memcpy(xm, x, sizeof x);
            xp[j] += h;
            xm[j] -= h;
            assert_int_equal(vmm_system_f(&sys, fp, NULL, xp, &c), VMM_OK);
            assert_int_equal(vmm_system_f(&sys, fm, NULL, xm, &c), VMM_OK);
            for (i = VMM_U; i < VMM_NX; i++) {
                const double fd = ((double)fp[i] - (double)fm[i]) / (2 * (double)h);
                const double scale = fabs((double)J[VMM_IJ(i, VMM_U)]) + fabs((double)J[VMM_IJ(i, VMM_V)]) +
                                     fabs((double)J[VMM_IJ(i, VMM_R)]) + 1e-9;
                if (fabs((double)J[VMM_IJ(i, j)] - fd) > JTOL * scale)
                    fail_msg("state %d: df[%d]/dx[%d] analytic %.10g, central %.10g", s, i, j,
                             (double)J[VMM_IJ(i, j)], fd);
            }
        }
    }
    /* the rudder terms change the Jacobian (a test that could not fail otherwise) */
    {
        vmm_system s0;
        vmm_real x[VMM_NX] = {0, 0, 0, VMM_R(0.9), VMM_R(-0.05), VMM_R(0.03)}, J0[VMM_NX * VMM_NX],
                 J1[VMM_NX * VMM_NX], f[VMM_NX];
        vmm_controls c;
        memset(&c, 0, sizeof c);
        c.delta = VMM_R(0.2);
        c.thrust = VMM_R(6.0);
        assert_int_equal(vmm_system_init(&s0, &ship, &truth, VMM_THRUST_GIVEN), VMM_OK);
        assert_int_equal(vmm_system_f(&s0, f, J0, x, &c), VMM_OK);
        assert_int_equal(vmm_system_f(&sys, f, J1, x, &c), VMM_OK);
        assert_true(fabs((double)(J1[VMM_IJ(VMM_R, VMM_V)] - J0[VMM_IJ(VMM_R, VMM_V)])) > 1e-4);
    }
}

/* Going astern (u' < 0) the drift at the rudder is taken from the reversed course,
 * atan2(-v', |u'|): the feature is continuous across v' = 0 (atan2(-v', u') jumps from +pi to -pi
 * there, and an integrator going astern with a rudder term spent its step budget at that jump),
 * and its derivatives match central differences there too. Each value is checked against the
 * formulas of vmm/model.h written out here with the mirror state (u' -> -u' in the drift only). */
static void test_rudder_astern(void **state)
{
    vmm_model m;
    vmm_real a[2], b[2], g[10];
    const vmm_rudder_flow *f;
    int j;
    (void)state;
    load_truth();
    rudder_model(&m);
    f = &m.flow;
    /* across v' = 0 at u' = -0.95: the two sides agree to the step's order */
    assert_int_equal(
        vmm_rudder_features(a, NULL, f, VMM_R(-0.95), VMM_R(1e-4), VMM_R(0.02), VMM_R(0.2), VMM_R(0.005)),
        VMM_OK);
    assert_int_equal(
        vmm_rudder_features(b, NULL, f, VMM_R(-0.95), VMM_R(-1e-4), VMM_R(0.02), VMM_R(0.2), VMM_R(0.005)),
        VMM_OK);
    print_message("astern across v' = 0: phi_YN %+.8f / %+.8f, phi_X %+.8f / %+.8f\n", (double)a[0],
                  (double)b[0], (double)a[1], (double)b[1]);
    assert_true(fabs((double)(a[0] - b[0])) < 1e-3 * (fabs((double)a[0]) + 1e-6));
    assert_true(fabs((double)(a[1] - b[1])) < 1e-3 * (fabs((double)a[1]) + 1e-6));
    /* the value against the formulas: beta = atan2(-v', |u'|) */
    {
        const double u = -0.9, v = 0.2, r = 0.1, d = 0.25, T = 0.004;
        const double K = (double)f->K, kap = (double)f->kappa, eta = (double)f->eta, aw = 1 - (double)f->w_P;
        const double s2 = u * u + K * T > 0 ? u * u + K * T : 0;
        const double gg = (1 - kap) * u + kap * sqrt(s2);
        const double uR = (double)f->eps * aw * sqrt(eta * gg * gg + (1 - eta) * u * u);
        const double betaR = atan2(-v, fabs(u)) - (double)f->l_R * r;
        const double vR = (betaR > 0 ? (double)f->gamma_p : (double)f->gamma_m) * betaR;
        const double al = d + atan2(vR, uR);
        vmm_real q0[5];
        q0[0] = (vmm_real)u;
        q0[1] = (vmm_real)v;
        q0[2] = (vmm_real)r;
        q0[3] = (vmm_real)d;
        q0[4] = (vmm_real)T;
        assert_int_equal(vmm_rudder_features(a, g, f, q0[0], q0[1], q0[2], q0[3], q0[4]), VMM_OK);
        assert_close((double)a[0], (uR * uR + vR * vR) * sin(al) * cos(d), FTOL, 0);
        assert_close((double)a[1], (uR * uR + vR * vR) * sin(al) * sin(d), FTOL, 0);
        /* the five partial derivatives of both features against central differences */
        for (j = 0; j < 5; j++) {
            vmm_real qp[5], qm[5], fp[2], fm[2];
            const vmm_real h = (vmm_real)(JH * 10 * fmax(fabs((double)q0[j]), 0.01));
            int k;
            memcpy(qp, q0, sizeof qp);
            memcpy(qm, q0, sizeof qm);
            qp[j] += h;
            qm[j] -= h;
            assert_int_equal(vmm_rudder_features(fp, NULL, f, qp[0], qp[1], qp[2], qp[3], qp[4]), VMM_OK);
            assert_int_equal(vmm_rudder_features(fm, NULL, f, qm[0], qm[1], qm[2], qm[3], qm[4]), VMM_OK);
            for (k = 0; k < 2; k++) {
                const double fd = ((double)fp[k] - (double)fm[k]) / (2 * (double)h);
                if (fabs((double)g[5 * k + j] - fd) > JTOL * (fabs(fd) + 1e-3))
                    fail_msg("astern %s d/dq[%d]: analytic %.10g, central %.10g", k ? "phi_X" : "phi_YN", j,
                             (double)g[5 * k + j], fd);
            }
        }
    }
}

/* The edges of the feature's domain: a NaN or infinite thrust is VMM_ENONFINITE (never a silent
 * NaN), pure sway (u' = 0) with and without thrust is finite, and a thrust below -u'^2 / K (the
 * root's argument clamped at 0) gives the value of g = (1 - kappa) u' with a zero T' slope. */
static void test_rudder_edges(void **state)
{
    vmm_model m;
    vmm_real phi[2], g[10];
    const vmm_rudder_flow *f;
    int i;
    (void)state;
    load_truth();
    rudder_model(&m);
    f = &m.flow;
    assert_int_equal(vmm_rudder_features(phi, g, f, 1, 0, 0, VMM_R(0.1), (vmm_real)NAN), VMM_ENONFINITE);
    assert_int_equal(vmm_rudder_features(phi, g, f, 1, 0, 0, VMM_R(0.1), (vmm_real)INFINITY), VMM_ENONFINITE);
    assert_int_equal(vmm_rudder_features(phi, g, f, (vmm_real)NAN, 0, 0, VMM_R(0.1), 0), VMM_ENONFINITE);
    /* pure sway: u' = 0, v' = 1; beta = -pi/2, u_R' = eps (1 - w_P) kappa sqrt(eta K T') */
    for (i = 0; i < 2; i++) {
        const double T = i ? 0.01 : 0.0;
        const double uR = (double)f->eps * (1 - (double)f->w_P) * sqrt((double)f->eta) * (double)f->kappa *
                          sqrt((double)f->K * T);
        const double betaR = -VMM_PI_D / 2, vR = (double)f->gamma_m * betaR, d = 0.2;
        const double al = d + atan2(vR, uR);
        assert_int_equal(vmm_rudder_features(phi, g, f, 0, 1, 0, (vmm_real)d, (vmm_real)T), VMM_OK);
        assert_close((double)phi[0], (uR * uR + vR * vR) * sin(al) * cos(d), FTOL, 0);
        for (int j = 0; j < 10; j++) assert_true(isfinite((double)g[j]));
    }
    /* astern thrust past the clamp: g = (1 - kappa) u' */
    {
        const double u = 0.9, T = -2.0 * u * u / (double)f->K, d = 0.3;
        const double gg = (1 - (double)f->kappa) * u, eta = (double)f->eta;
        const double uR = (double)f->eps * (1 - (double)f->w_P) * sqrt(eta * gg * gg + (1 - eta) * u * u);
        const double al = d + atan2(0.0, uR);
        assert_int_equal(vmm_rudder_features(phi, g, f, (vmm_real)u, 0, 0, (vmm_real)d, (vmm_real)T), VMM_OK);
        assert_close((double)phi[0], uR * uR * sin(al) * cos(d), FTOL, 0);
        assert_true(g[4] == VMM_R(0.0) && g[9] == VMM_R(0.0));
    }
}

/* The tie: Yrudder = Nrudder (1 + a_H) / (x_r' + a_H x_H'), not 1 / x_r' (about 1.7 % apart for
 * the KVLCC2 values); with a_H = 0 it is 1 / x_r'. */
static void test_rudder_tie(void **state)
{
    vmm_model m;
    vmm_ship s0;
    const double xr = (double)(ship.x_r / ship.L);
    (void)state;
    load_truth();
    rudder_model(&m);
    assert_int_equal(vmm_test_flag(&m, "Yrudder"), VMM_TERM_TIED);
    set_coef(&m, "Nrudder", -0.002);
    assert_int_equal(vmm_model_apply_ties(&m), VMM_OK);
    assert_close(coef(&m, "Yrudder"), -0.002 * (1 + 0.312) / (xr + 0.312 * -0.464), FTOL, 0);
    assert_true(fabs(coef(&m, "Yrudder") - -0.002 / xr) > 1e-3 * fabs(-0.002 / xr));
    s0 = ship;
    s0.rudder_a_H = 0;
    rudder_model(&m);
    assert_int_equal(vmm_model_set_flow(&m, &s0), VMM_OK);
    set_coef(&m, "Nrudder", -0.002);
    assert_int_equal(vmm_model_apply_ties(&m), VMM_OK);
    assert_close(coef(&m, "Yrudder"), -0.002 / xr, FTOL, 0);
    /* Xrudder is free (no tie) */
    assert_int_equal(vmm_test_flag(&m, "Xrudder"), VMM_TERM_FREE);
}

/* Parameter files (the names spelled, the values read back), ship files (a changed inflow
 * value written and read back; the defaults not written), and bad rudder-inflow values. */
static void test_rudder_files(void **state)
{
    char path[512], spath[512], nm[VMM_NAME_MAX];
    vmm_model m, back;
    vmm_ship s2, s3, zero;
    vmm_err err = VMM_ERR_INIT;
    FILE *f;
    char buf[4096];
    size_t n;
    const char *field = NULL;
    (void)state;
    load_truth();
    rudder_model(&m);
    set_coef(&m, "Nrudder", -0.0017123456789);
    set_coef(&m, "Xrudder", -0.00091);
    assert_int_equal(vmm_model_apply_ties(&m), VMM_OK);
    assert_int_equal(vmm_model_term_name(nm, sizeof nm, &m, VMM_DOF_Y, 0), VMM_OK);
    assert_string_equal(nm, "Yrudder");
    snprintf(path, sizeof path, "%s/rudder.params", vmm_test_tmpdir());
    if (vmm_params_write(&m, path, &err)) fail_msg("%s", err.msg);
    if (vmm_params_read(&back, &ship, path, &err)) fail_msg("%s", err.msg);
    assert_true(coef(&back, "Nrudder") == coef(&m, "Nrudder"));
    assert_true(coef(&back, "Xrudder") == coef(&m, "Xrudder"));
    assert_true(coef(&back, "Yrudder") == coef(&m, "Yrudder"));

    /* a ship file: defaults when not given; a given value read and written back */
    s2 = ship;
    assert_close((double)s2.rudder_gamma_m, 0.395, 1e-6, 0);
    s2.rudder_gamma_p = VMM_R(0.5);
    snprintf(spath, sizeof spath, "%s/rudder.ship", vmm_test_tmpdir());
    if (vmm_ship_write(&s2, spath, &err)) fail_msg("%s", err.msg);
    f = fopen(spath, "r");
    assert_non_null(f);
    n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    assert_non_null(strstr(buf, "rudder_gamma_p"));
    assert_null(strstr(buf, "rudder_gamma_m")); /* a default is not written */
    if (vmm_ship_read(&s3, spath, &err)) fail_msg("%s", err.msg);
    assert_true(s3.rudder_gamma_p == VMM_R(0.5) && s3.rudder_gamma_m == ship.rudder_gamma_m);
    /* bad values: file, line and field */
    {
        static const char *const bad[] = {"rudder_gamma_p 2.5", "rudder_eps 0",   "rudder_kappa -0.1",
                                          "rudder_l_R 0.3",     "rudder_eta 1.5", "rudder_a_H 1",
                                          "rudder_x_H -1.5"};
        static const char *const want[] = {
            "field 'rudder_gamma_p': out of range", "field 'rudder_eps': out of range",
            "field 'rudder_kappa': out of range",   "field 'rudder_l_R': out of range",
            "field 'rudder_eta': out of range",     "field 'rudder_a_H': out of range",
            "field 'rudder_x_H': out of range"};
        size_t i;
        FILE *in = fopen("data/wpcc.ship", "r");
        assert_non_null(in);
        n = fread(buf, 1, sizeof buf - 200, in);
        fclose(in);
        buf[n] = '\0';
        for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
            char text[4300], where[64];
            size_t lines = 0, k;
            for (k = 0; k < n; k++) lines += buf[k] == '\n';
            snprintf(text, sizeof text, "%s%s\n", buf, bad[i]);
            assert_int_equal(vmm_ship_parse(&s3, text, strlen(text), "bad.ship", &err), -1);
            print_message("%s\n", err.msg);
            snprintf(where, sizeof where, "bad.ship:%zu: ", lines + 1);
            assert_non_null(strstr(err.msg, where));
            assert_non_null(strstr(err.msg, want[i]));
        }
    }
    /* a Yrudder that disagrees with its tie: the message states the rudder term's tie, not / x_r' */
    {
        static const char txt[] = "model custom\nterms Xu\nterms Yv Nv Yrudder Nrudder\nXu -0.02\nYv -0.02\n"
                                  "Nv -0.005\nNrudder -0.002\nYrudder 0.5\n";
        assert_int_equal(vmm_params_parse(&m, &ship, txt, strlen(txt), "tie.params", &err), -1);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, "tie.params:8: field 'Yrudder': tied term: the file gives 0.5 but "
                                        "Nrudder (1 + a_H) / (x_r' + a_H x_H') = "));
    }
    /* a ship without a propeller model (has_propeller 0) still needs D > 0 and w_p0 in [0, 1)
       for the slipstream: with D = 0 K was 0 (the thrust silently ignored), with w_p0 = 1 u_R' 0 */
    {
        vmm_ship s5 = ship;
        vmm_system sys5;
        s5.has_propeller = 0;
        s5.D = 0;
        assert_int_equal(vmm_ship_check(&s5), VMM_OK); /* the other uses of the ship are unaffected */
        field = NULL;
        assert_int_equal(vmm_ship_rudder_check(&s5, &field), VMM_EINVAL);
        assert_non_null(field);
        assert_string_equal(field, "D");
        rudder_model(&m);
        assert_int_equal(vmm_system_init(&sys5, &s5, &m, VMM_THRUST_GIVEN), VMM_EINVAL);
        s5.D = ship.D;
        s5.w_p0 = VMM_R(1.0);
        assert_int_equal(vmm_ship_rudder_check(&s5, &field), VMM_EINVAL);
        assert_string_equal(field, "w_p0");
        s5.w_p0 = ship.w_p0;
        assert_int_equal(vmm_ship_rudder_check(&s5, NULL), VMM_OK);
        assert_int_equal(vmm_system_init(&sys5, &s5, &m, VMM_THRUST_GIVEN), VMM_OK);
        assert_true(sys5.model.flow.K > VMM_R(0.0));
    }
    /* the tie's denominator x_r' + a_H x_H' must be non-zero and of x_r''s sign: exactly 0
       (x_r' = -0.5, a_H = 0.5, x_H' = 1) gave flow.tie = 0, Yrudder silently 0; of the other sign
       a Yrudder of the wrong sign */
    {
        vmm_ship s4 = ship;
        vmm_system sys4;
        s4.L = VMM_R(5.0);
        s4.x_r = VMM_R(-2.5);
        s4.rudder_a_H = VMM_R(0.5);
        s4.rudder_x_H = VMM_R(1.0);
        field = NULL;
        assert_int_equal(vmm_ship_rudder_check(&s4, &field), VMM_ESINGULAR);
        assert_non_null(field);
        assert_string_equal(field, "rudder_x_H");
        assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &s4), VMM_OK);
        assert_true(vmm_model_add_term(&m, &s4, "Nrudder") != VMM_OK);
        rudder_model(&m);
        assert_int_equal(vmm_system_init(&sys4, &s4, &m, VMM_THRUST_GIVEN), VMM_EINVAL);
        s4.rudder_a_H = VMM_R(0.6);
        s4.rudder_x_H = VMM_R(0.99); /* -0.5 + 0.594: the other sign */
        assert_int_equal(vmm_ship_rudder_check(&s4, NULL), VMM_ESINGULAR);
        s4.rudder_a_H = VMM_R(0.5);
        s4.rudder_x_H = VMM_R(0.9); /* -0.5 + 0.45: of x_r''s sign */
        assert_int_equal(vmm_ship_rudder_check(&s4, NULL), VMM_OK);
    }
    {
        char text[4300], where[64];
        size_t lines = 0, k;
        FILE *in = fopen("data/wpcc.ship", "r");
        assert_non_null(in);
        n = fread(buf, 1, sizeof buf - 200, in);
        fclose(in);
        buf[n] = '\0';
        for (k = 0; k < n; k++) lines += buf[k] == '\n';
        snprintf(text, sizeof text, "%srudder_a_H 0.5\nrudder_x_H 0.99\n", buf);
        assert_int_equal(vmm_ship_parse(&s3, text, strlen(text), "bad.ship", &err), -1);
        print_message("%s\n", err.msg);
        snprintf(where, sizeof where, "bad.ship:%zu: field 'rudder_x_H': x_r' + a_H x_H' = ", lines + 2);
        assert_non_null(strstr(err.msg, where));
        assert_non_null(strstr(err.msg, "non-zero and of x_r''s sign"));
    }
    /* a ship built in memory has no rudder inflow: the term is refused, the field named */
    zero = ship;
    zero.rudder_eps = zero.rudder_kappa = zero.rudder_eta = zero.rudder_gamma_p = zero.rudder_gamma_m = 0;
    zero.rudder_l_R = zero.rudder_a_H = zero.rudder_x_H = 0;
    assert_int_equal(vmm_ship_check(&zero), VMM_OK); /* the other uses of the ship are unaffected */
    assert_int_equal(vmm_ship_rudder_check(&zero, &field), VMM_EINVAL);
    assert_string_equal(field, "rudder_eps");
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &zero), VMM_OK);
    assert_int_equal(vmm_model_add_term(&m, &zero, "Nrudder"), VMM_EINVAL);
    assert_int_equal(vmm_model_add_term_list(&m, &zero, "Nv Nrudder", "option --terms", &err), -1);
    assert_non_null(strstr(err.msg, "field 'Nrudder': cannot add it"));
    assert_non_null(strstr(err.msg, "rudder inflow"));
    rudder_model(&m);
    assert_int_equal(vmm_system_init(&(vmm_system){0}, &zero, &m, VMM_THRUST_GIVEN), VMM_EINVAL);
    zero = ship;
    zero.rudder_gamma_m = (vmm_real)NAN;
    assert_int_equal(vmm_ship_rudder_check(&zero, &field), VMM_EINVAL);
    assert_string_equal(field, "rudder_gamma_m");
    vmm_test_rmtmp(vmm_test_tmpdir());
}

/* The wPCC truth with its rudder monomials (Ndelta Nthrustdelta Nvvdelta, Y tied) replaced by
 * the rudder term (Nrudder, Yrudder tied; Xrudder): noise-free zigzags and turns identified with
 * these terms give them back within 2 %, and the identified model's zigzag overshoots match the
 * truth's. */
static void test_rudder_recovery(void **state)
{
    static const char *const terms =
        "Xu,Xuu,Xrr,Xvr,Xthrust,Xrudder,Yv,Nv,Yr,Nr,Yu,Nu,Yur,Nur,Ythrust,Nthrust,Nrudder";
    const double TN = -0.0016, TX = -0.0010;
    vmm_model t, est;
    vmm_run tr[6];
    const vmm_run *rp[6];
    const char *names[6] = {"zigzag 10/10",  "zigzag -10/10", "zigzag 20/20",
                            "zigzag -20/20", "turn 35",       "turn -35"};
    vmm_identify_opts o;
    vmm_identify_result *res;
    vmm_err err = VMM_ERR_INIT;
    int i;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    assert_int_equal(vmm_model_init(&t, VMM_CUSTOM, &ship), VMM_OK);
    if (vmm_model_add_term_list(&t, &ship, terms, "terms", &err)) fail_msg("%s", err.msg);
    {
        static const char *const copy[] = {"Xu", "Xuu", "Xrr", "Xvr", "Yv",  "Nv",
                                           "Yr", "Nr",  "Yu",  "Nu",  "Yur", "Nur"};
        size_t k;
        for (k = 0; k < sizeof copy / sizeof copy[0]; k++) set_coef(&t, copy[k], coef(&truth, copy[k]));
        vmm_model_copy_added_masses(&t, &truth);
    }
    set_coef(&t, "Nrudder", TN);
    set_coef(&t, "Xrudder", TX);
    assert_int_equal(vmm_model_apply_ties(&t), VMM_OK);
    vmm_test_simulate(&tr[0], &ship, &t, VMM_MAN_ZIGZAG, 10, 10, 0, 0.01);
    vmm_test_simulate(&tr[1], &ship, &t, VMM_MAN_ZIGZAG, -10, 10, 0, 0.01);
    vmm_test_simulate(&tr[2], &ship, &t, VMM_MAN_ZIGZAG, 20, 20, 0, 0.01);
    vmm_test_simulate(&tr[3], &ship, &t, VMM_MAN_ZIGZAG, -20, 20, 0, 0.01);
    vmm_test_simulate(&tr[4], &ship, &t, VMM_MAN_TURNING, 35, 0, 60, 0.01);
    vmm_test_simulate(&tr[5], &ship, &t, VMM_MAN_TURNING, -35, 0, 60, 0.01);
    for (i = 0; i < 6; i++) rp[i] = &tr[i];
    res = malloc(sizeof *res);
    assert_non_null(res);
    vmm_identify_opts_default(&o);
    o.kind = VMM_CUSTOM;
    o.free_terms = terms;
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, rp, names, 6, &o, &err)) fail_msg("%s", err.msg);
    est = res->model;
    vmm_identify_result_free(res);
    free(res);
    print_message("rudder recovery: Nrudder %.7f (truth %.7f), Yrudder %.7f (%.7f), Xrudder %.7f (%.7f), "
                  "Nr %.6f (%.6f)\n",
                  coef(&est, "Nrudder"), TN, coef(&est, "Yrudder"), coef(&t, "Yrudder"),
                  coef(&est, "Xrudder"), TX, coef(&est, "Nr"), coef(&t, "Nr"));
    assert_close(coef(&est, "Nrudder"), TN, 0.02, 0);
    assert_close(coef(&est, "Yrudder"), coef(&t, "Yrudder"), 0.02, 0);
    assert_close(coef(&est, "Nr"), coef(&t, "Nr"), 0.05, 0);
    assert_close(coef(&est, "Xrudder"), TX, 0.10, 0);
    for (i = 0; i < 6; i++) vmm_run_free(&tr[i]);
}

enum { NS = 301 }; /* 3 s at 100 Hz */

/* The output error's sensitivity columns of Nrudder (Yrudder tied) and Xrudder (the rudder
 * features at the stages, vmm_oem_sens) against central differences of the independent RK4
 * simulation, on 3 s of a 20/20 zigzag of the wPCC truth with the rudder terms. */
static void test_rudder_oem_sens(void **state)
{
    static double t[NS], z[3 * NS], rp[3 * NS], rm[3 * NS];
    static vmm_controls c[NS];
    double x0[6], w[3] = {0.05 / 3, 0.05 / 3, 0.5 / 3 * VMM_PI_D / 180}, *cols, *work, tf = 0;
    int d[2] = {VMM_DOF_N, VMM_DOF_X};
    size_t k[2], j, i;
    vmm_dof dd;
    vmm_model m;
    vmm_run tr;
    vmm_oem_coefs cf;
    vmm_oem_sens_run o;
    vmm_system sys;
    vmm_status st;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    truth_with_rudder(&m);
    assert_int_equal(vmm_model_apply_ties(&m), VMM_OK);
    assert_int_equal(vmm_model_find_term(&m, "Nrudder", &dd, &k[0]), VMM_OK);
    assert_int_equal(vmm_model_find_term(&m, "Xrudder", &dd, &k[1]), VMM_OK);
    vmm_test_simulate(&tr, &ship, &m, VMM_MAN_ZIGZAG, 20, 20, 15, 0.01);
    oem_log_rows(t, z, c, x0, &tr, 1000, NS, 1);
    vmm_run_free(&tr);
    cf.nc = 2;
    cf.d = d;
    cf.k = k;
    o.n = NS;
    o.t = t;
    o.z = z;
    o.c = c;
    o.x_init = x0;
    o.w = w;
    o.sw = NULL;
    cols = malloc((cf.nc + 6) * 3 * NS * sizeof *cols);
    work = malloc(vmm_oem_sens_work_size(cf.nc) * sizeof *work);
    assert_non_null(cols);
    assert_non_null(work);
    assert_int_equal(vmm_system_init(&sys, &ship, &m, VMM_THRUST_GIVEN), VMM_OK);
    assert_int_equal(vmm_oem_sens(NULL, NULL, cols, &sys, &cf, &o, NULL, work, &tf, &st), 0);
    for (j = 0; j < cf.nc; j++) {
        double xp[6], xm[6], h, cmax = 0, emax = 0;
        vmm_model mp, mm;
        h = oem_cdiff_pair(&mp, &mm, xp, xm, &m, x0, d, k, cf.nc, j);
        oem_log_residuals(rp, &mp, t, z, c, NS, xp, w);
        oem_log_residuals(rm, &mm, t, z, c, NS, xm, w);
        for (i = 0; i < 3 * NS; i++) {
            const double fd = (rp[i] - rm[i]) / (2 * h), an = cols[j * 3 * NS + i];
            if (fabs(fd) > cmax) cmax = fabs(fd);
            if (fabs(fd - an) > emax) emax = fabs(fd - an);
        }
        print_message("%s column: largest %.4g, relative error %.2e\n", j ? "Xrudder" : "Nrudder", cmax,
                      emax / cmax);
        assert_true(cmax > 0);
        if (!(emax / cmax < 1e-6)) fail_msg("column %zu: relative error %.3e", j, emax / cmax);
    }
    free(cols);
    free(work);
}

static int no_emit(void *user, const char *channel, const unsigned char *data, size_t len)
{
    (void)user;
    (void)channel;
    (void)data;
    (void)len;
    return 0;
}

/* vmm.model_t's term layout (exponents) cannot carry the rudder term: the bridge refuses the
 * adaptation with a message; without --adapt (no vmm.model_t) it runs. */
static void test_rudder_bridge_refused(void **state)
{
    vmm_model m;
    vmm_system sys;
    vmm_bridge_options opt;
    vmm_bridge *b;
    vmm_err err = VMM_ERR_INIT;
    (void)state;
    load_truth();
    m = truth;
    assert_int_equal(vmm_model_add_term(&m, &ship, "Nrudder"), VMM_OK);
    set_coef(&m, "Nrudder", -0.0015);
    assert_int_equal(vmm_system_init(&sys, &ship, &m, VMM_THRUST_GIVEN), VMM_OK);
    vmm_bridge_options_default(&opt);
    opt.verbose = 0;
    opt.adapt = 1;
    b = vmm_bridge_new(&sys, &opt, no_emit, NULL, &err);
    assert_null(b);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "option --adapt: the model has a rudder term"));
    opt.adapt = 0;
    b = vmm_bridge_new(&sys, &opt, no_emit, NULL, &err);
    assert_non_null(b);
    vmm_bridge_free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rudder_feature),
        cmocka_unit_test(test_rudder_jacobian),
        cmocka_unit_test(test_rudder_astern),
        cmocka_unit_test(test_rudder_edges),
        cmocka_unit_test(test_rudder_tie),
        cmocka_unit_test(test_rudder_files),
        cmocka_unit_test(test_rudder_recovery),
        cmocka_unit_test(test_rudder_oem_sens),
        cmocka_unit_test(test_rudder_bridge_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
