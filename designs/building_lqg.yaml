# H2/LQG design with acceleration feedback for the three-story building (thesis 6.2; Dyke,
# Spencer, Sain & Carlson 1996). Measured: the three absolute floor accelerations, the device
# displacement (first floor) and the device force; the force is a known input of the estimator.
# `clipped` also emits building_lqg_clipped (clipped-optimal voltage law, MR damper) and
# building_lqg_passive_on (constant V_max). See docs/DESIGN_NOTES.md.
design: building_lqg
description: three-story building, LQG on absolute accelerations + first-floor displacement, measured force as known input
plant: params/building_3story.yaml
method: lqg
measurements: [abs_acc1, abs_acc2, abs_acc3, disp1, damper_force]
known_input: damper_force
sensor_ranges:
  abs_acc1: [-100.0, 100.0]     # [m/s^2]
  abs_acc2: [-100.0, 100.0]
  abs_acc3: [-100.0, 100.0]
  disp1: [-0.05, 0.05]          # [m]
  damper_force: [-5000.0, 5000.0]  # [N]
# LQR: J = integral of sum_i q_i z_i^2 + r f^2 (Bryson-like: 1 / acceptable^2)
regulated:
  disp1: 10000.0      # [1/m^2]
  disp2: 10000.0
  disp3: 10000.0
  abs_acc3: 0.01      # [s^4/m^2]
control_weight: 1.0e-6   # [1/N^2]
# Kalman filter: ground acceleration as white process noise, white sensor noise (sigma, SI)
ground_noise: 1.0        # [(m/s^2)^2 s]
sensor_noise:
  abs_acc1: 0.1
  abs_acc2: 0.1
  abs_acc3: 0.1
  disp1: 0.0001
clipped: {v_max: 2.25}
discretization: {rate_hz: 1000.0, method: tustin}
