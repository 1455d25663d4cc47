/* ship.c -- validation of a ship description (vmm/ship.h). */
#include "vmm/ship.h"

#define POS(x) ((x) > VMM_R(0.0))

static vmm_status issue_set(vmm_ship_issue *issue, const char *field, const char *ratio, vmm_real value,
                            vmm_real lo, vmm_real hi)
{
    if (issue) {
        issue->field = field;
        issue->ratio = ratio;
        issue->value = value;
        issue->lo = lo;
        issue->hi = hi;
    }
    return VMM_ERANGE;
}

vmm_status vmm_ship_plausible(const vmm_ship *ship, vmm_ship_issue *issue)
{
    vmm_real q;
    if (!ship) return VMM_EINVAL;
    /* each ratio is formed by divisions so that no product overflows; an overflow to inf or an
       underflow to 0 lands outside the range, and a NaN fails the comparison */
    q = ship->m / ship->rho / ship->volume;
    if (!(q >= VMM_SHIP_MASS_RATIO_MIN && q <= VMM_SHIP_MASS_RATIO_MAX))
        return issue_set(issue, "m", "m / (rho volume)", q, VMM_SHIP_MASS_RATIO_MIN, VMM_SHIP_MASS_RATIO_MAX);
    q = ship->I_z / ship->m / ship->L / ship->L;
    if (!(q >= VMM_SHIP_IZ_RATIO_MIN && q <= VMM_SHIP_IZ_RATIO_MAX))
        return issue_set(issue, "I_z", "I_z / (m L^2)", q, VMM_SHIP_IZ_RATIO_MIN, VMM_SHIP_IZ_RATIO_MAX);
    q = ship->B / ship->L;
    if (!(q > VMM_R(0.0) && q < VMM_R(1.0))) return issue_set(issue, "B", "B / L", q, VMM_R(0.0), VMM_R(1.0));
    q = ship->T / ship->L;
    if (!(q > VMM_R(0.0) && q < VMM_R(1.0))) return issue_set(issue, "T", "T / L", q, VMM_R(0.0), VMM_R(1.0));
    return VMM_OK;
}

vmm_status vmm_ship_check(const vmm_ship *ship)
{
    int i;
    if (!ship) return VMM_EINVAL;
    {
        const vmm_real f[] = {ship->L,    ship->B,   ship->T,      ship->CB,    ship->volume,     ship->m,
                              ship->I_z,  ship->x_G, ship->rho,    ship->D,     ship->x_p,        ship->x_r,
                              ship->w_p0, ship->tdf, ship->lambda, ship->speed, ship->rudder_rate,
                              ship->rudder_eps, ship->rudder_kappa, ship->rudder_eta, ship->rudder_gamma_p,
                              ship->rudder_gamma_m, ship->rudder_l_R, ship->rudder_a_H, ship->rudder_x_H};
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
    return vmm_ship_plausible(ship, NULL);
}

vmm_status vmm_ship_rudder_defaults(vmm_ship *ship)
{
    if (!ship) return VMM_EINVAL;
    ship->rudder_eps = VMM_R(1.09);
    ship->rudder_kappa = VMM_R(0.50);
    ship->rudder_eta = VMM_R(0.626);
    ship->rudder_gamma_p = VMM_R(0.640);
    ship->rudder_gamma_m = VMM_R(0.395);
    ship->rudder_l_R = VMM_R(-0.710);
    ship->rudder_a_H = VMM_R(0.312);
    ship->rudder_x_H = VMM_R(-0.464);
    return VMM_OK;
}

vmm_status vmm_ship_rudder_check(const vmm_ship *ship, const char **field)
{
    static const char *const names[9] = {"rudder_eps",     "rudder_kappa", "rudder_eta",
                                         "rudder_gamma_p", "rudder_gamma_m", "rudder_l_R",
                                         "rudder_a_H",     "rudder_x_H",     "D"};
    vmm_real v[9], lo[9], hi[9];
    int i, open_lo[9];
    if (!ship) return VMM_EINVAL;
    v[0] = ship->rudder_eps;     lo[0] = VMM_R(0.0);  hi[0] = VMM_R(3.0);  open_lo[0] = 1;
    v[1] = ship->rudder_kappa;   lo[1] = VMM_R(0.0);  hi[1] = VMM_R(1.0);  open_lo[1] = 0;
    v[2] = ship->rudder_eta;     lo[2] = VMM_R(0.0);  hi[2] = VMM_R(1.0);  open_lo[2] = 1;
    v[3] = ship->rudder_gamma_p; lo[3] = VMM_R(0.0);  hi[3] = VMM_R(2.0);  open_lo[3] = 0;
    v[4] = ship->rudder_gamma_m; lo[4] = VMM_R(0.0);  hi[4] = VMM_R(2.0);  open_lo[4] = 0;
    v[5] = ship->rudder_l_R;     lo[5] = VMM_R(-2.0); hi[5] = VMM_R(0.0);  open_lo[5] = 0;
    v[6] = ship->rudder_a_H;     lo[6] = VMM_R(0.0);  hi[6] = VMM_R(0.999); open_lo[6] = 0;
    v[7] = ship->rudder_x_H;     lo[7] = VMM_R(-1.0); hi[7] = VMM_R(1.0);  open_lo[7] = 0;
    v[8] = ship->D;              lo[8] = VMM_R(0.0);  hi[8] = ship->L;     open_lo[8] = 1;
    for (i = 0; i < 9; i++) {
        if (!VMM_ISFINITE(v[i])) {
            if (field) *field = names[i];
            return VMM_ENONFINITE;
        }
        if (v[i] < lo[i] || v[i] > hi[i] || (open_lo[i] && v[i] == lo[i])) {
            if (field) *field = names[i];
            return VMM_EINVAL;
        }
    }
    return VMM_OK;
}
