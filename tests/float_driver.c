/* tests/float_driver.c -- see float_driver.h. Compiled with -DFDRV_PREFIX=vmm_fdrv_float
 * -DVMM_REAL_FLOAT, and with -DFDRV_PREFIX=vmm_fdrv_double. Static storage only. */
#include <stddef.h>
#include "firmware.h"
#include "float_driver.h"
#include "vmm/ekf.h"
#include "vmm/rts.h"

#define FDRV_CAT2(a, b) a##b
#define FDRV_CAT(a, b)  FDRV_CAT2(a, b)
#define FDRV(name)      FDRV_CAT(FDRV_PREFIX, name)

int FDRV(_simulate)(double *z, double *delta, double *thrust, double *truth, size_t n);
int FDRV(_filter)(double *xf, double *xs, const double *z, const double *delta, const double *thrust,
                  size_t n);

static fw_stub stub;
static vmm_system sys;
static vmm_ekf ekf;
static vmm_real Xf[FDRV_NMAX * VMM_NX], Pf[FDRV_NMAX * VMM_NX * VMM_NX], Xp[FDRV_NMAX * VMM_NX],
    Pp[FDRV_NMAX * VMM_NX * VMM_NX], A[FDRV_NMAX * VMM_NX * VMM_NX];

int FDRV(_simulate)(double *z, double *delta, double *thrust, double *truth, size_t n)
{
    vmm_status st;
    size_t k;
    int i;
    if (n > FDRV_NMAX) return VMM_ERANGE;
    st = fw_stub_init(&stub);
    for (k = 0; k < n && st == VMM_OK; k++) {
        vmm_real y[3];
        vmm_controls c;
        st = fw_stub_measure(&stub, y, &c);
        for (i = 0; i < 3; i++) z[3 * k + (size_t)i] = (double)y[i];
        for (i = 0; i < VMM_NX; i++) VMM_STATE_AT(truth, k)[(size_t)i] = (double)stub.x[i];
        delta[k] = (double)c.delta;
        thrust[k] = (double)c.thrust;
    }
    return (int)st;
}

int FDRV(_filter)(double *xf, double *xs, const double *z, const double *delta, const double *thrust,
                  size_t n)
{
    const vmm_real h = VMM_R(0.01);
    vmm_real x0[6], P0[36], Q[9], R[9];
    vmm_status st;
    size_t k;
    int i;

    if (n < 1 || n > FDRV_NMAX) return VMM_ERANGE;
    st = fw_wpcc_system(&sys);
    if (st != VMM_OK) return (int)st;
    if (st == VMM_OK)
        st = vmm_ekf_method_covariances(Q, R, P0, VMM_R(0.003), VMM_R(0.003), VMM_R(0.0019), VMM_R(0.05),
                                        VMM_R(0.5), h);
    for (i = 0; i < 3; i++) x0[i] = (vmm_real)z[i];
    x0[3] = VMM_R(0.96177);
    x0[4] = VMM_R(0.0);
    x0[5] = VMM_R(0.0);
    if (st == VMM_OK) st = vmm_ekf_init(&ekf, x0, P0, Q, R);
    if (st != VMM_OK) return (int)st;
    for (i = 0; i < 6; i++) Xf[i] = ekf.x[i];
    for (i = 0; i < 36; i++) Pf[i] = ekf.P[i];
    for (k = 1; k < n; k++) {
        vmm_controls c;
        vmm_real y[3];
        c.delta = (vmm_real)delta[k];
        c.thrust = (vmm_real)thrust[k];
        c.rev = VMM_R(0.0);
        for (i = 0; i < 3; i++) y[i] = (vmm_real)z[3 * k + (size_t)i];
        st = vmm_ekf_predict(&ekf, vmm_system_f, &sys, &c, h, VMM_COV_AT(A, k));
        if (st != VMM_OK) return (int)st;
        for (i = 0; i < VMM_NX; i++) VMM_STATE_AT(Xp, k)[(size_t)i] = ekf.x[i];
        for (i = 0; i < 36; i++) VMM_COV_AT(Pp, k)[(size_t)i] = ekf.P[i];
        st = vmm_ekf_update(&ekf, y, VMM_EKF_MEAS_ALL);
        if (st != VMM_OK) return (int)st;
        for (i = 0; i < VMM_NX; i++) VMM_STATE_AT(Xf, k)[(size_t)i] = ekf.x[i];
        for (i = 0; i < 36; i++) VMM_COV_AT(Pf, k)[(size_t)i] = ekf.P[i];
    }
    for (k = 0; k < VMM_NX * n; k++) xf[k] = (double)Xf[k];
    st = vmm_rts_smooth(Xf, Pf, NULL, Xf, Pf, Xp, Pp, A, n); /* in place */
    if (st != VMM_OK) return (int)st;
    for (k = 0; k < VMM_NX * n; k++) xs[k] = (double)Xf[k];
    return 0;
}
