/* tools/cmd_convert.c -- `vmm convert --from FORMAT FILE --out RUN.csv`: published model-test
 * formats (and run files themselves) to run files. */
#include <stdio.h>
#include <string.h>

#include "cmds.h"
#include "opts.h"
#include "vmm/host/err.h"
#include "vmm/host/hsva.h"
#include "vmm/host/ofile.h"
#include "vmm/host/run.h"

const char vmm_help_convert[] =
    "vmm convert --from hsva|run FILE --out RUN.csv\n"
    "    reads a model-test file and writes a run file (SI, radians, %.17g)\n"
    "    --from hsva   HSVA KVLCC2 *.dat (SIMMAN 2008): columns time x0 y0 psi u v r delta thrust\n"
    "                  rev phi torque x0_dot y0_dot; psi, delta, phi in rad, r the yaw rate in\n"
    "                  rad/s (the file's column labelled p), phi the roll angle (the file's column\n"
    "                  labelled r), u v ship-fixed (the file's u v are earth-fixed: x0_dot y0_dot)\n"
    "    --from run    a run file: checks it and writes it again in the canonical form\n"
    "    --out FILE    the run file to write (required; '-': standard output)\n"
    "    FILE '-': standard input. The row count goes to standard error\n"
    "    Options take their value as '--name VALUE' or '--name=VALUE'; -h, --help: this text";

int vmm_cmd_convert(int argc, char **argv)
{
    const char *from = NULL, *in = NULL, *out = NULL;
    vmm_run run;
    vmm_err err;
    int rc, fmt = -1;
    opt_list pos = {NULL, 0};
    const opt_spec spec[] = {
        {"--from", OPT_CHOICE, &fmt, NULL, 0, 0, "hsva|run"},
        {"--out", OPT_STR, &out, NULL, 0, 0, NULL},
        OPT_END};
    const opt_spec *const tables[] = {spec, NULL};
    const char *files[1];
    pos.v = files;
    rc = opts_parse("convert", vmm_help_convert, tables, argc, argv, 1, &pos, 1);
    if (rc) return rc == OPTS_HELP ? 0 : 2;
    in = pos.n ? pos.v[0] : NULL;
    if (fmt < 0) return opts_usage("convert", "--from is required (hsva or run)");
    from = fmt == 0 ? "hsva" : "run";
    if (!in) return opts_usage("convert", "no input file ('-': standard input)");
    if (!out) return opts_usage("convert", "--out is required ('-': standard output)");
    {
        const char *ins[1];
        ins[0] = in;
        if (vmm_check_output_not_input(out, ins, 1, &err)) {
            fprintf(stderr, "vmm convert: %s\n", err.msg);
            return 2;
        }
    }
    in = opts_in_path(in);
    if (!strcmp(from, "hsva")) rc = vmm_hsva_read(&run, in, &err);
    else rc = vmm_run_read(&run, in, &err);
    if (rc) {
        fprintf(stderr, "vmm convert: %s\n", err.msg);
        return 1;
    }
    if (vmm_run_write(&run, out, &err)) {
        fprintf(stderr, "vmm convert: %s\n", err.msg);
        vmm_run_free(&run);
        return 1;
    }
    fprintf(stderr, "vmm convert: %s: %zu rows, %zu columns\n", opts_is_stdio(out) ? "(standard output)" : out, run.n, run.ncol);
    vmm_run_free(&run);
    return 0;
}
