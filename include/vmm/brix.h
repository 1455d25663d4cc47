/*
 * vmm/brix.h -- the semi-empirical initial model (method.md sec. 6).
 */
#ifndef VMM_BRIX_H
#define VMM_BRIX_H

#include "vmm/model.h"

/* Sign convention of X_udot. */
typedef enum vmm_xudot_sign {
    VMM_XUDOT_PUBLISHED = 0,  /* the published formula's positive value (reproduces the reference) */
    VMM_XUDOT_PHYSICAL = 1    /* negated: an added mass makes X_udot negative */
} vmm_xudot_sign;

/* Fills an LVMM (model initialised here) with the sec. 6 values: Yv Yr Nv Nr Ydelta Ndelta
 * and the added masses; all other terms 0. */
vmm_status vmm_brix(vmm_model *model, const vmm_ship *ship, vmm_xudot_sign sign);
/* Only the five prime added masses [Xudot, Yvdot, Yrdot, Nvdot, Nrdot] of sec. 6. */
vmm_status vmm_brix_added_mass(vmm_real *out5, const vmm_ship *ship, vmm_xudot_sign sign);

#endif
