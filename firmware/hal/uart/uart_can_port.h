/* A CAN frame port (hal_can.h) over a UART: SLIP-framed 16-byte frames (slip.h). The byte I/O
 * (a UART driver's receive ring and transmit) is given by the board; this file is portable C99. */
#ifndef DAMPERCTL_UART_CAN_PORT_H
#define DAMPERCTL_UART_CAN_PORT_H

#include <stdint.h>

#include "hal_can.h"
#include "slip.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    void *ctx;
    int (*getc)(void *ctx);                                   /* next received byte, -1 if none */
    void (*write)(void *ctx, const uint8_t *p, unsigned n);   /* blocks until queued */
    int64_t (*now_ns)(void *ctx);
    /* Waits until a byte is available or deadline_ns (< 0: none) passed; may return early. */
    void (*wait)(void *ctx, int64_t deadline_ns);
    /* Sleeps until deadline_ns; received bytes are kept by the driver meanwhile. */
    void (*sleep_until)(void *ctx, int64_t deadline_ns);
} uart_byte_io_t;

typedef struct {
    uart_byte_io_t io;
    slip_rx_t slip;
    uint32_t bad_frames;   /* SLIP frames that were not a valid standard CAN frame */
} uart_can_port_t;

void uart_can_port_init(uart_can_port_t *self, uart_byte_io_t io);
fw_can_port_t uart_can_port(uart_can_port_t *self);

#ifdef __cplusplus
}
#endif

#endif
