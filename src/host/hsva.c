/*
 * src/host/hsva.c -- HSVA KVLCC2 *.dat files to runs; see include/vmm/host/hsva.h for what the
 * columns carry and what the run holds.
 */
#include "vmm/host/hsva.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/config.h"
#define DEG2RAD VMM_DEG_D

/* Output columns, in order. */
enum {
    O_TIME,
    O_X0,
    O_Y0,
    O_PSI,
    O_U,
    O_V,
    O_R,
    O_DELTA,
    O_THRUST,
    O_REV,
    O_PHI,
    O_TORQUE,
    O_X0DOT,
    O_Y0DOT,
    O_N
};
static const char *const out_names[O_N] = {"time",  "x0",     "y0",  "psi", "u",      "v",      "r",
                                           "delta", "thrust", "rev", "phi", "torque", "x0_dot", "y0_dot"};
/* File columns. */
static const char *const in_names[VMM_HSVA_NCOL] = {"time", "x0", "y0",    "psi", "u",      "v",
                                                    "p",    "r",  "delta", "rev", "thrust", "torque"};

static int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/* Splits [s, e) into blank-separated fields; returns the count (fields beyond max are counted,
 * not stored). */
static size_t split(const char *s, const char *e, const char **fs, size_t *fn, size_t *fc, size_t max)
{
    size_t n = 0;
    const char *q = s;
    for (;;) {
        const char *b;
        while (q < e && is_blank(*q)) q++;
        if (q >= e) break;
        b = q;
        while (q < e && !is_blank(*q)) q++;
        if (n < max) {
            fs[n] = b;
            fn[n] = (size_t)(q - b);
            fc[n] = (size_t)(b - s) + 1;
        }
        n++;
    }
    return n;
}

int vmm_hsva_parse(vmm_run *run, const char *text, size_t len, const char *name, vmm_err *err)
{
    const char *p = text, *end = text + len;
    size_t line = 0, j;
    double tprev = 0.0;
    char q[200];
    if (!name) name = "<memory>";
    if (!run) return vmm_err_set(err, "%s: no run given", name);
    vmm_run_init(run);
    if (!text && len) return vmm_err_set(err, "%s: no text given", name);
    for (j = 0; j < O_N; j++)
        if (vmm_run_add_col(run, out_names[j]) != (int)j) goto nomem;
    if (!(run->lines = malloc(sizeof(size_t)))) goto nomem; /* keep file line numbers */
    run->lines[0] = 0;

    while (p < end) {
        const char *ls = p, *le;
        const char *fs[VMM_HSVA_NCOL];
        size_t fn[VMM_HSVA_NCOL], fc[VMM_HSVA_NCOL], nf;
        double in[VMM_HSVA_NCOL], row[O_N];
        double c, s;
        line++;
        le = memchr(p, '\n', (size_t)(end - p));
        if (!le) le = end;
        p = le < end ? le + 1 : end;
        if (memchr(ls, '\0', (size_t)(le - ls))) {
            vmm_err_set(err, "%s:%zu: NUL byte in the text (binary file?)", name, line);
            goto fail;
        }
        nf = split(ls, le, fs, fn, fc, VMM_HSVA_NCOL);
        if (line <= VMM_HSVA_HEADER_LINES) {
            /* header text: any bytes (Windows-1252 0xB0 degree sign); refuse a data row here */
            if (nf == VMM_HSVA_NCOL) {
                size_t k, numeric = 0;
                for (k = 0; k < nf; k++) {
                    double v;
                    numeric += vmm_parse_number(&v, fs[k], fn[k], 0, NULL) == 0;
                }
                if (numeric == nf) {
                    vmm_err_set(err,
                                "%s:%zu: expected %d header lines of text before the data, found a "
                                "data row (header missing?)",
                                name, line, VMM_HSVA_HEADER_LINES);
                    goto fail;
                }
            }
            continue;
        }
        if (nf == 0) continue; /* blank line (e.g. at the end) */
        if (nf != VMM_HSVA_NCOL) {
            vmm_err_set(err,
                        "%s:%zu: wrong number of fields: %zu, an HSVA row has %d (time x0 y0 psi u v p "
                        "r delta rev thrust torque)",
                        name, line, nf, VMM_HSVA_NCOL);
            goto fail;
        }
        for (j = 0; j < VMM_HSVA_NCOL; j++) {
            const char *why = "not a number";
            if (vmm_parse_number(&in[j], fs[j], fn[j], 0, &why)) {
                vmm_quote(q, sizeof q, fs[j], fn[j]);
                vmm_err_set(err, "%s:%zu:%zu: column '%s' (field %zu): %s: '%s'", name, line, fc[j],
                            in_names[j], j + 1, why, q);
                goto fail;
            }
        }
        if (run->n > 0 && !(in[0] > tprev)) {
            vmm_err_set(err,
                        "%s:%zu: column 'time': time %.9f %s the previous row's %.9f; time must "
                        "increase strictly",
                        name, line, in[0], in[0] == tprev ? "repeats" : "is before", tprev);
            goto fail;
        }
        /* the run reader's plausibility bounds (vmm/host/run.h), in the file's units */
        if (!(fabs(in[8]) <= VMM_RUN_DELTA_MAX / DEG2RAD)) {
            vmm_err_set(
                err,
                "%s:%zu:%zu: column 'delta' (field 9): implausible rudder angle %g deg; |delta| <= 90 "
                "deg is required",
                name, line, fc[8], in[8]);
            goto fail;
        }
        for (j = 1; j <= 2; j++)
            if (!(fabs(in[j]) <= VMM_RUN_POS_MAX)) {
                vmm_err_set(err,
                            "%s:%zu:%zu: column '%s' (field %zu): implausible position %g m; |%s| <= %g m is "
                            "required",
                            name, line, fc[j], in_names[j], j + 1, in[j], in_names[j], VMM_RUN_POS_MAX);
                goto fail;
            }
        tprev = in[0];
        row[O_TIME] = in[0];
        row[O_X0] = in[1];
        row[O_Y0] = in[2];
        row[O_PSI] = in[3] * DEG2RAD;
        c = cos(row[O_PSI]);
        s = sin(row[O_PSI]);
        row[O_U] = in[4] * c + in[5] * s;
        row[O_V] = -in[4] * s + in[5] * c;
        row[O_R] = in[6] * DEG2RAD;
        row[O_DELTA] = in[8] * DEG2RAD;
        row[O_THRUST] = in[10];
        row[O_REV] = in[9];
        row[O_PHI] = in[7] * DEG2RAD;
        row[O_TORQUE] = in[11];
        row[O_X0DOT] = in[4];
        row[O_Y0DOT] = in[5];
        if (vmm_run_append(run, row)) goto nomem;
        run->lines[run->n - 1] = line;
    }
    if (line < VMM_HSVA_HEADER_LINES) {
        vmm_err_set(err, "%s:%zu: %s: an HSVA file has %d header lines, then the data", name, line ? line : 1,
                    line ? "file ends inside the header" : "empty file", VMM_HSVA_HEADER_LINES);
        goto fail;
    }
    if (run->n == 0) {
        vmm_err_set(err, "%s:%zu: header only, no data rows", name, line);
        goto fail;
    }
    return 0;
nomem:
    vmm_err_set(err, "%s:%zu: out of memory", name, line);
fail:
    vmm_run_free(run);
    return -1;
}

int vmm_hsva_read(vmm_run *run, const char *path, vmm_err *err)
{
    char *text;
    size_t len;
    int rc;
    if (run) vmm_run_init(run);
    if (vmm_read_file(&text, &len, path, err)) return -1;
    rc = vmm_hsva_parse(run, text, len, path, err);
    free(text);
    return rc;
}
