/*
 * vmm/host/select.h -- model selection by holdout (method.md sec. 10; src/host/select.c).
 */
#ifndef VMM_HOST_SELECT_H
#define VMM_HOST_SELECT_H

#ifdef __cplusplus
extern "C" {
#endif

#include <stddef.h>
#include <stdio.h>
#include "vmm/ship.h"
#include "vmm/host/err.h"
#include "vmm/host/identify.h"
#include "vmm/host/run.h"

typedef struct vmm_select_opts {
    vmm_identify_opts ident; /* kind is overridden per candidate */
    int ntrain, nval;        /* split sizes; <= 0: thirds (train gets the remainder) */
    FILE *out;               /* table output (stdout) */
    vmm_model *best;         /* may be NULL: receives the retrained best model */
} vmm_select_opts;
/* Model development by holdout: the runs are ordered by the size of their rudder angles, yaw
 * rates and drift angles and split into ntrain training, nval validation and the remaining test
 * runs; LVMM, AVMM and MAVMM are identified (o->ident) on the training runs and scored on the
 * validation runs by simulation RMSE and force-prediction R^2; the best is retrained on training
 * + validation and its test-set metrics reported. Tables go to o->out. Returns 0, or -1 with err
 * (fewer than 3 runs, a split without test runs, no candidate trained and simulated). */
int vmm_select(const vmm_ship *ship, const vmm_run *const *runs, const char *const *names, size_t nruns,
               const vmm_select_opts *o, vmm_err *err);

#ifdef __cplusplus
}
#endif

#endif
