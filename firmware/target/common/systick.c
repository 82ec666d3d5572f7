#include "systick.h"

#include "cm4.h"
#include "fw_config.h"

#define SCB_ICSR CM4_REG(0xE000ED04u)
#define SCB_ICSR_PENDSTSET (1u << 26)

static volatile uint64_t ticks;
static uint32_t reload;            /* cycles per period - 1 */
static uint32_t cycles_per_us;

void SysTick_Handler(void)
{
    ticks = ticks + 1u;
}

void systick_init(uint32_t core_hz)
{
    reload = core_hz / (uint32_t)FW_RATE_HZ - 1u;
    cycles_per_us = core_hz / 1000000u;
    SYST_CSR = 0u;
    SYST_RVR = reload;
    SYST_CVR = 0u;
    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (0x80u << 24); /* below the frame interrupts */
    SYST_CSR = SYST_CSR_CLKSOURCE | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
}

uint64_t systick_ticks(void)
{
    uint64_t a, b;
    do {
        a = ticks;
        b = ticks;
    } while (a != b);
    return a;
}

int64_t systick_now_ns(void)
{
    uint64_t t1, t2;
    uint32_t val, elapsed;
    int pending;
    do {
        t1 = ticks;
        val = SYST_CVR;
        pending = (SCB_ICSR & SCB_ICSR_PENDSTSET) != 0u;
        t2 = ticks;
    } while (t1 != t2);
    if (pending && val > reload / 2u) {
        t1++; /* wrapped, tick interrupt not served yet (interrupts masked) */
    }
    elapsed = reload - val;
    return (int64_t)t1 * FW_PERIOD_NS + (int64_t)((elapsed * 1000u) / cycles_per_us);
}

void systick_sleep_until_ns(int64_t deadline_ns)
{
    while (systick_now_ns() < deadline_ns) {
        cm4_wfi();
    }
}

void systick_wait(int64_t deadline_ns, int (*ready)(void))
{
    cm4_disable_irq();
    if (!ready() && (deadline_ns < 0 || systick_now_ns() < deadline_ns)) {
        cm4_wfi(); /* wakes on a pending interrupt even with PRIMASK set */
    }
    cm4_enable_irq();
}
