/* examples/firmware/firmware.h -- the example firmware's pieces: the wPCC truth system, the
 * measurement stub, and the board hooks (board_m4f.c on hardware, board_qemu.c under qemu-arm).
 * Everything is static storage; nothing allocates. */
#ifndef VMM_FIRMWARE_H
#define VMM_FIRMWARE_H

#include "vmm/config.h"
#include "vmm/status.h"
#include "vmm/model.h"
#include "vmm/system.h"
#include "vmm/adapt.h"

#define FW_RATE_HZ   100        /* EKF rate [Hz] */
#define FW_PREDICT_S 30         /* prediction horizon [s], run once per second */
#define FW_PREDICT_H VMM_R(0.1) /* RK4 step of the prediction [s] */
#define FW_PREDICT_N 300        /* FW_PREDICT_S / FW_PREDICT_H */

/* The synthetic wPCC (method sec. 13) with the published MAVMM (sec. 14) as a custom model (its
 * terms plus Yvvv Nvvv at 0), the sec. 6 added masses and the sec. 4 ties; thrust given (twin
 * screw, no propeller model). */
vmm_status fw_wpcc_system(vmm_system *sys);

/* Measurement stub: a truth ship (the same model) at 0.96177 m/s and 10.85 N doing a 20/20
 * zigzag, integrated by RK4 at 1/FW_RATE_HZ, measured with deterministic pseudo-random noise
 * (sigma_pos 0.0167 m, sigma_psi 0.167 deg). fw_stub_init() restarts it. */
typedef struct fw_stub {
    vmm_system truth;
    vmm_real x[VMM_NX]; /* true state */
    vmm_controls c;     /* current controls */
    int zig_sign;       /* +1 / -1: current rudder side */
    unsigned long rng;  /* noise generator state */
    unsigned long k;    /* sample index */
} fw_stub;
vmm_status fw_stub_init(fw_stub *s);
/* Advances the truth by one sample (1/FW_RATE_HZ s) and writes the measurement
 * y[3] = [x0, y0, psi] (m, m, rad) at its end and the controls c held over that sample. */
vmm_status fw_stub_measure(fw_stub *s, vmm_real *y, vmm_controls *c);

/* Board hooks. */
void board_init(void);
void board_wait_tick(void); /* blocks until the next 1/FW_RATE_HZ tick */
/* Called once per second with the filtered state, the 30 s predicted end state and the
 * last status; returns nonzero to stop the loop (qemu runs end; hardware never stops). */
int board_report(unsigned long seconds, const vmm_real *x_filt, const vmm_real *x_pred,
                 const vmm_real *x_true, vmm_status st);

/* Called once per second after board_report with the online adaptation and the filter's (prior)
 * model; returns nonzero to stop the loop. */
int board_report_adapt(unsigned long seconds, const vmm_adapt *ad, const vmm_model *prior);

#endif
