/* The output error's command-line options of vmm identify and vmm cv (tools/oem_opts.h). */
#include "oem_opts.h"

#include <math.h>
#include <string.h>

#include "vmm/host/oem.h"

void oem_opts_table(opt_spec *spec, oem_cli *q, vmm_identify_opts *o)
{
    const opt_spec t[OEM_OPTS_NSPEC] = {
        {"--output-error", OPT_FLAG, &q->oe, NULL, 0, 0, NULL},
        {"--oem-iterations", OPT_INT, &o->oem_max_iter, NULL, 1, VMM_IDENTIFY_OEM_ITER_MAX, NULL},
        {"--oem-prior-weight", OPT_REAL, &o->oem_prior_weight, NULL, 0, VMM_IDENTIFY_OEM_PRIOR_WEIGHT_MAX,
         NULL},
        {"--oem-segment", OPT_REAL, &o->oem_segment, NULL, 0, VMM_IDENTIFY_OEM_SEGMENT_MAX, NULL},
        {"--oem-step", OPT_REAL, &o->oem_step, NULL, 0, VMM_IDENTIFY_OEM_STEP_MAX, NULL},
        {"--oem-captive", OPT_CHOICE, &q->cap, NULL, 0, 0, "yes|no"},
        {"--oem-free-masses", OPT_STR, &q->masses, NULL, 0, 0, NULL},
        {"--oem-psi-weight", OPT_REAL, &q->psi_w, NULL, VMM_IDENTIFY_OEM_PSI_WEIGHT_MIN,
         VMM_IDENTIFY_OEM_PSI_WEIGHT_MAX, NULL},
        {"--oem-r-weight", OPT_REAL, &q->r_w, NULL, 0, VMM_IDENTIFY_OEM_R_WEIGHT_MAX, NULL},
        {"--oem-run-weight", OPT_CHOICE, &q->run_w, NULL, 0, 0, "samples|equal"},
        {"--oem-captive-weight", OPT_REAL, &q->cap_w, NULL, VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MIN,
         VMM_IDENTIFY_OEM_CAPTIVE_WEIGHT_MAX, NULL},
        {"--oem-stability-min", OPT_REAL, &o->oem_stability_min, NULL, -VMM_IDENTIFY_OEM_STABILITY_ABS,
         VMM_IDENTIFY_OEM_STABILITY_ABS, NULL},
        {"--oem-stability-sigma", OPT_REAL, &o->oem_stability_sigma, NULL,
         VMM_IDENTIFY_OEM_STABILITY_SIGMA_MIN, VMM_IDENTIFY_OEM_STABILITY_SIGMA_MAX, NULL},
        OPT_END};
    size_t i;
    q->oe = 0;
    q->cap = q->run_w = -1;
    q->masses = NULL;
    q->psi_w = q->r_w = q->cap_w = NAN;
    q->spec = spec;
    for (i = 0; i < OEM_OPTS_NSPEC; i++) {
        spec[i] = t[i];
        q->seen[i] = 0;
        if (spec[i].name) spec[i].seen = &q->seen[i];
    }
}

int oem_opts_apply(const char *cmd, vmm_identify_opts *o, const oem_cli *q, int have_captive, vmm_err *err)
{
    size_t i;
    if (q->oe) o->output_error = 1;
    if (q->cap >= 0) o->oem_captive = q->cap == 0;
    if (q->masses && vmm_oem_parse_masses(&o->oem_free_masses, q->masses, err))
        return opts_usage(cmd, "option --oem-free-masses '%.60s%s': %s", q->masses,
                          strlen(q->masses) > 60 ? "..." : "", err->msg);
    if (!q->oe) {
        const char *given = q->masses                      ? "--oem-free-masses"
                            : q->cap >= 0                  ? "--oem-captive"
                            : !isnan(o->oem_stability_min) ? "--oem-stability-min"
                            : !isnan(q->psi_w)             ? "--oem-psi-weight"
                            : !isnan(q->r_w)               ? "--oem-r-weight"
                            : q->run_w >= 0                ? "--oem-run-weight"
                                                           : NULL;
        if (given) return opts_usage(cmd, "%s needs --output-error", given);
    }
    if (q->cap >= 0 && !have_captive) return opts_usage(cmd, "--oem-captive needs --captive");
    if (!isnan(q->cap_w) && (!q->oe || !have_captive || !o->oem_captive))
        return opts_usage(cmd,
                          "--oem-captive-weight needs --output-error and --captive (not --oem-captive no)");
    /* the others: each would do nothing (as --oem-psi-weight and the above) */
    for (i = 0; i < OEM_OPTS_NSPEC && q->spec[i].name; i++)
        if (q->seen[i] && !q->oe && q->spec[i].dst != &q->oe)
            return opts_usage(cmd, "%s needs --output-error", q->spec[i].name);
    if (isnan(o->oem_stability_min)) {
        for (i = 0; i < OEM_OPTS_NSPEC && q->spec[i].name; i++)
            if (q->seen[i] && q->spec[i].dst == &o->oem_stability_sigma)
                return opts_usage(cmd, "--oem-stability-sigma needs --oem-stability-min");
    }
    /* the gaps an inclusive range cannot state (vmm_identify_opts_check refuses them too) */
    if (o->oem_segment > 0 && o->oem_segment < VMM_IDENTIFY_OEM_SEGMENT_MIN)
        return opts_usage(cmd, "option --oem-segment %g: 0 (whole runs) or at least %g s", o->oem_segment,
                          VMM_IDENTIFY_OEM_SEGMENT_MIN);
    if (!(fabs(o->oem_stability_min) < VMM_IDENTIFY_OEM_STABILITY_ABS) && !isnan(o->oem_stability_min))
        return opts_usage(cmd, "option --oem-stability-min %g: a number between -%g and %g, both excluded",
                          o->oem_stability_min, VMM_IDENTIFY_OEM_STABILITY_ABS,
                          VMM_IDENTIFY_OEM_STABILITY_ABS);
    if (q->run_w == 1) o->oem_run_weight = VMM_OEM_RUN_WEIGHT_EQUAL;
    if (!isnan(q->psi_w)) o->oem_psi_weight = q->psi_w;
    if (!isnan(q->r_w)) o->oem_r_weight = q->r_w;
    o->oem_captive_weight = q->cap_w;
    return -1;
}
