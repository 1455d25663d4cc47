/* test_robust: the reliability reproducers at the command line, each named after its defect.
 * Every one must end with a clear message and an exit status in 1..127, and leave no output file
 * replaced or half-written.
 *  - output lost on standard output: `> /dev/full` is exit 1 naming standard output (predict,
 *    brix, help, simulate --out -, filter --out -), never exit 0. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

#define SHIP "data/wpcc.ship"
#define PARAMS "data/wpcc_mavmm.params"

static char out[1 << 16];

/* `$VMM ARGS > /dev/full`: exit 1 and a message naming standard output. */
static void expect_stdout_error(const char *args)
{
    int rc = vmm_test_run(out, sizeof out, "{ %s %s 2>&1 >/dev/full; }", vmm_test_prog(), args);
    if (rc != 1 || !strstr(out, "write error"))
        fail_msg("'vmm %s > /dev/full': rc %d, expected 1 and 'write error'; got:\n%s", args, rc, out);
}

static void test_stdout_dev_full_is_exit_1(void **s)
{
    (void)s;
    expect_stdout_error("predict --ship " SHIP " --params " PARAMS " --manoeuvre turning:35");
    expect_stdout_error("brix --ship " SHIP);
    expect_stdout_error("help");
    expect_stdout_error("help identify");
    expect_stdout_error("simulate --ship " SHIP " --params " PARAMS " --manoeuvre zigzag:10/10 --duration 5 --out -");
    expect_stdout_error("filter --ship " SHIP " --params " PARAMS " data/wpcc_sim/zigzag_10_10.csv --out -");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stdout_dev_full_is_exit_1),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
