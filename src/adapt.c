/* src/adapt.c -- online adaptation of a model's free coefficients (vmm/adapt.h). */
#include "vmm/adapt.h"

vmm_status vmm_adapt_default_opts(vmm_adapt_opts *opts)
{
    if (!opts) return VMM_EINVAL;
    opts->T_forget = VMM_R(300.0);
    opts->excite = VMM_R(1e-3);
    opts->gate = VMM_R(5.0);
    opts->change_run = 50;
    opts->trust_rel = VMM_R(0.5);
    opts->trust_sd = VMM_R(3.0);
    opts->prior_rel = VMM_R(0.2);
    opts->p_max = VMM_R(100.0);
    opts->n_warm = 50;
    opts->T_sigma = VMM_R(600.0);
    opts->win = 21;
    opts->gap_max = VMM_R(1.0);
    return VMM_OK;
}

vmm_status vmm_adapt_init(vmm_adapt *ad, const vmm_system *sys, const vmm_adapt_opts *opts)
{
    (void)ad;
    (void)sys;
    (void)opts;
    return VMM_EINVAL; /* not yet implemented */
}

vmm_status vmm_adapt_update(vmm_adapt *ad, const vmm_real *x, const vmm_real *a, const vmm_controls *c,
                            vmm_real dt)
{
    (void)ad;
    (void)x;
    (void)a;
    (void)c;
    (void)dt;
    return VMM_EINVAL;
}

vmm_status vmm_adapt_push(vmm_adapt *ad, vmm_real t, const vmm_real *x, const vmm_controls *c)
{
    (void)ad;
    (void)t;
    (void)x;
    (void)c;
    return VMM_EINVAL;
}

vmm_status vmm_adapt_model(vmm_model *model, const vmm_adapt *ad)
{
    if (!model || !ad) return VMM_EINVAL;
    return VMM_EINVAL;
}

vmm_status vmm_adapt_reset(vmm_adapt *ad)
{
    if (!ad) return VMM_EINVAL;
    return VMM_EINVAL;
}
