/* examples/firmware/main.c -- an autopilot-style main loop on the vmm core, static storage only.
 *
 * Every 10 ms (100 Hz): one measurement from the stub (firmware.h), one EKF step with the MAVMM (a custom model, wpcc.c)
 * (vmm_ekf_step: forward-Euler prediction, Joseph update, chi-square gate).
 * Next to it, the online adaptation (vmm/adapt.h): each accepted filtered state goes into
 * vmm_adapt_push (one sample late, with the controls then held over the interval that follows
 * it), which integrates the regression over 1 s blocks and updates the model's coefficients once
 * per block. The filter keeps its model (switching it is the application's decision).
 * Every second: a 30 s prediction from the current estimate with the controls held, by the
 * core's RK4 (FW_PREDICT_N steps of FW_PREDICT_H), handed to board_report(), and the adaptation
 * to board_report_adapt().
 * Covariances are the method's wPCC later-pass settings (method.md sec. 7). */
#include "firmware.h"
#include "vmm/ekf.h"
#include "vmm/rk4.h"
#include "vmm/adapt.h"

static fw_stub stub;   /* the measurement source (truth ship + noise) */
static vmm_system sys; /* the filter's model */
static vmm_ekf ekf;
static vmm_real x_pred[VMM_NX]; /* end state of the latest 30 s prediction */
static vmm_adapt adapt;         /* the online adaptation of the filter's model */
static vmm_real x_last[VMM_NX]; /* the latest accepted filtered state, pushed one sample late */
static vmm_real t_last;
static int have_last;

/* The adaptation's time [s] of tick k: from an origin that moves every hour, so that the float
 * core resolves the 10 ms steps (the blocks use time differences; the jump back restarts one). */
static vmm_real fw_time(unsigned long k)
{
    return (vmm_real)(k % (3600UL * FW_RATE_HZ)) / (vmm_real)FW_RATE_HZ;
}

static vmm_status fw_adapt_init(void)
{
    vmm_adapt_opts o;
    vmm_status st = vmm_adapt_default_opts(&o);
    o.block = FW_RATE_HZ + 1; /* 1 s blocks */
    o.n_warm = 10;
    if (st == VMM_OK) st = vmm_adapt_init(&adapt, &sys, &o);
    return st;
}

/* The state of the previous sample with the controls c held since then; then keep this one. */
static vmm_status fw_adapt_step(vmm_real t, const vmm_controls *c, int accepted)
{
    vmm_status st = VMM_OK;
    int i;
    if (have_last) st = vmm_adapt_push(&adapt, t_last, x_last, c);
    if (st == VMM_EREJECTED || st == VMM_ESPEED) st = VMM_OK; /* gated or slow: counted, no error */
    have_last = accepted;
    if (accepted) {
        for (i = 0; i < VMM_NX; i++) x_last[i] = ekf.x[i];
        t_last = t;
    }
    return st;
}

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
    if (st == VMM_OK) st = fw_adapt_init();
    if (st != VMM_OK) {
        (void)board_report(0, ekf.x, x_pred, stub.x, st);
        return 1;
    }
    for (;;) {
        board_wait_tick();
        st = fw_stub_measure(&stub, z, &c);
        if (st == VMM_OK) {
            st = vmm_ekf_step(&ekf, vmm_system_f, &sys, &c, dt, z, VMM_EKF_MEAS_ALL, NULL);
            if (st == VMM_EREJECTED) {
                st = fw_adapt_step(fw_time(tick + 1), &c, 0); /* an outlier: the prediction stands */
            } else if (st == VMM_OK) {
                st = fw_adapt_step(fw_time(tick + 1), &c, 1);
            }
        }
        if (++tick % FW_RATE_HZ == 0) {
            seconds++;
            if (st == VMM_OK) st = fw_predict(&c);
            {
                int stop = board_report(seconds, ekf.x, x_pred, stub.x, st);
                stop |= board_report_adapt(seconds, &adapt, &sys.model);
                if (stop) break;
            }
        }
    }
    return st == VMM_OK ? 0 : 1;
}
