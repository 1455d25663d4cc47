/* The identification's regression as map and reduce (vmm/host/partial.h) against the one-shot
 * vmm_identify_regress on the same smoothed runs: the runs added in order give the same
 * numbers, merged per-run partials the same up to rounding, and dropping a collinear feature
 * from the merged normal equations the same as re-accumulating without it. */
#include "testutil.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "vmm/host/identify.h"
#include "vmm/host/partial.h"

#include "wpcc_truth.h"

static const char *const wpcc_runs[] = {"data/wpcc_sim/zigzag_10_10.csv", "data/wpcc_sim/zigzag_-20_20.csv",
                                        "data/wpcc_sim/pullout_20.csv"};
#define NRUNS 3

/* Every coefficient of a against b: exactly (rel = 0) or to rel. */
static void same_model(const vmm_model *a, const vmm_model *b, double rel)
{
    int d;
    size_t k;
    for (d = 0; d < 3; d++)
        for (k = 0; k < vmm_model_nterms(a, (vmm_dof)d); k++) {
            double x = (double)vmm_model_coef_c(a, (vmm_dof)d)[k],
                   y = (double)vmm_model_coef_c(b, (vmm_dof)d)[k];
            if (rel == 0) assert_true(x == y);
            else assert_close(x, y, rel, 1e-300);
        }
}

static void test_wpcc_runs(void **state)
{
    vmm_smoothed_run data[NRUNS];
    vmm_run run;
    vmm_system sys;
    vmm_identify_opts o;
    vmm_model brix, ref, got, got2;
    vmm_lsq_result reg[3], reg2[3];
    vmm_partial_setup *s = malloc(sizeof *s), *s2 = malloc(sizeof *s2);
    vmm_partial *chain = malloc(sizeof *chain), *tree = malloc(sizeof *tree), *one = malloc(sizeof *one);
    vmm_partial_resid res, q;
    vmm_err err = VMM_ERR_INIT;
    double r2[3], r2ref[3];
    size_t i, nsamples, nslow;
    int d;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    assert_non_null(s && s2 && chain && tree && one);
    vmm_identify_opts_default(&o);
    assert_int_equal(vmm_brix(&brix, &ship, VMM_XUDOT_PUBLISHED), VMM_OK);
    assert_int_equal(vmm_system_init(&sys, &ship, &brix, VMM_THRUST_GIVEN), VMM_OK);
    for (i = 0; i < NRUNS; i++) {
        vmm_run_init(&run);
        if (vmm_run_read(&run, wpcc_runs[i], &err)) fail_msg("%s", err.msg);
        if (vmm_smoothed_run_filter(&data[i], &run, wpcc_runs[i], &sys, &o.first, o.trim, o.acc_span, 1,
                                    &err))
            fail_msg("%s", err.msg);
        vmm_run_free(&run);
    }
    if (vmm_identify_regress(&ref, reg, r2ref, &nsamples, &nslow, &ship, VMM_MAVMM, &brix, VMM_THRUST_GIVEN,
                             data, NRUNS, 0, 0, NULL, 0, &err))
        fail_msg("%s", err.msg);
    /* the runs added in order onto one partial: the same additions */
    if (vmm_partial_setup_init(s, &ship, VMM_MAVMM, &brix, VMM_THRUST_GIVEN, &err)) fail_msg("%s", err.msg);
    vmm_partial_init(chain, s);
    vmm_partial_resid_init(&res);
    for (i = 0; i < NRUNS; i++) assert_int_equal(vmm_partial_add_run(chain, s, &data[i], &err), 0);
    assert_int_equal(chain->nused, nsamples);
    assert_int_equal(chain->nruns, NRUNS);
    assert_int_equal(vmm_partial_solve(&got, reg2, s, chain, 0, 0, &err), 0);
    for (i = 0; i < NRUNS; i++) assert_int_equal(vmm_partial_add_residuals(&res, s, &got, &data[i], &err), 0);
    assert_int_equal(vmm_partial_finish(&got, reg2, r2, s, chain, &res, &err), 0);
    same_model(&got, &ref, 0);
    for (d = 0; d < 3; d++) {
        size_t k;
        for (k = 0; k < vmm_model_nterms(&ref, (vmm_dof)d); k++)
            assert_close(vmm_model_se_c(&got, (vmm_dof)d)[k], vmm_model_se_c(&ref, (vmm_dof)d)[k], 1e-13,
                         1e-300);
        assert_close(r2[d], r2ref[d], 1e-12, 0); /* R^2: a ratio of sums formed in another order */
    }
    /* per-run partials merged in a different grouping: equal up to the rounding of the sums */
    vmm_partial_init(tree, s);
    vmm_partial_resid_init(&res);
    for (i = NRUNS; i-- > 0;) {
        vmm_partial_init(one, s);
        assert_int_equal(vmm_partial_add_run(one, s, &data[i], &err), 0);
        assert_int_equal(vmm_partial_merge(tree, one, &err), 0);
        vmm_partial_resid_init(&q);
        assert_int_equal(vmm_partial_add_residuals(&q, s, &got, &data[i], &err), 0);
        vmm_partial_resid_merge(&res, &q);
    }
    assert_int_equal(tree->nused, nsamples);
    assert_int_equal(vmm_partial_solve(&got2, reg2, s, tree, 0, 0, &err), 0);
    same_model(&got2, &ref, 1e-6);
    /* partials of another template do not merge */
    if (vmm_partial_setup_init(s2, &ship, VMM_AVMM, &brix, VMM_THRUST_GIVEN, &err)) fail_msg("%s", err.msg);
    vmm_partial_init(one, s2);
    assert_int_equal(vmm_partial_merge(tree, one, &err), -1);
    assert_non_null(strstr(err.msg, "different models"));
    for (i = 0; i < NRUNS; i++) vmm_smoothed_run_free(&data[i]);
    free(s);
    free(s2);
    free(chain);
    free(tree);
    free(one);
}

/* A rudder that follows the yaw rate (delta = -2 r'): Ndelta duplicates Nr. With
 * drop_collinear the solve removes the failing feature from the normal equations; the
 * reference re-accumulates the samples without it (vmm_identify_regress). */
static void test_drop_collinear(void **state)
{
    vmm_smoothed_run data;
    vmm_model brix, ref, got;
    vmm_lsq_result reg[3];
    vmm_partial_setup *s = malloc(sizeof *s);
    vmm_partial *p = malloc(sizeof *p);
    vmm_err err = VMM_ERR_INIT;
    char note[256];
    size_t i, n = 500;
    (void)state;
    NEED_DOUBLE();
    load_truth();
    assert_non_null(s && p);
    assert_int_equal(vmm_brix(&brix, &ship, VMM_XUDOT_PUBLISHED), VMM_OK);
    memset(&data, 0, sizeof data);
    data.n = n;
    data.name = "autopilot run";
    data.t = calloc(n, sizeof *data.t);
    data.x = calloc(n * VMM_NX, sizeof *data.x);
    data.acc = calloc(n * VMM_NV, sizeof *data.acc);
    data.c = calloc(n, sizeof *data.c);
    for (i = 0; i < n; i++) {
        double t = 0.1 * (double)i, u = 0.9 + 0.05 * sin(0.1 * t), v = 0.03 * sin(0.3 * t),
               r = 0.05 * cos(0.2 * t);
        data.t[i] = t;
        VMM_STATE_AT(data.x, i)[VMM_U] = u;
        VMM_STATE_AT(data.x, i)[VMM_V] = v;
        VMM_STATE_AT(data.x, i)[VMM_R] = r;
        VMM_ACC_AT(data.acc, i)[0] = 0.001 * cos(t);
        VMM_ACC_AT(data.acc, i)[1] = 0.002 * sin(0.7 * t);
        VMM_ACC_AT(data.acc, i)[2] = 0.001 * sin(1.3 * t);
        data.c[i].delta = -2.0 * r * ship.L / sqrt(u * u + v * v);
        data.c[i].thrust = 10;
    }
    if (vmm_identify_regress(&ref, reg, NULL, NULL, NULL, &ship, VMM_LVMM, &brix, VMM_THRUST_GIVEN, &data, 1,
                             0, 1, note, sizeof note, &err))
        fail_msg("%s", err.msg);
    if (vmm_partial_setup_init(s, &ship, VMM_LVMM, &brix, VMM_THRUST_GIVEN, &err)) fail_msg("%s", err.msg);
    vmm_partial_init(p, s);
    assert_int_equal(vmm_partial_add_run(p, s, &data, &err), 0);
    /* without dropping: the error names the pair */
    {
        vmm_partial_setup *s1 = malloc(sizeof *s1);
        vmm_partial *p1 = malloc(sizeof *p1);
        assert_non_null(s1 && p1);
        *s1 = *s;
        *p1 = *p;
        assert_int_equal(vmm_partial_solve(&got, reg, s1, p1, 0, 0, &err), -1);
        assert_non_null(strstr(err.msg, "'Ndelta'"));
        assert_non_null(strstr(err.msg, "'Nr'"));
        free(s1);
        free(p1);
    }
    assert_int_equal(vmm_partial_solve(&got, reg, s, p, 0, 1, &err), 0);
    assert_string_equal(s->dropped, note);
    assert_true(strlen(note) > 0);
    same_model(&got, &ref, 0);
    vmm_smoothed_run_free(&data);
    free(s);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wpcc_runs),
        cmocka_unit_test(test_drop_collinear),
    };
    return cmocka_run_group_tests_name("partial", tests, NULL, NULL);
}
