# LQG baseline on the quarter car with passenger with the ideal force actuators (issue 24): a Kalman
# filter on the car's measurements (passenger_acc, susp_travel) with each road input a filtered
# white-noise state (independent per wheel: synthesis/lqg.py vehicle_ss), and the LQ state feedback
# of every actuator on the comfort objective (passenger_acc, weight 1), the travel and the tyre
# deflection of every corner. As designs/quarter_lqg.yaml: no washout or body-force model (the
# H-infinity designs have both).
# Weights: q_tyre lowered (the comfort rises) until the worst corner's tyre load sits under the
# scenario's 1.1 x passive with margin, the tyre load being this baseline's one constraint (as the
# quarter car's).
# Linear model of the sampled loop, ISO C 72 km/h, ratios to passive, worst corner (2026-12-22):
# q_tyre 15000: seat W_k 0.707, travel 0.674, tyre 0.841; 3000: 0.457, 0.736, 0.970; 1000: 0.375,
# 0.755, 1.034; 400: seat W_k 0.345, travel 0.763, tyre 1.063, force 301 N rms. Below 1000 comfort
# gains little per unit of tyre load; the tyre constraint is not reached before the gain in W_k
# flattens.
design: quarter_passenger_lqg
description: quarter car with passenger, ideal force actuators, LQG (Kalman filter on the car's sensors, LQ on comfort, travel and tyre load)
plant: params/quarter_car_passenger.yaml
method: lqg
measurements: [passenger_acc, susp_travel]
sensor_ranges:
  passenger_acc: [-50.0, 50.0]
  susp_travel: [-0.15, 0.15]
# LQ: J = E[sum_i q_i z_i^2 + r sum_j f_j^2]
regulated:
  passenger_acc: 1.0   # [s^4/m^2]
  susp_travel: 100.0   # [1/m^2]
  tyre_defl: 400.0   # [1/m^2]
control_weight: 1.0e-7   # [1/N^2]
# Kalman filter: each road r_i = 1 / (s + 2 pi 0.1 Hz) w_i, w_i white (intensity [(m/s)^2 s]); white sensor noise (sigma, SI)
road_filter: {corner_hz: 0.1}
ground_noise: 1.0
sensor_noise:
  passenger_acc: 0.05
  susp_travel: 0.0001
discretization: {rate_hz: 1000.0, method: tustin}
