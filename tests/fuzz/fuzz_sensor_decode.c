/* libFuzzer: SENSORS bytes through the firmware's LCM receive path (hal_lcm_handle_sensor_bytes,
 * the LCM HAL's decoder) into the core (supervisor + controller of a generated design). The
 * input is cut into messages of the valid encoded length (the last one shorter); the first byte
 * picks the design. Every accepted sample must give a command with finite force and voltage
 * within the design's limits (passive when the supervisor trips). */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fw_app.h"
#include "fw_gains.h"
#include "hal_lcm.h"

static fw_app_t app;
static hal_lcm_t hal;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const fw_gains_t *g;
    size_t pos = 1, msg;
    if (size < 1 || fw_n_designs == 0) return 0;
    g = (data[0] & 0x80u) ? NULL : fw_designs[data[0] % fw_n_designs];
    if (!fw_app_init(&app, g)) abort();   /* generated designs are valid */
    hal_lcm_init(&hal, &app);
    msg = (size_t)hal.sensor_max_bytes;
    while (pos < size) {
        const size_t n = size - pos < msg ? size - pos : msg;
        fw_sample_t s;
        fw_command_t cmd;
        hal_t h = hal_lcm_hal(&hal);
        (void)hal_lcm_handle_sensor_bytes(&hal, data + pos, n);
        pos += n;
        if (h.receive(h.ctx, &s, 0) != HAL_RX_SAMPLE) continue;
        if (s.n_y < 0 || s.n_y > FW_MAX_NY) abort();
        if (fw_app_resend(&app, &s, &cmd)) continue;
        if (!fw_app_on_sample(&app, &s, &cmd)) continue;
        if (cmd.n_u < 0 || cmd.n_u > FW_MAX_NU) abort();
        for (int i = 0; i < cmd.n_u; i++) {
            if (!isfinite(cmd.force[i]) || !isfinite(cmd.voltage[i])) abort();
            if (g != NULL && g->output_kind != FW_OUTPUT_FORCE && (cmd.voltage[i] < 0.0f || cmd.voltage[i] > g->v_max)) abort();
            if (g != NULL && g->output_kind == FW_OUTPUT_FORCE && (cmd.force[i] < g->u_min[i] - 1e-3f * fabsf(g->u_min[i]) - 1e-3f ||
                              cmd.force[i] > g->u_max[i] + 1e-3f * fabsf(g->u_max[i]) + 1e-3f))
                abort();
        }
    }
    return 0;
}
