# The damperctl benchmark suite (issue 24), version 3: every vehicle model and design against the
# passive car of its scenario on ISO 8608 A-D at 36/72/108 km/h, the long-wave road, the hump, the
# payload step and the accelerometer bias, on the nominal car and the corners of a payload x tyre
# box, 8 road seeds. Frozen: a changed file is a new version (docs/SUITE.md, "Versions").
# `make suite` runs it (damperctl suite suites/default.yaml).
suite: default
version: 3                        # v3: the active skyhook, groundhook and LQG on every vehicle model (v2: on the quarter car; the MR quarter car's LQ designs lq, lq_sa)
description: every vehicle design vs passive on ISO A-D x 36/72/108 km/h, long-wave, hump, payload, bias; nominal car + payload x tyre corners; 8 seeds; baselines skyhook, groundhook, LQ (MR quarter car), active skyhook, groundhook, LQG (every vehicle model)
seeds: {first: 1, count: 8}       # ISO road seeds 1..8 (the deterministic roads run once)
duration_s: 30.0                  # ISO records (the long-wave road: its own 60 s)
timeout_s: 180.0
batch_points: 12                  # points per Dask task
models:
  - {id: quarter, scenario: scenarios/quarter_hinf.yaml, cases: [hinf, hinf_real, hinf_act, skyhook, groundhook, lqg]}
  - {id: quarter_passenger, scenario: scenarios/quarter_passenger_hinf.yaml, cases: [hinf, hinf_real, hinf_act, skyhook, groundhook, lqg]}
  - {id: half, scenario: scenarios/half_hinf.yaml, cases: [hinf, hinf_real, hinf_act, skyhook, groundhook, lqg]}
  - {id: half_passenger, scenario: scenarios/half_passenger_hinf.yaml, cases: [hinf, hinf_real, hinf_act, skyhook, groundhook, lqg]}
  - {id: full, scenario: scenarios/full_car_hinf.yaml, cases: [hinf, skyhook, groundhook, lqg]}
  # semi-active baselines on the MR-damper quarter car (skyhook, groundhook, clipped H-infinity, and
  # the project's LQ designs: the active LQ clipped, lq, and the LQ designed against the clipping,
  # lq_sa): ISO roads, nominal car only (an MR run costs ~10x a quarter-car run)
  - {id: quarter_mr, scenario: scenarios/quarter_mr.yaml, cases: [clipped, skyhook, groundhook, lq, lq_sa], roads: [iso], points: [nominal]}
roads:
  - {id: iso, base: iso_C_72kmh, classes: [A, B, C, D], speeds_kmh: [36.0, 72.0, 108.0]}
  - {id: iso_C_72kmh_lf, base: iso_C_72kmh_lf, duration_s: 60.0}
  - {id: hump_70kmh, base: hump_70kmh}
  - {id: payload_step, base: payload_step}
  - {id: accel_bias, base: accel_bias}
points:
  - {id: nominal}
  - {corners: {payload_kg: [0.0, 300.0], tyre_stiffness_scale: [0.8, 1.2]}, prefix: box}
scores: {roads: [iso]}            # the headline: mean over the ISO grid and the points
limits: scenarios                 # each model's scenario limits, judged on the ensemble means
