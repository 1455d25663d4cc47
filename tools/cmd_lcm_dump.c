/* STUB: replaced by the issue that delivers `vmm lcm-dump`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_lcm_dump[] = "vmm lcm-dump ...\n    (not built yet)";
int vmm_cmd_lcm_dump(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm lcm-dump: not implemented yet\n");
    return 2;
}
