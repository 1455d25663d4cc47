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

/* The adapted model against the filter's (the stub's truth is the same model): every 10 s the
 * counters and Y_v, N_r + N_ur; at the end every free coefficient finite, the blocks used, and
 * Y_v within 5 %, N_r + N_ur (a difference of two terms ten times larger) within 10 % of the
 * truth after 50 one-second blocks in the float core. */
static vmm_model adapted;

static double coef_of(const vmm_model *m, const char *name)
{
    vmm_dof d;
    size_t k;
    if (vmm_model_find_term(m, name, &d, &k) != VMM_OK) return 0.0 / 0.0;
    return (double)vmm_model_coef_c(m, d)[k];
}

int board_report_adapt(unsigned long seconds, const vmm_adapt *ad, const vmm_model *prior)
{
    double yv, nr, yv0, nr0, ey, en;
    int d, ok = 1;
    size_t j;
    if (vmm_adapt_model(&adapted, ad) != VMM_OK) {
        qsys_puts("firmware: adapt: no model\n");
        failed = 1;
        return 1;
    }
    yv = coef_of(&adapted, "Yv");
    nr = coef_of(&adapted, "Nr") + coef_of(&adapted, "Nur");
    yv0 = coef_of(prior, "Yv");
    nr0 = coef_of(prior, "Nr") + coef_of(prior, "Nur");
    ey = yv / yv0 - 1;
    en = nr / nr0 - 1;
    if (seconds % 10 == 0 || seconds >= FW_QEMU_SECONDS) {
        qsys_puts("t ");
        qsys_putlong((long)seconds);
        qsys_puts(" s  adapt: blocks used ");
        qsys_putlong((long)ad->n_used);
        qsys_puts(" gated ");
        qsys_putlong((long)ad->n_gated);
        qsys_puts(" resets ");
        qsys_putlong((long)(ad->n_reset + ad->n_change));
        qsys_puts("  Yv ");
        qsys_putfix(100.0 * ey, 2);
        qsys_puts(" %  Nr+Nur ");
        qsys_putfix(100.0 * en, 2);
        qsys_puts(" % of the truth\n");
    }
    if (seconds >= FW_QEMU_SECONDS) {
        for (d = 0; d < 3; d++)
            for (j = 0; j < ad->nfree[d]; j++)
                if (!VMM_ISFINITE(ad->dof[d].theta[j])) ok = 0;
        if (ad->n_used < 30 || !(ey < 0.05 && ey > -0.05) || !(en < 0.10 && en > -0.10)) ok = 0;
        qsys_puts(ok ? "firmware: adapt ok\n" : "firmware: adapt FAIL\n");
        if (!ok) failed = 1;
        return 1;
    }
    return 0;
}
