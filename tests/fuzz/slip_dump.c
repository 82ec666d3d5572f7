/* slip-dump: the firmware's SLIP decoder over stdin; prints each delivered frame as hex, one per
 * line, then "bad N" (slip_rx_t.bad_frames). For the C-vs-Python SLIP comparison
 * (tests/flash/test_slip_differential.py). */
#include <stdio.h>

#include "slip.h"

int main(void)
{
    slip_rx_t rx;
    int c;
    slip_rx_init(&rx);
    while ((c = getchar()) != EOF) {
        if (slip_rx_byte(&rx, (uint8_t)c)) {
            unsigned i;
            for (i = 0; i < FW_CAN_WIRE_SIZE; i++) printf("%02x", rx.buf[i]);
            printf("\n");
        }
    }
    printf("bad %u\n", (unsigned)rx.bad_frames);
    return 0;
}
