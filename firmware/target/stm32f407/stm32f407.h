/* The STM32F407 registers the damperctl image uses (RM0090 rev 19): RCC, PWR, FLASH, GPIOD, bxCAN1.
 * Written here on purpose: no vendored CMSIS or ST HAL. */
#ifndef DAMPERCTL_STM32F407_H
#define DAMPERCTL_STM32F407_H

#include <stdint.h>

#define STM32_REG(addr) (*(volatile uint32_t *)(addr))

/* RCC (0x40023800) */
#define RCC_BASE 0x40023800u
#define RCC_CR STM32_REG(RCC_BASE + 0x00u)
#define RCC_PLLCFGR STM32_REG(RCC_BASE + 0x04u)
#define RCC_CFGR STM32_REG(RCC_BASE + 0x08u)
#define RCC_APB1RSTR STM32_REG(RCC_BASE + 0x20u)
#define RCC_AHB1ENR STM32_REG(RCC_BASE + 0x30u)
#define RCC_APB1ENR STM32_REG(RCC_BASE + 0x40u)
#define RCC_CR_HSION (1u << 0)
#define RCC_CR_HSIRDY (1u << 1)
#define RCC_CR_HSEON (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_CR_PLLON (1u << 24)
#define RCC_CR_PLLRDY (1u << 25)
#define RCC_PLLCFGR_SRC_HSE (1u << 22)
#define RCC_CFGR_SW_PLL 2u
#define RCC_CFGR_SWS_MASK (3u << 2)
#define RCC_CFGR_SWS_PLL (2u << 2)
#define RCC_CFGR_PPRE1_DIV4 (5u << 10)
#define RCC_CFGR_PPRE2_DIV2 (4u << 13)
#define RCC_AHB1ENR_GPIODEN (1u << 3)
#define RCC_APB1_CAN1 (1u << 25)
#define RCC_APB1ENR_PWREN (1u << 28)

/* PWR (0x40007000) */
#define PWR_CR STM32_REG(0x40007000u)
#define PWR_CR_VOS (1u << 14)

/* FLASH interface (0x40023C00) */
#define FLASH_ACR STM32_REG(0x40023C00u)
#define FLASH_ACR_LATENCY_5WS 5u
#define FLASH_ACR_PRFTEN (1u << 8)
#define FLASH_ACR_ICEN (1u << 9)
#define FLASH_ACR_DCEN (1u << 10)

/* GPIOD (0x40020C00): CAN1_RX = PD0, CAN1_TX = PD1, alternate function 9 */
#define GPIOD_BASE 0x40020C00u
#define GPIOD_MODER STM32_REG(GPIOD_BASE + 0x00u)
#define GPIOD_OTYPER STM32_REG(GPIOD_BASE + 0x04u)
#define GPIOD_OSPEEDR STM32_REG(GPIOD_BASE + 0x08u)
#define GPIOD_PUPDR STM32_REG(GPIOD_BASE + 0x0Cu)
#define GPIOD_AFRL STM32_REG(GPIOD_BASE + 0x20u)
#define GPIO_AF9_CAN1 9u

/* bxCAN1 (0x40006400), RM0090 section 32.9 */
#define CAN1_BASE 0x40006400u
#define CAN_MCR STM32_REG(CAN1_BASE + 0x000u)
#define CAN_MSR STM32_REG(CAN1_BASE + 0x004u)
#define CAN_TSR STM32_REG(CAN1_BASE + 0x008u)
#define CAN_RF0R STM32_REG(CAN1_BASE + 0x00Cu)
#define CAN_IER STM32_REG(CAN1_BASE + 0x014u)
#define CAN_ESR STM32_REG(CAN1_BASE + 0x018u)
#define CAN_BTR STM32_REG(CAN1_BASE + 0x01Cu)
#define CAN_TIR(m) STM32_REG(CAN1_BASE + 0x180u + 0x10u * (m))
#define CAN_TDTR(m) STM32_REG(CAN1_BASE + 0x184u + 0x10u * (m))
#define CAN_TDLR(m) STM32_REG(CAN1_BASE + 0x188u + 0x10u * (m))
#define CAN_TDHR(m) STM32_REG(CAN1_BASE + 0x18Cu + 0x10u * (m))
#define CAN_RI0R STM32_REG(CAN1_BASE + 0x1B0u)
#define CAN_RDT0R STM32_REG(CAN1_BASE + 0x1B4u)
#define CAN_RDL0R STM32_REG(CAN1_BASE + 0x1B8u)
#define CAN_RDH0R STM32_REG(CAN1_BASE + 0x1BCu)
#define CAN_FMR STM32_REG(CAN1_BASE + 0x200u)
#define CAN_FM1R STM32_REG(CAN1_BASE + 0x204u)
#define CAN_FS1R STM32_REG(CAN1_BASE + 0x20Cu)
#define CAN_FFA1R STM32_REG(CAN1_BASE + 0x214u)
#define CAN_FA1R STM32_REG(CAN1_BASE + 0x21Cu)
#define CAN_FR1(b) STM32_REG(CAN1_BASE + 0x240u + 8u * (b))
#define CAN_FR2(b) STM32_REG(CAN1_BASE + 0x244u + 8u * (b))

#define CAN_MCR_INRQ (1u << 0)
#define CAN_MCR_SLEEP (1u << 1)
#define CAN_MCR_TXFP (1u << 2)
#define CAN_MCR_ABOM (1u << 6)
#define CAN_MCR_RESET (1u << 15)
#define CAN_MCR_DBF (1u << 16)
#define CAN_MSR_INAK (1u << 0)
#define CAN_MSR_SLAK (1u << 1)
#define CAN_TSR_RQCP0 (1u << 0)
#define CAN_TSR_RQCP1 (1u << 8)
#define CAN_TSR_RQCP2 (1u << 16)
#define CAN_TSR_TME0 (1u << 26)
#define CAN_TSR_TME_ALL (7u << 26)
#define CAN_TSR_CODE_SHIFT 24u
#define CAN_RF0R_FMP0_MASK 3u
#define CAN_RF0R_FOVR0 (1u << 4)
#define CAN_RF0R_RFOM0 (1u << 5)
#define CAN_IER_TMEIE (1u << 0)
#define CAN_IER_FMPIE0 (1u << 1)
#define CAN_IER_FOVIE0 (1u << 3)
#define CAN_TIR_TXRQ (1u << 0)
#define CAN_RIR_RTR (1u << 1)
#define CAN_RIR_IDE (1u << 2)
#define CAN_FMR_FINIT (1u << 0)

/* Interrupt numbers (RM0090 table 61) */
#define STM32_IRQ_CAN1_TX 19u
#define STM32_IRQ_CAN1_RX0 20u
#define STM32_IRQ_CAN1_RX1 21u
#define STM32_IRQ_CAN1_SCE 22u
#define STM32_N_IRQ 82u

#define STM32_HSE_HZ 8000000u    /* board crystal (STM32F4-Discovery: 8 MHz) */
#define STM32_SYSCLK_HZ 168000000u
#define STM32_APB1_HZ 42000000u

#endif
