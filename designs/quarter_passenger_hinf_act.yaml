# H-infinity design of quarter_passenger_hinf for the car with its realistic actuator (issue 22): the generalized
# plant carries the actuator's 15 Hz lag and its 2 ms delay (Pade, order 2) between the command and
# the force (the parameter file's actuator.variants.realistic), so W_u weighs the command.
# docs/DESIGN_NOTES.md "Real actuators".
# Changed beside actuator: W_u gain x0.54 and W_zs's corner 0.304 -> 0.5 Hz (with W_u x0.6 alone the
# long-wave travel was 1.020 x passive through the firmware, over the limit 1.0).
# Through the firmware (damperctl run scenarios/quarter_passenger_hinf.yaml, realistic actuator, seed
# 8608; W_k of the seat; ratios to passive):
# SIL quarter_passenger_hinf iso_C_72kmh hinf_act: W_k 0.430, travel 0.898, tyre 1.069 x passive
# SIL quarter_passenger_hinf iso_C_72kmh_lf hinf_act: W_k 0.420, travel 0.968, tyre 1.062 x passive
# (quarter_passenger_hinf: 0.417 on the ideal, 0.495 on the realistic actuator). Over the seeds
# 8608, 1, 2, 3 (damperctl-sil-inproc): ISO C seat W_k 0.421 (0.407-0.430), travel max 0.921, tyre max
# 1.069; long-wave travel 0.952 (max 0.968), tyre max 1.064. Payload sag 0.75 x passive.
design: quarter_passenger_hinf_act
description: quarter car with passenger, measured passenger acceleration + suspension deflection, on the realistic actuator (15 Hz lag + 2 ms delay)
actuator: realistic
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
  W_zs: {type: lowpass2, f_c: 0.5, gain: 1.763}
  W_zu: {type: bandpass2, f_hi: 696.0, f_lo: 662.9, gain: 1.883}
  W_zs2: {type: bandpass2, f_hi: 18.02, f_lo: 0.6676, gain: 39.87}
  W_u: {type: highpass1, f_c: 123.9, gain: 4.0}
  W_n: {type: constant, gain: 1.03}
gamma_factor: 1.829
discretization: {rate_hz: 1000.0, method: tustin}
