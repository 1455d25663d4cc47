/* tests/wpcc_truth.h -- the synthetic wPCC's ship and truth model (data/wpcc.ship,
 * data/wpcc_mavmm.params, method.md sec. 14) for the identification tests, and NEED_DOUBLE().
 * Include after testutil.h; defines static ship, truth and load_truth(). */
#ifndef WPCC_TRUTH_H
#define WPCC_TRUTH_H

#include "vmm/host/io.h"

/* The identification's normal equations have condition numbers of 1e5..1e6 (u' ~ 1 makes
 * X_u/X_uu, Y_r/Y_ur, N_r/N_ur nearly collinear): the float core (firmware: filter and
 * predict) cannot resolve them, so the pipeline tests need the double core. */
#ifdef VMM_REAL_FLOAT
#define NEED_DOUBLE()                                                                                        \
    do {                                                                                                     \
        print_message("skipped in the float build: identification needs the double core\n");                 \
        skip();                                                                                              \
    } while (0)
#else
#define NEED_DOUBLE()                                                                                        \
    do {                                                                                                     \
    } while (0)
#endif

static vmm_ship ship;
static vmm_model truth;

static void load_truth(void)
{
    vmm_err err = VMM_ERR_INIT;
    if (vmm_ship_read(&ship, "data/wpcc.ship", &err)) fail_msg("%s", err.msg);
    if (vmm_params_read(&truth, &ship, "data/wpcc_mavmm.params", &err)) fail_msg("%s", err.msg);
}

#endif
