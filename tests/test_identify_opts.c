/* test_identify_opts: vmm_identify_opts_check, the library's own check of the identify options.
 *  - the defaults, and the defaults with each covariance preset, pass;
 *  - every number field: its bounds and a value just inside pass, a value just outside, NaN,
 *    +inf and -inf fail with -1 and a message naming the field (the sentinels, e.g.
 *    captive_weight <= 0 and oem_stability_min NaN, pass); every enumeration and flag: its
 *    values pass, one below and one above fail naming it; the filter settings of both passes
 *    named as first.NAME / later.NAME; kind custom without free_terms, filter_kind custom
 *    without kind custom;
 *  - vmm_identify and vmm_select refuse bad options first (before looking at their runs: the
 *    message is the check's, with no runs given at all);
 *  - the command line's ranges are the library's: for every ranged option of vmm identify and
 *    vmm cv (and vmm select's --passes), the value at each end of its table's range is accepted by the table and by the
 *    library (the command goes on to its files: exit 1 on a missing ship, never the library's
 *    message), a value just outside is refused by the table (exit 2 naming the option) and by
 *    the library unless it is the field's sentinel; the gaps the tables cannot state
 *    (--oem-segment 0 < T < 1, --oem-stability-min +-1) are refused by both. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"
#include "vmm/host/identify.h"
#include "vmm/host/select.h"
#include "vmm/host/captive.h"

static char out[1 << 16];
static const char *tmp;

/* o.field = v for the fields of the tables below (numbers as double, the others cast). */
static void set_field(vmm_identify_opts *o, const char *f, double v)
{
    if (!strcmp(f, "trim")) o->trim = v;
    else if (!strcmp(f, "acc_span")) o->acc_span = v;
    else if (!strcmp(f, "rudder_delay")) o->rudder_delay = v;
    else if (!strcmp(f, "rank_tol")) o->rank_tol = v;
    else if (!strcmp(f, "captive_weight")) o->captive_weight = v;
    else if (!strcmp(f, "oem_prior_weight")) o->oem_prior_weight = v;
    else if (!strcmp(f, "oem_segment")) o->oem_segment = v;
    else if (!strcmp(f, "oem_step")) o->oem_step = v;
    else if (!strcmp(f, "oem_psi_weight")) o->oem_psi_weight = v;
    else if (!strcmp(f, "oem_r_weight")) o->oem_r_weight = v;
    else if (!strcmp(f, "oem_captive_weight")) o->oem_captive_weight = v;
    else if (!strcmp(f, "oem_stability_min")) o->oem_stability_min = v;
    else if (!strcmp(f, "oem_stability_sigma")) o->oem_stability_sigma = v;
    else if (!strcmp(f, "passes")) o->passes = (int)v;
    else if (!strcmp(f, "oem_max_iter")) o->oem_max_iter = (int)v;
    else if (!strcmp(f, "oem_threads")) o->oem_threads = (int)v;
    else if (!strcmp(f, "kind")) o->kind = (vmm_model_kind)(int)v;
    else if (!strcmp(f, "filter_kind")) o->filter_kind = (vmm_model_kind)(int)v;
    else if (!strcmp(f, "xudot_sign")) o->xudot_sign = (vmm_xudot_sign)(int)v;
    else if (!strcmp(f, "thrust_source")) o->thrust_source = (vmm_thrust_source)(int)v;
    else if (!strcmp(f, "captive_thrust")) o->captive_thrust = (int)v;
    else if (!strcmp(f, "run_weight")) o->run_weight = (int)v;
    else if (!strcmp(f, "oem_run_weight")) o->oem_run_weight = (int)v;
    else if (!strcmp(f, "progress")) o->progress = (int)v;
    else if (!strcmp(f, "drop_collinear")) o->drop_collinear = (int)v;
    else if (!strcmp(f, "output_error")) o->output_error = (int)v;
    else if (!strcmp(f, "oem_captive")) o->oem_captive = (int)v;
    else if (!strcmp(f, "oem_free_masses")) o->oem_free_masses = (unsigned)v;
    else fail_msg("set_field: no field '%s'", f);
}

/* The defaults with field = v: 0 when the check passes, else -1 with the message naming field. */
static int check_one(const char *field, double v)
{
    vmm_identify_opts o;
    vmm_err err = VMM_ERR_INIT;
    char want[80];
    int rc;
    vmm_identify_opts_default(&o);
    set_field(&o, field, v);
    rc = vmm_identify_opts_check(&o, &err);
    if (rc == 0) return 0;
    assert_int_equal(rc, -1);
    snprintf(want, sizeof want, "field '%s': ", field);
    if (strncmp(err.msg, want, strlen(want)))
        fail_msg("%s = %.17g: the message does not start with \"%s\": %s", field, v, want, err.msg);
    return -1;
}

static void expect_ok(const char *field, double v)
{
    if (check_one(field, v)) fail_msg("%s = %.17g: refused, expected accepted", field, v);
}

static void expect_bad(const char *field, double v)
{
    if (!check_one(field, v)) fail_msg("%s = %.17g: accepted, expected refused", field, v);
}

/* A value just below lo / above hi (relative 1e-9, absolute 1e-9 at 0). */
static double below(double lo)
{
    return lo == 0 ? -1e-9 : lo - fabs(lo) * 1e-9;
}
static double above(double hi)
{
    return hi == 0 ? 1e-9 : hi + fabs(hi) * 1e-9;
}

static void test_defaults_and_presets_pass(void **s)
{
    static const char *const presets[] = {"wide", "refine", "wpcc", "kvlcc2"};
    vmm_identify_opts o;
    vmm_err err = VMM_ERR_INIT;
    size_t i;
    (void)s;
    vmm_identify_opts_default(&o);
    assert_int_equal(vmm_identify_opts_check(&o, &err), 0);
    for (i = 0; i < sizeof presets / sizeof presets[0]; i++) {
        vmm_identify_opts_default(&o);
        assert_int_equal(vmm_identify_opts_ship_preset(&o, presets[i], &err), 0);
        assert_int_equal(vmm_identify_opts_check(&o, &err), 0);
    }
    /* the sentinels of the defaults and their alternatives */
    vmm_identify_opts_default(&o);
    assert_true(isnan(o.oem_stability_min) && isnan(o.oem_captive_weight));
    assert_true(o.captive_weight == 0 && o.oem_threads == 0 && o.rank_tol == 0);
    o.captive_weight = -3;
    o.oem_threads = -1;
    o.rank_tol = -1;
    o.kind = VMM_CUSTOM;
    o.filter_kind = VMM_CUSTOM;
    o.free_terms = "Xu,Yv,Nr";
    assert_int_equal(vmm_identify_opts_check(&o, &err), 0);
}

/* The number fields: range [lo, hi] of the library (the tables' constants). */
typedef struct {
    const char *field;
    double lo, hi;
} real_range;

static void test_real_fields(void **s)
{
    static const real_range r[] = {
        {"trim", 0, VMM_IDENTIFY_TRIM_MAX},
        {"acc_span", 0, VMM_IDENTIFY_ACC_SPAN_MAX},
        {"rudder_delay", 0, VMM_IDENTIFY_RUDDER_DELAY_MAX},
        {"oem_prior_weight", 0, VMM_IDENTIFY_OEM_PRIOR_WEIGHT_MAX},
        {"oem_segment", VMM_IDENTIFY_OEM_SEGMENT_MIN, VMM_IDENTIFY_OEM_SEGMENT_MAX},
        {"oem_step", 0, VMM_IDENTIFY_OEM_STEP_MAX},
        {"oem_psi_weight", VMM_IDENTIFY_OEM_PSI_WEIGHT_MIN, VMM_IDENTIFY_OEM_PSI_WEIGHT_MAX},
        {"oem_r_weight", 0, VMM_IDENTIFY_OEM_R_WEIGHT_MAX},
        {"oem_stability_sigma", VMM_IDENTIFY_OEM_STABILITY_SIGMA_MIN, VMM_IDENTIFY_OEM_STABILITY_SIGMA_MAX},
        {"captive_weight", VMM_IDENTIFY_CAPTIVE_WEIGHT_MIN, VMM_IDENTIFY_CAPTIVE_WEIGHT_MAX},
        {"oem_captive_weight", VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MIN, VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MAX},
    };
    size_t i;
    (void)s;
    for (i = 0; i < sizeof r / sizeof r[0]; i++) {
        const char *f = r[i].field;
        expect_ok(f, r[i].lo);
        expect_ok(f, r[i].hi);
        expect_ok(f, r[i].lo + (r[i].hi - r[i].lo) * 1e-9 + (r[i].lo == 0 ? 1e-9 : 0)); /* just inside */
        expect_ok(f, r[i].hi - fabs(r[i].hi) * 1e-9);
        expect_bad(f, above(r[i].hi));
        expect_bad(f, INFINITY);
        expect_bad(f, -INFINITY);
        if (!strcmp(f, "oem_captive_weight")) {
            expect_ok(f, NAN); /* the default: the regression's weights */
        } else {
            expect_bad(f, NAN);
        }
        if (!strcmp(f, "captive_weight")) { /* <= 0: from the residual variances; (0, lo) refused */
            expect_ok(f, 0);
            expect_ok(f, -1);
            expect_bad(f, below(r[i].lo));
        } else if (!strcmp(f, "oem_segment")) { /* 0: whole runs; (0, 1) refused */
            expect_ok(f, 0);
            expect_bad(f, below(r[i].lo));
            expect_bad(f, 0.5);
            expect_bad(f, -1e-9);
        } else {
            expect_bad(f, below(r[i].lo));
        }
    }
    /* oem_stability_min: NaN (none) or -1 < C < 1 */
    expect_ok("oem_stability_min", NAN);
    expect_ok("oem_stability_min", 0);
    expect_ok("oem_stability_min", 1 - 1e-9);
    expect_ok("oem_stability_min", -1 + 1e-9);
    expect_bad("oem_stability_min", 1);
    expect_bad("oem_stability_min", -1);
    expect_bad("oem_stability_min", INFINITY);
    expect_bad("oem_stability_min", -INFINITY);
    /* rank_tol: any finite value (<= 0: the default) */
    expect_ok("rank_tol", 1e-10);
    expect_ok("rank_tol", -1);
    expect_bad("rank_tol", NAN);
    expect_bad("rank_tol", INFINITY);
    expect_bad("rank_tol", -INFINITY);
}

typedef struct {
    const char *field;
    long lo, hi;
} int_range;

static void test_int_fields(void **s)
{
    static const int_range r[] = {
        {"passes", 1, VMM_IDENTIFY_PASSES_MAX},
        {"oem_max_iter", 1, VMM_IDENTIFY_OEM_ITER_MAX},
        {"kind", VMM_LVMM, VMM_MAVMM}, /* custom: below, it needs free_terms */
        {"filter_kind", VMM_LVMM, VMM_MAVMM},
        {"xudot_sign", VMM_XUDOT_PUBLISHED, VMM_XUDOT_PHYSICAL},
        {"thrust_source", VMM_THRUST_GIVEN, VMM_THRUST_FROM_REV},
        {"captive_thrust", VMM_CAPTIVE_THRUST_AUTO, VMM_CAPTIVE_THRUST_MEASURED},
        {"run_weight", VMM_OEM_RUN_WEIGHT_SAMPLES, VMM_OEM_RUN_WEIGHT_EQUAL},
        {"oem_run_weight", VMM_OEM_RUN_WEIGHT_SAMPLES, VMM_OEM_RUN_WEIGHT_EQUAL},
        {"progress", 0, 1},
        {"drop_collinear", 0, 1},
        {"output_error", 0, 1},
        {"oem_captive", 0, 1},
        {"oem_free_masses", 0, (1L << VMM_N_ADDED_MASS) - 1},
    };
    size_t i;
    long v;
    (void)s;
    for (i = 0; i < sizeof r / sizeof r[0]; i++) {
        for (v = r[i].lo; v <= r[i].hi; v++) expect_ok(r[i].field, (double)v);
        if (strcmp(r[i].field, "oem_free_masses")) expect_bad(r[i].field, (double)(r[i].lo - 1));
        if (strcmp(r[i].field, "kind"))
            expect_bad(r[i].field, (double)(r[i].hi + 1)); /* kind custom: below */
    }
    expect_bad("kind", VMM_CUSTOM + 1);
    expect_bad("filter_kind", VMM_CUSTOM + 1);
    expect_bad("oem_free_masses", 0x80000000u);
    /* the tie Yrdot=Nvdot: with both its masses only */
    expect_ok("oem_free_masses", VMM_OEM_TIE_YRDOT_NVDOT | VMM_OEM_MASSES_YRDOT_NVDOT);
    expect_ok("oem_free_masses", VMM_OEM_TIE_YRDOT_NVDOT | 0x1fu);                  /* all five */
    expect_bad("oem_free_masses", VMM_OEM_TIE_YRDOT_NVDOT | (1u << 2) | (1u << 4)); /* Nvdot held */
    expect_bad("oem_free_masses", VMM_OEM_TIE_YRDOT_NVDOT << 1);
    /* oem_threads: at most the table's 256; <= 0 the online processors */
    expect_ok("oem_threads", VMM_IDENTIFY_THREADS_MAX);
    expect_ok("oem_threads", 1);
    expect_ok("oem_threads", 0);
    expect_ok("oem_threads", -5);
    expect_bad("oem_threads", VMM_IDENTIFY_THREADS_MAX + 1);
}

static void expect_msg(const vmm_identify_opts *o, const char *start)
{
    vmm_err err = VMM_ERR_INIT;
    assert_int_equal(vmm_identify_opts_check(o, &err), -1);
    if (strncmp(err.msg, start, strlen(start))) fail_msg("expected \"%s...\", got: %s", start, err.msg);
}

static void test_filter_settings_and_kinds(void **s)
{
    vmm_identify_opts o;
    (void)s;
    vmm_identify_opts_default(&o);
    o.later.q_u = -1;
    expect_msg(&o, "field 'later.q_u': ");
    vmm_identify_opts_default(&o);
    o.first.e_pos = NAN;
    expect_msg(&o, "field 'first.e_pos': ");
    vmm_identify_opts_default(&o);
    o.first.n_init = 0;
    expect_msg(&o, "field 'first.n_init': ");
    vmm_identify_opts_default(&o);
    o.later.p0 = (vmm_p0_mode)2;
    expect_msg(&o, "field 'later.p0': 2");
    vmm_identify_opts_default(&o);
    o.later.p0 = VMM_P0_METHOD;
    {
        vmm_err err = VMM_ERR_INIT;
        assert_int_equal(vmm_identify_opts_check(&o, &err), 0);
    }
    vmm_identify_opts_default(&o);
    o.kind = VMM_CUSTOM;
    expect_msg(&o, "field 'free_terms': ");
    vmm_identify_opts_default(&o);
    o.filter_kind = VMM_CUSTOM;
    expect_msg(&o, "field 'filter_kind': ");
    /* the text: value and range */
    vmm_identify_opts_default(&o);
    o.trim = NAN;
    expect_msg(&o, "field 'trim': nan: must be a number 0..1e+06");
    vmm_identify_opts_default(&o);
    o.acc_span = -0.1;
    expect_msg(&o, "field 'acc_span': -0.1: must be a number 0..1e+06");
    vmm_identify_opts_default(&o);
    o.oem_max_iter = -1;
    expect_msg(&o, "field 'oem_max_iter': -1: must be a whole number 1..1000");
}

/* vmm_identify and vmm_select: the check first, before the runs (here: none at all). */
static void test_entry_points_check_first(void **s)
{
    vmm_identify_opts o;
    vmm_select_opts so;
    vmm_identify_result res;
    vmm_ship ship;
    vmm_err err = VMM_ERR_INIT;
    (void)s;
    memset(&ship, 0, sizeof ship);
    vmm_identify_result_init(&res);
    vmm_identify_opts_default(&o);
    assert_int_equal(vmm_identify(&res, &ship, NULL, NULL, 0, &o, &err), -1);
    assert_string_equal(err.msg, "no runs given"); /* good options: the next check speaks */
    o.trim = NAN;
    assert_int_equal(vmm_identify(&res, &ship, NULL, NULL, 0, &o, &err), -1);
    assert_non_null(strstr(err.msg, "field 'trim': nan"));
    o.trim = 1;
    o.passes = 0;
    assert_int_equal(vmm_identify(&res, &ship, NULL, NULL, 0, &o, &err), -1);
    assert_non_null(strstr(err.msg, "field 'passes': 0"));
    vmm_identify_result_free(&res);

    memset(&so, 0, sizeof so);
    vmm_identify_opts_default(&so.ident);
    so.ident.oem_max_iter = -1;
    assert_int_equal(vmm_select(&ship, NULL, NULL, 0, &so, &err), -1);
    assert_non_null(strstr(err.msg, "field 'oem_max_iter': -1"));
    so.ident.oem_max_iter = 40;
    so.ident.kind = VMM_CUSTOM; /* overridden per candidate: not the check's concern */
    assert_int_equal(vmm_select(&ship, NULL, NULL, 0, &so, &err), -1);
    assert_non_null(strstr(err.msg, "at least 3"));
}

/* A ranged option of the command lines and the field it sets. */
typedef struct {
    const char *opt, *field;
    double lo, hi;
    int whole;           /* an integer option */
    int lib_below_ok;    /* the value just below lo is the field's sentinel (the library takes it) */
    const char *context; /* the companions the option needs */
} cli_range;

static const cli_range cli[] = {
    {"--passes", "passes", 1, VMM_IDENTIFY_PASSES_MAX, 1, 0, ""},
    {"--trim", "trim", 0, VMM_IDENTIFY_TRIM_MAX, 0, 0, ""},
    {"--acc-span", "acc_span", 0, VMM_IDENTIFY_ACC_SPAN_MAX, 0, 0, ""},
    {"--rudder-delay", "rudder_delay", 0, VMM_IDENTIFY_RUDDER_DELAY_MAX, 0, 0, ""},
    {"--captive-weight", "captive_weight", VMM_IDENTIFY_CAPTIVE_WEIGHT_MIN, VMM_IDENTIFY_CAPTIVE_WEIGHT_MAX,
     0, 0, "--captive missing_captive.csv"},
    {"--threads", "oem_threads", 1, VMM_IDENTIFY_THREADS_MAX, 1, 1, ""},
    {"--oem-iterations", "oem_max_iter", 1, VMM_IDENTIFY_OEM_ITER_MAX, 1, 0, "--output-error"},
    {"--oem-prior-weight", "oem_prior_weight", 0, VMM_IDENTIFY_OEM_PRIOR_WEIGHT_MAX, 0, 0, "--output-error"},
    {"--oem-segment", "oem_segment", 0, VMM_IDENTIFY_OEM_SEGMENT_MAX, 0, 0, "--output-error"},
    {"--oem-step", "oem_step", 0, VMM_IDENTIFY_OEM_STEP_MAX, 0, 0, "--output-error"},
    {"--oem-psi-weight", "oem_psi_weight", VMM_IDENTIFY_OEM_PSI_WEIGHT_MIN, VMM_IDENTIFY_OEM_PSI_WEIGHT_MAX,
     0, 0, "--output-error"},
    {"--oem-r-weight", "oem_r_weight", 0, VMM_IDENTIFY_OEM_R_WEIGHT_MAX, 0, 0, "--output-error"},
    {"--oem-captive-weight", "oem_captive_weight", VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MIN,
     VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MAX, 0, 0, "--output-error --captive missing_captive.csv"},
    {"--oem-stability-sigma", "oem_stability_sigma", VMM_IDENTIFY_OEM_STABILITY_SIGMA_MIN,
     VMM_IDENTIFY_OEM_STABILITY_SIGMA_MAX, 0, 0, "--output-error --oem-stability-min 0"},
};
#define NCLI (sizeof cli / sizeof cli[0])

/* `vmm CMD ... OPT VALUE ...` with a missing ship: its exit status (1: the options passed, both
 * the table's and the library's check; 2: refused, the message naming opt, never the library's
 * "field '...'"). */
static int cli_status(const char *cmd, const char *opt, const char *value, const char *context)
{
    int rc;
    if (!strcmp(cmd, "select"))
        rc = vmm_test_run(out, sizeof out,
                          "%s select --ship %s/missing.ship %s %s %s %s/a.csv %s/b.csv %s/c.csv",
                          vmm_test_prog(), tmp, context, opt, value, tmp, tmp, tmp);
    else if (!strcmp(cmd, "identify"))
        rc = vmm_test_run(out, sizeof out, "%s identify --ship %s/missing.ship %s %s %s %s/a.csv --out %s/P",
                          vmm_test_prog(), tmp, context, opt, value, tmp, tmp);
    else
        rc = vmm_test_run(out, sizeof out, "%s cv --ship %s/missing.ship %s %s %s %s/a.csv %s/b.csv",
                          vmm_test_prog(), tmp, context, opt, value, tmp, tmp);
    if (strstr(out, "field '"))
        fail_msg("vmm %s %s %s: the library's check was hit:\n%s", cmd, opt, value, out);
    if (rc == 1 && !strstr(out, "missing.ship"))
        fail_msg("vmm %s %s %s: exit 1 not at the ship:\n%s", cmd, opt, value, out);
    if (rc == 2 && !strstr(out, opt))
        fail_msg("vmm %s %s %s: exit 2 not naming %s:\n%s", cmd, opt, value, opt, out);
    if (rc != 1 && rc != 2) fail_msg("vmm %s %s %s: exit %d:\n%s", cmd, opt, value, rc, out);
    return rc;
}

/* The command line accepts v (exit 1 at the missing ship) iff accept; the library agrees (or,
 * lib_ok set, accepts a sentinel the command line does not offer). */
static void agree(const char *cmd, const cli_range *c, double v, int accept, int lib_ok)
{
    char val[40];
    int lib;
    if (c->whole) snprintf(val, sizeof val, "%.0f", v);
    else snprintf(val, sizeof val, "%.17g", v);
    if ((cli_status(cmd, c->opt, val, c->context) == 1) != accept)
        fail_msg("vmm %s %s %s: %s by the command line, expected %s", cmd, c->opt, val,
                 accept ? "refused" : "accepted", accept ? "accepted" : "refused");
    lib = check_one(c->field, v) == 0;
    if (lib != (accept || lib_ok))
        fail_msg("%s = %s (%s): %s by the library", c->field, val, c->opt, lib ? "accepted" : "refused");
}

/* The --terms selection, one function for the library and the CLI: the named terms kept, the
   others not; an unknown, a duplicate, a too long name, an empty list and an equation left without
   a free term each named in the message. */
static void test_term_selection(void **s)
{
    vmm_ship ship;
    vmm_model m;
    vmm_err err = VMM_ERR_INIT;
    unsigned char keep[3][VMM_MAX_TERMS];
    vmm_dof d;
    size_t k, n = 0;
    int i;
    (void)s;
    assert_int_equal(vmm_ship_read(&ship, "data/wpcc.ship", &err), 0);
    assert_int_equal(vmm_model_init(&m, VMM_MAVMM, &ship), VMM_OK);
    assert_int_equal(vmm_identify_term_selection(keep, &m, "Xu,Yv\tNv Nr", "t", NULL, &err), 0);
    for (i = 0; i < 3; i++)
        for (k = 0; k < VMM_MAX_TERMS; k++) n += keep[i][k];
    assert_int_equal(n, 4);
    assert_int_equal(vmm_model_find_term(&m, "Nr", &d, &k), VMM_OK);
    assert_int_equal(keep[d][k], 1);
    assert_int_equal(vmm_model_find_term(&m, "Yr", &d, &k), VMM_OK);
    assert_int_equal(keep[d][k], 0);
    assert_int_equal(vmm_identify_term_selection(keep, &m, "Xu Yfoo", "t", NULL, &err), -1);
    assert_non_null(strstr(err.msg, "t: item 2: field 'Yfoo': not a term of the mavmm"));
    assert_int_equal(vmm_identify_term_selection(keep, &m, "Xu Yv Nv Xu", "t", "mavmm with x", &err), -1);
    assert_non_null(strstr(err.msg, "t: item 4: field 'Xu': duplicate term"));
    assert_int_equal(vmm_identify_term_selection(keep, &m, " ,, ", "t", NULL, &err), -1);
    assert_non_null(strstr(err.msg, "t: no term named"));
    assert_int_equal(vmm_identify_term_selection(keep, &m, "Xu Nv Nr", "t", "mavmm with x", &err), -1);
    assert_non_null(strstr(err.msg, "t: no free Y term of the mavmm with x named"));
    assert_int_equal(vmm_identify_term_selection(
                         keep, &m, "Xu Yvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvvv", "t",
                         NULL, &err),
                     -1);
    assert_non_null(strstr(err.msg, "(too long)"));
    /* the too long item alone, not the items after it (it showed 40 characters from its start:
       "field 'Yvvvvvvvvvvvvvvvvvvvvvvvvv,Nv,Nr...'") */
    assert_int_equal(
        vmm_identify_term_selection(keep, &m, "Xu Yvvvvvvvvvvvvvvvvvvvvvvvvv,Nv,Nr", "t", NULL, &err), -1);
    assert_non_null(
        strstr(err.msg, "t: item 2: field 'Yvvvvvvvvvvvvvvvvvvvvvvvvv': not a term of the mavmm"));
}

static void test_cli_ranges_are_the_library_s(void **s)
{
    static const char *const cmds[] = {"identify", "cv"};
    size_t i, k;
    (void)s;
    for (k = 0; k < 2; k++) {
        for (i = 0; i < NCLI; i++) {
            const cli_range *c = &cli[i];
            agree(cmds[k], c, c->lo, 1, 0);
            agree(cmds[k], c, c->hi, 1, 0);
            agree(cmds[k], c, c->whole ? c->hi + 1 : above(c->hi), 0, 0);
            agree(cmds[k], c, c->whole ? c->lo - 1 : below(c->lo), 0, c->lib_below_ok);
            assert_int_equal(cli_status(cmds[k], c->opt, "nan", c->context), 2);
            assert_int_equal(cli_status(cmds[k], c->opt, "inf", c->context), 2);
        }
        /* the gaps an inclusive range cannot state: refused by both */
        {
            static const cli_range seg = {"--oem-segment", "oem_segment", 0, 0, 0, 0, "--output-error"};
            static const cli_range stab = {"--oem-stability-min", "oem_stability_min", 0, 0, 0, 0,
                                           "--output-error"};
            agree(cmds[k], &seg, 0.5, 0, 0);
            agree(cmds[k], &seg, below(VMM_IDENTIFY_OEM_SEGMENT_MIN), 0, 0);
            agree(cmds[k], &seg, VMM_IDENTIFY_OEM_SEGMENT_MIN, 1, 0);
            agree(cmds[k], &stab, VMM_IDENTIFY_OEM_STABILITY_ABS, 0, 0);
            agree(cmds[k], &stab, -VMM_IDENTIFY_OEM_STABILITY_ABS, 0, 0);
            agree(cmds[k], &stab, VMM_IDENTIFY_OEM_STABILITY_ABS - 1e-9, 1, 0);
            agree(cmds[k], &stab, -VMM_IDENTIFY_OEM_STABILITY_ABS + 1e-9, 1, 0);
            agree(cmds[k], &stab, 0, 1, 0);
        }
    }
    /* vmm select's one ranged identify option */
    assert_string_equal(cli[0].opt, "--passes");
    agree("select", &cli[0], cli[0].lo, 1, 0);
    agree("select", &cli[0], cli[0].hi, 1, 0);
    agree("select", &cli[0], cli[0].lo - 1, 0, 0);
    agree("select", &cli[0], cli[0].hi + 1, 0, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_and_presets_pass),
        cmocka_unit_test(test_real_fields),
        cmocka_unit_test(test_int_fields),
        cmocka_unit_test(test_filter_settings_and_kinds),
        cmocka_unit_test(test_entry_points_check_first),
        cmocka_unit_test(test_term_selection),
        cmocka_unit_test(test_cli_ranges_are_the_library_s),
    };
    tmp = vmm_test_tmpdir();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
