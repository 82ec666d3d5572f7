/* Controller table, indexed by controller_type_t (crazyflie-firmware style):
 * each entry is an init/test/update/reset set working on one controller_t. */
#ifndef DAMPERCTL_CONTROLLER_H
#define DAMPERCTL_CONTROLLER_H

#include <stdbool.h>
#include <stdint.h>

#include "fw_config.h"
#include "fw_gains.h"
#include "ss_controller.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    CONTROLLER_PASSIVE = 0,     /* zero force, 0 V (no gains) */
    CONTROLLER_STATE_SPACE,     /* u = actuator force [N] */
    CONTROLLER_CLIPPED_OPTIMAL, /* u = desired force f_c [N]; clipped-optimal law -> MR voltage [V] */
    CONTROLLER_CONSTANT_VOLTAGE, /* MR damper held at v_max */
    CONTROLLER_MODIFIED_CLIPPED, /* u = f_c [N]; modified clipped-optimal law -> MR voltage [V] */
    CONTROLLER_OUT_OF_TREE,      /* the out-of-tree controller below (built with FW_OUT_OF_TREE) */
    CONTROLLER_COUNT
} controller_type_t;

typedef struct {
    uint8_t n_u;              /* valid entries */
    float force[FW_MAX_NU];   /* [N] actuator force, or f_c for the clipped law */
    float voltage[FW_MAX_NU]; /* [V] MR damper voltage, 0 for force actuators */
} controller_output_t;

struct controller;
typedef bool (*controller_update_fn)(struct controller *self, const float *y,
                                     controller_output_t *out);

typedef struct controller {
    controller_type_t type;
    controller_update_fn update; /* the table's update for type, set by controller_init */
    ss_controller_t ss;          /* unused by CONTROLLER_PASSIVE */
} controller_t;

typedef struct {
    const char *name;
    void (*init)(controller_t *self, const fw_gains_t *gains);
    /* NULL when usable, else why not (static string) */
    const char *(*check)(const fw_gains_t *gains);
    /* false when the output or state is not finite (caller resets) */
    bool (*update)(controller_t *self, const float *y, controller_output_t *out);
    void (*reset)(controller_t *self);
} controller_fcns_t;

/* Controller for gains->output_kind; gains == NULL -> CONTROLLER_PASSIVE; an unknown
 * output_kind -> CONTROLLER_COUNT (invalid, fails controller_check). */
controller_type_t controller_type_for(const fw_gains_t *gains);

const char *controller_name(controller_type_t type);

/* Why `type` cannot run these gains (NULL if it can). Includes dt == FW_DT_S. */
const char *controller_check(controller_type_t type, const fw_gains_t *gains);

/* type must be < CONTROLLER_COUNT. */
void controller_init(controller_t *self, controller_type_t type, const fw_gains_t *gains);
bool controller_test(const controller_t *self);
bool controller_update(controller_t *self, const float *y, controller_output_t *out);
void controller_reset(controller_t *self);

/* Passive output: n_u entries of 0 N, 0 V. */
void controller_passive_output(uint8_t n_u, controller_output_t *out);

/* Clipped-optimal law (Dyke et al. 1996) for one MR damper:
 * v = v_max * H((f_c - f) * f), H(0) = 0, f the measured damper force [N]:
 * full voltage only while the damper force must grow in magnitude toward f_c. */
float clipped_optimal_voltage(float f_c, float f_measured, float v_max);

/* Modified clipped-optimal law (Yoshida and Dyke 2004) for one MR damper:
 * v = v_max * min(1, |f_c| / f_full) * H((f_c - f) * f), f_full > 0 the demanded force [N] that
 * asks for full voltage (the design's force limit u_max): the voltage follows the demand's size
 * instead of switching between 0 and v_max. */
float modified_clipped_voltage(float f_c, float f_measured, float v_max, float f_full);

/* ---- out-of-tree controller (docs/CONTROLLERS.md) ------------------------------------------
 * A controller written outside firmware/, in the spirit of crazyflie's out-of-tree controllers:
 * one C file defines these three functions, and `damperctl try --controller DIR` compiles it with
 * the firmware core (-DFW_OUT_OF_TREE) into a firmware binary whose one design has output_kind
 * FW_OUTPUT_OUT_OF_TREE. The firmware calls them from its fixed-rate step, behind the supervisor:
 *   controller_oot_init()   once at start-up and after every supervisor recovery (reset state);
 *   controller_oot_test()   once at start-up: NULL when the controller runs with ny measurements
 *                           and nu actuators at FW_RATE_HZ, else why not (static string); the
 *                           firmware then refuses to start;
 *   controller_oot_update() once per sample: y[0..ny-1] the measurements [SI, plant file order],
 *                           write force[0..nu-1] [N] (actuator force, or the desired force of an
 *                           MR damper) and voltage[0..nu-1] [V] (MR damper; leave 0 otherwise).
 *                           Both arrays are zeroed before the call. A non-finite output trips the
 *                           supervisor (FAULT_OUTPUT: passive output, init() after recovery);
 *                           finite outputs are clamped to the design's [u_min, u_max], [0, v_max].
 * No heap, no I/O, no blocking: a step must take well under 1 / FW_RATE_HZ. */
#ifdef FW_OUT_OF_TREE
void controller_oot_init(void);
const char *controller_oot_test(uint8_t ny, uint8_t nu);
void controller_oot_update(const float *y, uint8_t ny, float *force, float *voltage, uint8_t nu);
#endif

#ifdef __cplusplus
}
#endif

#endif
