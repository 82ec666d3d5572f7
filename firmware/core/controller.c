#include "controller.h"

#include <math.h>
#include <stddef.h>

/* ---- passive ---------------------------------------------------------------- */

static void passive_init(controller_t *self, const fw_gains_t *gains)
{
    ss_controller_init(&self->ss, gains);
}

static const char *passive_check(const fw_gains_t *gains)
{
    (void)gains;
    return NULL;
}

static bool passive_update(controller_t *self, const float *y, controller_output_t *out)
{
    (void)y;
    controller_passive_output(self->ss.gains != NULL ? self->ss.gains->nu : 0u, out);
    return true;
}

static void passive_reset(controller_t *self)
{
    (void)self;
}

/* ---- state space (force output) --------------------------------------------- */

static void ss_init(controller_t *self, const fw_gains_t *gains)
{
    ss_controller_init(&self->ss, gains);
}

static const char *ss_check(const fw_gains_t *gains)
{
    const char *why = ss_controller_check_gains(gains);
    if (why != NULL) {
        return why;
    }
    if (fabsf(gains->dt - FW_DT_S) > FW_DT_REL_TOL * FW_DT_S) {
        return "dt does not match FW_RATE_HZ";
    }
    return NULL;
}

/* out->force[0 .. n_u - 1] from the step; the entries beyond n_u and the voltages are 0 */
static inline bool ss_update_into(controller_t *self, const float *y, controller_output_t *out)
{
    unsigned i;
    for (i = 0; i < FW_MAX_NU; i++) {
        out->force[i] = 0.0f;
        out->voltage[i] = 0.0f;
    }
    out->n_u = self->ss.gains->nu;
    /* ss_controller_update's body: the step chosen by ss_controller_init, one call fewer */
    return self->ss.step(&self->ss, y, out->force);
}

static bool ss_update(controller_t *self, const float *y, controller_output_t *out)
{
    return ss_update_into(self, y, out);
}

static void ss_reset(controller_t *self)
{
    ss_controller_reset(&self->ss);
}

/* ---- clipped optimal (MR damper voltage) ------------------------------------ */

float clipped_optimal_voltage(float f_c, float f_measured, float v_max)
{
    /* Strictly positive product only: H(0) = 0, and NaN compares false -> 0 V. */
    return ((f_c - f_measured) * f_measured > 0.0f) ? v_max : 0.0f;
}

static const char *clipped_check(const fw_gains_t *gains)
{
    unsigned i;
    const char *why = ss_check(gains);
    if (why != NULL) {
        return why;
    }
    if (!isfinite(gains->v_max) || !(gains->v_max > 0.0f)) {
        return "v_max not finite and > 0";
    }
    if (gains->force_y_index == NULL) {
        return "force_y_index missing";
    }
    for (i = 0; i < gains->nu; i++) {
        if (gains->force_y_index[i] < 0 || gains->force_y_index[i] >= (int)gains->ny) {
            return "force_y_index outside 0..ny-1";
        }
    }
    return NULL;
}

static bool clipped_update(controller_t *self, const float *y, controller_output_t *out)
{
    const fw_gains_t *g = self->ss.gains;
    const bool ok = ss_update_into(self, y, out); /* out->force = f_c */
    const unsigned nu = g->nu;
    const float v_max = g->v_max;
    const int8_t *idx = g->force_y_index;
    unsigned i;
    /* unrolled: no loop counter for the 1 or 2 outputs of today's designs */
#pragma GCC unroll 4
    for (i = 0; i < FW_MAX_NU; i++) {
        if (i >= nu) {
            break;
        }
        out->voltage[i] = clipped_optimal_voltage(out->force[i], y[idx[i]], v_max);
    }
    return ok;
}

/* one MR damper (every shipped clipped design): no output count read, no loop, chosen by
 * controller_init */
static bool clipped_update_1(controller_t *self, const float *y, controller_output_t *out)
{
    const fw_gains_t *g = self->ss.gains;
    const bool ok = ss_update_into(self, y, out); /* out->force = f_c */
    out->voltage[0] = clipped_optimal_voltage(out->force[0], y[g->force_y_index[0]], g->v_max);
    return ok;
}

/* ---- modified clipped optimal (MR damper voltage scaled by the demand) -------- */

float modified_clipped_voltage(float f_c, float f_measured, float v_max, float f_full)
{
    float ratio;
    if (!((f_c - f_measured) * f_measured > 0.0f)) {
        return 0.0f; /* as the clipped law: H(0) = 0, NaN -> 0 V */
    }
    ratio = fabsf(f_c) / f_full;
    return (ratio < 1.0f) ? v_max * ratio : v_max;
}

static const char *modified_clipped_check(const fw_gains_t *gains)
{
    unsigned i;
    const char *why = clipped_check(gains);
    if (why != NULL) {
        return why;
    }
    for (i = 0; i < gains->nu; i++) {
        if (!isfinite(gains->u_max[i]) || !(gains->u_max[i] > 0.0f)) {
            return "u_max (full-voltage force) not finite and > 0";
        }
    }
    return NULL;
}

static bool modified_clipped_update(controller_t *self, const float *y, controller_output_t *out)
{
    const fw_gains_t *g = self->ss.gains;
    const bool ok = ss_update_into(self, y, out); /* out->force = f_c */
    const unsigned nu = g->nu;
    unsigned i;
    for (i = 0; i < nu && i < FW_MAX_NU; i++) {
        out->voltage[i] =
            modified_clipped_voltage(out->force[i], y[g->force_y_index[i]], g->v_max, g->u_max[i]);
    }
    return ok;
}

/* one MR damper: as clipped_update_1 */
static bool modified_clipped_update_1(controller_t *self, const float *y, controller_output_t *out)
{
    const fw_gains_t *g = self->ss.gains;
    const bool ok = ss_update_into(self, y, out); /* out->force = f_c */
    out->voltage[0] =
        modified_clipped_voltage(out->force[0], y[g->force_y_index[0]], g->v_max, g->u_max[0]);
    return ok;
}

/* ---- constant voltage (MR damper passive-on) ------------------------------------ */

static const char *constant_check(const fw_gains_t *gains)
{
    if (gains->nu < 1u || gains->nu > FW_MAX_NU || gains->ny > FW_MAX_NY) {
        return "nu must be 1..FW_MAX_NU and ny <= FW_MAX_NY";
    }
    if (!isfinite(gains->v_max) || !(gains->v_max > 0.0f)) {
        return "v_max not finite and > 0";
    }
    return NULL;
}

static bool constant_update(controller_t *self, const float *y, controller_output_t *out)
{
    unsigned i;
    (void)y;
    out->n_u = self->ss.gains->nu;
    for (i = 0; i < FW_MAX_NU; i++) {
        out->force[i] = 0.0f;
        out->voltage[i] = (i < out->n_u) ? self->ss.gains->v_max : 0.0f;
    }
    return true;
}

/* ---- out of tree (controller.h, FW_OUT_OF_TREE) -------------------------------------- */

static const char *oot_check(const fw_gains_t *gains)
{
    unsigned i;
    if (gains->nu < 1u || gains->nu > FW_MAX_NU || gains->ny < 1u || gains->ny > FW_MAX_NY) {
        return "nu must be 1..FW_MAX_NU and ny 1..FW_MAX_NY";
    }
    if (fabsf(gains->dt - FW_DT_S) > FW_DT_REL_TOL * FW_DT_S) {
        return "dt does not match FW_RATE_HZ";
    }
    if (gains->u_min == NULL || gains->u_max == NULL || gains->y_min == NULL ||
        gains->y_max == NULL) {
        return "u_min, u_max, y_min or y_max missing";
    }
    for (i = 0; i < gains->nu; i++) {
        if (!isfinite(gains->u_min[i]) || !isfinite(gains->u_max[i]) ||
            !(gains->u_min[i] < gains->u_max[i])) {
            return "u_min < u_max violated or not finite";
        }
    }
#ifdef FW_OUT_OF_TREE
    return controller_oot_test(gains->ny, gains->nu);
#else
    return "this firmware is built without an out-of-tree controller (FW_OUT_OF_TREE)";
#endif
}

static void oot_init(controller_t *self, const fw_gains_t *gains)
{
    ss_controller_init(&self->ss, NULL); /* no state-space part; keeps gains for the others */
    self->ss.gains = gains;
#ifdef FW_OUT_OF_TREE
    controller_oot_init();
#endif
}

static void oot_reset(controller_t *self)
{
    (void)self;
#ifdef FW_OUT_OF_TREE
    controller_oot_init();
#endif
}

static bool oot_update(controller_t *self, const float *y, controller_output_t *out)
{
    const fw_gains_t *g = self->ss.gains;
    float fin = 0.0f;
    unsigned i;
    for (i = 0; i < FW_MAX_NU; i++) {
        out->force[i] = 0.0f;
        out->voltage[i] = 0.0f;
    }
    out->n_u = g->nu;
#ifdef FW_OUT_OF_TREE
    controller_oot_update(y, g->ny, out->force, out->voltage, g->nu);
#else
    (void)y;
#endif
    for (i = 0; i < FW_MAX_NU; i++) {
        if (i < g->nu) {
            out->force[i] = ss_saturate(out->force[i], g->u_min[i], g->u_max[i]); /* NaN stays */
            out->voltage[i] = ss_saturate(out->voltage[i], 0.0f, g->v_max);
        } else {
            out->force[i] = out->voltage[i] = 0.0f; /* beyond nu: not the controller's */
        }
        fin += out->force[i] + out->voltage[i];
    }
    return (fin - fin) == 0.0f; /* isfinite: Inf - Inf and NaN - NaN are NaN */
}

/* ---- table -------------------------------------------------------------------- */

static const controller_fcns_t controller_functions[CONTROLLER_COUNT] = {
    [CONTROLLER_PASSIVE] = {"passive", passive_init, passive_check, passive_update, passive_reset},
    [CONTROLLER_STATE_SPACE] = {"state_space", ss_init, ss_check, ss_update, ss_reset},
    [CONTROLLER_CLIPPED_OPTIMAL] = {"clipped_optimal", ss_init, clipped_check, clipped_update,
                                    ss_reset},
    [CONTROLLER_CONSTANT_VOLTAGE] = {"constant_voltage", passive_init, constant_check,
                                     constant_update, passive_reset},
    [CONTROLLER_MODIFIED_CLIPPED] = {"modified_clipped", ss_init, modified_clipped_check,
                                     modified_clipped_update, ss_reset},
    [CONTROLLER_OUT_OF_TREE] = {"out_of_tree", oot_init, oot_check, oot_update, oot_reset},
};

controller_type_t controller_type_for(const fw_gains_t *gains)
{
    if (gains == NULL) {
        return CONTROLLER_PASSIVE;
    }
    switch (gains->output_kind) {
    case FW_OUTPUT_FORCE:
        return CONTROLLER_STATE_SPACE;
    case FW_OUTPUT_CLIPPED_VOLTAGE:
        return CONTROLLER_CLIPPED_OPTIMAL;
    case FW_OUTPUT_CONSTANT_VOLTAGE:
        return CONTROLLER_CONSTANT_VOLTAGE;
    case FW_OUTPUT_MODIFIED_CLIPPED_VOLTAGE:
        return CONTROLLER_MODIFIED_CLIPPED;
    case FW_OUTPUT_OUT_OF_TREE:
        return CONTROLLER_OUT_OF_TREE;
    default:
        return CONTROLLER_COUNT;
    }
}

const char *controller_name(controller_type_t type)
{
    return ((unsigned)type < (unsigned)CONTROLLER_COUNT) ? controller_functions[type].name
                                                         : "invalid";
}

const char *controller_check(controller_type_t type, const fw_gains_t *gains)
{
    if ((unsigned)type >= (unsigned)CONTROLLER_COUNT) {
        return "unknown output_kind";
    }
    return controller_functions[type].check(gains);
}

void controller_init(controller_t *self, controller_type_t type, const fw_gains_t *gains)
{
    self->type = type;
    self->update = controller_functions[type].update;
    if (gains != NULL && gains->nu == 1u) { /* the table's laws for one output, without the loop */
        if (type == CONTROLLER_CLIPPED_OPTIMAL) {
            self->update = clipped_update_1;
        } else if (type == CONTROLLER_MODIFIED_CLIPPED) {
            self->update = modified_clipped_update_1;
        }
    }
    controller_functions[type].init(self, gains);
}

bool controller_test(const controller_t *self)
{
    return controller_check(self->type, self->ss.gains) == NULL;
}

bool controller_update(controller_t *self, const float *y, controller_output_t *out)
{
    return self->update(self, y, out); /* the table's entry, looked up once by controller_init */
}

void controller_reset(controller_t *self)
{
    controller_functions[self->type].reset(self);
}

void controller_passive_output(uint8_t n_u, controller_output_t *out)
{
    unsigned i;
    out->n_u = n_u;
    for (i = 0; i < FW_MAX_NU; i++) {
        out->force[i] = 0.0f;
        out->voltage[i] = 0.0f;
    }
}
