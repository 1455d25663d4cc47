/* tools/opts.h -- the one option parser of the vmm commands: a table of options per command.
 *
 * Syntax: long options `--name VALUE` and `--name=VALUE`; flags take no value (`--flag=x` is an
 * error); an option given twice keeps its last value (OPT_LIST: every value); `--` ends the
 * options; any other argument (including a lone `-`, standard input or output) is positional. `-h` and `--help` print the command's help text on stdout and stop
 * the parse (before any check of required options). Errors -- unknown option, missing value,
 * bad number, value out of range, unknown choice, a picture that is not .svg or .png, too many
 * positionals -- print
 * "vmm CMD: ... (see 'vmm help CMD')" on stderr; all of them are usage errors (exit 2).
 * Numbers are strict: the whole string, finite; integers reject fractions and overflow and must
 * lie within the option's documented range. */
#ifndef VMM_TOOLS_OPTS_H
#define VMM_TOOLS_OPTS_H

#include <stdio.h>

typedef enum {
    OPT_FLAG,   /* no value: *(int *)dst = 1 */
    OPT_STR,    /* *(const char **)dst = value */
    OPT_LIST,   /* repeatable: appended to *(opt_list *)dst */
    OPT_REAL,   /* *(double *)dst = finite number, lo <= v <= hi */
    OPT_INT,    /* *(int *)dst = whole number, lo <= v <= hi */
    OPT_I64,    /* *(long long *)dst = whole number, lo <= v <= hi */
    OPT_CHOICE, /* *(int *)dst = index of the value in choices ("a|b|c") */
    OPT_PICTURE /* *(const char **)dst = a picture's path ending in .svg or .png (as the plots
                   require: vmm_plot_script_path), or "-" (left to the command); any other
                   extension is a usage error */
} opt_kind;

typedef struct opt_list {
    const char **v; /* argc entries, caller-owned (opts_list_alloc) */
    int n;
} opt_list;

typedef struct opt_spec {
    const char *name; /* "--ship" */
    opt_kind kind;
    void *dst;
    int *seen;           /* may be NULL: set to 1 when the option is given */
    double lo, hi;       /* OPT_REAL, OPT_INT, OPT_I64: the accepted range (inclusive) */
    const char *choices; /* OPT_CHOICE: "cvode|rk4" */
} opt_spec;

/* A table ends with an entry whose name is NULL. */
#define OPT_END                                                                                              \
    {                                                                                                        \
        NULL, OPT_FLAG, NULL, NULL, 0, 0, NULL                                                               \
    }

/* Results of opts_parse. */
#define OPTS_OK    0
#define OPTS_HELP  1 /* help printed: the command exits 0 */
#define OPTS_USAGE 2 /* usage error printed: the command exits 2 */

/* Parses argv[first..argc) against the option tables (a NULL-terminated list `tables`, each table
 * ended by OPT_END; the first table naming an option wins). pos->v must have room for argc
 * entries (opts_list_alloc) or for max_pos.
 * Positional arguments go to pos (may be NULL: then none is accepted); at most max_pos of them
 * (0: any number). Strings point into argv. */
int opts_parse(const char *cmd, const char *help, const opt_spec *const *tables, int argc, char **argv,
               int first, opt_list *pos, int max_pos);
/* Allocates room for argc strings in l (n = 0). -1 on allocation failure (printed). */
int opts_list_alloc(opt_list *l, const char *cmd, int argc);
void opts_list_free(opt_list *l);
/* Prints "vmm CMD: MESSAGE (see 'vmm help CMD')" on stderr and returns OPTS_USAGE. */
int opts_usage(const char *cmd, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* "-" as an input file name: standard input ("/dev/stdin"); other paths unchanged. */
const char *opts_in_path(const char *path);
/* 1 when path is "-". */
int opts_is_stdio(const char *path);

#endif
