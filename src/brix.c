/* brix.c -- the semi-empirical initial model (method.md sec. 6, vmm/brix.h). */
#include "vmm/brix.h"

vmm_status vmm_brix_added_mass(vmm_real *out5, const vmm_ship *ship, vmm_xudot_sign sign)
{
    vmm_real L, k, BT, BL, den, Xudot;
    vmm_status st;
    if (!out5 || !ship) return VMM_EINVAL;
    if (sign != VMM_XUDOT_PUBLISHED && sign != VMM_XUDOT_PHYSICAL) return VMM_EINVAL;
    st = vmm_ship_check(ship);
    if (st != VMM_OK) return st;
    L = ship->L;
    k = VMM_PI * (ship->T / L) * (ship->T / L);
    BT = ship->B / ship->T;
    BL = ship->B / L;
    den = VMM_PI * VMM_SQRT(L * L * L / ship->volume) - VMM_R(14.0);
    if (den == VMM_R(0.0)) return VMM_ESINGULAR;
    Xudot = (ship->m / den) / (VMM_R(0.5) * ship->rho * L * L * L);
    if (sign == VMM_XUDOT_PHYSICAL) Xudot = -Xudot;
    out5[0] = Xudot;
    out5[1] = -k * (VMM_R(1.0) + VMM_R(0.16) * ship->CB * BT - VMM_R(5.1) * BL * BL);
    out5[2] = -k * (VMM_R(0.67) * BL - VMM_R(0.0033) * BT * BT);
    out5[3] = -k * (VMM_R(1.1) * BL - VMM_R(0.04) * BT);
    out5[4] = -k * (VMM_R(1.0) / VMM_R(12.0) + VMM_R(0.017) * ship->CB * BT - VMM_R(0.33) * BL);
    return VMM_OK;
}

static vmm_status set(vmm_model *model, const char *name, vmm_real value)
{
    vmm_dof dof;
    size_t k;
    vmm_status st = vmm_model_find_term(model, name, &dof, &k);
    if (st != VMM_OK) return st;
    vmm_model_coef(model, dof)[k] = value;
    return VMM_OK;
}

vmm_status vmm_brix(vmm_model *model, const vmm_ship *ship, vmm_xudot_sign sign)
{
    vmm_real am[5], L, k, BT, BL, TL, Ydelta;
    vmm_status st;
    if (!model || !ship) return VMM_EINVAL;
    st = vmm_brix_added_mass(am, ship, sign);
    if (st != VMM_OK) return st;
    st = vmm_model_init(model, VMM_LVMM, ship);
    if (st != VMM_OK) return st;
    /* Y_delta and N_delta are given independently here: no rudder ties in this model. */
    st = vmm_model_set_ties(model, 0);
    if (st != VMM_OK) return st;
    model->Xudot = am[0];
    model->Yvdot = am[1];
    model->Yrdot = am[2];
    model->Nvdot = am[3];
    model->Nrdot = am[4];
    L = ship->L;
    k = VMM_PI * (ship->T / L) * (ship->T / L);
    BT = ship->B / ship->T;
    BL = ship->B / L;
    TL = ship->T / L;
    Ydelta = VMM_R(0.003);
    if ((st = set(model, "Yv", -k * (VMM_R(1.0) + VMM_R(0.4) * ship->CB * BT))) != VMM_OK) return st;
    if ((st = set(model, "Yr", -k * (VMM_R(-0.5) + VMM_R(2.2) * BL - VMM_R(0.08) * BT))) != VMM_OK) return st;
    if ((st = set(model, "Nv", -k * (VMM_R(0.5) + VMM_R(2.4) * TL))) != VMM_OK) return st;
    if ((st = set(model, "Nr", -k * (VMM_R(0.25) + VMM_R(0.039) * BT - VMM_R(0.56) * BL))) != VMM_OK)
        return st;
    if ((st = set(model, "Ydelta", Ydelta)) != VMM_OK) return st;
    if ((st = set(model, "Ndelta", -Ydelta / VMM_R(2.0))) != VMM_OK) return st;
    return VMM_OK;
}
