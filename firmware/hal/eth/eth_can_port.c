#include "eth_can_port.h"

#include <string.h>

static void start_packet(eth_can_port_t *self)
{
    memset(self->tx, 0, ETH_CAN_HEADER);
    memset(self->tx, 0xFF, 6); /* to whoever bridges the link */
    memcpy(self->tx + 6, self->mac, 6);
    self->tx[12] = (uint8_t)(ETH_CAN_ETHERTYPE >> 8);
    self->tx[13] = (uint8_t)(ETH_CAN_ETHERTYPE & 0xFFu);
    self->tx[14] = ETH_CAN_MAGIC;
    self->tx_n = 0u;
}

void eth_can_port_init(eth_can_port_t *self, eth_packet_io_t io, const uint8_t mac[6])
{
    memset(self, 0, sizeof *self);
    self->io = io;
    memcpy(self->mac, mac, 6);
    start_packet(self);
}

void eth_can_port_flush(eth_can_port_t *self)
{
    unsigned n;
    if (self->tx_n == 0u) {
        return;
    }
    self->tx[15] = (uint8_t)self->tx_n;
    n = ETH_CAN_HEADER + self->tx_n * FW_CAN_WIRE_SIZE;
    if (n < ETH_CAN_MIN_PACKET) {
        memset(self->tx + n, 0, ETH_CAN_MIN_PACKET - n);
        n = ETH_CAN_MIN_PACKET;
    }
    if (self->io.send(self->io.ctx, self->tx, n) < 0) {
        self->send_errors++;
    }
    start_packet(self);
}

static int port_send(void *ctx, const fw_can_frame_t *f)
{
    eth_can_port_t *self = (eth_can_port_t *)ctx;
    fw_can_frame_to_wire(f, self->tx + ETH_CAN_HEADER + self->tx_n * FW_CAN_WIRE_SIZE);
    self->tx_n++;
    if (self->tx_n == ETH_CAN_MAX_FRAMES) {
        eth_can_port_flush(self);
    }
    return 0;
}

/* Takes the next received packet if it is a well-formed frame packet: 1, 0 if none. */
static int next_packet(eth_can_port_t *self)
{
    for (;;) {
        const int n = self->io.recv(self->io.ctx, self->rx, (unsigned)sizeof self->rx);
        unsigned count;
        if (n == 0) {
            return 0;
        }
        if (n < 0 || (unsigned)n < ETH_CAN_HEADER) {
            self->bad_packets++;
            continue;
        }
        count = self->rx[15];
        if (self->rx[12] != (uint8_t)(ETH_CAN_ETHERTYPE >> 8) ||
            self->rx[13] != (uint8_t)(ETH_CAN_ETHERTYPE & 0xFFu) || self->rx[14] != ETH_CAN_MAGIC ||
            count == 0u || count > ETH_CAN_MAX_FRAMES ||
            ETH_CAN_HEADER + count * FW_CAN_WIRE_SIZE > (unsigned)n) {
            self->bad_packets++;
            continue;
        }
        self->rx_n = count;
        self->rx_next = 0u;
        return 1;
    }
}

static int port_recv(void *ctx, fw_can_frame_t *f, int64_t timeout_ns)
{
    eth_can_port_t *self = (eth_can_port_t *)ctx;
    const int64_t deadline = timeout_ns > 0 ? self->io.now_ns(self->io.ctx) + timeout_ns : -1;
    for (;;) {
        while (self->rx_next < self->rx_n || next_packet(self)) {
            const uint8_t *w = self->rx + ETH_CAN_HEADER + self->rx_next * FW_CAN_WIRE_SIZE;
            self->rx_next++;
            if (fw_can_frame_from_wire(w, f)) {
                return 1;
            }
            self->bad_frames++;
        }
        eth_can_port_flush(self); /* nothing to read: what we have to say goes out before we wait */
        if (timeout_ns == 0 || (timeout_ns > 0 && self->io.now_ns(self->io.ctx) >= deadline)) {
            return 0;
        }
        self->io.wait(self->io.ctx, deadline);
    }
}

static int64_t port_now_ns(void *ctx)
{
    eth_can_port_t *self = (eth_can_port_t *)ctx;
    return self->io.now_ns(self->io.ctx);
}

static void port_sleep_until_ns(void *ctx, int64_t deadline_ns)
{
    eth_can_port_t *self = (eth_can_port_t *)ctx;
    eth_can_port_flush(self);
    self->io.sleep_until(self->io.ctx, deadline_ns);
}

fw_can_port_t eth_can_port(eth_can_port_t *self)
{
    fw_can_port_t p;
    p.ctx = self;
    p.send = port_send;
    p.recv = port_recv;
    p.now_ns = port_now_ns;
    p.sleep_until_ns = port_sleep_until_ns;
    return p;
}
