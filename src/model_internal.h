/* model_internal.h -- private to the core: the per-kind term-table setters. */
#ifndef VMM_MODEL_INTERNAL_H
#define VMM_MODEL_INTERNAL_H

#include "vmm/model.h"

/* Set model->tX, nX, tYN, nYN and linear_eom for the kind. */
vmm_status vmm_model_tables_lvmm(vmm_model *model);
vmm_status vmm_model_tables_avmm(vmm_model *model);
vmm_status vmm_model_tables_mavmm(vmm_model *model);

#endif
