/* damperctl firmware application core: supervisor + controller + fixed-rate step.
 *
 * Pure C99, no heap, no OS, no LCM. A HAL implementation (firmware/hal/) moves
 * fw_sample_t / fw_command_t / fw_status_t to and from the world; host tests and
 * the in-process SIL bench call fw_app_on_sample() directly.
 */
#ifndef DAMPERCTL_FW_APP_H
#define DAMPERCTL_FW_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "fw_config.h"
#include "fw_gains.h"

typedef struct {
    int64_t utime;           /* [us] sample time */
    int64_t seq;             /* [-] sample sequence number */
    int8_t n_y;              /* [-] valid entries of y */
    float y[FW_MAX_NY];      /* [SI] measurements, order per plant file */
} fw_sample_t;

typedef enum { FW_MODE_CONTROL = 0, FW_MODE_PASSIVE = 1, FW_MODE_FAILSAFE = 2 } fw_mode_t;

typedef struct {
    int64_t utime;           /* [us] utime of the answered sample */
    int64_t seq;             /* [-] command sequence number */
    int64_t sample_seq;      /* [-] seq of the answered sample */
    int8_t mode;             /* [-] fw_mode_t */
    int8_t n_u;              /* [-] valid entries */
    float force[FW_MAX_NU];  /* [N] */
    float voltage[FW_MAX_NU];/* [V] */
} fw_command_t;

/* Same meaning as damperctl_msgs.controller_status_t. */
typedef enum { FW_STATE_INIT = 0, FW_STATE_RUN = 1, FW_STATE_FAILSAFE = 2, FW_STATE_PASSIVE = 3 } fw_state_t;
enum {
    FW_FAULT_NONFINITE = 1, FW_FAULT_RANGE = 2, FW_FAULT_STALE = 4,
    FW_FAULT_COUNT = 8, FW_FAULT_OUTPUT = 16
};
typedef enum { FW_RX_MALFORMED, FW_RX_OVERSIZED } fw_rx_error_t;

typedef struct {
    int64_t utime;
    int64_t seq;
    int8_t state;
    int32_t fault_reason;
    const char *controller;
    int64_t steps;
    int64_t last_sample_seq;
    int32_t rx_malformed, rx_oversized, rx_duplicate, rx_out_of_order;
    int32_t faults;
    int32_t deadline_overruns;
    int32_t step_time_max_ns;
} fw_status_t;

/* Opaque-by-convention application state; defined here so it can live in static storage. */
typedef struct fw_app fw_app_t;

/* gains == NULL selects the passive controller (zero force, 0 V). */
void fw_app_init(fw_app_t *self, const fw_gains_t *gains);

/* One controller step for one received sample. Returns true and fills *cmd when
 * the sample is accepted (every accepted sample gets exactly one command);
 * returns false for a duplicate or out-of-order sample (counted, ignored). */
bool fw_app_on_sample(fw_app_t *self, const fw_sample_t *sample, fw_command_t *cmd);

/* Called by a real-time HAL loop when no new sample arrived for a whole period. */
void fw_app_on_missed_period(fw_app_t *self, int64_t now_us, fw_command_t *cmd);
void fw_app_note_rx_error(fw_app_t *self, fw_rx_error_t err);
void fw_app_note_overrun(fw_app_t *self);
void fw_app_note_step_time(fw_app_t *self, int32_t ns);
void fw_app_status(const fw_app_t *self, int64_t utime, fw_status_t *out);

#endif
