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

#include "controller.h"
#include "fw_config.h"
#include "fw_gains.h"
#include "fw_types.h"
#include "preview.h"
#include "supervisor.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Opaque-by-convention application state; defined here so it can live in static
 * storage. Touch it only through the fw_app_* functions. */
typedef struct fw_app {
    const fw_gains_t *gains; /* NULL: configured passive */
    controller_t controller;
    supervisor_t supervisor;
    bool has_sample;         /* a first sample was accepted (leaves INIT) */
    int64_t last_sample_seq; /* -1 before the first sample */
    int64_t next_command_seq;
    int64_t steps;
    int32_t rx_malformed, rx_oversized, rx_duplicate, rx_out_of_order;
    int32_t rx_forged; /* SENSORS whose auth_tag did not verify (dropped by the HAL) */
    int32_t deadline_overruns;
    int32_t step_time_max_ns;
    bool transition_pending;   /* state changed since the last fw_app_take_transition() */
    bool has_command;          /* last_command holds the answer to last_sample_seq */
    fw_command_t last_command; /* lockstep: re-sent when the same sample comes again */
    int32_t resent;            /* commands re-sent for repeated samples */
    fw_preview_t preview;      /* road preview feedforward (gains NULL: none) */
} fw_app_t;

/* gains == NULL selects the passive controller (zero force, 0 V).
 * Returns false when the gains fail the controller's test (dimensions, finiteness,
 * limits, dt != FW_DT_S, unknown output_kind); the app is then set up passive, so
 * it is still safe to run, but the caller should refuse to start. */
bool fw_app_init(fw_app_t *self, const fw_gains_t *gains);

/* Adds the road preview feedforward `preview` (NULL: none) to the configured design's
 * feedback (call after fw_app_init). Returns NULL, or why the preview gains do not fit the
 * design (then no preview is used). */
const char *fw_app_set_preview(fw_app_t *self, const fw_preview_gains_t *preview);
/* One ROAD_PREVIEW frame (authenticated by the HAL): into the preview buffer. */
void fw_app_on_preview(fw_app_t *self, const fw_preview_frame_t *frame);
/* Why fw_app_init() would reject these gains, NULL if it would accept them. */
const char *fw_app_check_gains(const fw_gains_t *gains);

/* One controller step for one received sample. Returns true and fills *cmd when
 * the sample is accepted (every accepted sample gets exactly one command);
 * returns false for a duplicate or out-of-order sample (counted, ignored). */
bool fw_app_on_sample(fw_app_t *self, const fw_sample_t *sample, fw_command_t *cmd);

/* Lockstep recovery (docs/INTERFACES.md, "Lockstep protocol"): when `sample` repeats the
 * last accepted seq (the simulator re-sends a sample whose command it did not get), fills
 * *cmd with the command already sent for it, byte for byte the same (same seq), and returns
 * true; the controller is not stepped. Returns false otherwise (*cmd untouched). A lockstep
 * loop calls it before fw_app_on_sample(), so a repeat it answers is not counted in
 * rx_duplicate (it is counted in `resent`). */
bool fw_app_resend(fw_app_t *self, const fw_sample_t *sample, fw_command_t *cmd);

/* Lockstep: the simulator is gone (no sample for the peer timeout). Trips FAULT_STALE and
 * fills *cmd with the passive command (utime = now_us; for a passive configuration the
 * passive command it always sends), which the caller sends before it stops. */
void fw_app_on_peer_lost(fw_app_t *self, int64_t now_us, fw_command_t *cmd);

/* Called by a real-time HAL loop when no new sample arrived for a whole period.
 * The controller does not step (there is no new information; the actuator keeps
 * the last command). After FW_STALE_PERIODS such calls in a row the supervisor
 * trips FAULT_STALE: then it returns true and fills *cmd with the passive
 * failsafe command (utime = now_us), which the caller must send. Otherwise it
 * returns false and *cmd is untouched. */
bool fw_app_on_missed_period(fw_app_t *self, int64_t now_us, fw_command_t *cmd);

void fw_app_note_rx_error(fw_app_t *self, fw_rx_error_t err);
void fw_app_note_overrun(fw_app_t *self);
void fw_app_note_step_time(fw_app_t *self, int32_t ns);

/* Snapshot for controller_status_t; out->seq is left 0 (the publisher numbers them). */
void fw_app_status(const fw_app_t *self, int64_t utime, fw_status_t *out);

fw_state_t fw_app_state(const fw_app_t *self);

/* True once after each state change (INIT->RUN, RUN->FAILSAFE, ...): the caller
 * publishes a status on transitions. Clears the flag. */
bool fw_app_take_transition(fw_app_t *self);

#ifdef __cplusplus
}
#endif

#endif
