/*
 * src/host/plot_script.c -- writing gnuplot scripts: numbers, quoted strings, data blocks, the
 * terminal and the common styles (see plot_internal.h).
 */
#include "plot_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const vmm_plot_palette[VMM_PLOT_NPAL] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e",
                                                     "#9467bd", "#8c564b", "#e377c2", "#17becf"};

const char *const vmm_plot_qname[VMM_NPQ] = {"x0", "y0", "psi", "r", "delta", "u", "v"};
const char *const vmm_plot_qlabel[VMM_NPQ] = {"x0 [m]",      "y0 [m]",  "psi [deg]", "r [deg/s]",
                                              "delta [deg]", "u [m/s]", "v [m/s]"};
const int vmm_plot_qdeg[VMM_NPQ] = {0, 0, 1, 1, 1, 0, 0};

const char *vmm_plot_base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

const char *vmm_plot_in_path(const vmm_plot_input *in, size_t k, char *tmp, size_t size)
{
    if (in[k].path) return in[k].path;
    snprintf(tmp, size, "run %zu", k + 1);
    return tmp;
}

double vmm_plot_nice_step(double raw)
{
    double e, m;
    if (!(raw > 0)) return 1;
    e = pow(10, floor(log10(raw)));
    m = raw / e;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * e;
}

void vmm_gp_num(FILE *f, double v)
{
    if (isnan(v)) fputs("NaN", f);
    else fprintf(f, "%.17g", v);
}

static int is_control(unsigned char c)
{
    return c < 0x20 || c == 0x7f;
}

/* Bytes written as themselves inside a double-quoted literal. Everything else (quotes,
 * backslash, backquote, '@', '$', control characters, ...) becomes \ooo, which gnuplot decodes
 * only after the command line went through backquote and macro substitution. */
static int dq_plain(unsigned char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == ' ' ||
           c == '.' || c == '_' || c == '-' || c == '/' || c == '+' || c == ',' || c == ':' || c == '=' ||
           c >= 0x80;
}

void vmm_gp_string(FILE *f, const char *s)
{
    const unsigned char *p;
    int ctl = 0;
    for (p = (const unsigned char *)s; *p; p++) ctl |= is_control(*p);
    if (!ctl) {
        /* single quotes: only '' is special; no backquote or macro substitution inside */
        fputc('\'', f);
        for (p = (const unsigned char *)s; *p; p++) {
            if (*p == '\'') fputc('\'', f);
            fputc(*p, f);
        }
        fputc('\'', f);
        return;
    }
    fputc('"', f);
    for (p = (const unsigned char *)s; *p; p++) {
        if (dq_plain(*p)) fputc(*p, f);
        else fprintf(f, "\\%03o", (unsigned)*p);
    }
    fputc('"', f);
}

void vmm_gp_text(FILE *f, const char *s)
{
    const unsigned char *p;
    fputc('\'', f);
    for (p = (const unsigned char *)s; *p; p++) {
        if (is_control(*p)) continue;
        if (*p == '\'') fputc('\'', f);
        fputc(*p, f);
    }
    fputc('\'', f);
}

void vmm_gp_block(FILE *f, const char *name, const vmm_run *run, const int *cols, const char *const *colnames,
                  size_t nc)
{
    size_t i, j;
    fprintf(f, "$%s << EOD\n#", name);
    for (j = 0; j < nc; j++) fprintf(f, " %s", colnames[j]);
    fputc('\n', f);
    for (i = 0; i < run->n; i++) {
        for (j = 0; j < nc; j++) {
            if (j) fputc(' ', f);
            vmm_gp_num(f, cols[j] >= 0 ? VMM_RUN_AT(run, i, cols[j]) : NAN);
        }
        fputc('\n', f);
    }
    fputs("EOD\n\n", f);
}

void vmm_gp_runblock(FILE *f, int k, vmm_plot_runblk *rb)
{
    int cols[VMM_NPQ + 1], q, nc = 0;
    const char *names[VMM_NPQ + 1];
    char bname[32];
    cols[nc] = vmm_run_col(rb->run, "time");
    names[nc++] = "time";
    for (q = 0; q < VMM_NPQ; q++) {
        int c = vmm_run_col(rb->run, vmm_plot_qname[q]);
        rb->bcol[q] = 0;
        if (c < 0) continue;
        cols[nc] = c;
        names[nc] = vmm_plot_qname[q];
        rb->bcol[q] = ++nc;
    }
    snprintf(bname, sizeof bname, "run%d", k);
    vmm_gp_block(f, bname, rb->run, cols, names, (size_t)nc);
}

size_t vmm_gp_stride(size_t n, size_t max)
{
    size_t k;
    if (max < 1) max = 1;
    k = (n + max - 1) / max;
    return k < 1 ? 1 : k;
}

const char *vmm_gp_every_max(char *buf, size_t n, size_t max)
{
    size_t k = vmm_gp_stride(n, max);
    if (k <= 1) buf[0] = '\0';
    else snprintf(buf, 32, "every %zu ", k);
    return buf;
}

const char *vmm_gp_every(char *buf, size_t n)
{
    return vmm_gp_every_max(buf, n, VMM_PLOT_MAXPTS);
}

const char *vmm_gp_every_marks(char *buf, size_t n)
{
    return vmm_gp_every_max(buf, n, VMM_PLOT_MAXMARKS);
}

void vmm_gp_ycol(char *dst, size_t n, int c, int deg)
{
    if (deg) snprintf(dst, n, "($%d*180/pi)", c);
    else snprintf(dst, n, "%d", c);
}

void vmm_gp_terminal(FILE *f, int ext, const char *outbase, int w, int h)
{
    if (ext == 1) {
        fprintf(f,
                "set terminal svg size %d,%d dynamic enhanced font 'Arial,12' "
                "background '#ffffff'\n",
                w, h);
    } else {
        fprintf(f,
                "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
                "    set terminal pngcairo size %d,%d enhanced font 'Sans,10' background '#ffffff'\n"
                "} else {\n"
                "    set terminal png size %d,%d enhanced background '#ffffff'\n"
                "}\n",
                w, h, w, h);
    }
    fputs("set output (ARGC > 0 ? ARG1 : ", f);
    vmm_gp_string(f, outbase);
    fputs(")\nset encoding utf8\nset grid lc rgb '#dddddd'\nset key top right box samplen 2 spacing 1\n", f);
}

void vmm_gp_title(FILE *f, const vmm_plot_opts *o, const char *dflt)
{
    const char *t = o->title ? o->title : dflt;
    if (!t) return;
    fputs("set title ", f);
    vmm_gp_text(f, t);
    fputs(" noenhanced\n", f);
}

void vmm_gp_header(FILE *f, const char *what, const char *dir, const char *scriptbase, const char *input)
{
    fprintf(f, "# written by vmm (%s); redraw with: cd ", what);
    vmm_gp_string(f, dir);
    fputs(" && gnuplot ", f);
    vmm_gp_string(f, scriptbase);
    if (input) {
        fputs("\n# input: ", f);
        vmm_gp_string(f, input);
    }
    fputs("\n", f);
}

void vmm_gp_tics_for_range(FILE *f, const char *tics, double lo, double hi, int n)
{
    if (!(isfinite(lo) && isfinite(hi) && hi > lo) || n < 1) {
        fprintf(f, "set %s autofreq\n", tics);
        return;
    }
    fprintf(f, "set %s %.10g\n", tics, vmm_plot_nice_step((hi - lo) / n));
}

int vmm_plot_tokens(char *line, char **tok, int max)
{
    int n = 0;
    char *p = line;
    while (*p && n < max) {
        while (*p == ' ' || *p == '\t' || *p == '\r') p++;
        if (!*p) break;
        tok[n++] = p;
        while (*p && *p != ' ' && *p != '\t' && *p != '\r') p++;
        if (*p) *p++ = '\0';
    }
    return n;
}

int vmm_plot_num(double *v, const char *tok)
{
    char *e;
    if (!*tok) return -1;
    if (strcmp(tok, "not_reached") == 0) { /* a metric the manoeuvre did not reach (metrics.c) */
        *v = NAN;
        return 0;
    }
    *v = strtod(tok, &e);
    if (*e || isinf(*v)) return -1;
    return 0;
}

int vmm_plot_bound(double v, double lo, double hi, const char *unit, const char *name, size_t line,
                   const char *field, vmm_err *err)
{
    const char *sp = *unit ? " " : "";
    if (isnan(v) || (v >= lo && v <= hi)) return 0;
    return vmm_err_set(err, "%s:%zu: field '%s': implausible: %g%s%s, the plausible range is [%g, %g]%s%s",
                       name, line, field, v, sp, unit, lo, hi, sp, unit);
}

int vmm_plot_next_line(char *buf, size_t size, const char *text, size_t len, size_t *pos, size_t *lineno)
{
    size_t s = *pos, e = s, n;
    if (s >= len) return 0;
    while (e < len && text[e] != '\n') e++;
    n = e - s < size - 1 ? e - s : size - 1;
    memcpy(buf, text + s, n);
    buf[n] = '\0';
    *pos = e < len ? e + 1 : e;
    (*lineno)++;
    return 1;
}

void vmm_gp_text_wrap(FILE *f, const char *s, size_t maxc)
{
    size_t n = strlen(s), start = 0;
    char *part = malloc(n + 1);
    if (!part || maxc < 8 || n <= maxc) {
        free(part);
        vmm_gp_text(f, s);
        return;
    }
    while (start < n) {
        size_t end = n, k;
        if (n - start > maxc) { /* the last blank within maxc bytes, else a hard cut */
            end = start + maxc;
            for (k = end; k > start; k--)
                if (s[k] == ' ') break;
            if (k > start) end = k;
            /* never cut inside a UTF-8 sequence */
            while (end > start + 1 && end < n && ((unsigned char)s[end] & 0xC0) == 0x80) end--;
        }
        memcpy(part, s + start, end - start);
        part[end - start] = '\0';
        if (start) fputs(".\"\\n\".", f);
        vmm_gp_text(f, part);
        start = end;
        while (start < n && s[start] == ' ') start++;
    }
    free(part);
}
