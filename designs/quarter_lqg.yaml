# LQG baseline on the quarter car with the ideal force actuator (issue 24): a Kalman filter on the
# car's measurements (body acceleration, suspension deflection) with the road as a filtered
# white-noise state, and the LQ state feedback on the comfort objective (synthesis/lqg.py, the
# building LQG's code with the plant's disturbance: the road here, the ground there).
# Weights: body acceleration 1, q_tyre raised until the tyre load sits under the scenario's 1.1 x
# passive, q_travel small. Linear model of the sampled loop, ISO C 72 km/h, ratios to passive
# (2026-12-22): q_travel 100 / q_tyre 15000: W_k 0.689, travel 0.727, tyre 1.076, force 271 N rms;
# 100 / 10000: W_k 0.562 but tyre 1.126; 1000 / 10000: 0.679, 0.626, 1.090; 1000 / 20000: 0.881.
# SIL (damperctl run, ISO C 72 km/h seed 8608, 60 s; machine load ~11): W_k 0.699, travel 0.676,
# tyre 1.067 x passive, force 232 N rms; long-wave road: W_k 0.690, travel 0.814. Not robust to the
# payload step (+100 kg at 1 s): a 3000 N saturated transient, travel peak 0.18 m (past the 0.15 m
# stop; passive 0.090 m), settling at 1.09 x passive's sag; a 0.05 m/s^2 accelerometer bias leaves
# -47 N. No washout or body-force model here (the H-infinity designs have both).
design: quarter_lqg
description: quarter car, ideal force actuator, LQG (Kalman filter on body acceleration + deflection, LQ on comfort)
plant: params/quarter_car.yaml
method: lqg
measurements: [body_acc, susp_travel]
sensor_ranges:
  body_acc: [-50.0, 50.0]     # [m/s^2] ~5 g
  susp_travel: [-0.15, 0.15]  # [m] bump-stop to bump-stop
# LQ: J = E[sum_i q_i z_i^2 + r f^2]
regulated:
  body_acc: 1.0          # [s^4/m^2]
  susp_travel: 100.0     # [1/m^2]
  tyre_defl: 15000.0     # [1/m^2]
control_weight: 1.0e-7   # [1/N^2]
# Kalman filter: the road r = 1 / (s + 2 pi 0.1 Hz) w, w white (intensity [(m/s)^2 s]); white sensor noise (sigma, SI)
road_filter: {corner_hz: 0.1}
ground_noise: 1.0
sensor_noise:
  body_acc: 0.05
  susp_travel: 0.0001
discretization: {rate_hz: 1000.0, method: tustin}
