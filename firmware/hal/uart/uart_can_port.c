#include "uart_can_port.h"

void uart_can_port_init(uart_can_port_t *self, uart_byte_io_t io)
{
    self->io = io;
    slip_rx_init(&self->slip);
    self->bad_frames = 0u;
}

static int port_send(void *ctx, const fw_can_frame_t *f)
{
    uart_can_port_t *self = (uart_can_port_t *)ctx;
    uint8_t wire[FW_CAN_WIRE_SIZE];
    uint8_t enc[SLIP_MAX_ENCODED];
    unsigned n;
    fw_can_frame_to_wire(f, wire);
    n = slip_encode(wire, enc);
    self->io.write(self->io.ctx, enc, n);
    return 0;
}

static int port_recv(void *ctx, fw_can_frame_t *f, int64_t timeout_ns)
{
    uart_can_port_t *self = (uart_can_port_t *)ctx;
    const int64_t deadline = timeout_ns > 0 ? self->io.now_ns(self->io.ctx) + timeout_ns : -1;
    for (;;) {
        int c;
        while ((c = self->io.getc(self->io.ctx)) >= 0) {
            if (slip_rx_byte(&self->slip, (uint8_t)c)) {
                if (fw_can_frame_from_wire(self->slip.buf, f)) {
                    return 1;
                }
                self->bad_frames++;
            }
        }
        if (timeout_ns == 0 || (timeout_ns > 0 && self->io.now_ns(self->io.ctx) >= deadline)) {
            return 0;
        }
        self->io.wait(self->io.ctx, deadline);
    }
}

static int64_t port_now_ns(void *ctx)
{
    uart_can_port_t *self = (uart_can_port_t *)ctx;
    return self->io.now_ns(self->io.ctx);
}

static void port_sleep_until_ns(void *ctx, int64_t deadline_ns)
{
    uart_can_port_t *self = (uart_can_port_t *)ctx;
    self->io.sleep_until(self->io.ctx, deadline_ns);
}

fw_can_port_t uart_can_port(uart_can_port_t *self)
{
    fw_can_port_t p;
    p.ctx = self;
    p.send = port_send;
    p.recv = port_recv;
    p.now_ns = port_now_ns;
    p.sleep_until_ns = port_sleep_until_ns;
    return p;
}
