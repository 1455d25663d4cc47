/*
 * vmm/dynamics.h -- the state-space interface x' = f(x, c) shared by the simulator, the EKF
 * and the RTS smoother. State x = [x0, y0, psi, u, v, r] (SI: m, m, rad, m/s, m/s, rad/s).
 */
#ifndef VMM_DYNAMICS_H
#define VMM_DYNAMICS_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"

enum { VMM_X0 = 0, VMM_Y0 = 1, VMM_PSI = 2, VMM_U = 3, VMM_V = 4, VMM_R = 5 };

/* Controls. delta [rad] (> 0 turns to port), thrust: total propeller thrust [N],
 * rev: propeller revolutions [1/s]. Which of thrust/rev is used is a property of the system
 * (see vmm_system.thrust_source in vmm/system.h). */
typedef struct vmm_controls {
    vmm_real delta;
    vmm_real thrust;
    vmm_real rev;
} vmm_controls;

/*
 * A dynamics function: writes xdot[6] = f(x, c) and, when dfdx is not NULL, the Jacobian
 * dfdx[6 x 6] (row-major, d xdot_i / d x_j). ctx is the function's own context
 * (a const vmm_system * for the manoeuvring models). Returns VMM_OK or an error
 * (VMM_ESPEED below minimum speed, VMM_ENONFINITE ...), in which case outputs are unspecified.
 * xdot, dfdx and x must not alias.
 */
typedef vmm_status (*vmm_dynamics_fn)(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                                      const vmm_controls *c);

#ifdef __cplusplus
}
#endif

#endif
