# Robustness of the quarter-car H-infinity controller (issue 10): 2000 seeded Monte Carlo cars and
# roads, each run with the firmware's fixed quarter_hinf gains and as the passive car on the same
# car and road; a point's W_k ratio is controlled / passive W_k body acceleration RMS.
# `make sweep` runs it (embedded Dask LocalCluster); docs/SWEEPS.md describes the format.
sweep: quarter_robust
description: quarter_hinf vs passive over payload, tyre, spring, damper, force limit, road class, speed, seed and sensor errors
designs:
  - {scenario: scenarios/quarter_hinf.yaml, case: hinf}
baseline: passive              # the passive case of the scenario: the same car without control
road: iso_C_72kmh              # base road (ISO 8608, 20 m fade-in); the axes vary class, speed, seed
# 25 s of simulated road per run (500 m at 72 km/h): W_k RMS of a stationary random road settles
# within a few per cent in that time, and 2000 points x 2 runs stay within the 10 min budget of
# `make sweep` on a 2-core machine (measured: docs/SWEEPS.md).
duration_s: 25.0
timeout_s: 60.0                # wall-clock limit of one run (status "timeout" beyond)
sampling: monte_carlo
points: 2000
seed: 20261216
batch_points: 25               # points per Dask task (50 runs per damperctl-sil-inproc process)
axes:
  payload_kg: {uniform: [0.0, 300.0]}                 # passengers and luggage on the 900 kg body
  tyre_stiffness_scale: {normal: [1.0, 0.10], within: [0.7, 1.3]}   # tyre pressure
  spring_scale: {normal: [1.0, 0.05], within: [0.85, 1.15]}
  damping_scale: {uniform: [0.5, 1.2]}                # worn (0.5) to new/stiff passive damper
  f_max_n: {uniform: [1500.0, 3000.0]}                # actuator force limit (nominal 3000 N)
  road_class: {choice: [A, B, C, D, E]}
  speed_kmh: {uniform: [30.0, 120.0]}
  road_seed: {uniform: [1, 1000000]}
  accel_noise_mps2: {uniform: [0.0, 0.05]}            # accelerometer noise sigma
  accel_bias_mps2: {normal: [0.0, 0.02], within: [-0.06, 0.06]}
  travel_noise_m: {uniform: [0.0, 0.0005]}            # suspension travel sensor noise sigma
