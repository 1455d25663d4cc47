/*
 * vmm/prime.h -- the prime system (method.md sec. 2). Denominators use the instantaneous
 * total speed V = sqrt(u^2 + v^2) [m/s], the length L [m] and the density rho [kg/m^3].
 */
#ifndef VMM_PRIME_H
#define VMM_PRIME_H

#ifdef __cplusplus
extern "C" {
#endif

#include "vmm/config.h"
#include "vmm/status.h"

typedef enum vmm_prime_kind {
    VMM_P_LENGTH,
    VMM_P_AREA,
    VMM_P_VOLUME,
    VMM_P_MASS,
    VMM_P_INERTIA,
    VMM_P_VELOCITY,
    VMM_P_ANGULAR_VELOCITY,
    VMM_P_ACCELERATION,
    VMM_P_ANGULAR_ACCELERATION,
    VMM_P_FORCE,
    VMM_P_MOMENT,
    VMM_P_TIME,
    VMM_P_ANGLE,
    VMM_P_DENSITY
} vmm_prime_kind;

/* The denominator of a quantity kind: SI = prime * denominator (L [m], rho [kg/m^3], V [m/s]).
 * V is only read for the kinds that depend on it (velocity .. time): VMM_ESPEED if it is below
 * VMM_MIN_SPEED, VMM_ENONFINITE if it is not finite; VMM_EINVAL for L <= 0 or rho <= 0 or an
 * unknown kind. */
vmm_status vmm_prime_denominator(vmm_real *den, vmm_prime_kind kind, vmm_real L, vmm_real rho, vmm_real V);
/* dst = src / denominator (to prime). Errors as vmm_prime_denominator, VMM_ENONFINITE for a
 * non-finite result; dst unchanged on error. */
vmm_status vmm_prime(vmm_real *dst, vmm_real src, vmm_prime_kind kind, vmm_real L, vmm_real rho, vmm_real V);
/* dst = src * denominator (back to SI). Errors as vmm_prime. */
vmm_status vmm_unprime(vmm_real *dst, vmm_real src, vmm_prime_kind kind, vmm_real L, vmm_real rho,
                       vmm_real V);
/* Total speed V = sqrt(u^2 + v^2); VMM_ESPEED below VMM_MIN_SPEED (V is still written). */
vmm_status vmm_total_speed(vmm_real *V, vmm_real u, vmm_real v);

#ifdef __cplusplus
}
#endif

#endif
