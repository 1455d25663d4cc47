/*
 * vmm/ship.h -- the ship description (method.md sec. 13), SI at model scale.
 * x positions are from midship (L/2), positive forward.
 */
#ifndef VMM_SHIP_H
#define VMM_SHIP_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"

typedef struct vmm_ship {
    vmm_real L;        /* length between perpendiculars [m] */
    vmm_real B;        /* beam [m] */
    vmm_real T;        /* draught [m] */
    vmm_real CB;       /* block coefficient [-] */
    vmm_real volume;   /* displacement volume [m^3] */
    vmm_real m;        /* mass [kg] */
    vmm_real I_z;      /* yaw moment of inertia [kg m^2] */
    vmm_real x_G;      /* centre of gravity from midship [m] */
    vmm_real rho;      /* water density [kg/m^3] */
    int n_prop;        /* number of propellers */
    vmm_real D;        /* propeller diameter [m] */
    vmm_real x_p;      /* propeller x position [m] (negative aft) */
    vmm_real x_r;      /* rudder x position [m] (negative aft) */
    vmm_real w_p0;     /* wake fraction in straight ahead [-] */
    vmm_real tdf;      /* thrust deduction factor t_df; X_T = 1 - tdf */
    vmm_real lambda;   /* model scale [-] */
    vmm_real speed;    /* default approach speed for manoeuvres [m/s] */
    vmm_real rudder_rate; /* default rudder rate for manoeuvres [deg/s], model scale */
    int has_propeller; /* nonzero when kt and wake coefficients below are valid */
    vmm_real kt[3];    /* K_T = kt[2] J^2 + kt[1] J + kt[0]  (kt0, kt1, kt2) */
    vmm_real wake_pos[4]; /* C1..C4 for beta_p > 0 */
    vmm_real wake_neg[4]; /* C1..C4 for beta_p <= 0 */
} vmm_ship;

/* Checks that a ship description is physically usable: every real finite (VMM_ENONFINITE);
 * L, B, T, CB (<= 1), volume, m, I_z, rho, lambda > 0; n_prop >= 0; tdf < 1; speed and
 * rudder_rate >= 0; x_r != 0 (the rudder ties divide by it); with has_propeller: n_prop >= 1,
 * D > 0, 0 <= w_p0 < 1 and finite kt and wake coefficients (VMM_EINVAL otherwise). */
vmm_status vmm_ship_check(const vmm_ship *ship);

#ifdef __cplusplus
}
#endif

#endif
