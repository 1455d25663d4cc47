/* STUB: replaced by the issue that delivers `vmm identify`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_identify[] = "vmm identify ...\n    (not built yet)";
int vmm_cmd_identify(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm identify: not implemented yet\n");
    return 2;
}
