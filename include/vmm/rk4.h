/*
 * vmm/rk4.h -- fixed-step classical Runge-Kutta integration of a vmm_dynamics_fn.
 */
#ifndef VMM_RK4_H
#define VMM_RK4_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/dynamics.h"

/* One RK4 step of size h [s] with controls held: x_next[6] = x + h/6 (k1 + 2k2 + 2k3 + k4).
 * Four evaluations of f (dfdx = NULL). x_next may alias x. VMM_EINVAL for h <= 0 or a NULL
 * argument; an error of f is passed on; VMM_ENONFINITE for a non-finite result. On error
 * x_next is unchanged. */
vmm_status vmm_rk4_step(vmm_real *x_next, vmm_dynamics_fn f, const void *ctx, const vmm_real *x,
                        const vmm_controls *c, vmm_real h);
/* One forward-Euler step x_next[6] = x + h f(x, c). x_next may alias x; errors and
 * unchanged-on-error as vmm_rk4_step. */
vmm_status vmm_euler_step(vmm_real *x_next, vmm_dynamics_fn f, const void *ctx, const vmm_real *x,
                          const vmm_controls *c, vmm_real h);

#ifdef __cplusplus
}
#endif

#endif
