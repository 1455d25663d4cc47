/*
 * vmm/host/err.h -- error reports of the host layer: one message naming file, line and field.
 */
#ifndef VMM_HOST_ERR_H
#define VMM_HOST_ERR_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stdarg.h>
#include <stddef.h>

typedef struct vmm_err {
    char msg[1024];
    long sample; /* the row or sample index the error is about (set by vmm_err_set_sample,
                        read by vmm_err_prefix_run in vmm/host/run.h to name the file line);
                        -1: none */
} vmm_err;

/* Every message (vmm_err_set, vmm_err_set_sample, vmm_err_prefix) goes through vmm_escape once
 * when formatted, so text quoted from a file or a path never reaches a terminal as a control
 * sequence. */

/* An empty error: `vmm_err err = VMM_ERR_INIT;` */
#define VMM_ERR_INIT                                                                                         \
    {                                                                                                        \
        {0}, -1                                                                                              \
    }

/* printf-style: sets err->msg and err->sample = -1 (err may be NULL). Returns -1 so callers can
 * `return vmm_err_set(...)`. */
int vmm_err_set(vmm_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* vmm_err_set for an error about sample (row) k of a series: also sets err->sample = k, so that
 * the caller holding the file can name its line (vmm_err_prefix_run). Returns -1. */
int vmm_err_set_sample(vmm_err *err, size_t k, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Prefixes the existing message: "prefix: old message" (err->sample is kept). Returns -1. */
int vmm_err_prefix(vmm_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Copies the NUL-terminated src to dst[size] with every byte that could act on a terminal
 * escaped: printable ASCII (0x20..0x7E) is kept; newline, CR and tab become \n \r \t; other
 * bytes below 0x20, DEL (0x7F) and every byte >= 0x80 that is not part of a well-formed UTF-8
 * character become \xhh (two lower-case hex digits); well-formed UTF-8 characters are kept,
 * except the C1 controls U+0080..U+009F (e.g. the 8-bit CSI), which are escaped byte by byte.
 * A backslash is kept as is. Truncates at a whole escape or character; dst is always
 * terminated (size > 0). Escaping escaped text changes nothing. src and dst must not overlap.
 * Returns the length written. */
size_t vmm_escape(char *dst, size_t size, const char *src);

/* The shortest %.Ng (N = 15..17) of v that reads back as the same double, written to buf (at
 * least 32 chars); returns buf. For messages and for files that must round-trip. */
const char *vmm_shortest_g(char *buf, double v);

#ifdef __cplusplus
}
#endif

#endif
