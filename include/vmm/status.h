/* vmm/status.h -- the status code every vmm function returns. */
#ifndef VMM_STATUS_H
#define VMM_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum vmm_status {
    VMM_OK = 0,
    VMM_EINVAL,     /* an argument is out of its domain (NULL, size 0, dt <= 0, ...) */
    VMM_ENONFINITE, /* an input or a result is NaN or infinite */
    VMM_ENOTPD,     /* a matrix that must be symmetric positive definite is not */
    VMM_ESINGULAR,  /* a matrix is singular or numerically rank deficient */
    VMM_ESPEED,     /* total speed below VMM_MIN_SPEED: the prime system is undefined */
    VMM_ERANGE,     /* an index or size exceeds a compile-time maximum */
    VMM_EREJECTED,  /* a measurement was rejected by the chi-square gate (state unchanged) */
    VMM_EDIVERGED,  /* an iteration or a filter diverged */
    VMM_ENOTFOUND,  /* a named item (term, column) does not exist */
    VMM_EBUFFER,    /* a caller buffer is too small or a message is truncated/malformed */
    VMM_EFORMAT,    /* malformed input (wire format, fingerprint) */
    VMM_STATUS_COUNT
} vmm_status;

/* A static, human-readable text for a status code; never NULL. */
const char *vmm_status_str(vmm_status s);

#ifdef __cplusplus
}
#endif

#endif
