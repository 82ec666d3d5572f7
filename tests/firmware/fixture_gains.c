/* TEST FIXTURE gains (see fixture_gains.h). */
#include "fixture_gains.h"

#include <stddef.h>

#include "fw_config.h"

static const float force_A[] = {0.9f, 0.05f, 0.0f, 0.8f};
static const float force_B[] = {0.001f, 0.0f, 0.0f, 0.5f};
static const float force_C[] = {-200.0f, -100.0f};
static const float force_D[] = {-10.0f, 0.0f};
static const float force_u_min[] = {-500.0f};
static const float force_u_max[] = {500.0f};
static const float force_y_min[] = {-50.0f, -0.2f};
static const float force_y_max[] = {50.0f, 0.2f};

const fw_gains_t fixture_force_gains = {
    "fixture_force", "fixture-not-a-hash", 2, 2, 1, FW_DT_S,
    force_A, force_B, force_C, force_D, force_u_min, force_u_max, force_y_min, force_y_max,
    FW_OUTPUT_FORCE, 0.0f, NULL, 0, NULL, 0};

static const float clipped_A[] = {0.5f};
static const float clipped_B[] = {0.0f, 0.0f};
static const float clipped_C[] = {0.0f};
static const float clipped_D[] = {100.0f, 0.0f};
static const float clipped_u_min[] = {-1000.0f};
static const float clipped_u_max[] = {1000.0f};
static const float clipped_y_min[] = {-50.0f, -5000.0f};
static const float clipped_y_max[] = {50.0f, 5000.0f};
static const int8_t clipped_force_y_index[] = {1};

const fw_gains_t fixture_clipped_gains = {
    "fixture_clipped", "fixture-not-a-hash", 1, 2, 1, FW_DT_S,
    clipped_A, clipped_B, clipped_C, clipped_D, clipped_u_min, clipped_u_max, clipped_y_min,
    clipped_y_max, FW_OUTPUT_CLIPPED_VOLTAGE, 2.25f, clipped_force_y_index, 0, NULL, 0};

static const float diverging_A[] = {1e30f};
static const float diverging_B[] = {1e30f};
static const float diverging_C[] = {1.0f};
static const float diverging_D[] = {0.0f};
static const float diverging_u_min[] = {-1.0f};
static const float diverging_u_max[] = {1.0f};
static const float diverging_y_min[] = {-10.0f};
static const float diverging_y_max[] = {10.0f};

const fw_gains_t fixture_diverging_gains = {
    "fixture_diverging", "fixture-not-a-hash", 1, 1, 1, FW_DT_S,
    diverging_A, diverging_B, diverging_C, diverging_D, diverging_u_min, diverging_u_max,
    diverging_y_min, diverging_y_max, FW_OUTPUT_FORCE, 0.0f, NULL, 0, NULL, 0};
