# Active skyhook on the half car with the ideal force actuators (issue 24 baseline): f_i = -c_sky
# v_s,i at every actuator i, v_s,i the body's vertical velocity at the actuator's upper point
# (synthesis/semiactive.py vehicle_law_controller: designs/quarter_skyhook.yaml's law and estimator
# at each corner, the same gain at every corner), method law: not clipped; the car keeps its passive
# dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: body_acc,
# pitch_acc: the corner point's acceleration is heave +- lever x pitch.
# Gain: c_sky minimising the comfort W_k (the worst seat on the passenger cars) on the design road
# (ISO C 72 km/h, the linear model of the sampled loop) under travel <= passive at every corner,
# with margin for the spread of a road record (the tuning of designs/quarter_skyhook.yaml).
# Linear model, ratios to passive, worst corner (2026-12-22): c_sky 6000: W_k 0.757, travel 0.725;
# 10000: 0.724, 0.855; 12000: W_k 0.712, travel 0.923, tyre 1.032, force 630 / 370 N rms (front /
# rear); 14000: travel 0.990 (the constraint's edge); 20000: travel 1.187.
design: half_skyhook
description: half car, ideal force actuators, active skyhook law at every corner
plant: params/half_car.yaml
method: law
measurements: [body_acc, pitch_acc, susp_travel_front, susp_travel_rear]
sensor_ranges:
  body_acc: [-50.0, 50.0]
  pitch_acc: [-50.0, 50.0]
  susp_travel_front: [-0.15, 0.15]
  susp_travel_rear: [-0.15, 0.15]
law: {type: skyhook, c_sky: 12000.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
