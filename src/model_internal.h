/* model_internal.h -- private to the core: the term catalogue and the per-kind term lists. */
#ifndef VMM_MODEL_INTERNAL_H
#define VMM_MODEL_INTERNAL_H

#include "vmm/model.h"

/* One catalogue entry: the name suffix ("uu", "thrustdelta", "0") and its exponents. */
typedef struct vmm_term_def {
    const char *suffix;
    vmm_monomial e;
} vmm_term_def;

/* The catalogue of a dof (Y and N share one table): *n entries (model_catalogue.c). */
const vmm_term_def *vmm_catalogue_table(vmm_dof dof, size_t *n);
/* Sets the model's term lists from catalogue suffixes (x[nx] for X, yn[nyn] for Y and N) and
 * linear_eom; VMM_ERANGE when a suffix is not in the catalogue or a list is too long. */
vmm_status vmm_model_set_lists(vmm_model *model, const char *const *x, size_t nx, const char *const *yn,
                               size_t nyn, int linear_eom);

/* Set the term lists and linear_eom for the kind. */
vmm_status vmm_model_tables_lvmm(vmm_model *model);
vmm_status vmm_model_tables_avmm(vmm_model *model);
vmm_status vmm_model_tables_mavmm(vmm_model *model);

#endif
