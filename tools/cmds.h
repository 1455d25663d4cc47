/* tools/cmds.h -- the subcommands of the vmm program. Each lives in tools/cmd_NAME.c and
 * defines its entry point and a help text (usage lines and options, as `vmm help` prints). */
#ifndef VMM_TOOLS_CMDS_H
#define VMM_TOOLS_CMDS_H

#define VMM_CMD(name)                                                                                        \
    int vmm_cmd_##name(int argc, char **argv);                                                               \
    extern const char vmm_help_##name[];

VMM_CMD(simulate)
VMM_CMD(predict)
VMM_CMD(brix)
VMM_CMD(filter)
VMM_CMD(identify)
VMM_CMD(select)
VMM_CMD(convert)
VMM_CMD(propeller)
VMM_CMD(bridge)
VMM_CMD(lcm_replay)
VMM_CMD(lcm_dump)
VMM_CMD(plot)
VMM_CMD(captive)
VMM_CMD(cv)

#endif
