/* STUB: replaced by the issue that delivers `vmm brix`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_brix[] = "vmm brix ...\n    (not built yet)";
int vmm_cmd_brix(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm brix: not implemented yet\n");
    return 2;
}
