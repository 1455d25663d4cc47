/*
 * vmm/host/err.h -- error reports of the host layer: one message naming file, line and field.
 */
#ifndef VMM_HOST_ERR_H
#define VMM_HOST_ERR_H

#include <stdarg.h>

typedef struct vmm_err {
    char msg[1024];
} vmm_err;

/* printf-style: sets err->msg (err may be NULL). Returns -1 so callers can `return vmm_err_set(...)`. */
int vmm_err_set(vmm_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Prefixes the existing message: "prefix: old message". Returns -1. */
int vmm_err_prefix(vmm_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* The shortest %.Ng (N = 15..17) of v that reads back as the same double, written to buf (at
 * least 32 chars); returns buf. For messages and for files that must round-trip. */
const char *vmm_shortest_g(char *buf, double v);

#endif
