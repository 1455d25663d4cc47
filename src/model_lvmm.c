/* model_lvmm.c -- the linear model LVMM (method.md sec. 4): X, Y and N each u, v, r, delta.
 * Used with the linearised equations of motion. Terms from the catalogue (model_catalogue.c). */
#include "vmm/model.h"
#include "model_internal.h"

static const char *const lvmm_X[] = {"u", "v", "r", "delta"};
static const char *const lvmm_YN[] = {"u", "v", "r", "delta"};

vmm_status vmm_model_tables_lvmm(vmm_model *model)
{
    return vmm_model_set_lists(model, lvmm_X, sizeof lvmm_X / sizeof lvmm_X[0], lvmm_YN,
                               sizeof lvmm_YN / sizeof lvmm_YN[0], 1);
}
