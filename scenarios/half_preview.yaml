# Wheelbase preview on the half car (issue 23), through firmware and simulator over LCM, with no
# preview sensor: passive, the robust feedback alone (hinf: half_passenger_hinf) and the same
# feedback plus the rear axle's feedforward over the front road that the firmware estimates from
# the car's own measurements a wheelbase earlier (preview: designs/half_preview.yaml); the same
# controllers with noisy sensors (accelerometers 0.02 m/s^2, travel 0.2 mm rms, the estimator's
# design noise: hinf_noise, preview_noise). docs/DESIGN_NOTES.md "Wheelbase preview".
scenario: half_preview
description: half car with two passengers, wheelbase preview (no sensor) on ISO C and the robustness roads
plant: half_car_passenger
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 60.0, seed: 8608, fade_in_m: 20.0}
  # robustness roads (issue 9): ISO C with content down to 0.001 cycles/m (long undulations),
  # +200 kg at the centre of mass at t = 1 s, a 0.05 m/s^2 bias step on every accelerometer at t = 1 s
  - {id: iso_C_72kmh_lf, type: iso, class: C, speed_kmh: 72.0, duration_s: 120.0, seed: 8608, fade_in_m: 20.0, n_min: 0.001}
  - {id: payload_step, type: flat, speed_kmh: 72.0, duration_s: 15.0, payload: {mass_kg: 200.0, t0_s: 1.0, dof: body}}
  - {id: accel_bias, type: flat, speed_kmh: 72.0, duration_s: 15.0, accel_bias: {bias_mps2: 0.05, t0_s: 1.0}}
cases:
  - {id: passive, controller: passive}
  - {id: hinf, controller: half_passenger_hinf}
  - {id: preview, controller: half_preview}
  - {id: hinf_noise, controller: half_passenger_hinf, sensor_noise: [0.02, 0.02, 0.0002, 0.0002]}
  - {id: preview_noise, controller: half_preview, sensor_noise: [0.02, 0.02, 0.0002, 0.0002]}
# Acceptance limits (reports/acceptance.py): ratios to passive of the same road unless `ref`
# names another case (ref: null: an absolute value, SI); index 1 is the rear seat.
limits:
  # issue 23: the rear seat's comfort with wheelbase preview alone at least 15 % better than the
  # same feedback without preview (and so with the noisy sensors)
  - {road: iso_C_72kmh, metric: passenger_acc_wk_rms, op: "<=", value: 0.85, index: 1, ref: hinf, cases: [preview], source: "wheelbase preview (issue 23), rear seat"}
  - {road: iso_C_72kmh, metric: passenger_acc_wk_rms, op: "<=", value: 0.85, index: 1, ref: hinf_noise, cases: [preview_noise], source: "wheelbase preview with sensor noise, rear seat"}
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.1, source: travel (worst wheel)}
  - {road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, source: road holding (worst wheel)}
  - {road: payload_step, metric: susp_travel_final, op: "<=", value: 1.1, source: robustness}
  - {road: accel_bias, metric: force_final, op: "<=", value: 100.0, ref: null, source: robustness (N)}
  - {road: accel_bias, metric: susp_travel_final, op: "<=", value: 0.005, ref: null, source: robustness (m)}
  - {road: iso_C_72kmh_lf, metric: susp_travel_rms, op: "<=", value: 1.0, source: robustness}
  - {road: iso_C_72kmh_lf, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, source: robustness}
