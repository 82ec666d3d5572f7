# LQG baseline on the half car with two passengers with the ideal force actuators (issue 24): a
# Kalman filter on the car's measurements (passenger_acc_1, passenger_acc_2, susp_travel_front,
# susp_travel_rear) with each road input a filtered white-noise state (independent per wheel:
# synthesis/lqg.py vehicle_ss), and the LQ state feedback of every actuator on the comfort objective
# (passenger_acc_1, passenger_acc_2, weight 1), the travel and the tyre deflection of every corner.
# As designs/quarter_lqg.yaml: no washout or body-force model (the H-infinity designs have both).
# Weights: q_tyre lowered (the comfort rises) until the worst corner's tyre load sits under the
# scenario's 1.1 x passive with margin, the tyre load being this baseline's one constraint (as the
# quarter car's).
# Linear model of the sampled loop, ISO C 72 km/h, ratios to passive, worst corner (2026-12-22):
# q_tyre 15000: worst seat W_k 0.854, travel 0.713, tyre 0.790; 3000: 0.536, 0.796, 0.942; 1000:
# 0.419, 0.824, 1.029; 400: W_k 0.371, travel 0.835, worst tyre 1.073, force 763 / 341 N rms.
design: half_passenger_lqg
description: half car with two passengers, ideal force actuators, LQG (Kalman filter on the car's sensors, LQ on comfort, travel and tyre load)
plant: params/half_car_passenger.yaml
method: lqg
measurements: [passenger_acc_1, passenger_acc_2, susp_travel_front, susp_travel_rear]
sensor_ranges:
  passenger_acc_1: [-50.0, 50.0]
  passenger_acc_2: [-50.0, 50.0]
  susp_travel_front: [-0.15, 0.15]
  susp_travel_rear: [-0.15, 0.15]
# LQ: J = E[sum_i q_i z_i^2 + r sum_j f_j^2]
regulated:
  passenger_acc_1: 1.0   # [s^4/m^2]
  passenger_acc_2: 1.0   # [s^4/m^2]
  susp_travel_front: 100.0   # [1/m^2]
  tyre_defl_front: 400.0   # [1/m^2]
  susp_travel_rear: 100.0   # [1/m^2]
  tyre_defl_rear: 400.0   # [1/m^2]
control_weight: 1.0e-7   # [1/N^2]
# Kalman filter: each road r_i = 1 / (s + 2 pi 0.1 Hz) w_i, w_i white (intensity [(m/s)^2 s]); white sensor noise (sigma, SI)
road_filter: {corner_hz: 0.1}
ground_noise: 1.0
sensor_noise:
  passenger_acc_1: 0.05
  passenger_acc_2: 0.05
  susp_travel_front: 0.0001
  susp_travel_rear: 0.0001
discretization: {rate_hz: 1000.0, method: tustin}
