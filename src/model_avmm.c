/* model_avmm.c -- the Abkowitz third-order model AVMM (method.md sec. 4): its terms, in
 * evaluation order, from the catalogue (model_catalogue.c). */
#include "vmm/model.h"
#include "model_internal.h"

static const char *const avmm_X[] = {"u",          "uu",          "uuu",     "vv",      "rr",  "vr",
                                     "deltadelta", "udeltadelta", "vdelta",  "uvdelta", "uvv", "urr",
                                     "uvr",        "rdelta",      "urdelta", "thrust"};
static const char *const avmm_YN[] = {
    "v",       "r",           "vvv",         "vvr",     "rrr",         "vrr",
    "uuv",     "uur",         "uv",          "ur",      "delta",       "deltadeltadelta",
    "udelta",  "uudelta",     "vdeltadelta", "vvdelta", "rdeltadelta", "rrdelta",
    "vrdelta", "thrustdelta", "thrust",      "0",       "u",           "uu"};

vmm_status vmm_model_tables_avmm(vmm_model *model)
{
    return vmm_model_set_lists(model, avmm_X, sizeof avmm_X / sizeof avmm_X[0], avmm_YN,
                               sizeof avmm_YN / sizeof avmm_YN[0], 0);
}
