# Active skyhook on the quarter car with passenger with the ideal force actuators (issue 24
# baseline): f_i = -c_sky v_s,i at every actuator i, v_s,i the body's vertical velocity at the
# actuator's upper point (synthesis/semiactive.py vehicle_law_controller:
# designs/quarter_skyhook.yaml's law and estimator at each corner, the same gain at every corner),
# method law: not clipped; the car keeps its passive dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: the seat
# accelerometer (passenger_acc) stands for the body point it is mounted on: exact below the 2.2 Hz
# seat mode, quasi-static above.
# Gain: c_sky minimising the comfort W_k (the worst seat on the passenger cars) on the design road
# (ISO C 72 km/h, the linear model of the sampled loop) under travel <= passive at every corner,
# with margin for the spread of a road record (the tuning of designs/quarter_skyhook.yaml).
# Linear model, ratios to passive, worst corner (2026-12-22): c_sky 3000: seat W_k 0.680, travel
# 0.655; 6000: seat W_k 0.653, travel 0.709, tyre 0.996, force 242 N rms; 10000: 0.670, 0.833;
# 14000: 0.705, 0.962. W_k has its minimum near 6000 (the seat's quasi-static reference loses phase
# above the seat mode), well inside the travel constraint.
design: quarter_passenger_skyhook
description: quarter car with passenger, ideal force actuators, active skyhook law at every corner
plant: params/quarter_car_passenger.yaml
method: law
measurements: [passenger_acc, susp_travel]
sensor_ranges:
  passenger_acc: [-50.0, 50.0]
  susp_travel: [-0.15, 0.15]
law: {type: skyhook, c_sky: 6000.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
