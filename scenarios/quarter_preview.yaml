# Road preview on the quarter car (issue 23), through firmware and simulator over LCM: passive,
# the robust feedback alone (hinf: quarter_hinf) and the feedback plus the H2 preview feedforward
# (designs/quarter_preview.yaml) with a camera-like sensor: heights 3 m ahead every 5 cm, 3 mm rms
# noise, 100 frames a second (preview); the same controller with a noise-free sensor
# (preview_exact, measured against the 0.1 s preview bound of `damperctl bound quarter_car`), and
# with a 0.5 s sensor dropout in the middle of every run (preview_dropout: the feedforward fades
# out and back in, firmware/core/preview.h).
scenario: quarter_preview
description: quarter car with road preview (camera 3 m ahead, 3 mm noise) on ISO C and the robustness roads
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 60.0, seed: 8608, fade_in_m: 20.0}
  - {id: iso_C_72kmh_lf, type: iso, class: C, speed_kmh: 72.0, duration_s: 120.0, seed: 8608, fade_in_m: 20.0, n_min: 0.001}
  - {id: payload_step, type: flat, speed_kmh: 72.0, duration_s: 15.0, payload: {mass_kg: 100.0, t0_s: 1.0, dof: body}}
  - {id: accel_bias, type: flat, speed_kmh: 72.0, duration_s: 15.0, accel_bias: {bias_mps2: 0.05, t0_s: 1.0}}
cases:
  - {id: passive, controller: passive}
  - {id: hinf, controller: quarter_hinf}
  - id: preview
    controller: quarter_preview
    preview_s: 0.1
    preview: {lookahead_m: 3.0, spacing_m: 0.05, noise_m: 0.003, rate_hz: 100.0}
  - id: preview_exact
    controller: quarter_preview
    preview_s: 0.1
    preview: {lookahead_m: 3.0, spacing_m: 0.05, rate_hz: 100.0}
  - id: preview_dropout
    controller: quarter_preview
    preview_s: 0.1
    preview: {lookahead_m: 3.0, spacing_m: 0.05, noise_m: 0.003, rate_hz: 100.0, dropouts: [{t0_s: 7.25, duration_s: 0.5}]}
# Acceptance (reports/acceptance.py; ratios to passive of the same road unless ref: null).
limits:
  - {road: iso_C_72kmh, metric: body_acc_wk_rms, op: "<=", value: 0.55, cases: [preview], source: preview comfort target (issue 23)}
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.0, source: no more travel than passive}
  - {road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, source: road holding}
  - {road: payload_step, metric: susp_travel_final, op: "<=", value: 1.1, source: robustness}
  - {road: accel_bias, metric: force_final, op: "<=", value: 100.0, ref: null, source: robustness (N)}
  - {road: accel_bias, metric: susp_travel_final, op: "<=", value: 0.005, ref: null, source: robustness (m)}
  - {road: iso_C_72kmh_lf, metric: susp_travel_rms, op: "<=", value: 1.0, source: robustness}
  - {road: iso_C_72kmh_lf, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, source: robustness}
