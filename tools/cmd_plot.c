/* STUB: replaced by the issue that delivers `vmm plot`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_plot[] = "vmm plot ...\n    (not built yet)";
int vmm_cmd_plot(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm plot: not implemented yet\n");
    return 2;
}
