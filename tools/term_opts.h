/* tools/term_opts.h -- the term options of vmm identify and vmm cv (--model, --terms,
 * --add-terms), checked once the ship is read and before any run is (tools/term_opts.c). */
#ifndef VMM_TOOLS_TERM_OPTS_H
#define VMM_TOOLS_TERM_OPTS_H

#include "opts.h"
#include "vmm/host/identify.h"

/* The run files and the values of --terms and --add-terms, in one allocation (free(l->pos.v)
 * frees it all). Each of the two options may be repeated: its values are one list, in order
 * (`--add-terms Yvvv --add-terms Nvvv` is `--add-terms Yvvv,Nvvv`), not the last value alone. */
typedef struct term_lists {
    opt_list pos, terms, add; /* the tables' destinations: positionals, OPT_LIST, OPT_LIST */
    char *text;               /* room for the joined values */
} term_lists;

/* Room for argc entries in each list and for every argv string. -1 when out of memory (printed). */
int term_lists_alloc(term_lists *l, const char *cmd, int argc, char **argv);
/* After opts_parse: o->free_terms and o->add_terms, the values joined with commas (not given:
 * unchanged). -1: go on; else 2 after the usage message of an empty value. */
int term_lists_apply(term_lists *l, const char *cmd, vmm_identify_opts *o);

/* The term lists of o as vmm_identify takes them, against the ship: with --model custom the
 * catalogue terms of --terms (vmm_identify_target), else the names of --terms among the terms of
 * the model (blanks, commas or tabs between them; each once; at least one; every equation keeping
 * a free term); then --add-terms. A fault of a list is bad usage of its option (exit 2), as an
 * empty value is: the message names the option, the item and the name. -1: go on; else 2 after
 * the message "vmm CMD: ..." on stderr. */
int term_opts_check(const char *cmd, const vmm_ship *ship, const vmm_identify_opts *o);

#endif
