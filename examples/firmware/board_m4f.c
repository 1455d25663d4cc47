/* examples/firmware/board_m4f.c -- board hooks for a bare Cortex-M4F: SysTick at FW_RATE_HZ
 * from a 168 MHz core clock, WFI while waiting. The report hook only keeps the figures (a real
 * autopilot would send them, e.g. as LCM messages through lcm_codec). */
#include <stdint.h>
#include "firmware.h"

#define FW_CORE_HZ 168000000u
#define SYST_CSR   (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR   (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR   (*(volatile uint32_t *)0xE000E018u)

static volatile uint32_t ticks; /* incremented by SysTick_Handler */
static uint32_t ticks_seen;
static volatile vmm_real last_report[2 * VMM_NX];
static volatile vmm_status last_status;

void SysTick_Handler(void);
void SysTick_Handler(void)
{
    ticks++;
}

void board_init(void)
{
    SYST_RVR = FW_CORE_HZ / FW_RATE_HZ - 1u;
    SYST_CVR = 0u;
    SYST_CSR = 7u; /* core clock, interrupt, enable */
}

void board_wait_tick(void)
{
    while (ticks == ticks_seen) __asm__ volatile("wfi");
    ticks_seen++;
}

static volatile unsigned long adapt_used; /* for a debugger: blocks used by the adaptation */

int board_report(unsigned long seconds, const vmm_real *x_filt, const vmm_real *x_pred,
                 const vmm_real *x_true, vmm_status st)
{
    int i;
    (void)seconds;
    (void)x_true;
    for (i = 0; i < VMM_NX; i++) {
        last_report[i] = x_filt[i];
        last_report[VMM_NX + i] = x_pred[i];
    }
    last_status = st;
    return 0;
}

int board_report_adapt(unsigned long seconds, const vmm_adapt *ad, const vmm_model *prior)
{
    (void)seconds;
    (void)prior;
    adapt_used = ad->n_used;
    return 0;
}
