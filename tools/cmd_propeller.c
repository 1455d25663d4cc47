/* STUB: replaced by the issue that delivers `vmm propeller`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_propeller[] = "vmm propeller ...\n    (not built yet)";
int vmm_cmd_propeller(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm propeller: not implemented yet\n");
    return 2;
}
