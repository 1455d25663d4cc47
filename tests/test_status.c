/* Status texts: every code has its own non-empty text. */
#include "testutil.h"
#include <string.h>
#include "vmm/status.h"

static void test_texts_distinct(void **state)
{
    int i, j;
    (void)state;
    for (i = 0; i < VMM_STATUS_COUNT; i++) {
        const char *a = vmm_status_str((vmm_status)i);
        assert_non_null(a);
        assert_true(strlen(a) > 0);
        for (j = 0; j < i; j++) assert_string_not_equal(a, vmm_status_str((vmm_status)j));
    }
    assert_string_equal(vmm_status_str(VMM_STATUS_COUNT), "unknown status");
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_texts_distinct)};
    return cmocka_run_group_tests_name("status", tests, NULL, NULL);
}
