# Active bracing (thesis 5.3.1, 6.3.1): a hydraulic actuator between ground and first floor,
# f_dot = a1 (u - x1) - a2 x1_dot - a3 f, commanded by a displacement u [m]. LQG on the model
# augmented with the actuator state, so the control-structure interaction (the a2 x1_dot term)
# is designed for. Measured: three absolute accelerations, x1 and the actuator force (a state).
design: building_bracing_lqg
description: three-story building with active bracing (hydraulic actuator, thesis eq. 5.3), LQG on the actuator-augmented model
plant: params/building_3story.yaml
variants: {device: hydraulic}
method: lqg
measurements: [abs_acc1, abs_acc2, abs_acc3, disp1, damper_force]
known_input: null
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
control_weight: 1.0e+3   # [1/m^2] on the displacement command
# Kalman filter: ground acceleration as white process noise, white sensor noise (sigma, SI)
ground_noise: 1.0        # [(m/s^2)^2 s]
sensor_noise:
  damper_force: 1.0
  abs_acc1: 0.1
  abs_acc2: 0.1
  abs_acc3: 0.1
  disp1: 0.0001

discretization: {rate_hz: 1000.0, method: tustin}
