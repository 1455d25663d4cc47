/* test_model_even.c -- the even-degree Y/N monomials of the catalogue (vv rr vr deltadelta
 * vdelta rdelta: a single-screw ship's port/starboard asymmetry): their symmetry, the catalogue
 * larger than one model, and their identification from mirror zigzags of a synthetic truth. */
#include "testutil.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/identify.h"
#include "vmm/host/io.h"
#include "vmm/host/manoeuvre.h"

#define DEG VMM_DEG_D

#include "wpcc_truth.h"

static const char *const even_names[] = {"vv", "rr", "vr", "deltadelta", "vdelta", "rdelta"};

static double coef(const vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    if (vmm_model_find_term(m, name, &d, &k) != VMM_OK) fail_msg("no term %s", name);
    return (double)vmm_model_coef_c(m, d)[k];
}

static void set_coef(vmm_model *m, const char *name, double v)
{
    vmm_dof d;
    size_t k;
    if (vmm_model_find_term(m, name, &d, &k) != VMM_OK) fail_msg("no term %s", name);
    vmm_model_coef(m, d)[k] = (vmm_real)v;
}

/* The six are in the Y/N catalogue after the AVMM's 24; each is an even function of
 * (v, r, delta): with only even terms N(-v,-r,-delta) = +N(v,r,delta), the value by hand. */
static void test_even_catalogue(void **state)
{
    vmm_model m;
    vmm_real fp[3], fm[3];
    const double v = 0.07, r = -0.21, d = 0.3;
    char nm[VMM_NAME_MAX], want[VMM_NAME_MAX];
    size_t i;
    (void)state;
    load_truth();
    assert_int_equal(vmm_catalogue_nterms(VMM_DOF_N), 33); /* then thrustv thrustr, the rudder term */
    for (i = 0; i < 6; i++) {
        assert_int_equal(vmm_catalogue_term_name(nm, sizeof nm, VMM_DOF_N, 24 + i), VMM_OK);
        snprintf(want, sizeof want, "N%s", even_names[i]);
        assert_string_equal(nm, want);
    }
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &ship), VMM_OK);
    m.tie_rudder = 0; /* the values by hand, Y and N free */
    for (i = 0; i < 6; i++) {
        snprintf(nm, sizeof nm, "N%s", even_names[i]);
        assert_int_equal(vmm_model_add_term(&m, &ship, nm), VMM_OK);
        nm[0] = 'Y';
        assert_int_equal(vmm_model_add_term(&m, &ship, nm), VMM_OK);
    }
    assert_int_equal(vmm_model_add_term(&m, &ship, "Xu"), VMM_OK);
    set_coef(&m, "Xu", -0.02);
    set_coef(&m, "Nvv", 1e-3);
    set_coef(&m, "Nrr", 2e-3);
    set_coef(&m, "Nvr", -3e-3);
    set_coef(&m, "Ndeltadelta", 4e-4);
    set_coef(&m, "Nvdelta", 5e-3);
    set_coef(&m, "Nrdelta", -6e-4);
    set_coef(&m, "Yvv", 0.01);
    set_coef(&m, "Yrdelta", -0.02);
    assert_int_equal(vmm_model_forces(fp, &m, 1, (vmm_real)v, (vmm_real)r, (vmm_real)d, 0), VMM_OK);
    assert_int_equal(vmm_model_forces(fm, &m, 1, (vmm_real)-v, (vmm_real)-r, (vmm_real)-d, 0), VMM_OK);
    assert_close((double)fp[2],
                 1e-3 * v * v + 2e-3 * r * r - 3e-3 * v * r + 4e-4 * d * d + 5e-3 * v * d - 6e-4 * r * d,
                 VMM_TOL(1e-12, 1e-5), 0);
    assert_close((double)fp[1], 0.01 * v * v - 0.02 * r * d, VMM_TOL(1e-12, 1e-5), 0);
    assert_close((double)fm[2], (double)fp[2], VMM_TOL(1e-12, 1e-5), 0); /* even: no sign change */
    assert_close((double)fm[1], (double)fp[1], VMM_TOL(1e-12, 1e-5), 0);
    assert_true(fabs((double)fp[2]) > 1e-5);
    /* the rudder tie applies to the new delta terms: Ndeltadelta brings Ydeltadelta tied */
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &ship), VMM_OK);
    assert_int_equal(vmm_model_add_term(&m, &ship, "Ndeltadelta"), VMM_OK);
    {
        vmm_dof dof;
        size_t k;
        assert_int_equal(vmm_model_find_term(&m, "Ydeltadelta", &dof, &k), VMM_OK);
        assert_int_equal(vmm_model_flags_c(&m, VMM_DOF_Y)[k], VMM_TERM_TIED);
        assert_int_equal(vmm_model_add_term(&m, &ship, "Nrr"), VMM_OK);
        assert_int_equal(vmm_model_find_term(&m, "Yrr", &dof, &k), VMM_ENOTFOUND); /* no delta: alone */
    }
}

/* The catalogue (30 Y/N monomials) is larger than one model (24): the AVMM keeps its own 24 and
 * cannot take a 25th (VMM_ERANGE, model unchanged, the host's message says why); a term list
 * naming an even term twice, or an even monomial not in the catalogue, gets the usual errors. */
static void test_even_limits(void **state)
{
    vmm_model m, before;
    vmm_err err = VMM_ERR_INIT;
    char nm[VMM_NAME_MAX];
    size_t i;
    (void)state;
    load_truth();
    assert_int_equal(vmm_model_init(&m, VMM_AVMM, &ship), VMM_OK);
    assert_int_equal(vmm_model_nterms(&m, VMM_DOF_N), VMM_MAX_TERMS);
    for (i = 0; i < 6; i++) { /* the AVMM's list has none of them */
        vmm_dof d;
        size_t k;
        snprintf(nm, sizeof nm, "N%s", even_names[i]);
        assert_int_equal(vmm_model_find_term(&m, nm, &d, &k), VMM_ENOTFOUND);
    }
    before = m;
    assert_int_equal(vmm_model_add_term(&m, &ship, "Nrr"), VMM_ERANGE);
    assert_int_equal(m.nYN, before.nYN);
    assert_int_equal(memcmp(m.tYN, before.tYN, sizeof m.tYN), 0);
    assert_int_equal(m.kind, VMM_AVMM);
    assert_int_equal(vmm_model_add_term(&m, &ship, "Nvvv"), VMM_OK); /* one of its own: still fine */
    assert_int_equal(vmm_model_add_term_list(&m, &ship, "Nrr", "option --add-terms", &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "option --add-terms: item 1: field 'Nrr': too many terms"));
    assert_non_null(strstr(err.msg, "at most 24"));
    /* a custom model takes all six, with Y partners */
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &ship), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&m, &ship, "Yvv Nvv Yrr Nrr Yvr Nvr Ndeltadelta Nvdelta Nrdelta",
                                             "option --terms", &err),
                     0);
    assert_int_equal(vmm_model_nterms(&m, VMM_DOF_N), 6);
    /* named twice */
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &ship), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&m, &ship, "Yv,Nv,Nrr,Nvv,Nrr", "option --terms", &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "item 5: field 'Nrr': duplicate term (first named as item 3)"));
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &ship), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&m, &ship, "Ndeltadelta,Nv,Ndeltadelta", "option --terms", &err),
                     -1);
    assert_non_null(strstr(err.msg, "item 3: field 'Ndeltadelta': duplicate term (first named as item 1)"));
    /* even monomials the catalogue does not hold, and misspellings */
    assert_int_equal(vmm_model_init(&m, VMM_CUSTOM, &ship), VMM_OK);
    assert_int_equal(vmm_model_add_term_list(&m, &ship, "Nv,Nrrrr", "option --terms", &err), -1);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "item 2: field 'Nrrrr': not in the catalogue of terms ("));
    assert_non_null(strstr(
        err.msg, " Yvv Yrr Yvr Ydeltadelta Yvdelta Yrdelta Ythrustv Ythrustr Yrudder and the same with N")); /* not cut */
    assert_int_equal(vmm_model_add_term_list(&m, &ship, "Nuvv", "option --terms", &err), -1);
    assert_non_null(strstr(err.msg, "field 'Nuvv': not in the catalogue"));
    assert_int_equal(vmm_model_add_term_list(&m, &ship, "Nrv", "option --terms", &err), -1);
    assert_non_null(strstr(err.msg, "field 'Nrv': unknown term"));
}

/* ---- identification: the wPCC truth plus Nrr, Nvv, Ndeltadelta ---- */

/* The sizes: in the 20/20 zigzags r' reaches about 0.4, v' 0.1, delta 0.35 rad, so each term
 * gives 1e-5..1e-4 of N' against Ndelta delta ~ 7e-4: the truth's mirror 20/20 zigzags differ
 * by 0.9 deg in the first overshoot and 2.0 deg in the second. */
#define T_NRR 6.0e-4
#define T_NVV -4.0e-3
#define T_NDD 1.0e-4

static void simulate(vmm_run *track, const vmm_model *model, vmm_manoeuvre_kind kind, double rudder,
                     double trigger, double duration)
{
    vmm_test_simulate(track, &ship, model, kind, rudder, trigger, duration, 0.01);
}

/* First and second overshoot [deg] of a zigzag of model. */
static void zigzag(double *os1, double *os2, const vmm_model *model, double rudder, double trigger)
{
    vmm_system sys;
    vmm_manoeuvre m;
    vmm_metrics met;
    vmm_err err = VMM_ERR_INIT;
    assert_int_equal(vmm_system_init(&sys, &ship, model, VMM_THRUST_GIVEN), VMM_OK);
    vmm_manoeuvre_default(&m, &ship);
    m.kind = VMM_MAN_ZIGZAG;
    m.rudder = rudder * DEG;
    m.trigger = trigger * DEG;
    if (vmm_predict_manoeuvre(&met, &sys, &m, NULL, NULL, &err)) fail_msg("%s", err.msg);
    *os1 = met.first_overshoot;
    *os2 = met.second_overshoot;
}

/* The second-overshoot difference of the mirror zigzags (starboard-first minus port-first, i.e.
 * rudder -A first minus +A first), and the first-overshoot one. */
static void mirror(double *d1, double *d2, const vmm_model *model, double a)
{
    double p1, p2, s1, s2;
    zigzag(&p1, &p2, model, a, a);
    zigzag(&s1, &s2, model, -a, a);
    print_message("    %2.0f/%2.0f: +first %6.3f / %6.3f   -first %6.3f / %6.3f\n", a, a, p1, p2, s1, s2);
    *d1 = s1 - p1;
    *d2 = s2 - p2;
}

static void identify(vmm_model *out, const char *terms, const vmm_run *const *rp, const char *const *names,
                     size_t n)
{
    vmm_identify_opts o;
    vmm_identify_result *res = malloc(sizeof *res);
    vmm_err err = VMM_ERR_INIT;
    assert_non_null(res);
    vmm_identify_opts_default(&o);
    o.kind = VMM_CUSTOM;
    o.free_terms = terms;
    vmm_identify_result_init(res);
    if (vmm_identify(res, &ship, rp, names, n, &o, &err)) fail_msg("%s", err.msg);
    *out = res->model;
    vmm_identify_result_free(res);
    free(res);
}

/* Noise-free mirror zigzags (10/10, 20/20 to both sides) and +-35 deg turns of the truth;
 * identified with the even terms they come back within 5 % and the model predicts the truth's
 * mirror differences; identified without them (the symmetric MAVMM) it predicts none. */
static void test_even_recovery(void **state)
{
    static const char *const mav = "Xu,Xuu,Xrr,Xvr,Xdeltadelta,Xthrust,Yv,Nv,Yr,Nr,Yu,Nu,Yur,Nur,Ndelta,"
                                   "Nthrustdelta,Ythrust,Nthrust,Nvvdelta";
    char terms[512];
    vmm_run tr[6];
    const vmm_run *rp[6];
    const char *names[6] = {"zigzag 10/10",  "zigzag -10/10", "zigzag 20/20",
                            "zigzag -20/20", "turn 35",       "turn -35"};
    vmm_model est, sym;
    double t1, t2, e1, e2, s1, s2;
    int i;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    snprintf(terms, sizeof terms, "%s,Nrr,Nvv,Ndeltadelta", mav);
    assert_int_equal(vmm_model_add_term(&truth, &ship, "Nrr"), VMM_OK);
    assert_int_equal(vmm_model_add_term(&truth, &ship, "Nvv"), VMM_OK);
    assert_int_equal(vmm_model_add_term(&truth, &ship, "Ndeltadelta"), VMM_OK);
    set_coef(&truth, "Nrr", T_NRR);
    set_coef(&truth, "Nvv", T_NVV);
    set_coef(&truth, "Ndeltadelta", T_NDD);
    assert_int_equal(vmm_model_apply_ties(&truth), VMM_OK); /* Ydeltadelta = Ndeltadelta / x_r' */
    assert_close(coef(&truth, "Ydeltadelta"), T_NDD / (ship.x_r / ship.L), 1e-12, 0);
    simulate(&tr[0], &truth, VMM_MAN_ZIGZAG, 10, 10, 0);
    simulate(&tr[1], &truth, VMM_MAN_ZIGZAG, -10, 10, 0);
    simulate(&tr[2], &truth, VMM_MAN_ZIGZAG, 20, 20, 0);
    simulate(&tr[3], &truth, VMM_MAN_ZIGZAG, -20, 20, 0);
    simulate(&tr[4], &truth, VMM_MAN_TURNING, 35, 0, 60);
    simulate(&tr[5], &truth, VMM_MAN_TURNING, -35, 0, 60);
    for (i = 0; i < 6; i++) rp[i] = &tr[i];
    identify(&est, terms, rp, names, 6);
    identify(&sym, mav, rp, names, 6);
    print_message("even recovery: Nrr %.6f (truth %.6f), Nvv %.6f (%.6f), Ndeltadelta %.6f (%.6f)\n",
                  coef(&est, "Nrr"), T_NRR, coef(&est, "Nvv"), T_NVV, coef(&est, "Ndeltadelta"), T_NDD);
    assert_close(coef(&est, "Nrr"), T_NRR, 0.05, 0);
    assert_close(coef(&est, "Nvv"), T_NVV, 0.05, 0);
    assert_close(coef(&est, "Ndeltadelta"), T_NDD, 0.05, 0);
    assert_close(coef(&est, "Nr"), coef(&truth, "Nr"), 0.05, 0); /* the established terms stay */
    assert_close(coef(&est, "Ndelta"), coef(&truth, "Ndelta"), 0.05, 0);
    {
        double ds1, ds2;
        print_message("  truth\n");
        mirror(&t1, &t2, &truth, 20);
        print_message("  identified with the even terms\n");
        mirror(&e1, &e2, &est, 20);
        print_message("  identified without them\n");
        mirror(&s1, &s2, &sym, 20);
        print_message("  20/20 mirror difference (-first minus +first) 1st / 2nd [deg]: truth %.3f / %.3f, "
                      "even %.3f / %.3f, symmetric %.3f / %.3f\n",
                      t1, t2, e1, e2, s1, s2);
        assert_true(fabs(t2) > 0.5);              /* the truth's asymmetry is visible */
        assert_true(fabs(t2) > 1.5 * fabs(t1));   /* and grows with the motion */
        assert_close(e2, t2, 0, 0.05 * fabs(t2)); /* the even model reproduces it */
        assert_close(e1, t1, 0, 0.05 * fabs(t2));
        /* without them (the constant terms Yu Nu Nthrust... are all the asymmetry it has) the
           model misses it many times worse */
        assert_true(fabs(s2 - t2) > 0.5 && fabs(s2 - t2) > 20 * fabs(e2 - t2));
        print_message("  truth 10/10\n");
        mirror(&ds1, &ds2, &truth, 10);
        print_message("  even 10/10\n");
        mirror(&e1, &e2, &est, 10);
        assert_close(e2, ds2, 0, 0.1 * fabs(t2) + 0.05);
    }
    for (i = 0; i < 6; i++) vmm_run_free(&tr[i]);
    load_truth();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_even_catalogue),
        cmocka_unit_test(test_even_limits),
        cmocka_unit_test(test_even_recovery),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
