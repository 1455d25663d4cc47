/* model_mavmm.c -- the modified Abkowitz model MAVMM (method.md sec. 4). */
#include "vmm/model.h"
#include "model_internal.h"

/*                              suffix  u  v  r  d  T */
static const vmm_term mavmm_X[] = {
    {"u",           {1, 0, 0, 0, 0}},
    {"uu",          {2, 0, 0, 0, 0}},
    {"rr",          {0, 0, 2, 0, 0}},
    {"vr",          {0, 1, 1, 0, 0}},
    {"deltadelta",  {0, 0, 0, 2, 0}},
    {"thrust",      {0, 0, 0, 0, 1}}
};
static const vmm_term mavmm_YN[] = {
    {"v",           {0, 1, 0, 0, 0}},
    {"r",           {0, 0, 1, 0, 0}},
    {"u",           {1, 0, 0, 0, 0}},
    {"ur",          {1, 0, 1, 0, 0}},
    {"delta",       {0, 0, 0, 1, 0}},
    {"thrustdelta", {0, 0, 0, 1, 1}},
    {"thrust",      {0, 0, 0, 0, 1}},
    {"vvdelta",     {0, 2, 0, 1, 0}}
};

vmm_status vmm_model_tables_mavmm(vmm_model *model)
{
    model->tX = mavmm_X;
    model->nX = sizeof mavmm_X / sizeof mavmm_X[0];
    model->tYN = mavmm_YN;
    model->nYN = sizeof mavmm_YN / sizeof mavmm_YN[0];
    model->linear_eom = 0;
    return VMM_OK;
}
