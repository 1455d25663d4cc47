/* src/host/err.c -- error reports of the host layer (vmm/host/err.h). */
#include "vmm/host/err.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Length of the well-formed UTF-8 sequence at s[0..n) that encodes a code point which is not
 * a C1 control (U+0080..U+009F), or 0. */
static size_t utf8_len(const unsigned char *s, size_t n)
{
    size_t len, i;
    unsigned long cp;
    if (s[0] >= 0xC2 && s[0] <= 0xDF) {
        len = 2;
        cp = s[0] & 0x1Fu;
    } else if (s[0] >= 0xE0 && s[0] <= 0xEF) {
        len = 3;
        cp = s[0] & 0x0Fu;
    } else if (s[0] >= 0xF0 && s[0] <= 0xF4) {
        len = 4;
        cp = s[0] & 0x07u;
    } else return 0;
    if (len > n) return 0;
    for (i = 1; i < len; i++) {
        if ((s[i] & 0xC0u) != 0x80u) return 0;
        cp = (cp << 6) | (s[i] & 0x3Fu);
    }
    if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF))) return 0; /* overlong */
    if (cp >= 0xD800 && cp <= 0xDFFF) return 0;                                              /* surrogate */
    if (cp <= 0x9F) return 0; /* C1 control (0xC2 0x80..0x9F) */
    return len;
}

size_t vmm_escape(char *dst, size_t size, const char *src)
{
    const unsigned char *s = (const unsigned char *)src;
    size_t n = strlen(src), i = 0, o = 0;
    if (size == 0) return 0;
    while (i < n) {
        unsigned char c = s[i];
        char e[8];
        size_t el, ul = 0;
        if (c >= 0x20 && c < 0x7F) {
            e[0] = (char)c;
            el = 1;
        } else if (c == '\n') {
            memcpy(e, "\\n", 2);
            el = 2;
        } else if (c == '\r') {
            memcpy(e, "\\r", 2);
            el = 2;
        } else if (c == '\t') {
            memcpy(e, "\\t", 2);
            el = 2;
        } else if (c >= 0x80 && (ul = utf8_len(s + i, n - i)) > 0) {
            memcpy(e, s + i, ul);
            el = ul;
        } else {
            snprintf(e, sizeof e, "\\x%02x", c);
            el = 4;
        }
        if (o + el >= size) break; /* never a cut escape or character */
        memcpy(dst + o, e, el);
        o += el;
        i += ul ? ul : 1;
    }
    dst[o] = '\0';
    return o;
}

/* Formats into err->msg through vmm_escape. */
static void set_msg(vmm_err *err, const char *fmt, va_list ap)
{
    char raw[sizeof err->msg];
    vsnprintf(raw, sizeof raw, fmt, ap);
    vmm_escape(err->msg, sizeof err->msg, raw);
}

int vmm_err_set(vmm_err *err, const char *fmt, ...)
{
    va_list ap;
    if (!err) return -1;
    va_start(ap, fmt);
    set_msg(err, fmt, ap);
    va_end(ap);
    err->sample = -1;
    return -1;
}

int vmm_err_set_sample(vmm_err *err, size_t k, const char *fmt, ...)
{
    va_list ap;
    if (!err) return -1;
    va_start(ap, fmt);
    set_msg(err, fmt, ap);
    va_end(ap);
    err->sample = (long)k;
    return -1;
}

int vmm_err_prefix(vmm_err *err, const char *fmt, ...)
{
    char pre[512], old[sizeof err->msg], raw[sizeof err->msg];
    va_list ap;
    if (!err) return -1;
    va_start(ap, fmt);
    vsnprintf(pre, sizeof pre, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    old[sizeof old - 1] = '\0';
    snprintf(raw, sizeof raw, "%s: %s", pre, old);
    /* the old message is escaped already, and escaping is idempotent on escaped text */
    vmm_escape(err->msg, sizeof err->msg, raw);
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
