/* Hardware/transport abstraction of the damperctl firmware loop.
 *
 * The loop (firmware/main_sil.c on Linux, a main.c on the target) only talks to
 * the world through this table, so the same loop can run over LCM, CAN or a test
 * double. ctx is the implementation's own state. Times are monotonic [ns]. */
#ifndef DAMPERCTL_HAL_H
#define DAMPERCTL_HAL_H

#include <stdint.h>

#include "fw_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    HAL_RX_ERROR = -1,   /* transport broken: stop */
    HAL_RX_TIMEOUT = 0,  /* nothing within the timeout, or woken by a signal */
    HAL_RX_SAMPLE = 1    /* *sample filled with a decoded, well-formed sample */
} hal_rx_t;

typedef struct hal {
    void *ctx;
    /* Next well-formed sample, waiting at most timeout_ns (0: do not wait, < 0: no limit).
     * Malformed input is counted by the implementation and never delivered. */
    hal_rx_t (*receive)(void *ctx, fw_sample_t *sample, int64_t timeout_ns);
    int (*send_command)(void *ctx, const fw_command_t *cmd);    /* 0 on success */
    int (*send_status)(void *ctx, const fw_status_t *status);   /* 0 on success */
    int64_t (*now_ns)(void *ctx);                               /* [ns] monotonic */
    void (*sleep_until_ns)(void *ctx, int64_t deadline_ns);     /* [ns] absolute, monotonic */
} hal_t;

#ifdef __cplusplus
}
#endif

#endif
