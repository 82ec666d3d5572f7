/* CAN HAL: hal_t (firmware/hal/hal.h) over any CAN frame port.
 *
 * A port moves single frames: bxCAN on the STM32F407, the CMSDK UART (SLIP-framed 16-byte frames)
 * on QEMU's mps2-an386, a SocketCAN raw socket or a UDP tunnel on Linux. This file is portable C99:
 * no OS, no heap; the frame codec is fw_can.h. */
#ifndef DAMPERCTL_HAL_CAN_H
#define DAMPERCTL_HAL_CAN_H

#include <stdbool.h>
#include <stdint.h>

#include "fw_app.h"
#include "fw_can.h"
#include "hal.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fw_can_port {
    void *ctx;
    /* 0 on success, < 0 when the frame could not be queued */
    int (*send)(void *ctx, const fw_can_frame_t *f);
    /* 1: *f received; 0: nothing within timeout_ns (0: do not wait, < 0: no limit) or woken by a
     * signal; < 0: port broken */
    int (*recv)(void *ctx, fw_can_frame_t *f, int64_t timeout_ns);
    int64_t (*now_ns)(void *ctx);                           /* [ns] monotonic */
    void (*sleep_until_ns)(void *ctx, int64_t deadline_ns); /* [ns] absolute; may return early */
} fw_can_port_t;

typedef struct {
    fw_can_port_t port;
    fw_app_t *app;          /* rejected frames are counted there too (rx_malformed) */
    fw_can_rx_t rx;
    fw_can_tx_t tx;
    uint8_t mode;           /* fw_can_mode_t, reported in FW_STATUS */
    bool config_pending;
    fw_can_config_t config;
    uint32_t send_errors;
} hal_can_t;

void hal_can_init(hal_can_t *self, fw_app_t *app, fw_can_port_t port);
hal_t hal_can_hal(hal_can_t *self);

/* A FW_CONFIG frame arrived since the last call (receive() returns HAL_RX_TIMEOUT for it, so the
 * loop sees it at once). */
bool hal_can_take_config(hal_can_t *self, fw_can_config_t *config);

#ifdef __cplusplus
}
#endif

#endif
