# Active groundhook (Valasek et al. 1997) on the quarter car with the ideal force actuator (issue
# 24 baseline): f = +c_ground v_u, v_u = v_s - d/dt travel (synthesis/semiactive.py, the same law
# and estimator as designs/quarter_mr_groundhook.yaml), method law: not clipped; the car keeps its
# passive damper c. Gain: c_ground minimising the tyre load on the design road (ISO C 72 km/h,
# linear model of the sampled loop) under travel <= passive. Linear model, ratios to passive
# (2026-12-22): c_ground 250: tyre 0.967, travel 0.995, W_k 1.129; 500: tyre 0.930, travel 0.994,
# W_k 1.252; 1000: tyre 0.873, travel 1.005 (over); 3000: tyre 0.780 (its minimum), travel 1.186.
# SIL (damperctl run, ISO C 72 km/h seed 8608, 60 s; machine load ~11): W_k 1.257, travel 0.995,
# tyre 0.918 x passive, force 151 N rms. A road-holding law: it costs comfort.
design: quarter_groundhook
description: quarter car, ideal force actuator, active groundhook law
plant: params/quarter_car.yaml
method: law
measurements: [body_acc, susp_travel]
sensor_ranges:
  body_acc: [-50.0, 50.0]     # [m/s^2] ~5 g
  susp_travel: [-0.15, 0.15]  # [m] bump-stop to bump-stop
law: {type: groundhook, c_ground: 500.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
