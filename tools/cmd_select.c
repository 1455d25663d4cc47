/* STUB: replaced by the issue that delivers `vmm select`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_select[] = "vmm select ...\n    (not built yet)";
int vmm_cmd_select(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm select: not implemented yet\n");
    return 2;
}
