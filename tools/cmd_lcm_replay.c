/* STUB: replaced by the issue that delivers `vmm lcm-replay`. */
#include <stdio.h>
#include "cmds.h"
const char vmm_help_lcm_replay[] = "vmm lcm-replay ...\n    (not built yet)";
int vmm_cmd_lcm_replay(int argc, char **argv)
{
    (void)argc; (void)argv;
    fprintf(stderr, "vmm lcm-replay: not implemented yet\n");
    return 2;
}
