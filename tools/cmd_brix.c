/* tools/cmd_brix.c -- `vmm brix --ship S [--physical-xudot]`: the semi-empirical initial
 * model (method.md sec. 6) as a parameter file on standard output. */
#include <stdio.h>
#include <string.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/brix.h"
#include "vmm/host/io.h"

const char vmm_help_brix[] =
    "vmm brix --ship S [--physical-xudot]\n"
    "    prints the semi-empirical initial model of method.md sec. 6 for ship S as a parameter\n"
    "    file (an LVMM: Yv Yr Nv Nr Ydelta Ndelta and the added masses, all else 0)\n"
    "    --physical-xudot  negate X_udot (an added mass makes it negative); default: the\n"
    "                      published formula's positive value, which the reference results use\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

int vmm_cmd_brix(int argc, char **argv)
{
    const char *ship_path = NULL;
    vmm_xudot_sign sign = VMM_XUDOT_PUBLISHED;
    vmm_ship ship;
    vmm_model model;
    vmm_err err;
    vmm_status st;
    int physical = 0, rc;
    const opt_spec spec[] = {{"--ship", OPT_STR, &ship_path, NULL, 0, 0, NULL},
                             {"--physical-xudot", OPT_FLAG, &physical, NULL, 0, 0, NULL},
                             OPT_END};
    const opt_spec *const tables[] = {spec, NULL};
    rc = opts_parse("brix", vmm_help_brix, tables, argc, argv, 1, NULL, 0);
    if (rc) return rc == OPTS_HELP ? 0 : 2;
    if (physical) sign = VMM_XUDOT_PHYSICAL;
    if (!ship_path) return opts_usage("brix", "--ship is required");
    if (vmm_ship_read(&ship, ship_path, &err) != 0) {
        fprintf(stderr, "vmm brix: %s\n", err.msg);
        return 1;
    }
    st = vmm_brix(&model, &ship, sign);
    if (st != VMM_OK) {
        fprintf(stderr, "vmm brix: %s: %s\n", ship_path, vmm_status_str(st));
        return 1;
    }
    printf("# semi-empirical initial model (method.md sec. 6) for %s%s\n", ship_path,
           sign == VMM_XUDOT_PHYSICAL ? ", X_udot with the physical (negative) sign" : "");
    if (vmm_params_fprint(stdout, &model) != 0 || fflush(stdout) != 0) {
        fprintf(stderr, "vmm brix: write error on standard output\n");
        return 1;
    }
    return 0;
}
