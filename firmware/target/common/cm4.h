/* The few Cortex-M4 core registers the damperctl target uses (ARMv7-M ARM, B3). Written here on
 * purpose: no vendored CMSIS. */
#ifndef DAMPERCTL_CM4_H
#define DAMPERCTL_CM4_H

#include <stdint.h>

#define CM4_REG(addr) (*(volatile uint32_t *)(addr))

/* System control block */
#define SCB_VTOR CM4_REG(0xE000ED08u)
#define SCB_SHPR3 CM4_REG(0xE000ED20u)   /* [31:24] SysTick priority */
#define SCB_CPACR CM4_REG(0xE000ED88u)   /* CP10/CP11 full access: bits 23:20 = 0xF */
#define FPU_FPCCR CM4_REG(0xE000EF34u)

/* SysTick */
#define SYST_CSR CM4_REG(0xE000E010u)
#define SYST_RVR CM4_REG(0xE000E014u)
#define SYST_CVR CM4_REG(0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2)     /* processor clock */
#define SYST_CSR_COUNTFLAG (1u << 16)

/* NVIC */
#define NVIC_ISER(n) CM4_REG(0xE000E100u + 4u * (n))
#define NVIC_ICPR(n) CM4_REG(0xE000E280u + 4u * (n))
#define NVIC_IPR8(irq) (*(volatile uint8_t *)(0xE000E400u + (irq)))

static inline void cm4_nvic_enable(unsigned irq, uint8_t priority)
{
    NVIC_IPR8(irq) = priority;
    NVIC_ICPR(irq >> 5) = 1u << (irq & 31u);
    NVIC_ISER(irq >> 5) = 1u << (irq & 31u);
}

static inline void cm4_disable_irq(void) { __asm volatile("cpsid i" ::: "memory"); }
static inline void cm4_enable_irq(void) { __asm volatile("cpsie i" ::: "memory"); }
static inline void cm4_wfi(void) { __asm volatile("wfi" ::: "memory"); }
static inline void cm4_dsb(void) { __asm volatile("dsb 0xF" ::: "memory"); }
static inline void cm4_isb(void) { __asm volatile("isb 0xF" ::: "memory"); }

#endif
