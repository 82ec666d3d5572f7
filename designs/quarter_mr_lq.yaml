# Clipped LQ on the MR-damper quarter car: the LQ state feedback of the car with an ideal actuator
# (synthesis/semiactive.py, law lq: f_c = -K [travel, tyre_defl, v_s, v_u], the unmeasured tyre
# deflection's gain left out), clipped by the damper through the clipped-optimal voltage law.
# Weights: synthesis/sa_lq.tune_lq on the active loop (env None; ISO C records, seeds 11 and 12,
# 20 s; W_k minimised with travel <= 1.0 and tyre load <= 1.08 x passive) from q_travel 1e3,
# q_tyre 1e3, r 3e-6, 60 evaluations: the design an active-suspension engineer would clip.
# Through the firmware (damperctl run scenarios/quarter_mr.yaml, ISO C 72 km/h, 60 s; ratios to passive):
# SIL quarter_mr iso_C_72kmh lq: W_k 0.944, travel 0.728, tyre 1.012 x passive
# (20.5 % of the semi-active bound). Over the ISO C seeds 8608, 1, 2, 3 (damperctl-sil-inproc, 60 s
# each): W_k 0.943 (0.938-0.948), travel 0.709 (max 0.728), tyre load 1.009 (max 1.012) x passive:
# the active design's stiff travel feedback is mostly not dissipative, the damper drops it.
design: quarter_mr_lq
description: quarter car, MR damper, clipped LQ (the active LQ design, clipped)
plant: params/quarter_car_mr.yaml
method: semiactive
measurements: [body_acc, susp_travel, damper_force]
sensor_ranges:
  body_acc: [-50.0, 50.0]          # [m/s^2] ~5 g
  susp_travel: [-0.15, 0.15]       # [m] bump-stop to bump-stop
  damper_force: [-5000.0, 5000.0]  # [N]
law: {type: lq, q_travel: 1958.0, q_tyre: 7727.0, r: 2.668e-10}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
voltage_law: clipped_optimal
v_max: 2.25
discretization: {rate_hz: 1000.0, method: tustin}
