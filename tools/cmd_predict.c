/* STUB: replaced by the issue that delivers `vmm predict`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_predict[] = "vmm predict ...\n    (not built yet)";
int vmm_cmd_predict(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm predict: not implemented yet\n");
    return 2;
}
