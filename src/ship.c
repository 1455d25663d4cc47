/* ship.c -- validation of a ship description (vmm/ship.h). */
#include "vmm/ship.h"

#include <stddef.h>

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
                              ship->w_p0, ship->tdf, ship->lambda, ship->speed, ship->rudder_rate};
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

vmm_status vmm_ship_rudder_check(const vmm_ship *ship, const char **field)
{
    /* the fields, their ranges [lo, hi] and whether lo is excluded; D and w_p0 last: the
       slipstream's K = (4/pi) (L/D)^2 / (1 - w_P)^2 and u_R' ~ (1 - w_P) need them, with or
       without a propeller model */
    static const char *const name[10] = {"rudder_eps",     "rudder_kappa", "rudder_eta", "rudder_gamma_p",
                                         "rudder_gamma_m", "rudder_l_R",   "rudder_a_H", "rudder_x_H",
                                         "D",              "w_p0"};
    static const unsigned short off[10] = {
        offsetof(vmm_ship, rudder_eps),     offsetof(vmm_ship, rudder_kappa),
        offsetof(vmm_ship, rudder_eta),     offsetof(vmm_ship, rudder_gamma_p),
        offsetof(vmm_ship, rudder_gamma_m), offsetof(vmm_ship, rudder_l_R),
        offsetof(vmm_ship, rudder_a_H),     offsetof(vmm_ship, rudder_x_H),
        offsetof(vmm_ship, D),              offsetof(vmm_ship, w_p0)};
    static const signed char lo[10] = {0, 0, 0, 0, 0, -2, 0, -1, 0, 0}, hi[10] = {3, 1, 1, 2, 2, 0, 1, 1, 127, 1};
    static const unsigned char open_lo[10] = {1, 0, 1, 0, 0, 0, 0, 0, 1, 0},
                               open_hi[10] = {0, 0, 0, 0, 0, 0, 1, 0, 0, 1};
    int i;
    if (!ship) return VMM_EINVAL;
    for (i = 0; i < 10; i++) {
        const vmm_real v = *(const vmm_real *)(const void *)((const char *)ship + off[i]);
        const vmm_real a = (vmm_real)lo[i], b = (vmm_real)hi[i];
        /* NaN fails every comparison */
        if (!(open_lo[i] ? v > a : v >= a) || !(open_hi[i] ? v < b : v <= b)) {
            if (field) *field = name[i];
            return VMM_EINVAL;
        }
    }
    /* the rudder tie's denominator x_r' + a_H x_H' (vmm_model_set_flow): non-zero, x_r''s sign
       (times L > 0: x_r + a_H x_H' L) */
    if (!((ship->x_r + ship->rudder_a_H * ship->rudder_x_H * ship->L) * ship->x_r > VMM_R(0.0))) {
        if (field) *field = name[7];
        return VMM_ESINGULAR;
    }
    return VMM_OK;
}
