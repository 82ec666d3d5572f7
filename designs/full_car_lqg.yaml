# LQG baseline on the full car with the ideal force actuators (issue 24): a Kalman filter on the
# car's measurements (body_acc, pitch_acc, roll_acc, susp_travel_fl, susp_travel_fr, susp_travel_rl,
# susp_travel_rr) with each road input a filtered white-noise state (independent per wheel:
# synthesis/lqg.py vehicle_ss), and the LQ state feedback of every actuator on the comfort objective
# (body_acc, pitch_acc, roll_acc, weight 1), the travel and the tyre deflection of every corner. As
# designs/quarter_lqg.yaml: no washout or body-force model (the H-infinity designs have both).
# Weights: q_tyre lowered (the comfort rises) until the worst corner's tyre load sits under the
# scenario's 1.1 x passive with margin, the tyre load being this baseline's one constraint (as the
# quarter car's).
# Linear model of the sampled loop, ISO C 72 km/h, ratios to passive, worst corner (2026-12-22):
# q_travel 100 / q_tyre 15000: heave W_k 0.812, travel 1.215, tyre 1.115 (over); 1000 / 15000: W_k
# 0.829, worst travel 1.099, worst tyre 1.086, force 340 / 257 N rms (front / rear corner); 3000 /
# 30000: 0.906, 0.952, 0.986; 10000 / 30000: 0.959, 0.825, 0.970. Only the tyre load is this
# baseline's constraint (as the quarter car's): it is allowed more travel than passive, and is
# flagged for it.
design: full_car_lqg
description: full car, ideal force actuators, LQG (Kalman filter on the car's sensors, LQ on comfort, travel and tyre load)
plant: params/full_car.yaml
method: lqg
measurements: [body_acc, pitch_acc, roll_acc, susp_travel_fl, susp_travel_fr, susp_travel_rl, susp_travel_rr]
sensor_ranges:
  body_acc: [-50.0, 50.0]
  pitch_acc: [-50.0, 50.0]
  roll_acc: [-50.0, 50.0]
  susp_travel_fl: [-0.15, 0.15]
  susp_travel_fr: [-0.15, 0.15]
  susp_travel_rl: [-0.15, 0.15]
  susp_travel_rr: [-0.15, 0.15]
# LQ: J = E[sum_i q_i z_i^2 + r sum_j f_j^2]
regulated:
  body_acc: 1.0   # [s^4/m^2]
  pitch_acc: 1.0   # [s^4]
  roll_acc: 1.0   # [s^4]
  susp_travel_fl: 1000.0   # [1/m^2]
  tyre_defl_fl: 15000.0   # [1/m^2]
  susp_travel_fr: 1000.0   # [1/m^2]
  tyre_defl_fr: 15000.0   # [1/m^2]
  susp_travel_rl: 1000.0   # [1/m^2]
  tyre_defl_rl: 15000.0   # [1/m^2]
  susp_travel_rr: 1000.0   # [1/m^2]
  tyre_defl_rr: 15000.0   # [1/m^2]
control_weight: 1.0e-7   # [1/N^2]
# Kalman filter: each road r_i = 1 / (s + 2 pi 0.1 Hz) w_i, w_i white (intensity [(m/s)^2 s]); white sensor noise (sigma, SI)
road_filter: {corner_hz: 0.1}
ground_noise: 1.0
sensor_noise:
  body_acc: 0.05
  pitch_acc: 0.05
  roll_acc: 0.05
  susp_travel_fl: 0.0001
  susp_travel_fr: 0.0001
  susp_travel_rl: 0.0001
  susp_travel_rr: 0.0001
discretization: {rate_hz: 1000.0, method: tustin}
