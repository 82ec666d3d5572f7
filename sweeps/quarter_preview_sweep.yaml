# Preview time x preview sensor noise on the quarter car (issue 23, deliver 4): the feedback alone
# (T = 0) and feedback + H2 preview over 0.02, 0.05, 0.1 and 0.2 s, each against the passive car on
# the same road, through the firmware's preview step in the in-process SIL (the sensor model of
# `make run`: sim/preview.hpp). The noise axis replaces the preview cases' sensor noise (the taps
# stay those designed for 3 mm). Every W_k figure is a statistic of a random road: the summary
# gives its mean over the 8 road seeds with a 95 % Student-t interval, beside the comfort bound of
# its preview time (`damperctl bound quarter_car`: out/bounds/quarter_car.json) as "% of the way
# from passive to the bound". `damperctl sweep sweeps/quarter_preview_sweep.yaml`.
sweep: quarter_preview_sweep
description: quarter car, W_k vs preview time (0-0.2 s) and preview height noise (0-10 mm), 8 ISO C seeds
designs:
  - {scenario: sweeps/scenarios/quarter_preview_times.yaml, case: hinf, id: T0}
  - {scenario: sweeps/scenarios/quarter_preview_times.yaml, case: preview_t002, id: T002}
  - {scenario: sweeps/scenarios/quarter_preview_times.yaml, case: preview_t005, id: T005}
  - {scenario: sweeps/scenarios/quarter_preview_times.yaml, case: preview_t010, id: T010}
  - {scenario: sweeps/scenarios/quarter_preview_times.yaml, case: preview_t020, id: T020}
baseline: passive
road: iso_C_72kmh
duration_s: 60.0               # the scenario's 60 s (1.2 km)
timeout_s: 300.0
sampling: grid
batch_points: 4
axes:
  preview_noise_m: [0.0, 0.001, 0.003, 0.01]
  road_seed: [8608, 1, 2, 3, 4, 5, 6, 7]
