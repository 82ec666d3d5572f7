# H-infinity design for the quarter car with passenger (thesis 4.2): measured passenger
# acceleration, plus the suspension deflection (the one sensor added to the thesis's set, see
# docs/DESIGN_NOTES.md). Tuned with `damperctl tune`.
design: quarter_passenger_hinf
description: quarter car with passenger, measured passenger acceleration + suspension deflection
plant: params/quarter_car_passenger.yaml
method: hinf
measurements: [passenger_acc, susp_travel]
sensor_ranges:
  passenger_acc: [-50.0, 50.0]
  susp_travel: [-0.15, 0.15]
scaling: {force: 1000.0, passenger_acc: 1.0, body_acc: 1.0, susp_travel: 100.0, tyre_defl: 100.0, body_pos: 100.0}
road_filter: {corner_hz: 0.1, gain: 1.0}
# Robustness additions (docs/DESIGN_NOTES.md "Robust designs"): a body force per corner (payload, load
# transfer) through W_F = g / (s/w + 1) [kN] whose weighted stroke forbids cancelling the spring, and a
# washout s / (s + w) on every accelerometer inside the design (zero DC gain from accelerometers).
body_force: {gain: 0.5, f_c: 0.3}
accel_highpass: {f_c: 0.2}
performance:
  - {signal: susp_travel, weight: W_zs}
  - {signal: tyre_defl, weight: W_zu}
  - {signal: passenger_acc, weight: W_zs2}
weights:
  W_zs: {type: lowpass2, gain: 0.79, f_c: 1.6}
  W_zu: {type: bandpass2, gain: 0.93, f_lo: 8.0, f_hi: 14.0}
  W_zs2: {type: bandpass2, gain: 4.0, f_lo: 1.23, f_hi: 3.7}
  W_u: {type: highpass1, gain: 0.82, f_c: 54.0}
  W_n: {type: constant, gain: 0.0215}
gamma_factor: 2.34
discretization: {rate_hz: 1000.0, method: tustin}
