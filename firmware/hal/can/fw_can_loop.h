/* The firmware loop of the CAN builds (Cortex-M4F target, QEMU PIL image, Linux damperctl-fw-can):
 * the same lockstep / real-time behaviour as the SIL executable (docs/INTERFACES.md), plus the
 * FW_CONFIG frame (controller, mode, status period; accepted in INIT only) and STATUS_REQUEST.
 * Portable C99, no OS: the port provides time and sleeping. */
#ifndef DAMPERCTL_FW_CAN_LOOP_H
#define DAMPERCTL_FW_CAN_LOOP_H

#include <stdbool.h>
#include <stdint.h>

#include "fw_app.h"
#include "fw_gains.h"
#include "hal_can.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FW_CAN_LOOP_INIT_STATUS_NS (50LL * 1000000LL) /* [ns] status period while INIT */

typedef struct {
    fw_app_t *app;
    hal_can_t *can;
    hal_t hal;
    const fw_gains_t *const *designs;   /* what FW_CONFIG may select (fw_designs) */
    unsigned n_designs;
    uint8_t mode;                       /* fw_can_mode_t */
    uint32_t status_every;              /* steps (lockstep) or periods (real time); 0: none */
    int64_t status_seq;
    int64_t next_init_status_ns;
    int64_t next_tick_ns;               /* real time */
    int64_t periods;                    /* real time */
    bool tick_started;
    uint32_t send_failures;
    uint32_t configs_applied, configs_rejected;
    volatile const int *stop;           /* NULL: run forever (bare metal) */
} fw_can_loop_t;

void fw_can_loop_init(fw_can_loop_t *self, fw_app_t *app, hal_can_t *can, const fw_gains_t *const *designs,
                      unsigned n_designs, uint8_t mode, uint32_t status_every, volatile const int *stop);

/* Runs until *stop (if given) or a port error; sends a final status. 0 = stopped, 1 = port error. */
int fw_can_loop_run(fw_can_loop_t *self);

/* One iteration (what fw_can_loop_run repeats): config, then one receive/step in the current mode.
 * Returns false after a port error. */
bool fw_can_loop_once(fw_can_loop_t *self);

/* Applies one FW_CONFIG: true when taken (CONFIGURE in INIT with a known design; STATUS_REQUEST). */
bool fw_can_loop_config(fw_can_loop_t *self, const fw_can_config_t *config);

void fw_can_loop_publish_status(fw_can_loop_t *self);

/* The design with fw_can_name_id(name) == id; NULL when none (id 0 is "passive", also NULL). */
const fw_gains_t *fw_can_find_design(const fw_gains_t *const *designs, unsigned n, uint32_t id);

#ifdef __cplusplus
}
#endif

#endif
