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
        expect_term_usage(c, "--terms Xu,Yv,Nv,Yrrrrrrrrrrrrrrrrrrrrrrrrrrr",
                          "option --terms: item 4: field 'Yrrrrrrrrrrrrrrrrrrrrrrrrrrr': not a term", NULL);
        expect_term_usage(c, "--model custom", "--terms", NULL);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_term_list_faults_exit_2),
        cmocka_unit_test(test_add_terms_present),
    };
    tmp = vmm_test_tmpdir();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
