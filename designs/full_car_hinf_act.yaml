# H-infinity design of full_car_hinf for the car with its realistic actuator (issue 22): the generalized
# plant carries the actuator's 15 Hz lag and its 2 ms delay (Pade, order 1) between the command and
# the force on every corner (params/full_car.yaml actuator.variants.realistic), so W_u weighs the command.
# Changed beside `actuator:`: W_u's corner 7.167 -> 40 Hz (gain kept): the lag already attenuates the
# command above 15 Hz, and with the corner at 7 Hz the realization kept a numerically unobservable
# pair (a Hankel singular value of 2.5e-10, between realize.py's zero and keep thresholds) that
# made the realized A unstable or the anti-windup DARE fail, depending on the BLAS build.
# docs/DESIGN_NOTES.md "Real actuators". Measured 2026-12-22 (SIL over LCM, two-track ISO C
# 72 km/h, seed 8608, realistic actuator, load ~12): heave W_k 0.933 (full_car_hinf: 0.942 on the
# ideal, 0.983 on the realistic actuator), roll 0.698, pitch 0.748, stroke <= 0.975, tyre load
# <= 1.059; long-wave road stroke <= 0.995, tyre <= 1.057; box worst W_k 0.969, delay margin 47 ms.
# SIL full_car_hinf iso_C_72kmh hinf_act: W_k 0.933, travel 0.975, tyre 1.059 x passive
design: full_car_hinf_act
description: full car, measured chassis heave, pitch and roll accelerations + the four suspension deflections, four actuators, on the realistic actuator (15 Hz lag + 2 ms delay)
actuator: realistic
# one Pade state per actuator (not two): order as small as it can be for the firmware (FW_MAX_NX = 64)
actuator_pade_order: 1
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
  W_u: {type: highpass1, f_c: 40.0, gain: 39.17}   # corner 7.167 -> 40 Hz: the 15 Hz lag attenuates the command already (and the realization keeps a clean Hankel gap)
  W_n: {type: constant, gain: 0.7571}
gamma_factor: 1.5
discretization: {rate_hz: 1000.0, method: tustin}
