/* STUB: replaced by the issue that delivers `vmm simulate`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_simulate[] = "vmm simulate ...\n    (not built yet)";
int vmm_cmd_simulate(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm simulate: not implemented yet\n");
    return 2;
}
