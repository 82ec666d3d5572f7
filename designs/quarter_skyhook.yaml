# Active skyhook (Karnopp et al. 1974) on the quarter car with the ideal force actuator (issue 24
# baseline): f = -c_sky v_s, v_s from the accelerometer (synthesis/semiactive.py, the same law and
# estimator as designs/quarter_mr_skyhook.yaml), method law: the force goes to the actuator as it
# is, not clipped by a damper's dissipative band; the car keeps its passive damper c.
# Gain: c_sky minimising W_k on the design road (ISO C 72 km/h, the linear model of the sampled
# loop) under travel <= passive, with margin for the spread of a road record. Linear model, ratios
# to passive (2026-12-22): c_sky 8000: W_k 0.876, travel 0.794; 12000: W_k 0.864, travel 0.929,
# tyre 1.020, force 351 N rms; 14000: travel 0.996 (the constraint's edge); W_k falls slowly with
# c_sky (0.900 at 3000), travel has its minimum near 3000 (0.674). 12000 N s/m over-damps the body
# mode (damping ratio 1.6 with c).
# SIL (damperctl run, ISO C 72 km/h seed 8608, 60 s; machine load ~11): W_k 0.877, travel 0.774,
# tyre 1.011 x passive, force 273 N rms; accel_bias: force_final -102 N, travel_final 5.5 mm (a
# biased accelerometer drives the washed-out integrator: the skyhook's known weakness).
design: quarter_skyhook
description: quarter car, ideal force actuator, active skyhook law
plant: params/quarter_car.yaml
method: law
measurements: [body_acc, susp_travel]
sensor_ranges:
  body_acc: [-50.0, 50.0]     # [m/s^2] ~5 g
  susp_travel: [-0.15, 0.15]  # [m] bump-stop to bump-stop
law: {type: skyhook, c_sky: 12000.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
