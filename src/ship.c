/* ship.c -- validation of a ship description (vmm/ship.h). */
#include "vmm/ship.h"

#define POS(x) ((x) > VMM_R(0.0))

vmm_status vmm_ship_check(const vmm_ship *ship)
{
    int i;
    if (!ship) return VMM_EINVAL;
    {
        const vmm_real f[] = {ship->L, ship->B, ship->T, ship->CB, ship->volume, ship->m, ship->I_z,
                              ship->x_G, ship->rho, ship->D, ship->x_p, ship->x_r, ship->w_p0,
                              ship->tdf, ship->lambda, ship->speed, ship->rudder_rate};
        for (i = 0; i < (int)(sizeof f / sizeof f[0]); i++)
            if (!VMM_ISFINITE(f[i])) return VMM_ENONFINITE;
    }
    if (!POS(ship->L) || !POS(ship->B) || !POS(ship->T) || !POS(ship->CB) || !POS(ship->volume) ||
        !POS(ship->m) || !POS(ship->I_z) || !POS(ship->rho) || !POS(ship->lambda))
        return VMM_EINVAL;
    if (ship->CB > VMM_R(1.0)) return VMM_EINVAL;
    if (ship->n_prop < 0 || ship->tdf >= VMM_R(1.0) || ship->speed < VMM_R(0.0) ||
        ship->rudder_rate < VMM_R(0.0) || ship->x_r == VMM_R(0.0))
        return VMM_EINVAL;
    if (ship->has_propeller) {
        if (ship->n_prop < 1 || !POS(ship->D) || ship->w_p0 < VMM_R(0.0) || ship->w_p0 >= VMM_R(1.0))
            return VMM_EINVAL;
        for (i = 0; i < 3; i++)
            if (!VMM_ISFINITE(ship->kt[i])) return VMM_ENONFINITE;
        for (i = 0; i < 4; i++)
            if (!VMM_ISFINITE(ship->wake_pos[i]) || !VMM_ISFINITE(ship->wake_neg[i])) return VMM_ENONFINITE;
    }
    return VMM_OK;
}
