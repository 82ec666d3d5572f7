/* SLIP framing (RFC 1055) of the 16-byte CAN frames (fw_can_frame_to_wire) on a byte stream:
 * END, the frame with END/ESC escaped, END. A receiver resynchronises on the next END after any
 * garbage; a frame that is not 16 bytes long is counted and dropped. Portable C99. */
#ifndef DAMPERCTL_SLIP_H
#define DAMPERCTL_SLIP_H

#include <stdbool.h>
#include <stdint.h>

#include "fw_can.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SLIP_END 0xC0u
#define SLIP_ESC 0xDBu
#define SLIP_ESC_END 0xDCu
#define SLIP_ESC_ESC 0xDDu
#define SLIP_MAX_ENCODED (2u + 2u * FW_CAN_WIRE_SIZE) /* worst case: every byte escaped */

typedef struct {
    uint8_t buf[FW_CAN_WIRE_SIZE];
    uint8_t len;
    bool esc;
    bool overflow;
    uint32_t bad_frames;    /* wrong length or bad escape */
} slip_rx_t;

void slip_rx_init(slip_rx_t *self);

/* Feeds one byte; true when self->buf holds a complete 16-byte frame (valid until the next call). */
bool slip_rx_byte(slip_rx_t *self, uint8_t byte);

/* Encodes FW_CAN_WIRE_SIZE bytes; returns the encoded length (<= SLIP_MAX_ENCODED). */
unsigned slip_encode(const uint8_t in[FW_CAN_WIRE_SIZE], uint8_t out[SLIP_MAX_ENCODED]);

#ifdef __cplusplus
}
#endif

#endif
