# full_car, passive vs H-infinity (full_car_hinf), through firmware and simulator over LCM (issue 19).
# Four corners, four actuators (nu = 4). The ISO roads have two tracks (track_m: the wheels'
# lateral_m +-0.9 m; isotropic coherence, docs/MODELS.md), so the car is excited in roll too; the
# rear wheels see their track a wheelbase later. The Belgian block (OpenCRG, data/roads/) is sampled
# at each wheel's track. In `make run`. Its verdict FAILs: the limits below are issue 19's, and its
# heave W_k 0.72 lies beyond the car's comfort bound at travel <= passive and tyre load <= 1.1 x
# passive (0.785 front / 0.803 rear corner, `damperctl bound`; docs/DESIGN_NOTES.md, full_car_hinf).
scenario: full_car_hinf
description: full_car on the thesis hump, two-track ISO 8608 class C roads and the Belgian block
plant: full_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {id: hump_70kmh, type: hump, speed_kmh: 70.0, duration_s: 5.0, height_m: 0.01, length_m: 0.10, start_s: 1.0}
  - {id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 60.0, seed: 8608, fade_in_m: 20.0, track_m: 1.8}
  # robustness roads (issue 9): ISO C with content down to 0.001 cycles/m (long undulations),
  # +300 kg at the centre of mass (body heave dof; inertias unchanged) at t = 1 s, a 0.05 m/s^2 bias step on every accelerometer at t = 1 s
  - {id: iso_C_72kmh_lf, type: iso, class: C, speed_kmh: 72.0, duration_s: 120.0, seed: 8608, fade_in_m: 20.0, n_min: 0.001, track_m: 1.8}
  # the measured Belgian-block surface (10 m x 3.4 m) at 30 km/h: 1 s flat, the block, the rear axle 0.29 s behind, 1.5 s to settle
  - {id: belgian_block_30kmh, type: crg, file: data/roads/belgian_block.crg, speed_kmh: 30.0, duration_s: 4.0, start_s: 1.0}
  - {id: payload_step, type: flat, speed_kmh: 72.0, duration_s: 15.0, payload: {mass_kg: 300.0, t0_s: 1.0, dof: body}}
  - {id: accel_bias, type: flat, speed_kmh: 72.0, duration_s: 15.0, accel_bias: {bias_mps2: 0.05, t0_s: 1.0}}
cases:
  - {id: passive, controller: passive}
  - {id: hinf, controller: full_car_hinf}
  # the car with its realistic actuator (params: actuator.variants.realistic, 15 Hz lag + 2 ms
  # delay + rate limit on every corner): the ideal-actuator design on it, and the design made for it
  - {id: hinf_real, controller: full_car_hinf, actuator: realistic}
  - {id: hinf_act, controller: full_car_hinf_act, actuator: realistic}
  # baselines of the benchmark (issue 24) on the ideal force actuators: the active skyhook and
  # groundhook laws at every corner (method law, not clipped: designs/full_car_skyhook.yaml,
  # full_car_groundhook.yaml) and the LQG (Kalman filter + LQ: designs/full_car_lqg.yaml)
  - {id: skyhook, controller: full_car_skyhook}
  - {id: groundhook, controller: full_car_groundhook}
  - {id: lqg, controller: full_car_lqg}
frequency_response: {road: iso_C_72kmh, output: body_acc, f_lo: 0.3, f_hi: 30.0}
# Acceptance limits (reports/acceptance.py): ratios to the passive case of the same road unless
# `ref: null`; a per-corner metric counts its worst corner.
# The project's designs (hinf*) carry the acceptance; the skyhook / groundhook / LQG baselines only
# the constraint their gains were tuned under (designs/full_car_skyhook.yaml, _groundhook, _lqg).
limits:
  # the baselines' tuning constraints (worst corner), nothing else
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.0, cases: [skyhook], source: baseline tuning constraint}
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.05, cases: [groundhook], source: baseline tuning constraint}
  - {road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, cases: [lqg], source: baseline tuning constraint}
  - {road: iso_C_72kmh, metric: body_acc_wk_rms, op: "<=", value: 0.72, cases: [hinf, hinf_real, hinf_act], source: "issue 19: heave W_k"}
  - {road: iso_C_72kmh, metric: roll_acc_we_rms, op: "<=", value: 0.80, cases: [hinf, hinf_real, hinf_act], source: "issue 19: roll W_e"}
  - {road: iso_C_72kmh, metric: pitch_acc_we_rms, op: "<=", value: 0.80, cases: [hinf, hinf_real, hinf_act], source: "issue 19: pitch W_e"}
  - {road: iso_C_72kmh, metric: vibration_total_value, op: "<=", value: 0.75, cases: [hinf, hinf_real, hinf_act], source: "issue 19: ISO 2631-1 overall value"}
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.0, cases: [hinf, hinf_real, hinf_act], source: "issue 19: travel (worst corner)"}
  - {road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, cases: [hinf, hinf_real, hinf_act], source: "issue 19: road holding (worst corner)"}
  - {road: iso_C_72kmh, metric: frf_check_db, op: "<=", value: 1.0, ref: null, cases: [hinf, hinf_real, hinf_act], source: SIL vs linear model (dB)}
  - {road: payload_step, metric: susp_travel_final, op: "<=", value: 1.1, cases: [hinf, hinf_real, hinf_act], source: robustness}
  - {road: accel_bias, metric: force_final, op: "<=", value: 100.0, ref: null, cases: [hinf, hinf_real, hinf_act], source: robustness (N)}
  - {road: accel_bias, metric: susp_travel_final, op: "<=", value: 0.005, ref: null, cases: [hinf, hinf_real, hinf_act], source: robustness (m)}
  - {road: iso_C_72kmh_lf, metric: susp_travel_rms, op: "<=", value: 1.0, cases: [hinf, hinf_real, hinf_act], source: robustness}
  - {road: iso_C_72kmh_lf, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, cases: [hinf, hinf_real, hinf_act], source: robustness}
