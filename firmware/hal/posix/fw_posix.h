/* Glue shared by the Linux firmware programs (damperctl-fw, damperctl-fw-can,
 * damperctl-fw-replay): design lookup and stop-signal handling. POSIX, not for the target. */
#ifndef DAMPERCTL_FW_POSIX_H
#define DAMPERCTL_FW_POSIX_H

#include <signal.h>
#include <stdint.h>

#include "fw_gains.h"
#include "preview.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The design called `name` in fw_designs[], or NULL. */
const fw_gains_t *fw_posix_find_design(const char *name);
/* The road preview gains of design `design` (fw_previews), NULL when it has none. */
const fw_preview_gains_t *fw_posix_find_preview(const char *design);

/* "force", "clipped_voltage", "constant_voltage" or "invalid". */
const char *fw_posix_output_kind_name(uint8_t output_kind);

/* Blocks SIGINT/SIGTERM and installs `handler` for them without SA_RESTART; *wait_mask is the
 * mask to pass to ppoll/pselect, so a stop request can only arrive while waiting and is never
 * lost between "check the stop flag" and "block". */
void fw_posix_block_stop_signals(void (*handler)(int), sigset_t *wait_mask);

#ifdef __cplusplus
}
#endif

#endif
