/* examples/firmware/main.c -- an autopilot-style main loop on the vmm core, static storage only.
 *
 * Every 10 ms (100 Hz): one measurement from the stub (firmware.h), one EKF step with the MAVMM (a custom model, wpcc.c)
 * (vmm_ekf_step: forward-Euler prediction, Joseph update, chi-square gate).
 * Every second: a 30 s prediction from the current estimate with the controls held, by the
 * core's RK4 (FW_PREDICT_N steps of FW_PREDICT_H), handed to board_report().
 * Covariances are the method's wPCC later-pass settings (method.md sec. 7). */
#include "firmware.h"
#include "vmm/ekf.h"
#include "vmm/rk4.h"

static fw_stub stub;   /* the measurement source (truth ship + noise) */
static vmm_system sys; /* the filter's model */
static vmm_ekf ekf;
static vmm_real x_pred[VMM_NX]; /* end state of the latest 30 s prediction */

static vmm_status fw_filter_init(const vmm_real *z)
{
    const vmm_real h = VMM_R(1.0) / (vmm_real)FW_RATE_HZ;
    vmm_real x0[VMM_NX], P0[VMM_NX * VMM_NX], Q[9], R[9];
    vmm_status st;

    /* method.md sec. 7, wPCC later passes: q 0.003 0.003 0.0019, e_pos 0.05 m, e_psi 0.5 deg */
    st = vmm_ekf_method_covariances(Q, R, P0, VMM_R(0.003), VMM_R(0.003), VMM_R(0.0019), VMM_R(0.05),
                                    VMM_R(0.5), h);
    if (st != VMM_OK) return st;
    x0[VMM_X0] = z[0];
    x0[VMM_Y0] = z[1];
    x0[VMM_PSI] = z[2];
    x0[VMM_U] = VMM_R(0.96177);
    x0[VMM_V] = VMM_R(0.0);
    x0[VMM_R] = VMM_R(0.0);
    st = vmm_ekf_init(&ekf, x0, P0, Q, R);
    if (st != VMM_OK) return st;
    ekf.gate = VMM_R(16.27); /* chi2(3) 99.9 % */
    return VMM_OK;
}

/* 30 s ahead from the current estimate, controls c held. */
static vmm_status fw_predict(const vmm_controls *c)
{
    vmm_real x[VMM_NX];
    vmm_status st = VMM_OK;
    int i;
    for (i = 0; i < VMM_NX; i++) x[i] = ekf.x[i];
    for (i = 0; i < FW_PREDICT_N && st == VMM_OK; i++)
        st = vmm_rk4_step(x, vmm_system_f, &sys, x, c, FW_PREDICT_H);
    if (st == VMM_OK)
        for (i = 0; i < VMM_NX; i++) x_pred[i] = x[i];
    return st;
}

int main(void)
{
    const vmm_real dt = VMM_R(1.0) / (vmm_real)FW_RATE_HZ;
    vmm_real z[VMM_NY];
    vmm_controls c;
    unsigned long tick = 0, seconds = 0;
    vmm_status st;

    board_init();
    st = fw_stub_init(&stub);
    if (st == VMM_OK) st = fw_wpcc_system(&sys);
    if (st == VMM_OK) st = fw_stub_measure(&stub, z, &c);
    if (st == VMM_OK) st = fw_filter_init(z);
    if (st != VMM_OK) {
        (void)board_report(0, ekf.x, x_pred, stub.x, st);
        return 1;
    }
    for (;;) {
        board_wait_tick();
        st = fw_stub_measure(&stub, z, &c);
        if (st == VMM_OK) {
            st = vmm_ekf_step(&ekf, vmm_system_f, &sys, &c, dt, z, VMM_EKF_MEAS_ALL, NULL);
            if (st == VMM_EREJECTED) st = VMM_OK; /* an outlier: the prediction stands */
        }
        if (++tick % FW_RATE_HZ == 0) {
            seconds++;
            if (st == VMM_OK) st = fw_predict(&c);
            if (board_report(seconds, ekf.x, x_pred, stub.x, st)) break;
        }
    }
    return st == VMM_OK ? 0 : 1;
}
