/* STUB: replaced by the issue that delivers `vmm bridge`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_bridge[] = "vmm bridge ...\n    (not built yet)";
int vmm_cmd_bridge(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm bridge: not implemented yet\n");
    return 2;
}
