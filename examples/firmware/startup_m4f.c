/* examples/firmware/startup_m4f.c -- minimal Cortex-M4F start-up: vector table, FPU enable,
 * .data copy, .bss clear, then main(). Paired with m4f.ld. */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void Reset_Handler(void);
void Default_Handler(void);
void SysTick_Handler(void);

void Default_Handler(void)
{
    for (;;) {}
}

void Reset_Handler(void)
{
    uint32_t *src = &_sidata, *dst = &_sdata;
    /* CPACR: full access to CP10/CP11 (the single-precision FPU) before any float code. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    while (dst < &_edata) *dst++ = *src++;
    for (dst = &_sbss; dst < &_ebss;) *dst++ = 0;
    (void)main();
    Default_Handler();
}

/* The first 16 entries (core exceptions); SysTick drives the 100 Hz loop. */
typedef void (*vmm_fw_vector)(void);
__attribute__((section(".isr_vector"), used)) static const vmm_fw_vector vectors[16] = {
    (vmm_fw_vector)(uintptr_t)&_estack,
    Reset_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    0,
    0,
    0,
    0,
    Default_Handler,
    Default_Handler,
    0,
    Default_Handler,
    SysTick_Handler};
