/* libFuzzer: CAN frames (16-byte wire form, fw_can_frame_to_wire) through the firmware's CAN
 * receive path (fw_can_rx_frame: length, CRC, rolling counter, sample assembly) into the core,
 * and the command decoder (fw_can_decode_act). A completed sample must have 1..8 measurements
 * and the seq the counter says; every command it gives must be finite. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fw_app.h"
#include "fw_can.h"
#include "fw_gains.h"

static fw_app_t app;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fw_can_rx_t rx;
    size_t pos;
    int64_t t = 0;
    if (fw_n_designs == 0) return 0;
    if (!fw_app_init(&app, size > 0 ? fw_designs[data[0] % fw_n_designs] : NULL)) abort();
    fw_can_rx_init(&rx);
    for (pos = 1; pos + FW_CAN_WIRE_SIZE <= size; pos += FW_CAN_WIRE_SIZE) {
        fw_can_frame_t f;
        fw_sample_t s;
        fw_can_config_t cfg;
        fw_can_act_t act;
        fw_command_t cmd;
        fw_can_rx_result_t r;
        if (!fw_can_frame_from_wire(data + pos, &f)) continue;
        (void)fw_can_decode_act(&f, &act);
        (void)fw_can_check(&f);
        r = fw_can_rx_frame(&rx, &f, t += 1000, &s, &cfg);
        if (r != FW_CAN_RX_SAMPLE) continue;
        if (s.n_y < 1 || s.n_y > FW_MAX_NY || (s.seq & 0xF) != (int64_t)rx.asm_counter) abort();
        if (fw_app_resend(&app, &s, &cmd) || fw_app_on_sample(&app, &s, &cmd)) {
            for (int i = 0; i < FW_MAX_NU; i++)
                if (!isfinite(cmd.force[i]) || !isfinite(cmd.voltage[i])) abort();
        }
    }
    return 0;
}
