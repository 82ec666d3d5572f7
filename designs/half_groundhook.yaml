# Active groundhook on the half car with the ideal force actuators (issue 24 baseline): f_i =
# +c_ground v_u,i at every actuator i, v_u,i = v_s,i - d/dt travel_i the wheel's velocity
# (synthesis/semiactive.py vehicle_law_controller: designs/quarter_groundhook.yaml's law and
# estimator at each corner, the same gain at every corner), method law: not clipped; the car keeps
# its passive dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: body_acc,
# pitch_acc: the corner point's acceleration is heave +- lever x pitch.
# Gain: c_ground minimising the worst tyre load on the design road (ISO C 72 km/h, the linear model
# of the sampled loop) under travel <= 1.05 x passive at every corner (the quarter car's groundhook
# was tuned under travel <= passive; on this car every c_ground > 0 costs some travel, so the
# constraint is 5 % looser).
# Linear model, ratios to passive, worst corner (2026-12-22): c_ground 50: travel 1.001 (no c_ground
# > 0 keeps travel <= passive on this car), tyre 1.006; 500: tyre 0.974, travel 1.016; 1000: worst
# tyre 0.954, travel 1.040, W_k 1.255, force 257 / 286 N rms; 1200: travel 1.051; 2000: tyre 0.953,
# travel 1.111.
design: half_groundhook
description: half car, ideal force actuators, active groundhook law at every corner
plant: params/half_car.yaml
method: law
measurements: [body_acc, pitch_acc, susp_travel_front, susp_travel_rear]
sensor_ranges:
  body_acc: [-50.0, 50.0]
  pitch_acc: [-50.0, 50.0]
  susp_travel_front: [-0.15, 0.15]
  susp_travel_rear: [-0.15, 0.15]
law: {type: groundhook, c_ground: 1000.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
