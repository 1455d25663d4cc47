/* propeller.c -- propeller thrust and wake model (method.md sec. 5, vmm/propeller.h). */
#include "vmm/propeller.h"

vmm_status vmm_propeller_beta_p(vmm_real *beta_p, const vmm_ship *ship, vmm_real u, vmm_real v, vmm_real r)
{
    vmm_real V;
    if (!beta_p || !ship) return VMM_EINVAL;
    if (!VMM_ISFINITE(u) || !VMM_ISFINITE(v) || !VMM_ISFINITE(r)) return VMM_ENONFINITE;
    V = VMM_SQRT(u * u + v * v);
    if (!(V >= VMM_MIN_SPEED)) return VMM_ESPEED;
    *beta_p = -VMM_ATAN2(v, u) - ship->x_p * r / V;
    return VMM_OK;
}

/* w_p and its partial derivatives dw[3] with respect to u, v, r (dw may be NULL). */
static vmm_status wake(vmm_real *w_p, vmm_real *dw, const vmm_ship *ship, vmm_real u, vmm_real v, vmm_real r,
                       vmm_real delta)
{
    vmm_real V, iV2, iV3, bp;
    const vmm_real *C;
    vmm_status st;
    if (!w_p || !ship) return VMM_EINVAL;
    if (!ship->has_propeller) return VMM_EINVAL;
    if (!VMM_ISFINITE(delta)) return VMM_ENONFINITE;
    st = vmm_propeller_beta_p(&bp, ship, u, v, r);
    if (st != VMM_OK) return st;
    C = bp > VMM_R(0.0) ? ship->wake_pos : ship->wake_neg;
    *w_p = ship->w_p0 + C[0] * delta + C[1] * delta * delta + C[2] * bp * bp + C[3] * u;
    if (dw) {
        V = VMM_SQRT(u * u + v * v);
        iV2 = VMM_R(1.0) / (V * V);
        iV3 = iV2 / V;
        /* beta = -atan2(v, u): d/du = v/V^2, d/dv = -u/V^2; -x_p r / V adds the rest */
        dw[0] = VMM_R(2.0) * C[2] * bp * (v * iV2 + ship->x_p * r * u * iV3) + C[3];
        dw[1] = VMM_R(2.0) * C[2] * bp * (-u * iV2 + ship->x_p * r * v * iV3);
        dw[2] = VMM_R(2.0) * C[2] * bp * (-ship->x_p / V);
    }
    return VMM_OK;
}

vmm_status vmm_propeller_wake(vmm_real *w_p, const vmm_ship *ship, vmm_real u, vmm_real v, vmm_real r,
                              vmm_real delta)
{
    return wake(w_p, NULL, ship, u, v, r, delta);
}

vmm_status vmm_propeller_thrust(vmm_real *thrust, vmm_real *dT, const vmm_ship *ship, vmm_real u, vmm_real v,
                                vmm_real r, vmm_real delta, vmm_real rev)
{
    vmm_real w, dw[3], nD, J, KT, dKT, c0, T;
    vmm_status st;
    if (!thrust || !ship) return VMM_EINVAL;
    if (!ship->has_propeller || ship->n_prop < 1 || !(ship->D > VMM_R(0.0))) return VMM_EINVAL;
    if (!VMM_ISFINITE(rev)) return VMM_ENONFINITE;
    if (rev <= VMM_R(0.0)) {
        *thrust = VMM_R(0.0);
        if (dT) dT[0] = dT[1] = dT[2] = VMM_R(0.0);
        return VMM_OK;
    }
    st = wake(&w, dT ? dw : NULL, ship, u, v, r, delta);
    if (st != VMM_OK) return st;
    nD = rev * ship->D;
    J = u * (VMM_R(1.0) - w) / nD;
    KT = (ship->kt[2] * J + ship->kt[1]) * J + ship->kt[0];
    /* rho n^2 D^4 times the number of propellers */
    c0 = (vmm_real)ship->n_prop * ship->rho * nD * nD * ship->D * ship->D;
    T = c0 * KT;
    if (!VMM_ISFINITE(T)) return VMM_ENONFINITE;
    *thrust = T;
    if (dT) {
        dKT = (VMM_R(2.0) * ship->kt[2] * J + ship->kt[1]) * c0 / nD;
        dT[0] = dKT * ((VMM_R(1.0) - w) - u * dw[0]);
        dT[1] = dKT * (-u * dw[1]);
        dT[2] = dKT * (-u * dw[2]);
    }
    return VMM_OK;
}
