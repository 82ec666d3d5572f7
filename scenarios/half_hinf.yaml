# half_car, passive vs H-infinity (half_hinf), through firmware and simulator over LCM (issue 3).
scenario: half_hinf
description: half_car on the thesis hump and an ISO 8608 class C road
plant: half_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {id: hump_70kmh, type: hump, speed_kmh: 70.0, duration_s: 5.0, height_m: 0.01, length_m: 0.10, start_s: 1.0}
  - {id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 60.0, seed: 8608, fade_in_m: 20.0}
  # robustness roads (issue 9): ISO C with content down to 0.001 cycles/m (long undulations),
  # +200 kg at the centre of mass (body heave dof; pitch inertia unchanged) at t = 1 s, a 0.05 m/s^2 bias step on every accelerometer at t = 1 s
  - {id: iso_C_72kmh_lf, type: iso, class: C, speed_kmh: 72.0, duration_s: 120.0, seed: 8608, fade_in_m: 20.0, n_min: 0.001}
  - {id: payload_step, type: flat, speed_kmh: 72.0, duration_s: 15.0, payload: {mass_kg: 200.0, t0_s: 1.0, dof: body}}
  - {id: accel_bias, type: flat, speed_kmh: 72.0, duration_s: 15.0, accel_bias: {bias_mps2: 0.05, t0_s: 1.0}}
cases:
  - {id: passive, controller: passive}
  - {id: hinf, controller: half_hinf}
  # the car with its realistic actuator (params: actuator.variants.realistic, 15 Hz lag + 2 ms
  # delay + rate limit): the ideal-actuator design on it, and the design made for it
  - {id: hinf_real, controller: half_hinf, actuator: realistic}
  - {id: hinf_act, controller: half_hinf_act, actuator: realistic}
  # baselines of the benchmark (issue 24) on the ideal force actuators: the active skyhook and
  # groundhook laws at every corner (method law, not clipped: designs/half_skyhook.yaml,
  # half_groundhook.yaml) and the LQG (Kalman filter + LQ: designs/half_lqg.yaml)
  - {id: skyhook, controller: half_skyhook}
  - {id: groundhook, controller: half_groundhook}
  - {id: lqg, controller: half_lqg}
frequency_response: {road: iso_C_72kmh, output: body_acc, f_lo: 0.3, f_hi: 30.0}
# Acceptance limits: the verdict of `make run` and of `damperctl try` (reports/acceptance.py).
# Each is a ratio to the passive case of the same road unless `ref: null` (an absolute value, SI);
# a per-wheel or per-seat metric counts its worst entry; `cases` empty: every case but passive.
# The project's designs (hinf*) carry the acceptance; the skyhook / groundhook / LQG baselines only
# the constraint their gains were tuned under (designs/half_skyhook.yaml, _groundhook, _lqg).
limits:
  # the baselines' tuning constraints (worst corner), nothing else
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.0, cases: [skyhook], source: baseline tuning constraint}
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.05, cases: [groundhook], source: baseline tuning constraint}
  - {road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, cases: [lqg], source: baseline tuning constraint}
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.1, cases: [hinf, hinf_real, hinf_act], source: travel (worst wheel)}
  - {road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, cases: [hinf, hinf_real, hinf_act], source: road holding (worst wheel)}
  # the SIL frequency response within 1 dB of the host model, 0.5-15 Hz (family report)
  - {road: iso_C_72kmh, metric: frf_check_db, op: "<=", value: 1.0, ref: null, cases: [hinf, hinf_real, hinf_act], source: SIL vs linear model (dB)}
  # robustness roads: payload sag no worse than passive, a bias leaves little force and stroke
  - {road: payload_step, metric: susp_travel_final, op: "<=", value: 1.1, cases: [hinf, hinf_real, hinf_act], source: robustness}
  - {road: accel_bias, metric: force_final, op: "<=", value: 100.0, ref: null, cases: [hinf, hinf_real, hinf_act], source: robustness (N)}
  - {road: accel_bias, metric: susp_travel_final, op: "<=", value: 0.005, ref: null, cases: [hinf, hinf_real, hinf_act], source: robustness (m)}
  - {road: iso_C_72kmh_lf, metric: susp_travel_rms, op: "<=", value: 1.0, cases: [hinf, hinf_real, hinf_act], source: robustness}
  - {road: iso_C_72kmh_lf, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, cases: [hinf, hinf_real, hinf_act], source: robustness}
