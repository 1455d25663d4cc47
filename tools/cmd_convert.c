/* STUB: replaced by the issue that delivers `vmm convert`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_convert[] = "vmm convert ...\n    (not built yet)";
int vmm_cmd_convert(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm convert: not implemented yet\n");
    return 2;
}
