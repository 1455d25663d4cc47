/* model_mavmm.c -- the modified Abkowitz model MAVMM (method.md sec. 4): its terms, in
 * evaluation order, from the catalogue (model_catalogue.c). */
#include "vmm/model.h"
#include "model_internal.h"

static const char *const mavmm_X[] = {"u", "uu", "rr", "vr", "deltadelta", "thrust"};
static const char *const mavmm_YN[] = {"v", "r", "u", "ur", "delta", "thrustdelta", "thrust", "vvdelta"};

vmm_status vmm_model_tables_mavmm(vmm_model *model)
{
    return vmm_model_set_lists(model, mavmm_X, sizeof mavmm_X / sizeof mavmm_X[0], mavmm_YN,
                               sizeof mavmm_YN / sizeof mavmm_YN[0], 0);
}
