/* tools/cmd_convert.c -- `vmm convert --from FORMAT FILE --out RUN.csv`: published model-test
 * formats (and run files themselves) to run files. */
#include <stdio.h>
#include <string.h>

#include "cmds.h"
#include "vmm/host/err.h"
#include "vmm/host/hsva.h"
#include "vmm/host/run.h"

const char vmm_help_convert[] =
    "vmm convert --from hsva|run FILE --out RUN.csv\n"
    "    reads a model-test file and writes a run file (SI, radians, %.17g)\n"
    "    --from hsva   HSVA KVLCC2 *.dat (SIMMAN 2008): columns time x0 y0 psi u v r delta thrust\n"
    "                  rev phi torque x0_dot y0_dot; psi, delta, phi in rad, r the yaw rate in\n"
    "                  rad/s (the file's column labelled p), phi the roll angle (the file's column\n"
    "                  labelled r), u v ship-fixed (the file's u v are earth-fixed: x0_dot y0_dot)\n"
    "    --from run    a run file: checks it and writes it again in the canonical form\n"
    "    --out FILE    the run file to write (required)";

static int usage(const char *msg)
{
    fprintf(stderr, "vmm convert: %s\nusage: %s\n", msg, vmm_help_convert);
    return 2;
}

int vmm_cmd_convert(int argc, char **argv)
{
    const char *from = NULL, *in = NULL, *out = NULL;
    vmm_run run;
    vmm_err err;
    int i, rc;
    for (i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--from") || !strcmp(argv[i], "--out")) {
            if (i + 1 >= argc) return usage("option needs a value");
            if (argv[i][2] == 'f') from = argv[++i];
            else out = argv[++i];
        } else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printf("%s\n", vmm_help_convert);
            return 0;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "vmm convert: unknown option '%s'\n", argv[i]);
            return 2;
        } else if (in) {
            return usage("only one input file");
        } else {
            in = argv[i];
        }
    }
    if (!from) return usage("--from is required");
    if (!in) return usage("no input file");
    if (!out) return usage("--out is required");
    if (!strcmp(from, "hsva")) rc = vmm_hsva_read(&run, in, &err);
    else if (!strcmp(from, "run")) rc = vmm_run_read(&run, in, &err);
    else {
        fprintf(stderr, "vmm convert: --from: unknown format '%s' (hsva or run)\n", from);
        return 2;
    }
    if (rc) {
        fprintf(stderr, "vmm convert: %s\n", err.msg);
        return 1;
    }
    if (vmm_run_write(&run, out, &err)) {
        fprintf(stderr, "vmm convert: %s\n", err.msg);
        vmm_run_free(&run);
        return 1;
    }
    printf("%s: %zu rows, %zu columns\n", out, run.n, run.ncol);
    vmm_run_free(&run);
    return 0;
}
