/* Arm MPS2 AN386 (Cortex-M4 FPGA image) as QEMU 7.2 models it (`-M mps2-an386`): 25 MHz system
 * clock, ZBT SSRAM1 at 0x00000000 (code, vector table), SSRAM2/3 at 0x20000000 (data), CMSDK APB
 * UART0 at 0x40004000 with RX interrupt 0 and TX interrupt 1 (Arm CMSDK TRM, DDI 0479). */
#ifndef DAMPERCTL_MPS2_AN386_H
#define DAMPERCTL_MPS2_AN386_H

#include <stdint.h>

#define MPS2_SYSCLK_HZ 25000000u

typedef struct {
    volatile uint32_t DATA;       /* 0x00 rx/tx byte */
    volatile uint32_t STATE;      /* 0x04 [0] TX full, [1] RX full, [2] TX overrun, [3] RX overrun */
    volatile uint32_t CTRL;       /* 0x08 [0] TX en, [1] RX en, [2] TX irq en, [3] RX irq en, [5] RX ovr irq en */
    volatile uint32_t INTSTATUS;  /* 0x0C read: [0] TX, [1] RX, [2] TX ovr, [3] RX ovr; write 1: clear */
    volatile uint32_t BAUDDIV;    /* 0x10 >= 16 */
} cmsdk_uart_t;

#define CMSDK_UART0 ((cmsdk_uart_t *)0x40004000u)
#define CMSDK_UART_STATE_TXFULL (1u << 0)
#define CMSDK_UART_STATE_RXFULL (1u << 1)
#define CMSDK_UART_STATE_RXOVR (1u << 3)
#define CMSDK_UART_CTRL_TXEN (1u << 0)
#define CMSDK_UART_CTRL_RXEN (1u << 1)
#define CMSDK_UART_CTRL_RXIRQ (1u << 3)
#define CMSDK_UART_INT_RX (1u << 1)
#define CMSDK_UART_INT_RXOVR (1u << 3)
#define MPS2_IRQ_UART0_RX 0u
#define MPS2_IRQ_UART0_TX 1u
#define MPS2_N_IRQ 32u

#endif
