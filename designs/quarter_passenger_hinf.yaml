# H-infinity design for the quarter car with passenger (thesis 4.2): measured passenger
# acceleration, plus the suspension deflection (the one sensor added to the thesis's set, see
# docs/DESIGN_NOTES.md). Tuned with `damperctl tune`.
# Through the firmware (damperctl run scenarios/quarter_passenger_hinf.yaml, seed 8608; seat W_k):
# SIL quarter_passenger_hinf iso_C_72kmh hinf: W_k 0.417, travel 0.929, tyre 1.072 x passive
# SIL quarter_passenger_hinf iso_C_72kmh_lf hinf: W_k 0.409, travel 0.995, tyre 1.067 x passive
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
body_force: {f_c: 0.06347, gain: 10.45}
accel_highpass: {f_c: 0.1303}
performance:
  - {signal: susp_travel, weight: W_zs}
  - {signal: tyre_defl, weight: W_zu}
  - {signal: passenger_acc, weight: W_zs2}
weights:
  W_zs: {type: lowpass2, f_c: 0.3039, gain: 1.763}
  W_zu: {type: bandpass2, f_hi: 696.0, f_lo: 662.9, gain: 1.883}
  W_zs2: {type: bandpass2, f_hi: 18.02, f_lo: 0.6676, gain: 39.87}
  W_u: {type: highpass1, f_c: 123.9, gain: 7.442}
  W_n: {type: constant, gain: 1.03}
gamma_factor: 1.829
discretization: {rate_hz: 1000.0, method: tustin}
