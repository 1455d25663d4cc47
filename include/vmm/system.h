/*
 * vmm/system.h -- a ship + model pair ready for evaluation (src/system.c): the prime mass
 * matrix precomputed, the thrust entering the model (given or from the propeller model), and
 * the state derivative f(x, c) with its analytic Jacobian (method.md sec. 3-5).
 */
#ifndef VMM_SYSTEM_H
#define VMM_SYSTEM_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"
#include "vmm/ship.h"
#include "vmm/dynamics.h"
#include "vmm/model.h"

/* How the thrust that enters the model is obtained from the controls. */
typedef enum vmm_thrust_source {
    VMM_THRUST_GIVEN = 0,   /* controls.thrust [N] as given */
    VMM_THRUST_FROM_REV = 1 /* predicted by the propeller model from u, v, r, delta and controls.rev */
} vmm_thrust_source;

/* A ship + model pair ready for evaluation, with the prime mass matrix precomputed. */
typedef struct vmm_system {
    vmm_ship ship;
    vmm_model model;
    vmm_thrust_source thrust_source;
    /* precomputed (prime): m', I_z', x_G', the mass-matrix entries and S (sec. 3) */
    vmm_real m_p, Iz_p, xG_p;
    vmm_real Mu;                 /* m' - Xudot' */
    vmm_real Mvv, Mvr, Mrv, Mrr; /* (m'-Yvdot'), (m'x_G'-Yrdot'), (m'x_G'-Nvdot'), (I_z'-Nrdot') */
    vmm_real S;                  /* Mvv*Mrr - Mvr*Mrv */
    /* further precomputed values (additions; set by vmm_system_init, do not edit) */
    vmm_real iMu;         /* 1 / Mu */
    vmm_real Minv[4];     /* inverse of [[Mvv, Mvr], [Mrv, Mrr]], row-major */
    vmm_real half_rho_L2; /* 1/2 rho L^2 [kg/m]: the force denominator is half_rho_L2 V^2 */
    vmm_real iL, iL2;     /* 1/L [1/m], 1/L^2 [1/m^2] */
    int uses_thrust;      /* nonzero when some term of the model contains T' */
    int has_rudder;       /* nonzero when the model has a rudder term (Xrudder, Yrudder/Nrudder) */
} vmm_system;

/* Copies ship and model into sys and precomputes; the copy's tied Y terms are recomputed
 * from N (vmm_model_apply_ties). Any later change of sys->model or sys->ship needs a new
 * vmm_system_init. VMM_ESINGULAR when S or Mu is ~0; VMM_EINVAL for a ship failing
 * vmm_ship_check or VMM_THRUST_FROM_REV without a propeller model; VMM_ERANGE for a term
 * exponent above 4. sys must not alias ship or model. */
vmm_status vmm_system_init(vmm_system *sys, const vmm_ship *ship, const vmm_model *model,
                           vmm_thrust_source thrust_source);

/* The state derivative and, if dfdx != NULL, its analytic Jacobian (vmm_dynamics_fn with
 * ctx = const vmm_system *). x[6] SI (m, m, rad, m/s, m/s, rad/s); xdot[6] SI per second;
 * dfdx[36] row-major d xdot_i / d x_j. The forces are evaluated in the prime system with the
 * instantaneous V; the Jacobian includes the chain rule through V in u', v', r', T' and, with
 * VMM_THRUST_FROM_REV, through the propeller thrust's dependence on u, v, r (delta and rev are
 * controls, not states). VMM_ESPEED when V = sqrt(u^2+v^2) < VMM_MIN_SPEED; VMM_ENONFINITE for
 * a non-finite input or result. xdot, dfdx, x must not alias. */
vmm_status vmm_system_f(const void *ctx, vmm_real *xdot, vmm_real *dfdx, const vmm_real *x,
                        const vmm_controls *c);

/* The thrust [N] the system uses for a state x[6] and controls (given, or predicted). */
vmm_status vmm_system_thrust(vmm_real *thrust, const vmm_system *sys, const vmm_real *x,
                             const vmm_controls *c);

#ifdef __cplusplus
}
#endif

#endif
