/* SysTick timebase: one interrupt per control period (FW_RATE_HZ), time in ns with the
 * sub-period resolution of the counter. The real-time loop's fixed-rate step sleeps (WFI) to the
 * next tick. */
#ifndef DAMPERCTL_SYSTICK_H
#define DAMPERCTL_SYSTICK_H

#include <stdint.h>

void systick_init(uint32_t core_hz);
int64_t systick_now_ns(void);
uint64_t systick_ticks(void);
/* WFI until deadline_ns (interrupts keep being served). */
void systick_sleep_until_ns(int64_t deadline_ns);
/* WFI once unless ready() is true or deadline_ns (< 0: none) has passed; interrupts are masked
 * while deciding, so an interrupt arriving just before the WFI still wakes it. */
void systick_wait(int64_t deadline_ns, int (*ready)(void));

#endif
