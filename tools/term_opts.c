/* The term options of vmm identify and vmm cv (tools/term_opts.h). */
#include "term_opts.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "opts.h"
#include "vmm/host/err.h"
#include "vmm/host/io.h"

/* --terms of a model that is not custom: the free terms of target it keeps (as vmm_identify's
 * selection reads the list). -1 with err. */
static int check_selection(const vmm_model *target, const vmm_identify_opts *o, vmm_err *err)
{
    unsigned char keep[3][VMM_MAX_TERMS];
    char of[64];
    const char *p;
    size_t item, k;
    snprintf(of, sizeof of, "%s%s", vmm_model_kind_name(o->kind), o->add_terms ? " with --add-terms" : "");
    if (vmm_identify_term_selection(keep, target, o->free_terms, "option --terms", of, err)) return -1;
    /* a free term --add-terms brings and --terms leaves out would be fixed at 0: added for nothing */
    for (p = o->add_terms, item = 0; p;) {
        char name[VMM_NAME_MAX];
        const char *b;
        const size_t n = vmm_list_next_name(name, sizeof name, &p, &b);
        vmm_dof dof;
        if (!n) break;
        item++;
        if (n < sizeof name) {
            if (vmm_model_find_term(target, name, &dof, &k) == VMM_OK &&
                vmm_model_flags_c(target, dof)[k] == VMM_TERM_FREE && !keep[dof][k])
                return vmm_err_set(
                    err,
                    "option --add-terms: item %zu: field '%s': --terms leaves it out, so it would be "
                    "fixed at 0 (name it in --terms too)",
                    item, name);
        }
    }
    return 0;
}

/* --add-terms: no name the model has already (the kind's terms; with --model custom those of
 * --terms), read as vmm_model_add_term_list reads the list. Naming one would change nothing (a
 * fixed term stays fixed, a tied one tied): an error, not a silent no-op. -1 with err. */
static int check_not_present(const vmm_ship *ship, const vmm_identify_opts *o, vmm_err *err)
{
    vmm_model base;
    const char *p = o->add_terms;
    size_t item = 0;
    if (vmm_model_init(&base, o->kind, ship) != VMM_OK) return 0; /* vmm_identify_target says why */
    if (o->kind == VMM_CUSTOM &&
        (!o->free_terms || vmm_model_add_term_list(&base, ship, o->free_terms, "option --terms", err)))
        return o->free_terms ? -1 : 0;
    for (;;) {
        char name[VMM_NAME_MAX + 1];
        const char *b;
        const size_t n = vmm_list_next_name(name, sizeof name, &p, &b);
        size_t k;
        vmm_dof dof;
        if (!n) break;
        item++;
        if (n < sizeof name) {
            if (vmm_model_find_term(&base, name, &dof, &k) == VMM_OK) {
                const unsigned char f = vmm_model_flags_c(&base, dof)[k];
                return vmm_err_set(err,
                                   "option --add-terms: item %zu: field '%s': already a term of the %s "
                                   "model%s (%s); --add-terms "
                                   "adds the catalogue terms a model lacks",
                                   item, name, vmm_model_kind_name(o->kind),
                                   o->kind == VMM_CUSTOM ? " of --terms" : "",
                                   f == VMM_TERM_FIXED  ? "fixed"
                                   : f == VMM_TERM_TIED ? "tied"
                                                        : "free");
            }
        }
    }
    return 0;
}

int term_opts_check(const char *cmd, const vmm_ship *ship, const vmm_identify_opts *o)
{
    vmm_model target;
    vmm_err err = VMM_ERR_INIT;
    if ((o->add_terms && check_not_present(ship, o, &err)) || vmm_identify_target(&target, ship, o, &err) ||
        (o->kind != VMM_CUSTOM && o->free_terms && check_selection(&target, o, &err)))
        return opts_usage(cmd, "%s", err.msg);
    return -1;
}

int term_lists_alloc(term_lists *l, const char *cmd, int argc, char **argv)
{
    size_t n = (size_t)(argc > 0 ? argc : 1), text = 1;
    const char **v;
    int i;
    for (i = 0; i < argc; i++) text += strlen(argv[i]) + 1;
    v = malloc(3 * n * sizeof *v + text);
    if (!v) {
        fprintf(stderr, "vmm %s: out of memory\n", cmd);
        return -1;
    }
    l->pos.v = v;
    l->terms.v = v + n;
    l->add.v = v + 2 * n;
    l->pos.n = l->terms.n = l->add.n = 0;
    l->text = (char *)(v + 3 * n);
    return 0;
}

/* The values of one option joined with commas at *text (advanced past the NUL); NULL: none. */
static const char *join(char **text, const opt_list *l)
{
    char *s = *text, *p = s;
    int i;
    if (l->n == 0) return NULL;
    for (i = 0; i < l->n; i++) {
        size_t n = strlen(l->v[i]);
        if (i) *p++ = ',';
        memcpy(p, l->v[i], n);
        p += n;
    }
    *p++ = '\0';
    *text = p;
    return s;
}

int term_lists_apply(term_lists *l, const char *cmd, vmm_identify_opts *o)
{
    char *text = l->text;
    const opt_list *ls[2];
    static const char *const names[2] = {"--terms", "--add-terms"};
    int k, i;
    ls[0] = &l->terms;
    ls[1] = &l->add;
    for (k = 0; k < 2; k++)
        for (i = 0; i < ls[k]->n; i++)
            if (!*ls[k]->v[i]) return opts_usage(cmd, "option %s: empty value", names[k]);
    if (l->terms.n) o->free_terms = join(&text, &l->terms);
    if (l->add.n) o->add_terms = join(&text, &l->add);
    return -1;
}
