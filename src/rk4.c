/* rk4.c -- fixed-step classical Runge-Kutta and forward Euler (vmm/rk4.h). */
#include "vmm/rk4.h"

vmm_status vmm_rk4_step(vmm_real *x_next, vmm_dynamics_fn f, const void *ctx, const vmm_real *x,
                        const vmm_controls *c, vmm_real h)
{
    vmm_real k1[VMM_NX], k2[VMM_NX], k3[VMM_NX], k4[VMM_NX], xt[VMM_NX];
    const vmm_real h2 = VMM_R(0.5) * h, h6 = h / VMM_R(6.0);
    vmm_status st;
    int i;
    if (!x_next || !f || !x || !c) return VMM_EINVAL;
    if (!(h > VMM_R(0.0)) || !VMM_ISFINITE(h)) return VMM_EINVAL;
    if ((st = f(ctx, k1, NULL, x, c)) != VMM_OK) return st;
    for (i = 0; i < VMM_NX; i++) xt[i] = x[i] + h2 * k1[i];
    if ((st = f(ctx, k2, NULL, xt, c)) != VMM_OK) return st;
    for (i = 0; i < VMM_NX; i++) xt[i] = x[i] + h2 * k2[i];
    if ((st = f(ctx, k3, NULL, xt, c)) != VMM_OK) return st;
    for (i = 0; i < VMM_NX; i++) xt[i] = x[i] + h * k3[i];
    if ((st = f(ctx, k4, NULL, xt, c)) != VMM_OK) return st;
    for (i = 0; i < VMM_NX; i++) {
        xt[i] = x[i] + h6 * (k1[i] + VMM_R(2.0) * (k2[i] + k3[i]) + k4[i]);
        if (!VMM_ISFINITE(xt[i])) return VMM_ENONFINITE;
    }
    for (i = 0; i < VMM_NX; i++) x_next[i] = xt[i];
    return VMM_OK;
}

vmm_status vmm_euler_step(vmm_real *x_next, vmm_dynamics_fn f, const void *ctx, const vmm_real *x,
                          const vmm_controls *c, vmm_real h)
{
    vmm_real k1[VMM_NX], xt[VMM_NX];
    vmm_status st;
    int i;
    if (!x_next || !f || !x || !c) return VMM_EINVAL;
    if (!(h > VMM_R(0.0)) || !VMM_ISFINITE(h)) return VMM_EINVAL;
    if ((st = f(ctx, k1, NULL, x, c)) != VMM_OK) return st;
    for (i = 0; i < VMM_NX; i++) {
        xt[i] = x[i] + h * k1[i];
        if (!VMM_ISFINITE(xt[i])) return VMM_ENONFINITE;
    }
    for (i = 0; i < VMM_NX; i++) x_next[i] = xt[i];
    return VMM_OK;
}
