# Active groundhook on the half car with two passengers with the ideal force actuators (issue 24
# baseline): f_i = +c_ground v_u,i at every actuator i, v_u,i = v_s,i - d/dt travel_i the wheel's
# velocity (synthesis/semiactive.py vehicle_law_controller: designs/quarter_groundhook.yaml's law
# and estimator at each corner, the same gain at every corner), method law: not clipped; the car
# keeps its passive dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: the two seat
# accelerometers stand for their mounting points on the body (+d1, -d2), extrapolated by the
# geometry to the axles: exact below the seat modes, quasi-static above.
# Gain: c_ground minimising the worst tyre load on the design road (ISO C 72 km/h, the linear model
# of the sampled loop) under travel <= 1.05 x passive at every corner (the quarter car's groundhook
# was tuned under travel <= passive; on this car every c_ground > 0 costs some travel, so the
# constraint is 5 % looser).
# Linear model, ratios to passive, worst corner (2026-12-22): c_ground 50: travel 1.007 (no c_ground
# > 0 keeps travel <= passive), worst tyre 1.008; 250: worst tyre 0.997, travel 1.040, W_k 1.074,
# force 73 / 81 N rms; 300: travel 1.049; 1000: tyre 1.005 (the front wheel's tyre load grows: the
# same gain at both axles), travel 1.221.
design: half_passenger_groundhook
description: half car with two passengers, ideal force actuators, active groundhook law at every corner
plant: params/half_car_passenger.yaml
method: law
measurements: [passenger_acc_1, passenger_acc_2, susp_travel_front, susp_travel_rear]
sensor_ranges:
  passenger_acc_1: [-50.0, 50.0]
  passenger_acc_2: [-50.0, 50.0]
  susp_travel_front: [-0.15, 0.15]
  susp_travel_rear: [-0.15, 0.15]
law: {type: groundhook, c_ground: 250.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
