/* test_cli_terms: the term options of vmm identify and vmm cv (--model, --terms, --add-terms)
 * driven through $VMM as a new user would try them. A fault of a term list is bad usage of its
 * option (exit 2, as its empty value is): the message names the option, the item and the name;
 * it comes before any run is read (a run file that does not exist is not reached) and nothing
 * is written. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "testutil.h"

#define SHIP "--ship data/wpcc.ship --passes 1"

static char out[1 << 16];
static const char *tmp;

/* `vmm ARGS` exits 2 with every needle in its output, and writes no P (nor P.cov). The runs are
 * files that do not exist: the check comes before them. */
static void expect_term_usage(const char *cmd, const char *opts, const char *n1, const char *n2)
{
    char p[512];
    struct stat st;
    int rc;
    snprintf(p, sizeof p, "%s/never.params", tmp);
    rc = vmm_test_run(out, sizeof out, "%s %s " SHIP " %s %s/no_run_a.csv %s/no_run_b.csv%s%s",
                      vmm_test_prog(), cmd, opts, tmp, tmp, !strcmp(cmd, "identify") ? " --out " : "",
                      !strcmp(cmd, "identify") ? p : "");
    if (rc != 2 || !strstr(out, n1) || (n2 && !strstr(out, n2)))
        fail_msg("'vmm %s %s': rc %d, expected 2 and '%s'%s%s; got:\n%s", cmd, opts, rc, n1,
                 n2 ? " and " : "", n2 ? n2 : "", out);
    if (strstr(out, "no_run_"))
        fail_msg("'vmm %s %s': the runs were read before the terms:\n%s", cmd, opts, out);
    assert_int_not_equal(stat(p, &st), 0);
}

/* The same faults exit 2 from identify and cv alike, whether the name is unknown (a bad name
 * once exited 1 while an empty value exited 2), twice, none, or leaves an equation nothing. */
static void test_term_list_faults_exit_2(void **s)
{
    static const char *const cmds[] = {"identify", "cv"};
    size_t i;
    (void)s;
    for (i = 0; i < 2; i++) {
        const char *c = cmds[i];
        expect_term_usage(c, "--terms ''", "option --terms: empty value", NULL);
        expect_term_usage(c, "--terms Xu,Xfoo",
                          "option --terms: item 2: field 'Xfoo': not a term of the mavmm", NULL);
        expect_term_usage(c, "--terms 'Xu Yv,Nv Xu'", "option --terms: item 4: field 'Xu': duplicate term",
                          NULL);
        expect_term_usage(c, "--terms ,,,", "option --terms: no term named", NULL);
        expect_term_usage(c, "--terms Xu,Xuu,Nv,Nr", "option --terms: no free Y term of the mavmm named",
                          NULL);
        expect_term_usage(
            c, "--terms Xu,Yv,Nv,Yrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrr",
            "option --terms: item 4: field 'Yrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrr...': not a term",
            "(too long)");
        expect_term_usage(c, "--model custom", "--model custom needs --terms NAME,NAME,...", NULL);
        expect_term_usage(c, "--model custom --terms Xu,Xvvv", "option --terms: item 2: field 'Xvvv'",
                          "not in the catalogue");
        expect_term_usage(c, "--model custom --terms Xu,Yv,Nv,Xu", "option --terms: item 4: field 'Xu'",
                          "duplicate term");
        expect_term_usage(c, "--model custom --terms Xu", "the Y equation has no free term", NULL);
        expect_term_usage(c, "--model lvmm --filter-model custom",
                          "--filter-model custom needs --model custom", NULL);
    }
    expect_term_usage("identify", "--add-terms Yvvv,Nfoo",
                      "option --add-terms: item 2: field 'Nfoo': unknown term", NULL);
    expect_term_usage("identify", "--add-terms ,", "option --add-terms: no term named", NULL);
    expect_term_usage("identify", "--model lvmm --add-terms Yvvv", "option --add-terms: item 1: field 'Yvvv'",
                      "takes no added terms");
}

/* --add-terms naming a term the model has already is an error, not a silent no-op: it would
 * change nothing (Xthrust stays fixed, Ydelta tied), so the user meant something else. A tied
 * pair named in full (Yrdelta brings Nrdelta) is no such fault. */
static void test_add_terms_present(void **s)
{
    int rc;
    (void)s;
    expect_term_usage("identify", "--add-terms Yvvv,Xu",
                      "option --add-terms: item 2: field 'Xu': already a term of the mavmm model (free)",
                      "adds the catalogue terms a model lacks");
    expect_term_usage("identify", "--add-terms Xthrust",
                      "field 'Xthrust': already a term of the mavmm model (fixed)", NULL);
    expect_term_usage("identify", "--model avmm --add-terms Ydelta",
                      "field 'Ydelta': already a term of the avmm model (tied)", NULL);
    expect_term_usage(
        "identify", "--model custom --terms Xu,Yv,Nv,Ydelta --add-terms Yvvv,Ndelta",
        "option --add-terms: item 2: field 'Ndelta': already a term of the custom model of --terms", NULL);
    /* the pair: accepted (the runs, which do not exist, are reached: exit 1 naming one) */
    rc = vmm_test_run(out, sizeof out,
                      "%s identify " SHIP " --add-terms Yrdelta,Nrdelta %s/no_run.csv --out %s/p",
                      vmm_test_prog(), tmp, tmp);
    if (rc != 1 || !strstr(out, "no_run.csv")) fail_msg("rc %d:\n%s", rc, out);
}

/* vmm cv takes identify's --add-terms (and --threads): its --out, identified on all runs, is
 * identify's parameter file with the same options, value for value (the comments aside); a
 * present term is the same usage error. */
static void test_cv_add_terms(void **s)
{
    static char a[1 << 16], b[1 << 16];
    const char *runs = "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/pullout_20.csv";
    int rc;
    (void)s;
    if (VMM_TEST_FLOAT) {
        printf("skipped in the float build: identification needs the double core\n");
        skip();
        return;
    }
    rc = vmm_test_run(
        out, sizeof out,
        "%s cv " SHIP
        " --add-terms Yvvv,Nvvv --threads 1 %s --out %s/cv.params >/dev/null && %s identify " SHIP
        " --add-terms Yvvv,Nvvv %s --out %s/id.params >/dev/null",
        vmm_test_prog(), runs, tmp, vmm_test_prog(), runs, tmp);
    if (rc) fail_msg("rc %d:\n%s", rc, out);
    assert_int_equal(vmm_test_run(a, sizeof a, "grep -v '^#' %s/cv.params", tmp), 0);
    assert_int_equal(vmm_test_run(b, sizeof b, "grep -v '^#' %s/id.params", tmp), 0);
    assert_non_null(strstr(a, "terms Xu"));
    assert_non_null(strstr(a, "\nYvvv "));
    assert_non_null(strstr(a, "\nNvvv "));
    assert_string_equal(a, b);
    expect_term_usage("cv", "--add-terms Yvvv,Xu", "option --add-terms: item 2: field 'Xu': already a term",
                      NULL);
    expect_term_usage("cv", "--add-terms Yvvv,Nfoo", "option --add-terms: item 2: field 'Nfoo': unknown term",
                      NULL);
}

/* --terms and --add-terms given twice are one list each (the first list was dropped without a
 * word: the last value won): the same table as the list given once, digit for digit; the items
 * are counted over both. */
static void test_repeated_lists_join(void **s)
{
    static char a[1 << 16], b[1 << 16];
    const char *runs = "data/wpcc_sim/zigzag_20_20.csv data/wpcc_sim/pullout_20.csv";
    (void)s;
    if (VMM_TEST_FLOAT) {
        printf("skipped in the float build: identification needs the double core\n");
        skip();
        return;
    }
    assert_int_equal(vmm_test_run(a, sizeof a,
                                  "{ %s identify " SHIP
                                  " --add-terms Yvvv,Nvvv %s --out %s/j1.params 2>/dev/null; }",
                                  vmm_test_prog(), runs, tmp),
                     0);
    assert_int_equal(vmm_test_run(b, sizeof b,
                                  "{ %s identify " SHIP
                                  " --add-terms Yvvv --add-terms=Nvvv %s --out %s/j2.params 2>/dev/null; }",
                                  vmm_test_prog(), runs, tmp),
                     0);
    assert_non_null(strstr(a, "Yvvv "));
    assert_non_null(strstr(a, "Nvvv "));
    assert_string_equal(a, b);
    assert_int_equal(vmm_test_run(a, sizeof a,
                                  "{ %s identify " SHIP
                                  " --model custom --terms Xu,Xuu,Yv,Nv,Yr,Nr,Ydelta %s --out "
                                  "%s/j3.params 2>/dev/null; }",
                                  vmm_test_prog(), runs, tmp),
                     0);
    assert_int_equal(vmm_test_run(b, sizeof b,
                                  "{ %s identify " SHIP
                                  " --model custom --terms Xu,Xuu --terms 'Yv Nv' --terms Yr,Nr,Ydelta %s "
                                  "--out %s/j4.params 2>/dev/null; }",
                                  vmm_test_prog(), runs, tmp),
                     0);
    assert_non_null(strstr(a, "Ydelta "));
    assert_string_equal(a, b);
    expect_term_usage("identify", "--add-terms Yvvv --add-terms Yvvv",
                      "option --add-terms: item 2: field 'Yvvv': duplicate term", NULL);
    expect_term_usage("cv", "--terms Xu,Yv --terms Nv,Xu",
                      "option --terms: item 4: field 'Xu': duplicate term", NULL);
    expect_term_usage("identify", "--add-terms Yvvv --add-terms ''", "option --add-terms: empty value", NULL);
    expect_term_usage("cv", "--terms= --terms Xu", "option --terms: empty value", NULL);
}

/* --add-terms with a --terms selection that leaves an added term out: the selection fixed it at 0
 * without a word (added for nothing), now a usage error; named in both it is identified. */
static void test_added_term_left_out(void **s)
{
    static const char *const mavmm =
        "Xu,Xuu,Xrr,Xvr,Xdeltadelta,Yv,Nv,Yr,Nr,Yu,Nu,Yur,Nur,Ndelta,Nthrustdelta,Nvvdelta";
    char a[512];
    int rc;
    (void)s;
    snprintf(a, sizeof a, "--add-terms Yvvv,Nvvv --terms %s,Yvvv", mavmm);
    expect_term_usage("identify", a, "option --add-terms: item 2: field 'Nvvv': --terms leaves it out",
                      "fixed at 0");
    expect_term_usage("cv", a, "option --add-terms: item 2: field 'Nvvv': --terms leaves it out", NULL);
    snprintf(a, sizeof a, "--add-terms Yvvv --terms %s,Xfoo", mavmm);
    expect_term_usage("identify", a, "field 'Xfoo': not a term of the mavmm with --add-terms", NULL);
    /* both named: the runs (missing) are reached */
    rc = vmm_test_run(out, sizeof out,
                      "%s identify " SHIP
                      " --add-terms Yvvv,Nvvv --terms %s,Yvvv,Nvvv %s/no_run.csv --out %s/p",
                      vmm_test_prog(), mavmm, tmp, tmp);
    if (rc != 1 || !strstr(out, "no_run.csv")) fail_msg("rc %d:\n%s", rc, out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_term_list_faults_exit_2),
        cmocka_unit_test(test_add_terms_present),
        cmocka_unit_test(test_cv_add_terms),
        cmocka_unit_test(test_repeated_lists_join),
        cmocka_unit_test(test_added_term_left_out),
    };
    tmp = vmm_test_tmpdir();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
