/* TEST FIXTURE gains for the firmware unit tests -- hand-written, not generated,
 * not a real design. Keeps the tests independent of `damperctl gains`. */
#ifndef DAMPERCTL_TEST_FIXTURE_GAINS_H
#define DAMPERCTL_TEST_FIXTURE_GAINS_H

#include "fw_gains.h"

/* Force output, nx=2 ny=2 nu=1. y0 in [-50, 50] (m/s^2), y1 in [-0.2, 0.2] (m);
 * u = -200 x0 - 100 x1 - 10 y0 saturated to [-500, 500] N. */
extern const fw_gains_t fixture_force_gains;

/* MR damper, nx=1 ny=2 nu=1: f_c = 100 y0 saturated to [-1000, 1000] N,
 * y1 = measured damper force [N] (force_y_index = {1}), v_max = 2.25 V. */
extern const fw_gains_t fixture_clipped_gains;

/* Diverging design: x grows by 1e30 per step, so the state overflows to Inf
 * within two steps while the saturated output stays finite. */
extern const fw_gains_t fixture_diverging_gains;

#endif
