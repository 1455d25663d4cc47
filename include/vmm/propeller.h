/*
 * vmm/propeller.h -- propeller thrust and wake model (method.md sec. 5).
 *   T_p = rho n^2 D^4 K_T(J), K_T = kt2 J^2 + kt1 J + kt0, J = u (1 - w_p) / (n D),
 *   w_p = w_p0 + C1 delta + C2 delta^2 + C3 beta_p^2 + C4 u,
 *   beta = -atan2(v, u), beta_p = beta - x_p r / V; the C set is chosen by the sign of beta_p.
 *   Total thrust = n_prop * T_p.
 */
#ifndef VMM_PROPELLER_H
#define VMM_PROPELLER_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"
#include "vmm/ship.h"

/* beta_p [rad] at u, v [m/s], r [rad/s] (uses ship->x_p [m]). VMM_ESPEED when
 * V < VMM_MIN_SPEED, VMM_ENONFINITE for a non-finite input. */
vmm_status vmm_propeller_beta_p(vmm_real *beta_p, const vmm_ship *ship, vmm_real u, vmm_real v, vmm_real r);
/* Wake fraction w_p [-] at the state (u, v [m/s], r [rad/s], delta [rad]); the C set is
 * ship->wake_pos when beta_p > 0, else ship->wake_neg. VMM_EINVAL without a propeller model. */
vmm_status vmm_propeller_wake(vmm_real *w_p, const vmm_ship *ship, vmm_real u, vmm_real v, vmm_real r,
                              vmm_real delta);
/* Total thrust [N] at rev n [1/s]; dT[3] (may be NULL) receives dT/du [N s/m], dT/dv [N s/m],
 * dT/dr [N s] (delta held; the set switch at beta_p = 0 is a jump, its derivative is ignored).
 * n <= 0 gives zero thrust and zero derivatives (no astern model). VMM_EINVAL when the ship has
 * no propeller model (has_propeller == 0, n_prop < 1 or D <= 0); VMM_ESPEED when
 * V < VMM_MIN_SPEED; VMM_ENONFINITE for a non-finite input or result. */
vmm_status vmm_propeller_thrust(vmm_real *thrust, vmm_real *dT, const vmm_ship *ship, vmm_real u, vmm_real v,
                                vmm_real r, vmm_real delta, vmm_real rev);

#ifdef __cplusplus
}
#endif

#endif
