# Active skyhook on the half car with two passengers with the ideal force actuators (issue 24
# baseline): f_i = -c_sky v_s,i at every actuator i, v_s,i the body's vertical velocity at the
# actuator's upper point (synthesis/semiactive.py vehicle_law_controller:
# designs/quarter_skyhook.yaml's law and estimator at each corner, the same gain at every corner),
# method law: not clipped; the car keeps its passive dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: the two seat
# accelerometers stand for their mounting points on the body (+d1, -d2), extrapolated by the
# geometry to the axles: exact below the seat modes, quasi-static above.
# Gain: c_sky minimising the comfort W_k (the worst seat on the passenger cars) on the design road
# (ISO C 72 km/h, the linear model of the sampled loop) under travel <= passive at every corner,
# with margin for the spread of a road record (the tuning of designs/quarter_skyhook.yaml).
# Linear model, ratios to passive, worst corner (2026-12-22): c_sky 2000: worst seat W_k 0.752,
# travel 0.651; 4000: W_k 0.723, travel 0.638, tyre 0.994, force 372 / 214 N rms; 6000: 0.731,
# 0.680; 14000: 0.864, 0.923. W_k has its minimum near 4000, inside the travel constraint.
design: half_passenger_skyhook
description: half car with two passengers, ideal force actuators, active skyhook law at every corner
plant: params/half_car_passenger.yaml
method: law
measurements: [passenger_acc_1, passenger_acc_2, susp_travel_front, susp_travel_rear]
sensor_ranges:
  passenger_acc_1: [-50.0, 50.0]
  passenger_acc_2: [-50.0, 50.0]
  susp_travel_front: [-0.15, 0.15]
  susp_travel_rear: [-0.15, 0.15]
law: {type: skyhook, c_sky: 4000.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
