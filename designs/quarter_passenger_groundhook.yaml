# Active groundhook on the quarter car with passenger with the ideal force actuators (issue 24
# baseline): f_i = +c_ground v_u,i at every actuator i, v_u,i = v_s,i - d/dt travel_i the wheel's
# velocity (synthesis/semiactive.py vehicle_law_controller: designs/quarter_groundhook.yaml's law
# and estimator at each corner, the same gain at every corner), method law: not clipped; the car
# keeps its passive dampers.
# The corner's body acceleration from the car's accelerometers by the model's geometry: the seat
# accelerometer (passenger_acc) stands for the body point it is mounted on: exact below the 2.2 Hz
# seat mode, quasi-static above.
# Gain: c_ground minimising the worst tyre load on the design road (ISO C 72 km/h, the linear model
# of the sampled loop) under travel <= 1.05 x passive at every corner (the quarter car's groundhook
# was tuned under travel <= passive; on this car every c_ground > 0 costs some travel, so the
# constraint is 5 % looser).
# Linear model, ratios to passive, worst corner (2026-12-22): c_ground 50: travel 1.001 (no c_ground
# > 0 keeps travel <= passive), tyre 1.002; 500: tyre 0.932, travel 1.021; 700: tyre 0.908, travel
# 1.035, seat W_k 1.196, force 202 N rms; 900: travel 1.053; 2000: tyre 0.819, travel 1.225.
design: quarter_passenger_groundhook
description: quarter car with passenger, ideal force actuators, active groundhook law at every corner
plant: params/quarter_car_passenger.yaml
method: law
measurements: [passenger_acc, susp_travel]
sensor_ranges:
  passenger_acc: [-50.0, 50.0]
  susp_travel: [-0.15, 0.15]
law: {type: groundhook, c_ground: 700.0}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
discretization: {rate_hz: 1000.0, method: tustin}
