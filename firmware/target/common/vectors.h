/* Handler names shared by the boards' vector tables. Unused ones alias Default_Handler (weak). */
#ifndef DAMPERCTL_VECTORS_H
#define DAMPERCTL_VECTORS_H

#include <stdint.h>

typedef void (*vector_t)(void);
extern uint32_t _estack;
void Reset_Handler(void);

/* Unexpected exceptions and interrupts stop here (a debugger shows which from IPSR). Defined in
 * this header because the weak aliases below must be in the same translation unit: include it from
 * the board's vector table file only. */
void Default_Handler(void);
void Default_Handler(void)
{
    for (;;) {
        __asm volatile("bkpt 0" ::: "memory");
    }
}

#define WEAK_HANDLER(name) void name(void) __attribute__((weak, alias("Default_Handler")))
WEAK_HANDLER(NMI_Handler);
WEAK_HANDLER(HardFault_Handler);
WEAK_HANDLER(MemManage_Handler);
WEAK_HANDLER(BusFault_Handler);
WEAK_HANDLER(UsageFault_Handler);
WEAK_HANDLER(SVC_Handler);
WEAK_HANDLER(DebugMon_Handler);
WEAK_HANDLER(PendSV_Handler);
WEAK_HANDLER(SysTick_Handler);

/* The 16 core entries: initial SP, reset, and the ARMv7-M exceptions. */
#define CM4_CORE_VECTORS                                                                      \
    (vector_t)(uintptr_t)&_estack, Reset_Handler, NMI_Handler, HardFault_Handler,              \
        MemManage_Handler, BusFault_Handler, UsageFault_Handler, 0, 0, 0, 0, SVC_Handler,      \
        DebugMon_Handler, 0, PendSV_Handler, SysTick_Handler

#endif
