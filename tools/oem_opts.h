/* tools/oem_opts.h -- the output error's command-line options, one table and one set of checks
 * for `vmm identify` and `vmm cv` (tools/oem_opts.c). */
#ifndef VMM_TOOLS_OEM_OPTS_H
#define VMM_TOOLS_OEM_OPTS_H

#include "opts.h"
#include "vmm/host/identify.h"

/* Entries of the table oem_opts_table writes, its OPT_END included. */
#define OEM_OPTS_NSPEC 14

/* What the options give before their checks: the values without a field of vmm_identify_opts of
 * their own, or whose absence matters. */
typedef struct oem_cli {
    int oe;                   /* --output-error */
    int cap;                  /* --oem-captive: -1 not given, 0 yes, 1 no */
    int run_w;                /* --oem-run-weight: -1 not given, 0 samples, 1 equal */
    const char *masses;       /* --oem-free-masses LIST, or NULL */
    double psi_w, r_w, cap_w; /* --oem-psi-weight, --oem-r-weight, --oem-captive-weight; NaN: not given */
    const opt_spec *spec;     /* the table (oem_opts_table) */
    int seen[OEM_OPTS_NSPEC]; /* 1: its entry's option given */
} oem_cli;

/* q to "nothing given", and spec[OEM_OPTS_NSPEC] to the table of --output-error and the --oem-*
 * options, writing to q and o (both must outlive the parse). */
void oem_opts_table(opt_spec *spec, oem_cli *q, vmm_identify_opts *o);

/* After opts_parse: each option's companions (--output-error for every one, --captive:
 * have_captive, and not --oem-captive no; --oem-stability-sigma: --oem-stability-min) and the values into o. -1: go on; else the exit status (2) after a usage
 * message of cmd; err receives the masses' parse error. */
int oem_opts_apply(const char *cmd, vmm_identify_opts *o, const oem_cli *q, int have_captive, vmm_err *err);

#endif
