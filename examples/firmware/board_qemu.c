/* examples/firmware/board_qemu.c -- board hooks for a run under qemu-arm (user mode): no real
 * timer, the loop runs FW_QEMU_SECONDS simulated seconds as fast as it can, then checks the
 * filter against the stub's truth and exits 0 (ok) or 1. Output via qemu_sys (no stdio). */
#include "firmware.h"
#include "qemu_sys.h"

#ifndef FW_QEMU_SECONDS
#define FW_QEMU_SECONDS 60
#endif

int main(void);
int qemu_main(int argc, char **argv);

static double worst_pos, worst_psi;
static int failed;

int qemu_main(int argc, char **argv)
{
    int r;
    (void)argc;
    (void)argv;
    r = main();
    return r ? r : failed;
}

void board_init(void)
{
    qsys_puts("firmware: MAVMM EKF at 100 Hz, 30 s RK4 prediction every second (" VMM_REAL_NAME ")\n");
}
void board_wait_tick(void)
{}

int board_report(unsigned long seconds, const vmm_real *x_filt, const vmm_real *x_pred,
                 const vmm_real *x_true, vmm_status st)
{
    double ex = (double)(x_filt[VMM_X0] - x_true[VMM_X0]), ey = (double)(x_filt[VMM_Y0] - x_true[VMM_Y0]);
    double epos = ex * ex + ey * ey, epsi = (double)(x_filt[VMM_PSI] - x_true[VMM_PSI]);
    epos = epos > 0 ? __builtin_sqrt(epos) : 0;
    if (epsi < 0) epsi = -epsi;
    if (seconds > 5) { /* after the filter has settled */
        if (epos > worst_pos) worst_pos = epos;
        if (epsi > worst_psi) worst_psi = epsi;
    }
    if (st != VMM_OK) {
        qsys_puts("firmware: error status ");
        qsys_puts(vmm_status_str(st));
        qsys_puts("\n");
        failed = 1;
        return 1;
    }
    if (seconds % 10 == 0) {
        qsys_puts("t ");
        qsys_putlong((long)seconds);
        qsys_puts(" s  filtered x0 ");
        qsys_putfix((double)x_filt[VMM_X0], 3);
        qsys_puts(" y0 ");
        qsys_putfix((double)x_filt[VMM_Y0], 3);
        qsys_puts(" psi_deg ");
        qsys_putfix((double)VMM_RAD2DEG(x_filt[VMM_PSI]), 2);
        qsys_puts(" u ");
        qsys_putfix((double)x_filt[VMM_U], 4);
        qsys_puts("  |err_pos| ");
        qsys_putfix(epos, 4);
        qsys_puts("  pred(+30 s) x0 ");
        qsys_putfix((double)x_pred[VMM_X0], 2);
        qsys_puts(" y0 ");
        qsys_putfix((double)x_pred[VMM_Y0], 2);
        qsys_puts("\n");
    }
    if (seconds >= FW_QEMU_SECONDS) {
        /* measurement noise sigma_pos 0.0167 m, sigma_psi 0.167 deg: the filter must do better
           than 3 sigma of a single measurement at every second after settling. */
        failed = worst_pos > 0.05 || worst_psi > 3.0 * 0.167 * VMM_PI_D / 180.0;
        qsys_puts("firmware: worst |err_pos| ");
        qsys_putfix(worst_pos, 4);
        qsys_puts(" m, worst |err_psi| ");
        qsys_putfix(worst_psi * 180.0 / VMM_PI_D, 3);
        qsys_puts(failed ? " deg: FAIL\n" : " deg: ok\n");
        return 1;
    }
    return 0;
}
