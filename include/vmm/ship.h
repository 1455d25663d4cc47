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
    vmm_real L;           /* length between perpendiculars [m] */
    vmm_real B;           /* beam [m] */
    vmm_real T;           /* draught [m] */
    vmm_real CB;          /* block coefficient [-] */
    vmm_real volume;      /* displacement volume [m^3] */
    vmm_real m;           /* mass [kg] */
    vmm_real I_z;         /* yaw moment of inertia [kg m^2] */
    vmm_real x_G;         /* centre of gravity from midship [m] */
    vmm_real rho;         /* water density [kg/m^3] */
    int n_prop;           /* number of propellers */
    vmm_real D;           /* propeller diameter [m] */
    vmm_real x_p;         /* propeller x position [m] (negative aft) */
    vmm_real x_r;         /* rudder x position [m] (negative aft) */
    vmm_real w_p0;        /* wake fraction in straight ahead [-] */
    vmm_real tdf;         /* thrust deduction factor t_df; X_T = 1 - tdf */
    vmm_real lambda;      /* model scale [-] */
    vmm_real speed;       /* default approach speed for manoeuvres [m/s] */
    vmm_real rudder_rate; /* default rudder rate for manoeuvres [deg/s], model scale */
    int has_propeller;    /* nonzero when kt and wake coefficients below are valid */
    vmm_real kt[3];       /* K_T = kt[2] J^2 + kt[1] J + kt[0]  (kt0, kt1, kt2) */
    vmm_real wake_pos[4]; /* C1..C4 for beta_p > 0 */
    vmm_real wake_neg[4]; /* C1..C4 for beta_p <= 0 */
    /* The rudder's inflow (MMG, Yasukawa & Yoshimura 2015), used only by the rudder terms
       Xrudder Yrudder Nrudder (vmm/model.h; the slipstream from the thrust, w_P = w_p0, D/L):
       eta = D / H_R, u_R = eps u_P sqrt(eta (1 + kappa (sqrt(1 + C_Th) - 1))^2 + 1 - eta),
       beta_R = beta - l_R' r', v_R = U gamma_R beta_R, gamma_R = rudder_gamma_p (beta_R > 0),
       rudder_gamma_m (beta_R < 0); the Y/N tie Y = N (1 + a_H) / (x_r' + a_H x_H').
       Ship files give them optionally (defaults vmm_ship_rudder_defaults of vmm/host/io.h:
       the published KVLCC2 values); a ship built by hand has them 0, and a rudder term then refuses it
       (vmm_ship_rudder_check). */
    vmm_real rudder_eps;     /* flow-speed ratio epsilon [-], > 0 */
    vmm_real rudder_kappa;   /* slipstream factor kappa [-], in [0, 1] */
    vmm_real rudder_eta;     /* D / H_R [-], in (0, 1] */
    vmm_real rudder_gamma_p; /* flow straightening gamma_R for beta_R > 0 [-], in [0, 2] */
    vmm_real rudder_gamma_m; /* flow straightening gamma_R for beta_R < 0 [-], in [0, 2] */
    vmm_real rudder_l_R;     /* l_R' [-] (primed by L), in [-2, 0] */
    vmm_real rudder_a_H;     /* hull force increase a_H [-], in [0, 1) */
    vmm_real rudder_x_H;     /* its position x_H' [-] (primed by L), in [-1, 1] */
} vmm_ship;

/* Checks the rudder-inflow fields (ranges above): VMM_OK, or VMM_EINVAL (out of
 * its range, or NaN) with *field (may be NULL) the first such field's name (static string, e.g.
 * "rudder_gamma_p"; "D" outside (0, 127] m, "w_p0" outside [0, 1): the slipstream needs them, with or
 * without a propeller model), or VMM_ESINGULAR with *field "rudder_x_H" when the tie's denominator
 * x_r' + a_H x_H' (x_r' = x_r / L) is 0 or of the sign opposite to x_r' (Yrudder would be
 * infinite, 0 or of the wrong sign). */
vmm_status vmm_ship_rudder_check(const vmm_ship *ship, const char **field);

/* Plausibility bounds of a ship (vmm_ship_plausible): the mass against the displaced water,
 * m / (rho volume) in [0.5, 2]; the yaw inertia against the length, I_z / (m L^2) in
 * [0.001, 1] (a slender hull has about 0.06); B < L and T < L. */
#define VMM_SHIP_MASS_RATIO_MIN VMM_R(0.5)
#define VMM_SHIP_MASS_RATIO_MAX VMM_R(2.0)
#define VMM_SHIP_IZ_RATIO_MIN   VMM_R(0.001)
#define VMM_SHIP_IZ_RATIO_MAX   VMM_R(1.0)

/* The first plausibility bound a ship breaks (for a message naming it). */
typedef struct vmm_ship_issue {
    const char *field; /* the field blamed: "m", "I_z", "B" or "T" (static string) */
    const char *ratio; /* what is bounded, e.g. "m / (rho volume)" (static string) */
    vmm_real value;    /* its value */
    vmm_real lo, hi;   /* the allowed range [lo, hi] */
} vmm_ship_issue;

/* Checks the plausibility bounds above on a ship whose L, B, T, volume, m, I_z, rho are finite
 * and positive (call vmm_ship_check for the full check). VMM_OK, or VMM_ERANGE with *issue
 * (may be NULL) naming the first bound broken, in the order m, I_z, B, T. */
vmm_status vmm_ship_plausible(const vmm_ship *ship, vmm_ship_issue *issue);

/* Checks that a ship description is physically usable: every real but the rudder inflow's
 * (vmm_ship_rudder_check, where a rudder term needs them) finite (VMM_ENONFINITE);
 * L, B, T, CB (<= 1), volume, m, I_z, rho, lambda > 0; n_prop >= 0; tdf < 1; speed and
 * rudder_rate >= 0; x_r != 0 (the rudder ties divide by it); with has_propeller: n_prop >= 1,
 * D > 0, 0 <= w_p0 < 1 and finite kt and wake coefficients (VMM_EINVAL otherwise); then the
 * plausibility bounds of vmm_ship_plausible (VMM_ERANGE). */
vmm_status vmm_ship_check(const vmm_ship *ship);

#ifdef __cplusplus
}
#endif

#endif
