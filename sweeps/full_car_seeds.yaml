# The full car's ISO figures over road seeds (issue 19: random-road statistics are judged over
# several seeds with an interval): full_car_hinf (ideal actuator) against the passive car on the
# same road (two tracks, track_m 1.8 m of the scenario's road), 8 seeds of ISO 8608 class C at 72 km/h. The in-process lockstep
# program (the firmware core and the simulator of `make run`). `damperctl sweep sweeps/full_car_seeds.yaml`.
sweep: full_car_seeds
description: full_car_hinf vs passive on 8 seeds of the two-track ISO C road at 72 km/h
designs:
  - {scenario: scenarios/full_car_hinf.yaml, case: hinf}
baseline: passive
road: iso_C_72kmh
duration_s: 60.0               # the scenario's 60 s (1.2 km)
timeout_s: 300.0
sampling: grid
batch_points: 2
axes:
  road_seed: [8608, 1, 2, 3, 4, 5, 6, 7]
