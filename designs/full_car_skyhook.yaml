# Active skyhook on the full car with the ideal force actuators (issue 24 baseline): f_i = -c_sky
# v_s,i at every actuator i, v_s,i the body's vertical velocity at the actuator's upper point
# (synthesis/semiactive.py vehicle_law_controller: designs/quarter_skyhook.yaml's law and estimator
# at each corner, the same gain at every corner), method law: not clipped; the car keeps its passive
# dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: body_acc,
# pitch_acc, roll_acc: heave + lever x pitch + lateral arm x roll at each corner.
# Gain: c_sky minimising the comfort W_k (the worst seat on the passenger cars) on the design road
# (ISO C 72 km/h, the linear model of the sampled loop) under travel <= passive at every corner,
# with margin for the spread of a road record (the tuning of designs/quarter_skyhook.yaml).
# Linear model, ratios to passive, worst corner (2026-12-22): c_sky 250: heave W_k 0.994, travel
# 0.968; 1000: W_k 0.984, travel 0.942, tyre 1.020, force 85 / 71 N rms (front / rear corner); 2000:
# 0.980, 0.991; 3000: 0.982, travel 1.082. A weak law on this car: its passive dampers already damp
# the body near critically (c 2500 / 2000 N s/m on 300 kg corners, damping ratio ~0.4), so a sky
# damper beside them takes little.
design: full_car_skyhook
description: full car, ideal force actuators, active skyhook law at every corner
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
law: {type: skyhook, c_sky: 1000.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
