/* LCM implementation of hal_t (Linux SIL): SENSORS in, COMMANDS and
 * CONTROLLER_STATUS out, encoded with the lcm-gen C bindings of damperctl_msgs. */
#ifndef DAMPERCTL_HAL_LCM_H
#define DAMPERCTL_HAL_LCM_H

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <lcm/lcm.h>

#include "fw_app.h"
#include "run_auth.h"
#include "hal.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HAL_LCM_CHANNEL_SENSORS "SENSORS"
#define HAL_LCM_CHANNEL_COMMANDS "COMMANDS"
#define HAL_LCM_CHANNEL_STATUS "CONTROLLER_STATUS"
#define HAL_LCM_CHANNEL_PREVIEW "ROAD_PREVIEW"
/* road_preview_t is 590 bytes (every encoding: fixed-size fields) */
#define HAL_LCM_PREVIEW_BUF_BYTES 1024

/* Largest message we encode: controller_status_t is ~80 bytes + the controller name. */
#define HAL_LCM_TX_BUF_BYTES 512

typedef enum {
    HAL_LCM_RX_DELIVERED = 0,  /* decoded; now the pending sample */
    HAL_LCM_RX_MALFORMED,      /* bad fingerprint, truncated, n_y outside 0..FW_MAX_NY */
    HAL_LCM_RX_OVERSIZED,      /* longer than the largest valid encoding */
    HAL_LCM_RX_FORGED          /* keyed run: its auth_tag does not verify (run_auth.h) */
} hal_lcm_rx_result_t;

typedef struct hal_lcm {
    lcm_t *lcm;                  /* NULL until hal_lcm_open() (or for offline tests) */
    lcm_subscription_t *sub;
    lcm_subscription_t *preview_sub; /* ROAD_PREVIEW (hal_lcm_open) */
    int preview_max_bytes;           /* the road_preview_t encoding's length */
    uint32_t preview_frames;         /* frames delivered to the app */
    int fd;                      /* lcm_get_fileno(): readable when a message is queued */
    fw_app_t *app;               /* gets the rx error counts; may be NULL */
    bool has_wait_mask;
    sigset_t wait_mask;          /* signal mask while blocked in receive (ppoll) */
    int sensor_max_bytes;        /* largest valid sensor_sample_t encoding */
    bool pending;                /* a decoded sample not yet handed out by receive */
    fw_sample_t pending_sample;
    uint32_t superseded;         /* pending samples overwritten before being received */
    run_auth_t auth;              /* the run's key (hal_lcm_init: unkeyed; hal_lcm_set_key) */
    uint8_t rx_buf[HAL_LCM_TX_BUF_BYTES]; /* a received SENSORS, verified in place */
    uint8_t tx_buf[HAL_LCM_TX_BUF_BYTES];
    uint8_t preview_buf[HAL_LCM_PREVIEW_BUF_BYTES]; /* a received ROAD_PREVIEW, verified in place */
} hal_lcm_t;

/* No network: state only (tests feed hal_lcm_handle_sensor_bytes directly). */
void hal_lcm_init(hal_lcm_t *self, fw_app_t *app);

/* Keys the run (docs/INTERFACES.md, "Authenticated run"): from now on every SENSORS must carry a
 * tag that verifies (else dropped, counted in rx_forged) and every message sent is tagged. */
void hal_lcm_set_key(hal_lcm_t *self, const uint8_t secret[RUN_AUTH_KEY_FILE_BYTES]);

/* Creates the LCM instance on url and subscribes to SENSORS. wait_mask (may be NULL)
 * is the signal mask installed atomically while receive() waits, so a caller that
 * keeps SIGTERM blocked elsewhere never misses it. Returns 0, -1 if lcm_create
 * failed (e.g. no multicast route), -2 if subscribing / the LCM self test failed. */
int hal_lcm_open(hal_lcm_t *self, const char *url, const sigset_t *wait_mask);
void hal_lcm_close(hal_lcm_t *self);

/* The hal_t table over self. */
hal_t hal_lcm_hal(hal_lcm_t *self);

/* The SENSORS message handler body: validates, authenticates (keyed run) and decodes one raw LCM
 * payload; errors are counted in self->app and the sample is not delivered. */
hal_lcm_rx_result_t hal_lcm_handle_sensor_bytes(hal_lcm_t *self, const void *buf, size_t len);

/* The ROAD_PREVIEW handler body: validates, authenticates (keyed run) and decodes one frame into
 * fw_app_on_preview(); errors are counted in self->app (rx_malformed, rx_oversized, rx_forged). */
hal_lcm_rx_result_t hal_lcm_handle_preview_bytes(hal_lcm_t *self, const void *buf, size_t len);
/* Encode (and tag, keyed run) into self->tx_buf; return the length, or < 0 if it does not fit. */
int hal_lcm_encode_command(hal_lcm_t *self, const fw_command_t *cmd);
int hal_lcm_encode_status(hal_lcm_t *self, const fw_status_t *status);

#ifdef __cplusplus
}
#endif

#endif
