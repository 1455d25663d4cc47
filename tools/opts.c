/* tools/opts.c -- the one option parser of the vmm commands (opts.h). */
#include "opts.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "vmm/host/err.h"
#include "vmm/host/plot.h"

int opts_usage(const char *cmd, const char *fmt, ...)
{
    char msg[2048], shown_msg[4 * sizeof msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* as every vmm_err message: an argument's control characters never reach the terminal raw */
    (void)vmm_escape(shown_msg, sizeof shown_msg, msg);
    fprintf(stderr, "vmm %s: %s (see 'vmm help %s')\n", cmd, shown_msg, cmd);
    return OPTS_USAGE;
}

int opts_list_alloc(opt_list *l, const char *cmd, int argc)
{
    l->n = 0;
    l->v = calloc((size_t)(argc > 0 ? argc : 1), sizeof *l->v);
    if (!l->v) {
        fprintf(stderr, "vmm %s: out of memory\n", cmd);
        return -1;
    }
    return 0;
}

void opts_list_free(opt_list *l)
{
    free((void *)l->v);
    l->v = NULL;
    l->n = 0;
}

int opts_is_stdio(const char *path)
{
    return path && !strcmp(path, "-");
}

const char *opts_in_path(const char *path)
{
    return opts_is_stdio(path) ? "/dev/stdin" : path;
}

/* A whole number in [lo, hi]: digits with an optional sign, nothing else; no overflow. */
static int parse_whole(long long *v, const char *s, double lo, double hi)
{
    char *end;
    long long x;
    const char *p = s;
    if (*p == '+' || *p == '-') p++;
    if (*p < '0' || *p > '9') return -1;
    errno = 0;
    x = strtoll(s, &end, 10);
    if (*end || errno == ERANGE) return -1;
    if ((double)x < lo || (double)x > hi) return -1;
    /* the double comparison rounds near 2^63: compare exactly at the ends */
    if (hi < 9.2e18 && x > (long long)hi) return -1;
    if (lo > -9.2e18 && x < (long long)lo) return -1;
    *v = x;
    return 0;
}

static int parse_real(double *v, const char *s)
{
    char *end;
    double x;
    const char *p = s;
    while (*p == ' ' || *p == '\t') p++;
    if (!*p) return -1;
    errno = 0;
    x = strtod(s, &end);
    if (end == s || *end || !isfinite(x)) return -1;
    /* hex floats are not numbers here */
    if (strchr(s, 'x') || strchr(s, 'X')) return -1;
    *v = x;
    return 0;
}

static void range_text(char *buf, size_t size, const opt_spec *o)
{
    int lo_inf = o->lo <= -HUGE_VAL, hi_inf = o->hi >= HUGE_VAL;
    if (o->kind == OPT_REAL) {
        if (lo_inf && hi_inf) snprintf(buf, size, "a finite number");
        else if (hi_inf) snprintf(buf, size, "a number >= %g", o->lo);
        else if (lo_inf) snprintf(buf, size, "a number <= %g", o->hi);
        else snprintf(buf, size, "a number %g..%g", o->lo, o->hi);
    } else {
        snprintf(buf, size, "a whole number %.0f..%.0f", o->lo, o->hi);
    }
}

static const opt_spec *find(const opt_spec *const *tables, const char *name, size_t len)
{
    size_t t;
    for (t = 0; tables && tables[t]; t++) {
        const opt_spec *o;
        for (o = tables[t]; o->name; o++)
            if (strlen(o->name) == len && !strncmp(o->name, name, len)) return o;
    }
    return NULL;
}

/* A bad value as the message shows it: as given, or quoted when empty or with a blank in it
 * (else "got  " shows nothing) */
static const char *shown(char *buf, size_t size, const char *v)
{
    if (*v && !strpbrk(v, " \t\r\n")) return v;
    snprintf(buf, size, "'%s'", v);
    return buf;
}

static int set_value(const char *cmd, const opt_spec *o, const char *v)
{
    char sv[256];
    char why[96];
    switch (o->kind) {
    case OPT_FLAG: *(int *)o->dst = 1; return 0;
    case OPT_STR: *(const char **)o->dst = v; return 0;
    case OPT_PICTURE: {
        char gp[4096];
        vmm_err e = VMM_ERR_INIT;
        if (!opts_is_stdio(v) && vmm_plot_script_path(gp, sizeof gp, v, &e))
            return opts_usage(cmd, "option %s: %s", o->name, e.msg);
        *(const char **)o->dst = v;
        return 0;
    }
    case OPT_LIST: {
        opt_list *l = (opt_list *)o->dst;
        l->v[l->n++] = v;
        return 0;
    }
    case OPT_REAL: {
        double x;
        if (parse_real(&x, v) || x < o->lo || x > o->hi) {
            range_text(why, sizeof why, o);
            return opts_usage(cmd, "%s: expected %s, got %s", o->name, why, shown(sv, sizeof sv, v));
        }
        *(double *)o->dst = x;
        return 0;
    }
    case OPT_INT:
    case OPT_I64: {
        long long x;
        if (parse_whole(&x, v, o->lo, o->hi)) {
            range_text(why, sizeof why, o);
            return opts_usage(cmd, "%s: expected %s, got %s", o->name, why, shown(sv, sizeof sv, v));
        }
        if (o->kind == OPT_INT) *(int *)o->dst = (int)x;
        else *(long long *)o->dst = x;
        return 0;
    }
    case OPT_CHOICE: {
        const char *c = o->choices;
        size_t n = strlen(v);
        int k = 0;
        while (c && *c) {
            const char *bar = strchr(c, '|');
            size_t len = bar ? (size_t)(bar - c) : strlen(c);
            if (len == n && !strncmp(c, v, n)) {
                *(int *)o->dst = k;
                return 0;
            }
            k++;
            c = bar ? bar + 1 : c + len;
        }
        return opts_usage(cmd, "%s: expected %s, got %s", o->name, o->choices, shown(sv, sizeof sv, v));
    }
    }
    return opts_usage(cmd, "option %s: internal error", o->name);
}

int opts_parse(const char *cmd, const char *help, const opt_spec *const *tables, int argc, char **argv,
               int first, opt_list *pos, int max_pos)
{
    int i, only_pos = 0;
    for (i = first; i < argc; i++) {
        const char *a = argv[i], *eq, *v = NULL;
        const opt_spec *o;
        size_t len;
        if (only_pos || a[0] != '-' || a[1] == '\0') {
            if (!pos) return opts_usage(cmd, "unexpected argument '%s'", a);
            if (max_pos > 0 && pos->n >= max_pos)
                return opts_usage(cmd, "unexpected argument '%s' (at most %d)", a, max_pos);
            pos->v[pos->n++] = a;
            continue;
        }
        if (!strcmp(a, "--")) {
            only_pos = 1;
            continue;
        }
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            printf("%s\n", help);
            fflush(stdout);
            return OPTS_HELP;
        }
        if (a[1] != '-') return opts_usage(cmd, "unknown option '%s'", a);
        eq = strchr(a, '=');
        len = eq ? (size_t)(eq - a) : strlen(a);
        o = find(tables, a, len);
        if (!o) {
            if (eq) return opts_usage(cmd, "unknown option '%.*s'", (int)len, a);
            return opts_usage(cmd, "unknown option '%s'", a);
        }
        if (o->kind == OPT_FLAG) {
            if (eq) return opts_usage(cmd, "option %s takes no value", o->name);
        } else if (eq) {
            v = eq + 1;
        } else {
            if (i + 1 >= argc) return opts_usage(cmd, "option %s needs a value", o->name);
            v = argv[++i];
        }
        if ((o->kind == OPT_STR || o->kind == OPT_PICTURE) && v && !*v)
            return opts_usage(cmd, "option %s: empty value", o->name);
        if (set_value(cmd, o, v)) return OPTS_USAGE;
        if (o->seen) *o->seen = 1;
    }
    return OPTS_OK;
}
