#include "slip.h"

void slip_rx_init(slip_rx_t *self)
{
    self->len = 0u;
    self->esc = false;
    self->overflow = false;
    self->bad_frames = 0u;
}

static void slip_put(slip_rx_t *self, uint8_t byte)
{
    if (self->len < FW_CAN_WIRE_SIZE) {
        self->buf[self->len++] = byte;
    } else {
        self->overflow = true;
    }
}

bool slip_rx_byte(slip_rx_t *self, uint8_t byte)
{
    if (byte == SLIP_END) {
        const bool complete = (self->len == FW_CAN_WIRE_SIZE) && !self->overflow && !self->esc;
        if (!complete && (self->len > 0u || self->overflow || self->esc)) {
            self->bad_frames++; /* an empty frame (END END) is just a separator */
        }
        self->len = complete ? FW_CAN_WIRE_SIZE : 0u;
        self->esc = false;
        self->overflow = false;
        if (complete) {
            self->len = 0u; /* buf stays valid until the next byte */
            return true;
        }
        return false;
    }
    if (self->esc) {
        self->esc = false;
        if (byte == SLIP_ESC_END) {
            slip_put(self, SLIP_END);
        } else if (byte == SLIP_ESC_ESC) {
            slip_put(self, SLIP_ESC);
        } else {
            self->overflow = true; /* protocol violation: drop this frame at its END */
        }
        return false;
    }
    if (byte == SLIP_ESC) {
        self->esc = true;
        return false;
    }
    slip_put(self, byte);
    return false;
}

unsigned slip_encode(const uint8_t in[FW_CAN_WIRE_SIZE], uint8_t out[SLIP_MAX_ENCODED])
{
    unsigned i, n = 0u;
    out[n++] = SLIP_END;
    for (i = 0; i < FW_CAN_WIRE_SIZE; i++) {
        if (in[i] == SLIP_END) {
            out[n++] = SLIP_ESC;
            out[n++] = SLIP_ESC_END;
        } else if (in[i] == SLIP_ESC) {
            out[n++] = SLIP_ESC;
            out[n++] = SLIP_ESC_ESC;
        } else {
            out[n++] = in[i];
        }
    }
    out[n++] = SLIP_END;
    return n;
}
