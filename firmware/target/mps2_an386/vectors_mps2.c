/* mps2-an386 vector table: core exceptions + the first MPS2_N_IRQ interrupts (UART0 RX/TX and the
 * Ethernet controller's, 13, used). */
#include "mps2_an386.h"
#include "vectors.h"

WEAK_HANDLER(UART0_RX_IRQHandler);
WEAK_HANDLER(UART0_TX_IRQHandler);
WEAK_HANDLER(ETHERNET_IRQHandler);

#define D Default_Handler
__attribute__((section(".isr_vector"), used)) const vector_t __isr_vector[16 + MPS2_N_IRQ] = {
    CM4_CORE_VECTORS,
    UART0_RX_IRQHandler, UART0_TX_IRQHandler, D, D, D, D, D, D, D, D, D, D, D, ETHERNET_IRQHandler, D, D, /* 0..15 */
    D, D, D, D, D, D, D, D, D, D, D, D, D, D, D, D,                                      /* 16..31 */
};
