# H-infinity design (thesis ch. 4) for the half_car model: half car, measured chassis heave and pitch accelerations + both suspension deflections, two actuators.
# Weighted: both strokes (W_zs), both tyre deflections (W_zu), comfort accelerations (W_zs2), both
# actuator forces (W_u). See docs/DESIGN_NOTES.md.
design: half_hinf
description: half car, measured chassis heave and pitch accelerations + both suspension deflections, two actuators
plant: params/half_car.yaml
method: hinf
measurements: [body_acc, pitch_acc, susp_travel_front, susp_travel_rear]
sensor_ranges:
  body_acc: [-50.0, 50.0]
  pitch_acc: [-50.0, 50.0]
  susp_travel_front: [-0.15, 0.15]
  susp_travel_rear: [-0.15, 0.15]
scaling: {force: 1000.0, body_acc: 1.0, pitch_acc: 1.0, passenger_acc_1: 1.0, passenger_acc_2: 1.0,
          susp_travel_front: 100.0, susp_travel_rear: 100.0, tyre_defl_front: 100.0, tyre_defl_rear: 100.0}
road_filter: {corner_hz: 0.1, gain: 1.0}
# Robustness additions (docs/DESIGN_NOTES.md "Robust designs"): a body force per corner (payload, load
# transfer) through W_F = g / (s/w + 1) [kN] whose weighted stroke forbids cancelling the spring, and a
# washout s / (s + w) on every accelerometer inside the design (zero DC gain from accelerometers).
body_force: {f_c: 0.06347, gain: 10.45}
accel_highpass: {f_c: 0.1303}
performance:
  - {signal: susp_travel_front, weight: W_zs}
  - {signal: susp_travel_rear, weight: W_zs}
  - {signal: tyre_defl_front, weight: W_zu}
  - {signal: tyre_defl_rear, weight: W_zu}
  - {signal: body_acc, weight: W_zs2}
  - {signal: pitch_acc, weight: W_zs2}
weights:
  W_zs: {type: lowpass2, f_c: 0.3039, gain: 1.763}
  W_zu: {type: bandpass2, f_hi: 696.0, f_lo: 662.9, gain: 1.883}
  W_zs2: {type: bandpass2, f_hi: 18.02, f_lo: 0.6676, gain: 39.87}
  W_u: {type: highpass1, f_c: 123.9, gain: 7.442}
  W_n: {type: constant, gain: 1.03}
gamma_factor: 1.829
discretization: {rate_hz: 1000.0, method: tustin}
