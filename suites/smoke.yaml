# A small suite (issue 24) for the tests and a quick look: the quarter car only, ISO C at 72 km/h
# on 3 seeds, the hump, the nominal car and one heavy corner. docs/SUITE.md.
suite: smoke
version: 1
description: quarter car, H-infinity (ideal and realistic actuator) vs passive, ISO C 72 km/h on 3 seeds and the hump
seeds: [1, 2, 3]
duration_s: 10.0
timeout_s: 60.0
batch_points: 2
models:
  - {id: quarter, scenario: scenarios/quarter_hinf.yaml, cases: [hinf, hinf_act]}
roads:
  - {id: iso, base: iso_C_72kmh, classes: [C], speeds_kmh: [72.0]}
  - {id: hump_70kmh, base: hump_70kmh}
points:
  - {id: nominal}
  - {id: heavy, payload_kg: 300.0}
scores: {roads: [iso]}
limits: scenarios
