#include "vmm/status.h"

const char *vmm_status_str(vmm_status s)
{
    switch (s) {
    case VMM_OK: return "ok";
    case VMM_EINVAL: return "invalid argument";
    case VMM_ENONFINITE: return "non-finite value";
    case VMM_ENOTPD: return "matrix not positive definite";
    case VMM_ESINGULAR: return "singular or rank-deficient matrix";
    case VMM_ESPEED: return "speed below the prime-system minimum";
    case VMM_ERANGE: return "size exceeds compile-time maximum";
    case VMM_EREJECTED: return "measurement rejected by gate";
    case VMM_EDIVERGED: return "diverged";
    case VMM_ENOTFOUND: return "not found";
    case VMM_EBUFFER: return "buffer too small or message truncated";
    case VMM_EFORMAT: return "malformed input";
    case VMM_STATUS_COUNT: break;
    }
    return "unknown status";
}
