/* STUB: replaced by the issue that delivers `vmm filter`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_filter[] = "vmm filter ...\n    (not built yet)";
int vmm_cmd_filter(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm filter: not implemented yet\n");
    return 2;
}
