/* STM32F407 vector table: core exceptions + the 82 interrupts of RM0090 table 61. */
#include "stm32f407.h"
#include "vectors.h"

WEAK_HANDLER(CAN1_TX_IRQHandler);
WEAK_HANDLER(CAN1_RX0_IRQHandler);
WEAK_HANDLER(CAN1_RX1_IRQHandler);
WEAK_HANDLER(CAN1_SCE_IRQHandler);

#define D Default_Handler
__attribute__((section(".isr_vector"), used)) const vector_t __isr_vector[16 + STM32_N_IRQ] = {
    CM4_CORE_VECTORS,
    D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, /* 0..18 */
    CAN1_TX_IRQHandler, CAN1_RX0_IRQHandler, CAN1_RX1_IRQHandler, CAN1_SCE_IRQHandler, /* 19..22 */
    D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, /* 23..42 */
    D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, /* 43..62 */
    D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D,    /* 63..81 */
};
