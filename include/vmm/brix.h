/*
 * vmm/brix.h -- the semi-empirical initial model (method.md sec. 6).
 */
#ifndef VMM_BRIX_H
#define VMM_BRIX_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/model.h"

/* Sign convention of X_udot. */
typedef enum vmm_xudot_sign {
    VMM_XUDOT_PUBLISHED = 0, /* the published formula's positive value (reproduces the reference) */
    VMM_XUDOT_PHYSICAL = 1   /* negated: an added mass makes X_udot negative */
} vmm_xudot_sign;

/* Fills an LVMM (model initialised here by vmm_model_init) with the sec. 6 prime values:
 * Yv Yr Nv Nr Ydelta (0.003) Ndelta (-Ydelta/2) and the added masses; all other terms 0.
 * Y_delta and N_delta are independent here, so the returned model has tie_rudder = 0 and no
 * tied flags. VMM_EINVAL for a ship failing vmm_ship_check or a bad sign value. */
vmm_status vmm_brix(vmm_model *model, const vmm_ship *ship, vmm_xudot_sign sign);
/* Only the five prime added masses out5 = [Xudot, Yvdot, Yrdot, Nvdot, Nrdot] of sec. 6
 * (Xudot over 1/2 rho L^3, Yvdot likewise, Yrdot and Nvdot over 1/2 rho L^4, Nrdot 1/2 rho L^5). */
vmm_status vmm_brix_added_mass(vmm_real *out5, const vmm_ship *ship, vmm_xudot_sign sign);

#ifdef __cplusplus
}
#endif

#endif
