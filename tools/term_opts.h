/* tools/term_opts.h -- the term options of vmm identify and vmm cv (--model, --terms,
 * --add-terms), checked once the ship is read and before any run is (tools/term_opts.c). */
#ifndef VMM_TOOLS_TERM_OPTS_H
#define VMM_TOOLS_TERM_OPTS_H

#include "vmm/host/identify.h"

/* The term lists of o as vmm_identify takes them, against the ship: with --model custom the
 * catalogue terms of --terms (vmm_identify_target), else the names of --terms among the terms of
 * the model (blanks, commas or tabs between them; each once; at least one; every equation keeping
 * a free term); then --add-terms. A fault of a list is bad usage of its option (exit 2), as an
 * empty value is: the message names the option, the item and the name. -1: go on; else 2 after
 * the message "vmm CMD: ..." on stderr. */
int term_opts_check(const char *cmd, const vmm_ship *ship, const vmm_identify_opts *o);

#endif
