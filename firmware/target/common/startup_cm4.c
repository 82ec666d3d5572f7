/* Cortex-M4F start-up: FPU on, .data copied from flash, .bss zeroed, main(). The vector table
 * (core exceptions + the part's interrupts) is the board's (vectors_*.c); its first two words are
 * the initial stack pointer (_estack, from the linker script) and Reset_Handler. */
#include <stdint.h>

#include "cm4.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss;
extern const uint32_t __isr_vector[];
int main(void);
void reset_c(void);

/* First instructions after reset: enable CP10/CP11 (the FPU) before any compiled C code, which
 * with -mfloat-abi=hard may touch s0..s31 anywhere. */
__attribute__((naked, noreturn)) void Reset_Handler(void)
{
    __asm volatile(
        "ldr r0, =0xE000ED88\n"
        "ldr r1, [r0]\n"
        "orr r1, r1, #(0xF << 20)\n"
        "str r1, [r0]\n"
        "dsb\n"
        "isb\n"
        "b reset_c\n");
}

__attribute__((noreturn, used)) void reset_c(void)
{
    uint32_t *src = &_sidata, *dst = &_sdata;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0u;
    }
    SCB_VTOR = (uint32_t)(uintptr_t)__isr_vector;
    cm4_dsb();
    (void)main();
    for (;;) {
        cm4_wfi();
    }
}
