/* model_avmm.c -- the Abkowitz third-order model AVMM (method.md sec. 4). */
#include "vmm/model.h"
#include "model_internal.h"

/*                                   suffix    u  v  r  d  T */
static const vmm_term avmm_X[] = {
    {"u",            {1, 0, 0, 0, 0}},
    {"uu",           {2, 0, 0, 0, 0}},
    {"uuu",          {3, 0, 0, 0, 0}},
    {"vv",           {0, 2, 0, 0, 0}},
    {"rr",           {0, 0, 2, 0, 0}},
    {"vr",           {0, 1, 1, 0, 0}},
    {"deltadelta",   {0, 0, 0, 2, 0}},
    {"udeltadelta",  {1, 0, 0, 2, 0}},
    {"vdelta",       {0, 1, 0, 1, 0}},
    {"uvdelta",      {1, 1, 0, 1, 0}},
    {"uvv",          {1, 2, 0, 0, 0}},
    {"urr",          {1, 0, 2, 0, 0}},
    {"uvr",          {1, 1, 1, 0, 0}},
    {"rdelta",       {0, 0, 1, 1, 0}},
    {"urdelta",      {1, 0, 1, 1, 0}},
    {"thrust",       {0, 0, 0, 0, 1}}
};
static const vmm_term avmm_YN[] = {
    {"v",                {0, 1, 0, 0, 0}},
    {"r",                {0, 0, 1, 0, 0}},
    {"vvv",              {0, 3, 0, 0, 0}},
    {"vvr",              {0, 2, 1, 0, 0}},
    {"rrr",              {0, 0, 3, 0, 0}},
    {"vrr",              {0, 1, 2, 0, 0}},
    {"uuv",              {2, 1, 0, 0, 0}},
    {"uur",              {2, 0, 1, 0, 0}},
    {"uv",               {1, 1, 0, 0, 0}},
    {"ur",               {1, 0, 1, 0, 0}},
    {"delta",            {0, 0, 0, 1, 0}},
    {"deltadeltadelta",  {0, 0, 0, 3, 0}},
    {"udelta",           {1, 0, 0, 1, 0}},
    {"uudelta",          {2, 0, 0, 1, 0}},
    {"vdeltadelta",      {0, 1, 0, 2, 0}},
    {"vvdelta",          {0, 2, 0, 1, 0}},
    {"rdeltadelta",      {0, 0, 1, 2, 0}},
    {"rrdelta",          {0, 0, 2, 1, 0}},
    {"vrdelta",          {0, 1, 1, 1, 0}},
    {"thrustdelta",      {0, 0, 0, 1, 1}},
    {"thrust",           {0, 0, 0, 0, 1}},
    {"0",                {0, 0, 0, 0, 0}},
    {"u",                {1, 0, 0, 0, 0}},
    {"uu",               {2, 0, 0, 0, 0}}
};

vmm_status vmm_model_tables_avmm(vmm_model *model)
{
    model->tX = avmm_X;
    model->nX = sizeof avmm_X / sizeof avmm_X[0];
    model->tYN = avmm_YN;
    model->nYN = sizeof avmm_YN / sizeof avmm_YN[0];
    model->linear_eom = 0;
    return VMM_OK;
}
