# Semi-active quarter car (issues 4.6, 22): passive car; the MR damper under the clipped H-infinity
# (quarter_hinf's controller, clipped-optimal law) and under the established semi-active laws
# (designs/quarter_mr_*.yaml: skyhook, skyhook with the modified clipped law, groundhook, hybrid,
# acceleration-driven damper); the H-infinity controller with an ideal actuator. Through firmware
# and simulator over LCM. After the runs, the semi-active bound on the ISO road record
# (semiactive_bound: reports/semiactive.py) and every MR law as % of it.
scenario: quarter_mr
description: quarter car, passive vs MR damper laws (clipped H-infinity, skyhook, groundhook, hybrid, ADD) vs ideal active
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
truth_decimation: 1             # the state every period: the report draws the MR hysteresis from it
roads:
  - {id: hump_70kmh, type: hump, speed_kmh: 70.0, duration_s: 5.0, height_m: 0.01, length_m: 0.10, start_s: 1.0}
  - {id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 60.0, seed: 8608, fade_in_m: 20.0}
cases:
  - {id: passive, controller: passive}
  - {id: clipped, controller: quarter_hinf_clipped, plant: quarter_car_mr}
  - {id: skyhook, controller: quarter_mr_skyhook, plant: quarter_car_mr}
  - {id: skyhook_mod, controller: quarter_mr_skyhook_mod, plant: quarter_car_mr}
  - {id: groundhook, controller: quarter_mr_groundhook, plant: quarter_car_mr}
  - {id: hybrid, controller: quarter_mr_hybrid, plant: quarter_car_mr}
  - {id: add, controller: quarter_mr_add, plant: quarter_car_mr}
  # LQ laws (issue 22): the active LQ design clipped, and the LQ designed against the clipping
  - {id: lq, controller: quarter_mr_lq, plant: quarter_car_mr}
  - {id: lq_sa, controller: quarter_mr_lq_sa, plant: quarter_car_mr}
  - {id: active, controller: quarter_hinf}
# Acceptance limits (reports/acceptance.py): ratios to passive; active <= clipped <= passive on W_k.
semiactive_bound: {road: iso_C_72kmh, passive: passive, params: params/quarter_car_mr.yaml, v_max: 2.25, maxiter: 60, seconds: 20.0}
limits:
  - {road: iso_C_72kmh, metric: body_acc_wk_rms, op: "<=", value: 1.0, cases: [clipped], source: clipped no worse than passive}
  - {road: iso_C_72kmh, metric: body_acc_wk_rms, op: "<=", value: "case:clipped", cases: [active], source: active no worse than clipped}
  # issue 22: the best semi-active law (skyhook) W_k <= 0.85 x passive, travel and tyre load <= 1.1 x
  - {road: iso_C_72kmh, metric: body_acc_wk_rms, op: "<=", value: 0.85, cases: [skyhook], source: issue 22}
  - {road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.1, cases: [skyhook], source: issue 22}
  - {road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, cases: [skyhook], source: issue 22}
  # % of the semi-active bound (reports/semiactive.py): no law may beat the bound
  - {road: iso_C_72kmh, metric: sa_bound_pct, op: "<=", value: 100.0, ref: null, cases: [clipped, skyhook, skyhook_mod, groundhook, hybrid, add, lq, lq_sa], source: the bound bounds every law}
