# Wheelbase preview on the half car (issue 23), no preview sensor: the robust feedback of
# half_passenger_hinf (the same H-infinity weights, so the same controller and every robustness
# figure of it) plus an H2 feedforward on both actuators over the front road that a Kalman filter
# estimates from the car's own measurements (seat accelerations, suspension travels, force
# commands); the rear axle meets that road a wheelbase later (2.984 m: 0.149 s at 72 km/h).
# synthesis/preview.py synthesize_wheelbase, firmware/core/preview.h; docs/DESIGN_NOTES.md
# "Wheelbase preview".
design: half_preview
description: half car with two passengers, H-infinity feedback (half_passenger_hinf) + wheelbase preview (the rear axle uses the front road the car estimated), two actuators
plant: params/half_car_passenger.yaml
method: hinf
measurements: [passenger_acc_1, passenger_acc_2, susp_travel_front, susp_travel_rear]
sensor_ranges:
  passenger_acc_1: [-50.0, 50.0]
  passenger_acc_2: [-50.0, 50.0]
  susp_travel_front: [-0.15, 0.15]
  susp_travel_rear: [-0.15, 0.15]
scaling: {force: 1000.0, body_acc: 1.0, pitch_acc: 1.0, passenger_acc_1: 1.0, passenger_acc_2: 1.0,
          susp_travel_front: 100.0, susp_travel_rear: 100.0, tyre_defl_front: 100.0, tyre_defl_rear: 100.0}
road_filter: {corner_hz: 0.1, gain: 1.0}
# Robustness additions (docs/DESIGN_NOTES.md "Robust designs"): a body force per corner (payload, load
# transfer) through W_F = g / (s/w + 1) [kN] whose weighted stroke forbids cancelling the spring, and a
# washout s / (s + w) on every accelerometer inside the design (zero DC gain from accelerometers).
body_force: {f_c: 0.1806, gain: 105.3}
accel_highpass: {f_c: 0.1143}
performance:
  - {signal: susp_travel_front, weight: W_zs}
  - {signal: susp_travel_rear, weight: W_zs}
  - {signal: tyre_defl_front, weight: W_zu}
  - {signal: tyre_defl_rear, weight: W_zu}
  - {signal: passenger_acc_1, weight: W_zs2}
  - {signal: passenger_acc_2, weight: W_zs2}
weights:
  W_zs: {type: lowpass2, f_c: 1.52, gain: 1.397}
  W_zu: {type: bandpass2, f_hi: 1260.0, f_lo: 206.0, gain: 0.2997}
  W_zs2: {type: bandpass2, f_hi: 59.49, f_lo: 0.6899, gain: 105.0}
  W_u: {type: highpass1, f_c: 242.9, gain: 65.27}
  W_n: {type: constant, gain: 1.951}
gamma_factor: 2.377
discretization: {rate_hz: 1000.0, method: tustin}
# Wheelbase preview: taps every 5 ms over the 0.145 s of estimated road between the rear axle and
# the front axle, designed for ISO C at 72 km/h; the estimator's measurement noise (accelerometers
# 0.02 m/s^2, travel sensors 0.2 mm rms) is its Kalman R and the noise the taps are designed against.
# Only the rear actuator gets the feedforward: for the front one the estimated road lies behind
# its wheel (it would be a disturbance observer inside the loop, not preview). q_force weights the
# feedforward's force rms over f_max: without it the taps spend 900 N rms on the rear (the feedback
# 240 N) for 0.002 of seat W_k (linear model).
preview:
  source: wheelbase
  time_s: 0.145
  tap_s: 0.005
  speed_kmh: 72.0
  road_class: C
  q_travel: 0.1
  q_tyre: 0.3
  est_noise: [0.02, 0.02, 0.0002, 0.0002]
  actuators: [rear]
  q_force: 10.0
  est_washout_hz: 1.0
  fade_s: 0.05
