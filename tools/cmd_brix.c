/* tools/cmd_brix.c -- `vmm brix --ship S [--physical-xudot]`: the semi-empirical initial
 * model (method.md sec. 6) as a parameter file on standard output. */
#include <stdio.h>
#include <string.h>

#include "cmds.h"
#include "vmm/brix.h"
#include "vmm/host/io.h"

const char vmm_help_brix[] =
    "vmm brix --ship S [--physical-xudot]\n"
    "    prints the semi-empirical initial model of method.md sec. 6 for ship S as a parameter\n"
    "    file (an LVMM: Yv Yr Nv Nr Ydelta Ndelta and the added masses, all else 0)\n"
    "    --physical-xudot  negate X_udot (an added mass makes it negative); default: the\n"
    "                      published formula's positive value, which the reference results use";

int vmm_cmd_brix(int argc, char **argv)
{
    const char *ship_path = NULL;
    vmm_xudot_sign sign = VMM_XUDOT_PUBLISHED;
    vmm_ship ship;
    vmm_model model;
    vmm_err err;
    vmm_status st;
    int i;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printf("%s\n", vmm_help_brix);
            return 0;
        } else if (!strcmp(argv[i], "--physical-xudot")) {
            sign = VMM_XUDOT_PHYSICAL;
        } else if (!strcmp(argv[i], "--ship")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "vmm brix: option --ship needs a value (see 'vmm help brix')\n");
                return 2;
            }
            ship_path = argv[++i];
        } else {
            fprintf(stderr, "vmm brix: unknown argument '%s' (see 'vmm help brix')\n", argv[i]);
            return 2;
        }
    }
    if (!ship_path) {
        fprintf(stderr, "vmm brix: --ship is required (see 'vmm help brix')\n");
        return 2;
    }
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
