/* libFuzzer: the firmware's SLIP decoder (firmware/hal/uart/slip.c) on any byte stream. Every
 * frame it delivers is 16 bytes that slip_encode() frames again and that decode back to the same
 * bytes; the decoder's buffer never holds more than a frame. The C-vs-Python comparison on a
 * shared corpus is tests/flash/test_slip_differential.py (with tests/fuzz/slip_dump.c). */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "slip.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    slip_rx_t rx;
    size_t i;
    slip_rx_init(&rx);
    for (i = 0; i < size; i++) {
        if (slip_rx_byte(&rx, data[i])) {
            uint8_t frame[FW_CAN_WIRE_SIZE], enc[SLIP_MAX_ENCODED];
            slip_rx_t again;
            unsigned n, k, got = 0;
            memcpy(frame, rx.buf, sizeof frame);
            n = slip_encode(frame, enc);
            if (n < 2 + FW_CAN_WIRE_SIZE || n > SLIP_MAX_ENCODED) abort();
            slip_rx_init(&again);
            for (k = 0; k < n; k++) {
                if (slip_rx_byte(&again, enc[k])) {
                    if (memcmp(again.buf, frame, sizeof frame) != 0) abort();
                    got++;
                }
            }
            if (got != 1 || again.bad_frames != 0) abort();
        }
        if (rx.len > FW_CAN_WIRE_SIZE) abort();
    }
    return 0;
}
