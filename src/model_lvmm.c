/* model_lvmm.c -- the linear model LVMM (method.md sec. 4): X, Y and N each u, v, r, delta.
 * Used with the linearised equations of motion. */
#include "vmm/model.h"
#include "model_internal.h"

/*                           suffix   u  v  r  d  T */
static const vmm_term lvmm_X[] = {
    {"u",     {1, 0, 0, 0, 0}},
    {"v",     {0, 1, 0, 0, 0}},
    {"r",     {0, 0, 1, 0, 0}},
    {"delta", {0, 0, 0, 1, 0}}
};
static const vmm_term lvmm_YN[] = {
    {"u",     {1, 0, 0, 0, 0}},
    {"v",     {0, 1, 0, 0, 0}},
    {"r",     {0, 0, 1, 0, 0}},
    {"delta", {0, 0, 0, 1, 0}}
};

vmm_status vmm_model_tables_lvmm(vmm_model *model)
{
    model->tX = lvmm_X;
    model->nX = sizeof lvmm_X / sizeof lvmm_X[0];
    model->tYN = lvmm_YN;
    model->nYN = sizeof lvmm_YN / sizeof lvmm_YN[0];
    model->linear_eom = 1;
    return VMM_OK;
}
