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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_term_list_faults_exit_2),
    };
    tmp = vmm_test_tmpdir();
    return cmocka_run_group_tests(tests, NULL, NULL);
}
