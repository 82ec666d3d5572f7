# H-infinity design (thesis ch. 4 structure) for the full_car model: full car, measured chassis heave, pitch and roll accelerations + the four suspension deflections, four actuators.
# Weighted: the four strokes (W_zs; the rear ones apart, W_zs_rear), the four tyre deflections (W_zu),
# the comfort accelerations heave, pitch and roll (W_zs2), the four actuator forces (W_u).
# Robust structure as the other vehicle designs (docs/DESIGN_NOTES.md "Robust designs"): a body
# force per corner, the long-wave road corner, a washout on every accelerometer, measurement noise;
# the design road is one road per wheel (road_filter.per_wheel), so the synthesis sees pitch and roll.
# Tuned constraints first: travel <= passive and tyre load <= 1.1 x passive at every corner, then the
# best comfort left. Retuned 2026-12-22 (session 8) for the parameter box: the comfort weight W_zs2
# from 0.7 Hz (was 2.65: the body modes at 1-2 Hz, amplified x1.49 at sprung mass x1.4, tyre x0.8,
# damping x0.7), the accelerometer washout at 0.1 Hz (was 0.28), the stroke gains x1.15.
# Measured 2026-12-22 (make run's scenario, SIL over LCM through the firmware, two-track ISO C
# 72 km/h, seed 8608, ratios to passive; machine at load ~12 on 2 cores): heave W_k 0.942, roll W_e
# 0.697, pitch W_e 0.750, overall value 0.935, stroke 0.973 / 0.960 / 0.973 / 0.968 and tyre load
# 1.013 / 1.009 / 1.050 / 1.050 (fl fr rl rr); long-wave road stroke <= 0.993, tyre load <= 1.048.
# Parameter box (216 points) all stable, worst W_k 0.977 (was 1.035; limit 0.85). Issue 19's heave
# target 0.72 is beyond the corner comfort bound at these constraints (0.785 front, 0.803 rear:
# `damperctl bound examples/full_car_corners/front.yaml`; the full car itself the bound does not
# take); docs/DESIGN_NOTES.md, full_car_hinf.
# SIL full_car_hinf iso_C_72kmh hinf: W_k 0.942, travel 0.973, tyre 1.050 x passive
design: full_car_hinf
description: full car, measured chassis heave, pitch and roll accelerations + the four suspension deflections, four actuators
plant: params/full_car.yaml
method: hinf
measurements: [body_acc, pitch_acc, roll_acc, susp_travel_fl, susp_travel_fr, susp_travel_rl, susp_travel_rr]
sensor_ranges:
  body_acc: [-50.0, 50.0]
  pitch_acc: [-50.0, 50.0]
  roll_acc: [-50.0, 50.0]
  susp_travel_fl: [-0.15, 0.15]
  susp_travel_fr: [-0.15, 0.15]
  susp_travel_rl: [-0.15, 0.15]
  susp_travel_rr: [-0.15, 0.15]
scaling: {force: 1000.0, body_acc: 1.0, pitch_acc: 1.0, roll_acc: 1.0,
          susp_travel_fl: 100.0, susp_travel_fr: 100.0, susp_travel_rl: 100.0, susp_travel_rr: 100.0,
          tyre_defl_fl: 100.0, tyre_defl_fr: 100.0, tyre_defl_rl: 100.0, tyre_defl_rr: 100.0}
road_filter: {corner_hz: 0.1, gain: 1.0, per_wheel: true}   # one design road per wheel: the synthesis sees pitch and roll
body_force: {f_c: 0.2214, gain: 12.68}
accel_highpass: {f_c: 0.1}
performance:
  - {signal: susp_travel_fl, weight: W_zs}
  - {signal: susp_travel_fr, weight: W_zs}
  - {signal: susp_travel_rl, weight: W_zs_rear}
  - {signal: susp_travel_rr, weight: W_zs_rear}
  - {signal: tyre_defl_fl, weight: W_zu}
  - {signal: tyre_defl_fr, weight: W_zu}
  - {signal: tyre_defl_rl, weight: W_zu}
  - {signal: tyre_defl_rr, weight: W_zu}
  - {signal: body_acc, weight: W_zs2}
  - {signal: pitch_acc, weight: W_zs2}
  - {signal: roll_acc, weight: W_zs2}
weights:
  W_zs: {type: lowpass2, f_c: 2.0, gain: 13.14}
  W_zs_rear: {type: lowpass2, f_c: 2.0, gain: 44.0}
  W_zu: {type: bandpass2, f_hi: 14.0, f_lo: 6.0, gain: 80.0}   # the wheel hop, where the tyre load grows
  W_zs2: {type: bandpass2, f_hi: 24.28, f_lo: 0.7, gain: 62.34}
  W_u: {type: highpass1, f_c: 7.167, gain: 39.17}
  W_n: {type: constant, gain: 0.7571}
gamma_factor: 1.5
discretization: {rate_hz: 1000.0, method: tustin}
