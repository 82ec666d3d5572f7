# Active groundhook on the full car with the ideal force actuators (issue 24 baseline): f_i =
# +c_ground v_u,i at every actuator i, v_u,i = v_s,i - d/dt travel_i the wheel's velocity
# (synthesis/semiactive.py vehicle_law_controller: designs/quarter_groundhook.yaml's law and
# estimator at each corner, the same gain at every corner), method law: not clipped; the car keeps
# its passive dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: body_acc,
# pitch_acc, roll_acc: heave + lever x pitch + lateral arm x roll at each corner.
# Gain: c_ground minimising the worst tyre load on the design road (ISO C 72 km/h, the linear model
# of the sampled loop) under travel <= 1.05 x passive at every corner (the quarter car's groundhook
# was tuned under travel <= passive; on this car every c_ground > 0 costs some travel, so the
# constraint is 5 % looser).
# Linear model, ratios to passive, worst corner (2026-12-22): c_ground 50: worst tyre 1.012, travel
# 1.001; 250: worst tyre 1.011, travel 1.006, W_k 1.033; 1000: worst tyre 1.033 (front), travel
# 1.071; 2000: 1.105, 1.253. No c_ground lowers the worst corner's tyre load below passive on this
# car (the front tyres' grows with the gain: the wheel forces pitch the body); 250 is the least bad,
# inside the constraint.
design: full_car_groundhook
description: full car, ideal force actuators, active groundhook law at every corner
plant: params/full_car.yaml
method: law
measurements: [body_acc, pitch_acc, roll_acc, susp_travel_fl, susp_travel_fr, susp_travel_rl, susp_travel_rr]
sensor_ranges:
  body_acc: [-50.0, 50.0]
  pitch_acc: [-50.0, 50.0]
  roll_acc: [-50.0, 50.0]
  susp_travel_fl: [-0.15, 0.15]
  susp_travel_fr: [-0.15, 0.15]
  susp_travel_rl: [-0.15, 0.15]
  susp_travel_rr: [-0.15, 0.15]
law: {type: groundhook, c_ground: 250.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
