/* src/host/err.c -- error reports of the host layer (vmm/host/err.h). */
#include "vmm/host/err.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int vmm_err_set(vmm_err *err, const char *fmt, ...)
{
    va_list ap;
    if (!err) return -1;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    err->sample = -1;
    return -1;
}

int vmm_err_set_sample(vmm_err *err, size_t k, const char *fmt, ...)
{
    va_list ap;
    if (!err) return -1;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    err->sample = (long)k;
    return -1;
}

int vmm_err_prefix(vmm_err *err, const char *fmt, ...)
{
    char pre[512], old[sizeof err->msg];
    va_list ap;
    if (!err) return -1;
    va_start(ap, fmt);
    vsnprintf(pre, sizeof pre, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    old[sizeof old - 1] = '\0';
    snprintf(err->msg, sizeof err->msg, "%s: %s", pre, old);
    return -1;
}

const char *vmm_shortest_g(char *buf, double v)
{
    int prec;
    for (prec = 15; prec < 17; prec++) {
        snprintf(buf, 32, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) return buf;
    }
    snprintf(buf, 32, "%.17g", v);
    return buf;
}
