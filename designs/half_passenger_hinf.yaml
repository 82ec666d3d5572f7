# H-infinity design (thesis ch. 4) for the half_car_passenger model: half car with two passengers, measured passenger accelerations + both suspension deflections, two actuators.
# Weighted: both strokes (W_zs), both tyre deflections (W_zu), comfort accelerations (W_zs2), both
# actuator forces (W_u). See docs/DESIGN_NOTES.md.
design: half_passenger_hinf
description: half car with two passengers, measured passenger accelerations + both suspension deflections, two actuators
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
body_force: {f_c: 0.2247, gain: 142.4}
accel_highpass: {f_c: 0.1333}
performance:
  - {signal: susp_travel_front, weight: W_zs}
  - {signal: susp_travel_rear, weight: W_zs}
  - {signal: tyre_defl_front, weight: W_zu}
  - {signal: tyre_defl_rear, weight: W_zu}
  - {signal: passenger_acc_1, weight: W_zs2}
  - {signal: passenger_acc_2, weight: W_zs2}
weights:
  W_zs: {type: lowpass2, f_c: 0.8111, gain: 1.548}
  W_zu: {type: bandpass2, f_hi: 1676.0, f_lo: 135.4, gain: 0.5961}
  W_zs2: {type: bandpass2, f_hi: 71.58, f_lo: 0.5839, gain: 115.5}
  W_u: {type: highpass1, f_c: 214.8, gain: 86.02}
  W_n: {type: constant, gain: 2.278}
gamma_factor: 1.665
discretization: {rate_hz: 1000.0, method: tustin}
