/* prime.c -- the prime system (method.md sec. 2, vmm/prime.h). */
#include "vmm/prime.h"

vmm_status vmm_total_speed(vmm_real *V, vmm_real u, vmm_real v)
{
    vmm_real s;
    if (!V) return VMM_EINVAL;
    if (!VMM_ISFINITE(u) || !VMM_ISFINITE(v)) return VMM_ENONFINITE;
    s = VMM_SQRT(u * u + v * v);
    *V = s;
    return s >= VMM_MIN_SPEED ? VMM_OK : VMM_ESPEED;
}

vmm_status vmm_prime_denominator(vmm_real *den, vmm_prime_kind kind, vmm_real L, vmm_real rho, vmm_real V)
{
    const vmm_real hr = VMM_R(0.5) * rho;
    int needs_V;
    if (!den) return VMM_EINVAL;
    if (!(L > VMM_R(0.0)) || !(rho > VMM_R(0.0)) || !VMM_ISFINITE(L) || !VMM_ISFINITE(rho)) return VMM_EINVAL;
    switch (kind) {
    case VMM_P_VELOCITY:
    case VMM_P_ANGULAR_VELOCITY:
    case VMM_P_ACCELERATION:
    case VMM_P_ANGULAR_ACCELERATION:
    case VMM_P_FORCE:
    case VMM_P_MOMENT:
    case VMM_P_TIME: needs_V = 1; break;
    default: needs_V = 0; break;
    }
    if (needs_V) {
        if (!VMM_ISFINITE(V)) return VMM_ENONFINITE;
        if (!(V >= VMM_MIN_SPEED)) return VMM_ESPEED;
    }
    switch (kind) {
    case VMM_P_LENGTH: *den = L; break;
    case VMM_P_AREA: *den = L * L; break;
    case VMM_P_VOLUME: *den = L * L * L; break;
    case VMM_P_MASS: *den = hr * L * L * L; break;
    case VMM_P_INERTIA: *den = hr * L * L * L * L * L; break;
    case VMM_P_VELOCITY: *den = V; break;
    case VMM_P_ANGULAR_VELOCITY: *den = V / L; break;
    case VMM_P_ACCELERATION: *den = V * V / L; break;
    case VMM_P_ANGULAR_ACCELERATION: *den = V * V / (L * L); break;
    case VMM_P_FORCE: *den = hr * V * V * L * L; break;
    case VMM_P_MOMENT: *den = hr * V * V * L * L * L; break;
    case VMM_P_TIME: *den = L / V; break;
    case VMM_P_ANGLE: *den = VMM_R(1.0); break;
    case VMM_P_DENSITY: *den = hr; break;
    default: return VMM_EINVAL;
    }
    return VMM_OK;
}

vmm_status vmm_prime(vmm_real *dst, vmm_real src, vmm_prime_kind kind, vmm_real L, vmm_real rho, vmm_real V)
{
    vmm_real den;
    vmm_status st;
    if (!dst) return VMM_EINVAL;
    st = vmm_prime_denominator(&den, kind, L, rho, V);
    if (st != VMM_OK) return st;
    {
        const vmm_real y = src / den;
        if (!VMM_ISFINITE(y)) return VMM_ENONFINITE;
        *dst = y;
    }
    return VMM_OK;
}

vmm_status vmm_unprime(vmm_real *dst, vmm_real src, vmm_prime_kind kind, vmm_real L, vmm_real rho, vmm_real V)
{
    vmm_real den;
    vmm_status st;
    if (!dst) return VMM_EINVAL;
    st = vmm_prime_denominator(&den, kind, L, rho, V);
    if (st != VMM_OK) return st;
    {
        const vmm_real y = src * den;
        if (!VMM_ISFINITE(y)) return VMM_ENONFINITE;
        *dst = y;
    }
    return VMM_OK;
}
