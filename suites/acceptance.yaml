# The roads the scenarios' acceptance limits are stated on (issue 24), at their own durations
# (ISO C 72 km/h: 60 s, long-wave: 120 s), on the nominal car, 8 road seeds: every vehicle design's
# limits judged on the ensemble means (docs/SUITE.md). A subset of what suites/default.yaml covers,
# at the limits' record length; `damperctl suite suites/acceptance.yaml`.
suite: acceptance
version: 1
description: every vehicle design on the acceptance roads of its scenario (ISO C 72 km/h 60 s, long-wave 120 s, payload, bias), nominal car, 8 seeds
seeds: {first: 1, count: 8}
timeout_s: 300.0
batch_points: 4
models:
  - {id: quarter, scenario: scenarios/quarter_hinf.yaml, cases: [hinf, hinf_real, hinf_act]}
  - {id: quarter_passenger, scenario: scenarios/quarter_passenger_hinf.yaml, cases: [hinf, hinf_real, hinf_act]}
  - {id: half, scenario: scenarios/half_hinf.yaml, cases: [hinf, hinf_real, hinf_act]}
  - {id: half_passenger, scenario: scenarios/half_passenger_hinf.yaml, cases: [hinf, hinf_real, hinf_act]}
  - {id: full, scenario: scenarios/full_car_hinf.yaml, cases: [hinf]}
  - {id: quarter_mr, scenario: scenarios/quarter_mr.yaml, cases: [clipped, skyhook, groundhook], roads: [iso_C_72kmh]}
roads:
  - {id: iso_C_72kmh, base: iso_C_72kmh}
  - {id: iso_C_72kmh_lf, base: iso_C_72kmh_lf}
  - {id: payload_step, base: payload_step}
  - {id: accel_bias, base: accel_bias}
points:
  - {id: nominal}
scores: {roads: [iso_C_72kmh]}
limits: scenarios
